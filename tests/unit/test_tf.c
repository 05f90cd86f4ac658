/* test_tf.c - discrete transfer functions: validation, ZOH discretisation,
 * stability, step measures and the steady-state reset. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

/* drl_lti holds a 4096-sample ring: keep them off the stack */
static drl_lti *new_lti(const drl_tf *tf)
{
    drl_lti *s = malloc(sizeof *s);
    assert_non_null(s);
    drl_err err;
    assert_int_equal(drl_lti_init(s, tf, &err), DRL_OK);
    return s;
}

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.17g, want %.17g (tol %g, diff %g)", got, want, tol,
                 fabs(got - want));
}

static void assert_rel(double got, double want, double rel)
{
    assert_close(got, want, rel * fabs(want));
}

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

/* ------------------------------------------------------ drl_tf_init */

static void tf_init_rejects_zero_leading_denominator(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double num[1] = {1.0}, den[2] = {0.0, 1.0};
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_tf_init(&tf, num, 1, den, 2, 0, 0.01, &err),
                     DRL_EINVAL);
    assert_int_equal(err.code, DRL_EINVAL);
    assert_msg_has(&err, "denominator");
    assert_msg_has(&err, "leading");
}

static void tf_init_rejects_nan_and_inf_coefficients(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double good[2] = {1.0, -0.5};
    double nan_num[2] = {1.0, NAN};
    double inf_den[2] = {1.0, INFINITY};
    assert_int_equal(drl_tf_init(&tf, nan_num, 2, good, 2, 0, 0.01, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "numerator");
    assert_int_equal(drl_tf_init(&tf, good, 2, inf_den, 2, 0, 0.01, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "denominator");
    double nan_lead[2] = {NAN, 1.0};
    assert_int_equal(drl_tf_init(&tf, good, 2, nan_lead, 2, 0, 0.01, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "denominator");
}

static void tf_init_rejects_nonpositive_sample_time(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double num[1] = {1.0}, den[2] = {1.0, -0.5};
    const double bad[] = {0.0, -0.01, NAN, INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        memset(&err, 0, sizeof err);
        assert_int_equal(drl_tf_init(&tf, num, 1, den, 2, 0, bad[i], &err),
                         DRL_EINVAL);
        assert_msg_has(&err, "sample time");
    }
}

static void tf_init_rejects_too_many_coefficients(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double v[DRL_TF_MAXORD + 2];
    for (int i = 0; i < DRL_TF_MAXORD + 2; i++) v[i] = i == 0 ? 1.0 : 0.01;
    double den[1] = {1.0};
    assert_int_equal(drl_tf_init(&tf, v, DRL_TF_MAXORD + 2, den, 1, 0, 0.01,
                                 &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "numerator");
    double num[1] = {1.0};
    assert_int_equal(drl_tf_init(&tf, num, 1, v, DRL_TF_MAXORD + 2, 0, 0.01,
                                 &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "denominator");
    /* exactly DRL_TF_MAXORD + 1 is accepted */
    assert_int_equal(drl_tf_init(&tf, num, 1, v, DRL_TF_MAXORD + 1, 0, 0.01,
                                 &err),
                     DRL_OK);
    assert_int_equal(tf.na, DRL_TF_MAXORD + 1);
}

static void tf_init_rejects_negative_and_excess_delay(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double num[1] = {1.0}, den[2] = {1.0, -0.5};
    assert_int_equal(drl_tf_init(&tf, num, 1, den, 2, -1, 0.01, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "delay");
    assert_int_equal(drl_tf_init(&tf, num, 1, den, 2, DRL_DELAY_MAX + 1, 0.01,
                                 &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "delay");
    assert_int_equal(drl_tf_init(&tf, num, 1, den, 2, DRL_DELAY_MAX, 0.01,
                                 &err),
                     DRL_OK);
    assert_int_equal(tf.delay, DRL_DELAY_MAX);
}

static void tf_init_normalises_by_leading_denominator(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double num[2] = {1.0, 3.0}, den[3] = {4.0, -2.0, 1.0};
    assert_int_equal(drl_tf_init(&tf, num, 2, den, 3, 2, 0.5, &err), DRL_OK);
    assert_int_equal(tf.nb, 2);
    assert_int_equal(tf.na, 3);
    assert_int_equal(tf.delay, 2);
    assert_true(tf.ts == 0.5);
    assert_true(tf.a[0] == 1.0);
    assert_true(tf.a[1] == -0.5);
    assert_true(tf.a[2] == 0.25);
    assert_true(tf.b[0] == 0.25);
    assert_true(tf.b[1] == 0.75);
    /* d.c. gain is unchanged by the normalisation: 4 / 3 */
    assert_rel(drl_tf_dcgain(&tf), 4.0 / 3.0, 1e-15);
}

/* -------------------------------------------------------- drl_tf_lag1 */

static void lag1_pole_is_exp_minus_t_over_tau(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double k = 2.5, tau = 0.7, ts = 0.01;
    assert_int_equal(drl_tf_lag1(&tf, k, tau, 0.0, ts, &err), DRL_OK);
    assert_int_equal(tf.na, 2);
    assert_int_equal(tf.delay, 0);
    assert_rel(-tf.a[1], exp(-ts / tau), 1e-15);
    assert_true(tf.b[0] == 0.0); /* ZOH: no direct feed-through */
    assert_rel(tf.b[1], k * (1.0 - exp(-ts / tau)), 1e-14);
}

static void lag1_dcgain_equals_k(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double ks[] = {1.0, 0.851, -3.0, 1234.5};
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; i++) {
        assert_int_equal(drl_tf_lag1(&tf, ks[i], 1.3, 0.0, 0.0025, &err),
                         DRL_OK);
        assert_rel(drl_tf_dcgain(&tf), ks[i], 8 * DBL_EPSILON);
        /* with a fractional delay too */
        assert_int_equal(drl_tf_lag1(&tf, ks[i], 1.3, 0.0137, 0.0025, &err),
                         DRL_OK);
        assert_rel(drl_tf_dcgain(&tf), ks[i], 1e-13);
    }
}

static void lag1_rejects_bad_parameters(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    assert_int_equal(drl_tf_lag1(&tf, 1.0, 0.0, 0.0, 0.01, &err), DRL_EINVAL);
    assert_msg_has(&err, "time constant");
    assert_int_equal(drl_tf_lag1(&tf, 1.0, 1.0, -0.1, 0.01, &err), DRL_EINVAL);
    assert_msg_has(&err, "delay");
    assert_int_equal(drl_tf_lag1(&tf, NAN, 1.0, 0.0, 0.01, &err), DRL_EINVAL);
    assert_msg_has(&err, "gain");
    assert_int_equal(drl_tf_lag1(&tf, 1.0, 1.0, 0.0, 0.0, &err), DRL_EINVAL);
    assert_msg_has(&err, "sample time");
}

static void lag1_step_matches_continuous_at_samples(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double k = 1.7, tau = 0.35, ts = 0.01;
    assert_int_equal(drl_tf_lag1(&tf, k, tau, 0.0, ts, &err), DRL_OK);
    drl_lti *m = new_lti(&tf);
    for (int i = 0; i < 500; i++) {
        double y = drl_lti_step(m, 1.0); /* y[i] at t = i ts */
        double want = k * (1.0 - exp(-(double)i * ts / tau));
        assert_close(y, want, 1e-12);
    }
    free(m);
}

static void lag1_fractional_delay_matches_continuous_delayed_lag(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double k = 0.9, tau = 0.2, ts = 0.01, theta = 0.0237;
    assert_int_equal(drl_tf_lag1(&tf, k, tau, theta, ts, &err), DRL_OK);
    assert_int_equal(tf.delay, (int)floor(theta / ts));
    drl_lti *m = new_lti(&tf);
    for (int i = 0; i < 300; i++) {
        double y = drl_lti_step(m, 1.0);
        double t = (double)i * ts;
        double want = t < theta ? 0.0 : k * (1.0 - exp(-(t - theta) / tau));
        assert_close(y, want, 1e-12);
    }
    free(m);
}

static void lag1_whole_sample_delay_shifts_by_n_samples(void **state)
{
    (void)state;
    drl_tf t0, tn;
    drl_err err;
    const double ts = 0.0625; /* binary-exact so theta / ts is exactly n */
    const int n = 5;
    assert_int_equal(drl_tf_lag1(&t0, 1.2, 0.4, 0.0, ts, &err), DRL_OK);
    assert_int_equal(drl_tf_lag1(&tn, 1.2, 0.4, n * ts, ts, &err), DRL_OK);
    assert_int_equal(tn.delay, n);
    assert_int_equal(tn.nb, t0.nb);
    drl_lti *m0 = new_lti(&t0), *mn = new_lti(&tn);
    double y0[200], yn[200];
    for (int i = 0; i < 200; i++) {
        double u = sin(0.1 * i) + 1.0; /* an arbitrary input */
        y0[i] = drl_lti_step(m0, u);
        yn[i] = drl_lti_step(mn, u);
    }
    for (int i = 0; i < 200; i++) {
        if (i < n) assert_true(yn[i] == 0.0);
        else assert_true(yn[i] == y0[i - n]);
    }
    free(m0);
    free(mn);
}

/* -------------------------------------------------------- drl_tf_lag2 */

static double lag2_cont_step(double k, double wn, double z, double t)
{
    if (z < 1.0) {
        double wd = wn * sqrt(1.0 - z * z);
        double phi = acos(z);
        return k * (1.0 - exp(-z * wn * t) / sqrt(1.0 - z * z) *
                              sin(wd * t + phi));
    }
    double r = sqrt(z * z - 1.0);
    double s1 = -wn * (z - r), s2 = -wn * (z + r);
    return k * (1.0 - (s2 * exp(s1 * t) - s1 * exp(s2 * t)) / (s2 - s1));
}

static void lag2_dcgain_equals_k(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    assert_int_equal(drl_tf_lag2(&tf, 3.2, 12.0, 0.4, 0.0, 0.005, &err),
                     DRL_OK);
    assert_rel(drl_tf_dcgain(&tf), 3.2, 1e-10);
    assert_int_equal(drl_tf_lag2(&tf, 0.5, 3.0, 2.0, 0.0, 0.01, &err), DRL_OK);
    assert_rel(drl_tf_dcgain(&tf), 0.5, 1e-10);
}

static void check_lag2_step(double k, double wn, double z, double ts)
{
    drl_tf tf;
    drl_err err;
    assert_int_equal(drl_tf_lag2(&tf, k, wn, z, 0.0, ts, &err), DRL_OK);
    drl_lti *m = new_lti(&tf);
    for (int i = 0; i < 2000; i++) {
        double y = drl_lti_step(m, 1.0);
        assert_close(y, lag2_cont_step(k, wn, z, (double)i * ts),
                     1e-9 * fabs(k));
    }
    free(m);
}

static void lag2_underdamped_step_matches_continuous_at_samples(void **state)
{
    (void)state;
    check_lag2_step(1.5, 2.0 * M_PI * 1.3, 0.25, 0.002);
}

static void lag2_overdamped_step_matches_continuous_at_samples(void **state)
{
    (void)state;
    check_lag2_step(0.8, 5.0, 1.8, 0.004);
}

static void lag2_delay_is_rounded_to_whole_samples(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    assert_int_equal(drl_tf_lag2(&tf, 1.0, 5.0, 0.5, 0.0374, 0.01, &err),
                     DRL_OK);
    assert_int_equal(tf.delay, 4);
    assert_int_equal(drl_tf_lag2(&tf, 1.0, 5.0, 0.5, 0.0324, 0.01, &err),
                     DRL_OK);
    assert_int_equal(tf.delay, 3);
}

/* ------------------------------------------------ mag and stability */

static void tf_mag_at_zero_hz_equals_abs_dcgain(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    double num[3] = {0.2, -0.1, 0.4}, den[3] = {1.0, -1.5, 0.7};
    assert_int_equal(drl_tf_init(&tf, num, 3, den, 3, 3, 0.01, &err), DRL_OK);
    double g = (0.2 - 0.1 + 0.4) / (1.0 - 1.5 + 0.7);
    assert_rel(drl_tf_mag(&tf, 0.0), fabs(g), 1e-12);
    assert_int_equal(drl_tf_lag1(&tf, -2.0, 0.3, 0.0, 0.01, &err), DRL_OK);
    assert_rel(drl_tf_mag(&tf, 0.0), 2.0, 1e-12);
}

static void tf_mag_of_lag1_matches_formula(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double k = 2.0, tau = 0.5, ts = 0.01, f = 3.0;
    assert_int_equal(drl_tf_lag1(&tf, k, tau, 0.0, ts, &err), DRL_OK);
    double a = exp(-ts / tau), w = 2 * M_PI * f * ts;
    double want = k * (1 - a) / sqrt(1 - 2 * a * cos(w) + a * a);
    assert_rel(drl_tf_mag(&tf, f), want, 1e-12);
}

/* the lag's own angle, -atan2(a sin w, 1 - a cos w) of (1-a) z^-1/(1 - a z^-1)
 * with its extra sample, less the delay's w per sample, wrapped */
static void tf_phase_of_lag1_with_delay_matches_formula(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double tau = 0.5, ts = 0.01;
    assert_int_equal(drl_tf_lag1(&tf, 2.0, tau, 0.3, ts, &err), DRL_OK);
    assert_true(fabs(drl_tf_phase(&tf, 0.0)) < 1e-12);
    for (double f = 0.05; f < 40; f *= 3) {
        double w = 2 * M_PI * f * ts;
        double complex zi = cexp(-I * w), num = 0, den = 0, p = 1;
        for (int i = 0; i < tf.nb; i++, p *= zi) num += tf.b[i] * p;
        p = 1;
        for (int i = 0; i < tf.na; i++, p *= zi) den += tf.a[i] * p;
        double want = carg(num / den * cpow(zi, tf.delay));
        double got = drl_tf_phase(&tf, f), re, im;
        drl_tf_freq(&tf, f, &re, &im);
        assert_true(cabs(re + I * im - num / den * cpow(zi, tf.delay)) < 1e-12);
        double d = remainder(got - want, 2 * M_PI);
        assert_true(fabs(d) < 1e-9);
        assert_true(got > -M_PI - 1e-12 && got <= M_PI + 1e-12);
    }
    /* 0.3 s of delay at 0.5 Hz alone turns 54 degrees */
    drl_tf d;
    double one = 1;
    assert_int_equal(drl_tf_init(&d, &one, 1, &one, 1, 30, ts, &err), DRL_OK);
    assert_true(fabs(drl_tf_phase(&d, 0.5) * 180 / M_PI + 54) < 1e-9);
}

/* A lag's time constant stretched is the lag of the longer one, exactly;
 * two modes in parallel stretched follow the two longer modes within
 * 1 % of the gain (the zero between them moves by the same rule, which
 * is exact for the poles alone) */
static void tf_timescale_stretches_time_constants_and_keeps_gain_and_delay(void **state)
{
    (void)state;
    drl_tf a, b, c;
    drl_err err;
    assert_int_equal(drl_tf_lag1(&a, 2.0, 0.5, 0.1, 0.01, &err), DRL_OK);
    assert_int_equal(drl_tf_timescale(&b, &a, 1.6, &err), DRL_OK);
    assert_int_equal(drl_tf_lag1(&c, 2.0, 0.8, 0.1, 0.01, &err), DRL_OK);
    assert_int_equal(b.na, c.na);
    assert_int_equal(b.nb, c.nb);
    assert_int_equal(b.delay, c.delay);
    for (int i = 0; i < c.na; i++) assert_true(fabs(b.a[i] - c.a[i]) < 1e-9);
    for (int i = 0; i < c.nb; i++) assert_true(fabs(b.b[i] - c.b[i]) < 1e-9);
    drl_tf m1, m2, two, f1, f2, want, got;
    assert_int_equal(drl_tf_lag1(&m1, 0.6, 0.8, 0, 0.0025, &err), DRL_OK);
    assert_int_equal(drl_tf_lag1(&m2, 0.4, 4.0, 0, 0.0025, &err), DRL_OK);
    assert_int_equal(drl_tf_parallel(&two, &m1, &m2, &err), DRL_OK);
    assert_int_equal(drl_tf_lag1(&f1, 0.6, 1.0, 0, 0.0025, &err), DRL_OK);
    assert_int_equal(drl_tf_lag1(&f2, 0.4, 5.0, 0, 0.0025, &err), DRL_OK);
    assert_int_equal(drl_tf_parallel(&want, &f1, &f2, &err), DRL_OK);
    assert_int_equal(drl_tf_timescale(&got, &two, 1.25, &err), DRL_OK);
    assert_true(fabs(drl_tf_dcgain(&got) - 1.0) < 1e-9);
    drl_lti sw, sg;
    assert_int_equal(drl_lti_init(&sw, &want, &err), DRL_OK);
    assert_int_equal(drl_lti_init(&sg, &got, &err), DRL_OK);
    drl_lti_reset(&sw, 0);
    drl_lti_reset(&sg, 0);
    double worst = 0;
    for (int k = 0; k < 8000; k++) {
        double d = fabs(drl_lti_step(&sw, 1) - drl_lti_step(&sg, 1));
        if (d > worst) worst = d;
    }
    assert_true(worst < 0.01);
    assert_int_equal(drl_tf_timescale(&got, &two, 0, &err), DRL_EINVAL);
}

static int stable_den(const double *den, int n)
{
    drl_tf tf;
    double num[1] = {1.0};
    assert_int_equal(drl_tf_init(&tf, num, 1, den, n, 0, 0.01, NULL), DRL_OK);
    return drl_tf_stable(&tf);
}

static void tf_stable_accepts_poles_inside_unit_circle(void **state)
{
    (void)state;
    const double d1[3] = {1.0, -1.5, 0.7}; /* |p|^2 = 0.7 */
    assert_true(stable_den(d1, 3));
    const double d2[2] = {1.0, -0.99};
    assert_true(stable_den(d2, 2));
    const double d3[4] = {1.0, -0.6, 0.11, -0.006}; /* 0.1, 0.2, 0.3 */
    assert_true(stable_den(d3, 4));
    const double d4[1] = {1.0}; /* FIR */
    assert_true(stable_den(d4, 1));
}

static void tf_stable_rejects_unstable_and_marginal(void **state)
{
    (void)state;
    const double d1[3] = {1.0, -2.1, 1.1}; /* poles 1 and 1.1 */
    assert_false(stable_den(d1, 3));
    const double d2[2] = {1.0, -1.0}; /* integrator: marginal */
    assert_false(stable_den(d2, 2));
    const double d3[2] = {1.0, 1.01};
    assert_false(stable_den(d3, 2));
    /* (z-0.5)(z-0.1)(z-1.2) = z^3 - 1.8 z^2 + 0.77 z - 0.06 */
    const double d5[4] = {1.0, -1.8, 0.77, -0.06};
    assert_false(stable_den(d5, 4));
}

/* -------------------------------------------------------- step info */

static void stepinfo_lag1_rise_settle_overshoot_bw(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    drl_stepinfo si;
    const double k = 1.3, tau = 0.8, ts = 0.001;
    assert_int_equal(drl_tf_lag1(&tf, k, tau, 0.0, ts, &err), DRL_OK);
    assert_int_equal(drl_tf_stepinfo(&tf, &si, &err), DRL_OK);
    assert_rel(si.rise, tau * log(9.0), 0.005);
    assert_rel(si.settle, tau * log(50.0), 0.005);
    assert_close(si.overshoot, 0.0, 1e-9);
    assert_rel(si.dcgain, k, 1e-12);
    assert_close(si.peak, k, 1e-6 * k);
    assert_rel(si.bw3db, 1.0 / (2.0 * M_PI * tau), 0.01);
    /* and exactly the ZOH model's own -3 dB point */
    double a = exp(-ts / tau);
    double c = (1.0 + a * a - 2.0 * (1.0 - a) * (1.0 - a)) / (2.0 * a);
    assert_rel(si.bw3db, acos(c) / (2.0 * M_PI * ts), 1e-6);
}

static void stepinfo_lag1_with_delay_adds_delay_to_settle(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    drl_stepinfo si;
    const double tau = 0.5, ts = 0.001, theta = 0.3;
    assert_int_equal(drl_tf_lag1(&tf, 1.0, tau, theta, ts, &err), DRL_OK);
    assert_int_equal(drl_tf_stepinfo(&tf, &si, &err), DRL_OK);
    assert_rel(si.rise, tau * log(9.0), 0.005);
    assert_rel(si.settle, theta + tau * log(50.0), 0.005);
}

static void stepinfo_underdamped_overshoot_matches_formula(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    drl_stepinfo si;
    const double zeta = 0.3, wn = 2.0 * M_PI, k = 2.0;
    assert_int_equal(drl_tf_lag2(&tf, k, wn, zeta, 0.0, 0.001, &err), DRL_OK);
    assert_int_equal(drl_tf_stepinfo(&tf, &si, &err), DRL_OK);
    double os = 100.0 * exp(-zeta * M_PI / sqrt(1.0 - zeta * zeta));
    assert_rel(si.overshoot, os, 0.01);
    assert_rel(si.peak, k * (1.0 + os / 100.0), 0.01);
}

static void stepinfo_rejects_unstable(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    drl_stepinfo si;
    double num[2] = {0.0, 0.1}, den[2] = {1.0, -1.0};
    assert_int_equal(drl_tf_init(&tf, num, 2, den, 2, 0, 0.01, &err), DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_tf_stepinfo(&tf, &si, &err), DRL_EINVAL);
    assert_msg_has(&err, "stable");
    double den2[3] = {1.0, -2.1, 1.1};
    assert_int_equal(drl_tf_init(&tf, num, 2, den2, 3, 0, 0.01, &err), DRL_OK);
    assert_int_equal(drl_tf_stepinfo(&tf, &si, &err), DRL_EINVAL);
}

static void stepinfo_signal_hand_made_rising(void **state)
{
    (void)state;
    const double y[6] = {0.0, 0.5, 1.0, 1.2, 1.0, 1.0};
    drl_stepinfo si;
    drl_err err;
    assert_int_equal(drl_stepinfo_signal(y, 6, 1.0, 0.0, 1.0, &si, &err),
                     DRL_OK);
    /* 10 %: between y[0] and y[1] at 0.1 / 0.5; 90 %: y[1]..y[2] */
    double t10 = 0.1 / 0.5, t90 = 1.0 + (0.9 - 0.5) / (1.0 - 0.5);
    assert_close(si.rise, t90 - t10, 1e-12);
    assert_close(si.peak, 1.2, 1e-15);
    assert_close(si.overshoot, 20.0, 1e-9);
    /* last entry into the 2 % band: between y[3] (err 0.2) and y[4] (0) */
    assert_close(si.settle, 3.0 + (0.2 - 0.02) / 0.2, 1e-12);
    assert_close(si.dcgain, 1.0, 0.0);
}

static void stepinfo_signal_hand_made_falling(void **state)
{
    (void)state;
    /* mirror image: a step from 2 down to 0, dt 0.5 */
    const double y[6] = {2.0, 1.0, 0.0, -0.4, 0.0, 0.0};
    drl_stepinfo si;
    drl_err err;
    assert_int_equal(drl_stepinfo_signal(y, 6, 0.5, 2.0, 0.0, &si, &err),
                     DRL_OK);
    double t10 = 0.5 * (0.2 / 1.0), t90 = 0.5 * (1.0 + 0.8 / 1.0);
    assert_close(si.rise, t90 - t10, 1e-12);
    assert_close(si.peak, -0.4, 1e-15);
    assert_close(si.overshoot, 20.0, 1e-9);
    assert_close(si.settle, 0.5 * (3.0 + (0.4 - 0.04) / 0.4), 1e-12);
}

static void stepinfo_signal_rejects_bad_input(void **state)
{
    (void)state;
    const double y[3] = {0.0, 1.0, 1.0};
    drl_stepinfo si;
    drl_err err;
    assert_int_equal(drl_stepinfo_signal(y, 1, 1.0, 0.0, 1.0, &si, &err),
                     DRL_EINVAL);
    assert_int_equal(drl_stepinfo_signal(y, 3, 0.0, 0.0, 1.0, &si, &err),
                     DRL_EINVAL);
    assert_int_equal(drl_stepinfo_signal(y, 3, 1.0, 1.0, 1.0, &si, &err),
                     DRL_EINVAL);
}

/* ---------------------------------------------------- steady reset */

static void lti_reset_u0_starts_at_steady_state(void **state)
{
    (void)state;
    drl_tf tfs[3];
    drl_err err;
    assert_int_equal(drl_tf_lag1(&tfs[0], 0.85, 1.1, 0.0137, 0.0025, &err),
                     DRL_OK);
    assert_int_equal(drl_tf_lag2(&tfs[1], 1.4, 6.0, 0.3, 0.05, 0.01, &err),
                     DRL_OK);
    double num[3] = {0.2, -0.1, 0.4}, den[3] = {1.0, -1.5, 0.7};
    assert_int_equal(drl_tf_init(&tfs[2], num, 3, den, 3, 7, 0.01, &err),
                     DRL_OK);
    const double u0 = 1500.0;
    for (int j = 0; j < 3; j++) {
        drl_lti *m = new_lti(&tfs[j]);
        drl_lti_reset(m, u0);
        double ss = drl_tf_dcgain(&tfs[j]) * u0;
        assert_rel(m->out, ss, 1e-12);
        for (int i = 0; i < 2000; i++)
            assert_close(drl_lti_step(m, u0), ss, 1e-9 * fabs(ss));
        /* reset to rest: zero input keeps zero output */
        drl_lti_reset(m, 0.0);
        assert_true(m->out == 0.0);
        for (int i = 0; i < 50; i++) assert_true(drl_lti_step(m, 0.0) == 0.0);
        free(m);
    }
}

/* a delay too long for the ring is an error, never a silent wrap */
static void lags_reject_delays_beyond_the_ring(void **state)
{
    (void)state;
    drl_tf tf;
    drl_err err;
    const double bad[] = {1e12, 1e30, (DRL_DELAY_MAX + 1.5) * 0.01};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(drl_tf_lag1(&tf, 1, 1, bad[i], 0.01, &err), DRL_EINVAL);
        assert_msg_has(&err, "more than");
        assert_int_equal(drl_tf_lag2(&tf, 1, 1, 0.7, bad[i], 0.01, &err),
                         DRL_EINVAL);
        assert_msg_has(&err, "more than");
    }
    /* the longest allowed still works */
    assert_int_equal(drl_tf_lag1(&tf, 1, 1, DRL_DELAY_MAX * 0.01, 0.01, &err),
                     DRL_OK);
    assert_int_equal(tf.delay, DRL_DELAY_MAX);
}
int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(tf_init_rejects_zero_leading_denominator),
        cmocka_unit_test(tf_init_rejects_nan_and_inf_coefficients),
        cmocka_unit_test(tf_init_rejects_nonpositive_sample_time),
        cmocka_unit_test(tf_init_rejects_too_many_coefficients),
        cmocka_unit_test(tf_init_rejects_negative_and_excess_delay),
        cmocka_unit_test(tf_init_normalises_by_leading_denominator),
        cmocka_unit_test(lag1_pole_is_exp_minus_t_over_tau),
        cmocka_unit_test(lag1_dcgain_equals_k),
        cmocka_unit_test(lag1_rejects_bad_parameters),
        cmocka_unit_test(lag1_step_matches_continuous_at_samples),
        cmocka_unit_test(lag1_fractional_delay_matches_continuous_delayed_lag),
        cmocka_unit_test(lag1_whole_sample_delay_shifts_by_n_samples),
        cmocka_unit_test(lag2_dcgain_equals_k),
        cmocka_unit_test(lag2_underdamped_step_matches_continuous_at_samples),
        cmocka_unit_test(lag2_overdamped_step_matches_continuous_at_samples),
        cmocka_unit_test(lag2_delay_is_rounded_to_whole_samples),
        cmocka_unit_test(tf_mag_at_zero_hz_equals_abs_dcgain),
        cmocka_unit_test(tf_mag_of_lag1_matches_formula),
        cmocka_unit_test(tf_stable_accepts_poles_inside_unit_circle),
        cmocka_unit_test(tf_stable_rejects_unstable_and_marginal),
        cmocka_unit_test(stepinfo_lag1_rise_settle_overshoot_bw),
        cmocka_unit_test(stepinfo_lag1_with_delay_adds_delay_to_settle),
        cmocka_unit_test(stepinfo_underdamped_overshoot_matches_formula),
        cmocka_unit_test(stepinfo_rejects_unstable),
        cmocka_unit_test(stepinfo_signal_hand_made_rising),
        cmocka_unit_test(stepinfo_signal_hand_made_falling),
        cmocka_unit_test(stepinfo_signal_rejects_bad_input),
        cmocka_unit_test(lti_reset_u0_starts_at_steady_state),
        cmocka_unit_test(lags_reject_delays_beyond_the_ring),
        cmocka_unit_test(tf_phase_of_lag1_with_delay_matches_formula),
        cmocka_unit_test(tf_timescale_stretches_time_constants_and_keeps_gain_and_delay),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
