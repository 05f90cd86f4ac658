/* bench_par.c - the threads' speed-up, measured side by side in one run:
 * examples/tune-robust.drl with 400 evaluations and the two explain
 * examples, each on 1 and on 2 threads, alternating, three times each;
 * the median of each and their ratio (targets: at least 1.8x with 2
 * threads on this 2-core machine).  Every run's report is compared with
 * the 1-thread one: a speed-up that changes the numbers is no speed-up. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lang.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    char *text;
    size_t n, cap;
} capture;

/* the report without its clock (" in 0.92 s") */
static void keep(void *ctx, const char *line)
{
    capture *c = ctx;
    char buf[1024];
    snprintf(buf, sizeof buf, "%s\n", line);
    char *in = strstr(buf, " in ");
    if (in && strstr(in, " s")) *in = 0;
    size_t l = strlen(buf);
    if (c->n + l + 1 > c->cap) {
        c->cap = (c->n + l + 1) * 2;
        c->text = realloc(c->text, c->cap);
        if (!c->text) exit(70);
    }
    memcpy(c->text + c->n, buf, l + 1);
    c->n += l;
}

static double run(const char *path, const char *evals, int jobs,
                  const char *lib, capture *c)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = lib;
    o.out = keep;
    o.out_ctx = c;
    drl_par par = {jobs, NULL, NULL};
    o.par = &par;
    if (evals) {
        o.nset = 1;
        o.set_name[0] = "evals";
        o.set_value[0] = evals;
    }
    c->n = 0;
    if (c->text) c->text[0] = 0;
    drl_script *s = drl_script_new(&o);
    double t0 = now();
    drl_script_status st = drl_script_run_file(s, path);
    double t1 = now();
    if (st != DRL_SCRIPT_OK) {
        fprintf(stderr, "bench: %s failed (%d)\n", path, (int)st);
        exit(70);
    }
    drl_script_free(s);
    return t1 - t0;
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    const char *lib = argc > 1 ? argv[1] : "stdlib";
    static const struct { const char *path, *evals, *what; } w[] = {
        {"examples/tune-robust.drl", "400", "tune-robust, 400 evaluations"},
        {"examples/explain-plc-gain-and-slew.drl", NULL, "explain, gain and slew"},
        {"examples/explain-rock-band.drl", NULL, "explain, rock band"},
    };
    int bad = 0;
    printf("threads: each workload on 1 and 2 threads, alternating, 3 times "
           "(median wall time)\n");
    for (size_t k = 0; k < sizeof w / sizeof w[0]; k++) {
        double t[2][3];
        capture one = {0}, c = {0};
        run(w[k].path, w[k].evals, 1, lib, &one); /* warm the caches */
        int same = 1;
        for (int rep = 0; rep < 3; rep++)
            for (int j = 0; j < 2; j++) {
                t[j][rep] = run(w[k].path, w[k].evals, j + 1, lib, &c);
                same &= c.n == one.n && !memcmp(c.text, one.text, c.n);
            }
        qsort(t[0], 3, sizeof(double), cmpd);
        qsort(t[1], 3, sizeof(double), cmpd);
        double ratio = t[0][1] / t[1][1];
        printf("  %-32s 1 thread %6.2f s, 2 threads %6.2f s: %.2fx (target "
               ">= 1.8x)%s%s\n", w[k].what, t[0][1], t[1][1], ratio,
               ratio >= 1.8 ? "" : "  BELOW TARGET",
               same ? "" : "  THE REPORTS DIFFER");
        bad |= !same;
        free(one.text);
        free(c.text);
    }
    return bad ? 1 : 0;
}
