/* test_plant.c - rotation pressure, bit-loading droop and Teale's MSE */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "drl.h"

static void assert_rel(double got, double want, double rel)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("got %.17g want %.17g (rel %g)", got, want, rel);
}

/* Anvil Rock Sandstone, Tables 6-8 */
static drl_rock anvil(void)
{
    drl_rock r;
    memset(&r, 0, sizeof r);
    const double a[11] = {0,      0.029, 0.614,  1.028, 2.3376, 1.1594,
                          11.756, 0.707, 0.0058, 0.614, 0.028};
    memcpy(r.a, a, sizeof a);
    return r;
}

static void plantcfg_default_is_thesis_prot_law_without_droop(void **state)
{
    (void)state;
    drl_plantcfg c;
    memset(&c, 0xff, sizeof c);
    drl_plantcfg_default(&c);
    assert_true(c.c0 == 325.0);
    assert_true(c.c1 == 1.8443);
    assert_true(c.droop == 0.0);
    assert_true(c.bit_area > 0 && c.lbf_per_psi > 0 && c.ftlbf_per_psi > 0);
}

static void plant_eval_prot_is_pdist_plus_325_plus_1_8443_n(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    drl_rock r = anvil();
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    const double w = 2500.0, n = 80.0;
    drl_plant_eval(&c, &r, w, n, &s);
    double pdist = 11.756 * pow(w, 0.707);
    assert_rel(s.pdist, pdist, 1e-12);
    assert_rel(s.prot, pdist + 325.0 + 1.8443 * n, 1e-12);
    assert_true(s.rpm == n); /* no droop: the actuator's rpm */
    assert_true(s.feed == w);
    assert_rel(s.rop, 0.029 * pow(w, 0.614) * pow(n, 1.028), 1e-12);
    assert_rel(s.rn, 0.0058 * pow(w, 0.614) * pow(n, 0.028), 1e-12);
    /* no thrust: Prot is the idle law, nothing is cut */
    drl_plant_eval(&c, &r, 0.0, n, &s);
    assert_rel(s.prot, 325.0 + 1.8443 * n, 1e-14);
    assert_true(s.rop == 0.0 && s.rn == 0.0 && s.mse == 0.0);
}

static void plant_eval_droop_solves_rpm_exactly(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    drl_rock r = anvil();
    drl_plantsig s;
    const double droops[] = {0.002, 0.01, 0.02};
    for (size_t i = 0; i < sizeof droops / sizeof droops[0]; i++) {
        c.droop = droops[i];
        const double w = 3000.0, n_act = 90.0;
        drl_plant_eval(&c, &r, w, n_act, &s);
        /* rpm = n_act - d * prot, with prot computed from that rpm */
        assert_rel(s.rpm, n_act - c.droop * s.prot, 1e-12);
        assert_true(s.rpm < n_act);
        assert_rel(s.prot, 11.756 * pow(w, 0.707) + 325.0 + 1.8443 * s.rpm,
                   1e-12);
        /* the rock sees the drooped rpm */
        assert_rel(s.rop, 0.029 * pow(w, 0.614) * pow(s.rpm, 1.028), 1e-12);
        assert_rel(s.rn, 0.0058 * pow(w, 0.614) * pow(s.rpm, 0.028), 1e-12);
    }
}

static void plant_eval_droop_never_drives_rpm_negative(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    c.droop = 1.0; /* absurdly large: the solution would be negative */
    drl_rock r = anvil();
    drl_plantsig s;
    drl_plant_eval(&c, &r, 3000.0, 50.0, &s);
    assert_true(s.rpm == 0.0);
    assert_true(s.rop == 0.0 && s.rn == 0.0);
    assert_true(isfinite(s.prot));
}

/* Teale (1965), field units: MSE = F/A + 120 pi N T / (A R),
 * F lbf, A in^2, N rpm, T ft-lbf, R ft/hr */
static void mse_matches_teale_by_hand(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    const double w = 2000.0, n = 60.0, prot = 1200.0, rop = 45.0;
    double f = w * 150000.0 / 4000.0;
    double torque = prot * 25000.0 / 4000.0;
    double area = M_PI * 8.0 * 8.0;
    double want = f / area + 120.0 * M_PI * n * torque / (area * rop);
    double got = drl_mse(&c, w, n, prot, rop);
    assert_true(isfinite(got) && got > 0);
    assert_rel(got, want, 1e-12);
}

static void mse_zero_when_rop_not_positive(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    assert_true(drl_mse(&c, 2000.0, 60.0, 1200.0, 0.0) == 0.0);
    assert_true(drl_mse(&c, 2000.0, 60.0, 1200.0, -3.0) == 0.0);
    assert_true(drl_mse(&c, 2000.0, 60.0, 1200.0, NAN) == 0.0);
    double m = drl_mse(&c, 2000.0, 60.0, 1200.0, 2 * DRL_MSE_ROP_MIN);
    assert_true(isfinite(m) && m > 0);
}

static void plant_eval_mse_is_teale_of_its_own_signals(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    c.droop = 0.005;
    drl_rock r = anvil();
    drl_plantsig s;
    drl_plant_eval(&c, &r, 2800.0, 70.0, &s);
    assert_true(s.rop > 0);
    assert_rel(s.mse, drl_mse(&c, 2800.0, s.rpm, s.prot, s.rop), 1e-15);
    assert_true(isfinite(s.mse) && s.mse > 0);
}

/* a bit that barely moves is not cutting: MSE 0, not a huge number */
static void mse_is_zero_below_the_cutting_floor(void **state)
{
    (void)state;
    drl_plantcfg c;
    drl_plantcfg_default(&c);
    assert_true(drl_mse(&c, 1000, 60, 2000, DRL_MSE_ROP_MIN * 0.5) == 0.0);
    double e = drl_mse(&c, 1000, 60, 2000, DRL_MSE_ROP_MIN);
    assert_true(e > 0 && isfinite(e));
}
int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(plantcfg_default_is_thesis_prot_law_without_droop),
        cmocka_unit_test(plant_eval_prot_is_pdist_plus_325_plus_1_8443_n),
        cmocka_unit_test(plant_eval_droop_solves_rpm_exactly),
        cmocka_unit_test(plant_eval_droop_never_drives_rpm_negative),
        cmocka_unit_test(mse_matches_teale_by_hand),
        cmocka_unit_test(mse_zero_when_rop_not_positive),
        cmocka_unit_test(plant_eval_mse_is_teale_of_its_own_signals),
        cmocka_unit_test(mse_is_zero_below_the_cutting_floor),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
