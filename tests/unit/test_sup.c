/* test_sup.c - presets, the R/N <-> Prot switching logic, and the two-loop
 * feed controller */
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

/* the thesis' presets: 0.1 in/rev of hysteresis */
static drl_presets presets(void)
{
    drl_presets p;
    p.rn_max = 0.6;
    p.rn_set = 0.5;
    p.pr_max = 3200.0;
    p.pr_set = 2800.0;
    return p;
}

/* ------------------------------------------------------------ presets */

static void presets_check_accepts_thesis_presets(void **state)
{
    (void)state;
    drl_presets p = presets();
    drl_err err;
    assert_int_equal(drl_presets_check(&p, &err), DRL_OK);
}

static void presets_check_rejects_rn_max_not_above_rn_set(void **state)
{
    (void)state;
    drl_err err;
    drl_presets p = presets();
    p.rn_max = p.rn_set; /* no hysteresis */
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
    assert_msg_has(&err, "rn_max");
    p.rn_max = 0.4;
    assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
    assert_msg_has(&err, "rn_max");
    p.rn_max = NAN;
    assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
}

static void presets_check_rejects_nonpositive_values(void **state)
{
    (void)state;
    drl_err err;
    const double bad[] = {0.0, -1.0, NAN};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        drl_presets p = presets();
        p.rn_set = bad[i];
        assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
        assert_msg_has(&err, "rn_set");
        p = presets();
        p.pr_set = bad[i];
        assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
        assert_msg_has(&err, "pr_set");
        p = presets();
        p.pr_max = bad[i];
        assert_int_equal(drl_presets_check(&p, &err), DRL_EINVAL);
        assert_msg_has(&err, "pr_max");
    }
}

static void sup_init_rejects_bad_presets_and_logic(void **state)
{
    (void)state;
    drl_sup s;
    drl_err err;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, (drl_logic)9, &err), DRL_EINVAL);
    assert_msg_has(&err, "logic");
    p.rn_max = 0.1;
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_PLAIN, &err), DRL_EINVAL);
    p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_PLAIN, &err), DRL_OK);
    assert_int_equal(s.mode, 0); /* R/N control by default */
    assert_int_equal(s.switches, 0);
}

/* ------------------------------------------------------ switching logic */

static const double rn_grid[] = {0.3, 0.4999, 0.5, 0.55, 0.6, 0.6001, 0.9};
static const double pr_grid[] = {0.0, 3000.0, 3200.0, 3200.001, 5000.0};
#define NRN (sizeof rn_grid / sizeof rn_grid[0])
#define NPR (sizeof pr_grid / sizeof pr_grid[0])

static void sup_mode0_goes_to_1_iff_rn_below_set_and_prot_above_max(void **state)
{
    (void)state;
    drl_sup s;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_PLAIN, NULL), DRL_OK);
    int n1 = 0;
    for (size_t i = 0; i < NRN; i++)
        for (size_t j = 0; j < NPR; j++) {
            drl_sup_reset(&s);
            double rn = rn_grid[i], prot = pr_grid[j];
            int want = (rn < p.rn_set && prot > p.pr_max) ? 1 : 0;
            assert_int_equal(drl_sup_step(&s, rn, prot), want);
            assert_int_equal(s.mode, want);
            assert_int_equal(s.switches, want);
            n1 += want;
        }
    assert_true(n1 > 0 && n1 < (int)(NRN * NPR));
}

static void sup_mode1_goes_to_0_iff_rn_above_max(void **state)
{
    (void)state;
    drl_sup s;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_PLAIN, NULL), DRL_OK);
    int n0 = 0;
    for (size_t i = 0; i < NRN; i++)
        for (size_t j = 0; j < NPR; j++) {
            drl_sup_reset(&s);
            assert_int_equal(drl_sup_step(&s, 0.1, 9999.0), 1); /* enter 1 */
            double rn = rn_grid[i], prot = pr_grid[j];
            int want = rn > p.rn_max ? 0 : 1; /* prot plays no part */
            assert_int_equal(drl_sup_step(&s, rn, prot), want);
            assert_int_equal(s.switches, want ? 1 : 2);
            n0 += !want;
        }
    assert_true(n0 > 0 && n0 < (int)(NRN * NPR));
}

static void sup_hysteresis_holds_mode_between_rn_set_and_rn_max(void **state)
{
    (void)state;
    drl_sup s;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_SEC74, NULL), DRL_OK);
    /* same measurement, different modes: 0.55 in/rev, high Prot */
    assert_int_equal(drl_sup_step(&s, 0.55, 4000.0), 0);
    assert_int_equal(drl_sup_step(&s, 0.45, 4000.0), 1);
    assert_int_equal(drl_sup_step(&s, 0.55, 4000.0), 1);
    assert_int_equal(drl_sup_step(&s, 0.55, 100.0), 1);
    assert_int_equal(drl_sup_step(&s, 0.65, 100.0), 0);
    assert_int_equal(s.switches, 2);
}

static void sup_sec74_rn_setpoint_is_zero_in_prot_mode(void **state)
{
    (void)state;
    drl_sup s;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_SEC74, NULL), DRL_OK);
    assert_true(drl_sup_rn_setpoint(&s) == p.rn_set);
    drl_sup_step(&s, 0.1, 9999.0);
    assert_int_equal(s.mode, 1);
    assert_true(drl_sup_rn_setpoint(&s) == 0.0);
    drl_sup_step(&s, 0.9, 0.0);
    assert_int_equal(s.mode, 0);
    assert_true(drl_sup_rn_setpoint(&s) == p.rn_set);
}

static void sup_plain_rn_setpoint_is_always_rn_set(void **state)
{
    (void)state;
    drl_sup s;
    drl_presets p = presets();
    assert_int_equal(drl_sup_init(&s, &p, DRL_LOGIC_PLAIN, NULL), DRL_OK);
    assert_true(drl_sup_rn_setpoint(&s) == p.rn_set);
    drl_sup_step(&s, 0.1, 9999.0);
    assert_int_equal(s.mode, 1);
    assert_true(drl_sup_rn_setpoint(&s) == p.rn_set);
}

/* ---------------------------------------------------------- controller */

static void loop_cfgs(drl_pivcfg *rn, drl_pivcfg *pr)
{
    drl_pivcfg_default(rn);
    drl_pivcfg_default(pr);
    rn->ts = pr->ts = 0.05;
    rn->kp = 400;
    rn->ki = 5000;
    rn->kv = 100;
    rn->tau = 0.1;
    rn->preload = 1500;
    pr->kp = 0.5;
    pr->ki = 2.5;
    pr->kv = 0.01;
}

/* rn, prot measurements that go 0 -> 1 -> 0 */
static void meas(int k, double *rn, double *prot)
{
    if (k < 20) { *rn = 0.55 + 0.001 * k; *prot = 3000.0 + k; }
    else if (k < 40) { *rn = 0.45 - 0.001 * (k - 20); *prot = 3300.0 + k; }
    else { *rn = 0.7 + 0.001 * (k - 40); *prot = 3100.0 - k; }
}

static void ctl_init_rejects_mismatched_periods(void **state)
{
    (void)state;
    drl_ctl c;
    drl_pivcfg rn, pr;
    drl_presets p = presets();
    drl_err err;
    loop_cfgs(&rn, &pr);
    pr.ts = 0.1;
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "period");
    loop_cfgs(&rn, &pr);
    rn.umin = 1;
    rn.umax = 0;
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0, &err),
                     DRL_EINVAL);
    loop_cfgs(&rn, &pr);
    p.rn_max = 0.0;
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0, &err),
                     DRL_EINVAL);
}

static void check_ctl_both_loops_step(drl_logic logic)
{
    drl_ctl c;
    drl_pivcfg rn, pr;
    drl_presets p = presets();
    drl_err err;
    loop_cfgs(&rn, &pr);
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, logic, 0, &err), DRL_OK);
    assert_true(c.ts == 0.05);
    drl_piv ref_rn, ref_pr;
    assert_int_equal(drl_piv_init(&ref_rn, &rn, NULL), DRL_OK);
    assert_int_equal(drl_piv_init(&ref_pr, &pr, NULL), DRL_OK);
    int mode = 0, seen1 = 0;
    for (int k = 0; k < 60; k++) {
        double r, y;
        meas(k, &r, &y);
        /* the reference logic, written out from switching_logic.m */
        if (mode == 0 && r < p.rn_set && y > p.pr_max) mode = 1;
        else if (mode == 1 && r > p.rn_max) mode = 0;
        seen1 |= mode;
        double rn_r = (logic == DRL_LOGIC_SEC74 && mode == 1) ? 0.0 : p.rn_set;
        double u_rn = drl_piv_step(&ref_rn, rn_r, r);
        double u_pr = drl_piv_step(&ref_pr, p.pr_set, y);
        double u = drl_ctl_step(&c, r, y);
        assert_int_equal(c.sup.mode, mode);
        assert_true(u == (mode ? u_pr : u_rn));
        assert_true(c.u == u);
        /* the idle loop ran too: its state matches the reference */
        assert_true(c.rn.i == ref_rn.i && c.rn.yf == ref_rn.yf);
        assert_true(c.prot.i == ref_pr.i && c.prot.yf == ref_pr.yf);
    }
    assert_true(seen1);
    assert_int_equal(c.sup.switches, 2);
}

static void ctl_both_loops_always_step_output_is_selected_plain(void **state)
{
    (void)state;
    check_ctl_both_loops_step(DRL_LOGIC_PLAIN);
}

static void ctl_both_loops_always_step_output_is_selected_sec74(void **state)
{
    (void)state;
    check_ctl_both_loops_step(DRL_LOGIC_SEC74);
}

/* integral increment of a loop for one sample */
static double di(const drl_pivcfg *c, double e)
{
    return fabs(c->k * c->ki * e * (c->ki_per_sample ? 1.0 : c->ts));
}

static void ctl_bumpless_command_is_continuous_at_switch(void **state)
{
    (void)state;
    drl_ctl c;
    drl_pivcfg rn, pr;
    drl_presets p = presets();
    drl_err err;
    loop_cfgs(&rn, &pr);
    rn.kv = pr.kv = 0; /* a velocity kick is not the switch's doing */
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, DRL_LOGIC_PLAIN, 1, &err),
                     DRL_OK);
    assert_int_equal(c.sup.bumpless, 1);
    double uprev = 0;
    int nsw = 0;
    for (int k = 0; k < 60; k++) {
        double r, y;
        meas(k, &r, &y);
        int before = c.sup.mode;
        double u = drl_ctl_step(&c, r, y);
        if (k > 0 && c.sup.mode != before) {
            nsw++;
            /* the incoming loop's own one-sample change is all that shows */
            double bound = c.sup.mode ? di(&pr, p.pr_set - y)
                                      : di(&rn, p.rn_set - r);
            if (!(fabs(u - uprev) <= bound + 1e-9))
                fail_msg("k %d: jump %g > one loop step %g", k, u - uprev,
                         bound);
        }
        uprev = u;
    }
    assert_int_equal(nsw, 2);
}

static void ctl_without_bumpless_command_jumps_at_switch(void **state)
{
    (void)state;
    drl_ctl c;
    drl_pivcfg rn, pr;
    drl_presets p = presets();
    drl_err err;
    loop_cfgs(&rn, &pr);
    rn.kv = pr.kv = 0;
    assert_int_equal(drl_ctl_init(&c, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0, &err),
                     DRL_OK);
    drl_piv ref_rn, ref_pr;
    assert_int_equal(drl_piv_init(&ref_rn, &rn, NULL), DRL_OK);
    assert_int_equal(drl_piv_init(&ref_pr, &pr, NULL), DRL_OK);
    double uprev = 0;
    int njump = 0;
    for (int k = 0; k < 60; k++) {
        double r, y;
        meas(k, &r, &y);
        int before = c.sup.mode;
        double u_rn = drl_piv_step(&ref_rn, p.rn_set, r);
        double u_pr = drl_piv_step(&ref_pr, p.pr_set, y);
        double u = drl_ctl_step(&c, r, y);
        if (k > 0 && c.sup.mode != before) {
            /* the command jumps to the other loop's untracked output */
            assert_true(u == (c.sup.mode ? u_pr : u_rn));
            double bound = c.sup.mode ? di(&pr, p.pr_set - y)
                                      : di(&rn, p.rn_set - r);
            if (fabs(u - uprev) > 10.0 * bound) njump++;
        }
        uprev = u;
    }
    assert_int_equal(njump, 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(presets_check_accepts_thesis_presets),
        cmocka_unit_test(presets_check_rejects_rn_max_not_above_rn_set),
        cmocka_unit_test(presets_check_rejects_nonpositive_values),
        cmocka_unit_test(sup_init_rejects_bad_presets_and_logic),
        cmocka_unit_test(sup_mode0_goes_to_1_iff_rn_below_set_and_prot_above_max),
        cmocka_unit_test(sup_mode1_goes_to_0_iff_rn_above_max),
        cmocka_unit_test(sup_hysteresis_holds_mode_between_rn_set_and_rn_max),
        cmocka_unit_test(sup_sec74_rn_setpoint_is_zero_in_prot_mode),
        cmocka_unit_test(sup_plain_rn_setpoint_is_always_rn_set),
        cmocka_unit_test(ctl_init_rejects_mismatched_periods),
        cmocka_unit_test(ctl_both_loops_always_step_output_is_selected_plain),
        cmocka_unit_test(ctl_both_loops_always_step_output_is_selected_sec74),
        cmocka_unit_test(ctl_bumpless_command_is_continuous_at_switch),
        cmocka_unit_test(ctl_without_bumpless_command_jumps_at_switch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
