/* test_blocks.c - saturation, slew limiter, deadband, transport delay and
 * the piecewise-constant schedules. */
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

/* --------------------------------------------------------------- sat */

static void sat_clamps_to_limits(void **state)
{
    (void)state;
    drl_sat s;
    drl_err err;
    assert_int_equal(drl_sat_init(&s, -2.0, 3.0, &err), DRL_OK);
    assert_true(drl_sat_step(&s, -5.0) == -2.0);
    assert_true(drl_sat_step(&s, 7.0) == 3.0);
    assert_true(drl_sat_step(&s, 1.25) == 1.25);
    assert_true(drl_sat_step(&s, -2.0) == -2.0);
    assert_true(drl_sat_step(&s, 3.0) == 3.0);
    /* equal limits are a valid (constant) saturation */
    assert_int_equal(drl_sat_init(&s, 1.0, 1.0, &err), DRL_OK);
    assert_true(drl_sat_step(&s, -9.0) == 1.0);
}

static void sat_rejects_inverted_or_nan_limits(void **state)
{
    (void)state;
    drl_sat s;
    drl_err err;
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sat_init(&s, 3.0, -2.0, &err), DRL_EINVAL);
    assert_int_equal(err.code, DRL_EINVAL);
    assert_msg_has(&err, "lower limit");
    assert_int_equal(drl_sat_init(&s, NAN, 1.0, &err), DRL_EINVAL);
    assert_int_equal(drl_sat_init(&s, 0.0, NAN, &err), DRL_EINVAL);
}

/* -------------------------------------------------------------- slew */

static void slew_ramps_up_and_down_at_separate_rates(void **state)
{
    (void)state;
    drl_slew s;
    drl_err err;
    /* binary-exact steps: rise 2 * 0.25 = 0.5, fall 1 * 0.25 = 0.25 */
    const double up = 2.0, down = 1.0, dt = 0.25;
    assert_int_equal(drl_slew_init(&s, up, down, dt, &err), DRL_OK);
    drl_slew_reset(&s, 0.0);
    for (int k = 1; k <= 8; k++)
        assert_true(drl_slew_step(&s, 10.0) == (double)k * up * dt);
    double top = 8 * up * dt; /* 4 */
    for (int k = 1; k <= 8; k++)
        assert_true(drl_slew_step(&s, -10.0) == top - (double)k * down * dt);
}

static void slew_passes_small_changes_unchanged(void **state)
{
    (void)state;
    drl_slew s;
    drl_err err;
    assert_int_equal(drl_slew_init(&s, 2.0, 1.0, 0.25, &err), DRL_OK);
    drl_slew_reset(&s, 1.0);
    assert_true(drl_slew_step(&s, 1.375) == 1.375); /* +0.375 < 0.5 */
    assert_true(drl_slew_step(&s, 1.125) == 1.125); /* -0.25 == fall */
    assert_true(drl_slew_step(&s, 1.125) == 1.125);
}

static void slew_rejects_nonpositive_rates_and_dt(void **state)
{
    (void)state;
    drl_slew s;
    drl_err err;
    assert_int_equal(drl_slew_init(&s, 0.0, 1.0, 0.1, &err), DRL_EINVAL);
    assert_msg_has(&err, "rising");
    assert_int_equal(drl_slew_init(&s, 1.0, -1.0, 0.1, &err), DRL_EINVAL);
    assert_msg_has(&err, "falling");
    assert_int_equal(drl_slew_init(&s, 1.0, 1.0, 0.0, &err), DRL_EINVAL);
    assert_msg_has(&err, "sample time");
    assert_int_equal(drl_slew_init(&s, NAN, 1.0, 0.1, &err), DRL_EINVAL);
}

/* ---------------------------------------------------------- deadband */

static void deadband_zero_kind_zeroes_inside_passes_outside(void **state)
{
    (void)state;
    drl_deadband d;
    drl_err err;
    assert_int_equal(drl_deadband_init(&d, 250.0, DRL_DB_ZERO, &err), DRL_OK);
    assert_true(drl_deadband_step(&d, 0.0) == 0.0);
    assert_true(drl_deadband_step(&d, 249.9) == 0.0);
    assert_true(drl_deadband_step(&d, -249.9) == 0.0);
    assert_true(drl_deadband_step(&d, 250.0) == 250.0); /* |x| < w only */
    assert_true(drl_deadband_step(&d, 300.0) == 300.0);
    assert_true(drl_deadband_step(&d, -300.0) == -300.0);
}

static void deadband_shift_kind_is_continuous(void **state)
{
    (void)state;
    drl_deadband d;
    drl_err err;
    const double w = 2.0;
    assert_int_equal(drl_deadband_init(&d, w, DRL_DB_SHIFT, &err), DRL_OK);
    assert_true(drl_deadband_step(&d, 1.5) == 0.0);
    assert_true(drl_deadband_step(&d, -1.5) == 0.0);
    assert_true(drl_deadband_step(&d, 5.0) == 5.0 - w);
    assert_true(drl_deadband_step(&d, -5.0) == -5.0 + w);
    assert_true(drl_deadband_step(&d, w) == 0.0);
    /* continuity at the band edge */
    assert_true(fabs(drl_deadband_step(&d, w + 1e-9)) < 2e-9);
    assert_true(fabs(drl_deadband_step(&d, -w - 1e-9)) < 2e-9);
}

static void deadband_rejects_negative_width_and_unknown_kind(void **state)
{
    (void)state;
    drl_deadband d;
    drl_err err;
    assert_int_equal(drl_deadband_init(&d, -1.0, DRL_DB_ZERO, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "width");
    assert_int_equal(drl_deadband_init(&d, 1.0, (drl_db_kind)7, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "kind");
    assert_int_equal(drl_deadband_init(&d, 0.0, DRL_DB_SHIFT, &err), DRL_OK);
    assert_true(drl_deadband_step(&d, -0.5) == -0.5);
}

/* ------------------------------------------------------------- delay */

static void check_delay(int n)
{
    drl_delay *d = malloc(sizeof *d);
    assert_non_null(d);
    drl_err err;
    assert_int_equal(drl_delay_init(d, n, &err), DRL_OK);
    const double x0 = -7.0;
    drl_delay_reset(d, x0);
    const int len = 3 * n + 20;
    for (int k = 0; k < len; k++) {
        double x = 1.0 + k; /* distinct input samples */
        double y = drl_delay_step(d, x);
        double want = k - n >= 0 ? 1.0 + (k - n) : x0;
        if (y != want) fail_msg("n %d, k %d: got %g want %g", n, k, y, want);
    }
    free(d);
}

static void delay_is_exactly_n_samples(void **state)
{
    (void)state;
    check_delay(1);
    check_delay(2);
    check_delay(17);
}

static void delay_zero_samples_passes_through(void **state)
{
    (void)state;
    check_delay(0);
}

static void delay_max_samples_is_exact(void **state)
{
    (void)state;
    check_delay(DRL_DELAY_MAX);
}

static void delay_rejects_negative_and_above_max(void **state)
{
    (void)state;
    drl_delay *d = malloc(sizeof *d);
    assert_non_null(d);
    drl_err err;
    assert_int_equal(drl_delay_init(d, -1, &err), DRL_EINVAL);
    assert_msg_has(&err, "delay");
    assert_int_equal(drl_delay_init(d, DRL_DELAY_MAX + 1, &err), DRL_EINVAL);
    assert_msg_has(&err, "delay");
    free(d);
}

/* ---------------------------------------------------------- schedule */

static void sched_by_time_is_piecewise_constant(void **state)
{
    (void)state;
    drl_sched *s = malloc(sizeof *s);
    assert_non_null(s);
    drl_err err;
    const double x[3] = {10.0, 20.0, 30.0}, v[3] = {100.0, 200.0, 300.0};
    assert_int_equal(drl_sched_init(s, 0, x, v, 3, &err), DRL_OK);
    assert_int_equal(s->by_depth, 0);
    assert_true(drl_sched_at(s, 0.0, NULL) == 100.0); /* before: first */
    assert_true(drl_sched_at(s, -5.0, NULL) == 100.0);
    assert_true(drl_sched_at(s, 10.0, NULL) == 100.0);
    assert_true(drl_sched_at(s, 19.999, NULL) == 100.0);
    assert_true(drl_sched_at(s, 20.0, NULL) == 200.0); /* from x[i] on */
    assert_true(drl_sched_at(s, 29.0, NULL) == 200.0);
    assert_true(drl_sched_at(s, 30.0, NULL) == 300.0);
    assert_true(drl_sched_at(s, 1e9, NULL) == 300.0);
    free(s);
}

static void sched_hint_walks_both_ways(void **state)
{
    (void)state;
    drl_sched *s = malloc(sizeof *s);
    assert_non_null(s);
    drl_err err;
    const double x[4] = {0.0, 1.0, 2.0, 3.0}, v[4] = {5.0, 6.0, 7.0, 8.0};
    assert_int_equal(drl_sched_init(s, 1, x, v, 4, &err), DRL_OK);
    assert_int_equal(s->by_depth, 1);
    int hint = 0;
    assert_true(drl_sched_at(s, 2.5, &hint) == 7.0);
    assert_int_equal(hint, 2);
    assert_true(drl_sched_at(s, 0.5, &hint) == 5.0); /* backwards */
    assert_int_equal(hint, 0);
    hint = 3;
    assert_true(drl_sched_at(s, 1.0, &hint) == 6.0);
    assert_int_equal(hint, 1);
    hint = 99; /* a bad hint is ignored */
    assert_true(drl_sched_at(s, 3.5, &hint) == 8.0);
    assert_int_equal(hint, 3);
    hint = -4;
    assert_true(drl_sched_at(s, -1.0, &hint) == 5.0);
    assert_int_equal(hint, 0);
    free(s);
}

static void sched_rejects_out_of_order_naming_the_step(void **state)
{
    (void)state;
    drl_sched *s = malloc(sizeof *s);
    assert_non_null(s);
    drl_err err;
    const double x[4] = {0.0, 5.0, 5.0, 9.0}, v[4] = {1, 2, 3, 4};
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sched_init(s, 0, x, v, 4, &err), DRL_EINVAL);
    assert_msg_has(&err, "step 3");
    assert_msg_has(&err, "time");
    const double xd[3] = {0.0, 5.0, 4.0};
    assert_int_equal(drl_sched_init(s, 1, xd, v, 3, &err), DRL_EINVAL);
    assert_msg_has(&err, "step 3");
    assert_msg_has(&err, "depth");
    free(s);
}

static void sched_rejects_empty_too_long_and_nonfinite(void **state)
{
    (void)state;
    drl_sched *s = malloc(sizeof *s);
    assert_non_null(s);
    drl_err err;
    const double x[2] = {0.0, 1.0}, v[2] = {1.0, NAN};
    assert_int_equal(drl_sched_init(s, 0, x, v, 0, &err), DRL_EINVAL);
    assert_int_equal(drl_sched_init(s, 0, x, v, 2, &err), DRL_EINVAL);
    assert_msg_has(&err, "step 2");
    static double bx[DRL_SCHED_MAX + 1], bv[DRL_SCHED_MAX + 1];
    for (int i = 0; i <= DRL_SCHED_MAX; i++) bx[i] = i, bv[i] = i;
    assert_int_equal(drl_sched_init(s, 0, bx, bv, DRL_SCHED_MAX + 1, &err),
                     DRL_EINVAL);
    assert_int_equal(drl_sched_init(s, 0, bx, bv, DRL_SCHED_MAX, &err),
                     DRL_OK);
    assert_true(drl_sched_at(s, DRL_SCHED_MAX - 0.5, NULL) ==
                DRL_SCHED_MAX - 1.0);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sat_clamps_to_limits),
        cmocka_unit_test(sat_rejects_inverted_or_nan_limits),
        cmocka_unit_test(slew_ramps_up_and_down_at_separate_rates),
        cmocka_unit_test(slew_passes_small_changes_unchanged),
        cmocka_unit_test(slew_rejects_nonpositive_rates_and_dt),
        cmocka_unit_test(deadband_zero_kind_zeroes_inside_passes_outside),
        cmocka_unit_test(deadband_shift_kind_is_continuous),
        cmocka_unit_test(deadband_rejects_negative_width_and_unknown_kind),
        cmocka_unit_test(delay_is_exactly_n_samples),
        cmocka_unit_test(delay_zero_samples_passes_through),
        cmocka_unit_test(delay_max_samples_is_exact),
        cmocka_unit_test(delay_rejects_negative_and_above_max),
        cmocka_unit_test(sched_by_time_is_piecewise_constant),
        cmocka_unit_test(sched_hint_walks_both_ways),
        cmocka_unit_test(sched_rejects_out_of_order_naming_the_step),
        cmocka_unit_test(sched_rejects_empty_too_long_and_nonfinite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
