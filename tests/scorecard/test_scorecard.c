/*
 * test_scorecard.c - the thesis' published outcomes as tests.
 *
 * One test per Table 4/5 row (the reconstructed actuator model's own
 * step info against the published figures) and one per scorecard claim
 * (S1-S22 from the issue, E72-E74 equilibrium).  A claim that the
 * reconstruction cannot reproduce carries its reason (drl_claim.known,
 * from the core's one list in src/thesis/score.c): it must keep failing (an unexpected pass fails the test, so the marker
 * cannot outlive the problem).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "thesis/drl_thesis.h"

static drl_claim claims[DRL_NCLAIMS];
static drl_status score_status;
static drl_err score_err;

static int setup_scorecard(void **state)
{
    (void)state;
    drl_recon rc;
    drl_recon_default(&rc);
    score_status = drl_scorecard(&rc, claims, &score_err);
    return 0;
}

static void check_claim(int i)
{
    if (score_status != DRL_OK)
        fail_msg("scorecard did not run: %s", score_err.msg);
    const drl_claim *c = &claims[i];
    const char *why = c->known;
    if (why) {
        if (c->pass)
            fail_msg("%s now holds (%s): remove its expected-failure marker",
                     c->id, c->got);
        print_message("XFAIL %s: %s\n      measured: %s\n      reason: %s\n",
                      c->id, c->claim, c->got, why);
        return;
    }
    if (!c->pass) fail_msg("%s: %s\n  measured: %s", c->id, c->claim, c->got);
}

#define CLAIM(name, i) \
    static void name(void **state) { (void)state; check_claim(i); }

CLAIM(s1_hydraulic_rop_zero_before_18s_and_decays_by_200s, 0)
CLAIM(s2_hydraulic_zone_rop_follows_anvil_rock_power_law, 1)
CLAIM(s3_hydraulic_rpm_droops_as_feed_rises, 2)
CLAIM(s4_hydraulic_zone_rop_rises_with_feed, 3)
CLAIM(s5_sec72_prot_control_in_limestone_tails, 4)
CLAIM(s6_sec72_rn_control_in_middle_tails, 5)
CLAIM(s7_sec72_prot_holds_2800_in_limestone_tails, 6)
CLAIM(s8_sec72_rn_holds_0_5_in_middle_tails, 7)
CLAIM(s9_sec72_rn_above_0_6_only_near_1ft, 8)
CLAIM(s10_sec72_rpm_lower_under_prot_control, 9)
CLAIM(s11_sec73_rn_overshoot_near_1ft_is_0_75_to_1, 10)
CLAIM(s12_sec73_feed_overshoot_at_1ft_at_least_30_percent, 11)
CLAIM(s13_sec73_prot_holds_2800_in_limestone_tails, 12)
CLAIM(s14_sec73_rn_holds_0_5_in_middle_tails, 13)
CLAIM(s15_sec73_rpm_settles_100_to_112, 14)
CLAIM(s16_sec73_soft_layers_drill_faster_than_limestones, 15)
CLAIM(s17_sec74_switches_near_0_25ft_and_4ft, 16)
CLAIM(s18_sec74_prot_never_above_3300, 17)
CLAIM(s19_sec74_feed_stays_below_3000, 18)
CLAIM(s20_sec74_prot_holds_2800_in_limestone_tails, 19)
CLAIM(s21_sec74_rn_spike_0_6_to_0_8_then_holds_0_5, 20)
CLAIM(s22_sec74_rn_overshoot_smaller_and_shorter_than_sec73, 21)
CLAIM(e72_sec72_feed_reaches_equilibrium_in_every_layer, 22)
CLAIM(e73_sec73_feed_reaches_equilibrium_in_every_layer, 23)
CLAIM(e74_sec74_feed_reaches_equilibrium_in_every_layer, 24)

/* Tables 4 and 5: tr, ts within 5 %, d.c. gain within 1 %, -3 dB within
 * 15 % (the tolerances) */
static void check_row(int row)
{
    const drl_thesis_actrow *r = &drl_thesis_actrows[row];
    drl_tf tf;
    drl_stepinfo si;
    drl_err e;
    if (drl_thesis_act_tf(row, &tf, &e) || drl_tf_stepinfo(&tf, &si, &e))
        fail_msg("%s: %s", r->name, e.msg);
    double dtr = 100 * (si.rise - r->tr) / r->tr;
    double dts = 100 * (si.settle - r->ts) / r->ts;
    double dg = 100 * (si.dcgain - r->gain) / r->gain;
    double dbw = 100 * (si.bw3db - r->bw3db) / r->bw3db;
    if (!(fabs(dtr) <= 5 && fabs(dts) <= 5 && fabs(dg) <= 1 &&
          fabs(dbw) <= 15))
        fail_msg("%s: tr %.3f (%+.1f%%), ts %.3f (%+.1f%%), gain %.4f "
                 "(%+.2f%%), -3 dB %.4f Hz (%+.1f%%)", r->name, si.rise, dtr,
                 si.settle, dts, si.dcgain, dg, si.bw3db, dbw);
    assert_true(si.overshoot < 0.5); /* "all are overdamped" */
}

#define ROW(name, i) \
    static void name(void **state) { (void)state; check_row(i); }

ROW(table4_rotary_increases_in_air, DRL_ACT_ROT_UP_AIR)
ROW(table4_rotary_decreases_in_air, DRL_ACT_ROT_DOWN_AIR)
ROW(table4_rotary_increases_drilling, DRL_ACT_ROT_UP_DRILL)
ROW(table4_rotary_decreases_drilling, DRL_ACT_ROT_DOWN_DRILL)
ROW(table5_feed_increases_in_air, DRL_ACT_FEED_UP_AIR)
ROW(table5_feed_decreases_in_air, DRL_ACT_FEED_DOWN_AIR)
ROW(table5_feed_increases_drilling, DRL_ACT_FEED_UP_DRILL)
ROW(table5_feed_decreases_drilling, DRL_ACT_FEED_DOWN_DRILL)

int main(void)
{
    const struct CMUnitTest rows[] = {
        cmocka_unit_test(table4_rotary_increases_in_air),
        cmocka_unit_test(table4_rotary_decreases_in_air),
        cmocka_unit_test(table4_rotary_increases_drilling),
        cmocka_unit_test(table4_rotary_decreases_drilling),
        cmocka_unit_test(table5_feed_increases_in_air),
        cmocka_unit_test(table5_feed_decreases_in_air),
        cmocka_unit_test(table5_feed_increases_drilling),
        cmocka_unit_test(table5_feed_decreases_drilling),
    };
    const struct CMUnitTest card[] = {
        cmocka_unit_test(s1_hydraulic_rop_zero_before_18s_and_decays_by_200s),
        cmocka_unit_test(s2_hydraulic_zone_rop_follows_anvil_rock_power_law),
        cmocka_unit_test(s3_hydraulic_rpm_droops_as_feed_rises),
        cmocka_unit_test(s4_hydraulic_zone_rop_rises_with_feed),
        cmocka_unit_test(s5_sec72_prot_control_in_limestone_tails),
        cmocka_unit_test(s6_sec72_rn_control_in_middle_tails),
        cmocka_unit_test(s7_sec72_prot_holds_2800_in_limestone_tails),
        cmocka_unit_test(s8_sec72_rn_holds_0_5_in_middle_tails),
        cmocka_unit_test(s9_sec72_rn_above_0_6_only_near_1ft),
        cmocka_unit_test(s10_sec72_rpm_lower_under_prot_control),
        cmocka_unit_test(s11_sec73_rn_overshoot_near_1ft_is_0_75_to_1),
        cmocka_unit_test(s12_sec73_feed_overshoot_at_1ft_at_least_30_percent),
        cmocka_unit_test(s13_sec73_prot_holds_2800_in_limestone_tails),
        cmocka_unit_test(s14_sec73_rn_holds_0_5_in_middle_tails),
        cmocka_unit_test(s15_sec73_rpm_settles_100_to_112),
        cmocka_unit_test(s16_sec73_soft_layers_drill_faster_than_limestones),
        cmocka_unit_test(s17_sec74_switches_near_0_25ft_and_4ft),
        cmocka_unit_test(s18_sec74_prot_never_above_3300),
        cmocka_unit_test(s19_sec74_feed_stays_below_3000),
        cmocka_unit_test(s20_sec74_prot_holds_2800_in_limestone_tails),
        cmocka_unit_test(s21_sec74_rn_spike_0_6_to_0_8_then_holds_0_5),
        cmocka_unit_test(s22_sec74_rn_overshoot_smaller_and_shorter_than_sec73),
        cmocka_unit_test(e72_sec72_feed_reaches_equilibrium_in_every_layer),
        cmocka_unit_test(e73_sec73_feed_reaches_equilibrium_in_every_layer),
        cmocka_unit_test(e74_sec74_feed_reaches_equilibrium_in_every_layer),
    };
    int f = cmocka_run_group_tests_name("actuator_tables", rows, NULL, NULL);
    f += cmocka_run_group_tests_name("thesis_scorecard", card,
                                     setup_scorecard, NULL);
    return f ? 1 : 0;
}
