/* tf.c - discrete transfer functions, ZOH discretisation, step info */
#include <complex.h>
#include <math.h>
#include <string.h>

#include "drl.h"

#define HMASK (DRL_HIST_N - 1)

static int finite_all(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

drl_status drl_tf_init(drl_tf *tf, const double *num, int nnum,
                       const double *den, int nden, int delay, double ts,
                       drl_err *err)
{
    if (nnum < 1 || nnum > DRL_TF_MAXORD + 1)
        return drl_err_set(err, DRL_EINVAL,
                           "numerator: expected 1 to %d coefficients, got %d",
                           DRL_TF_MAXORD + 1, nnum);
    if (nden < 1 || nden > DRL_TF_MAXORD + 1)
        return drl_err_set(err, DRL_EINVAL,
                           "denominator: expected 1 to %d coefficients, got %d",
                           DRL_TF_MAXORD + 1, nden);
    if (!finite_all(num, nnum))
        return drl_err_set(err, DRL_EINVAL,
                           "numerator: coefficients must be finite numbers");
    if (!finite_all(den, nden))
        return drl_err_set(err, DRL_EINVAL,
                           "denominator: coefficients must be finite numbers");
    if (den[0] == 0.0)
        return drl_err_set(err, DRL_EINVAL,
                           "denominator: leading coefficient must not be zero");
    if (!(ts > 0.0) || !isfinite(ts))
        return drl_err_set(err, DRL_EINVAL,
                           "sample time: must be positive, got %g", ts);
    if (delay < 0 || delay > DRL_DELAY_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "delay: must be 0 to %d samples, got %d",
                           DRL_DELAY_MAX, delay);
    memset(tf, 0, sizeof *tf);
    tf->nb = nnum;
    tf->na = nden;
    for (int i = 0; i < nnum; i++) tf->b[i] = num[i] / den[0];
    for (int i = 0; i < nden; i++) tf->a[i] = den[i] / den[0];
    tf->delay = delay;
    tf->ts = ts;
    return DRL_OK;
}

/* what every continuous lag needs: a finite gain, a delay >= 0, ts > 0 */
static drl_status lag_check(double k, double theta, double ts, drl_err *err)
{
    if (!isfinite(k))
        return drl_err_set(err, DRL_EINVAL, "gain: must be finite");
    if (!(theta >= 0.0) || !isfinite(theta))
        return drl_err_set(err, DRL_EINVAL,
                           "delay: must be zero or positive, got %g s", theta);
    if (!(ts > 0.0) || !isfinite(ts))
        return drl_err_set(err, DRL_EINVAL,
                           "sample time: must be positive, got %g", ts);
    return DRL_OK;
}

drl_status drl_tf_lag1(drl_tf *tf, double k, double tau, double theta,
                       double ts, drl_err *err)
{
    if (!(tau > 0.0) || !isfinite(tau))
        return drl_err_set(err, DRL_EINVAL,
                           "time constant: must be positive, got %g", tau);
    drl_status st = lag_check(k, theta, ts, err);
    if (st) return st;
    /* theta = n ts + f: the fraction f splits the ZOH step between two
     * input samples (modified z-transform), so no delay is rounded away */
    double whole = floor(theta / ts + 1e-9);
    if (whole > DRL_DELAY_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "delay: %g s is more than %d samples of %g s",
                           theta, DRL_DELAY_MAX, ts);
    double f = theta - whole * ts;
    if (f < 0) f = 0;
    double a = exp(-ts / tau);
    double g = exp(-(ts - f) / tau);
    double num[3] = {0.0, k * (1.0 - g), k * (g - a)};
    double den[2] = {1.0, -a};
    return drl_tf_init(tf, num, f > 1e-12 ? 3 : 2, den, 2, (int)whole, ts,
                       err);
}

/* exp(M) for a small square matrix: scaling and squaring with Taylor */
static void expm3(double m[3][3], double out[3][3])
{
    double norm = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) norm += fabs(m[i][j]);
    int s = 0;
    while (norm > 0.25) { norm /= 2; s++; }
    double sc = ldexp(1.0, -s), a[3][3], term[3][3], r[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            a[i][j] = m[i][j] * sc;
            term[i][j] = r[i][j] = (i == j);
        }
    for (int n = 1; n <= 16; n++) {
        double t2[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double acc = 0;
                for (int q = 0; q < 3; q++) acc += term[i][q] * a[q][j];
                t2[i][j] = acc / n;
            }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                term[i][j] = t2[i][j];
                r[i][j] += t2[i][j];
            }
    }
    for (; s > 0; s--) {
        double t2[3][3];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double acc = 0;
                for (int q = 0; q < 3; q++) acc += r[i][q] * r[q][j];
                t2[i][j] = acc;
            }
        memcpy(r, t2, sizeof r);
    }
    memcpy(out, r, sizeof r);
}

drl_status drl_tf_lag2(drl_tf *tf, double k, double wn, double zeta,
                       double theta, double ts, drl_err *err)
{
    if (!(wn > 0.0) || !isfinite(wn))
        return drl_err_set(err, DRL_EINVAL,
                           "natural frequency: must be positive, got %g", wn);
    if (!(zeta > 0.0) || !isfinite(zeta))
        return drl_err_set(err, DRL_EINVAL,
                           "damping ratio: must be positive, got %g", zeta);
    drl_status st = lag_check(k, theta, ts, err);
    if (st) return st;
    double nd = round(theta / ts);
    if (nd > DRL_DELAY_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "delay: %g s is more than %d samples of %g s",
                           theta, DRL_DELAY_MAX, ts);
    /* controllable canonical form, augmented with the held input */
    double m[3][3] = {{0, ts, 0},
                      {-wn * wn * ts, -2 * zeta * wn * ts, ts},
                      {0, 0, 0}};
    double e[3][3];
    expm3(m, e);
    double a11 = e[0][0], a12 = e[0][1], a21 = e[1][0], a22 = e[1][1];
    double b1 = e[0][2], b2 = e[1][2];
    double c1 = k * wn * wn; /* C = [K wn^2, 0] */
    double num[3] = {0.0, c1 * b1, c1 * (-a22 * b1 + a12 * b2)};
    double den[3] = {1.0, -(a11 + a22), a11 * a22 - a12 * a21};
    return drl_tf_init(tf, num, 3, den, 3, (int)nd, ts, err);
}

drl_status drl_tf_parallel(drl_tf *out, const drl_tf *f, const drl_tf *g,
                           drl_err *err)
{
    if (fabs(f->ts - g->ts) > 1e-12 * f->ts)
        return drl_err_set(err, DRL_EINVAL,
                           "parallel: sample times differ (%g s and %g s)",
                           f->ts, g->ts);
    if (f->delay != g->delay)
        return drl_err_set(err, DRL_EINVAL,
                           "parallel: delays differ (%d and %d samples)",
                           f->delay, g->delay);
    int nb = f->nb + g->na - 1, nb2 = g->nb + f->na - 1;
    if (nb2 > nb) nb = nb2;
    int na = f->na + g->na - 1;
    if (nb > DRL_TF_MAXORD + 1 || na > DRL_TF_MAXORD + 1)
        return drl_err_set(err, DRL_EINVAL,
                           "parallel: the sum exceeds order %d", DRL_TF_MAXORD);
    /* bf/af + bg/ag = (bf ag + bg af) / (af ag) */
    double num[2 * DRL_TF_MAXORD + 2] = {0}, den[2 * DRL_TF_MAXORD + 2] = {0};
    for (int i = 0; i < f->nb; i++)
        for (int j = 0; j < g->na; j++) num[i + j] += f->b[i] * g->a[j];
    for (int i = 0; i < g->nb; i++)
        for (int j = 0; j < f->na; j++) num[i + j] += g->b[i] * f->a[j];
    for (int i = 0; i < f->na; i++)
        for (int j = 0; j < g->na; j++) den[i + j] += f->a[i] * g->a[j];
    return drl_tf_init(out, num, nb, den, na, f->delay, f->ts, err);
}

double drl_tf_dcgain(const drl_tf *tf)
{
    double sb = 0, sa = 0;
    for (int i = 0; i < tf->nb; i++) sb += tf->b[i];
    for (int i = 0; i < tf->na; i++) sa += tf->a[i];
    return sb / sa;
}

/* B/A at e^{j 2 pi f ts}, the delay left out */
static double complex ratio(const drl_tf *tf, double hz)
{
    double complex zi = cexp(-I * 2.0 * M_PI * hz * tf->ts); /* z^-1 */
    double complex nb = 0, na = 0, p = 1;
    for (int i = 0; i < tf->nb; i++, p *= zi) nb += tf->b[i] * p;
    p = 1;
    for (int i = 0; i < tf->na; i++, p *= zi) na += tf->a[i] * p;
    return nb / na;
}

void drl_tf_freq(const drl_tf *tf, double hz, double *re, double *im)
{
    double turn = fmod(2.0 * M_PI * hz * tf->ts * tf->delay, 2.0 * M_PI);
    double complex h = ratio(tf, hz) * cexp(-I * turn);
    *re = creal(h);
    *im = cimag(h);
}

double drl_tf_mag(const drl_tf *tf, double hz)
{
    return cabs(ratio(tf, hz)); /* the delay has unit magnitude */
}

double drl_tf_phase(const drl_tf *tf, double hz)
{
    /* the delay's own turn, reduced first so a long delay keeps its
     * precision */
    double d = fmod(2.0 * M_PI * hz * tf->ts * tf->delay, 2.0 * M_PI);
    double ph = carg(ratio(tf, hz)) - d;
    while (ph <= -M_PI) ph += 2.0 * M_PI;
    while (ph > M_PI) ph -= 2.0 * M_PI;
    return ph;
}

/* the roots of c[0] z^n + ... + c[n] (c[0] != 0, n <= DRL_TF_MAXORD) by
 * Durand-Kerner; 0 when they settle */
static int poly_roots(const double *c, int n, double complex *r)
{
    double complex init = 0.4 + 0.9 * I;
    for (int k = 0; k < n; k++) r[k] = cpow(init, k);
    for (int it = 0; it < 2000; it++) {
        double moved = 0;
        for (int k = 0; k < n; k++) {
            double complex pv = c[0];
            for (int j = 1; j <= n; j++) pv = pv * r[k] + c[j];
            double complex d = c[0];
            for (int j = 0; j < n; j++)
                if (j != k) d *= r[k] - r[j];
            if (cabs(d) == 0) d = 1e-300;
            double complex step = pv / d;
            r[k] -= step;
            if (cabs(step) > moved) moved = cabs(step);
        }
        if (moved < 1e-15) return 0;
    }
    return -1;
}

/* the monic polynomial of the roots, real coefficients c[0..n] */
static void poly_of(const double complex *r, int n, double *c)
{
    double complex p[DRL_TF_MAXORD + 1] = {1};
    for (int k = 0; k < n; k++) {
        for (int j = k + 1; j > 0; j--) p[j] -= r[k] * p[j - 1];
    }
    for (int j = 0; j <= n; j++) c[j] = creal(p[j]);
}

/* a root of the discrete model moved as if its time constant were f
 * times as long: z = e^{s ts} becomes e^{s ts / f}; a root on the
 * negative axis (a sampling artefact, no time constant) keeps its side */
static double complex stretch(double complex z, double f)
{
    if (fabs(cimag(z)) < 1e-12 && creal(z) < 0) return -pow(-creal(z), 1 / f);
    if (cabs(z) == 0) return 0;
    return cexp(clog(z) / f);
}

static drl_status stretch_poly(const double *in, int n1, double f, double *out,
                               drl_err *err)
{
    /* leading zeros are whole samples of delay: kept as they are */
    int lead = 0;
    while (lead < n1 - 1 && in[lead] == 0) lead++;
    int deg = n1 - 1 - lead;
    for (int i = 0; i < lead; i++) out[i] = 0;
    if (deg == 0) {
        out[lead] = in[lead];
        return DRL_OK;
    }
    double complex r[DRL_TF_MAXORD];
    if (poly_roots(in + lead, deg, r))
        return drl_err_set(err, DRL_EINVAL, "tf: its roots do not settle");
    for (int k = 0; k < deg; k++) r[k] = stretch(r[k], f);
    poly_of(r, deg, out + lead);
    for (int i = lead; i < n1; i++) out[i] *= in[lead];
    return DRL_OK;
}

drl_status drl_tf_timescale(drl_tf *out, const drl_tf *in, double f, drl_err *err)
{
    if (!(f > 0) || !isfinite(f))
        return drl_err_set(err, DRL_EINVAL, "tf: a time scale factor above zero, "
                           "got %g", f);
    drl_tf t = *in;
    drl_status st = stretch_poly(in->a, in->na, f, t.a, err);
    if (!st) st = stretch_poly(in->b, in->nb, f, t.b, err);
    if (st) return st;
    /* a[0] is 1 again, and the d.c. gain what it was */
    double a0 = t.a[0];
    for (int i = 0; i < t.na; i++) t.a[i] /= a0;
    for (int i = 0; i < t.nb; i++) t.b[i] /= a0;
    double g0 = drl_tf_dcgain(in), g1 = drl_tf_dcgain(&t);
    if (isfinite(g0) && isfinite(g1) && g1 != 0)
        for (int i = 0; i < t.nb; i++) t.b[i] *= g0 / g1;
    *out = t;
    return DRL_OK;
}

/* Schur-Cohn step-down: every reflection coefficient inside (-1, 1) */
int drl_tf_stable(const drl_tf *tf)
{
    double p[DRL_TF_MAXORD + 1];
    int n = tf->na - 1;
    for (int i = 0; i <= n; i++) p[i] = tf->a[i];
    while (n > 0) {
        double kr = p[n];
        if (!(fabs(kr) < 1.0)) return 0;
        double q[DRL_TF_MAXORD + 1];
        for (int i = 0; i < n; i++)
            q[i] = (p[i] - kr * p[n - i]) / (1.0 - kr * kr);
        n--;
        for (int i = 0; i <= n; i++) p[i] = q[i];
    }
    return 1;
}

/* ---------------------------------------------------------- history */

static inline void hist_push_u(drl_hist *h, double u)
{
    h->head = (h->head + 1) & HMASK;
    h->u[h->head] = u;
}

static inline double hist_out(const drl_hist *h, const drl_tf *tf)
{
    unsigned base0 = h->head - (unsigned)tf->delay;
    if (tf->nb == 2 && tf->na == 2) /* first-order lags: most actuators */
        return tf->b[0] * h->u[base0 & HMASK] +
               tf->b[1] * h->u[(base0 - 1) & HMASK] - tf->a[1] * h->y[0];
    if (tf->nb == 3 && tf->na == 3)
        return tf->b[0] * h->u[base0 & HMASK] +
               tf->b[1] * h->u[(base0 - 1) & HMASK] +
               tf->b[2] * h->u[(base0 - 2) & HMASK] - tf->a[1] * h->y[0] -
               tf->a[2] * h->y[1];
    double y = 0;
    unsigned base = h->head - (unsigned)tf->delay;
    for (int i = 0; i < tf->nb; i++) y += tf->b[i] * h->u[(base - i) & HMASK];
    for (int j = 1; j < tf->na; j++) y -= tf->a[j] * h->y[j - 1];
    return y;
}

static inline void hist_push_y(drl_hist *h, double y, int ny)
{
    for (int j = ny - 1; j > 0; j--) h->y[j] = h->y[j - 1];
    h->y[0] = y;
}

void drl_hist_fill(drl_hist *h, double u0, double y0)
{
    for (int i = 0; i < DRL_HIST_N; i++) h->u[i] = u0;
    for (int i = 0; i <= DRL_TF_MAXORD; i++) h->y[i] = y0;
    h->head = 0;
}

double drl_hist_step(drl_hist *h, const drl_tf *tf, double u, int ny)
{
    hist_push_u(h, u);
    double y = hist_out(h, tf);
    if (fabs(y) < 1e-200) y = 0; /* a decayed lag must not crawl in subnormals */
    hist_push_y(h, y, ny);
    return y;
}

drl_status drl_lti_init(drl_lti *s, const drl_tf *tf, drl_err *err)
{
    if (tf->nb < 1 || tf->na < 1 || !(tf->ts > 0))
        return drl_err_set(err, DRL_EINVAL, "transfer function not initialised");
    s->tf = *tf;
    drl_lti_reset(s, 0.0);
    return DRL_OK;
}

static double steady_out(const drl_tf *tf, double u0)
{
    double g = drl_tf_dcgain(tf);
    return (u0 == 0.0 || !isfinite(g)) ? 0.0 : g * u0;
}

void drl_lti_reset(drl_lti *s, double u0)
{
    s->out = steady_out(&s->tf, u0);
    drl_hist_fill(&s->h, u0, s->out);
}

double drl_lti_step(drl_lti *s, double u)
{
    s->out = drl_hist_step(&s->h, &s->tf, u, s->tf.na);
    return s->out;
}

/* -------------------------------------------------------- step info */

/* Online step measures, so a model's step response needs no buffer. */
typedef struct {
    double y0, yf, dt;
    double lo, hi, band;
    double t10, t90, tsettle, peak, prev;
    long k;
} si_acc;

static void si_begin(si_acc *a, double y0, double yf, double dt)
{
    memset(a, 0, sizeof *a);
    a->y0 = y0;
    a->yf = yf;
    a->dt = dt;
    a->lo = y0 + 0.1 * (yf - y0);
    a->hi = y0 + 0.9 * (yf - y0);
    a->band = 0.02 * fabs(yf - y0);
    a->t10 = a->t90 = NAN;
    a->tsettle = 0;
    a->peak = y0;
    a->prev = y0;
}

/* crossing time of level between samples k-1 (value p) and k (value y) */
static double cross_t(long k, double p, double y, double level, double dt)
{
    double f = (y == p) ? 1.0 : (level - p) / (y - p);
    if (f < 0) f = 0;
    if (f > 1) f = 1;
    return ((double)(k - 1) + f) * dt;
}

static void si_add(si_acc *a, double y)
{
    long k = a->k++;
    double s = (a->yf >= a->y0) ? 1.0 : -1.0; /* measure in rising sense */
    double ys = s * y, ps = s * a->prev;
    if (k > 0) {
        if (isnan(a->t10) && ys >= s * a->lo)
            a->t10 = cross_t(k, ps, ys, s * a->lo, a->dt);
        if (isnan(a->t90) && ys >= s * a->hi)
            a->t90 = cross_t(k, ps, ys, s * a->hi, a->dt);
    }
    if (s * y > s * a->peak) a->peak = y;
    double e = fabs(y - a->yf);
    if (e > a->band) {
        a->tsettle = (double)(k + 1) * a->dt; /* refined below */
    } else if (k > 0 && fabs(a->prev - a->yf) > a->band) {
        /* interpolate the entry into the band */
        double pe = fabs(a->prev - a->yf);
        double f = (pe - a->band) / (pe - e);
        a->tsettle = ((double)(k - 1) + f) * a->dt;
    }
    a->prev = y;
}

static void si_end(const si_acc *a, drl_stepinfo *si)
{
    si->rise = a->t90 - a->t10;
    si->settle = a->tsettle;
    si->peak = a->peak;
    double d = a->yf - a->y0;
    double os = (d != 0) ? (a->peak - a->yf) / d * 100.0 : 0.0;
    si->overshoot = os > 0 ? os : 0.0;
}

static double find_bw(const drl_tf *tf)
{
    double g = fabs(drl_tf_dcgain(tf));
    double target = g / sqrt(2.0), fn = 0.5 / tf->ts;
    double f0 = fn * 1e-7;
    if (drl_tf_mag(tf, f0) < target) return NAN;
    double lo = f0, hi = NAN;
    for (double f = f0; f <= fn; f *= 1.02) {
        if (drl_tf_mag(tf, f) < target) { hi = f; break; }
        lo = f;
    }
    if (isnan(hi)) return NAN;
    for (int i = 0; i < 60; i++) {
        double m = 0.5 * (lo + hi);
        if (drl_tf_mag(tf, m) < target) hi = m; else lo = m;
    }
    return 0.5 * (lo + hi);
}

drl_status drl_tf_stepinfo(const drl_tf *tf, drl_stepinfo *si, drl_err *err)
{
    if (!drl_tf_stable(tf))
        return drl_err_set(err, DRL_EINVAL,
                           "step info: the transfer function is not stable");
    double g = drl_tf_dcgain(tf);
    if (!isfinite(g) || g == 0.0)
        return drl_err_set(err, DRL_EINVAL,
                           "step info: d.c. gain is zero or infinite");
    drl_lti m;
    drl_lti_init(&m, tf, NULL);
    si_acc a;
    si_begin(&a, 0.0, g, tf->ts);
    const long kmax = 20000000;
    long last_out = 0;
    for (long k = 0; k < kmax; k++) {
        double y = drl_lti_step(&m, 1.0); /* y[k]: the step is at k = 0 */
        si_add(&a, y);
        if (fabs(y - g) > 1e-4 * fabs(g)) last_out = k;
        if (k > 2 * last_out + 2 * tf->delay + 1000) break;
    }
    si_end(&a, si);
    si->dcgain = g;
    si->bw3db = find_bw(tf);
    return DRL_OK;
}

drl_status drl_stepinfo_signal(const double *y, size_t n, double dt, double y0,
                               double yf, drl_stepinfo *si, drl_err *err)
{
    if (n < 2)
        return drl_err_set(err, DRL_EINVAL, "step info: need 2 or more samples");
    if (!(dt > 0))
        return drl_err_set(err, DRL_EINVAL,
                           "step info: sample time must be positive");
    if (yf == y0)
        return drl_err_set(err, DRL_EINVAL,
                           "step info: final value equals initial value");
    si_acc a;
    si_begin(&a, y0, yf, dt);
    for (size_t k = 0; k < n; k++) si_add(&a, y[k]);
    si_end(&a, si);
    si->dcgain = yf - y0;
    si->bw3db = NAN;
    return DRL_OK;
}
