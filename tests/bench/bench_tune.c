/* bench_tune.c - the tuner's targets, measured:
 *  - examples/tune-7-4.drl with 1000 evaluations: the tuned cost against
 *    Table 11's hand-tuned gains on the same cost (target: at least 20 %
 *    lower), S17-S21 held, and the wall time (target: under 10 s on one
 *    core), beside the same number of bare Section 7.4 simulations timed
 *    in the same run (the tuner's overhead as a ratio);
 *  - examples/tune-robust.drl with 400 evaluations: training and held-out
 *    costs, tuned and hand-tuned. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "thesis/drl_thesis.h"
#include "lang.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct {
    char lines[200][320];
    int n;
} capture;

static void keep(void *ctx, const char *line)
{
    capture *c = ctx;
    if (c->n < 200) snprintf(c->lines[c->n++], sizeof c->lines[0], "%s", line);
}

/* runs a script with evals overridden; the report lines into c */
static double run_script(const char *path, const char *evals,
                         const char *start_up, const char *lib, capture *c)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = lib;
    o.out = keep;
    o.out_ctx = c;
    o.nset = 1;
    o.set_name[0] = "evals";
    o.set_value[0] = evals;
    if (start_up) {
        o.set_name[1] = "start_up";
        o.set_value[1] = start_up;
        o.nset = 2;
    }
    c->n = 0;
    drl_script *s = drl_script_new(&o);
    double t0 = now();
    drl_script_status st;
    if (start_up) {
        /* the example without its asserts, which hold for its own cost */
        drl_err e;
        char *text = drl_read_text(path, 1 << 20, NULL, &e);
        if (!text) {
            fprintf(stderr, "bench: %s\n", e.msg);
            exit(66);
        }
        char *cut = strstr(text, "\nprint ");
        if (cut) cut[1] = 0;
        st = drl_script_run_text(s, path, text);
        free(text);
    } else {
        st = drl_script_run_file(s, path);
    }
    double t1 = now();
    if (st != DRL_SCRIPT_OK) {
        char buf[512];
        if (drl_script_ndiags(s)) {
            drl_diag_format(drl_script_diag(s, 0), buf, sizeof buf);
            fprintf(stderr, "bench: %s: %s", path, buf);
        }
        fprintf(stderr, "bench: %s failed (%d)\n", path, (int)st);
        exit(70);
    }
    drl_script_free(s);
    return t1 - t0;
}

static const char *find(const capture *c, const char *prefix)
{
    for (int i = 0; i < c->n; i++)
        if (!strncmp(c->lines[i], prefix, strlen(prefix))) return c->lines[i];
    return NULL;
}

static double pct_lower_of(const capture *c)
{
    const char *ref = find(c, "  reference ");
    double p = NAN;
    if (ref && strstr(ref, "cost is ")) sscanf(strstr(ref, "cost is ") + 8, "%lf", &p);
    if (ref && strstr(ref, "higher")) p = -p;
    return p;
}

/* the report, without the snippet */
static void show(const capture *c)
{
    for (int i = 0; i < c->n; i++) {
        const char *l = c->lines[i];
        if (!strncmp(l, "piv ", 4) || !strncmp(l, "presets ", 8) ||
            !strncmp(l, "controller ", 11) || l[0] == '#' ||
            (!strncmp(l, "    ", 4) && l[4] != 'S' && l[4] != 'E'))
            continue;
        printf("  | %s\n", l);
    }
}

/* n bare Section 7.4 simulations, reusing one simulator */
static double bare_sims(long n)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = malloc(sizeof *sc);
    drl_err e;
    if (!sc || drl_scenario_init(sc, DRL_SEC74, &rc, &e)) exit(70);
    double t0 = now();
    for (long i = 0; i < n; i++) {
        drl_sim_reset(&sc->sim);
        if (drl_sim_run(&sc->sim, NULL, NULL, NULL, &e)) exit(70);
    }
    double t1 = now();
    free(sc);
    return t1 - t0;
}

int main(void)
{
    const char *lib = getenv("DRL_STDLIB") ? getenv("DRL_STDLIB") : "stdlib";
    capture *c = malloc(sizeof *c);
    if (!c) return 70;
    /* three rounds, interleaved with the bare simulations, best of each */
    double best_tune = 1e30, best_bare = 1e30, tune_s = 0;
    long evals = 0, sims = 0;
    for (int round = 0; round < 3; round++) {
        double w = run_script("examples/tune-7-4.drl", "1000", NULL, lib, c);
        const char *h = find(c, "tune t74: ");
        double secs = NAN;
        if (!h || !strstr(h, " evaluations (") ||
            sscanf(strstr(h, ", ") + 2, "%ld evaluations (%ld simulations) in %lf s",
                   &evals, &sims, &secs) != 3) {
            fprintf(stderr, "bench: cannot read the tune report\n");
            return 70;
        }
        double b = bare_sims(sims);
        if (w < best_tune) { best_tune = w; tune_s = secs; }
        if (b < best_bare) best_bare = b;
    }
    printf("examples/tune-7-4.drl, %ld evaluations (LN_SBPLX from Table 11's "
           "untuned gains), best of 3 rounds:\n", evals);
    show(c);
    double pct_lower = pct_lower_of(c);
    int s1721 = 1;
    for (int k = 17; k <= 21; k++) {
        char id[16];
        snprintf(id, sizeof id, "    S%d ", k);
        const char *l = find(c, id);
        if (!l || !strstr(l, "-> pass")) s1721 = 0;
    }
    printf("  tuned cost vs Table 11 hand-tuned, same cost: %.1f %% lower "
           "(target >= 20 %%): %s\n", pct_lower, pct_lower >= 20 ? "met" : "NOT met");
    printf("  S17-S21 for the tuned gains: %s\n", s1721 ? "all pass" : "NOT all pass");
    printf("  search %.2f s, whole script %.2f s (target < 10 s, one core): "
           "%.2f of the target\n", tune_s, best_tune, best_tune / 10.0);
    printf("  %ld bare Section 7.4 simulations side by side: %.2f s; search / "
           "bare = %.2f (the tuner's overhead)\n", sims, best_bare,
           tune_s / best_bare);

    /* the same search with the IAE counted from t = 0: the feed's rise from
     * rest is the same for every gain set and dilutes the difference */
    run_script("examples/tune-7-4.drl", "1000", "0 s", lib, c);
    printf("  the same, the IAE counted from t = 0 (no start-up window): %.1f %% "
           "lower than hand-tuned\n", pct_lower_of(c));

    double wr = run_script("examples/tune-robust.drl", "400", NULL, lib, c);
    printf("examples/tune-robust.drl, 400 evaluations, %.2f s:\n", wr);
    show(c);
    free(c);
    return 0;
}
