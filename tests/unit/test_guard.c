/* test_guard.c - the field interlocks: whatever the controller computes,
 * the command is inside its limits and slew; stale, NaN, out-of-range,
 * frozen or implausibly fast sensor data turns into the safe action,
 * which holds until the data is good and the run is re-armed */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "field/drl_field.h"

enum { C_FEED = 3, C_RPM = 5, C_PROT = 7 };
#define T 0.01 /* the control period */

static void cfg_default(drl_guard_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->feed = (drl_cmd_limit){0, 3000, 2000}; /* psi, psi/s */
    c->rpm = (drl_cmd_limit){0, 130, 50};
    c->nsens = 1;
    c->sens[0] = (drl_sensor_check){C_PROT, 0, 5000, 20000, 0.5};
    c->watchdog = 0.05;
    c->safe = DRL_SAFE_RAMP;
    c->ramp_rate = 1000;
}

static void sens(double *s, double prot)
{
    for (int i = 0; i < DRL_NCOLS; i++) s[i] = 0;
    s[C_PROT] = prot;
}

static void commands_stay_inside_their_limits_and_slew(void **st)
{
    (void)st;
    drl_guard_cfg c;
    cfg_default(&c);
    drl_guard g;
    drl_err e;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
    double s[DRL_NCOLS], f, r;
    double feed_seen = 0;
    for (int k = 0; k < 300; k++) {
        sens(s, 2000 + k); /* changing, fresh, in range */
        int ev = drl_guard_step(&g, k * T, s, 1, 1e9, -50, &f, &r);
        assert_true(f >= 0 && f <= 3000 && r >= 0 && r <= 130);
        /* no faster than 2000 psi/s: 20 psi a period */
        assert_true(f - feed_seen <= 20 + 1e-9);
        feed_seen = f;
        assert_false(ev & DRL_EV_SAFE);
        if (k > 0) assert_true(ev & DRL_EV_CLAMP);
    }
    assert_true(fabs(f - 3000) < 1e-9); /* reached the limit */
    assert_true(r == 0);
    /* a NaN command holds the last one */
    sens(s, 2400);
    drl_guard_step(&g, 300 * T, s, 1, NAN, NAN, &f, &r);
    assert_true(fabs(f - 3000) < 1e-9 && r == 0);
}

static void the_watchdog_ramps_the_feed_down_within_its_period(void **st)
{
    (void)st;
    drl_guard_cfg c;
    cfg_default(&c);
    drl_guard g;
    drl_err e;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
    double s[DRL_NCOLS], f = 0, r = 0;
    int k = 0;
    for (; k < 200; k++) {
        sens(s, 2000 + k);
        drl_guard_step(&g, k * T, s, 1, 2000, 100, &f, &r);
    }
    assert_true(fabs(f - 2000) < 1e-9);
    /* the data stops: within the 50 ms watchdog the safe ramp takes over */
    int tripped_at = -1;
    for (int j = 0; j < 10; j++, k++) {
        int ev = drl_guard_step(&g, k * T, s, 0, 2000, 100, &f, &r);
        if ((ev & DRL_EV_SAFE) && tripped_at < 0) {
            tripped_at = j;
            assert_true(ev & DRL_EV_WATCHDOG);
        }
    }
    assert_true(tripped_at >= 4 && tripped_at <= 6);
    /* 1000 psi/s down from 2000: 10 psi a period; rpm held */
    assert_true(f < 2000 && f > 1900);
    for (int j = 0; j < 300; j++, k++) drl_guard_step(&g, k * T, s, 0, 2000, 100, &f, &r);
    assert_true(f == 0);
    assert_true(fabs(r - 100) < 1e-9);
    /* fresh data again: re-arming is allowed, and control resumes */
    sens(s, 2500);
    assert_int_equal(drl_guard_rearm(&g, k * T, s, 1), 1);
    drl_guard_step(&g, k * T, s, 1, 2000, 100, &f, &r);
    assert_true(f > 0 && f <= 20 + 1e-9); /* from 0, within its slew */
}

static void bad_sensor_data_trips_the_safe_action(void **st)
{
    (void)st;
    static const struct { const char *name; double v; int ev; } cases[] = {
        {"nan", NAN, DRL_EV_NAN},
        {"infinite", INFINITY, DRL_EV_NAN},
        {"range", 6000, DRL_EV_RANGE},
        {"negative", -10, DRL_EV_RANGE},
        {"rate", 2000 + 500, DRL_EV_RATE}, /* 500 psi in 10 ms: 50000 psi/s */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        drl_guard_cfg c;
        cfg_default(&c);
        drl_guard g;
        drl_err e;
        assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
        double s[DRL_NCOLS], f, r;
        for (int k = 0; k < 10; k++) {
            sens(s, 2000 + 0.5 * k);
            drl_guard_step(&g, k * T, s, 1, 1000, 100, &f, &r);
        }
        sens(s, cases[i].v);
        int ev = drl_guard_step(&g, 10 * T, s, 1, 1000, 100, &f, &r);
        if (!(ev & DRL_EV_SAFE) || !(ev & cases[i].ev))
            fail_msg("%s: events %d", cases[i].name, ev);
        /* while the bad value stays, re-arming is refused */
        assert_int_equal(drl_guard_rearm(&g, 11 * T, s, 1), cases[i].ev == DRL_EV_RATE);
    }
}

static void a_frozen_sensor_trips_and_must_move_before_rearming(void **st)
{
    (void)st;
    drl_guard_cfg c;
    cfg_default(&c);
    drl_guard g;
    drl_err e;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
    double s[DRL_NCOLS], f, r;
    int k = 0, trip = -1;
    for (; k < 200; k++) {
        sens(s, k < 50 ? 2000 + k : 2049); /* stuck from k = 50 */
        int ev = drl_guard_step(&g, k * T, s, 1, 1000, 100, &f, &r);
        if ((ev & DRL_EV_FROZEN) && trip < 0) trip = k;
    }
    /* frozen for more than 0.5 s: about 50 periods after it stuck */
    assert_true(trip >= 99 && trip <= 102);
    assert_int_equal(drl_guard_rearm(&g, k * T, s, 1), 0);
    sens(s, 2051);
    drl_guard_step(&g, k * T, s, 1, 1000, 100, &f, &r);
    k++;
    assert_int_equal(drl_guard_rearm(&g, k * T, s, 1), 1);
}

static void hold_and_retract_are_the_other_safe_actions(void **st)
{
    (void)st;
    for (int mode = 0; mode < 2; mode++) {
        drl_guard_cfg c;
        cfg_default(&c);
        c.safe = mode ? DRL_SAFE_RETRACT : DRL_SAFE_HOLD;
        c.retract_feed = 0;
        drl_guard g;
        drl_err e;
        assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
        double s[DRL_NCOLS], f = 0, r = 0;
        int k = 0;
        for (; k < 250; k++) { /* rpm reaches 100 at 50 rpm/s */
            sens(s, 2000 + k);
            drl_guard_step(&g, k * T, s, 1, 1500, 100, &f, &r);
        }
        sens(s, NAN);
        drl_guard_step(&g, k * T, s, 1, 2500, 120, &f, &r);
        k++;
        if (mode == 0) assert_true(fabs(f - 1500) < 1e-9 && fabs(r - 100) < 1e-9);
        else assert_true(fabs(f - 1480) < 1e-9); /* toward 0 within its slew */
        for (int j = 0; j < 200; j++, k++) drl_guard_step(&g, k * T, s, 1, 2500, 120, &f, &r);
        if (mode == 1) assert_true(f == 0);
        else assert_true(fabs(f - 1500) < 1e-9);
    }
}

static void bad_settings_are_refused(void **st)
{
    (void)st;
    drl_guard_cfg c;
    drl_guard g;
    drl_err e;
    cfg_default(&c);
    c.feed.lo = 5000;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "feed limits 5000 .. 3000") != NULL);
    cfg_default(&c);
    c.watchdog = 0;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_EINVAL);
    cfg_default(&c);
    c.ramp_rate = 0;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_EINVAL);
    cfg_default(&c);
    c.sens[0].lo = 10;
    c.sens[0].hi = 1;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_EINVAL);
}

static void a_signal_that_must_be_finite_trips_though_no_check_lists_it(void **st)
{
    (void)st;
    drl_guard_cfg c;
    cfg_default(&c);
    c.finite = 1u << C_RPM; /* the run adds what its controller reads */
    drl_guard g;
    drl_err e;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_OK);
    double s[DRL_NCOLS], f, r;
    sens(s, 1000);
    assert_int_equal(drl_guard_step(&g, 0, s, 1, 100, 50, &f, &r) & DRL_EV_SAFE, 0);
    s[C_RPM] = NAN;
    int ev = drl_guard_step(&g, T, s, 1, 100, 50, &f, &r);
    assert_true(ev & DRL_EV_SAFE);
    assert_true(ev & DRL_EV_NAN);
    assert_int_equal(g.why_signal, C_RPM);
    /* not good again until rpm is a number */
    assert_false(drl_guard_good(&g, 2 * T, s, 1));
    s[C_RPM] = 60;
    assert_true(drl_guard_good(&g, 3 * T, s, 1));
    c.finite = 1u << DRL_NCOLS;
    assert_int_equal(drl_guard_init(&g, &c, &e), DRL_EINVAL);
}

static void a_subnormal_float_register_reads_as_no_value(void **st)
{
    (void)st;
    drl_mb_point p = {C_PROT, DRL_MB_INPUT, 0, DRL_MB_F32, DRL_MB_ABCD, 1, 0};
    unsigned short r[2] = {0x0001, 0x0000}; /* 2^-133: subnormal */
    assert_true(isnan(drl_mb_decode(&p, r)));
    r[0] = 0x0080; /* 2^-126: the smallest normal float */
    assert_false(isnan(drl_mb_decode(&p, r)));
    r[0] = 0; /* zero is a value */
    assert_true(drl_mb_decode(&p, r) == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(commands_stay_inside_their_limits_and_slew),
        cmocka_unit_test(the_watchdog_ramps_the_feed_down_within_its_period),
        cmocka_unit_test(bad_sensor_data_trips_the_safe_action),
        cmocka_unit_test(a_frozen_sensor_trips_and_must_move_before_rearming),
        cmocka_unit_test(hold_and_retract_are_the_other_safe_actions),
        cmocka_unit_test(bad_settings_are_refused),
        cmocka_unit_test(a_signal_that_must_be_finite_trips_though_no_check_lists_it),
        cmocka_unit_test(a_subnormal_float_register_reads_as_no_value),
    };
    return cmocka_run_group_tests_name("guard", tests, NULL, NULL);
}
