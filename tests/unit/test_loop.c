/* test_loop.c - a loop's margins against the closed form of a first-order
 * plant with delay under PI control (continuous, computed here on its
 * own), the operating point's slopes against the rock laws' own
 * elasticities, the actuator model in force, stability, and the
 * linearised P&H 120A loop against a frequency sweep of the full
 * nonlinear simulation at the same operating point */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "loop/drl_loop.h"
#include "thesis/drl_thesis.h"

/* a PI loop around k e^{-theta s} / (tau s + 1), sampled fast (1 ms) */
static void fopdt_pi(drl_loop *l, double k, double tau, double theta, double kp,
                     double ki)
{
    memset(l, 0, sizeof *l);
    drl_err e;
    assert_int_equal(drl_tf_lag1(&l->act, k, tau, theta, 0.001, &e), DRL_OK);
    drl_pivcfg_default(&l->piv);
    l->piv.k = 1;
    l->piv.kp = kp;
    l->piv.ki = ki;
    l->piv.kv = 0;
    l->piv.ts = 0.001;
    l->slope = 1;
    l->hold = 1;
    l->meas_delay = 0;
}

/* With ki/kp = 1/tau the PI zero cancels the lag: L = (kp k / tau) e^{-theta s} / s,
 * so wc = kp k / tau, PM = 90 deg - wc theta, w180 = pi / (2 theta),
 * GM = w180 / wc, DM = PM / wc.  Sampling at 1 ms adds half a sample of
 * lag: 0.06 deg at wc, under 0.5 deg at w180. */
static void margins_of_a_pi_loop_around_a_lag_with_delay_match_the_closed_form(void **st)
{
    (void)st;
    const double k = 2, tau = 1, theta = 0.1, kp = 1;
    drl_loop l;
    fopdt_pi(&l, k, tau, theta, kp, kp / tau);
    drl_margins m;
    drl_err e;
    assert_int_equal(drl_loop_margins(&l, &m, &e), DRL_OK);
    double wc = kp * k / tau, pm = 90 - wc * theta * 180 / M_PI;
    double w180 = M_PI / (2 * theta), gm = 20 * log10(w180 / wc);
    double dm = (pm * M_PI / 180) / wc;
    assert_true(fabs(m.fc - wc / (2 * M_PI)) < 0.01 * wc / (2 * M_PI));
    assert_true(fabs(m.pm_deg - pm) < 0.3);
    assert_true(fabs(m.f180 - w180 / (2 * M_PI)) < 0.02 * w180 / (2 * M_PI));
    assert_true(fabs(m.gm_db - gm) < 0.3);
    assert_true(fabs(m.dm - dm) < 0.02 * dm);
    assert_true(m.stable);
    /* Ms and the bandwidth against the continuous loop on a fine grid */
    double ms = 0, bw = NAN;
    for (double w = 1e-3; w < 1e3; w *= 1.0005) {
        double complex L = kp * k / tau * cexp(-I * w * theta) / (I * w);
        double s = 1 / cabs(1 + L), t = cabs(L / (1 + L));
        if (s > ms) ms = s;
        if (isnan(bw) && t < 1 / sqrt(2.0)) bw = w / (2 * M_PI);
    }
    assert_true(fabs(m.ms - ms) < 0.01 * ms);
    assert_true(fabs(m.bw - bw) < 0.02 * bw);
}

/* Raise the gain past the margin: the delay now wins and the loop fails */
static void a_gain_past_the_margin_is_unstable_and_says_so(void **st)
{
    (void)st;
    drl_loop l;
    double w180 = M_PI / (2 * 0.1); /* GM = w180 / wc: wc = 1.3 w180 */
    fopdt_pi(&l, 2, 1, 0.1, 1.3 * w180 / 2, 1.3 * w180 / 2);
    drl_margins m;
    drl_err e;
    assert_int_equal(drl_loop_margins(&l, &m, &e), DRL_OK);
    assert_true(m.gm_db < 0);
    assert_true(m.pm_deg < 0);
    assert_false(m.stable);
    /* and just inside it, stable */
    fopdt_pi(&l, 2, 1, 0.1, 0.8 * w180 / 2, 0.8 * w180 / 2);
    assert_int_equal(drl_loop_margins(&l, &m, &e), DRL_OK);
    assert_true(m.gm_db > 0 && m.pm_deg > 0);
    assert_true(m.stable);
}

static void the_operating_points_slopes_are_the_rock_laws_elasticities(void **st)
{
    (void)st;
    drl_drill d;
    drl_err e;
    assert_int_equal(drl_thesis_ph120a(&d, DRL_ACT_THESIS, 1, &e), DRL_OK);
    const drl_rock *r = drl_thesis_rock(DRL_ROCK_ANVIL_ROCK);
    drl_recon rc;
    drl_recon_default(&rc);
    drl_pivcfg rn, prot;
    drl_thesis_gains(&rc, 1, &rn, &prot);
    double w0 = 1200, n0 = 110;
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    drl_plant_eval(&d.cfg, r, w0, n0, &s);
    drl_loop l;
    /* R/N = A8 W^A9 N^A10: d R/N / dW = A9 R/N / W */
    assert_int_equal(drl_loop_at(&l, DRL_LOOP_RN, &d, r, w0, n0, &rn, &e), DRL_OK);
    assert_true(fabs(l.slope - r->a[9] * s.rn / w0) < 1e-6 * fabs(l.slope));
    /* Prot = A6 W^A7 + c0 + c1 N: d Prot / dW = A7 A6 W^A7 / W */
    assert_int_equal(drl_loop_at(&l, DRL_LOOP_PROT, &d, r, w0, n0, &prot, &e), DRL_OK);
    double pdist = r->a[6] * pow(w0, r->a[7]);
    assert_true(fabs(l.slope - r->a[7] * pdist / w0) < 1e-6 * fabs(l.slope));
    /* the controller's period in actuator samples (the feed models while
     * drilling are sampled at the controller's own 50 Hz: a hold of 1) */
    assert_int_equal(l.hold, (int)lround(prot.ts / l.act.ts));
    assert_true(l.hold >= 1);
    /* at 1200 psi out the increase model holds: u0 - w0 is far past the
     * 250 psi deadband */
    assert_true(l.uses_up);
    assert_int_equal(drl_loop_at(&l, DRL_LOOP_RN, &d, r, 0, n0, &rn, &e), DRL_EINVAL);
}

/* The D75K's droop (Eq. 22) slows the bit under load: the actuator's
 * output that turns it at a logged n is n + droop Prot, and the plant
 * run at that output turns the bit at n again */
static void the_actuator_speed_behind_a_logged_rpm_undoes_the_droop(void **st)
{
    (void)st;
    drl_drill d;
    drl_err e;
    drl_recon rc;
    drl_recon_default(&rc);
    assert_int_equal(drl_thesis_d75k(&d, &rc, &e), DRL_OK);
    assert_true(d.cfg.droop > 0);
    const drl_rock *r = drl_thesis_rock(DRL_ROCK_ANVIL_ROCK);
    double na = drl_loop_nact(&d, r, 1200, 55);
    assert_true(na > 55);
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    drl_plant_eval(&d.cfg, r, 1200, na, &s);
    assert_true(fabs(s.rpm - 55) < 1e-9);
    /* no droop, no change */
    assert_int_equal(drl_thesis_ph120a(&d, DRL_ACT_THESIS, 1, &e), DRL_OK);
    assert_true(drl_loop_nact(&d, r, 1200, 55) == 55);
}

static void an_actuator_that_settles_above_its_command_runs_its_decrease_model(void **st)
{
    (void)st;
    drl_drill d;
    drl_err e;
    assert_int_equal(drl_thesis_ph120a(&d, DRL_ACT_THESIS, 1, &e), DRL_OK);
    drl_tf up, down;
    assert_int_equal(drl_tf_lag1(&up, 1.2, 1, 0, 0.0025, &e), DRL_OK);
    assert_int_equal(drl_tf_lag1(&down, 1.1, 2, 0, 0.0025, &e), DRL_OK);
    assert_int_equal(drl_act_init_switched(&d.feed, DRL_ACT_THESIS, &up, &down, 0, &e),
                     DRL_OK);
    assert_int_equal(drl_act_set_rate(&d.feed, 0.0025, &e), DRL_OK);
    drl_recon rc;
    drl_recon_default(&rc);
    drl_pivcfg rn, prot;
    drl_thesis_gains(&rc, 1, &rn, &prot);
    drl_loop l;
    assert_int_equal(drl_loop_at(&l, DRL_LOOP_RN, &d, drl_thesis_rock(DRL_ROCK_ANVIL_ROCK),
                                 1200, 110, &rn, &e), DRL_OK);
    assert_false(l.uses_up);
    assert_true(fabs(drl_tf_dcgain(&l.act) - 1.1) < 1e-9);
}

/* The full nonlinear simulation, held in R/N control in one rock, probed
 * with a small sine at the actuator's input (as the actuator samples it:
 * where |S| is 1/50, a tenth of a sample's misplacement is 10 % of U_p),
 * and run again unprobed: the
 * difference of the two is the loop's own response to the probe, free of
 * the run's start and its slow drift.  L = -U_c / U_p, where U_c is the
 * controller's output and U_p = U_c + the probe (Fourier coefficients
 * over whole periods).  Against the linearised loop at the run's own
 * operating point. */
static drl_rec sweep_run(drl_scenario *sc, const drl_strata *one, const drl_pivcfg *rn,
                         const drl_pivcfg *prot, const drl_simcfg *cfg)
{
    drl_err e;
    drl_sim *sim = calloc(1, sizeof *sim);
    assert_non_null(sim);
    assert_int_equal(drl_ctl_init(&sc->ctl, rn, prot, &sc->ctl.sup.p, DRL_LOGIC_SEC74, 0,
                                  &e), DRL_OK);
    assert_int_equal(drl_sim_init(sim, cfg, &sc->drill, one, &sc->ctl, NULL, NULL, &e),
                     DRL_OK);
    drl_rec rec;
    drl_rec_init_grow(&rec, 0, NULL);
    assert_int_equal(drl_sim_run(sim, &rec, NULL, NULL, &e), DRL_OK);
    assert_int_equal(drl_rec_finish(&rec, &e), DRL_OK);
    free(sim);
    return rec;
}

static void the_linear_loop_matches_a_sweep_of_the_nonlinear_simulation(void **st)
{
    (void)st;
    drl_err e;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = calloc(1, sizeof *sc);
    assert_non_null(sc);
    assert_int_equal(drl_scenario_init(sc, DRL_SEC74, &rc, &e), DRL_OK);
    /* one rock, deep: R/N control at its set-point, nothing switching */
    drl_strata *one = calloc(1, sizeof *one);
    assert_non_null(one);
    one->n = 1;
    one->top[0] = 0;
    one->rock[0] = *drl_thesis_rock(DRL_ROCK_ANVIL_ROCK);
    one->bottom = 1000;
    static const double hz[5] = {0.02, 0.1, 0.3, 0.6, 1.2};
    drl_pivcfg rn, prot;
    drl_thesis_gains(&rc, 1, &rn, &prot);
    for (int q = 0; q < 5; q++) {
        drl_simcfg cfg;
        drl_simcfg_default(&cfg);
        cfg.rpm_set = 130;
        cfg.d0 = 0.1;
        cfg.inject_t0 = 30;
        cfg.inject_hz = hz[q];
        cfg.t_max = cfg.inject_t0 + 2 / hz[q] + 4 / hz[q];
        drl_rec base = sweep_run(sc, one, &rn, &prot, &cfg);
        cfg.inject_amp = 10;
        drl_rec rec = sweep_run(sc, one, &rn, &prot, &cfg);
        assert_int_equal(rec.n, base.n);
        double t0 = cfg.inject_t0 + 2 / hz[q], t1 = cfg.t_max;
        double complex uc = 0, up = 0;
        double w0 = 0, n0 = 0;
        long cnt = 0;
        int mode_moved = 0;
        for (size_t i = 0; i < rec.n; i++) {
            const drl_row *r = &rec.rows[i], *b = &base.rows[i];
            if (r->t < t0 || r->t >= t1 - 1e-9) continue;
            double ph = 2 * M_PI * hz[q] * (r->t - cfg.inject_t0);
            /* the probe as the actuator takes it: sampled at its own
             * period, then held (at |S| of 1/50 the held half sample
             * matters) */
            long k = lround(r->t / cfg.dt), div = lround(sc->drill.feed.up.ts / cfg.dt);
            double th = (double)(k - k % div) * cfg.dt;
            double probe = cfg.inject_amp * sin(2 * M_PI * hz[q] * (th - cfg.inject_t0));
            double du = r->feed_cmd - b->feed_cmd;
            uc += du * cexp(-I * ph);
            up += (du + probe) * cexp(-I * ph);
            w0 += b->feed;
            n0 += b->rpm;
            cnt++;
            mode_moved |= r->mode != 0 || b->mode != 0;
        }
        assert_false(mode_moved);
        w0 /= cnt;
        n0 /= cnt;
        double complex Lsim = -uc / up;
        drl_loop l;
        assert_int_equal(drl_loop_at(&l, DRL_LOOP_RN, &sc->drill, &one->rock[0], w0, n0,
                                     &rn, &e), DRL_OK);
        double re, im;
        drl_loop_freq(&l, hz[q], &re, &im);
        double complex Llin = re + I * im;
        double dmag = 20 * log10(cabs(Lsim) / cabs(Llin));
        double dph = remainder(carg(Lsim) - carg(Llin), 2 * M_PI) * 180 / M_PI;
        print_message("  %.2f Hz: |L| sim %.4g lin %.4g (%.2f dB), phase sim %.1f lin %.1f "
                      "(%.1f deg)\n", hz[q], cabs(Lsim), cabs(Llin), dmag,
                      carg(Lsim) * 180 / M_PI, carg(Llin) * 180 / M_PI, dph);
        /* to 0.1 dB and half a degree up to the crossover's decade (the
         * loop crosses near 0.45 Hz); above it the hold's aliases the
         * linear loop leaves out show: 0.5 dB and 2 degrees */
        assert_true(fabs(dmag) < (hz[q] <= 0.6 ? 0.1 : 0.5));
        assert_true(fabs(dph) < (hz[q] <= 0.6 ? 0.5 : 2));
        drl_rec_free(&rec);
        drl_rec_free(&base);
    }
    free(one);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(margins_of_a_pi_loop_around_a_lag_with_delay_match_the_closed_form),
        cmocka_unit_test(a_gain_past_the_margin_is_unstable_and_says_so),
        cmocka_unit_test(the_operating_points_slopes_are_the_rock_laws_elasticities),
        cmocka_unit_test(the_actuator_speed_behind_a_logged_rpm_undoes_the_droop),
        cmocka_unit_test(an_actuator_that_settles_above_its_command_runs_its_decrease_model),
        cmocka_unit_test(the_linear_loop_matches_a_sweep_of_the_nonlinear_simulation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
