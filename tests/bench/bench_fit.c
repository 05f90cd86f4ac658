/* bench_fit.c - drl_fit on long logs: the time to find the layers of
 * 10,000 rows (one core), and on a generated 7,500 ft well drilled a foot
 * a row the cut in ln-ROP RMSE of the layers against one global law, in
 * sample and on held-out stretches; the real Volve log too when it is
 * there (read in place, never copied).
 *
 *   bench_fit [VOLVE.csv]
 *
 * The generated well is not drl's model: fourteen formations of 200 to
 * 900 ft, the operator's W and N set points stepped every 40 to 250 ft,
 * AR(1) noise on ln R (sd 0.2, the residual of a real log is not white),
 * 0.5 % spikes, 6 ft blends between formations and a 15 % trend within
 * each (a wearing bit). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "meas/drl_fit.h"

#include "../unit/rng.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int alloc_log(drl_depthlog *dl, size_t n)
{
    drl_err e;
    return drl_depth_alloc(dl, n, 1, 0, &e) ? -1 : 0;
}

/* a well of n rows step ft apart */
static int make_well(drl_depthlog *dl, size_t n, double step, int *nform)
{
    if (alloc_log(dl, n)) return -1;
    double top[64], a1[64], a2[64], a3[64];
    int nf = 0;
    double d = 0, len = (double)n * step;
    while (d < len && nf < 64) {
        top[nf] = d;
        a2[nf] = 0.6 + 0.6 * urand();
        a3[nf] = 0.6 + 0.5 * urand();
        /* ROP at 2000 psi, 100 rpm: 15 to 400 ft/hr, log-uniform */
        double r0 = exp(log(15.0) + (log(400.0) - log(15.0)) * urand());
        a1[nf] = r0 / (pow(2000, a2[nf]) * pow(100, a3[nf]));
        nf++;
        d += 200 + 700 * urand();
    }
    *nform = nf;
    double wset = 2000, nset = 100, nextw = 0, nextn = 0, e = 0;
    int l = 0;
    for (size_t i = 0; i < n; i++) {
        double z = (double)i * step;
        if (z >= nextw) wset = 1200 + 1600 * urand(), nextw = z + 40 + 210 * urand();
        if (z >= nextn) nset = 60 + 80 * urand(), nextn = z + 40 + 210 * urand();
        while (l + 1 < nf && z >= top[l + 1]) l++;
        double w = wset * exp(0.05 * nrand()), N = nset * exp(0.03 * nrand());
        double lr = log(a1[l]) + a2[l] * log(w) + a3[l] * log(N);
        /* blend into the next formation over its last 6 ft */
        if (l + 1 < nf && top[l + 1] - z < 6) {
            double s = 1 - (top[l + 1] - z) / 6;
            double ln = log(a1[l + 1]) + a2[l + 1] * log(w) + a3[l + 1] * log(N);
            lr = (1 - s) * lr + s * ln;
        }
        double end = l + 1 < nf ? top[l + 1] : len;
        lr += log(1 - 0.15 * (z - top[l]) / (end - top[l]));
        e = 0.8 * e + 0.6 * 0.2 * nrand(); /* AR(1), sd 0.2 */
        double r = exp(lr + e);
        if (urand() < 0.005) r *= exp(1.5 + urand());
        dl->depth[i] = (float)z;
        dl->w[i] = (float)w;
        dl->rpm[i] = (float)N;
        dl->rop[i] = (float)r;
        dl->prot[i] = (float)(14 * pow(w, 0.66) * exp(0.05 * nrand()) + 325 + 1.8443 * N);
    }
    dl->usable = n;
    return 0;
}

static void report(const char *what, const drl_fit_result *r, double secs, int truth)
{
    double cut = 100 * (1 - r->rmse_after / r->rmse_before);
    double hcut = 100 * (1 - r->holdout_after / r->holdout_before);
    printf("bench fit %s: %zu samples, %d layers", what, r->n + r->trimmed, r->nlayers);
    if (truth) printf(" (%d formations)", truth);
    printf(", %zu trimmed, %zu of %zu held out left out about a top, %.3f s\n",
           r->trimmed, r->n_ambiguous, r->n_holdout, secs);
    printf("  ln ROP rmse: global %.4f, layered %.4f: cut %.1f %%\n", r->rmse_before,
           r->rmse_after, cut);
    printf("  held out:    global %.4f, layered %.4f: cut %.1f %%; held-out / in-sample "
           "layered %.3f\n", r->holdout_before, r->holdout_after, hcut,
           r->holdout_after / r->rmse_after);
    /* the rule held-out and in-sample figures must meet to agree */
    int agree = r->holdout_after < 1.5 * r->rmse_after && hcut >= 2.0 / 3 * cut &&
                r->holdout_after <= r->holdout_before;
    printf("  %s: held-out within 1.5x of in-sample %s, held-out cut >= 2/3 of the "
           "in-sample cut %s, held-out not worse than one law %s\n",
           agree ? "agree" : "DISAGREE", r->holdout_after < 1.5 * r->rmse_after ? "yes" : "no",
           hcut >= 2.0 / 3 * cut ? "yes" : "no",
           r->holdout_after <= r->holdout_before ? "yes" : "no");
    if (getenv("BENCH_FIT_LAYERS"))
        for (int j = 0; j < r->nlayers; j++)
            printf("  layer %2d top %8.1f n %5zu a2 %6.3f [%6.3f %6.3f] a3 %6.3f [%6.3f %6.3f]"
                   " shrunk %d rmse %.3f\n", j + 1, r->layer[j].top, r->layer[j].n,
                   r->layer[j].a[2], r->layer[j].lo[2], r->layer[j].hi[2], r->layer[j].a[3],
                   r->layer[j].lo[3], r->layer[j].hi[3], r->layer[j].shrunk, r->layer[j].rmse);
    printf("  rho %.3f, %zu readings, neff %.0f, stretch %.1f ft, buffer %.1f ft, %zu off the "
           "log's W or N\n", r->rho, r->n_read, r->neff, r->stretch, r->buffer, r->n_leverage);
    printf("  outliers out: global %.4f, layered %.4f: cut %.1f %%; held out %.4f -> %.4f\n",
           r->rmse_kept_before, r->rmse_kept_after,
           100 * (1 - r->rmse_kept_after / r->rmse_kept_before), r->holdout_kept_before,
           r->holdout_kept_after);
}

static int run(const char *what, const drl_depthlog *dl, drl_fit_criterion c,
               int truth, drl_fit_result *r)
{
    drl_fit_opts o;
    drl_fit_default(&o);
    o.criterion = c;
    drl_err e;
    double t0 = now();
    if (drl_fit(dl, &o, r, &e)) {
        fprintf(stderr, "bench fit %s: %s\n", what, e.msg);
        return 1;
    }
    report(what, r, now() - t0, truth);
    return 0;
}

/* the Volve log's five columns (header names as the file has them),
 * the deepest pass kept: metric into the thesis' units, W = wob / 37.5,
 * Prot = torque / 6.25 (the drill's declared constants) */
static int read_volve(const char *path, drl_depthlog *dl)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    static const char *const want[5] = {"Measured Depth m", "Weight on Bit kkgf",
                                        "Average Surface Torque kN.m",
                                        "Rate of Penetration m/h",
                                        "Average Rotary Speed rpm"};
    int col[5] = {-1, -1, -1, -1, -1};
    char line[8192];
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    line[strcspn(line, "\r\n")] = 0;
    int k = 0;
    for (char *s = line, *p; s; s = p ? p + 1 : NULL, k++) {
        p = strchr(s, ',');
        if (p) *p = 0;
        for (int j = 0; j < 5; j++)
            if (!strcmp(s, want[j])) col[j] = k;
    }
    for (int j = 0; j < 5; j++)
        if (col[j] < 0) {
            fclose(f);
            return -1;
        }
    size_t cap = 1 << 16, n = 0;
    if (alloc_log(dl, cap)) {
        fclose(f);
        return -1;
    }
    double deepest = -INFINITY;
    while (fgets(line, sizeof line, f) && n < cap) {
        double v[5] = {NAN, NAN, NAN, NAN, NAN};
        k = 0;
        for (char *s = line, *p; s; s = p ? p + 1 : NULL, k++) {
            p = strchr(s, ',');
            for (int j = 0; j < 5; j++)
                if (k == col[j]) v[j] = *s && *s != ',' ? strtod(s, NULL) : NAN;
        }
        double d = v[0] * 3.28084;
        if (!(d > deepest)) continue; /* pull-back, reaming: not new footage */
        deepest = d;
        dl->depth[n] = (float)d;
        dl->w[n] = (float)(v[1] * 2204.62 / 37.5);
        dl->prot[n] = (float)(v[2] * 737.562 / 6.25);
        dl->rop[n] = (float)(v[3] * 3.28084);
        dl->rpm[n] = (float)v[4];
        n++;
    }
    fclose(f);
    dl->n = n;
    for (size_t i = 0; i < n; i++) dl->usable += (size_t)drl_depth_usable(dl, i);
    return 0;
}

int main(int argc, char **argv)
{
    int bad = 0, nf;
    drl_fit_result *r = malloc(sizeof *r);
    drl_depthlog dl;
    rng_state = 12345;
    if (!r || make_well(&dl, 10000, 1.0, &nf)) return 1;
    bad |= run("10000 rows (target < 5 s)", &dl, DRL_FIT_BIC, nf, r);
    drl_depth_free(&dl);
    rng_state = 7500;
    if (make_well(&dl, 7500, 1.0, &nf)) return 1;
    bad |= run("7,500 ft well, bic", &dl, DRL_FIT_BIC, nf, r);
    double cut = 1 - r->rmse_after / r->rmse_before;
    bad |= run("7,500 ft well, held-out criterion", &dl, DRL_FIT_HOLDOUT, nf, r);
    printf("bench fit: 7,500 ft layered/global ln-ROP RMSE %.3f (target <= 0.65)\n",
           1 - cut);
    drl_depth_free(&dl);
    const char *volve = argc > 1 ? argv[1] : "../shared/real-logs/usrop_a1_volve_f7.csv";
    if (read_volve(volve, &dl) == 0) {
        bad |= run("Volve F-7 (real), bic", &dl, DRL_FIT_BIC, 0, r);
        bad |= run("Volve F-7 (real), held-out criterion", &dl, DRL_FIT_HOLDOUT, 0, r);
        drl_depth_free(&dl);
    } else {
        printf("bench fit: no Volve log at %s: the real log not measured\n", volve);
    }
    free(r);
    return bad;
}
