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
    /* the default start: the generator starts at rest on the first
     * commands, which the default must find (started at the mean of 3
     * noisy samples instead, a 48 s log's prot gain came out 4 of its
     * standard errors off) */
    md->initial = DRL_INIT_AUTO;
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
/* the truth's own parameters, where a test sets them (NaN: as the model
 * under test declares them) */
static double truth_par[DRL_NFREE] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};

static void truth_reset(void)
{
    for (int i = 0; i < DRL_NFREE; i++) truth_par[i] = NAN;
}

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
    for (int i = 0; i < DRL_NFREE; i++)
        if (!isnan(truth_par[i])) drl_model_set(truth, i, truth_par[i]);
    truth_reset();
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

/* every 95 % interval of a parameter whose truth the log knows, over
 * the tests before the one that judges them: how many cover it, and the
 * errors in units of each interval's own standard error */
static int cover_n, cover_in, cover_off;
static double cover_z2;

static void cover(const char *what, double truth, double lo, double hi)
{
    if (!(hi > lo)) fail_msg("%s: no 95 %% interval (%g .. %g)", what, lo, hi);
    double z = (0.5 * (lo + hi) - truth) / ((hi - lo) / (2 * 1.96));
    /* counted on fixed seeds only: the judgement is the same every run */
    if (!cover_off) {
        cover_n++;
        cover_in += lo <= truth && truth <= hi;
        cover_z2 += z * z;
    }
    print_message("    %s: 95 %% %.6g .. %.6g, truth %.6g (z %.2f)\n", what, lo, hi,
                  truth, z);
}

/* what explain said, for a failure's message and the log */
static void show(const char *what, const drl_explain_result *r)
{
    print_message("  %s: %d findings\n", what, r->nfind);
    for (int i = 0; i < r->nfind; i++) {
        const drl_finding *f = &r->find[i];
        if (f->refit)
            print_message("    model off: %s %.5g -> %.5g", drl_free_name(f->param),
                          f->declared, f->fitted);
        else
            print_message("    %s on %s %.5g %.5g %.5g", drl_fx_name(f->fx.kind),
                          drl_col_names[f->fx.channel], f->fx.p[0], f->fx.p[1],
                          f->fx.p[2]);
        print_message(" (dBIC %.4g)", r->find_dbic[i]);
        if (r->has_alt[i]) {
            const drl_finding *a = &r->alt[i];
            if (a->refit)
                print_message("; or model off: %s %.5g", drl_free_name(a->param), a->fitted);
            else
                print_message("; or %s on %s %.5g", drl_fx_name(a->fx.kind),
                              drl_col_names[a->fx.channel], a->fx.p[0]);
            print_message(" (%.3g between)", r->alt_dbic[i]);
        }
        print_message("\n");
    }
    for (int i = 0; i < r->npar; i++)
        print_message("    par %d.%d %.5g [%.5g, %.5g]\n", r->par[i].f, r->par[i].j,
                      r->par[i].value, r->par[i].lo, r->par[i].hi);
    for (int i = 0; i < r->nch; i++)
        print_message("    %-5s rmse %.4g -> %.4g (noise %.4g)\n",
                      drl_col_names[r->ch[i].channel], r->ch[i].rmse_before,
                      r->ch[i].rmse_after, r->ch[i].noise);
    for (int i = 0; i < r->nun; i++)
        print_message("    unexplained %s: %s\n", drl_col_names[r->un[i].channel],
                      r->un[i].signature);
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
    /* a band's edges are places between depth samples, not levels the
     * curvature speaks for */
    for (int i = want->kind == DRL_FX_ROCK_BAND ? 2 : 0;
         i < drl_fx_nparams(want->kind); i++)
        cover(drl_fx_param(want->kind, i), want->p[i], r.lo[0][i], r.hi[0][i]);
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
    cover_off = 1;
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
    cover_off = 0;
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
        if (r.nfind) fail_msg("clean log: model off claimed (%s)",
                              drl_free_name(r.find[0].param));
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
    show("gain on prot, slew on feed", &r);
    assert_int_equal(r.nfx, 2);
    int seen[2] = {0, 0};
    for (int i = 0; i < r.nfx; i++)
        for (int j = 0; j < 2; j++)
            if (r.fx[i].kind == fx[j].kind && r.fx[i].channel == fx[j].channel) {
                seen[j] = 1;
                for (int p = 0; p < drl_fx_nparams(fx[j].kind); p++) {
                    assert_true(fabs(r.fx[i].p[p] - fx[j].p[p]) <= 0.1 * fx[j].p[p]);
                    cover(drl_fx_param(fx[j].kind, p), fx[j].p[p], r.lo[i][p], r.hi[i][p]);
                }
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

/* explain a generated log with the default options */
static void run(bench *b, drl_explain_result *r, const char *what)
{
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_err e;
    drl_status st = drl_explain(b->model, &b->log, &o, r, &e);
    if (st) fail_msg("%s: %s", what, e.msg);
    show(what, r);
}

/* the finding of an effect of this kind on this channel, or -1 */
static int found_fx(const drl_explain_result *r, int kind, int chan)
{
    for (int i = 0; i < r->nfind; i++)
        if (!r->find[i].refit && r->find[i].fx.kind == (drl_fx_kind)kind &&
            r->find[i].fx.channel == chan)
            return i;
    return -1;
}

static int found_refit(const drl_explain_result *r, int id)
{
    for (int i = 0; i < r->nfind; i++)
        if (r->find[i].refit && r->find[i].param == id) return i;
    return -1;
}

static void every_channel_to_the_noise(const drl_explain_result *r, const char *what)
{
    for (int i = 0; i < r->nch; i++)
        if (!(r->ch[i].rmse_after <= 1.2 * r->ch[i].noise))
            fail_msg("%s: %s rmse %g after, noise floor %g", what,
                     drl_col_names[r->ch[i].channel], r->ch[i].rmse_after,
                     r->ch[i].noise);
}

static void near(double got, double want, double rel, const char *what)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("%s: %g, generated %g", what, got, want);
}

/* the feed drive acting 0.3 s late: every channel downstream is late,
 * which a sensor delay on feed or a lag (asymmetric_lag 0.3/0.3, as
 * before) cannot make */
static void a_command_delay_is_found_not_a_lag(void **st)
{
    (void)st;
    drl_fx fx = {DRL_FX_CMD_DELAY, C_FEED_CMD, {0.3}};
    bench *b = generate(&fx, 1, 0.005, 0, 0, 151);
    drl_explain_result r;
    run(b, &r, "command delay 0.3 s on feed");
    int i = found_fx(&r, DRL_FX_CMD_DELAY, C_FEED_CMD);
    if (i < 0) fail_msg("command_delay on feed_cmd not found");
    near(r.find[i].fx.p[0], 0.3, 0.05, "command_delay tau");
    assert_int_equal(r.nfind, 1);
    assert_int_equal(r.nun, 0);
    every_channel_to_the_noise(&r, "command delay");
    bench_free(b);
}

/* a command delay beside a rpm sensor gain: the gain no longer hides the
 * delay; both with intervals of a few per cent at most */
static void a_command_delay_and_a_rpm_gain_are_both_found_within_their_intervals(void **st)
{
    (void)st;
    drl_fx fx[2] = {{DRL_FX_CMD_DELAY, C_FEED_CMD, {0.3}}, {DRL_FX_GAIN, C_RPM, {0.9}}};
    bench *b = generate(fx, 2, 0.005, 0, 0, 152);
    drl_explain_result r;
    run(b, &r, "command delay 0.3 s on feed, gain 0.9 on rpm");
    assert_int_equal(r.nfind, 2);
    for (int k = 0; k < 2; k++) {
        int i = found_fx(&r, fx[k].kind, fx[k].channel);
        if (i < 0) fail_msg("%s on %s not found", drl_fx_name(fx[k].kind),
                            drl_col_names[fx[k].channel]);
        near(r.find[i].fx.p[0], fx[k].p[0], 0.05, drl_fx_name(fx[k].kind));
        /* its 95 % interval, from the curvature: covers the truth, and
         * is no wider than a few per cent (19200 samples of it) */
        int fxi = r.find_fx[i];
        double lo = r.lo[fxi][0], hi = r.hi[fxi][0];
        cover(drl_fx_name(fx[k].kind), fx[k].p[0], lo, hi);
        assert_true(hi - lo < 0.05 * fx[k].p[0]);
    }
    /* both in the parameters, with their correlation */
    assert_int_equal(r.npar, 2);
    assert_true(fabs(r.corr[0][1]) <= 1 && r.corr[0][1] == r.corr[1][0]);
    every_channel_to_the_noise(&r, "command delay and gain");
    bench_free(b);
}

/* the declared feed lag 10 % short and nothing else wrong: the model is
 * off (feed_tau x1.1), not a deadband and an asymmetric lag */
static void a_feed_tau_ten_percent_short_is_a_refit_and_no_effect(void **st)
{
    (void)st;
    truth_par[DRL_FREE_FEED_TAU] = 1.1;
    bench *b = generate(NULL, 0, 0.005, 0, 0, 153);
    drl_explain_result r;
    run(b, &r, "feed tau 10 % short");
    int i = found_refit(&r, DRL_FREE_FEED_TAU);
    if (i < 0) fail_msg("feed_tau not refitted");
    assert_int_equal(r.nfx, 0);
    assert_int_equal(r.nfind, 1);
    assert_int_equal(r.nfree, 0);
    near(r.find[i].fitted, 1.1, 0.01, "feed_tau");
    assert_true(r.find[i].declared == 1);
    /* the refit's own interval */
    assert_int_equal(r.npar, 1);
    cover("feed_tau", 1.1, r.par[0].lo, r.par[0].hi);
    /* and the model keeps it */
    near(drl_model_get(b->model, DRL_FREE_FEED_TAU), 1.1, 0.01, "the model's feed_tau");
    every_channel_to_the_noise(&r, "feed tau");
    bench_free(b);
}

/* with only the actuators' own channels logged (feed, rpm: no prot, no
 * rop downstream), a drive's delay and the feed sensor's read alike: not
 * identifiable, both named */
static void a_command_delay_seen_only_on_feed_is_named_beside_a_sensor_delay(void **st)
{
    (void)st;
    drl_fx fx = {DRL_FX_CMD_DELAY, C_FEED_CMD, {0.3}};
    bench *b = generate(&fx, 1, 0.005, 0, 0, 156);
    int keep = 0;
    for (int i = 0; i < b->log.nch; i++) {
        int sg = b->log.signal[i];
        if (sg == C_PROT || sg == C_ROP) {
            free(b->log.v[i]);
            continue;
        }
        b->log.signal[keep] = sg;
        b->log.v[keep++] = b->log.v[i];
    }
    b->log.nch = keep;
    drl_explain_result r;
    run(b, &r, "command delay 0.3 s, only feed and rpm logged");
    assert_int_equal(r.nfind, 1);
    assert_false(r.find[0].refit);
    assert_true(r.has_alt[0]);
    assert_false(r.alt[0].refit);
    /* the two delays, in either order */
    int k0 = r.find[0].fx.kind, k1 = r.alt[0].fx.kind;
    assert_true((k0 == DRL_FX_CMD_DELAY && k1 == DRL_FX_DELAY) ||
                (k0 == DRL_FX_DELAY && k1 == DRL_FX_CMD_DELAY));
    near(r.find[0].fx.p[0], 0.3, 0.05, "the delay kept");
    near(r.alt[0].fx.p[0], 0.3, 0.05, "the delay named beside it");
    assert_true(fabs(r.alt_dbic[0]) <= 10);
    every_channel_to_the_noise(&r, "command delay on feed alone");
    bench_free(b);
}

/* a 10 Hz logger written at 400 Hz: each reading held 40 rows, read 13
 * rows off the commands' steps (which the controller logged itself, at
 * 400 Hz) */
static void hold(bench *b, int rows)
{
    for (int c = 0; c < b->log.nch; c++) {
        int sg = b->log.signal[c];
        if (sg == C_FEED_CMD || sg == C_RPM_CMD || sg == C_DEPTH) continue;
        for (size_t k = 13; k < b->log.n; k++)
            b->log.v[c][k] = b->log.v[c][k - (k - 13) % (size_t)rows];
    }
}

/* delta BIC on the effective count: the same gain on prot, logged by a
 * 10 Hz logger held 40 rows, weighs each row by the channel's
 * neff_ratio (drl_sampling's), where counting rows its delta BIC would
 * be the 400 Hz log's; and the holds invent nothing (read unheld, the
 * model leads a held log by half a reading: a 'delay' of 0.05 s) */
static void a_held_log_weighs_its_effective_samples_and_invents_nothing(void **st)
{
    (void)st;
    drl_fx fx = {DRL_FX_GAIN, C_PROT, {0.9}};
    double dbic[2], ne[2] = {0, 0};
    for (int h = 0; h < 2; h++) {
        bench *b = generate(&fx, 1, 0.005, 0, 0, 157);
        if (h) hold(b, 40);
        drl_explain_result r;
        run(b, &r, h ? "gain 0.9 on prot, held 40 rows" : "gain 0.9 on prot, 400 Hz");
        for (int i = 0; i < r.nch; i++) {
            const drl_sampling *sp = &r.ch[i].sampling;
            print_message("    %-5s held %d, %.3g rows a reading, rho %.3g, neff_ratio %.4g\n",
                          drl_col_names[r.ch[i].channel], sp->held, sp->rows_per_reading,
                          sp->rho, sp->neff_ratio);
            assert_int_equal(sp->held, h);
            if (r.ch[i].channel == C_PROT) ne[h] = sp->neff_ratio;
        }
        int i = found_fx(&r, DRL_FX_GAIN, C_PROT);
        if (i < 0) fail_msg("the prot gain not found");
        near(r.find[i].fx.p[0], 0.9, 0.01, "gain on prot");
        assert_int_equal(r.nfind, 1);
        dbic[h] = r.find_dbic[i];
        bench_free(b);
    }
    /* prot's squared errors, which the gain mends, weigh its effective
     * share of a sample: the delta BIC falls as that share does */
    double ratio = dbic[1] / dbic[0], want = ne[1] / ne[0];
    print_message("  delta BIC %.4g at 400 Hz, %.4g held 40 rows: ratio 1/%.4g; prot's "
                  "neff_ratio 1/%.4g -> 1/%.4g\n", dbic[0], dbic[1], 1 / ratio,
                  1 / ne[0], 1 / ne[1]);
    assert_true(ratio > 0.8 * want && ratio < 1.25 * want);
}

/* spikes on prot, out of the vocabulary: named as spikes with their
 * count and times, never as an effect */
static void spikes_are_counted_and_timed_not_explained(void **st)
{
    (void)st;
    bench *b = generate(NULL, 0, 0.005, 0, 0, 158);
    static const double at[4] = {5, 15.5, 26, 37.25};
    for (int c = 0; c < b->log.nch; c++)
        if (b->log.signal[c] == C_PROT)
            for (int i = 0; i < 4; i++)
                b->log.v[c][(size_t)(at[i] / DT)] += 250.0f; /* ~30 noise sigmas */
    drl_explain_result r;
    run(b, &r, "4 spikes on prot");
    assert_int_equal(r.nfind, 0);
    assert_int_equal(r.nun, 1);
    assert_int_equal(r.un[0].channel, C_PROT);
    assert_false(r.un[0].periodic);
    assert_int_equal(r.un[0].outliers, 4);
    for (int i = 0; i < 4; i++) assert_true(fabs(r.un[0].outlier_x[i] - at[i]) < 1e-6);
    assert_non_null(strstr(r.un[0].signature, "4 spikes"));
    bench_free(b);
}

/* free: [feed_gain, rot_gain] and a rpm sensor gain: rot_gain fitted on
 * rpm matches rpm, but leaves prot and rop wrong: the sensor is named */
static void a_rpm_sensor_gain_is_not_absorbed_by_rot_gain(void **st)
{
    (void)st;
    drl_fx fx = {DRL_FX_GAIN, C_RPM, {0.91}};
    bench *b = generate(&fx, 1, 0.005, 0, 0, 154);
    b->model->nfree = 2;
    b->model->free_id[0] = DRL_FREE_FEED_GAIN;
    b->model->free_id[1] = DRL_FREE_ROT_GAIN;
    drl_explain_result r;
    run(b, &r, "rpm sensor gain 0.91, free feed_gain, rot_gain");
    int i = found_fx(&r, DRL_FX_GAIN, C_RPM);
    if (i < 0) fail_msg("the rpm gain not found");
    near(r.find[i].fx.p[0], 0.91, 0.01, "gain on rpm");
    cover("gain on rpm", 0.91, r.lo[r.find_fx[i]][0], r.hi[r.find_fx[i]][0]);
    assert_int_equal(found_refit(&r, DRL_FREE_ROT_GAIN), -1);
    assert_int_equal(r.nfind, 1);
    assert_true(drl_model_get(b->model, DRL_FREE_ROT_GAIN) == 1);
    every_channel_to_the_noise(&r, "rpm gain");
    bench_free(b);
}

/* c0 off by 300 psi is a constant on Prot, exactly as a prot sensor's
 * offset (no droop: nothing else sees Prot): not identifiable, both
 * named, the refit kept */
static void c0_off_and_a_prot_offset_are_named_not_identifiable(void **st)
{
    (void)st;
    drl_model probe;
    memset(&probe, 0, sizeof probe);
    drl_plantcfg_default(&probe.drill.cfg);
    truth_par[DRL_FREE_C0] = probe.drill.cfg.c0 + 300;
    bench *b = generate(NULL, 0, 0.005, 0, 0, 155);
    drl_explain_result r;
    run(b, &r, "c0 300 psi off");
    assert_int_equal(r.nfind, 1);
    assert_true(r.find[0].refit && r.find[0].param == DRL_FREE_C0);
    near(r.find[0].fitted - r.find[0].declared, 300, 0.02, "c0 change");
    assert_true(r.has_alt[0]);
    assert_false(r.alt[0].refit);
    assert_int_equal(r.alt[0].fx.kind, DRL_FX_OFFSET);
    assert_int_equal(r.alt[0].fx.channel, C_PROT);
    near(r.alt[0].fx.p[0], 300, 0.02, "the offset named beside it");
    assert_true(fabs(r.alt_dbic[0]) <= 10);
    every_channel_to_the_noise(&r, "c0");
    bench_free(b);
}

/* the model's own parameters named free compete with the effects: each
 * found where it pays (nothing fitted first, r.nfree 0), with the effect
 * the model lacks */
static void free_model_parameters_compete_with_the_effects(void **st)
{
    (void)st;
    truth_par[DRL_FREE_FEED_GAIN] = 0.9;
    truth_par[DRL_FREE_C0] = 400;
    drl_fx fx = {DRL_FX_GAIN, C_RPM, {0.85}};
    bench *b = generate(&fx, 1, 0.005, 0, 0, 21);
    b->model->nfree = 2;
    b->model->free_id[0] = DRL_FREE_FEED_GAIN;
    b->model->free_id[1] = DRL_FREE_C0;
    drl_explain_result r;
    run(b, &r, "feed_gain 0.9, c0 400, gain on rpm 0.85");
    assert_int_equal(r.nfree, 0);
    assert_int_equal(r.nfind, 3);
    int g = found_refit(&r, DRL_FREE_FEED_GAIN), c0 = found_refit(&r, DRL_FREE_C0);
    int rg = found_fx(&r, DRL_FX_GAIN, C_RPM);
    assert_true(g >= 0 && c0 >= 0 && rg >= 0);
    near(r.find[g].fitted, 0.9, 0.01, "feed_gain");
    near(r.find[c0].fitted, 400, 0.01, "c0");
    near(r.find[rg].fx.p[0], 0.85, 0.01, "gain on rpm");
    for (int a = 0; a < r.npar; a++) {
        const drl_explain_par *q = &r.par[a];
        double t = q->f == g ? 0.9 : q->f == c0 ? 400 : 0.85;
        cover(q->f == g ? "feed_gain" : q->f == c0 ? "c0" : "gain on rpm", t, q->lo, q->hi);
    }
    every_channel_to_the_noise(&r, "free parameters");
    bench_free(b);
}

/* the 95 % intervals of the tests before (every parameter with a known
 * truth on a fixed seed: 21) cover it about 95 % of the time, and the
 * errors are as large as the intervals say: intervals too narrow or too
 * wide fail.  Run alone it has nothing to judge. */
static void intervals_cover_the_truth_about_95_percent_of_the_time(void **st)
{
    (void)st;
    if (cover_n == 0) skip();
    print_message("  %d of %d intervals cover the truth; mean z^2 %.3g\n", cover_in,
                  cover_n, cover_z2 / cover_n);
    assert_true(cover_n >= 20);
    assert_true(cover_in >= 0.85 * cover_n);
    assert_true(cover_z2 / cover_n <= 2 && cover_z2 / cover_n >= 0.3);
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
        cmocka_unit_test(a_command_delay_is_found_not_a_lag),
        cmocka_unit_test(a_command_delay_and_a_rpm_gain_are_both_found_within_their_intervals),
        cmocka_unit_test(a_feed_tau_ten_percent_short_is_a_refit_and_no_effect),
        cmocka_unit_test(a_command_delay_seen_only_on_feed_is_named_beside_a_sensor_delay),
        cmocka_unit_test(a_rpm_sensor_gain_is_not_absorbed_by_rot_gain),
        cmocka_unit_test(a_held_log_weighs_its_effective_samples_and_invents_nothing),
        cmocka_unit_test(spikes_are_counted_and_timed_not_explained),
        cmocka_unit_test(c0_off_and_a_prot_offset_are_named_not_identifiable),
        cmocka_unit_test(free_model_parameters_compete_with_the_effects),
        cmocka_unit_test(intervals_cover_the_truth_about_95_percent_of_the_time),
        cmocka_unit_test(a_log_too_short_or_without_outputs_is_refused),
    };
    if (getenv("DRL_TEST_FILTER")) cmocka_set_test_filter(getenv("DRL_TEST_FILTER"));
    return cmocka_run_group_tests_name("explain", tests, NULL, NULL);
}
