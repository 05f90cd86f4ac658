/* test_fx.c - the effect engine: each effect stepped alone against its
 * closed form, and the per-step engine against drl_replay on the same
 * commands */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "thesis/drl_thesis.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN, C_MODE, C_MSE };

#define DT 0.0025

static void assert_near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol))
        fail_msg("got %.17g want %.17g (tol %g)", got, want, tol);
}

/* the engine is large (its delay lines): one, static */
static drl_fxstate fxs;

static drl_rock anvil(void)
{
    drl_rock r;
    memset(&r, 0, sizeof r);
    const double a[11] = {0,      0.029, 0.614,  1.028, 2.3376, 1.1594,
                          11.756, 0.707, 0.0058, 0.614, 0.028};
    memcpy(r.a, a, sizeof a);
    return r;
}

static void one_layer(drl_strata *st)
{
    drl_strata_clear(st);
    drl_rock r = anvil();
    assert_int_equal(drl_strata_add(st, 0, &r, NULL), DRL_OK);
}

/* actuators that pass their command straight through: y = u */
static void instant_drill(drl_drill *d)
{
    drl_tf tf;
    const double one = 1;
    assert_int_equal(drl_tf_init(&tf, &one, 1, &one, 1, 0, DT, NULL), DRL_OK);
    assert_int_equal(drl_act_init_single(&d->feed, &tf, NULL), DRL_OK);
    assert_int_equal(drl_act_init_single(&d->rot, &tf, NULL), DRL_OK);
    assert_int_equal(drl_act_set_rate(&d->feed, DT, NULL), DRL_OK);
    assert_int_equal(drl_act_set_rate(&d->rot, DT, NULL), DRL_OK);
    drl_plantcfg_default(&d->cfg);
}

/* the thesis-like drill the replay is usually run with: lags and delays */
static void lagged_drill(drl_drill *d)
{
    drl_tf f, r;
    assert_int_equal(drl_tf_lag1(&f, 1, 0.8, 0.1, DT, NULL), DRL_OK);
    assert_int_equal(drl_tf_lag1(&r, 1, 1.0, 0.05, DT, NULL), DRL_OK);
    assert_int_equal(drl_act_init_single(&d->feed, &f, NULL), DRL_OK);
    assert_int_equal(drl_act_init_single(&d->rot, &r, NULL), DRL_OK);
    assert_int_equal(drl_act_set_rate(&d->feed, DT, NULL), DRL_OK);
    assert_int_equal(drl_act_set_rate(&d->rot, DT, NULL), DRL_OK);
    drl_plantcfg_default(&d->cfg);
}

static drl_plantsig sig_at(double depth)
{
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    s.depth = depth;
    return s;
}

static void init1(drl_fx x)
{
    drl_err e;
    if (drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e)) fail_msg("%s", e.msg);
}

/* ------------------------------------------------------ sensors */

static void gain_and_offset_scale_and_shift_one_channel(void **state)
{
    (void)state;
    drl_fx two[2] = {{DRL_FX_GAIN, C_RPM, {0.85}}, {DRL_FX_OFFSET, C_PROT, {-40}}};
    assert_int_equal(drl_fxstate_init(&fxs, two, 2, 0, 0, DT, NULL), DRL_OK);
    drl_plantsig s = sig_at(3);
    s.feed = 1800;
    s.rpm = 97.5;
    s.prot = 910;
    s.rn = 0.21;
    s.rop = 60;
    double row[DRL_NCOLS];
    row[C_T] = 12.5;
    row[C_MODE] = 1;
    drl_fx_sense(&fxs, &s, row);
    assert_true(row[C_RPM] == 0.85 * 97.5);
    assert_true(row[C_PROT] == 910 - 40);
    assert_true(row[C_FEED] == 1800 && row[C_RN] == 0.21 && row[C_ROP] == 60);
    assert_true(row[C_DEPTH] == 3);
    assert_true(row[C_T] == 12.5 && row[C_MODE] == 1); /* not touched */
}

/* x_k = k^2 / 7: distinct, not linear, exact in float for small k */
static double probe(int k) { return (double)(k * k) / 7.0; }

static void delay_by_whole_steps_reads_that_many_steps_back(void **state)
{
    (void)state;
    const int d = 37;
    init1((drl_fx){DRL_FX_DELAY, C_ROP, {d * DT}});
    drl_plantsig s = sig_at(0);
    double row[DRL_NCOLS];
    for (int k = 0; k < 400; k++) {
        s.rop = probe(k);
        s.prot = probe(k);
        drl_fx_sense(&fxs, &s, row);
        /* before the line fills, the first reading */
        double want = (float)probe(k >= d ? k - d : 0);
        assert_true(row[C_ROP] == want);
        assert_true(row[C_PROT] == probe(k)); /* no delay on it */
    }
}

static void delay_between_steps_interpolates(void **state)
{
    (void)state;
    const double steps = 12.25;
    init1((drl_fx){DRL_FX_DELAY, C_FEED, {steps * DT}});
    drl_plantsig s = sig_at(0);
    double row[DRL_NCOLS];
    for (int k = 0; k < 100; k++) {
        s.feed = probe(k);
        drl_fx_sense(&fxs, &s, row);
        if (k < 14) continue;
        double a = (float)probe(k - 12), b = (float)probe(k - 13);
        assert_near(row[C_FEED], 0.75 * a + 0.25 * b, 1e-12 * fabs(a));
    }
}

static void delay_longer_than_a_line_is_refused_at_init(void **state)
{
    (void)state;
    drl_err e;
    drl_fx x = {DRL_FX_DELAY, C_RN, {(DRL_FX_DELAY_STEPS + 1) * DT}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "delay on rn"));
    assert_non_null(strstr(e.msg, "4000 plant steps"));
    /* the longest it holds is taken, and reads that far back */
    x.p[0] = DRL_FX_DELAY_STEPS * DT;
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e), DRL_OK);
    drl_plantsig s = sig_at(0);
    double row[DRL_NCOLS];
    for (int k = 0; k <= DRL_FX_DELAY_STEPS + 10; k++) {
        s.rn = k;
        drl_fx_sense(&fxs, &s, row);
    }
    assert_true(row[C_RN] == 10);
    /* the replay, which shifts a whole series, is not bound by a line */
    drl_fxcore c;
    x.p[0] = 60;
    assert_int_equal(drl_fxcore_init(&c, &x, 1, 0, 0, DT, &e), DRL_OK);
}

static void bad_effects_are_refused(void **state)
{
    (void)state;
    drl_err e;
    drl_fx x = {DRL_FX_SLEW, C_PROT, {1, 1}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e), DRL_EINVAL);
    assert_string_equal(e.msg, "slew_limit does not act on prot");
    x = (drl_fx){DRL_FX_DEADBAND, C_FEED_CMD, {-1}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e), DRL_EINVAL);
    x = (drl_fx){DRL_FX_GAIN, C_RPM, {NAN}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "not finite"));
    x = (drl_fx){DRL_FX_GAIN, C_RPM, {1}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, 0, &e), DRL_EINVAL);
}

/* ------------------------------------------------------ actuators */

/* n plant steps of the instant drill at these commands; the last w, n */
static void run_cmds(drl_drill *d, const drl_strata *st, double fc, double rc,
                     int steps, drl_plantsig *s)
{
    for (int k = 0; k < steps; k++)
        drl_plant_advance_fx(d, st, &fxs, fc, rc, DT, s);
}

static void slew_limit_ramps_at_its_rise_and_fall_rates(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    init1((drl_fx){DRL_FX_SLEW, C_FEED, {400, 250}});
    drl_fxstate_reset(&fxs, 1000, 80, 0);
    drl_act_reset(&d.feed, 1000);
    drl_act_reset(&d.rot, 80);
    drl_plantsig s = sig_at(0);
    run_cmds(&d, &st, 1000, 80, 1, &s); /* the first output primes it */
    assert_true(s.feed == 1000);
    /* up by 400 psi/s: 1 psi a step, until 2000 is reached after 2.5 s */
    for (int k = 1; k <= 1100; k++) {
        run_cmds(&d, &st, 2000, 80, 1, &s);
        assert_near(s.feed, k <= 1000 ? 1000 + 400 * DT * k : 2000, 1e-9);
        assert_true(s.feed_cmd == 2000); /* the command as given */
    }
    for (int k = 1; k <= 100; k++) {
        run_cmds(&d, &st, 1500, 80, 1, &s);
        assert_near(s.feed, 2000 - 250 * DT * k, 1e-9);
    }
    assert_true(s.rpm == 80); /* the rotary has none */
}

static void deadband_is_backlash_on_the_command(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    init1((drl_fx){DRL_FX_DEADBAND, C_RPM_CMD, {20}});
    drl_fxstate_reset(&fxs, 1500, 60, 0);
    drl_act_reset(&d.feed, 1500);
    drl_act_reset(&d.rot, 60);
    drl_plantsig s = sig_at(0);
    /* rising: nothing moves until the play of 10 is taken up, then
     * the output follows 10 below the command */
    static const double up[] = {60, 65, 70, 75, 90, 100};
    static const double out_up[] = {60, 60, 60, 65, 80, 90};
    for (int i = 0; i < 6; i++) {
        run_cmds(&d, &st, 1500, up[i], 1, &s);
        assert_true(s.rpm == out_up[i]);
    }
    /* reversing: held through the whole width 20, then 10 above */
    static const double dn[] = {95, 85, 80, 70};
    static const double out_dn[] = {90, 90, 90, 80};
    for (int i = 0; i < 4; i++) {
        run_cmds(&d, &st, 1500, dn[i], 1, &s);
        assert_true(s.rpm == out_dn[i]);
    }
    assert_true(s.feed == 1500);
}

static void asymmetric_lag_has_its_rise_and_fall_time_constants(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    const double tu = 0.5, td = 2.0;
    init1((drl_fx){DRL_FX_ASYM_LAG, C_RPM, {tu, td}});
    drl_fxstate_reset(&fxs, 1500, 50, 0);
    drl_act_reset(&d.feed, 1500);
    drl_act_reset(&d.rot, 50);
    drl_plantsig s = sig_at(0);
    run_cmds(&d, &st, 1500, 50, 1, &s);
    assert_true(s.rpm == 50);
    /* a step up of 50: 50 + 50 (1 - e^(-t / tu)) */
    for (int k = 1; k <= 800; k++) {
        run_cmds(&d, &st, 1500, 100, 1, &s);
        assert_near(s.rpm, 50 + 50 * (1 - exp(-k * DT / tu)), 1e-9);
    }
    double top = s.rpm;
    for (int k = 1; k <= 800; k++) {
        run_cmds(&d, &st, 1500, 50, 1, &s);
        assert_near(s.rpm, 50 + (top - 50) * exp(-k * DT / td), 1e-9);
    }
}

static void actuator_gains_scale_the_outputs(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    assert_int_equal(drl_fxstate_init(&fxs, NULL, 0, 0.9, 1.1, DT, NULL), DRL_OK);
    drl_fxstate_reset(&fxs, 0, 0, 0);
    drl_plantsig s = sig_at(0);
    run_cmds(&d, &st, 2000, 100, 3, &s);
    assert_near(s.feed, 1800, 1e-9);
    assert_near(s.rpm, 110, 1e-9);
}

/* ------------------------------------------------------ the plant */

static void droop_solves_the_bit_loading_as_the_plant_does(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    const double k = 0.02;
    init1((drl_fx){DRL_FX_DROOP, C_RPM, {k}});
    drl_fxstate_reset(&fxs, 0, 0, 0);
    drl_plantsig s = sig_at(0);
    run_cmds(&d, &st, 2500, 100, 2, &s);
    double pdist = 11.756 * pow(2500, 0.707);
    double n = (100 - k * (pdist + 325)) / (1 + k * 1.8443);
    assert_near(s.rpm, n, 1e-9);
    assert_near(s.prot, pdist + 325 + 1.8443 * n, 1e-9);
    assert_true(d.cfg.droop == 0); /* the drill's own is left alone */
}

/* the penetration at depth z of a fresh engine with x, of the instant
 * drill at 2000 psi and 90 rpm, against the declared rock's */
static double factor_at(drl_fx x, double d0, double z)
{
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    init1(x);
    drl_fxstate_reset(&fxs, 0, 0, d0);
    drl_plantsig s = sig_at(z);
    drl_plant_advance_fx(&d, &st, &fxs, 2000, 90, DT, &s);
    double rop = s.rop, rn = s.rn;
    drl_plantsig p;
    memset(&p, 0, sizeof p);
    drl_plant_eval(&d.cfg, &st.rock[0], 2000, 90, &p);
    assert_near(rn / p.rn, rop / p.rop, 1e-12);
    assert_near(s.depth, z + rop * DT / 3600, 1e-12);
    return rop / p.rop;
}

static void wear_decays_with_the_footage_drilled(void **state)
{
    (void)state;
    drl_fx x = {DRL_FX_WEAR, C_ROP, {0.05}};
    assert_near(factor_at(x, 2, 2), 1, 1e-12);
    assert_near(factor_at(x, 2, 12), exp(-0.05 * 10), 1e-12);
    assert_near(factor_at(x, 2, 42), exp(-0.05 * 40), 1e-12);
}

static void rock_band_acts_from_its_top_to_its_bottom(void **state)
{
    (void)state;
    drl_fx x = {DRL_FX_ROCK_BAND, C_ROP, {5, 8, 1.5}};
    assert_near(factor_at(x, 0, 4.999), 1, 1e-12);
    assert_near(factor_at(x, 0, 5), 1.5, 1e-12);
    assert_near(factor_at(x, 0, 7.999), 1.5, 1e-12);
    assert_near(factor_at(x, 0, 8), 1, 1e-12);
}

/* ------------------------------------------------------ against replay */

/* commands stepping every 0.8 and 1.3 s: feed and rpm */
static double feed_at(double t) { static const double v[] = {1200, 2200, 1500, 2600, 1000}; return v[(int)(t / 0.8) % 5]; }
static double rpm_at(double t) { static const double v[] = {60, 95, 75, 110}; return v[(int)(t / 1.3) % 4]; }

/* the engine stepped on the commands of a log of n samples dx apart, its
 * readings at each sample's last plant step; compared with the replay */
static void engine_vs_replay(const drl_fx *fx, int nfx, int sub, size_t n,
                             float *rep[DRL_NCOLS], float *eng[DRL_NCOLS])
{
    drl_strata *st = malloc(sizeof *st);
    drl_model *md = calloc(1, sizeof *md);
    assert_non_null(st);
    assert_non_null(md);
    drl_thesis_bench(st);
    lagged_drill(&md->drill);
    md->strata = st;
    md->mode = DRL_REPLAY_COMMANDS;
    md->d0 = 0.1;
    md->feed_gain = 0.95;
    md->nfx = nfx;
    memcpy(md->fx, fx, (size_t)nfx * sizeof *fx);
    drl_meas m;
    memset(&m, 0, sizeof m);
    m.n = n;
    m.dx = sub * DT;
    m.signal[0] = C_FEED_CMD;
    m.signal[1] = C_RPM_CMD;
    m.nch = 2;
    for (int c = 0; c < 2; c++) assert_non_null(m.v[c] = malloc(n * sizeof(float)));
    for (size_t k = 0; k < n; k++) {
        m.v[0][k] = (float)feed_at((double)k * m.dx);
        m.v[1][k] = (float)rpm_at((double)k * m.dx);
    }
    drl_drill d = md->drill; /* before the replay steps it */
    drl_err e;
    if (drl_replay(md, &m, rep, &e)) fail_msg("%s", e.msg);
    if (drl_fxstate_init(&fxs, fx, nfx, 0.95, 0, DT, &e)) fail_msg("%s", e.msg);
    double u0f = m.v[0][0], u0r = m.v[1][0];
    drl_act_reset(&d.feed, u0f);
    drl_act_reset(&d.rot, u0r);
    drl_fxstate_reset(&fxs, u0f, u0r, 0.1);
    drl_plantsig s = sig_at(0.1);
    s.layer = drl_strata_find(st, 0.1, 0);
    double row[DRL_NCOLS];
    for (size_t k = 0; k < n; k++)
        for (int j = 0; j < sub; j++) {
            drl_plant_advance_fx(&d, st, &fxs, m.v[0][k], m.v[1][k], DT, &s);
            drl_fx_sense(&fxs, &s, row);
            if (j == sub - 1)
                for (int c = 0; c < DRL_NCOLS; c++)
                    if (eng[c]) eng[c][k] = (float)row[c];
        }
    for (int c = 0; c < 2; c++) free(m.v[c]);
    free(md);
    free(st);
}

static const int cmp_cols[] = {C_FEED, C_RPM, C_ROP, C_PROT, C_RN};

static void alloc_cols(float *a[DRL_NCOLS], size_t n)
{
    memset(a, 0, DRL_NCOLS * sizeof *a);
    for (int i = 0; i < 5; i++) assert_non_null(a[cmp_cols[i]] = malloc(n * sizeof(float)));
}

static void free_cols(float *a[DRL_NCOLS])
{
    for (int c = 0; c < DRL_NCOLS; c++) free(a[c]);
}

/* every effect at once, at the plant's step: the engine is the replay */
static void engine_equals_replay_at_the_plant_step(void **state)
{
    (void)state;
    const drl_fx fx[8] = {
        {DRL_FX_SLEW, C_FEED, {900, 600}},
        {DRL_FX_DEADBAND, C_FEED_CMD, {40}},
        {DRL_FX_ASYM_LAG, C_RPM, {0.3, 0.9}},
        {DRL_FX_GAIN, C_RPM, {0.85}},
        {DRL_FX_OFFSET, C_PROT, {-25}},
        {DRL_FX_DELAY, C_PROT, {0.0413}},   /* 16.52 steps */
        {DRL_FX_DELAY, C_FEED, {0.1}},      /* whole */
        {DRL_FX_WEAR, C_ROP, {0.2}},
    };
    const size_t n = 6000;
    float *rep[DRL_NCOLS], *eng[DRL_NCOLS];
    alloc_cols(rep, n);
    alloc_cols(eng, n);
    engine_vs_replay(fx, 8, 1, n, rep, eng);
    for (int i = 0; i < 5; i++) {
        int c = cmp_cols[i];
        for (size_t k = 0; k < n; k++)
            if (rep[c][k] != eng[c][k])
                fail_msg("%s at sample %zu: replay %.9g, engine %.9g",
                         drl_col_names[c], k, rep[c][k], eng[c][k]);
    }
    /* and the effects did something: a slewed, delayed feed lags its
     * command, the rpm reads 0.85 of a value near its command */
    assert_true(eng[C_FEED][2000] != eng[C_FEED][2001] || eng[C_FEED][3000] != eng[C_FEED][3001]);
    free_cols(rep);
    free_cols(eng);
}

/* a log step of 4 plant steps: the plant the same; a whole delay in log
 * steps the same; a fractional one within what interpolating at the log
 * step rather than the plant's means: the change over one log step */
static void engine_agrees_with_replay_at_a_coarser_log_step(void **state)
{
    (void)state;
    const drl_fx fx[4] = {
        {DRL_FX_SLEW, C_FEED, {900, 600}},
        {DRL_FX_ROCK_BAND, C_ROP, {0.1005, 0.101, 1.4}},
        {DRL_FX_DELAY, C_RPM, {0.03}},     /* 3 log steps, 12 plant steps */
        {DRL_FX_DELAY, C_PROT, {0.0437}},  /* 4.37 log steps, 17.48 plant */
    };
    const size_t n = 2000;
    float *rep[DRL_NCOLS], *eng[DRL_NCOLS];
    alloc_cols(rep, n);
    alloc_cols(eng, n);
    engine_vs_replay(fx, 4, 4, n, rep, eng);
    for (size_t k = 0; k < n; k++) {
        assert_true(rep[C_FEED][k] == eng[C_FEED][k]);
        assert_true(rep[C_ROP][k] == eng[C_ROP][k]);
        assert_true(rep[C_RN][k] == eng[C_RN][k]);
        assert_near(eng[C_RPM][k], rep[C_RPM][k], 1e-5 * fabs(rep[C_RPM][k]));
    }
    double worst = 0, used = 0;
    for (size_t k = 8; k + 2 < n; k++) {
        /* rep is the delayed series: the log step that brackets what k
         * reads is near k in it */
        double step = 0;
        for (size_t i = k - 1; i <= k + 2; i++) {
            double dd = fabs((double)rep[C_PROT][i] - rep[C_PROT][i - 1]);
            if (dd > step) step = dd;
        }
        double err = fabs((double)eng[C_PROT][k] - rep[C_PROT][k]);
        if (err > step + 1e-4 * fabs(rep[C_PROT][k]))
            fail_msg("prot at %zu: replay %.9g, engine %.9g, one log step's "
                     "change %.6g", k, rep[C_PROT][k], eng[C_PROT][k], step);
        if (err > worst) worst = err;
        if (step > used) used = step;
    }
    print_message("prot delayed 4.37 log steps: engine - replay at most %.4g psi; one log step moves it up to %.4g\n", worst, used);
    assert_true(worst > 0 && worst < used); /* they differ, and by little */
    free_cols(rep);
    free_cols(eng);
}


/* ------------------------------------------- command delay, refits */

/* the drive acts late: an instant actuator's output is its command tau
 * back, interpolated between plant steps; the sensors read it undelayed */
static void command_delay_makes_the_drive_act_late(void **state)
{
    (void)state;
    drl_drill d;
    drl_strata st;
    instant_drill(&d);
    one_layer(&st);
    init1((drl_fx){DRL_FX_CMD_DELAY, C_FEED_CMD, {30.4 * DT}});
    drl_fxstate_reset(&fxs, 1000, 80, 0);
    drl_act_reset(&d.feed, 1000);
    drl_act_reset(&d.rot, 80);
    drl_plantsig s = sig_at(0);
    for (int k = 0; k < 200; k++) {
        run_cmds(&d, &st, 1000 + probe(k), 80 + k, 1, &s);
        /* before the line fills, the first command */
        double a = k >= 30 ? probe(k - 30) : 0, b = k >= 31 ? probe(k - 31) : 0;
        double want = 1000 + (float)(0.6 * (1000 + a) + 0.4 * (1000 + b)) - 1000;
        assert_near(s.feed, want, 1e-3);
        assert_true(s.feed_cmd == 1000 + probe(k)); /* logged as given */
        assert_true(s.rpm == 80 + k);               /* the rotary has none */
    }
}

/* a command delay with the backlash after it, at the plant's step and at
 * a log step of 4 plant steps: the engine is the replay */
static void engine_equals_replay_with_command_delays(void **state)
{
    (void)state;
    const drl_fx fx[4] = {
        {DRL_FX_CMD_DELAY, C_FEED_CMD, {0.3}},      /* 120 steps, whole */
        {DRL_FX_CMD_DELAY, C_RPM_CMD, {0.04137}},   /* 16.548 steps */
        {DRL_FX_DEADBAND, C_FEED_CMD, {40}},
        {DRL_FX_GAIN, C_RPM, {0.9}},
    };
    for (int sub = 1; sub <= 4; sub += 3) {
        const size_t n = sub == 1 ? 6000 : 2000;
        float *rep[DRL_NCOLS], *eng[DRL_NCOLS];
        alloc_cols(rep, n);
        alloc_cols(eng, n);
        engine_vs_replay(fx, 4, sub, n, rep, eng);
        for (int i = 0; i < 5; i++) {
            int c = cmp_cols[i];
            for (size_t k = 0; k < n; k++)
                if (!(fabs((double)rep[c][k] - eng[c][k]) <=
                      1e-5 * (fabs((double)rep[c][k]) + 1)))
                    fail_msg("%s at sample %zu (log step %d plant steps): "
                             "replay %.9g, engine %.9g", drl_col_names[c], k,
                             sub, rep[c][k], eng[c][k]);
        }
        /* and the delay did something: the feed has not moved 0.29 s after
         * the command's first step (at 0.8 s) and the actuator's own 0.1 s,
         * and has 0.35 s after */
        size_t k29 = (size_t)lround(1.19 / (sub * DT)), k31 = (size_t)lround(1.25 / (sub * DT));
        assert_true(fabs(eng[C_FEED][k29] - eng[C_FEED][0]) < 1e-3 * eng[C_FEED][0]);
        assert_true(fabs(eng[C_FEED][k31] - eng[C_FEED][0]) > 1e-3 * eng[C_FEED][0]);
        free_cols(rep);
        free_cols(eng);
    }
}

/* a log of commands alone, n samples at the plant's step */
static void cmd_log(drl_meas *m, size_t n, int with_outputs)
{
    memset(m, 0, sizeof *m);
    m->n = n;
    m->dx = DT;
    m->nch = with_outputs ? 4 : 2;
    m->signal[0] = C_FEED_CMD;
    m->signal[1] = C_RPM_CMD;
    m->signal[2] = C_FEED;
    m->signal[3] = C_RPM;
    for (int c = 0; c < m->nch; c++) assert_non_null(m->v[c] = malloc(n * sizeof(float)));
    for (size_t k = 0; k < n; k++) {
        m->v[0][k] = (float)feed_at((double)k * DT);
        m->v[1][k] = (float)rpm_at((double)k * DT);
    }
}

static void meas_free_cols(drl_meas *m)
{
    for (int c = 0; c < m->nch; c++) free(m->v[c]);
}

static drl_model *lagged_model(drl_strata *st)
{
    drl_model *md = calloc(1, sizeof *md);
    assert_non_null(md);
    drl_thesis_bench(st);
    lagged_drill(&md->drill);
    md->strata = st;
    md->mode = DRL_REPLAY_COMMANDS;
    md->d0 = 0.1;
    return md;
}

/* feed_tau 1.25 on a lag of 0.8 s is the lag of 1.0 s, its delay kept;
 * the drill's own models stay as declared; rock_factor scales R and R/N
 * alone */
static void time_scale_and_rock_factor_are_the_model_refitted(void **state)
{
    (void)state;
    drl_strata *st = malloc(sizeof *st);
    assert_non_null(st);
    drl_model *a = lagged_model(st), *b = lagged_model(st);
    const size_t n = 4000;
    drl_meas m;
    cmd_log(&m, n, 0);
    a->feed_tau = 1.25;
    a->rock_factor = 0.8;
    drl_tf f;
    assert_int_equal(drl_tf_lag1(&f, 1, 1.0, 0.1, DT, NULL), DRL_OK);
    assert_int_equal(drl_act_init_single(&b->drill.feed, &f, NULL), DRL_OK);
    assert_near(drl_model_tau(a, 0, 0), 1.0, 1e-9);
    assert_near(drl_model_tau(b, 0, 0), 1.0, 1e-9);
    assert_near(drl_model_tau(a, 1, 1), 1.0, 1e-9); /* the rotary's lag */
    drl_tf declared = a->drill.feed.up;
    float *ra[DRL_NCOLS], *rb[DRL_NCOLS];
    alloc_cols(ra, n);
    alloc_cols(rb, n);
    drl_err e;
    if (drl_replay(a, &m, ra, &e) || drl_replay(b, &m, rb, &e)) fail_msg("%s", e.msg);
    for (size_t k = 0; k < n; k++) {
        assert_near(ra[C_FEED][k], rb[C_FEED][k], 1e-3);
        assert_near(ra[C_PROT][k], rb[C_PROT][k], 1e-3);
        assert_near(ra[C_ROP][k], 0.8 * rb[C_ROP][k], 1e-4 * rb[C_ROP][k]);
        assert_near(ra[C_RN][k], 0.8 * rb[C_RN][k], 1e-4 * rb[C_RN][k]);
    }
    assert_memory_equal(&declared, &a->drill.feed.up, sizeof declared);
    assert_near(drl_model_get(a, DRL_FREE_FEED_TAU), 1.25, 0);
    assert_near(drl_model_get(b, DRL_FREE_ROCK), 1, 0);
    assert_int_equal(drl_free_find("rock_factor"), DRL_FREE_ROCK);
    assert_false(drl_free_is_refit(DRL_FREE_DROOP));
    assert_true(drl_free_is_refit(DRL_FREE_ROT_TAU));
    free_cols(ra);
    free_cols(rb);
    meas_free_cols(&m);
    free(a);
    free(b);
    free(st);
}

/* a log that starts from rest under a command, and one that starts part
 * way up a rise: started at the steady state of the first command the
 * replay is far off at first; at rest at the logged output it is right
 * from rest but a delay behind on the rise; with the input before the log
 * estimated (the default) it follows both from their first sample */
static void a_replay_starts_where_the_log_is(void **state)
{
    (void)state;
    drl_strata *st = malloc(sizeof *st);
    assert_non_null(st);
    drl_model *md = lagged_model(st);
    const size_t n = 2000;
    drl_meas m;
    cmd_log(&m, n, 1);
    float *out[DRL_NCOLS];
    alloc_cols(out, n);
    drl_err e;
    static const char *const names[3] = {"auto", "steady", "logged"};
    for (int c = 0; c < 2; c++) {
        /* the truth: the drives at rest at 0, or at rest at 600 psi and
         * 40 rpm and given the first commands 0.3 s before the log */
        drl_drill d = md->drill;
        drl_act_reset(&d.feed, c ? 600 : 0);
        drl_act_reset(&d.rot, c ? 40 : 0);
        assert_int_equal(drl_act_set_rate(&d.feed, DT, NULL), DRL_OK);
        assert_int_equal(drl_act_set_rate(&d.rot, DT, NULL), DRL_OK);
        for (int k = 0; c && k < 120; k++) {
            drl_act_step(&d.feed, m.v[0][0]);
            drl_act_step(&d.rot, m.v[1][0]);
        }
        for (size_t k = 0; k < n; k++) {
            m.v[2][k] = (float)drl_act_step(&d.feed, m.v[0][k]);
            m.v[3][k] = (float)drl_act_step(&d.rot, m.v[1][k]);
        }
        double worst[3] = {0, 0, 0};
        for (int mode = 0; mode < 3; mode++) {
            md->initial = mode == 0 ? DRL_INIT_AUTO : mode == 1 ? DRL_INIT_STEADY
                                                               : DRL_INIT_LOGGED;
            if (drl_replay(md, &m, out, &e)) fail_msg("%s", e.msg);
            for (size_t k = 0; k < n; k++) {
                double ef = fabs((double)out[C_FEED][k] - m.v[2][k]);
                if (ef > worst[mode]) worst[mode] = ef;
            }
        }
        print_message("%s: worst feed error %s %.4g psi, %s %.4g, %s %.4g\n",
                      c ? "part way up a rise" : "from rest", names[0], worst[0],
                      names[1], worst[1], names[2], worst[2]);
        assert_true(worst[1] > 300);               /* steady: far off */
        assert_true(worst[0] < 0.02 * 1200);       /* estimated: right */
        if (c) assert_true(worst[2] > 3 * worst[0] + 20); /* at rest: late */
        else assert_true(worst[2] < 0.02 * 1200);
    }
    free_cols(out);
    meas_free_cols(&m);
    free(md);
    free(st);
}

/* a log that starts after a rise: the backlash has taken up its play
 * below the command; from the logged output the replay takes it up
 * there, where the steady start centres it and stays half a width off */
static void the_backlash_starts_taken_up_toward_the_logged_output(void **state)
{
    (void)state;
    drl_strata *st = malloc(sizeof *st);
    assert_non_null(st);
    drl_model *md = lagged_model(st);
    instant_drill(&md->drill);
    md->nfx = 1;
    md->fx[0] = (drl_fx){DRL_FX_DEADBAND, C_FEED_CMD, {60}};
    const size_t n = 800;
    drl_meas m;
    cmd_log(&m, n, 1);
    for (size_t k = 0; k < n; k++) {
        m.v[0][k] = 1500; /* held: the play is never taken up again */
        m.v[2][k] = 1470; /* risen to 1500: the output 30 below */
        m.v[3][k] = m.v[1][k];
    }
    float *out[DRL_NCOLS];
    alloc_cols(out, n);
    drl_err e;
    if (drl_replay(md, &m, out, &e)) fail_msg("%s", e.msg);
    for (size_t k = 0; k < n; k++) assert_near(out[C_FEED][k], 1470, 1e-3);
    md->initial = DRL_INIT_STEADY;
    if (drl_replay(md, &m, out, &e)) fail_msg("%s", e.msg);
    assert_near(out[C_FEED][n - 1], 1500, 1e-3);
    free_cols(out);
    meas_free_cols(&m);
    free(md);
    free(st);
}

/* ------------------------------------------------------ in the loop */

/* a thesis closed loop, recorded, with fx in it (NULL: none) */
static void run_sec(drl_scenario *sc, drl_section sec, drl_fxstate *fx,
                    drl_rec *rec)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, sec, &rc, &e), DRL_OK);
    if (drl_sim_effects(&sc->sim, fx, &e)) fail_msg("%s", e.msg);
    assert_int_equal(drl_rec_init(rec, drl_sim_rows_needed(&sc->sim), &e), DRL_OK);
    if (drl_sim_run(&sc->sim, rec, NULL, NULL, &e)) fail_msg("%s", e.msg);
}

static void sim_with_no_effects_is_the_sim_without(void **state)
{
    (void)state;
    drl_scenario *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    assert_non_null(a);
    assert_non_null(b);
    drl_rec ra, rb;
    run_sec(a, DRL_SEC74, NULL, &ra);
    assert_int_equal(drl_fxstate_init(&fxs, NULL, 0, 0, 0, DT, NULL), DRL_OK);
    run_sec(b, DRL_SEC74, &fxs, &rb);
    assert_true(ra.n > 1000 && ra.n == rb.n);
    assert_memory_equal(ra.rows, rb.rows, ra.n * sizeof *ra.rows);
    assert_true(a->sim.stopped_by == DRL_STOP_DEPTH);
    drl_rec_free(&ra);
    drl_rec_free(&rb);
    free(a);
    free(b);
}

/* the mean of col over the rows in mode between depths d0 and d1 */
static double mean_in(const drl_rec *r, int col, int mode, double d0, double d1)
{
    double sum = 0;
    size_t cnt = 0;
    for (size_t i = 0; i < r->n; i++) {
        const drl_row *w = &r->rows[i];
        if (w->depth < d0 || w->depth > d1 || (w->mode > 0.5) != mode) continue;
        sum += drl_row_get(w, col);
        cnt++;
    }
    assert_true(cnt > 50);
    return sum / (double)cnt;
}

/* Section 7.3's loops settle on their set-points (R/N in the soft layers
 * at 3.6 to 3.9 ft, Prot in the hard one at 4.6 to 4.95 ft).  A sensor
 * reading rn g times the truth and prot b above it: the loops hold what
 * they read at the set-points, so the truth settles at rn_set / g and
 * pr_set - b */
static void controller_reads_the_sensed_rn_and_prot(void **state)
{
    (void)state;
    drl_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    const double g = 1.1, b = 100;
    drl_fx x[2] = {{DRL_FX_GAIN, C_RN, {g}}, {DRL_FX_OFFSET, C_PROT, {b}}};
    assert_int_equal(drl_fxstate_init(&fxs, x, 2, 0, 0, DT, NULL), DRL_OK);
    for (int with = 0; with < 2; with++) {
        drl_rec r;
        run_sec(sc, DRL_SEC73, with ? &fxs : NULL, &r);
        double rn_set = sc->ctl.sup.p.rn_set, pr_set = sc->ctl.sup.p.pr_set;
        double rn = mean_in(&r, C_RN, 0, 3.6, 3.9);
        double prot = mean_in(&r, C_PROT, 1, 4.6, 4.95);
        print_message("sensor rn x%g, prot %+g psi: true rn %.4f in/rev (set %.4f), "
                      "prot %.1f psi (set %g)\n", with ? g : 1.0, with ? b : 0.0,
                      rn, rn_set, prot, pr_set);
        /* within 1.5 %: the integrator still settling; g moves it 9 % */
        assert_near(rn, with ? rn_set / g : rn_set, 0.015 * rn_set);
        assert_near(prot, with ? pr_set - b : pr_set, 0.002 * pr_set);
        drl_rec_free(&r);
    }
    free(sc);
}

/* the largest feed rise between logged rows, psi/s */
static double steepest_rise(const drl_rec *r)
{
    double m = 0;
    for (size_t i = 1; i < r->n; i++) {
        double d = (r->rows[i].feed - r->rows[i - 1].feed) /
                   (r->rows[i].t - r->rows[i - 1].t);
        if (d > m) m = d;
    }
    return m;
}

static void plant_runs_the_feed_slew_limit(void **state)
{
    (void)state;
    drl_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    drl_rec r;
    run_sec(sc, DRL_SEC74, NULL, &r);
    double free_rise = steepest_rise(&r);
    drl_rec_free(&r);
    const double up = 150;
    drl_fx x = {DRL_FX_SLEW, C_FEED, {up, 1000}};
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, DT, NULL), DRL_OK);
    run_sec(sc, DRL_SEC74, &fxs, &r);
    double rise = steepest_rise(&r);
    print_message("steepest feed rise: %.1f psi/s free, %.1f psi/s slew-limited "
                  "to %g\n", free_rise, rise, up);
    assert_true(free_rise > 2 * up);
    assert_true(rise <= up * (1 + 1e-9));
    assert_true(rise > 0.9 * up);
    drl_rec_free(&r);
    /* effects set up for another plant step are refused */
    assert_int_equal(drl_fxstate_init(&fxs, &x, 1, 0, 0, 2 * DT, NULL), DRL_OK);
    drl_err e;
    assert_int_equal(drl_sim_effects(&sc->sim, &fxs, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "plant step"));
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gain_and_offset_scale_and_shift_one_channel),
        cmocka_unit_test(delay_by_whole_steps_reads_that_many_steps_back),
        cmocka_unit_test(delay_between_steps_interpolates),
        cmocka_unit_test(delay_longer_than_a_line_is_refused_at_init),
        cmocka_unit_test(bad_effects_are_refused),
        cmocka_unit_test(slew_limit_ramps_at_its_rise_and_fall_rates),
        cmocka_unit_test(deadband_is_backlash_on_the_command),
        cmocka_unit_test(asymmetric_lag_has_its_rise_and_fall_time_constants),
        cmocka_unit_test(actuator_gains_scale_the_outputs),
        cmocka_unit_test(droop_solves_the_bit_loading_as_the_plant_does),
        cmocka_unit_test(wear_decays_with_the_footage_drilled),
        cmocka_unit_test(rock_band_acts_from_its_top_to_its_bottom),
        cmocka_unit_test(engine_equals_replay_at_the_plant_step),
        cmocka_unit_test(engine_agrees_with_replay_at_a_coarser_log_step),
        cmocka_unit_test(command_delay_makes_the_drive_act_late),
        cmocka_unit_test(engine_equals_replay_with_command_delays),
        cmocka_unit_test(time_scale_and_rock_factor_are_the_model_refitted),
        cmocka_unit_test(a_replay_starts_where_the_log_is),
        cmocka_unit_test(the_backlash_starts_taken_up_toward_the_logged_output),
        cmocka_unit_test(sim_with_no_effects_is_the_sim_without),
        cmocka_unit_test(controller_reads_the_sensed_rn_and_prot),
        cmocka_unit_test(plant_runs_the_feed_slew_limit),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
