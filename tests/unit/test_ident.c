/* test_ident.c - identify recovers the eight actuator rows of Tables 4
 * and 5 from step tests simulated with the reconstructed models plus
 * noise, within the tolerances the table test uses; slew-limited steps
 * are left out */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "thesis/drl_thesis.h"

static unsigned long long rs = 12345;
static double nrand(void)
{
    double u[2];
    for (int i = 0; i < 2; i++) {
        unsigned long long z = (rs += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        u[i] = (double)((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
    }
    return sqrt(-2 * log(u[0] + 1e-300)) * cos(2 * M_PI * u[1]);
}

/* steps of the command, each answered by the row model of its direction
 * from where the last one ended; optionally a slew limit on some steps */
static size_t step_test(int up_row, int down_row, double hold, double amp,
                        double noise, double slew, float **pu, float **py,
                        double *pdx)
{
    drl_err e;
    drl_tf tu, td;
    assert_int_equal(drl_thesis_act_tf(up_row, &tu, &e), DRL_OK);
    assert_int_equal(drl_thesis_act_tf(down_row, &td, &e), DRL_OK);
    double dx = tu.ts;
    static const double levels[] = {0.2, 0.5, 0.3, 0.8, 0.4, 0.9, 0.2, 0.6, 0.1};
    int nl = (int)(sizeof levels / sizeof levels[0]);
    size_t per = (size_t)(hold / dx), n = per * (size_t)nl;
    float *u = malloc(n * sizeof *u), *y = malloc(n * sizeof *y);
    assert_non_null(u);
    assert_non_null(y);
    drl_lti *m = malloc(sizeof *m);
    assert_non_null(m);
    double y0 = 0, ulast = 0;
    for (int j = 0; j < nl; j++) {
        double uj = amp * levels[j], du = uj - ulast;
        const drl_tf *tf = du >= 0 ? &tu : &td;
        double g = drl_tf_dcgain(tf);
        assert_int_equal(drl_lti_init(m, tf, &e), DRL_OK);
        drl_lti_reset(m, 0);
        double yl = y0;
        for (size_t k = 0; k < per; k++) {
            double v = y0 + du * drl_lti_step(m, 1.0);
            if (slew > 0 && j == 3) { /* one step limited by the drive */
                double lim = slew * dx;
                if (v > yl + lim) v = yl + lim;
                if (v < yl - lim) v = yl - lim;
            }
            yl = v;
            u[j * per + k] = (float)uj;
            y[j * per + k] = (float)(v + noise * amp * g * nrand());
        }
        (void)g;
        y0 = yl;
        ulast = uj;
    }
    free(m);
    *pu = u;
    *py = y;
    *pdx = dx;
    return n;
}

static void check_row(const char *what, const drl_ident_fit *f, int row)
{
    const drl_thesis_actrow *t = &drl_thesis_actrows[row];
    double etr = f->si.rise / t->tr - 1, ets = f->si.settle / t->ts - 1;
    double eg = f->si.dcgain / t->gain - 1, ebw = f->si.bw3db / t->bw3db - 1;
    print_message("  %-28s order %d: tr %.3f (%.2f), ts %.3f (%.2f), gain %.4f "
                  "(%.3f), -3 dB %.3f Hz (%.2f)\n", t->name, f->order, f->si.rise,
                  t->tr, f->si.settle, t->ts, f->si.dcgain, t->gain, f->si.bw3db,
                  t->bw3db);
    if (fabs(etr) > 0.05 || fabs(ets) > 0.05 || fabs(eg) > 0.01 || fabs(ebw) > 0.15)
        fail_msg("%s: %s off Table 4/5 (tr %+.1f%%, ts %+.1f%%, gain %+.2f%%, "
                 "-3 dB %+.1f%%)", what, t->name, 100 * etr, 100 * ets, 100 * eg,
                 100 * ebw);
}

static void identify_recovers_the_eight_rows_of_tables_4_and_5(void **st)
{
    (void)st;
    static const int pairs[4][2] = {
        {DRL_ACT_ROT_UP_AIR, DRL_ACT_ROT_DOWN_AIR},
        {DRL_ACT_ROT_UP_DRILL, DRL_ACT_ROT_DOWN_DRILL},
        {DRL_ACT_FEED_UP_AIR, DRL_ACT_FEED_DOWN_AIR},
        {DRL_ACT_FEED_UP_DRILL, DRL_ACT_FEED_DOWN_DRILL}};
    for (int i = 0; i < 4; i++) {
        float *u, *y;
        double dx;
        size_t n = step_test(pairs[i][0], pairs[i][1], 15, 1000, 0.002, 0, &u, &y, &dx);
        drl_ident_opts o;
        drl_ident_default(&o);
        drl_ident_result r;
        drl_err e;
        drl_status s = drl_identify(u, y, n, dx, &o, &r, &e);
        if (s) fail_msg("%s", e.msg);
        assert_true(r.have_up && r.have_down);
        check_row("up", &r.up, pairs[i][0]);
        check_row("down", &r.down, pairs[i][1]);
        free(u);
        free(y);
    }
}

static void a_slew_limited_step_is_left_out(void **st)
{
    (void)st;
    float *u, *y;
    double dx;
    /* step 4 (0.3 -> 0.8 of 1000 rpm-equivalent) limited to 60 a second */
    size_t n = step_test(DRL_ACT_ROT_UP_AIR, DRL_ACT_ROT_DOWN_AIR, 15, 1000, 0.002,
                         60, &u, &y, &dx);
    drl_ident_opts o;
    drl_ident_default(&o);
    drl_ident_result r;
    drl_err e;
    assert_int_equal(drl_identify(u, y, n, dx, &o, &r, &e), DRL_OK);
    assert_int_equal(r.dropped_slew, 1);
    check_row("up, slew step dropped", &r.up, DRL_ACT_ROT_UP_AIR);
    free(u);
    free(y);
}

/* a command that changes every sample (a ramp, a noisy signal) is not a
 * step every sample: nothing overflows and the ramp yields no step */
static void a_ramp_command_is_no_train_of_steps(void **st)
{
    (void)st;
    size_t n = 4000;
    float *u = malloc(n * sizeof *u), *y = malloc(n * sizeof *y);
    assert_non_null(u);
    assert_non_null(y);
    for (size_t k = 0; k < n; k++) u[k] = y[k] = (float)(1000 + 0.01 * (double)k);
    u[0] = NAN; /* and a missing first cell */
    drl_ident_opts o;
    drl_ident_default(&o);
    drl_ident_result r;
    drl_err e;
    drl_status s = drl_identify(u, y, n, 0.0025, &o, &r, &e);
    assert_int_equal(s, DRL_EINVAL);
    assert_true(strstr(e.msg, "no step is long enough") != NULL);
    free(u);
    free(y);
}

static void a_log_without_steps_is_refused(void **st)
{
    (void)st;
    float u[100], y[100];
    for (int i = 0; i < 100; i++) u[i] = y[i] = 1;
    drl_ident_opts o;
    drl_ident_default(&o);
    drl_ident_result r;
    drl_err e;
    assert_int_equal(drl_identify(u, y, 100, 0.01, &o, &r, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "the command never steps") != NULL);
    assert_int_equal(drl_identify(u, y, 10, 0.01, &o, &r, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "10 samples") != NULL);
}

/* a first-order lag with a delay, K e^-theta s / (tau s + 1), as a
 * 100 Hz log sees it: steps of the command held hold s each, noise of
 * 0.2 % of the range; slew > 0: the drive's output moves no faster
 * (units a second) on every step */
#define LAG_K 1.3
#define LAG_TAU 0.4
#define LAG_DELAY 0.15
#define LAG_DX 0.01
static size_t lag_test(double hold, double slew, float **pu, float **py)
{
    static const double levels[] = {0.2, 0.7, 0.3, 0.9, 0.4};
    int nl = (int)(sizeof levels / sizeof levels[0]);
    size_t per = (size_t)(hold / LAG_DX + 0.5), n = per * (size_t)nl;
    size_t nd = (size_t)(LAG_DELAY / LAG_DX + 0.5);
    float *u = malloc(n * sizeof *u), *y = malloc(n * sizeof *y);
    assert_non_null(u);
    assert_non_null(y);
    double amp = 1000, a = exp(-LAG_DX / LAG_TAU), x = LAG_K * amp * levels[0];
    double v = x;
    for (size_t k = 0; k < n; k++) {
        u[k] = (float)(amp * levels[k / per]);
        /* the command nd + 1 samples back: the lag's exact sampling of
         * K (1 - e^-(t - delay)/tau), 0 at t = delay */
        double ud = amp * levels[(k > nd ? k - nd - 1 : 0) / per];
        x = a * x + (1 - a) * LAG_K * ud;
        double lim = slew * LAG_DX;
        v = slew > 0 ? (x > v + lim ? v + lim : x < v - lim ? v - lim : x) : x;
        y[k] = (float)(v + 0.002 * LAG_K * amp * nrand());
    }
    *pu = u;
    *py = y;
    return n;
}

/* The slew test judges a move on its own time scale: a lag with no
 * slew limit keeps every step whether it is held 5 s or 120 s, and K,
 * tau and the delay come back; the same holds with the drive's output
 * slewing (a move of 400 takes 2.7 s, the lag's rise 0.9 s) drop every
 * step as slew-limited */
static void the_slew_test_does_not_depend_on_the_hold(void **st)
{
    (void)st;
    static const double holds[] = {5, 10, 20, 30, 60, 120};
    print_message("  hold s | kept up/down | slew-limited | K up, down | tau up, "
                  "down s | delay up, down s | slewing: dropped\n");
    for (int i = 0; i < 6; i++) {
        float *u, *y;
        size_t n = lag_test(holds[i], 0, &u, &y);
        drl_ident_opts o;
        drl_ident_default(&o);
        o.order = 1;
        drl_ident_result r;
        drl_err e;
        drl_status s = drl_identify(u, y, n, LAG_DX, &o, &r, &e);
        if (s) fail_msg("hold %g s: %s", holds[i], e.msg);
        free(u);
        free(y);
        n = lag_test(holds[i], 150, &u, &y);
        drl_ident_result rsl;
        s = drl_identify(u, y, n, LAG_DX, &o, &rsl, &e);
        free(u);
        free(y);
        print_message("  %6.0f | %d/%d | %d | %.4f, %.4f | %.4f, %.4f | %.4f, %.4f "
                      "| %d of 4 (%s)\n", holds[i], r.up.steps, r.down.steps,
                      r.dropped_slew, r.up.p[0], r.down.p[0], r.up.p[2], r.down.p[2],
                      r.up.p[1], r.down.p[1], rsl.dropped_slew, s ? e.msg : "fitted");
        assert_int_equal(r.dropped_slew, 0);
        assert_int_equal(r.dropped_short, 0);
        assert_true(r.have_up && r.have_down);
        assert_int_equal(r.up.steps, 2);
        assert_int_equal(r.down.steps, 2);
        const drl_ident_fit *f[2] = {&r.up, &r.down};
        for (int d = 0; d < 2; d++) {
            assert_true(fabs(f[d]->p[0] / LAG_K - 1) < 0.005);
            assert_true(fabs(f[d]->p[2] / LAG_TAU - 1) < 0.03);
            assert_true(fabs(f[d]->p[1] - LAG_DELAY) < LAG_DX);
        }
        /* every step slews: none is fitted */
        assert_int_equal(s, DRL_EINVAL);
        assert_int_equal(rsl.dropped_slew, 4);
        assert_true(strstr(e.msg, "4 slew-limited") != NULL);
    }
}

/* the case: Table 4's rotation row (no slew limit) stepped with
 * 60 s holds kept every step, where a slope smoothed over a twentieth
 * of the step took them all for slew-limited */
static void long_holds_of_a_table_row_are_not_slew_limited(void **st)
{
    (void)st;
    float *u, *y;
    double dx;
    size_t n = step_test(DRL_ACT_ROT_UP_AIR, DRL_ACT_ROT_DOWN_AIR, 60, 1000, 0.002, 0,
                         &u, &y, &dx);
    drl_ident_opts o;
    drl_ident_default(&o);
    o.order = 1; /* the row's own (BIC picks it on 15 s holds): a cheaper fit */
    drl_ident_result r;
    drl_err e;
    drl_status s = drl_identify(u, y, n, dx, &o, &r, &e);
    if (s) fail_msg("%s", e.msg);
    assert_int_equal(r.dropped_slew, 0);
    check_row("up, 60 s holds", &r.up, DRL_ACT_ROT_UP_AIR);
    check_row("down, 60 s holds", &r.down, DRL_ACT_ROT_DOWN_AIR);
    free(u);
    free(y);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(identify_recovers_the_eight_rows_of_tables_4_and_5),
        cmocka_unit_test(a_slew_limited_step_is_left_out),
        cmocka_unit_test(the_slew_test_does_not_depend_on_the_hold),
        cmocka_unit_test(long_holds_of_a_table_row_are_not_slew_limited),
        cmocka_unit_test(a_ramp_command_is_no_train_of_steps),
        cmocka_unit_test(a_log_without_steps_is_refused),
    };
    return cmocka_run_group_tests_name("ident", tests, NULL, NULL);
}
