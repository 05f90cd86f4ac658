/* test_piv.c - the PIV controller (Eq. 21): validation, P/I/V terms,
 * integrator limits and preload, anti-windup choices, bumpless tracking */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "drl.h"

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

static void assert_close(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.17g, want %.17g (tol %g)", got, want, tol);
}

static drl_pivcfg base_cfg(void)
{
    drl_pivcfg c;
    drl_pivcfg_default(&c);
    c.ts = 0.1;
    return c;
}

static void init_ok(drl_piv *p, const drl_pivcfg *c)
{
    drl_err err;
    drl_status st = drl_piv_init(p, c, &err);
    if (st != DRL_OK) fail_msg("drl_piv_init: %s", err.msg);
}

/* -------------------------------------------------------- validation */

static void piv_init_rejects_inverted_output_limits(void **state)
{
    (void)state;
    drl_piv p;
    drl_err err;
    drl_pivcfg c = base_cfg();
    c.umin = 10.0;
    c.umax = 1.0;
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_int_equal(err.code, DRL_EINVAL);
    assert_msg_has(&err, "output limits");
    c.umin = NAN;
    c.umax = 1.0;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "output limits");
}

static void piv_init_rejects_inverted_integrator_limits(void **state)
{
    (void)state;
    drl_piv p;
    drl_err err;
    drl_pivcfg c = base_cfg();
    c.imin = 6000.0;
    c.imax = 1500.0;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "integrator limits");
}

static void piv_init_rejects_nonpositive_ts(void **state)
{
    (void)state;
    drl_piv p;
    drl_err err;
    drl_pivcfg c = base_cfg();
    const double bad[] = {0.0, -0.05, NAN, INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        c.ts = bad[i];
        memset(&err, 0, sizeof err);
        assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
        assert_msg_has(&err, "ts");
    }
}

static void piv_init_rejects_nan_gain_naming_it(void **state)
{
    (void)state;
    drl_piv p;
    drl_err err;
    struct { const char *name; size_t off; } g[] = {
        {"piv: k ", offsetof(drl_pivcfg, k)},
        {"piv: kp ", offsetof(drl_pivcfg, kp)},
        {"piv: ki ", offsetof(drl_pivcfg, ki)},
        {"piv: kv ", offsetof(drl_pivcfg, kv)},
        {"piv: tau ", offsetof(drl_pivcfg, tau)},
        {"piv: preload ", offsetof(drl_pivcfg, preload)},
    };
    for (size_t i = 0; i < sizeof g / sizeof g[0]; i++) {
        drl_pivcfg c = base_cfg();
        double nan_v = NAN;
        memcpy((char *)&c + g[i].off, &nan_v, sizeof nan_v);
        memset(&err, 0, sizeof err);
        assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
        assert_msg_has(&err, g[i].name);
    }
}

static void piv_init_rejects_negative_tau_vmax_and_bad_aw(void **state)
{
    (void)state;
    drl_piv p;
    drl_err err;
    drl_pivcfg c = base_cfg();
    c.tau = -1;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "tau");
    c = base_cfg();
    c.vmax = -1;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "vmax");
    c = base_cfg();
    c.aw = DRL_AW_BACKCALC;
    c.tt = 0;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "tt");
    c = base_cfg();
    c.aw = DRL_AW_CONDITIONAL;
    c.cond_band = -1;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
    assert_msg_has(&err, "cond_band");
    c = base_cfg();
    c.aw = (drl_aw)42;
    assert_int_equal(drl_piv_init(&p, &c, &err), DRL_EINVAL);
}

/* ------------------------------------------------------ known answers */

static void piv_p_only_known_answer(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.k = 1.5;
    c.kp = 2.0;
    init_ok(&p, &c);
    for (int n = 0; n < 5; n++)
        assert_close(drl_piv_step(&p, 10.0, 4.0), 1.5 * 2.0 * 6.0, 1e-12);
    assert_close(drl_piv_step(&p, 4.0, 10.0), -1.5 * 2.0 * 6.0, 1e-12);
    assert_close(p.i, 0.0, 0.0);
}

static void piv_integral_per_second_known_answer(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.k = 2.0;
    c.kp = 0.5;
    c.ki = 3.0;
    c.ts = 0.05;
    init_ok(&p, &c);
    const double e = 0.5;
    for (int n = 1; n <= 40; n++) {
        double u = drl_piv_step(&p, 1.0 + e, 1.0);
        double i = n * c.k * c.ki * e * c.ts; /* K Ki \int e dt */
        assert_close(p.i, i, 1e-12);
        assert_close(u, c.k * c.kp * e + i, 1e-12);
    }
}

static void piv_integral_per_sample_known_answer(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.k = 2.0;
    c.ki = 3.0;
    c.ts = 0.05;
    c.ki_per_sample = 1;
    init_ok(&p, &c);
    const double e = -0.25;
    for (int n = 1; n <= 40; n++) {
        double u = drl_piv_step(&p, 0.0, -e);
        assert_close(u, n * c.k * c.ki * e, 1e-12); /* no ts factor */
    }
}

static void piv_reset_sets_integrator_to_clamped_preload(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.imin = 1500.0;
    c.imax = 6000.0;
    c.preload = 2000.0;
    init_ok(&p, &c);
    assert_close(p.i, 2000.0, 0.0);
    assert_close(drl_piv_step(&p, 1.0, 1.0), 2000.0, 0.0); /* e = 0 */
    c.preload = 0.0; /* below imin: clamped up */
    init_ok(&p, &c);
    assert_close(p.i, 1500.0, 0.0);
    c.preload = 9000.0; /* above imax: clamped down */
    init_ok(&p, &c);
    assert_close(p.i, 6000.0, 0.0);
    /* reset after running returns to the preload */
    c.preload = 2000.0;
    c.ki = 10.0;
    init_ok(&p, &c);
    for (int n = 0; n < 10; n++) drl_piv_step(&p, 5.0, 0.0);
    assert_true(p.i > 2000.0);
    drl_piv_reset(&p);
    assert_close(p.i, 2000.0, 0.0);
}

static void piv_integrator_limits_clamp_the_integral(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.ki = 10.0;
    c.imin = -2.0;
    c.imax = 3.0;
    init_ok(&p, &c);
    for (int n = 0; n < 100; n++) drl_piv_step(&p, 1.0, 0.0);
    assert_close(p.i, 3.0, 0.0);
    assert_close(p.u, 3.0, 0.0);
    for (int n = 0; n < 100; n++) drl_piv_step(&p, 0.0, 1.0);
    assert_close(p.i, -2.0, 0.0);
}

/* ------------------------------------------------------- velocity term */

static void piv_setpoint_step_gives_no_velocity_kick(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 1.0;
    c.kv = 2.0;
    init_ok(&p, &c);
    const double y = 1.0;
    for (int n = 0; n < 3; n++)
        assert_close(drl_piv_step(&p, 1.0, y), 0.0, 1e-15);
    /* r jumps 1 -> 5: only the proportional term answers */
    assert_close(drl_piv_step(&p, 5.0, y), c.kp * 4.0, 1e-12);
    assert_close(drl_piv_step(&p, 5.0, y), c.kp * 4.0, 1e-12);
}

static void piv_output_step_gives_velocity_kick_against_rise(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 1.0;
    c.kv = 2.0;
    init_ok(&p, &c);
    for (int n = 0; n < 3; n++) drl_piv_step(&p, 0.0, 0.0);
    /* y rises 0 -> 1 with kv > 0: u falls by kv dy/dt */
    double u = drl_piv_step(&p, 0.0, 1.0);
    assert_close(u, -c.kp * 1.0 - c.kv * 1.0 / c.ts, 1e-12);
    assert_true(u < -c.kp * 1.0);
    /* y then holds: the kick is gone */
    assert_close(drl_piv_step(&p, 0.0, 1.0), -c.kp * 1.0, 1e-12);
    /* y falls: u rises */
    u = drl_piv_step(&p, 0.0, 0.5);
    assert_close(u, -c.kp * 0.5 + c.kv * 0.5 / c.ts, 1e-12);
}

static void piv_first_sample_after_reset_has_no_velocity_kick(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kv = 5.0;
    init_ok(&p, &c);
    assert_close(drl_piv_step(&p, 0.0, 100.0), 0.0, 0.0);
}

static void piv_velocity_uses_filtered_output(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kv = 2.0;
    c.tau = 0.3;
    init_ok(&p, &c);
    const double a = exp(-c.ts / c.tau);
    drl_piv_step(&p, 0.0, 0.0);
    double u1 = drl_piv_step(&p, 0.0, 1.0); /* yf: 0 -> 1 - a */
    assert_close(u1, -c.kv * (1.0 - a) / c.ts, 1e-12);
    double u2 = drl_piv_step(&p, 0.0, 1.0); /* yf: 1 - a -> 1 - a^2 */
    assert_close(u2, -c.kv * a * (1.0 - a) / c.ts, 1e-12);
    assert_close(p.yf, 1.0 - a * a, 1e-15);
}

static void piv_vmax_limits_velocity_term(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 1.0;
    c.kv = 2.0;
    c.vmax = 5.0; /* raw kick would be 2 * 1 / 0.1 = 20 */
    init_ok(&p, &c);
    drl_piv_step(&p, 0.0, 0.0);
    assert_close(drl_piv_step(&p, 0.0, 1.0), -1.0 - 5.0, 1e-12);
    assert_close(drl_piv_step(&p, 0.0, 0.0), 0.0 + 5.0, 1e-12);
    /* a small rate passes unlimited: 2 * 0.1 / 0.1 = 2 < 5 */
    assert_close(drl_piv_step(&p, 0.0, 0.1), -0.1 - 2.0, 1e-12);
}

/* ---------------------------------------------------------- anti-windup */

static drl_pivcfg aw_cfg(drl_aw aw)
{
    drl_pivcfg c = base_cfg();
    c.ki = 1.0;  /* i grows 0.1 per sample for e = 1 */
    c.umin = -1.0;
    c.umax = 1.0;
    c.aw = aw;
    return c;
}

static void aw_none_integrates_while_saturated(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = aw_cfg(DRL_AW_NONE);
    init_ok(&p, &c);
    for (int n = 1; n <= 50; n++) {
        double u = drl_piv_step(&p, 1.0, 0.0);
        assert_close(p.i, n * 0.1, 1e-12);
        assert_close(u, fmin(n * 0.1, 1.0), 1e-12);
    }
    assert_close(p.u_unsat, 5.0, 1e-12);
    /* wound up: reversing the error does not unsaturate at once */
    drl_piv_step(&p, 0.0, 1.0);
    assert_close(p.u, 1.0, 0.0);
}

static void aw_clamp_stops_integrating_into_saturation(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = aw_cfg(DRL_AW_CLAMP);
    init_ok(&p, &c);
    for (int n = 1; n <= 50; n++) drl_piv_step(&p, 1.0, 0.0);
    /* the integrator stopped within one increment of the limit */
    assert_true(p.i <= c.umax + 1e-12);
    assert_true(p.i > c.umax - 0.1 - 1e-12);
    double held = p.i;
    drl_piv_step(&p, 1.0, 0.0);
    assert_true(p.i == held);
    /* the error reverses: integration resumes at once, leaving saturation */
    double u = drl_piv_step(&p, 0.0, 1.0);
    assert_close(p.i, held - 0.1, 1e-12);
    assert_true(u < c.umax);
    /* the same in the negative direction */
    for (int n = 0; n < 50; n++) drl_piv_step(&p, 0.0, 1.0);
    assert_true(p.i >= c.umin - 1e-12);
    assert_true(p.i < c.umin + 0.1 + 1e-12);
}

static void aw_backcalc_bleeds_integrator_toward_saturation(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.aw = DRL_AW_BACKCALC;
    c.umax = 5.0;
    c.tt = 1.0;
    c.preload = 10.0; /* integrator above the limit, no integral action */
    init_ok(&p, &c);
    const double g = 1.0 - c.ts / c.tt;
    for (int n = 1; n <= 30; n++) {
        drl_piv_step(&p, 0.0, 0.0);
        assert_close(p.i, 5.0 + 5.0 * pow(g, n), 1e-12);
        assert_close(p.u, 5.0, 0.0);
    }
    /* with integral action the integrator settles at umax + K Ki e Tt */
    c.ki = 2.0;
    c.preload = 0.0;
    init_ok(&p, &c);
    for (int n = 0; n < 2000; n++) drl_piv_step(&p, 1.0, 0.0);
    assert_close(p.i, c.umax + c.k * c.ki * 1.0 * c.tt, 1e-9);
}

static void aw_conditional_integrates_only_inside_band(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.ki = 1.0;
    c.aw = DRL_AW_CONDITIONAL;
    c.cond_band = 0.5;
    init_ok(&p, &c);
    drl_piv_step(&p, 1.0, 0.0); /* |e| = 1 > band */
    assert_close(p.i, 0.0, 0.0);
    drl_piv_step(&p, 0.0, 1.0);
    assert_close(p.i, 0.0, 0.0);
    drl_piv_step(&p, 0.4, 0.0); /* inside */
    assert_close(p.i, 0.4 * c.ts, 1e-15);
    drl_piv_step(&p, 0.0, 0.5); /* the edge counts as inside */
    assert_close(p.i, 0.4 * c.ts - 0.5 * c.ts, 1e-15);
}

/* -------------------------------------------------------------- track */

static void piv_track_next_output_equals_value_p_only(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 2.0;
    init_ok(&p, &c);
    drl_piv_step(&p, 3.0, 1.0);
    drl_piv_track(&p, 7.0);
    assert_close(drl_piv_step(&p, 3.0, 1.0), 7.0, 1e-12);
}

static void piv_track_respects_integrator_limits(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 2.0;
    c.imax = 1.0;
    init_ok(&p, &c);
    drl_piv_step(&p, 3.0, 1.0);
    drl_piv_track(&p, 7.0); /* would need i = 3 */
    assert_close(drl_piv_step(&p, 3.0, 1.0), 4.0 + 1.0, 1e-12);
    assert_close(p.i, 1.0, 0.0);
}

/* With integral action the tracked output must still be exact (the step
 * that takes over sets the integrator instead of integrating). */
static void piv_track_next_output_equals_value_with_integral(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.kp = 2.0;
    c.ki = 4.0;
    init_ok(&p, &c);
    drl_piv_step(&p, 3.0, 1.0);
    drl_piv_track(&p, 7.0);
    double u = drl_piv_step(&p, 3.0, 1.0);
    if (fabs(u - 7.0) > 1e-12)
        fail_msg("next output %.17g, tracked value 7 (off by %g = K Ki e ts "
                 "%g)", u, u - 7.0, c.k * c.ki * 2.0 * c.ts);
}

/* a reverse-acting loop (K < 0) winds the other way; the clamp must look
 * at the integrator's increment, not at the error's sign */
static void piv_clamp_recovers_in_reverse_acting_loop(void **state)
{
    (void)state;
    drl_piv p;
    drl_pivcfg c = base_cfg();
    c.k = -1.0;
    c.ki = 1.0;
    c.umin = -1.0;
    c.umax = 1.0;
    c.aw = DRL_AW_CLAMP;
    init_ok(&p, &c);
    for (int i = 0; i < 100; i++) drl_piv_step(&p, 0.0, 1.0); /* e = -1 */
    assert_close(drl_piv_step(&p, 0.0, 1.0), 1.0, 1e-9);
    double held = p.i;
    assert_true(held <= 1.0 + 0.1 + 1e-12); /* stopped near saturation */
    /* the error reverses: the output must leave saturation within a few
     * samples, not after unwinding a large integral */
    int n = 0;
    while (drl_piv_step(&p, 1.0, 0.0) > 0.0 && n < 1000) n++;
    assert_true(n < 20);
}
int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(piv_init_rejects_inverted_output_limits),
        cmocka_unit_test(piv_init_rejects_inverted_integrator_limits),
        cmocka_unit_test(piv_init_rejects_nonpositive_ts),
        cmocka_unit_test(piv_init_rejects_nan_gain_naming_it),
        cmocka_unit_test(piv_init_rejects_negative_tau_vmax_and_bad_aw),
        cmocka_unit_test(piv_p_only_known_answer),
        cmocka_unit_test(piv_integral_per_second_known_answer),
        cmocka_unit_test(piv_integral_per_sample_known_answer),
        cmocka_unit_test(piv_reset_sets_integrator_to_clamped_preload),
        cmocka_unit_test(piv_integrator_limits_clamp_the_integral),
        cmocka_unit_test(piv_setpoint_step_gives_no_velocity_kick),
        cmocka_unit_test(piv_output_step_gives_velocity_kick_against_rise),
        cmocka_unit_test(piv_first_sample_after_reset_has_no_velocity_kick),
        cmocka_unit_test(piv_velocity_uses_filtered_output),
        cmocka_unit_test(piv_vmax_limits_velocity_term),
        cmocka_unit_test(aw_none_integrates_while_saturated),
        cmocka_unit_test(aw_clamp_stops_integrating_into_saturation),
        cmocka_unit_test(aw_backcalc_bleeds_integrator_toward_saturation),
        cmocka_unit_test(aw_conditional_integrates_only_inside_band),
        cmocka_unit_test(piv_track_next_output_equals_value_p_only),
        cmocka_unit_test(piv_track_respects_integrator_limits),
        cmocka_unit_test(piv_track_next_output_equals_value_with_integral),
        cmocka_unit_test(piv_clamp_recovers_in_reverse_acting_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
