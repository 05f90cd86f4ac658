/* test_tune.c - the optimiser layer and the tuner: a loop with a known
 * optimum, repeatable seeds, algorithm names, constraints, interrupts,
 * NaN and divergence, and the errors */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tune/drl_tune.h"

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

/* ------------------------------------------------ the optimiser alone */

typedef struct {
    double cx, cy;           /* the bowl's centre */
    double seen_lo, seen_hi; /* every x the cost was given */
    long calls;
    long stop_after;         /* raise the interrupt at this call */
    volatile sig_atomic_t *flag;
    int nan_left;            /* NaN for x < 0.3 */
} bowl;

static double bowl_cost(void *ctx, const double *x, double *con, int *abort)
{
    bowl *b = ctx;
    (void)abort;
    b->calls++;
    for (int i = 0; i < 2; i++) {
        if (x[i] < b->seen_lo) b->seen_lo = x[i];
        if (x[i] > b->seen_hi) b->seen_hi = x[i];
    }
    if (b->flag && b->calls == b->stop_after) *b->flag = 1;
    if (con) con[0] = 1.0 - x[0] - x[1]; /* x + y >= 1 */
    if (b->nan_left && x[0] < 0.3) return NAN;
    double dx = x[0] - b->cx, dy = x[1] - b->cy;
    return dx * dx + 3 * dy * dy;
}

static void bowl_cfg(drl_opt_cfg *c, const char *alg)
{
    drl_opt_default(c);
    snprintf(c->algorithm, sizeof c->algorithm, "%s", alg);
    c->n = 2;
    c->lo[0] = c->lo[1] = -2;
    c->hi[0] = c->hi[1] = 2;
    c->x0[0] = -1.5;
    c->x0[1] = 1.5;
    c->max_evals = 400;
    c->xtol_rel = 1e-6;
}

static void finds_the_bowl_centre_with_each_local_and_global_algorithm(void **st)
{
    (void)st;
    static const char *const algs[] = {
        "LN_SBPLX", "LN_NELDERMEAD", "LN_BOBYQA", "LN_COBYLA", "LN_PRAXIS",
        "LN_NEWUOA_BOUND", "NLOPT_LN_SBPLX", "GN_DIRECT_L", "GN_CRS2_LM",
        "GN_ISRES", "GN_ESCH", "GN_MLSL_LDS", "G_MLSL_LDS"};
    for (size_t i = 0; i < sizeof algs / sizeof algs[0]; i++) {
        drl_opt_cfg c;
        bowl_cfg(&c, algs[i]);
        c.max_evals = algs[i][0] == 'G' ? 3000 : 400;
        bowl b = {0.3, -0.2, 1e9, -1e9, 0, 0, NULL, 0};
        drl_opt_result r;
        drl_err e;
        drl_status s = drl_opt_run(&c, bowl_cost, &b, &r, &e);
        if (s) fail_msg("%s: %s", algs[i], e.msg);
        /* global methods only need to land near it */
        double tol = algs[i][0] == 'G' ? 0.1 : 1e-3;
        if (fabs(r.x[0] - 0.3) > tol || fabs(r.x[1] + 0.2) > tol)
            fail_msg("%s ended at (%g, %g), f %g", algs[i], r.x[0], r.x[1], r.f);
        assert_true(r.evals <= c.max_evals);
        assert_true(r.evals == b.calls);
        assert_true(r.f <= r.f0);
        /* every point tried lay inside the bounds */
        assert_true(b.seen_lo >= -2 && b.seen_hi <= 2);
    }
}

static void a_global_pass_then_a_local_polish_spends_both_budgets(void **st)
{
    (void)st;
    drl_opt_cfg c;
    bowl_cfg(&c, "LN_SBPLX");
    snprintf(c.global, sizeof c.global, "GN_DIRECT_L");
    c.global_evals = 100;
    c.max_evals = 200;
    c.xtol_rel = 0;
    bowl b = {1.7, 1.1, 1e9, -1e9, 0, 0, NULL, 0};
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
    assert_true(fabs(r.x[0] - 1.7) < 1e-3 && fabs(r.x[1] - 1.1) < 1e-3);
    assert_true(r.evals <= 300);
    assert_true(r.evals > 100);
}

static void the_same_seed_repeats_a_randomised_search_exactly(void **st)
{
    (void)st;
    double x[3][2];
    unsigned long seeds[3] = {7, 7, 8};
    for (int k = 0; k < 3; k++) {
        drl_opt_cfg c;
        bowl_cfg(&c, "GN_CRS2_LM");
        c.max_evals = 150;
        c.seed = seeds[k];
        bowl b = {0.3, -0.2, 1e9, -1e9, 0, 0, NULL, 0};
        drl_opt_result r;
        drl_err e;
        assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
        x[k][0] = r.x[0];
        x[k][1] = r.x[1];
    }
    assert_true(x[0][0] == x[1][0] && x[0][1] == x[1][1]);
    /* and another seed searches differently */
    assert_true(x[0][0] != x[2][0] || x[0][1] != x[2][1]);
}

static void a_log_scale_searches_a_range_of_decades(void **st)
{
    (void)st;
    drl_opt_cfg c;
    bowl_cfg(&c, "LN_SBPLX");
    c.lo[0] = 1e-3;
    c.hi[0] = 1e3;
    c.logscale[0] = 1;
    c.x0[0] = 500;
    bowl b = {0.01, -0.2, 1e9, -1e9, 0, 0, NULL, 0};
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
    assert_true(fabs(r.x[0] - 0.01) < 1e-4);
}

static void nan_costs_never_reach_nlopt_and_the_best_is_finite(void **st)
{
    (void)st;
    drl_opt_cfg c;
    bowl_cfg(&c, "LN_SBPLX");
    c.x0[0] = 1.5;
    bowl b = {0.0, 0.0, 1e9, -1e9, 0, 0, NULL, 1}; /* NaN left of 0.3 */
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
    assert_true(isfinite(r.f));
    /* the best lies on the finite side, at the edge of the NaN region */
    assert_true(r.x[0] >= 0.3 && r.x[0] < 0.32);
}

static void an_interrupt_stops_the_search_and_keeps_the_best_point(void **st)
{
    (void)st;
    volatile sig_atomic_t flag = 0;
    drl_opt_cfg c;
    bowl_cfg(&c, "LN_SBPLX");
    c.interrupt = &flag;
    bowl b = {0.3, -0.2, 1e9, -1e9, 0, 25, &flag, 0};
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
    assert_true(r.interrupted);
    assert_true(strstr(r.stop, "interrupted") != NULL);
    /* the 25th call raised it: its value is dropped, 24 count */
    assert_int_equal(r.evals, 24);
    assert_int_equal(b.calls, 25);
    assert_true(isfinite(r.f) && r.f < r.f0);
}

static void an_interrupt_during_the_first_evaluation_returns_the_start(void **st)
{
    (void)st;
    volatile sig_atomic_t flag = 0;
    drl_opt_cfg c;
    bowl_cfg(&c, "LN_SBPLX");
    c.interrupt = &flag;
    bowl b = {0.3, -0.2, 1e9, -1e9, 0, 1, &flag, 0};
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_OK);
    assert_true(r.interrupted);
    assert_int_equal(r.evals, 0);
    assert_true(r.x[0] == c.x0[0] && r.x[1] == c.x0[1]);
    assert_true(isnan(r.f));
}

static void a_failing_nlopt_pass_is_an_error_not_a_result(void **st)
{
    (void)st;
    /* AGS takes at most 10 variables (NLopt's documentation) */
    drl_opt_cfg c;
    bowl_cfg(&c, "GN_AGS");
    c.n = 12;
    for (int i = 2; i < 12; i++) {
        c.lo[i] = -1;
        c.hi[i] = 1;
        c.x0[i] = 0;
    }
    bowl b = {0, 0, 1e9, -1e9, 0, 0, NULL, 0};
    drl_opt_result r;
    drl_err e;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "NLopt GN_AGS failed");
}

static void nlopt_constraints_hold_with_cobyla_and_with_auglag(void **st)
{
    (void)st;
    static const char *const algs[] = {"LN_COBYLA", "LN_SBPLX", "LN_BOBYQA"};
    for (int i = 0; i < 3; i++) {
        drl_opt_cfg c;
        bowl_cfg(&c, algs[i]);
        c.ncon = 1;
        c.max_evals = 3000;
        c.xtol_rel = 1e-8;
        /* min x^2 + 3 y^2 with x + y >= 1: (0.75, 0.25) */
        bowl b = {0, 0, 1e9, -1e9, 0, 0, NULL, 0};
        drl_opt_result r;
        drl_err e;
        drl_status s = drl_opt_run(&c, bowl_cost, &b, &r, &e);
        if (s) fail_msg("%s: %s", algs[i], e.msg);
        assert_true(r.feasible);
        if (fabs(r.x[0] - 0.75) > 5e-3 || fabs(r.x[1] - 0.25) > 5e-3)
            fail_msg("%s ended at (%g, %g)", algs[i], r.x[0], r.x[1]);
    }
}

static void bad_settings_are_refused_with_the_reason(void **st)
{
    (void)st;
    drl_opt_cfg c;
    drl_err e;
    bowl b = {0, 0, 1e9, -1e9, 0, 0, NULL, 0};
    drl_opt_result r;
    bowl_cfg(&c, "LN_NOSUCH");
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "unknown NLopt algorithm 'LN_NOSUCH'");
    bowl_cfg(&c, "LD_MMA");
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "needs gradients");
    bowl_cfg(&c, "LN_SBPLX");
    snprintf(c.global, sizeof c.global, "LN_BOBYQA");
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "local algorithm");
    bowl_cfg(&c, "LN_SBPLX");
    c.lo[1] = 3;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "variable 2: bounds 3 .. 2");
    bowl_cfg(&c, "LN_SBPLX");
    c.logscale[0] = 1;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "log scale needs a positive lower bound");
    bowl_cfg(&c, "GN_MLSL_LDS");
    c.ncon = 1;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "cannot run inside AUGLAG");
    bowl_cfg(&c, "LN_SBPLX");
    c.max_evals = 0;
    assert_int_equal(drl_opt_run(&c, bowl_cost, &b, &r, &e), DRL_EINVAL);
    assert_int_equal(b.calls, 0);
}

/* --------------------------- a loop with a known optimum: FOPDT + PI */

/* u (psi) -> a unit-gain lag, tau 2 s, 0.5 s delay -> rn = G u: a first-
 * order plant with dead time under the R/N loop as a plain PI (K = 1,
 * kv = 0, no limits that bind, presets that never switch) */
#define TAU 2.0
#define THETA 0.5
#define G (0.5 / 2000.0) /* in/rev per psi: the set-point needs 2000 psi */

typedef struct {
    drl_drill drill;
    drl_strata strata;
    drl_expr law;
    drl_tuner t;
    drl_ctlspec start;
} loop;

static loop *loop_new(void)
{
    loop *L = calloc(1, sizeof *L);
    assert_non_null(L);
    drl_err e;
    drl_tf f, r;
    assert_int_equal(drl_tf_lag1(&f, 1, TAU, THETA, 1.0 / 400, &e), DRL_OK);
    assert_int_equal(drl_tf_lag1(&r, 1, 0.5, 0, 1.0 / 400, &e), DRL_OK);
    assert_int_equal(drl_act_init_single(&L->drill.feed, &f, &e), DRL_OK);
    assert_int_equal(drl_act_init_single(&L->drill.rot, &r, &e), DRL_OK);
    drl_plantcfg_default(&L->drill.cfg);
    L->law.n = 3;
    L->law.op[0] = DRL_OP_CONST;
    L->law.k[0] = G;
    L->law.op[1] = DRL_OP_W;
    L->law.op[2] = DRL_OP_MUL;
    assert_int_equal(drl_expr_check(&L->law, &e), DRL_OK);
    drl_rock rock;
    memset(&rock, 0, sizeof rock);
    snprintf(rock.name, sizeof rock.name, "linear");
    rock.a[1] = 1; rock.a[6] = 1; rock.a[8] = 1;
    rock.rn_law = &L->law;
    drl_strata_clear(&L->strata);
    assert_int_equal(drl_strata_add(&L->strata, 0, &rock, &e), DRL_OK);
    drl_pivcfg *p = &L->start.rn;
    drl_pivcfg_default(p);
    p->k = 1;
    p->kp = 500;
    p->ki = 100;
    p->kv = 0;
    p->ts = 0.02;
    p->umin = p->imin = -1e5;
    p->umax = p->imax = 1e5;
    p->preload = 0;
    L->start.prot = *p;
    L->start.p = (drl_presets){10, 0.5, 1e9, 1e8};
    L->start.logic = DRL_LOGIC_PLAIN;
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    cc.w[DRL_TERM_IAE] = 0;
    cc.w[DRL_TERM_ITAE] = 1;
    assert_int_equal(drl_tuner_init(&L->t, &L->start, &cc, &e), DRL_OK);
    drl_simcfg cfg;
    drl_simcfg_default(&cfg);
    cfg.t_max = 30;
    cfg.decim = 4;
    cfg.rpm_set = 60;
    assert_int_equal(drl_tuner_scenario(&L->t, &cfg, &L->drill, &L->strata,
                                        NULL, &e), DRL_OK);
    return L;
}

static void loop_free(loop *L)
{
    drl_tuner_free(&L->t);
    free(L);
}

static double itae(loop *L, double kp, double ki)
{
    drl_ctlspec c = L->start;
    c.rn.kp = kp;
    c.rn.ki = ki;
    drl_costval v;
    drl_err e;
    assert_int_equal(drl_tuner_eval(&L->t, &c, &v, NULL, &e), DRL_OK);
    return v.total;
}

static void tunes_a_first_order_loop_into_its_known_itae_optimum(void **st)
{
    (void)st;
    loop *L = loop_new();
    /* the known optimum, by brute force: a 41 x 41 grid of Kc G and Ti */
    double best = INFINITY, bkc = 0, bti = 0;
    for (int i = 0; i <= 40; i++)
        for (int j = 0; j <= 40; j++) {
            double kcg = 0.3 * pow(4.0 / 0.3, i / 40.0);  /* 0.3 .. 4 */
            double ti = 0.5 * pow(8.0, j / 40.0);          /* 0.5 .. 4 s */
            double f = itae(L, kcg / G, kcg / G / ti);
            if (f < best) { best = f; bkc = kcg; bti = ti; }
        }
    /* the tuner from far away: a tenth of the gain, a slow integrator */
    assert_int_equal(drl_tuner_vary(&L->t, 0 /* rn_kp */, 10, 1e5, 1, NULL), DRL_OK);
    drl_err e;
    assert_int_equal(drl_tuner_vary(&L->t, drl_tune_param("rn_ki", 5), 1, 1e5, 1, &e),
                     DRL_OK);
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    oc.max_evals = 300;
    oc.xtol_rel = 1e-4;
    drl_tune_result r;
    assert_int_equal(drl_tuner_run(&L->t, &oc, &r, &e), DRL_OK);
    double kcg = r.best.rn.kp * G, ti = r.best.rn.kp / r.best.rn.ki;
    /* as good as the grid's best, and in its cell */
    if (!(r.after.total <= best * 1.005))
        fail_msg("tuned ITAE %g, grid best %g", r.after.total, best);
    if (fabs(kcg / bkc - 1) > 0.07 || fabs(ti / bti - 1) > 0.07)
        fail_msg("tuned Kc G %g Ti %g s; grid %g, %g s", kcg, ti, bkc, bti);
    /* and where the published ITAE set-point rule puts it (Rovira et al.
     * 1969: Kc G = 0.586 (theta/tau)^-0.916, Ti = tau / (1.03 - 0.165
     * theta/tau)), within the rule's own fit error */
    double rk = 0.586 * pow(THETA / TAU, -0.916);
    double rt = TAU / (1.03 - 0.165 * THETA / TAU);
    if (fabs(kcg / rk - 1) > 0.25 || fabs(ti / rt - 1) > 0.25)
        fail_msg("tuned Kc G %g Ti %g s; Rovira %g, %g s", kcg, ti, rk, rt);
    assert_true(r.after.total < r.before.total);
    loop_free(L);
}

static void a_diverging_run_costs_a_large_finite_penalty(void **st)
{
    (void)st;
    loop *L = loop_new();
    /* a stable gain costs little */
    assert_true(itae(L, 1.0 / G, 0.5 / G) < 100);
    /* an actuator with a pole at z = 1.1 grows past any double */
    drl_tf bad;
    static const double num[1] = {0.1}, den[2] = {1, -1.1};
    drl_err e;
    assert_int_equal(drl_tf_init(&bad, num, 1, den, 2, 0, 1.0 / 400, &e), DRL_OK);
    assert_int_equal(drl_act_init_single(&L->drill.feed, &bad, &e), DRL_OK);
    drl_simcfg cfg;
    drl_simcfg_default(&cfg);
    cfg.t_max = 30;
    cfg.rpm_set = 60;
    drl_tuner t;
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    assert_int_equal(drl_tuner_init(&t, &L->start, &cc, &e), DRL_OK);
    assert_int_equal(drl_tuner_scenario(&t, &cfg, &L->drill, &L->strata, NULL, &e),
                     DRL_OK);
    drl_costval v;
    assert_int_equal(drl_tuner_eval(&t, &L->start, &v, NULL, &e), DRL_OK);
    assert_true(v.diverged);
    assert_true(isfinite(v.total));
    assert_true(v.total >= DRL_OPT_BAD);
    drl_tuner_free(&t);
    loop_free(L);
}

/* the margins of the loop at the layer's tail: the operating point the
 * tail gives, the same margins drl_loop_margins finds there, and a bound
 * broken costing penalty x its relative violation */
static void margins_at_a_layer_tail_and_their_penalty(void **st)
{
    (void)st;
    loop *L = loop_new();
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    cc.ms_max = 1.6;
    drl_tuner t;
    drl_err e;
    assert_int_equal(drl_tuner_init(&t, &L->start, &cc, &e), DRL_OK);
    assert_true(t.cost.margins);
    drl_simcfg cfg;
    drl_simcfg_default(&cfg);
    cfg.t_max = 30;
    cfg.decim = 4;
    cfg.rpm_set = 60;
    assert_int_equal(drl_tuner_scenario(&t, &cfg, &L->drill, &L->strata, NULL, &e),
                     DRL_OK);
    static const double kcg[2] = {0.5, 4}, ti[2] = {2, 1};
    double ms[2];
    for (int k = 0; k < 2; k++) {
        drl_ctlspec c = L->start;
        c.rn.kp = kcg[k] / G;
        c.rn.ki = kcg[k] / G / ti[k];
        drl_costval comb, v; /* one scenario: its own figures hold the layers */
        assert_int_equal(drl_tuner_eval(&t, &c, &comb, &v, &e), DRL_OK);
        assert_int_equal(comb.nlay, 0);
        assert_true(comb.mc[DRL_MC_MS] == v.mc[DRL_MC_MS] && comb.total == v.total);
        assert_false(v.diverged);
        assert_int_equal(v.nlay, 1);
        const drl_layer_margins *l = &v.lay[0];
        assert_true(l->ok);
        assert_int_equal(l->mode, 0);
        assert_int_equal(l->layer, 0);
        /* near the set-point over the tail (18 s to 30 s): 0.5 in/rev
         * needs 2000 psi, which the gentle loop is still closing in on */
        if (fabs(l->w0 - 2000) > 20) fail_msg("w0 %g psi", l->w0);
        assert_true(fabs(l->n0 - 60) < 1e-6);
        drl_loop lp;
        drl_margins m;
        assert_int_equal(drl_loop_at(&lp, DRL_LOOP_RN, &L->drill, &L->strata.rock[0],
                                     l->w0, l->n0, &c.rn, &e), DRL_OK);
        assert_int_equal(drl_loop_margins(&lp, &m, &e), DRL_OK);
        assert_true(m.ms == l->m.ms && m.pm_deg == l->m.pm_deg);
        assert_true(v.mc[DRL_MC_MS] == m.ms && v.mc[DRL_MC_PM] == m.pm_deg);
        ms[k] = m.ms;
        double viol = m.ms > 1.6 ? (m.ms - 1.6) / 1.6 : 0;
        assert_true(fabs(v.mviol[DRL_MC_MS] - viol) < 1e-12);
        assert_true(v.mviol[DRL_MC_PM] == 0 && v.mviol[DRL_MC_GM] == 0);
        double want = v.term[DRL_TERM_IAE] + cc.penalty * viol;
        if (fabs(v.total - want) > 1e-9 * want)
            fail_msg("total %g, want %g", v.total, want);
    }
    /* the gentle loop meets the bound, the hot one breaks it */
    if (!(ms[0] < 1.6 && ms[1] > 1.6)) fail_msg("Ms %g and %g", ms[0], ms[1]);
    /* a bound no loop meets is refused */
    cc.ms_max = 0.9;
    drl_tuner t2;
    assert_int_equal(drl_tuner_init(&t2, &L->start, &cc, &e), DRL_EINVAL);
    assert_msg_has(&e, "no loop keeps below 1");
    drl_tuner_free(&t);
    loop_free(L);
}

static void the_tuner_refuses_an_empty_set_and_bad_parameters(void **st)
{
    (void)st;
    loop *L = loop_new();
    drl_err e;
    assert_int_equal(drl_tune_param("rn_kq", 5), -1);
    assert_int_equal(drl_tuner_vary(&L->t, 0, 10, 1, 0, &e), DRL_EINVAL);
    assert_msg_has(&e, "'rn_kp': the bounds 10 .. 1");
    assert_int_equal(drl_tuner_vary(&L->t, 0, 0, 10, 1, &e), DRL_EINVAL);
    assert_msg_has(&e, "log scale");
    assert_int_equal(drl_tuner_vary(&L->t, 0, 1, 10, 0, &e), DRL_OK);
    assert_int_equal(drl_tuner_vary(&L->t, 0, 1, 10, 0, &e), DRL_EINVAL);
    assert_msg_has(&e, "varied twice");
    /* no scenario */
    drl_tuner *t = calloc(1, sizeof *t);
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    assert_int_equal(drl_tuner_init(t, &L->start, &cc, &e), DRL_OK);
    assert_int_equal(drl_tuner_vary(t, 0, 1, 10, 0, &e), DRL_OK);
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    drl_tune_result r;
    assert_int_equal(drl_tuner_run(t, &oc, &r, &e), DRL_EINVAL);
    assert_msg_has(&e, "scenario set is empty");
    drl_tuner_free(t);
    free(t);
    /* a negative weight */
    cc.w[DRL_TERM_ISE] = -1;
    drl_tuner t2;
    assert_int_equal(drl_tuner_init(&t2, &L->start, &cc, &e), DRL_EINVAL);
    assert_msg_has(&e, "'ise'");
    loop_free(L);
}

static void every_parameter_name_reads_and_writes_its_own_field(void **st)
{
    (void)st;
    for (int id = 0; id < drl_tune_nparams(); id++) {
        drl_ctlspec c;
        memset(&c, 0, sizeof c);
        const char *n = drl_tune_param_name(id);
        assert_int_equal(drl_tune_param(n, strlen(n)), id);
        drl_tune_set(&c, id, 42.5);
        assert_true(drl_tune_get(&c, id) == 42.5);
        /* exactly one double of the description changed */
        const double *d = (const double *)(const void *)&c;
        int changed = 0;
        for (size_t k = 0; k < sizeof c / sizeof(double); k++)
            changed += d[k] == 42.5;
        assert_int_equal(changed, 1);
    }
    drl_ctlspec c;
    memset(&c, 0, sizeof c);
    drl_tune_set(&c, drl_tune_param("prot_tau", 8), 0.25);
    assert_true(c.prot.tau == 0.25);
    drl_tune_set(&c, drl_tune_param("pr_max", 6), 3300);
    assert_true(c.p.pr_max == 3300);
}

static void generated_strata_repeat_by_seed_and_never_repeat_a_neighbour(void **st)
{
    (void)st;
    drl_rock rocks[3];
    memset(rocks, 0, sizeof rocks);
    for (int i = 0; i < 3; i++) {
        snprintf(rocks[i].name, sizeof rocks[i].name, "r%d", i);
        rocks[i].a[1] = rocks[i].a[6] = rocks[i].a[8] = 1;
    }
    drl_strata a, b;
    unsigned long long s1 = 5, s2 = 5;
    drl_err e;
    assert_int_equal(drl_strata_random(&a, rocks, 3, 12, 0.5, 1.5, &s1, &e), DRL_OK);
    assert_int_equal(drl_strata_random(&b, rocks, 3, 12, 0.5, 1.5, &s2, &e), DRL_OK);
    assert_int_equal(a.n, 12);
    for (int i = 0; i < a.n; i++) {
        assert_true(a.top[i] == b.top[i]);
        assert_string_equal(a.rock[i].name, b.rock[i].name);
        if (i) {
            double th = a.top[i] - a.top[i - 1];
            assert_true(th >= 0.5 && th <= 1.5);
            assert_string_not_equal(a.rock[i].name, a.rock[i - 1].name);
        }
    }
    assert_true(a.top[0] == 0);
    assert_int_equal(drl_strata_random(&a, rocks, 3, 0, 0.5, 1.5, &s1, &e), DRL_EINVAL);
    assert_int_equal(drl_strata_random(&a, rocks, 3, 2, 1.5, 0.5, &s1, &e), DRL_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(finds_the_bowl_centre_with_each_local_and_global_algorithm),
        cmocka_unit_test(a_global_pass_then_a_local_polish_spends_both_budgets),
        cmocka_unit_test(the_same_seed_repeats_a_randomised_search_exactly),
        cmocka_unit_test(a_log_scale_searches_a_range_of_decades),
        cmocka_unit_test(nan_costs_never_reach_nlopt_and_the_best_is_finite),
        cmocka_unit_test(an_interrupt_stops_the_search_and_keeps_the_best_point),
        cmocka_unit_test(an_interrupt_during_the_first_evaluation_returns_the_start),
        cmocka_unit_test(a_failing_nlopt_pass_is_an_error_not_a_result),
        cmocka_unit_test(nlopt_constraints_hold_with_cobyla_and_with_auglag),
        cmocka_unit_test(bad_settings_are_refused_with_the_reason),
        cmocka_unit_test(tunes_a_first_order_loop_into_its_known_itae_optimum),
        cmocka_unit_test(a_diverging_run_costs_a_large_finite_penalty),
        cmocka_unit_test(margins_at_a_layer_tail_and_their_penalty),
        cmocka_unit_test(the_tuner_refuses_an_empty_set_and_bad_parameters),
        cmocka_unit_test(every_parameter_name_reads_and_writes_its_own_field),
        cmocka_unit_test(generated_strata_repeat_by_seed_and_never_repeat_a_neighbour),
    };
    return cmocka_run_group_tests_name("tune", tests, NULL, NULL);
}
