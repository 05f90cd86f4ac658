/* test_fit.c - rock laws fitted by depth on logs made here, in memory,
 * from known layers (R = a1 W^a2 N^a3 with lognormal noise, Prot =
 * a6 W^a7 + c0 + c1 N): the tops found within the minimum thickness, the
 * coefficients inside their intervals about 95 % of the time, nothing
 * found in one layer, spikes and a layer where W and N stand still */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_fit.h"

#include "rng.h"
static double ar_rho; /* make_log's ln R noise: AR(1) with this lag-1 correlation */
static size_t hold_rows = 1; /* make_log's rows a reading is held for (a logger's repeats) */

typedef struct {
    double top, a1, a2, a3, a6, a7;
    double wspread, nspread; /* relative spread of W and N in the layer */
} truth;

/* a 1-ft log over depth 0..n-1 ft; spikes: share of samples whose ROP is
 * multiplied by 5 to 20 */
static void make_log(drl_depthlog *dl, size_t n, const truth *t, int nt,
                     double sd, double spikes, unsigned long long seed)
{
    rng_state = seed;
    drl_err e;
    assert_int_equal(drl_depth_alloc(dl, n, 1, 0, &e), DRL_OK);
    /* W and N wander slowly (an operator's set points) */
    double uw = 0, un = 0, ar = 0;
    int l = 0;
    for (size_t i = 0; i < n; i++) {
        double d = (double)i;
        while (l + 1 < nt && d >= t[l + 1].top) l++;
        uw = 0.9 * uw + 0.44 * nrand();
        un = 0.9 * un + 0.44 * nrand();
        double w = 2000 * exp(t[l].wspread * uw), N = 100 * exp(t[l].nspread * un);
        ar = ar_rho * ar + sqrt(1 - ar_rho * ar_rho) * nrand();
        double r = t[l].a1 * pow(w, t[l].a2) * pow(N, t[l].a3) * exp(sd * ar);
        if (spikes > 0 && urand() < spikes) r *= 5 + 15 * urand();
        dl->depth[i] = (float)d;
        dl->w[i] = (float)w;
        dl->rpm[i] = (float)N;
        dl->rop[i] = (float)r;
        dl->prot[i] = (float)(t[l].a6 * pow(w, t[l].a7) * exp(0.03 * nrand()) +
                              325 + 1.8443 * N);
        if (i % hold_rows) { /* the last reading, held */
            dl->w[i] = dl->w[i - 1];
            dl->rpm[i] = dl->rpm[i - 1];
            dl->rop[i] = dl->rop[i - 1];
            dl->prot[i] = dl->prot[i - 1];
        }
    }
    dl->usable = n;
}

/* five layers, their laws apart by a factor of 1.5 to 3 in ROP */
static const truth five[] = {
    {0, 0.02, 0.9, 0.8, 14, 0.66, 0.25, 0.2},
    {230, 0.09, 0.7, 0.9, 20, 0.60, 0.25, 0.2},
    {510, 0.008, 1.1, 0.9, 9, 0.72, 0.25, 0.2},
    {800, 0.03, 0.8, 0.7, 16, 0.64, 0.25, 0.2},
    {1150, 0.004, 1.2, 1.0, 11, 0.70, 0.25, 0.2},
};

static void test_tops_found(void **state)
{
    (void)state;
    for (unsigned long long seed = 1; seed <= 4; seed++) {
        drl_depthlog dl;
        make_log(&dl, 1500, five, 5, 0.15, 0, seed);
        drl_fit_opts o;
        drl_fit_default(&o);
        drl_fit_result r;
        drl_err e;
        assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
        assert_int_equal(r.nlayers, 5);
        for (int j = 1; j < 5; j++)
            assert_true(fabs(r.layer[j].top - five[j].top) <= o.min_thickness);
        /* the layered law cuts the error to the noise; the held-out
         * stretches agree, but for the samples of a held-out stretch a
         * top falls in (up to half of 5 ft, here between laws e^2.4
         * apart) */
        assert_true(r.rmse_after < 0.17 && r.rmse_after > 0.13);
        assert_true(r.rmse_before > 1.5 * r.rmse_after);
        assert_true(r.holdout_after < 1.45 * r.rmse_after);
        assert_true(r.holdout_before > 1.5 * r.holdout_after);
        /* a8..a10 from a1..a3, and the strata as found */
        for (int j = 0; j < 5; j++) {
            const drl_fit_layer *L = &r.layer[j];
            assert_true(fabs(L->a[8] - L->a[1] / 5) < 1e-12);
            assert_true(L->a[9] == L->a[2] && fabs(L->a[10] - (L->a[3] - 1)) < 1e-12);
            assert_true(fabs(L->a[7] - five[j].a7) < 0.05);
            assert_true(r.strata.top[j] == L->top);
            assert_true(r.strata.rock[j].a[2] == L->a[2]);
        }
        drl_depth_free(&dl);
    }
}

/* the true coefficients inside their 95 % intervals, counted over seeds on
 * the declared (true) tops, no shrinkage */
static void coverage(double rho, double lo, double hi)
{
    ar_rho = rho;
    drl_strata s;
    drl_strata_clear(&s);
    for (int j = 0; j < 5; j++) {
        s.top[j] = five[j].top;
        s.n = j + 1;
    }
    int in = 0, all = 0;
    for (unsigned long long seed = 100; seed < 140; seed++) {
        drl_depthlog dl;
        make_log(&dl, 1500, five, 5, 0.15, 0, seed);
        /* white noise about the law: the intervals assume it */
        drl_fit_opts o;
        drl_fit_default(&o);
        o.mode = DRL_FIT_DECLARED;
        o.strata = &s;
        o.tau = 0;
        o.trim = 0;
        drl_fit_result r;
        drl_err e;
        assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
        assert_int_equal(r.nlayers, 5);
        for (int j = 0; j < 5; j++) {
            const drl_fit_layer *L = &r.layer[j];
            double tv[4] = {five[j].a1, five[j].a2, five[j].a3, five[j].a7};
            int q[4] = {1, 2, 3, 7};
            for (int k = 0; k < 4; k++) {
                assert_true(L->lo[q[k]] < L->a[q[k]] && L->a[q[k]] < L->hi[q[k]]);
                in += L->lo[q[k]] <= tv[k] && tv[k] <= L->hi[q[k]];
                all++;
            }
        }
        drl_depth_free(&dl);
    }
    double share = (double)in / all;
    print_message("coverage of the 95 %% intervals, AR(1) %.1f noise: %.3f of %d\n", rho,
                  share, all);
    assert_true(share > lo && share < hi);
    ar_rho = 0;
}

/* a logger holding each reading for 10 rows: 150 readings, not 1500
 * samples; the intervals still hold the truth about 95 % of the time */
static void test_held_readings(void **state)
{
    (void)state;
    hold_rows = 10;
    coverage(0, 0.88, 1.0);
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 3);
    hold_rows = 1;
    drl_fit_opts o;
    drl_fit_default(&o);
    drl_fit_result r;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_true(r.n_read >= 140 && r.n_read <= 160);
    assert_true(r.neff <= 160);
    assert_int_equal(r.nlayers, 5);
    drl_depth_free(&dl);
}

/* rows off bottom (W a two-hundredth of the rest) are in no fit and no
 * figure, and counted */
static void test_leverage(void **state)
{
    (void)state;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 4);
    drl_fit_opts o;
    drl_fit_default(&o);
    drl_fit_result r0, r1;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r0, &e), DRL_OK);
    assert_int_equal(r0.n_leverage, 0);
    for (size_t i = 100; i < 1500; i += 70) dl.w[i] *= 0.005f;
    assert_int_equal(drl_fit(&dl, &o, &r1, &e), DRL_OK);
    assert_int_equal(r1.n_leverage, 20);
    assert_int_equal(r1.nlayers, 5);
    assert_true(fabs(r1.rmse_before / r0.rmse_before - 1) < 0.05);
    assert_true(fabs(r1.global.a[2] - r0.global.a[2]) < 0.05);
    drl_depth_free(&dl);
}

static void test_coverage(void **state)
{
    (void)state;
    coverage(0, 0.90, 0.99);
}

/* noise that runs on over the log: the intervals widen by the effective
 * sample count (without it, about 60 % of them held the truth) */
static void test_coverage_ar(void **state)
{
    (void)state;
    coverage(0.7, 0.90, 1.0);
}

/* one law's figures are the log's: the same whatever the layer search;
 * the held-out cut agrees with the in-sample one */
static void test_before_fixed(void **state)
{
    (void)state;
    drl_depthlog dl;
    ar_rho = 0.5;
    make_log(&dl, 1500, five, 5, 0.15, 0.005, 9);
    ar_rho = 0;
    double rb = NAN, hb = NAN;
    double mins[3] = {10, 30, 60};
    for (int c = 0; c < 2; c++)
        for (int k = 0; k < 3; k++) {
            drl_fit_opts o;
            drl_fit_default(&o);
            o.criterion = c ? DRL_FIT_BIC : DRL_FIT_HOLDOUT;
            o.min_thickness = mins[k];
            drl_fit_result r;
            drl_err e;
            assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
            if (rb != rb) rb = r.rmse_before, hb = r.holdout_before;
            assert_true(r.rmse_before == rb && r.holdout_before == hb);
            assert_true(r.nlayers >= 4);
            double cut = 1 - r.rmse_after / r.rmse_before;
            double hcut = 1 - r.holdout_after / r.holdout_before;
            assert_true(r.holdout_after < 1.5 * r.rmse_after);
            assert_true(hcut >= 2.0 / 3 * cut);
            for (int j = 0; j < r.nlayers; j++)
                assert_true((r.layer[j].a[2] >= -1 && r.layer[j].a[2] <= 3 &&
                             r.layer[j].a[3] >= -1 && r.layer[j].a[3] <= 3) ||
                            (r.layer[j].shrunk & 3));
        }
    drl_depth_free(&dl);
}

static const truth one[] = {{0, 0.02, 0.9, 0.8, 14, 0.66, 0.25, 0.2}};

static void test_one_layer(void **state)
{
    (void)state;
    for (unsigned long long seed = 7; seed < 17; seed++) {
        drl_depthlog dl;
        make_log(&dl, 2000, one, 1, 0.2, 0, seed);
        for (int c = 0; c < 2; c++) {
            drl_fit_opts o;
            drl_fit_default(&o);
            o.criterion = c ? DRL_FIT_HOLDOUT : DRL_FIT_BIC;
            drl_fit_result r;
            drl_err e;
            assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
            /* BIC pays for a layer; held-out error may take a near tie,
             * but never a law that differs */
            if (!c) assert_int_equal(r.nlayers, 1);
            else assert_true(r.nlayers <= 2);
            assert_true(r.rmse_after > 0.97 * r.rmse_before);
            assert_true(fabs(r.global.a[2] - 0.9) < 0.1);
        }
        drl_depth_free(&dl);
    }
}

static void test_criteria(void **state)
{
    (void)state;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 42);
    drl_fit_opts o;
    drl_fit_default(&o);
    drl_fit_result rb, rh;
    drl_err e;
    assert_int_equal(o.criterion, DRL_FIT_BIC); /* the default */
    o.criterion = DRL_FIT_BIC;
    assert_int_equal(drl_fit(&dl, &o, &rb, &e), DRL_OK);
    o.criterion = DRL_FIT_HOLDOUT;
    assert_int_equal(drl_fit(&dl, &o, &rh, &e), DRL_OK);
    /* each reports what the other would pick; on clear layers they agree */
    assert_int_equal(rb.k_bic, 5);
    assert_int_equal(rh.k_bic, 5);
    assert_true(rh.k_holdout >= 4 && rh.k_holdout <= 7);
    assert_int_equal(rh.nlayers, rh.k_holdout);
    assert_int_equal(rb.nlayers, rb.k_bic);
    assert_true(rh.holdout_after <= 1.05 * rb.holdout_after);
    /* a criterion without held-out samples is refused */
    o.holdout = 0;
    assert_int_equal(drl_fit(&dl, &o, &rh, &e), DRL_EINVAL);
    o.criterion = DRL_FIT_BIC;
    assert_int_equal(drl_fit(&dl, &o, &rh, &e), DRL_OK);
    assert_true(isnan(rh.holdout_after) && rh.n_holdout == 0);
    drl_depth_free(&dl);
}

/* a layer where W and N barely move: its exponents cannot be told from
 * its data and stay near the global law's, said so */
static void test_ill_conditioned(void **state)
{
    (void)state;
    truth t[3] = {five[0], five[1], five[3]};
    t[1].wspread = 0.002;
    t[1].nspread = 0.002;
    t[1].a2 = t[0].a2, t[1].a3 = t[0].a3; /* so the global law is right */
    t[2].top = 800;
    drl_strata s;
    drl_strata_clear(&s);
    for (int j = 0; j < 3; j++) s.top[j] = t[j].top, s.n = j + 1;
    drl_depthlog dl;
    make_log(&dl, 1200, t, 3, 0.15, 0, 5);
    drl_fit_opts o;
    drl_fit_default(&o);
    o.mode = DRL_FIT_DECLARED;
    o.strata = &s;
    drl_fit_result r;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_int_equal(r.layer[1].shrunk & 3, 3);
    assert_int_equal(r.layer[0].shrunk & 3, 0);
    assert_int_equal(r.layer[2].shrunk & 3, 0);
    assert_true(fabs(r.layer[1].a[2] - r.global.a[2]) < 0.1);
    assert_true(fabs(r.layer[1].a[3] - r.global.a[3]) < 0.1);
    /* and its ROP is still right where it was drilled */
    double w = 2000, n = 100;
    double rt = t[1].a1 * pow(w, t[1].a2) * pow(n, t[1].a3);
    double rf = r.layer[1].a[1] * pow(w, r.layer[1].a[2]) * pow(n, r.layer[1].a[3]);
    assert_true(fabs(log(rf / rt)) < 0.05);
    /* without the ridge the exponents run wild */
    o.tau = 0;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_int_equal(r.layer[1].shrunk & 3, 0);
    assert_int_equal(r.layer[1].shrunk & 4, 4); /* a7: the global one */
    assert_true(r.layer[1].hi[2] - r.layer[1].lo[2] > 1);
    drl_depth_free(&dl);
}

/* spikes (1 % of the samples, ROP x5..x20) make no layer of their own */
static void test_spikes(void **state)
{
    (void)state;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0.01, 3);
    drl_fit_opts o;
    drl_fit_default(&o);
    drl_fit_result r;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_int_equal(r.nlayers, 5);
    for (int j = 1; j < 5; j++)
        assert_true(fabs(r.layer[j].top - five[j].top) <= o.min_thickness);
    assert_true(r.trimmed >= 10 && r.trimmed <= 40);
    assert_true(fabs(r.layer[2].a[2] - five[2].a2) < 0.15);
    drl_depth_free(&dl);
}

static void test_min_thickness(void **state)
{
    (void)state;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 9);
    drl_fit_opts o;
    drl_fit_default(&o);
    o.min_thickness = 300;
    drl_fit_result r;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    for (int j = 0; j < r.nlayers; j++)
        assert_true(r.layer[j].bottom - r.layer[j].top >= 300 - 1e-6);
    o.min_thickness = 10;
    o.max_layers = 3;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_int_equal(r.nlayers, 3);
    drl_depth_free(&dl);
}

static void test_errors(void **state)
{
    (void)state;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 9);
    drl_fit_opts o;
    drl_fit_default(&o);
    drl_fit_result r;
    drl_err e;
    volatile sig_atomic_t stop = 1;
    o.interrupt = &stop;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_ESTOP);
    drl_fit_default(&o);
    o.max_layers = 65;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_EINVAL);
    drl_fit_default(&o);
    o.mode = DRL_FIT_DECLARED;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_EINVAL);
    drl_fit_default(&o);
    /* unusable samples (zero rpm: off bottom) are left out; too few left */
    for (size_t i = 0; i < dl.n; i++)
        if (i % 300) dl.rpm[i] = 0;
    dl.usable = 5;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "usable"));
    drl_depth_free(&dl);
}

/* a declared layer the log never reaches keeps its declared rock */
static void test_declared_beyond_the_log(void **state)
{
    (void)state;
    drl_strata s;
    drl_strata_clear(&s);
    for (int j = 0; j < 5; j++) s.top[j] = five[j].top, s.n = j + 1;
    s.top[5] = 3000;
    s.n = 6;
    for (int q = 1; q <= 10; q++) s.rock[5].a[q] = q;
    drl_depthlog dl;
    make_log(&dl, 1500, five, 5, 0.15, 0, 21);
    drl_fit_opts o;
    drl_fit_default(&o);
    o.mode = DRL_FIT_DECLARED;
    o.strata = &s;
    drl_fit_result r;
    drl_err e;
    assert_int_equal(drl_fit(&dl, &o, &r, &e), DRL_OK);
    assert_int_equal(r.nlayers, 6);
    assert_true(r.layer[5].declared_only && r.layer[5].n == 0);
    assert_true(r.strata.top[5] == 3000 && r.strata.rock[5].a[2] == 2);
    for (int j = 0; j < 5; j++) {
        assert_false(r.layer[j].declared_only);
        assert_true(r.strata.top[j] == five[j].top);
        assert_true(fabs(r.layer[j].a[2] - five[j].a2) < 0.15);
    }
    drl_depth_free(&dl);
}

static void test_t975(void **state)
{
    (void)state;
    assert_true(fabs(drl_fit_t975(1) - 12.706) < 1e-3);
    assert_true(fabs(drl_fit_t975(11) - 2.201) < 1e-3);
    assert_true(fabs(drl_fit_t975(30) - 2.042) < 1e-3);
    assert_true(fabs(drl_fit_t975(1e6) - 1.960) < 1e-3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t975),
        cmocka_unit_test(test_tops_found),
        cmocka_unit_test(test_coverage),
        cmocka_unit_test(test_coverage_ar),
        cmocka_unit_test(test_held_readings),
        cmocka_unit_test(test_leverage),
        cmocka_unit_test(test_before_fixed),
        cmocka_unit_test(test_one_layer),
        cmocka_unit_test(test_criteria),
        cmocka_unit_test(test_ill_conditioned),
        cmocka_unit_test(test_spikes),
        cmocka_unit_test(test_min_thickness),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_declared_beyond_the_log),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
