/* bench_meas.c - measured data at scale: a 1-hour, 400 Hz log (1.44
 * million samples, 12 columns) with an effect the model does not declare
 * is written as CSV, streamed back through the reader, and explained.
 * Targets: explain under 30 s on one core and under 200 MB. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "meas/drl_meas.h"
#include "thesis/drl_thesis.h"

enum { C_DEPTH = 1, C_FEED_CMD = 2, C_FEED = 3, C_RPM_CMD = 4, C_RPM = 5,
       C_ROP = 6, C_PROT = 7 };

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double peak_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

static unsigned long long rs = 99;
static double nrand(void)
{
    double u[2];
    for (int i = 0; i < 2; i++) {
        unsigned long long z = (rs += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        u[i] = (double)((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
    }
    return sqrt(-2 * log(u[0] + 1e-300)) * cos(2 * M_PI * u[1]);
}

static void model_init(drl_model *md, const drl_strata *st)
{
    drl_err e;
    drl_tf f, r;
    memset(md, 0, sizeof *md);
    drl_tf_lag1(&f, 1, 0.8, 0.1, 0.0025, &e);
    drl_tf_lag1(&r, 1, 1.0, 0.05, 0.0025, &e);
    drl_act_init_single(&md->drill.feed, &f, &e);
    drl_act_init_single(&md->drill.rot, &r, &e);
    drl_plantcfg_default(&md->drill.cfg);
    md->strata = st;
    md->mode = DRL_REPLAY_COMMANDS;
    md->d0 = 0.1;
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "build/bench_1h.csv";
    double hours = argc > 2 ? atof(argv[2]) : 1.0;
    drl_strata *st = malloc(sizeof *st);
    drl_model *md = malloc(sizeof *md);
    if (!st || !md) return 70;
    drl_thesis_bench(st);
    /* the log: commands stepping every 6 and 10 s, the drill with its
     * rpm sensor reading 0.85 of the truth */
    drl_meas g;
    memset(&g, 0, sizeof g);
    g.n = (size_t)(hours * 3600 / 0.0025);
    g.dx = 0.0025;
    static const int sig[7] = {C_FEED_CMD, C_RPM_CMD, C_DEPTH, C_FEED, C_RPM, C_PROT, C_ROP};
    for (int c = 0; c < 7; c++) {
        g.signal[c] = sig[c];
        g.v[c] = malloc(g.n * sizeof(float));
        if (!g.v[c]) return 70;
    }
    static const double feeds[] = {1200, 2000, 1500, 2600, 1000, 1800, 2300, 1400};
    static const double rpms[] = {60, 95, 75, 110, 70};
    for (size_t k = 0; k < g.n; k++) {
        double t = (double)k * g.dx;
        g.v[0][k] = (float)feeds[(int)(t / 6.0) % 8];
        g.v[1][k] = (float)rpms[(int)(t / 10.0) % 5];
    }
    g.nch = 2;
    model_init(md, st);
    md->nfx = 1;
    md->fx[0] = (drl_fx){DRL_FX_GAIN, C_RPM, {0.85}};
    float *out[DRL_NCOLS] = {0};
    for (int c = 2; c < 7; c++) out[sig[c]] = g.v[c];
    drl_err e;
    double t0 = now();
    if (drl_replay(md, &g, out, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 70;
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "bench: cannot write %s\n", path);
        return 74;
    }
    fputs("time_s,FeedCmd,RotCmd,Depth,FeedP,RPM,RotP,ROP,Aux1,Aux2,Aux3,Aux4\n", f);
    for (size_t k = 0; k < g.n; k++) {
        fprintf(f, "%.4f", (double)k * g.dx);
        for (int c = 0; c < 7; c++) {
            double v = g.v[c][k];
            if (c >= 3) v += 0.004 * (c == 3 ? 1600 : c == 4 ? 50 : c == 5 ? 1500 : 300) * nrand();
            fprintf(f, ",%.6g", v);
        }
        fprintf(f, ",%.4g,%.4g,%.4g,%.4g\n", nrand(), nrand(), nrand(), nrand());
    }
    fclose(f);
    for (int c = 0; c < 7; c++) free(g.v[c]);
    double t1 = now();
    printf("measured data: a %.0f h log at 400 Hz, %zu samples, 12 columns, written "
           "in %.1f s (%s)\n", hours, g.n, t1 - t0, path);
    double mem0 = peak_mb();

    /* the reader streams it through, keeping the 7 mapped channels */
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    snprintf(o.index, sizeof o.index, "time_s");
    static const char *const cols[7] = {"FeedCmd", "RotCmd", "Depth", "FeedP", "RPM", "RotP", "ROP"};
    for (int c = 0; c < 7; c++) drl_meas_map(&o, cols[c], sig[c], 1, 0, &e);
    drl_meas m;
    double t2 = now();
    if (drl_meas_read(&m, path, &o, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 65;
    }
    double t3 = now();
    double mem1 = peak_mb();
    printf("  read: %.2f s, %.2f M rows/s; peak memory %.0f MB (%.0f MB before "
           "reading; the series hold %.0f MB)\n", t3 - t2, (double)m.rows / (t3 - t2) / 1e6,
           mem1, mem0, (double)m.n * 7 * 4 / 1048576.0);
    /* explain it with the model as declared (no gain) */
    model_init(md, st);
    drl_explain_opts xo;
    drl_explain_default(&xo);
    drl_explain_result r;
    double t4 = now();
    if (drl_explain(md, &m, &xo, &r, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 70;
    }
    double t5 = now();
    double mem2 = peak_mb();
    printf("  explain: %.2f s (target < 30 s: %.2f of it), %d candidates, %ld model "
           "runs; peak memory %.0f MB (target < 200 MB)\n", t5 - t4, (t5 - t4) / 30.0,
           r.candidates, r.replays, mem2);
    for (int i = 0; i < r.nfx; i++)
        printf("  found %s on %s, %s = %.5g (generated 0.85)\n", drl_fx_name(r.fx[i].kind),
               drl_col_names[r.fx[i].channel], drl_fx_param(r.fx[i].kind, 0), r.fx[i].p[0]);
    for (int i = 0; i < r.nch; i++)
        printf("  %-5s rmse %.4g -> %.4g, noise floor %.4g\n", drl_col_names[r.ch[i].channel],
               r.ch[i].rmse_before, r.ch[i].rmse_after, r.ch[i].noise);
    /* the same on two threads, right after: the speed-up and the same
     * answer (each thread fits on its own copy of the model) */
    model_init(md, st);
    drl_par par = {2, NULL, NULL};
    xo.par = &par;
    drl_explain_result r2;
    double t6 = now();
    if (drl_explain(md, &m, &xo, &r2, &e)) {
        fprintf(stderr, "bench: %s\n", e.msg);
        return 70;
    }
    double t7 = now();
    int same = r2.nfx == r.nfx && r2.replays == r.replays &&
               !memcmp(r2.fx, r.fx, sizeof r.fx) && !memcmp(r2.ch, r.ch, sizeof r.ch);
    printf("  explain on 2 threads: %.2f s, %.2fx the 1-thread run (target >= 1.8x); "
           "peak memory %.0f MB; %s\n", t7 - t6, (t5 - t4) / (t7 - t6), peak_mb(),
           same ? "the same effects, parameters and figures" : "THE RESULTS DIFFER");
    drl_meas_free(&m);
    free(md);
    free(st);
    remove(path);
    return same ? 0 : 1;
}
