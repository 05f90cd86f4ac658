/* test_depth.c - the model by depth on hand-built depth-indexed logs: a
 * hole drilled through rock A with W and N varying sample to sample and
 * lognormal ROP noise of known sigma; compare must give the ln-ROP error
 * at sigma for rock A and far above it for another rock, and explain must
 * find the bands, wear and Prot offsets put into the log (their edges
 * within a few samples, their levels inside the intervals it reports) and
 * nothing on a clean log */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN };

#include "rng.h"

#define N 2000
#define TOP 1000.0   /* ft, the log's first depth; 1 ft a sample */
#define SIGMA 0.05   /* ln-ROP noise */
#define PSIG 8.0     /* Prot noise, psi */

static drl_rock rock_a(void)
{
    drl_rock r;
    memset(&r, 0, sizeof r);
    strcpy(r.name, "A");
    r.a[1] = 0.02; r.a[2] = 0.9; r.a[3] = 0.6;
    r.a[6] = 14; r.a[7] = 0.66;
    r.a[8] = r.a[1] / 5; r.a[9] = r.a[2]; r.a[10] = r.a[3] - 1;
    return r;
}

static drl_rock rock_b(void)
{
    drl_rock r = rock_a();
    strcpy(r.name, "B");
    r.a[1] = 0.05; r.a[2] = 0.75; r.a[3] = 0.7;
    r.a[6] = 20; r.a[7] = 0.62;
    r.a[8] = r.a[1] / 5; r.a[9] = r.a[2]; r.a[10] = r.a[3] - 1;
    return r;
}

typedef struct {
    double top, bottom, factor;
} band;

typedef struct {
    int wob, torque;     /* log W as wob (lbf), Prot as torque (ft*lbf) */
    int nband;
    band b[3];
    double wear;         /* per ft */
    double prot_offset;  /* psi */
    double rop_gain;
    double sigma;
} truth;

static float *series(drl_meas *m, int sig)
{
    m->signal[m->nch] = sig;
    m->v[m->nch] = calloc(m->n, sizeof(float));
    assert_non_null(m->v[m->nch]);
    return m->v[m->nch++];
}

/* the log: a hand-written generator, the laws written out here (not
 * drl_rock_eval), so that a wrong law in the core shows */
static void make_log(drl_meas *m, const truth *t, unsigned long long seed)
{
    memset(m, 0, sizeof *m);
    m->n = m->cap = N;
    m->by_depth = 1;
    m->x0 = TOP;
    m->dx = 1;
    float *w = series(m, t->wob ? DRL_MEAS_WOB : C_FEED);
    float *n = series(m, C_RPM);
    float *r = series(m, C_ROP);
    float *p = series(m, t->torque ? DRL_MEAS_TORQUE : C_PROT);
    drl_rock a = rock_a();
    rng_state = seed;
    for (size_t k = 0; k < N; k++) {
        double d = TOP + (double)k;
        /* W and N vary slowly and sample to sample, as a driller's do */
        double W = 1800 + 500 * sin(d / 37.0) + 150 * nrand();
        double R = 90 + 25 * sin(d / 53.0 + 1) + 8 * nrand();
        double f = exp(-t->wear * (d - TOP));
        for (int i = 0; i < t->nband; i++)
            if (d >= t->b[i].top && d < t->b[i].bottom) f *= t->b[i].factor;
        double rop = (t->rop_gain > 0 ? t->rop_gain : 1) * f * a.a[1] *
                     pow(W, a.a[2]) * pow(R, a.a[3]) * exp(t->sigma * nrand());
        double prot = a.a[6] * pow(W, a.a[7]) + 325 + 1.8443 * R +
                      t->prot_offset + PSIG * nrand();
        w[k] = (float)(t->wob ? W * 37.5 : W);
        n[k] = (float)R;
        r[k] = (float)rop;
        p[k] = (float)(t->torque ? prot * 6.25 : prot);
    }
    m->rows = N;
}

static void model_of(drl_model *md, drl_strata *s, drl_rock r)
{
    drl_err e;
    memset(md, 0, sizeof *md);
    drl_plantcfg_default(&md->drill.cfg);
    drl_strata_clear(s);
    assert_int_equal(drl_strata_add(s, 0, &r, &e), DRL_OK);
    md->strata = s;
}

static drl_depthlog inputs(const drl_meas *m, const drl_model *md)
{
    drl_depthlog dl;
    drl_err e;
    if (drl_depth_inputs(&dl, m, &md->drill.cfg, &e)) fail_msg("%s", e.msg);
    return dl;
}

static const drl_fitstat *chan(const drl_depth_cmp *c, int col)
{
    for (int i = 0; i < c->nch; i++)
        if (c->channel[i] == col) return &c->st[i];
    fail_msg("no channel %d", col);
    return NULL;
}

static void compare_gives_sigma_for_the_right_rock_and_more_for_another(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA};
    make_log(&m, &t, 7);
    drl_model md;
    drl_strata st;
    drl_err e;
    model_of(&md, &st, rock_a());
    drl_depthlog dl = inputs(&m, &md);
    assert_int_equal(dl.usable, N);
    drl_depth_cmp c;
    assert_int_equal(drl_depth_compare(&md, &dl, &c, &e), DRL_OK);
    const drl_fitstat *rop = chan(&c, C_ROP), *prot = chan(&c, C_PROT);
    assert_true(c.ln[0]);
    assert_int_equal(rop->n, N);
    /* the rmse of ln R is the noise's sigma, within its sampling spread */
    assert_true(fabs(rop->rmse - SIGMA) < 0.1 * SIGMA);
    assert_true(fabs(rop->bias) < 0.01);
    assert_true(rop->fit > 70);
    assert_true(fabs(prot->rmse - PSIG) < 0.1 * PSIG);
    /* the ln residual of the right law is white against ln W and ln N */
    assert_true(rop->nout_ccf[0] < 5 && rop->nout_ccf[1] < 5);
    model_of(&md, &st, rock_b());
    assert_int_equal(drl_depth_compare(&md, &dl, &c, &e), DRL_OK);
    rop = chan(&c, C_ROP);
    prot = chan(&c, C_PROT);
    assert_true(rop->rmse > 5 * SIGMA);
    assert_true(prot->rmse > 5 * PSIG);
    drl_depth_free(&dl);
    drl_meas_free(&m);
}

static void wob_and_torque_meet_the_model_through_the_drills_constants(void **s)
{
    (void)s;
    drl_meas m1, m2;
    truth t = {.sigma = SIGMA};
    make_log(&m1, &t, 11);
    t.wob = t.torque = 1;
    make_log(&m2, &t, 11);
    drl_model md;
    drl_strata st;
    drl_err e;
    model_of(&md, &st, rock_a());
    drl_depthlog a = inputs(&m1, &md), b = inputs(&m2, &md);
    assert_true(b.w_from_wob && b.prot_from_torque && !a.w_from_wob);
    drl_depth_cmp ca, cb;
    assert_int_equal(drl_depth_compare(&md, &a, &ca, &e), DRL_OK);
    assert_int_equal(drl_depth_compare(&md, &b, &cb, &e), DRL_OK);
    assert_true(fabs(chan(&ca, C_ROP)->rmse - chan(&cb, C_ROP)->rmse) < 1e-4);
    assert_true(fabs(chan(&ca, C_PROT)->rmse - chan(&cb, C_PROT)->rmse) < 0.05);
    /* with another constant, the same wob is another W: the error shows */
    md.drill.cfg.lbf_per_psi = 30;
    drl_depthlog c = inputs(&m2, &md);
    drl_depth_cmp cc;
    assert_int_equal(drl_depth_compare(&md, &c, &cc, &e), DRL_OK);
    assert_true(chan(&cc, C_ROP)->rmse > 2 * SIGMA);
    drl_depth_free(&a);
    drl_depth_free(&b);
    drl_depth_free(&c);
    drl_meas_free(&m1);
    drl_meas_free(&m2);
}

static void eval_multiplies_every_band_and_reads_wear_from_the_first_depth(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = 0};
    make_log(&m, &t, 3);
    drl_model md;
    drl_strata st;
    drl_err e;
    model_of(&md, &st, rock_a());
    drl_depthlog dl = inputs(&m, &md);
    float *r0 = malloc(N * sizeof *r0), *r1 = malloc(N * sizeof *r1);
    assert_non_null(r0);
    assert_non_null(r1);
    assert_int_equal(drl_depth_eval(&md, &dl, r0, NULL, NULL, NULL, &e), DRL_OK);
    md.fx[0] = (drl_fx){DRL_FX_ROCK_BAND, C_ROP, {1100, 1300, 0.5}};
    md.fx[1] = (drl_fx){DRL_FX_ROCK_BAND, C_ROP, {1200, 1400, 0.8}};
    md.fx[2] = (drl_fx){DRL_FX_WEAR, C_ROP, {1e-4}};
    md.fx[3] = (drl_fx){DRL_FX_DELAY, C_ROP, {0.5}}; /* no meaning by depth */
    md.nfx = 4;
    int ign = -1;
    assert_int_equal(drl_depth_eval(&md, &dl, r1, NULL, NULL, &ign, &e), DRL_OK);
    assert_int_equal(ign, 1);
    static const double at[4] = {1050, 1150, 1250, 1350};
    static const double f[4] = {1, 0.5, 0.4, 0.8};
    for (int i = 0; i < 4; i++) {
        size_t k = (size_t)(at[i] - TOP);
        double want = f[i] * exp(-1e-4 * (at[i] - TOP));
        assert_true(fabs(r1[k] / r0[k] - want) < 1e-5);
    }
    free(r0);
    free(r1);
    drl_depth_free(&dl);
    drl_meas_free(&m);
}

static drl_explain_result explain(drl_meas *m, drl_model *md)
{
    drl_explain_opts o;
    drl_explain_default(&o);
    o.max_effects = md->nfx + 6;
    drl_explain_result r;
    drl_err e;
    drl_depthlog dl = inputs(m, md);
    if (drl_depth_explain(md, &dl, &o, &r, &e)) fail_msg("%s", e.msg);
    drl_depth_free(&dl);
    return r;
}

static void nothing_is_found_on_a_clean_log(void **s)
{
    (void)s;
    for (unsigned long long seed = 1; seed <= 5; seed++) {
        drl_meas m;
        truth t = {.sigma = SIGMA};
        make_log(&m, &t, seed);
        drl_model md;
        drl_strata st;
        model_of(&md, &st, rock_a());
        drl_explain_result r = explain(&m, &md);
        assert_int_equal(r.nfx, 0);
        assert_int_equal(md.nfx, 0);
        assert_int_equal(r.nun, 0);
        assert_true(r.ch[0].ln && r.ch[0].channel == C_ROP);
        assert_true(fabs(r.ch[0].noise - SIGMA) < 0.15 * SIGMA);
        drl_meas_free(&m);
    }
}

static const drl_fx *found(const drl_explain_result *r, int kind, int col,
                           double near, int *at)
{
    for (int i = 0; i < r->nfx; i++)
        if ((int)r->fx[i].kind == kind && r->fx[i].channel == col &&
            (kind != DRL_FX_ROCK_BAND || fabs(r->fx[i].p[0] - near) < 20)) {
            if (at) *at = i;
            return &r->fx[i];
        }
    return NULL;
}

/* a 95 % interval holds the truth 19 times in 20: over ten logs, at
 * least 8 (a chance of 1 in 100 to see fewer); each within three widths */
static void a_band_is_found_where_it_is_with_its_factor_in_its_interval(void **s)
{
    (void)s;
    int covered = 0;
    for (unsigned long long seed = 1; seed <= 10; seed++) {
        drl_meas m;
        truth t = {.sigma = SIGMA, .nband = 1, .b = {{1500, 1620, 0.6}}};
        make_log(&m, &t, seed);
        drl_model md;
        drl_strata st;
        model_of(&md, &st, rock_a());
        drl_explain_result r = explain(&m, &md);
        int i = -1;
        const drl_fx *b = found(&r, DRL_FX_ROCK_BAND, C_ROP, 1500, &i);
        assert_non_null(b);
        assert_int_equal(r.nfx, 1);
        assert_true(fabs(b->p[0] - 1500) <= 3);
        assert_true(fabs(b->p[1] - 1620) <= 3);
        covered += r.lo[i][2] < 0.6 && 0.6 < r.hi[i][2];
        double wd = r.hi[i][2] - r.lo[i][2];
        assert_true(r.lo[i][2] - wd < 0.6 && 0.6 < r.hi[i][2] + wd);
        assert_true(wd < 0.03);
        assert_true(r.ch[0].rmse_after < 1.1 * r.ch[0].noise);
        assert_true(r.ch[0].rmse_before > 2 * r.ch[0].noise);
        assert_true(r.dbic[0] < -10);
        /* the model has it now */
        assert_int_equal(md.nfx, 1);
        assert_true(md.fx[0].kind == DRL_FX_ROCK_BAND);
        drl_meas_free(&m);
    }
    assert_true(covered >= 8);
}

static void several_bands_and_a_prot_offset_are_all_found(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA, .nband = 3, .wob = 1, .torque = 1,
               .b = {{1200, 1260, 0.7}, {1600, 1800, 1.4}, {2500, 2540, 0.5}},
               .prot_offset = 60};
    make_log(&m, &t, 5);
    drl_model md;
    drl_strata st;
    model_of(&md, &st, rock_a());
    drl_explain_result r = explain(&m, &md);
    assert_int_equal(r.nfx, 4);
    for (int j = 0; j < 3; j++) {
        int i = -1;
        const drl_fx *b = found(&r, DRL_FX_ROCK_BAND, C_ROP, t.b[j].top, &i);
        assert_non_null(b);
        assert_true(fabs(b->p[0] - t.b[j].top) <= 3);
        assert_true(fabs(b->p[1] - t.b[j].bottom) <= 3);
        double wd = r.hi[i][2] - r.lo[i][2];
        assert_true(r.lo[i][2] - wd < t.b[j].factor && t.b[j].factor < r.hi[i][2] + wd);
    }
    int i = -1;
    const drl_fx *off = found(&r, DRL_FX_OFFSET, C_PROT, 0, &i);
    assert_non_null(off);
    assert_true(fabs(off->p[0] - 60) < 2);
    drl_meas_free(&m);
}

static void wear_and_a_gain_on_rop_are_told_apart(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA, .wear = 2e-4};
    make_log(&m, &t, 9);
    drl_model md;
    drl_strata st;
    model_of(&md, &st, rock_a());
    drl_explain_result r = explain(&m, &md);
    int i = -1;
    const drl_fx *w = found(&r, DRL_FX_WEAR, C_ROP, 0, &i);
    assert_non_null(w);
    assert_int_equal(r.nfx, 1);
    assert_true(fabs(w->p[0] - 2e-4) < 3 * (r.hi[i][0] - r.lo[i][0]));
    drl_meas_free(&m);
    t.wear = 0;
    t.rop_gain = 0.8;
    make_log(&m, &t, 9);
    model_of(&md, &st, rock_a());
    r = explain(&m, &md);
    const drl_fx *g = found(&r, DRL_FX_GAIN, C_ROP, 0, &i);
    assert_non_null(g);
    assert_int_equal(r.nfx, 1);
    assert_true(fabs(g->p[0] - 0.8) < 3 * (r.hi[i][0] - r.lo[i][0]));
    drl_meas_free(&m);
}

static void free_c0_is_fitted_first_and_then_nothing_is_left(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA, .prot_offset = 75};
    make_log(&m, &t, 13);
    drl_model md;
    drl_strata st;
    model_of(&md, &st, rock_a());
    md.nfree = 1;
    md.free_id[0] = DRL_FREE_C0;
    drl_explain_result r = explain(&m, &md);
    assert_int_equal(r.nfree, 1);
    assert_true(fabs(r.free_after[0] - 400) < 3);
    assert_true(fabs(md.drill.cfg.c0 - 400) < 3);
    assert_int_equal(r.nfx, 0);
    /* a free actuator gain has no meaning by depth */
    md.free_id[0] = DRL_FREE_FEED_GAIN;
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_depthlog dl = inputs(&m, &md);
    drl_err e;
    assert_int_equal(drl_depth_explain(&md, &dl, &o, &r, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "feed_gain"));
    drl_depth_free(&dl);
    drl_meas_free(&m);
}

static void a_log_with_few_usable_samples_is_refused(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA};
    make_log(&m, &t, 1);
    /* the rig off bottom: rpm 0 on all but 150 samples */
    float *n = (float *)drl_meas_series(&m, C_RPM);
    for (size_t k = 150; k < N; k++) n[k] = 0;
    drl_model md;
    drl_strata st;
    model_of(&md, &st, rock_a());
    drl_depthlog dl = inputs(&m, &md);
    assert_int_equal(dl.usable, 150);
    drl_explain_opts o;
    drl_explain_default(&o);
    drl_explain_result r;
    drl_err e;
    assert_int_equal(drl_depth_explain(&md, &dl, &o, &r, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "150 usable"));
    /* compare judges the usable samples alone */
    drl_depth_cmp c;
    assert_int_equal(drl_depth_compare(&md, &dl, &c, &e), DRL_OK);
    assert_int_equal(chan(&c, C_ROP)->n, 150);
    drl_depth_free(&dl);
    drl_meas_free(&m);
}

/* a slow logger resampled onto a finer grid holds each reading for
 * several rows: the second differences are mostly zero, and a noise floor
 * read from them alone would take every wiggle for a formation */
static void held_readings_keep_the_noise_floor_and_nothing_is_found(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA};
    make_log(&m, &t, 21);
    for (int c = 0; c < m.nch; c++)
        for (size_t k = 0; k < N; k++) m.v[c][k] = m.v[c][k - k % 5];
    drl_model md;
    drl_strata st;
    drl_err e;
    model_of(&md, &st, rock_a());
    drl_depthlog dl = inputs(&m, &md);
    drl_depth_cmp c;
    assert_int_equal(drl_depth_compare(&md, &dl, &c, &e), DRL_OK);
    assert_true(chan(&c, C_ROP)->noise > 0.5 * SIGMA);
    drl_depth_free(&dl);
    drl_explain_result r = explain(&m, &md);
    assert_int_equal(r.nfx, 0);
    drl_meas_free(&m);
}

/* R/N, when logged, is compared in log space beside R */
static void a_logged_rn_is_compared_in_log_space(void **s)
{
    (void)s;
    drl_meas m;
    truth t = {.sigma = SIGMA};
    make_log(&m, &t, 23);
    const float *r = drl_meas_series(&m, C_ROP), *n = drl_meas_series(&m, C_RPM);
    float *rn = series(&m, C_RN);
    for (size_t k = 0; k < N; k++) rn[k] = (float)(r[k] / (5.0 * n[k]));
    drl_model md;
    drl_strata st;
    drl_err e;
    model_of(&md, &st, rock_a());
    drl_depthlog dl = inputs(&m, &md);
    drl_depth_cmp c;
    assert_int_equal(drl_depth_compare(&md, &dl, &c, &e), DRL_OK);
    assert_int_equal(c.nch, 3);
    assert_true(c.ln[1] && c.channel[1] == C_RN);
    assert_true(fabs(chan(&c, C_RN)->rmse - SIGMA) < 0.1 * SIGMA);
    drl_depth_free(&dl);
    drl_meas_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(compare_gives_sigma_for_the_right_rock_and_more_for_another),
        cmocka_unit_test(wob_and_torque_meet_the_model_through_the_drills_constants),
        cmocka_unit_test(eval_multiplies_every_band_and_reads_wear_from_the_first_depth),
        cmocka_unit_test(nothing_is_found_on_a_clean_log),
        cmocka_unit_test(a_band_is_found_where_it_is_with_its_factor_in_its_interval),
        cmocka_unit_test(several_bands_and_a_prot_offset_are_all_found),
        cmocka_unit_test(wear_and_a_gain_on_rop_are_told_apart),
        cmocka_unit_test(free_c0_is_fitted_first_and_then_nothing_is_left),
        cmocka_unit_test(a_log_with_few_usable_samples_is_refused),
        cmocka_unit_test(held_readings_keep_the_noise_floor_and_nothing_is_found),
        cmocka_unit_test(a_logged_rn_is_compared_in_log_space),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
