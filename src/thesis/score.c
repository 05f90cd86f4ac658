/* score.c - the thesis scorecard: each published outcome as a check */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "thesis/drl_thesis.h"

enum { C_T = 0, C_DEPTH = 1, C_FEED = 3, C_RPM = 5, C_ROP = 6, C_PROT = 7,
       C_RN = 8, C_MODE = 9 };

static const char *const claim_text[DRL_NCLAIMS] = {
    "7.1 rop is 0 before 18 s and below 5 % of its peak by 200 s",
    "7.1 zone-mean rop within 5 % of 0.029 W^0.614 N^1.028",
    "7.1 zone-mean rpm falls zone to zone, below 60 in zones 2-4",
    "7.1 zone-mean rop rises zone to zone",
    "7.2 mode 1 over the Bankston Fork and Brereton tails",
    "7.2 mode 0 over the three middle tails",
    "7.2 tail-mean prot 2800 +/- 60 psi in the mode-1 tails",
    "7.2 tail-mean rn 0.50 +/- 0.03 in/rev in the mode-0 tails",
    "7.2 after 0.5 ft, rn > 0.6 only between 0.9 and 1.4 ft",
    "7.2 tail-mean rpm lower in mode-1 tails than in mode-0 tails",
    "7.3 peak rn in 0.9-1.4 ft is 0.75-1.0 in/rev",
    "7.3 peak feed in 0.9-1.5 ft >= 1.3 x Sandy Shale tail-mean feed",
    "7.3 tail-mean prot 2800 +/- 60 psi in the limestone tails",
    "7.3 tail-mean rn 0.50 +/- 0.03 in/rev in the middle tails",
    "7.3 tail-mean rpm within 100-112",
    "7.3 every middle tail's mean rop exceeds both limestone tails'",
    "7.4 first switch to mode 1 at 0.15-0.40 ft, a later one at 3.95-4.30 ft",
    "7.4 prot never exceeds 3300 psi",
    "7.4 feed stays below 3000 psi",
    "7.4 tail-mean prot 2800 +/- 60 psi in the limestone tails",
    "7.4 peak rn (0.9-1.4 ft) 0.6-0.8; rn <= 0.55 over 1.5-4.0 ft; middle "
    "tail means 0.50 +/- 0.02",
    "7.4 peak rn near 1 ft >= 0.1 below 7.3's; less time above 0.55 after "
    "1 ft than 7.3",
    "7.2 feed reaches equilibrium in every layer",
    "7.3 feed reaches equilibrium in every layer",
    "7.4 feed reaches equilibrium in every layer",
};


static drl_window dw(double a, double b) { return (drl_window){C_DEPTH, a, b}; }
static drl_window tw(double a, double b) { return (drl_window){C_T, a, b}; }

static double tail_mean(const drl_rec *r, int col, int tail)
{
    return drl_q_mean(r, col, dw(drl_thesis_tails[tail][0],
                                 drl_thesis_tails[tail][1]));
}

/* margin: how far inside (> 0) or outside (< 0) the claim's bounds the
 * result lies, in units of the claim's own tolerance; NaN counts as -10 */
static void set(drl_claim *c, int pass, double margin, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void set(drl_claim *c, int pass, double margin, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->got, sizeof c->got, fmt, ap);
    va_end(ap);
    c->pass = pass;
    c->margin = isnan(margin) ? -10.0 : margin;
}

static double mn2(double a, double b) { return isnan(a) || a < b ? a : b; }
/* margin of |x - target| <= tol */
static double band(double x, double target, double tol)
{
    return (tol - fabs(x - target)) / tol;
}

/* "reaches equilibrium in all 5 rock layers ... quickly and with great
 * stability" (Sections 7.3.2, 7.4.2): over each layer's tail, feed moves by
 * less than 5 % of its mean.  Tail means alone would pass a loop that
 * limit-cycles. */
static void score_eq(const drl_rec *r, drl_claim *c)
{
    double worst = 0;
    int at = 0;
    for (int i = 0; i < 5; i++) {
        drl_window w = dw(drl_thesis_tails[i][0], drl_thesis_tails[i][1]);
        double m = drl_q_mean(r, C_FEED, w);
        double pp = drl_q_max(r, C_FEED, w) - drl_q_min(r, C_FEED, w);
        double rel = m > 0 ? pp / m : INFINITY;
        if (!(rel <= worst)) { worst = rel; at = i; }
    }
    set(c, worst < 0.05, (0.05 - worst) / 0.05,
        "largest feed swing %.1f %% of its mean, in the %.1f-%.1f ft tail",
        100 * worst, drl_thesis_tails[at][0], drl_thesis_tails[at][1]);
}

/* tail-mean prot of both limestone tails within 2800 +/- 60 psi */
static void prot_tails(const drl_rec *r, drl_claim *c)
{
    double p0 = tail_mean(r, C_PROT, 0), p4 = tail_mean(r, C_PROT, 4);
    set(c, fabs(p0 - 2800) <= 60 && fabs(p4 - 2800) <= 60,
        mn2(band(p0, 2800, 60), band(p4, 2800, 60)),
        "tail prot %.0f, %.0f psi", p0, p4);
}

/* margin of the three middle tails' mean rn within 0.5 +/- tol, and their
 * values into got */
static double rn_tails(const drl_rec *r, double tol, char *got, size_t n)
{
    double v[3], m = INFINITY;
    for (int i = 0; i < 3; i++) {
        v[i] = tail_mean(r, C_RN, 1 + i);
        m = mn2(m, band(v[i], 0.5, tol));
    }
    snprintf(got, n, "tails %.3f %.3f %.3f in/rev", v[0], v[1], v[2]);
    return m;
}

static const int limestone[2] = {0, 4}, middle[3] = {1, 2, 3};

static void score71(const drl_rec *r, drl_claim *c)
{
    double peak = drl_q_max(r, C_ROP, tw(0, 1e9));
    double early = drl_q_max(r, C_ROP, tw(0, 17.999));
    double late = drl_q_max(r, C_ROP, tw(200, 1e9));
    set(&c[0], early == 0.0 && late < 0.05 * peak,
        early == 0.0 ? (0.05 * peak - late) / (0.05 * peak) : -1.0,
        "max rop before 18 s %.3g, after 200 s %.3g ft/hr (%.2f%% of peak %.1f)",
        early, late, 100 * late / peak, peak);
    static const double z[5] = {18, 63, 100, 145, 170};
    double rop[4], rpm[4];
    int ok2 = 1;
    double m2 = INFINITY, m3 = INFINITY, m4 = INFINITY;
    char buf[160] = "";
    for (int i = 0; i < 4; i++) {
        drl_window w = tw(0.5 * (z[i] + z[i + 1]), z[i + 1] - 1e-9);
        rop[i] = drl_q_mean(r, C_ROP, w);
        rpm[i] = drl_q_mean(r, C_RPM, w);
        double wm = drl_q_mean(r, C_FEED, w);
        double law = 0.029 * pow(wm, 0.614) * pow(rpm[i], 1.028);
        double dev = 100 * (rop[i] - law) / law;
        if (!(fabs(dev) <= 5)) ok2 = 0;
        m2 = mn2(m2, (5 - fabs(dev)) / 5);
        size_t l = strlen(buf);
        snprintf(buf + l, sizeof buf - l, "%sz%d %+.2f%%", i ? ", " : "",
                 i + 1, dev);
    }
    set(&c[1], ok2, m2, "%s", buf);
    int ok3 = rpm[1] < 60 && rpm[2] < 60 && rpm[3] < 60;
    int ok4 = 1;
    for (int i = 1; i < 4; i++) {
        if (!(rpm[i] < rpm[i - 1])) ok3 = 0;
        if (!(rop[i] > rop[i - 1])) ok4 = 0;
        m3 = mn2(m3, mn2(rpm[i - 1] - rpm[i], 60 - rpm[i]) / 0.5);
        m4 = mn2(m4, (rop[i] - rop[i - 1]) / rop[i - 1]);
    }
    set(&c[2], ok3, m3, "zone rpm %.2f %.2f %.2f %.2f", rpm[0], rpm[1], rpm[2],
        rpm[3]);
    set(&c[3], ok4, m4, "zone rop %.1f %.1f %.1f %.1f ft/hr", rop[0], rop[1],
        rop[2], rop[3]);
}

static void score72(const drl_rec *r, drl_claim *c)
{
    double mmin = 1, mmax = 0, mode_lim = 0, mode_mid = 0;
    for (int i = 0; i < 2; i++) {
        const double *t = drl_thesis_tails[limestone[i]];
        double m = drl_q_min(r, C_MODE, dw(t[0], t[1]));
        if (m < mmin) mmin = m;
        mode_lim += 0.5 * drl_q_mean(r, C_MODE, dw(t[0], t[1]));
    }
    for (int i = 0; i < 3; i++) {
        const double *t = drl_thesis_tails[middle[i]];
        double m = drl_q_max(r, C_MODE, dw(t[0], t[1]));
        if (m > mmax) mmax = m;
        mode_mid += drl_q_mean(r, C_MODE, dw(t[0], t[1])) / 3;
    }
    set(&c[4], mmin == 1, mode_lim - 1.0, "lowest mode in the limestone tails %g", mmin);
    set(&c[5], mmax == 0, -mode_mid, "highest mode in the middle tails %g", mmax);
    prot_tails(r, &c[6]);
    char got[80];
    double m = rn_tails(r, 0.03, got, sizeof got);
    set(&c[7], m >= 0, m, "%s", got);
    double a = drl_q_max(r, C_RN, dw(0.5, 0.9 - 1e-9));
    double b = drl_q_max(r, C_RN, dw(1.4 + 1e-9, 5.0));
    set(&c[8], a <= 0.6 && b <= 0.6, (0.6 - fmax(a, b)) / 0.1,
        "max rn 0.5-0.9 ft %.3f, 1.4-5 ft %.3f", a, b);
    double hi = fmax(tail_mean(r, C_RPM, 0), tail_mean(r, C_RPM, 4));
    double lo = fmin(fmin(tail_mean(r, C_RPM, 1), tail_mean(r, C_RPM, 2)),
                     tail_mean(r, C_RPM, 3));
    set(&c[9], hi < lo, (lo - hi) / 1.0, "highest mode-1 tail rpm %.2f, lowest mode-0 %.2f",
        hi, lo);
}

static void score73(const drl_rec *r, drl_claim *c)
{
    double pk = drl_q_max(r, C_RN, dw(0.9, 1.4));
    set(&c[10], pk >= 0.75 && pk <= 1.0, mn2(pk - 0.75, 1.0 - pk) / 0.1,
        "peak rn %.3f in/rev", pk);
    double pf = drl_q_max(r, C_FEED, dw(0.9, 1.5));
    double ss = tail_mean(r, C_FEED, 1);
    set(&c[11], pf >= 1.3 * ss, (pf / ss - 1.3) / 0.3, "peak feed %.0f psi = %.2f x tail %.0f", pf,
        pf / ss, ss);
    prot_tails(r, &c[12]);
    char got[80];
    double m = rn_tails(r, 0.03, got, sizeof got);
    set(&c[13], m >= 0, m, "%s", got);
    double mn = 1e9, mx = -1e9;
    for (int i = 0; i < 5; i++) {
        double v = tail_mean(r, C_RPM, i);
        mn = fmin(mn, v);
        mx = fmax(mx, v);
    }
    set(&c[14], mn >= 100 && mx <= 112, mn2(mn - 100, 112 - mx) / 5, "tail rpm %.2f to %.2f", mn, mx);
    double lim = fmax(tail_mean(r, C_ROP, 0), tail_mean(r, C_ROP, 4));
    double mid = fmin(fmin(tail_mean(r, C_ROP, 1), tail_mean(r, C_ROP, 2)),
                      tail_mean(r, C_ROP, 3));
    set(&c[15], mid > lim, (mid - lim) / lim, "slowest middle tail %.1f, fastest limestone %.1f "
        "ft/hr", mid, lim);
}

static void score74(const drl_rec *r, const drl_rec *r73, drl_claim *c)
{
    double first = drl_q_first_cross(r, C_MODE, 1, C_DEPTH, 0);
    double later = drl_q_first_cross(r, C_MODE, 1, C_DEPTH, 3.0);
    set(&c[16], first >= 0.15 && first <= 0.40 && later >= 3.95 &&
                    later <= 4.30,
        mn2(mn2(first - 0.15, 0.40 - first), mn2(later - 3.95, 4.30 - later)) /
            0.1,
        "switches to mode 1 at %.3f ft and %.3f ft", first, later);
    double pmax = drl_q_max(r, C_PROT, tw(0, 1e9));
    set(&c[17], pmax <= 3300, (3300 - pmax) / 100, "max prot %.0f psi", pmax);
    double fmx = drl_q_max(r, C_FEED, tw(0, 1e9));
    set(&c[18], fmx < 3000, (3000 - fmx) / 100, "max feed %.0f psi", fmx);
    prot_tails(r, &c[19]);
    double pk = drl_q_max(r, C_RN, dw(0.9, 1.4));
    double mid = drl_q_max(r, C_RN, dw(1.5, 4.0));
    char got[80];
    double mt = rn_tails(r, 0.02, got, sizeof got);
    set(&c[20], pk >= 0.6 && pk <= 0.8 && mid <= 0.55 && mt >= 0,
        mn2(mn2(mn2(pk - 0.6, 0.8 - pk) / 0.1, (0.55 - mid) / 0.05), mt),
        "peak %.3f, max 1.5-4 ft %.3f, %s", pk, mid, got);
    double pk73 = drl_q_max(r73, C_RN, dw(0.9, 1.4));
    double ta = drl_q_time_above(r, C_RN, 0.55, dw(1.0, 5.0));
    double ta73 = drl_q_time_above(r73, C_RN, 0.55, dw(1.0, 5.0));
    set(&c[21], pk <= pk73 - 0.1 && ta < ta73,
        mn2((pk73 - 0.1 - pk) / 0.05, (ta73 - ta) / fmax(ta73, 0.1)),
        "peak %.3f vs 7.3 %.3f; above 0.55 for %.2f s vs %.2f s", pk, pk73,
        ta, ta73);
}

/* the claims the reconstruction cannot meet, and why (docs/
 * reconstruction.md): the one list, which drl scorecard and the
 * scorecard tests read through drl_claim.known */
static const struct { const char *id, *why; } known_fail[] = {
    {"S11",
     "the 7.3 peak is 0.748 in/rev, set by the faithful up/down feed switch: "
     "the command drop at 1 ft picks the decrease model, whose parallel "
     "output (0.715 x the Bankston Fork command) is 2500 psi, and R/N in "
     "Sandy Shale at 2500 psi is 0.748.  Windup on top of that needs an "
     "overall K below ~2, and then the Sandy Shale and limestone tails "
     "(S13, S14) no longer settle; see docs/reconstruction.md"},
    {"S22",
     "the same switch jump sets the 7.4 peak at 0.748, so 7.3 would need "
     "0.85, and no K (0.5-8) or feed limit (4600-10000 psi) tried takes it "
     "above 0.82; with K = 8 the untuned loop also recovers as fast as the "
     "tuned one (1.19 s above 0.55 in 7.4, 0.90 s in 7.3)"},
    {"E72",
     "the untuned Prot loop on the hydraulic drill is still settling from "
     "the 4 ft switch in the 4.6-5.0 ft tail (feed swing 9.6 %, limit 5 %); "
     "a Prot integrator limit of 3600 psi or a droop of 0.01 rpm/psi would "
     "pass it, but the first fits the bench and the second is no longer "
     "the 'slight droop' of Section 6.4"},
};

static const char *known_reason(const char *id)
{
    for (size_t i = 0; i < sizeof known_fail / sizeof known_fail[0]; i++)
        if (strcmp(known_fail[i].id, id) == 0) return known_fail[i].why;
    return NULL;
}

drl_status drl_scorecard(const drl_recon *rc, drl_claim out[DRL_NCLAIMS],
                         drl_err *err)
{
    for (int i = 0; i < DRL_NCLAIMS; i++) {
        static const char *const ids[DRL_NCLAIMS] = {
            "S1", "S2", "S3", "S4", "S5", "S6", "S7", "S8", "S9", "S10", "S11",
            "S12", "S13", "S14", "S15", "S16", "S17", "S18", "S19", "S20",
            "S21", "S22", "E72", "E73", "E74"};
        out[i].id = ids[i];
        out[i].claim = claim_text[i];
        out[i].known = known_reason(ids[i]);
        out[i].pass = 0;
        out[i].margin = -10;
        snprintf(out[i].got, sizeof out[i].got, "not run");
    }
    drl_scenario *sc = malloc(sizeof *sc);
    if (!sc) return drl_err_set(err, DRL_ENOMEM, "scorecard: out of memory");
    drl_rec rec[4] = {{0}, {0}, {0}, {0}};
    drl_status st = DRL_OK;
    for (int s = 0; s < 4 && !st; s++) {
        st = drl_scenario_init(sc, (drl_section)s, rc, err);
        if (!st) st = drl_scenario_run(sc, &rec[s], NULL, NULL, err);
    }
    if (!st) {
        score71(&rec[0], out);
        score72(&rec[1], out);
        score73(&rec[2], out);
        score74(&rec[3], &rec[2], out);
        for (int i = 0; i < 3; i++) score_eq(&rec[1 + i], &out[22 + i]);
    }
    for (int s = 0; s < 4; s++) drl_rec_free(&rec[s]);
    free(sc);
    return st;
}

drl_status drl_scorecard74(const drl_recon *rc, const drl_pivcfg *rn,
                           const drl_pivcfg *prot, const drl_presets *p,
                           drl_logic logic, int bumpless,
                           drl_claim out[DRL_NCLAIMS74], drl_err *err)
{
    static const int pick[DRL_NCLAIMS74] = {16, 17, 18, 19, 20, 21, 24};
    drl_claim all[DRL_NCLAIMS];
    drl_scenario *sc = malloc(sizeof *sc);
    if (!sc) return drl_err_set(err, DRL_ENOMEM, "scorecard: out of memory");
    drl_rec r73 = {0}, r74 = {0};
    drl_status st = drl_scenario_init(sc, DRL_SEC73, rc, err);
    if (!st) st = drl_scenario_run(sc, &r73, NULL, NULL, err);
    if (!st) st = drl_scenario_init(sc, DRL_SEC74, rc, err);
    /* the Section 7.4 set-up with this controller in place of Table 11's */
    if (!st) st = drl_ctl_init(&sc->ctl, rn, prot, p, logic, bumpless, err);
    if (!st) st = drl_sim_init(&sc->sim, &sc->sim.cfg, &sc->sim.drill,
                               &sc->strata, &sc->ctl, NULL, NULL, err);
    if (!st) st = drl_scenario_run(sc, &r74, NULL, NULL, err);
    if (!st) {
        for (int i = 0; i < DRL_NCLAIMS; i++) all[i].got[0] = 0;
        score74(&r74, &r73, all);
        score_eq(&r74, &all[24]);
        static const char *const ids[DRL_NCLAIMS74] = {"S17", "S18", "S19",
                                                       "S20", "S21", "S22",
                                                       "E74"};
        for (int i = 0; i < DRL_NCLAIMS74; i++) {
            out[i] = all[pick[i]];
            out[i].id = ids[i];
            out[i].claim = claim_text[pick[i]];
            /* another controller's claims: none is expected to fail */
            out[i].known = NULL;
        }
    }
    drl_rec_free(&r73);
    drl_rec_free(&r74);
    free(sc);
    return st;
}
