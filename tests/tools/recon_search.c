/*
 * recon_search.c - how the reconstructed constants were chosen.
 *
 * A seeded random search, then a local refinement, over the constants the
 * thesis text lost (drl_recon), scored by the number of scorecard claims
 * that hold.  It is a development tool, not part of the build: run
 *   make recon-search
 * to repeat the search; docs/reconstruction.md records what it found and
 * why the values kept in drl_recon_default() were picked among the
 * candidates.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "thesis/drl_thesis.h"

static unsigned long long rng = 88172645463325252ULL;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
static double lu(double a, double b) { return a * pow(b / a, urand()); }
static double un(double a, double b) { return a + (b - a) * urand(); }

/* DRL_WEIGHTS="11:5,22:5" weighs claims S11 and S22 five-fold, to find
 * which claims a given one conflicts with */
static double weight[DRL_NCLAIMS];

/* claims held, plus a bounded pull toward the failing claims' bounds */
static double score(const drl_recon *rc, unsigned *mask)
{
    drl_claim c[DRL_NCLAIMS];
    drl_err e;
    if (drl_scorecard(rc, c, &e)) return -100;
    double n = 0;
    *mask = 0;
    for (int i = 0; i < DRL_NCLAIMS; i++) {
        if (c[i].pass) { n += weight[i]; *mask |= 1u << i; }
        else n += 0.5 * weight[i] * tanh(c[i].margin < -5 ? -5 : c[i].margin);
    }
    return n;
}
static int npass(unsigned m) { return __builtin_popcount(m); }

static void sample(drl_recon *r, const drl_recon *base, double spread)
{
    static const double tsv[] = {0.01, 0.02, 0.05, 0.1};
    *r = *base;
    if (spread >= 1.0) {
        r->ctl_ts = tsv[(int)(urand() * 4) % 4];
        r->k_rn = lu(0.1, 10);
        r->k_prot = lu(0.1, 10);
        r->ki_per_sample = 0; /* Simulink's discrete integrator: K Ts/(z-1) */
        r->tau_rn = lu(0.01, 1);
        r->tau_prot = lu(0.01, 1);
        r->umax = un(4500, 9000);
        r->rn_imax = un(4300, 7000);  /* must let W pass 2777 psi (0.25 ft) */
        r->pr_imax = un(3300, 4500);  /* Bankston needs ~3500 psi command */
        r->pr_imin = un(0, 2000);
        r->rn_preload = un(1500, 3000);
        r->pr_preload = un(0, 3000);
        r->aw = (drl_aw)((int)(urand() * 3) % 3);
        r->hyd_feed_tau = lu(0.5, 10);
        r->hyd_feed_delay = un(0, 2);
        r->hyd_rot_tau = lu(0.5, 10);
        r->hyd_rot_delay = un(0, 1);
        r->hyd_droop = lu(0.0005, 0.01);
        r->feed_in_air = 0;
    } else {
        double s = spread;
        r->k_rn *= exp(s * (urand() - 0.5));
        r->k_prot *= exp(s * (urand() - 0.5));
        r->tau_rn *= exp(s * (urand() - 0.5));
        r->tau_prot *= exp(s * (urand() - 0.5));
        r->umax *= exp(0.3 * s * (urand() - 0.5));
        r->rn_imax *= exp(0.3 * s * (urand() - 0.5));
        r->pr_imax *= exp(0.3 * s * (urand() - 0.5));
        r->pr_imin *= exp(0.3 * s * (urand() - 0.5));
        r->rn_preload *= exp(0.3 * s * (urand() - 0.5));
        r->pr_preload *= exp(0.3 * s * (urand() - 0.5));
        r->hyd_feed_tau *= exp(s * (urand() - 0.5));
        r->hyd_feed_delay *= exp(s * (urand() - 0.5));
        r->hyd_rot_tau *= exp(s * (urand() - 0.5));
        r->hyd_rot_delay *= exp(s * (urand() - 0.5));
        r->hyd_droop *= exp(s * (urand() - 0.5));
    }
    if (r->rn_preload < r->rn_imin) r->rn_preload = r->rn_imin;
    if (r->rn_imax < r->rn_imin) r->rn_imax = r->rn_imin;
}

static void show(const drl_recon *r, double sc, unsigned mask)
{
    printf("%2d/%d (score %.3f) fails:", npass(mask), DRL_NCLAIMS, sc);
    for (int i = 0; i < DRL_NCLAIMS; i++)
        if (!(mask & (1u << i))) printf(" S%d", i + 1);
    printf("\n  ts %g k_rn %.4g k_prot %.4g per_sample %d tau_rn %.4g "
           "tau_prot %.4g umax %.0f rn_imax %.0f pr_imin %.0f pr_imax %.0f "
           "rn_pre %.0f pr_pre %.0f aw %d air %d\n  hyd feed tau %.3g delay %.3g "
           "rot tau %.3g delay %.3g droop %.4g\n",
           r->ctl_ts, r->k_rn, r->k_prot, r->ki_per_sample, r->tau_rn,
           r->tau_prot, r->umax, r->rn_imax, r->pr_imin, r->pr_imax,
           r->rn_preload, r->pr_preload, (int)r->aw, r->feed_in_air,
           r->hyd_feed_tau,
           r->hyd_feed_delay, r->hyd_rot_tau, r->hyd_rot_delay, r->hyd_droop);
    fflush(stdout);
}

int main(int argc, char **argv)
{
    long n_global = argc > 1 ? atol(argv[1]) : 4000;
    long n_local = argc > 2 ? atol(argv[2]) : 2000;
    if (argc > 3) rng = strtoull(argv[3], NULL, 10);
    for (int i = 0; i < DRL_NCLAIMS; i++) weight[i] = 1;
    const char *w = getenv("DRL_WEIGHTS");
    while (w && *w) {
        int id;
        double v;
        int used;
        if (sscanf(w, "%d:%lf%n", &id, &v, &used) != 2) break;
        if (id >= 1 && id <= DRL_NCLAIMS) weight[id - 1] = v;
        w += used;
        if (*w == ',') w++;
    }
    drl_recon base, best, r;
    drl_recon_default(&base);
    unsigned mask, bmask;
    double bn = score(&base, &bmask);
    best = base;
    show(&best, bn, bmask);
    for (long i = 0; i < n_global; i++) {
        sample(&r, &base, 1.0);
        double n = score(&r, &mask);
        if (n > bn) { bn = n; best = r; bmask = mask; show(&best, bn, bmask); }
    }
    for (long i = 0; i < n_local; i++) {
        sample(&r, &best, i < n_local / 2 ? 0.8 : 0.3);
        double n = score(&r, &mask);
        if (n >= bn) {
            if (npass(mask) > npass(bmask)) show(&r, n, mask);
            bn = n; best = r; bmask = mask;
        }
    }
    printf("best:\n");
    show(&best, bn, bmask);
    return 0;
}
