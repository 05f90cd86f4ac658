/* test_explain.c - explain on generated logs: each log is the model with
 * exactly one effect it does not declare (or none, or two, or a periodic
 * disturbance) plus white measurement noise; explain must name the effect,
 * recover its parameters within 10 %, and leave an error within 1.2 times
 * the noise floor */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "meas/drl_meas.h"
#include "thesis/drl_thesis.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN };

#define DT 0.0025
#define SECONDS 48.0

#include "rng.h"

typedef struct {
    drl_model *model;  /* the model under test: no effects */
    drl_strata strata;
    drl_meas log;
} bench;

static void model_init(drl_model *md, const drl_strata *st)
{
    drl_err e;
    drl_tf f, r;
    memset(md, 0, sizeof *md);
    assert_int_equal(drl_tf_lag1(&f, 1, 0.8, 0.1, DT, &e), DRL_OK);
    assert_int_equal(drl_tf_lag1(&r, 1, 1.0, 0.05, DT, &e), DRL_OK);
    assert_int_equal(drl_act_init_single(&md->drill.feed, &f, &e), DRL_OK);
    assert_int_equal(drl_act_init_single(&md->drill.rot, &r, &e), DRL_OK);
    drl_plantcfg_default(&md->drill.cfg);
    md->strata = st;
    md->mode = DRL_REPLAY_COMMANDS;
    md->d0 = 0.1;
}

static float *series(drl_meas *m, int sig)
{
    m->signal[m->nch] = sig;
    m->v[m->nch] = calloc(m->n, sizeof(float));
    assert_non_null(m->v[m->nch]);
    return m->v[m->nch++];
}

/* the log: commands stepping every few seconds, the outputs of the model
 * with the effects fx, noise of 'level' times each channel's span, and a
 * sine of amplitude 'sine' (relative) at 'hz' on prot */
/* the truth's own calibration, when a test sets it (0 / NaN: nominal) */
static double truth_feed_gain = 0, truth_c0 = NAN;

static bench *generate(const drl_fx *fx, int nfx, double level, double sine,
                       double hz, unsigned long long seed)
{
    bench *b = calloc(1, sizeof *b);
    assert_non_null(b);
    drl_thesis_bench(&b->strata);
    b->model = calloc(1, sizeof *b->model);
    drl_model *truth = calloc(1, sizeof *truth);
    assert_non_null(b->model);
    assert_non_null(truth);
    model_init(b->model, &b->strata);
    model_init(truth, &b->strata);
    truth->nfx = nfx;
    for (int i = 0; i < nfx; i++) truth->fx[i] = fx[i];
    truth->feed_gain = truth_feed_gain;
    if (!isnan(truth_c0)) truth->drill.cfg.c0 = truth_c0;
    drl_meas *m = &b->log;
    m->n = m->cap = (size_t)(SECONDS / DT);
    m->x0 = 0;
    m->dx = DT;
    float *fc = series(m, C_FEED_CMD), *rc = series(m, C_RPM_CMD);
    static const double feeds[] = {1200, 2000, 1500, 2600, 1000, 1800, 2300, 1400};
    static const double rpms[] = {60, 95, 75, 110, 70};
    for (size_t k = 0; k < m->n; k++) {
        double t = (double)k * DT;
        fc[k] = (float)feeds[(int)(t / 6.0) % 8];
        rc[k] = (float)rpms[(int)(t / 10.0) % 5];
    }
    float *out[DRL_NCOLS] = {0};
    static const int outs[] = {C_DEPTH, C_FEED, C_RPM, C_PROT, C_ROP};
    /* the outputs join the log after the run: while it runs the log has
     * only the commands, and the depth is the model's own */
    for (int i = 0; i < 5; i++) {
        out[outs[i]] = calloc(m->n, sizeof(float));
        assert_non_null(out[outs[i]]);
    }
    drl_err e;
    drl_status st = drl_replay(truth, m, out, &e);
    if (st) fail_msg("generator: %s", e.msg);
    for (int i = 0; i < 5; i++) {
        m->signal[m->nch] = outs[i];
        m->v[m->nch++] = out[outs[i]];
    }
    rng_state = seed;
    for (int i = 1; i < 5; i++) {
        float *y = out[outs[i]];
        float lo = y[0], hi = y[0];
        for (size_t k = 0; k < m->n; k++) {
            if (y[k] < lo) lo = y[k];
            if (y[k] > hi) hi = y[k];
        }
        double s = level * (hi - lo);
        for (size_t k = 0; k < m->n; k++) {
            double t = (double)k * DT;
            double d = outs[i] == C_PROT ? sine * (hi - lo) * sin(2 * M_PI * hz * t) : 0;
            y[k] = (float)(y[k] + s * nrand() + d);
        }
    }
    free(truth);
    return b;
}

static void bench_free(bench *b)
{
    for (int i = 0; i < b->log.nch; i++) free(b->log.v[i]);
    free(b->model);
    free(b);
}

typedef struct {
    const char *name;
    drl_fx fx;
} fxcase;

/* explain one log with one effect: named, recovered, explained */
static void one_effect(const drl_fx *want, double level, unsigned long long seed)
{
    bench *b = generate(want, 1, level, 0, 0, seed);
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    drl_status st = drl_explain(b->model, &b->log, &o, &r, &e);
    if (st) fail_msg("%s: %s", drl_fx_name(want->kind), e.msg);
    if (r.nfx < 1 || r.fx[0].kind != want->kind || r.fx[0].channel != want->channel)
        fail_msg("%s on %s: found %d effects, first %s on %s", drl_fx_name(want->kind),
                 drl_col_names[want->channel], r.nfx,
                 r.nfx ? drl_fx_name(r.fx[0].kind) : "-",
                 r.nfx ? drl_col_names[r.fx[0].channel] : "-");
    for (int i = 0; i < drl_fx_nparams(want->kind); i++) {
        double got = r.fx[0].p[i], w = want->p[i];
        if (fabs(got - w) > 0.1 * fabs(w))
            fail_msg("%s: %s = %g, generated %g", drl_fx_name(want->kind),
                     drl_fx_param(want->kind, i), got, w);
    }
    if (r.nfx != 1)
        fail_msg("%s: %d effects claimed, 1 generated (second: %s on %s)",
                 drl_fx_name(want->kind), r.nfx, drl_fx_name(r.fx[1].kind),
                 drl_col_names[r.fx[1].channel]);
    for (int i = 0; i < r.nch; i++)
        if (!(r.ch[i].rmse_after <= 1.2 * r.ch[i].noise))
            fail_msg("%s: %s rmse %g after, noise floor %g", drl_fx_name(want->kind),
                     drl_col_names[r.ch[i].channel], r.ch[i].rmse_after,
                     r.ch[i].noise);
    print_message("  %-15s on %-8s found, params", drl_fx_name(want->kind),
                  drl_col_names[want->channel]);
    for (int i = 0; i < drl_fx_nparams(want->kind); i++)
        print_message(" %s %.4g (generated %.4g)", drl_fx_param(want->kind, i),
                      r.fx[0].p[i], want->p[i]);
    for (int i = 0; i < r.nch; i++)
        if (r.ch[i].channel == want->channel ||
            (want->channel == C_FEED_CMD && r.ch[i].channel == C_FEED))
            print_message("; %s rmse %.4g -> %.4g (noise %.4g)",
                          drl_col_names[r.ch[i].channel], r.ch[i].rmse_before,
                          r.ch[i].rmse_after, r.ch[i].noise);
    print_message("\n");
    bench_free(b);
}

static const fxcase cases[] = {
    {"gain", {DRL_FX_GAIN, C_PROT, {0.85}}},
    {"offset", {DRL_FX_OFFSET, C_FEED, {60}}},
    {"delay", {DRL_FX_DELAY, C_RPM, {0.3}}},
    {"slew_limit", {DRL_FX_SLEW, C_FEED, {400, 300}}},
    {"deadband", {DRL_FX_DEADBAND, C_FEED_CMD, {150}}},
    {"asymmetric_lag", {DRL_FX_ASYM_LAG, C_RPM, {0.5, 1.5}}},
    {"droop", {DRL_FX_DROOP, C_RPM, {0.004}}},
    {"wear", {DRL_FX_WEAR, C_ROP, {0.15}}},
    {"rock_band", {DRL_FX_ROCK_BAND, C_ROP, {1.3, 2.0, 1.5}}},
};

static void finds_each_effect_the_model_lacks(void **st)
{
    (void)st;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        one_effect(&cases[i].fx, i % 2 ? 0.004 : 0.008, 100 + i);
}

/* values drawn at test time: the seed is printed, and DRL_EXPLAIN_SEED
 * repeats a run */
static void finds_effects_with_values_drawn_at_random(void **st)
{
    (void)st;
    const char *env = getenv("DRL_EXPLAIN_SEED");
    unsigned long long seed = env ? strtoull(env, NULL, 10)
                                  : (unsigned long long)time(NULL);
    print_message("  DRL_EXPLAIN_SEED=%llu\n", seed);
    rng_state = seed;
    for (int i = 0; i < 3; i++) {
        drl_fx fx;
        memset(&fx, 0, sizeof fx);
        int pick = (int)(urand() * 5);
        double u = urand(), v = urand();
        switch (pick) {
        case 0: fx = (drl_fx){DRL_FX_GAIN, C_PROT, {0.75 + 0.4 * u}}; break;
        case 1: fx = (drl_fx){DRL_FX_DELAY, C_FEED, {0.15 + 0.5 * u}}; break;
        case 2: fx = (drl_fx){DRL_FX_SLEW, C_FEED, {250 + 300 * u, 200 + 300 * v}}; break;
        case 3: fx = (drl_fx){DRL_FX_DROOP, C_RPM, {0.002 + 0.004 * u}}; break;
        default: fx = (drl_fx){DRL_FX_WEAR, C_ROP, {0.05 + 0.2 * u}}; break;
        }
        /* the gain is 0.75-1.15: keep it away from 1 (no effect) */
        if (pick == 0 && fabs(fx.p[0] - 1) < 0.05) fx.p[0] = 0.9;
        double level = 0.003 + 0.007 * urand();
        unsigned long long ns = (unsigned long long)(urand() * 1e9);
        one_effect(&fx, level, ns);
        rng_state = seed + 7919ULL * (unsigned long long)(i + 1);
    }
}

static void a_clean_log_gets_no_effect(void **st)
{
    (void)st;
    for (int i = 0; i < 2; i++) {
        bench *b = generate(NULL, 0, i ? 0.003 : 0.01, 0, 0, 40 + (unsigned)i);
        drl_explain_opts o;
        drl_explain_default(&o);
        drl_explain_result r;
        drl_err e;
        assert_int_equal(drl_explain(b->model, &b->log, &o, &r, &e), DRL_OK);
        if (r.nfx) fail_msg("clean log: %s on %s claimed", drl_fx_name(r.fx[0].kind),
                            drl_col_names[r.fx[0].channel]);
        assert_int_equal(r.nun, 0);
        bench_free(b);
    }
}

/* a logger's resolution (1 psi, 0.1 rpm, ...) leaves most second
 * differences at zero: the noise floor is then the quantisation's */
static void a_quantised_clean_log_gets_no_effect(void **st)
{
    (void)st;
    bench *b = generate(NULL, 0, 0.0005, 0, 0, 8);
    for (int c = 0; c < b->log.nch; c++) {
        if (b->log.signal[c] == C_DEPTH || b->log.signal[c] == C_FEED_CMD ||
            b->log.signal[c] == C_RPM_CMD)
            continue;
        float q = b->log.signal[c] == C_RPM ? 0.1f : 1.0f;
        for (size_t k = 0; k < b->log.n; k++)
            b->log.v[c][k] = q * roundf(b->log.v[c][k] / q);
    }
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_explain(b->model, &b->log, &o, &r, &e), DRL_OK);
    if (r.nfx) fail_msg("quantised clean log: %s on %s claimed",
                        drl_fx_name(r.fx[0].kind), drl_col_names[r.fx[0].channel]);
    for (int i = 0; i < r.nun; i++)
        fail_msg("quantised clean log: %s on %s", r.un[i].periodic ? "periodic" : "unexplained",
                 drl_col_names[r.un[i].channel]);
    bench_free(b);
}

static void two_effects_on_two_channels_are_both_found(void **st)
{
    (void)st;
    drl_fx fx[2] = {{DRL_FX_GAIN, C_PROT, {1.12}},
                    {DRL_FX_SLEW, C_FEED, {450, 350}}};
    bench *b = generate(fx, 2, 0.005, 0, 0, 77);
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_explain(b->model, &b->log, &o, &r, &e), DRL_OK);
    assert_int_equal(r.nfx, 2);
    int seen[2] = {0, 0};
    for (int i = 0; i < r.nfx; i++)
        for (int j = 0; j < 2; j++)
            if (r.fx[i].kind == fx[j].kind && r.fx[i].channel == fx[j].channel) {
                seen[j] = 1;
                for (int p = 0; p < drl_fx_nparams(fx[j].kind); p++)
                    assert_true(fabs(r.fx[i].p[p] - fx[j].p[p]) <= 0.1 * fx[j].p[p]);
            }
    assert_true(seen[0] && seen[1]);
    print_message("  gain on prot %.4g (1.12), slew_limit on feed %.4g/%.4g (450/350)\n",
                  r.fx[0].kind == DRL_FX_GAIN ? r.fx[0].p[0] : r.fx[1].p[0],
                  r.fx[0].kind == DRL_FX_SLEW ? r.fx[0].p[0] : r.fx[1].p[0],
                  r.fx[0].kind == DRL_FX_SLEW ? r.fx[0].p[1] : r.fx[1].p[1]);
    bench_free(b);
}

static void a_periodic_disturbance_is_named_periodic_and_nothing_else(void **st)
{
    (void)st;
    /* 0.7 Hz on prot at 3 % of its span: no effect in the library makes it */
    bench *b = generate(NULL, 0, 0.004, 0.03, 0.7, 91);
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_explain(b->model, &b->log, &o, &r, &e), DRL_OK);
    if (r.nfx) fail_msg("periodic: %s on %s claimed", drl_fx_name(r.fx[0].kind),
                        drl_col_names[r.fx[0].channel]);
    assert_int_equal(r.nun, 1);
    assert_int_equal(r.un[0].channel, C_PROT);
    assert_true(r.un[0].periodic);
    if (fabs(r.un[0].freq - 0.7) > 0.02)
        fail_msg("periodic at %g Hz, generated 0.7 Hz", r.un[0].freq);
    print_message("  periodic on prot at %.4g Hz (generated 0.7 Hz): %s\n",
                  r.un[0].freq, r.un[0].signature);
    bench_free(b);
}

/* the model's own parameters marked free are fitted first, then the
 * effect it lacks is found */
static void free_model_parameters_are_fitted_before_the_effects(void **st)
{
    (void)st;
    truth_feed_gain = 0.9;
    truth_c0 = 400;
    drl_fx fx = {DRL_FX_GAIN, C_RPM, {0.85}};
    bench *b = generate(&fx, 1, 0.005, 0, 0, 21);
    truth_feed_gain = 0;
    truth_c0 = NAN;
    b->model->nfree = 2;
    b->model->free_id[0] = DRL_FREE_FEED_GAIN;
    b->model->free_id[1] = DRL_FREE_C0;
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_explain(b->model, &b->log, &o, &r, &e), DRL_OK);
    assert_int_equal(r.nfree, 2);
    assert_true(fabs(r.free_after[0] - 0.9) < 0.009);
    assert_true(fabs(r.free_after[1] - 400) < 4);
    assert_int_equal(r.nfx, 1);
    assert_true(r.fx[0].kind == DRL_FX_GAIN && r.fx[0].channel == C_RPM);
    assert_true(fabs(r.fx[0].p[0] - 0.85) < 0.0085);
    print_message("  free feed_gain %.4g (0.9), c0 %.4g psi (400); gain on rpm %.4g (0.85)\n",
                  r.free_after[0], r.free_after[1], r.fx[0].p[0]);
    bench_free(b);
}

static void a_log_too_short_or_without_outputs_is_refused(void **st)
{
    (void)st;
    bench *b = generate(NULL, 0, 0.005, 0, 0, 3);
    drl_meas m = b->log;
    m.n = 100;
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_explain(b->model, &m, &o, &r, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "100 samples; a fit needs at least 200") != NULL);
    m = b->log;
    m.nch = 2; /* the commands only */
    assert_int_equal(drl_explain(b->model, &m, &o, &r, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "measures none of the model's outputs") != NULL);
    bench_free(b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(finds_each_effect_the_model_lacks),
        cmocka_unit_test(finds_effects_with_values_drawn_at_random),
        cmocka_unit_test(a_clean_log_gets_no_effect),
        cmocka_unit_test(a_quantised_clean_log_gets_no_effect),
        cmocka_unit_test(two_effects_on_two_channels_are_both_found),
        cmocka_unit_test(a_periodic_disturbance_is_named_periodic_and_nothing_else),
        cmocka_unit_test(free_model_parameters_are_fitted_before_the_effects),
        cmocka_unit_test(a_log_too_short_or_without_outputs_is_refused),
    };
    return cmocka_run_group_tests_name("explain", tests, NULL, NULL);
}
