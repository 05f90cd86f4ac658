/* test_act.c - actuators: a single model, the thesis' switched pair, the
 * bumpless pair and the model-rate hold. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

static void *xmalloc(size_t n)
{
    void *p = calloc(1, n);
    assert_non_null(p);
    return p;
}

static drl_lti *new_lti(const drl_tf *tf)
{
    drl_lti *s = xmalloc(sizeof *s);
    assert_int_equal(drl_lti_init(s, tf, NULL), DRL_OK);
    return s;
}

static void lag1(drl_tf *tf, double k, double tau, double theta, double ts)
{
    drl_err err;
    assert_int_equal(drl_tf_lag1(tf, k, tau, theta, ts, &err), DRL_OK);
}

/* ------------------------------------------------------------ single */

static void single_actuator_equals_lti(void **state)
{
    (void)state;
    drl_tf tf;
    lag1(&tf, 0.85, 0.9, 0.0137, 0.0025);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_single(a, &tf, &err), DRL_OK);
    assert_int_equal(a->kind, DRL_ACT_SINGLE);
    drl_lti *m = new_lti(&tf);
    for (int k = 0; k < 2000; k++) {
        double u = (k / 300) % 2 ? 0.0 : 1000.0 + 10.0 * sin(0.01 * k);
        double ya = drl_act_step(a, u);
        double ym = drl_lti_step(m, u);
        if (ya != ym) fail_msg("k %d: act %.17g lti %.17g", k, ya, ym);
    }
    /* reset to a steady state matches the lti's */
    drl_act_reset(a, 500.0);
    drl_lti_reset(m, 500.0);
    assert_true(a->y == m->out);
    assert_true(drl_act_step(a, 500.0) == drl_lti_step(m, 500.0));
    free(a);
    free(m);
}

static void switched_init_rejects_bad_kind_deadband_and_rates(void **state)
{
    (void)state;
    drl_tf up, down, other;
    lag1(&up, 1.0, 0.1, 0.0, 0.01);
    lag1(&down, 1.0, 0.5, 0.0, 0.01);
    lag1(&other, 1.0, 0.5, 0.0, 0.02);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_SINGLE, &up, &down, 0.0,
                                           &err),
                     DRL_EINVAL);
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_THESIS, &up, &down, -1.0,
                                           &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "deadband");
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_THESIS, &up, &other, 0.0,
                                           &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "sample time");
    free(a);
}

/* ------------------------------------------------------------ thesis */

static void thesis_rising_uses_up_falling_uses_down(void **state)
{
    (void)state;
    drl_tf up, down;
    lag1(&up, 1.0, 0.05, 0.0, 0.01);  /* fast "increase" model */
    lag1(&down, 1.0, 1.0, 0.0, 0.01); /* slow "decrease" model */
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_THESIS, &up, &down, 0.0,
                                           &err),
                     DRL_OK);
    assert_int_equal(a->zero_picks_up, 1);
    drl_lti *mu = new_lti(&up), *md = new_lti(&down);
    double yprev = 0.0;
    int n_up = 0, n_down = 0;
    for (int k = 0; k < 400; k++) {
        /* ramp up for 200 samples, then down */
        double u = k < 200 ? 2.0 * k : 2.0 * (400 - k);
        double y = drl_act_step(a, u);
        double yu = drl_lti_step(mu, u), yd = drl_lti_step(md, u);
        double alpha = u - yprev;
        if (alpha >= 0) {
            assert_int_equal(a->using_up, 1);
            assert_true(y == yu);
            n_up++;
        } else {
            assert_int_equal(a->using_up, 0);
            assert_true(y == yd);
            n_down++;
        }
        yprev = y;
    }
    /* both branches were really exercised, each for most of its ramp */
    assert_true(n_up > 150);
    assert_true(n_down > 150);
    free(a);
    free(mu);
    free(md);
}

static void thesis_deadband_counts_as_zero_and_picks_up(void **state)
{
    (void)state;
    drl_tf up, down;
    lag1(&up, 1.0, 0.05, 0.0, 0.01);
    lag1(&down, 0.5, 1.0, 0.0, 0.01);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    const double db = 0.5;
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_THESIS, &up, &down, db,
                                           &err),
                     DRL_OK);
    drl_lti *mu = new_lti(&up), *md = new_lti(&down);
    /* at rest y = 0: alpha = u, inside the band, negative */
    double u = -0.4;
    double y = drl_act_step(a, u);
    double yu = drl_lti_step(mu, u);
    drl_lti_step(md, u);
    assert_int_equal(a->using_up, 1);
    assert_true(y == yu);
    /* the band edge itself is outside: |alpha| == db is not < db */
    double u2 = y - db;
    y = drl_act_step(a, u2);
    drl_lti_step(mu, u2);
    double yd = drl_lti_step(md, u2);
    assert_int_equal(a->using_up, 0);
    assert_true(y == yd);
    free(a);
    free(mu);
    free(md);
}

static void thesis_zero_alpha_follows_zero_picks_up(void **state)
{
    (void)state;
    drl_tf up, down;
    lag1(&up, 1.0, 0.05, 0.0, 0.01);
    lag1(&down, 0.5, 1.0, 0.0, 0.01);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_THESIS, &up, &down, 1.0,
                                           &err),
                     DRL_OK);
    a->zero_picks_up = 0;
    drl_act_reset(a, 0.0);
    double y = drl_act_step(a, 0.3); /* alpha 0.3 inside the band */
    assert_int_equal(a->using_up, 0);
    assert_true(y == a->m_down.out);
    free(a);
}

/* up and down with different gains: their parallel outputs differ, so the
 * thesis' pick flip makes the output jump; bumpless does not */
static void run_flip(drl_act_kind kind, const drl_tf *up, const drl_tf *down,
                     double *y, int n, int nflip)
{
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_switched(a, kind, up, down, 0.0, &err),
                     DRL_OK);
    for (int k = 0; k < n; k++) y[k] = drl_act_step(a, k < nflip ? 1.0 : 0.0);
    free(a);
}

static double max_step(const double *y, int n)
{
    double m = fabs(y[0]);
    for (int k = 1; k < n; k++)
        if (fabs(y[k] - y[k - 1]) > m) m = fabs(y[k] - y[k - 1]);
    return m;
}

static void thesis_output_jumps_bumpless_does_not(void **state)
{
    (void)state;
    enum { N = 600, NFLIP = 300 };
    const double ts = 0.01, tau_u = 0.1, tau_d = 0.3;
    drl_tf up, down;
    lag1(&up, 1.0, tau_u, 0.0, ts);
    lag1(&down, 0.5, tau_d, 0.0, ts);
    double *yt = xmalloc(N * sizeof *yt), *yb = xmalloc(N * sizeof *yb);
    run_flip(DRL_ACT_THESIS, &up, &down, yt, N, NFLIP);
    run_flip(DRL_ACT_BUMPLESS, &up, &down, yb, N, NFLIP);

    /* The largest change a single first-order model makes per step, for
     * inputs in [0, 1] and outputs in [0, 1]: (1 - a) max|K u - y| <= 1 - a */
    double bound = fmax(1.0 - exp(-ts / tau_u), 1.0 - exp(-ts / tau_d));

    /* the thesis jump at the flip: from the up model's output before it to
     * the down model's output at it, computed from the two models alone */
    drl_lti *mu = new_lti(&up), *md = new_lti(&down);
    double yu_before = 0, yd_at = 0;
    for (int k = 0; k <= NFLIP; k++) {
        double u = k < NFLIP ? 1.0 : 0.0;
        double yu = drl_lti_step(mu, u), yd = drl_lti_step(md, u);
        if (k == NFLIP - 1) yu_before = yu;
        if (k == NFLIP) yd_at = yd;
    }
    double jump = fabs(yt[NFLIP] - yt[NFLIP - 1]);
    assert_true(fabs(jump - fabs(yd_at - yu_before)) < 1e-12);
    assert_true(jump > 3.0 * bound);
    assert_true(max_step(yt, N) > 3.0 * bound);

    /* bumpless: never more than one model's per-step change */
    assert_true(max_step(yb, N) <= bound * (1.0 + 1e-12));
    /* before the flip both kinds are the up model */
    for (int k = 0; k < NFLIP; k++) assert_true(yb[k] == yt[k]);
    /* after the flip bumpless decays with the down model's pole from where
     * it was: y[k] = a_d y[k-1] (input 0 held since the flip) */
    double ad = exp(-ts / tau_d);
    for (int k = NFLIP + 1; k < N; k++)
        assert_true(fabs(yb[k] - ad * yb[k - 1]) < 1e-12);
    free(yt);
    free(yb);
    free(mu);
    free(md);
}

/* ------------------------------------------------------------- rates */

static void set_rate_50hz_model_on_400hz_plant_holds_8_steps(void **state)
{
    (void)state;
    const double plant_dt = 1.0 / 400.0, model_ts = 1.0 / 50.0;
    drl_tf tf;
    lag1(&tf, 0.648, 0.9, 0.0, model_ts);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_single(a, &tf, &err), DRL_OK);
    assert_int_equal(drl_act_set_rate(a, plant_dt, &err), DRL_OK);
    assert_int_equal(a->div, 8);
    drl_lti *m = new_lti(&tf);
    double yprev = 0.0, want = 0.0;
    for (int k = 0; k < 400; k++) {
        double u = 100.0 + 3.0 * k; /* a ramp: every model sample differs */
        if (k % 8 == 0) want = drl_lti_step(m, u); /* samples u[8 j] */
        double y = drl_act_step(a, u);
        if (y != want) fail_msg("k %d: got %.17g want %.17g", k, y, want);
        if (k % 8 != 0) assert_true(y == yprev);
        else if (k > 0) assert_true(y != yprev);
        yprev = y;
    }
    free(a);
    free(m);
}

static void set_rate_also_holds_switched_pairs(void **state)
{
    (void)state;
    drl_tf up, down;
    lag1(&up, 1.0, 0.1, 0.0, 0.02);
    lag1(&down, 0.7, 0.3, 0.0, 0.02);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_switched(a, DRL_ACT_BUMPLESS, &up, &down,
                                           0.0, &err),
                     DRL_OK);
    assert_int_equal(drl_act_set_rate(a, 0.005, &err), DRL_OK);
    assert_int_equal(a->div, 4);
    double yprev = 0.0;
    for (int k = 0; k < 200; k++) {
        double y = drl_act_step(a, k < 100 ? 1.0 : 0.0);
        if (k % 4 != 0) assert_true(y == yprev);
        yprev = y;
    }
    free(a);
}

static void set_rate_rejects_non_multiple(void **state)
{
    (void)state;
    drl_tf tf;
    lag1(&tf, 1.0, 0.5, 0.0, 0.003);
    drl_act *a = xmalloc(sizeof *a);
    drl_err err;
    assert_int_equal(drl_act_init_single(a, &tf, &err), DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_act_set_rate(a, 0.0025, &err), DRL_EINVAL);
    assert_msg_has(&err, "whole multiple");
    /* a model faster than the plant is not a multiple either */
    lag1(&tf, 1.0, 0.5, 0.0, 0.001);
    assert_int_equal(drl_act_init_single(a, &tf, &err), DRL_OK);
    assert_int_equal(drl_act_set_rate(a, 0.0025, &err), DRL_EINVAL);
    /* equal rates: every step computes */
    lag1(&tf, 1.0, 0.5, 0.0, 0.0025);
    assert_int_equal(drl_act_init_single(a, &tf, &err), DRL_OK);
    assert_int_equal(drl_act_set_rate(a, 0.0025, &err), DRL_OK);
    assert_int_equal(a->div, 1);
    free(a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(single_actuator_equals_lti),
        cmocka_unit_test(switched_init_rejects_bad_kind_deadband_and_rates),
        cmocka_unit_test(thesis_rising_uses_up_falling_uses_down),
        cmocka_unit_test(thesis_deadband_counts_as_zero_and_picks_up),
        cmocka_unit_test(thesis_zero_alpha_follows_zero_picks_up),
        cmocka_unit_test(thesis_output_jumps_bumpless_does_not),
        cmocka_unit_test(set_rate_50hz_model_on_400hz_plant_holds_8_steps),
        cmocka_unit_test(set_rate_also_holds_switched_pairs),
        cmocka_unit_test(set_rate_rejects_non_multiple),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
