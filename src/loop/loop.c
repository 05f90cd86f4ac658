/* loop.c - a feed loop linearised at its operating point, its frequency
 * response and its margins (drl_loop.h says what the loop is) */
#include <complex.h>
#include <math.h>
#include <string.h>

#include "loop/drl_loop.h"

/* the model the actuator settles on when its output holds at w0: the
 * one whose steady state (u0 = w0 / gain) picks it again */
static const drl_tf *model_in_force(const drl_act *a, double w0, int *up)
{
    *up = 1;
    if (a->kind == DRL_ACT_SINGLE) return &a->up;
    for (int pass = 0; pass < 2; pass++) {
        const drl_tf *m = pass ? &a->down : &a->up;
        double g = drl_tf_dcgain(m);
        if (!(fabs(g) > 0)) continue;
        double alpha = w0 / g - w0;
        if (fabs(alpha) < a->deadband) alpha = 0;
        int picks_up = alpha > 0 ? 1 : alpha < 0 ? 0 : a->zero_picks_up;
        if (picks_up == !pass) {
            *up = !pass;
            return m;
        }
    }
    return &a->up; /* neither settles on itself: the increase model */
}

static double measured(const drl_drill *d, const drl_rock *r, double w, double n,
                       drl_loop_kind k)
{
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    drl_plant_eval(&d->cfg, r, w, n, &s);
    return k == DRL_LOOP_RN ? s.rn : s.prot;
}

double drl_loop_nact(const drl_drill *d, const drl_rock *r, double w0, double n)
{
    if (d->cfg.droop == 0) return n;
    /* Prot at the speed the bit turns at: the plant without its droop */
    drl_plantcfg c = d->cfg;
    c.droop = 0;
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    drl_plant_eval(&c, r, w0, n, &s);
    return n + d->cfg.droop * s.prot;
}

drl_status drl_loop_at(drl_loop *l, drl_loop_kind k, const drl_drill *d,
                       const drl_rock *r, double w0, double n0,
                       const drl_pivcfg *piv, drl_err *err)
{
    memset(l, 0, sizeof *l);
    if (!(w0 > 0) || !isfinite(w0) || !(n0 > 0) || !isfinite(n0))
        return drl_err_set(err, DRL_EINVAL, "loop: the operating point needs a "
                           "feed pressure and an rpm above zero (got %g psi, %g rpm)",
                           w0, n0);
    l->piv = *piv;
    l->act = *model_in_force(&d->feed, w0, &l->uses_up);
    double hold = piv->ts / l->act.ts;
    if (!(hold >= 1 - 1e-9) || fabs(hold - floor(hold + 0.5)) > 1e-6 * hold)
        return drl_err_set(err, DRL_EINVAL, "loop: the controller period %g s is "
                           "not a whole number of actuator samples (%g s)", piv->ts,
                           l->act.ts);
    l->hold = (int)floor(hold + 0.5);
    /* the controller reads the plant as the actuator's last sample left
     * it, and moves the actuator in the same step: one actuator sample */
    l->meas_delay = l->act.ts;
    /* the plant is static at the operating point: a central difference
     * of a step small against w0 but far above rounding */
    double h = 1e-4 * w0;
    double yp = measured(d, r, w0 + h, n0, k), ym = measured(d, r, w0 - h, n0, k);
    l->slope = (yp - ym) / (2 * h);
    if (!isfinite(l->slope) || l->slope == 0)
        return drl_err_set(err, DRL_EINVAL, "loop: %s does not move with the feed "
                           "pressure at %g psi, %g rpm (slope %g): no loop to close",
                           k == DRL_LOOP_RN ? "R/N" : "Prot", w0, n0, l->slope);
    return DRL_OK;
}

static double complex lfreq(const drl_loop *l, double hz)
{
    const drl_pivcfg *c = &l->piv;
    double w = 2 * M_PI * hz;
    double complex zc = cexp(-I * w * c->ts); /* z^-1 at the controller rate */
    double ti = c->ki_per_sample ? 1.0 : c->ts;
    double complex cpi = c->k * (c->kp + c->ki * ti / (1.0 - zc));
    double a = c->tau > 0 ? exp(-c->ts / c->tau) : 0.0;
    double complex f = (1.0 - a) / (1.0 - a * zc);
    double complex v = c->kv * (1.0 - zc) / c->ts * f;
    /* the actuator at its own rate, the hold's mean over its samples */
    double tp = l->act.ts;
    double gr, gi;
    drl_tf_freq(&l->act, hz, &gr, &gi);
    double complex g = gr + I * gi;
    double complex zp = cexp(-I * w * tp), hold = 0, p = 1;
    for (int i = 0; i < l->hold; i++, p *= zp) hold += p;
    hold /= l->hold;
    double complex plant = l->slope * g * hold * cexp(-I * w * l->meas_delay);
    return (cpi + v) * plant;
}

void drl_loop_freq(const drl_loop *l, double hz, double *re, double *im)
{
    double complex L = lfreq(l, hz);
    *re = creal(L);
    *im = cimag(L);
}

/* The linear closed loop kicked at the controller's output: stable when
 * the kick's response dies to a thousandth of its peak over the last
 * tenth of 400 s (or of 20 000 controller samples), the slowest thesis
 * lags being seconds. */
static int closed_loop_stable(const drl_loop *l)
{
    drl_lti act;
    if (drl_lti_init(&act, &l->act, NULL)) return 0;
    drl_lti_reset(&act, 0);
    const drl_pivcfg *c = &l->piv;
    double ti = c->ki_per_sample ? 1.0 : c->ts;
    double a = c->tau > 0 ? exp(-c->ts / c->tau) : 0.0;
    long n = (long)(400.0 / c->ts);
    if (n > 20000) n = 20000;
    double integ = 0, yf = 0, yf_prev = 0, y = 0, u = 0, peak = 0, tail = 0;
    int dsteps = (int)floor(l->meas_delay / l->act.ts + 0.5);
    double ybuf[64] = {0};
    int nd = dsteps < 63 ? dsteps : 63;
    for (long k = 0; k < n; k++) {
        double e = -y;
        integ += c->k * c->ki * ti * e;
        yf_prev = yf;
        yf = a * yf + (1 - a) * y;
        u = c->k * c->kp * e + integ - c->kv * (yf - yf_prev) / c->ts;
        if (k == 0) u += 1.0;
        for (int i = 0; i < l->hold; i++) {
            double w = drl_lti_step(&act, u);
            /* the measurement lags the actuator by the plant's step */
            for (int j = nd; j > 0; j--) ybuf[j] = ybuf[j - 1];
            ybuf[0] = l->slope * w;
        }
        y = ybuf[nd];
        double m = fabs(u) + fabs(y);
        if (!isfinite(m)) return 0;
        if (m > peak) peak = m;
        if (k >= n - n / 10 && m > tail) tail = m;
    }
    return tail < 1e-3 * peak;
}

static double mag(const drl_loop *l, double f) { return cabs(lfreq(l, f)); }

drl_status drl_loop_margins(const drl_loop *l, drl_margins *m, drl_err *err)
{
    if (!(l->piv.ts > 0) || l->hold < 1 || !(l->act.ts > 0))
        return drl_err_set(err, DRL_EINVAL, "loop: not set up (drl_loop_at)");
    m->gm_db = m->pm_deg = m->dm = INFINITY;
    m->f180 = m->fc = m->bw = NAN;
    m->ms = 0;
    m->fms = NAN;
    const int N = 6000;
    double f0 = 1e-4, f1 = 0.5 / l->piv.ts * 0.999;
    double lr = log(f1 / f0) / (N - 1);
    double fp = f0, ph_prev = 0, turn = 0, lm_prev = 0;
    double t_ref = NAN;
    for (int i = 0; i < N; i++) {
        double f = f0 * exp(lr * i);
        double complex L = lfreq(l, f);
        double lm = log(cabs(L));
        double ph = carg(L) + turn;
        if (i) {
            /* unwrapped: the grid is fine enough that a jump past half a
             * turn is the wrap */
            if (ph - ph_prev > M_PI) turn -= 2 * M_PI, ph -= 2 * M_PI;
            if (ph - ph_prev < -M_PI) turn += 2 * M_PI, ph += 2 * M_PI;
        }
        double s = 1.0 / cabs(1.0 + L), t = cabs(L / (1.0 + L));
        if (s > m->ms) {
            m->ms = s;
            m->fms = f;
        }
        if (i == 0) t_ref = t;
        else if (isnan(m->bw) && t < t_ref / sqrt(2.0)) {
            double lo = fp, hi = f;
            for (int b = 0; b < 50; b++) {
                double mid = sqrt(lo * hi), tm = cabs(lfreq(l, mid) / (1.0 + lfreq(l, mid)));
                if (tm < t_ref / sqrt(2.0)) hi = mid; else lo = mid;
            }
            m->bw = sqrt(lo * hi);
        }
        if (i && (lm_prev > 0) != (lm > 0)) { /* a gain crossover */
            double lo = fp, hi = f;
            for (int b = 0; b < 50; b++) {
                double mid = sqrt(lo * hi);
                if ((log(mag(l, mid)) > 0) == (lm_prev > 0)) lo = mid; else hi = mid;
            }
            double fc = sqrt(lo * hi);
            /* the phase there, on the unwrapped branch of this step */
            double pc = carg(lfreq(l, fc)) + turn;
            while (pc - ph > M_PI) pc -= 2 * M_PI;
            while (pc - ph < -M_PI) pc += 2 * M_PI;
            double pm = remainder(pc + M_PI, 2 * M_PI); /* in (-pi, pi] */
            double pmd = pm * 180 / M_PI;
            if (pmd < m->pm_deg) {
                m->pm_deg = pmd;
                m->fc = fc;
            }
            double dm = pm > 0 ? pm / (2 * M_PI * fc) : 0;
            if (dm < m->dm) m->dm = dm;
        }
        if (i) { /* a phase crossover: the phase passes -180 (mod 360) */
            double k0 = floor((ph_prev + M_PI) / (2 * M_PI)),
                   k1 = floor((ph + M_PI) / (2 * M_PI));
            if (k0 != k1) {
                double target = (k0 > k1 ? k0 : k1) * 2 * M_PI - M_PI;
                double lo = fp, hi = f, plo = ph_prev;
                for (int b = 0; b < 50; b++) {
                    double mid = sqrt(lo * hi);
                    double pmid = carg(lfreq(l, mid));
                    while (pmid - plo > M_PI) pmid -= 2 * M_PI;
                    while (pmid - plo < -M_PI) pmid += 2 * M_PI;
                    if ((pmid > target) == (plo > target)) lo = mid, plo = pmid;
                    else hi = mid;
                }
                double f180 = sqrt(lo * hi);
                double gm = -20 * log10(mag(l, f180));
                if (gm < m->gm_db) {
                    m->gm_db = gm;
                    m->f180 = f180;
                }
            }
        }
        fp = f;
        ph_prev = ph;
        lm_prev = lm;
    }
    /* the peak of |S|, refined between its grid neighbours */
    if (isfinite(m->fms)) {
        double lo = m->fms * exp(-lr), hi = m->fms * exp(lr);
        for (int b = 0; b < 60; b++) {
            double a1 = lo * pow(hi / lo, 1.0 / 3), a2 = lo * pow(hi / lo, 2.0 / 3);
            double s1 = 1.0 / cabs(1.0 + lfreq(l, a1)), s2 = 1.0 / cabs(1.0 + lfreq(l, a2));
            if (s1 < s2) lo = a1; else hi = a2;
        }
        double fm = sqrt(lo * hi), sm = 1.0 / cabs(1.0 + lfreq(l, fm));
        if (sm > m->ms) {
            m->ms = sm;
            m->fms = fm;
        }
    }
    m->stable = closed_loop_stable(l);
    return DRL_OK;
}
