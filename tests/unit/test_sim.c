/* test_sim.c - the fixed-step simulator: validation, depth integration,
 * stop conditions, decimation, the CSV sink and run-time errors */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

/* binary-exact plant step, so t = k dt and t_max / dt are exact */
#define DT (1.0 / 256.0)
#define R0 36.0   /* ft/hr */
#define FEED 1000.0
#define RPM 60.0

/* everything a run needs; large, so it lives on the heap */
typedef struct {
    drl_drill drill;
    drl_strata strata;
    drl_sched feed;
    drl_ctl ctl;
    drl_sim sim;
    drl_simcfg cfg;
    drl_rec rec;
} fixture;

/* R = A1 W^0 N^0 = R0 whenever W > 0 and N > 0; Pdist = 1; R/N = 0.1 */
static drl_rock const_rock(double a1, double a2)
{
    drl_rock r;
    memset(&r, 0, sizeof r);
    snprintf(r.name, sizeof r.name, "constant");
    const double a[11] = {0, a1, a2, 0.0, 0, 0, 1.0, 0.0, 0.1, 0.0, 0.0};
    memcpy(r.a, a, sizeof a);
    return r;
}

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    if (!f) return -1;
    drl_err err;
    /* single-model actuators with unit gain and no dynamics: y = u */
    drl_tf unity;
    const double one[1] = {1.0};
    if (drl_tf_init(&unity, one, 1, one, 1, 0, DT, &err)) return -1;
    if (drl_act_init_single(&f->drill.feed, &unity, &err)) return -1;
    if (drl_act_init_single(&f->drill.rot, &unity, &err)) return -1;
    drl_plantcfg_default(&f->drill.cfg);
    drl_strata_clear(&f->strata);
    drl_rock r = const_rock(R0, 0.0);
    if (drl_strata_add(&f->strata, 0.0, &r, &err)) return -1;
    const double x[1] = {0.0}, v[1] = {FEED};
    if (drl_sched_init(&f->feed, 0, x, v, 1, &err)) return -1;
    drl_simcfg_default(&f->cfg);
    f->cfg.dt = DT;
    f->cfg.t_max = 1.0;
    f->cfg.rpm_set = RPM;
    f->cfg.d0 = 10.0;
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    drl_rec_free(&f->rec);
    free(f);
    return 0;
}

static drl_status init_open(fixture *f, drl_err *err)
{
    return drl_sim_init(&f->sim, &f->cfg, &f->drill, &f->strata, NULL,
                        &f->feed, NULL, err);
}

static void run_ok(fixture *f)
{
    drl_err err;
    if (init_open(f, &err)) fail_msg("init: %s", err.msg);
    if (drl_rec_init(&f->rec, drl_sim_rows_needed(&f->sim), &err))
        fail_msg("rec: %s", err.msg);
    if (drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err))
        fail_msg("run: %s", err.msg);
}

/* ---------------------------------------------------------- validation */

static void sim_init_rejects_nonpositive_dt(void **state)
{
    fixture *f = *state;
    drl_err err;
    const double bad[] = {0.0, -DT, NAN};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        f->cfg.dt = bad[i];
        memset(&err, 0, sizeof err);
        assert_int_equal(init_open(f, &err), DRL_EINVAL);
        assert_msg_has(&err, "dt");
    }
}

static void sim_init_rejects_nonpositive_time_limit(void **state)
{
    fixture *f = *state;
    drl_err err;
    const double bad[] = {0.0, -1.0, INFINITY, NAN};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        f->cfg.t_max = bad[i];
        assert_int_equal(init_open(f, &err), DRL_EINVAL);
        assert_msg_has(&err, "time limit");
    }
}

static void sim_init_rejects_stop_depth_above_start(void **state)
{
    fixture *f = *state;
    drl_err err;
    f->cfg.d0 = 10.0;
    f->cfg.depth_stop = 5.0;
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    assert_msg_has(&err, "stop depth");
    f->cfg.depth_stop = 10.0; /* equal: nothing to drill */
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    f->cfg.depth_stop = 0.0; /* none */
    assert_int_equal(init_open(f, &err), DRL_OK);
}

static void sim_init_rejects_decimation_below_one(void **state)
{
    fixture *f = *state;
    drl_err err;
    f->cfg.decim = 0;
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    assert_msg_has(&err, "decimation");
    f->cfg.decim = -3;
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
}

static void sim_init_rejects_no_controller_and_no_schedule(void **state)
{
    fixture *f = *state;
    drl_err err;
    assert_int_equal(drl_sim_init(&f->sim, &f->cfg, &f->drill, &f->strata,
                                  NULL, NULL, NULL, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "controller");
}

static void sim_init_rejects_controller_period_not_whole_multiple(void **state)
{
    fixture *f = *state;
    drl_err err;
    drl_pivcfg rn, pr;
    drl_pivcfg_default(&rn);
    drl_pivcfg_default(&pr);
    rn.ts = pr.ts = 2.5 * DT;
    drl_presets p = {0.6, 0.5, 3200.0, 2800.0};
    assert_int_equal(drl_ctl_init(&f->ctl, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0,
                                  &err),
                     DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sim_init(&f->sim, &f->cfg, &f->drill, &f->strata,
                                  &f->ctl, NULL, NULL, &err),
                     DRL_EINVAL);
    assert_msg_has(&err, "whole multiple");
    assert_msg_has(&err, "controller");
    /* a whole multiple is accepted and sets the controller divider */
    rn.ts = pr.ts = 4.0 * DT;
    assert_int_equal(drl_ctl_init(&f->ctl, &rn, &pr, &p, DRL_LOGIC_PLAIN, 0,
                                  &err),
                     DRL_OK);
    assert_int_equal(drl_sim_init(&f->sim, &f->cfg, &f->drill, &f->strata,
                                  &f->ctl, NULL, NULL, &err),
                     DRL_OK);
    assert_int_equal(f->sim.ctl_div, 4);
}

static void sim_init_rejects_actuator_rate_not_whole_multiple(void **state)
{
    fixture *f = *state;
    drl_err err;
    drl_tf tf;
    assert_int_equal(drl_tf_lag1(&tf, 1.0, 0.5, 0.0, 1.5 * DT, &err), DRL_OK);
    assert_int_equal(drl_act_init_single(&f->drill.feed, &tf, &err), DRL_OK);
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    assert_msg_has(&err, "feed");
    assert_msg_has(&err, "whole multiple");
}

static void sim_init_rejects_empty_strata(void **state)
{
    fixture *f = *state;
    drl_err err;
    drl_strata_clear(&f->strata);
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    assert_msg_has(&err, "no layers");
    assert_int_equal(drl_sim_init(&f->sim, &f->cfg, &f->drill, NULL, NULL,
                                  &f->feed, NULL, &err),
                     DRL_EINVAL);
}

/* ---------------------------------------------------------------- runs */

static void sim_depth_integrates_constant_rop_exactly(void **state)
{
    fixture *f = *state;
    run_ok(f);
    assert_int_equal(f->sim.stopped_by, DRL_STOP_TIME);
    double d = f->cfg.d0;
    const double inc = R0 * DT / 3600.0;
    for (size_t k = 0; k < f->rec.n; k++) {
        const drl_row *r = &f->rec.rows[k];
        assert_true(r->t == (double)k * DT);
        assert_true(r->rop == R0);
        assert_true(r->feed_cmd == FEED && r->feed == FEED);
        assert_true(r->rpm_cmd == RPM && r->rpm == RPM);
        /* the recorded depth is before this step's increment */
        assert_true(r->depth == d);
        if (fabs(r->depth - (f->cfg.d0 + (double)k * inc)) > 1e-12)
            fail_msg("k %zu: depth %.17g", k, r->depth);
        assert_true(fabs(r->rn - 0.1) < 1e-15);
        assert_true(fabs(r->prot - (1.0 + 325.0 + 1.8443 * RPM)) < 1e-9);
        assert_true(r->mode == 0.0);
        d += R0 * DT / 3600.0;
    }
}

static void sim_time_limit_stops_after_t_max(void **state)
{
    fixture *f = *state;
    run_ok(f);
    const long steps = (long)(f->cfg.t_max / DT); /* 256, exact */
    assert_int_equal(f->sim.stopped_by, DRL_STOP_TIME);
    assert_int_equal(f->rec.n, (size_t)steps + 1); /* t = 0 .. t_max */
    assert_true(f->rec.rows[f->rec.n - 1].t == f->cfg.t_max);
    assert_true(f->rec.n <= drl_sim_rows_needed(&f->sim));
}

static void sim_stop_depth_stops_at_first_row_at_or_below(void **state)
{
    fixture *f = *state;
    const double inc = R0 * DT / 3600.0;
    f->cfg.t_max = 100.0;
    f->cfg.depth_stop = f->cfg.d0 + 50.5 * inc;
    run_ok(f);
    assert_int_equal(f->sim.stopped_by, DRL_STOP_DEPTH);
    const drl_row *last = &f->rec.rows[f->rec.n - 1];
    assert_true(last->depth >= f->cfg.depth_stop);
    assert_true(f->rec.rows[f->rec.n - 2].depth < f->cfg.depth_stop);
    /* 51 increments reach d0 + 50.5 inc: rows k = 0 .. 51 */
    assert_int_equal(f->rec.n, 52);
    assert_true(last->t < f->cfg.t_max);
}

static void sim_decimation_gives_expected_row_count(void **state)
{
    fixture *f = *state;
    const int decims[] = {1, 2, 10, 256, 300};
    const long steps = 256; /* t_max / dt */
    for (size_t i = 0; i < sizeof decims / sizeof decims[0]; i++) {
        int m = decims[i];
        f->cfg.decim = m;
        drl_rec_free(&f->rec);
        run_ok(f);
        /* every m-th step from k = 0, plus the final step if not one */
        size_t want = (size_t)(steps / m) + 1 + (steps % m != 0);
        if (f->rec.n != want)
            fail_msg("decim %d: %zu rows, want %zu", m, f->rec.n, want);
        for (size_t k = 0; k + 1 < f->rec.n; k++)
            assert_true(f->rec.rows[k].t == (double)(k * (size_t)m) * DT);
        assert_true(f->rec.rows[f->rec.n - 1].t == f->cfg.t_max);
        assert_true(f->rec.n <= drl_sim_rows_needed(&f->sim));
    }
}

static void sim_reset_reruns_identically(void **state)
{
    fixture *f = *state;
    run_ok(f);
    size_t n = f->rec.n;
    double dlast = f->rec.rows[n - 1].depth;
    drl_sim_reset(&f->sim);
    f->rec.n = 0;
    drl_err err;
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err), DRL_OK);
    assert_int_equal(f->rec.n, n);
    assert_true(f->rec.rows[n - 1].depth == dlast);
}

static void sim_csv_sink_writes_header_and_one_line_per_row(void **state)
{
    fixture *f = *state;
    drl_err err;
    f->cfg.decim = 16;
    assert_int_equal(init_open(f, &err), DRL_OK);
    assert_int_equal(drl_rec_init(&f->rec, drl_sim_rows_needed(&f->sim),
                                  &err),
                     DRL_OK);
    FILE *fp = tmpfile();
    assert_non_null(fp);
    assert_int_equal(drl_csv_header(fp), 0);
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, drl_csv_sink, fp, &err),
                     DRL_OK);
    assert_true(f->rec.n > 2);
    rewind(fp);
    char line[512];
    assert_non_null(fgets(line, sizeof line, fp));
    assert_string_equal(line,
                        "t,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,"
                        "mse\n");
    size_t nl = 0;
    while (fgets(line, sizeof line, fp)) {
        assert_true(nl < f->rec.n);
        const drl_row *r = &f->rec.rows[nl];
        int commas = 0;
        for (const char *c = line; *c; c++) commas += *c == ',';
        assert_int_equal(commas, DRL_NCOLS - 1);
        char *ep;
        double t = strtod(line, &ep);
        assert_true(*ep == ',');
        double depth = strtod(ep + 1, &ep);
        assert_true(*ep == ',');
        assert_true(fabs(t - r->t) <= 5e-7);
        assert_true(fabs(depth - r->depth) <= 5e-7);
        nl++;
    }
    assert_int_equal(nl, f->rec.n);
    fclose(fp);
}

static void sim_diverging_run_reports_block_and_time(void **state)
{
    fixture *f = *state;
    drl_err err;
    /* R = 1e308 W^2: finite at W = 1, infinite at W = 10 (from t = 0.5) */
    drl_strata_clear(&f->strata);
    drl_rock r = const_rock(1e308, 2.0);
    assert_int_equal(drl_strata_add(&f->strata, 0.0, &r, &err), DRL_OK);
    const double x[2] = {0.0, 0.5}, v[2] = {1.0, 10.0};
    assert_int_equal(drl_sched_init(&f->feed, 0, x, v, 2, &err), DRL_OK);
    assert_int_equal(init_open(f, &err), DRL_OK);
    assert_int_equal(drl_rec_init(&f->rec, drl_sim_rows_needed(&f->sim),
                                  &err),
                     DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err),
                     DRL_EDIVERGE);
    assert_int_equal(err.code, DRL_EDIVERGE);
    assert_msg_has(&err, "penetration rate");
    assert_msg_has(&err, "t = 0.5000 s");
    /* rows up to the last finite step were recorded */
    assert_int_equal(f->rec.n, (size_t)(0.5 / DT));
    for (size_t k = 0; k < f->rec.n; k++)
        assert_true(isfinite(f->rec.rows[k].depth));
}

static int failing_sink(void *ctx, const drl_row *row)
{
    (void)row;
    int *calls = ctx;
    return ++*calls >= 3;
}

static void sim_sink_failure_stops_with_eio(void **state)
{
    fixture *f = *state;
    drl_err err;
    int calls = 0;
    assert_int_equal(init_open(f, &err), DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sim_run(&f->sim, NULL, failing_sink, &calls, &err),
                     DRL_EIO);
    assert_int_equal(err.code, DRL_EIO);
    assert_int_equal(calls, 3);
    assert_msg_has(&err, "sink");
}

static void sim_recorder_too_small_gives_enomem(void **state)
{
    fixture *f = *state;
    drl_err err;
    assert_int_equal(init_open(f, &err), DRL_OK);
    assert_int_equal(drl_rec_init(&f->rec, 5, &err), DRL_OK);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err),
                     DRL_ENOMEM);
    assert_int_equal(err.code, DRL_ENOMEM);
    assert_int_equal(f->rec.n, 5);
    assert_msg_has(&err, "recorder");
}

static void sim_no_thrust_before_schedule_drills_nothing(void **state)
{
    fixture *f = *state;
    drl_err err;
    /* feed 0 until t = 0.5, then FEED: no cutting without thrust */
    const double x[2] = {0.0, 0.5}, v[2] = {0.0, FEED};
    assert_int_equal(drl_sched_init(&f->feed, 0, x, v, 2, &err), DRL_OK);
    run_ok(f);
    const double inc = R0 * DT / 3600.0;
    const size_t k0 = (size_t)(0.5 / DT);
    for (size_t k = 0; k < f->rec.n; k++) {
        const drl_row *r = &f->rec.rows[k];
        if (k <= k0) assert_true(r->depth == f->cfg.d0);
        if (k < k0) assert_true(r->rop == 0.0 && r->mse == 0.0);
        else assert_true(r->rop == R0);
        if (k > k0)
            assert_true(fabs(r->depth - (f->cfg.d0 + (double)(k - k0) * inc))
                        < 1e-12);
    }
}

/* re-initialising a run from its own cfg and drill must not lose them */
static void sim_reinit_from_its_own_cfg_and_drill(void **state)
{
    fixture *f = *state;
    run_ok(f);
    size_t n = f->rec.n;
    double dlast = f->rec.rows[n - 1].depth;
    drl_err err;
    assert_int_equal(drl_sim_init(&f->sim, &f->sim.cfg, &f->sim.drill,
                                  &f->strata, NULL, &f->feed, NULL, &err),
                     DRL_OK);
    assert_true(f->sim.cfg.dt == DT);
    f->rec.n = 0;
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err), DRL_OK);
    assert_int_equal(f->rec.n, n);
    assert_true(f->rec.rows[n - 1].depth == dlast);
}

#define T(fn) cmocka_unit_test_setup_teardown(fn, setup, teardown)

/* R/N overflowing alone must stop the run: no inf row is written */
static void sim_nonfinite_rn_alone_is_divergence(void **state)
{
    fixture *f = *state;
    drl_rock r = const_rock(R0, 0.0);
    r.a[10] = 400.0; /* N^400 overflows at 60 rpm; R stays finite */
    drl_strata_clear(&f->strata);
    drl_err err;
    assert_int_equal(drl_strata_add(&f->strata, 0.0, &r, &err), DRL_OK);
    assert_int_equal(init_open(f, &err), DRL_OK);
    assert_int_equal(drl_rec_init(&f->rec, drl_sim_rows_needed(&f->sim), &err),
                     DRL_OK);
    assert_int_equal(drl_sim_run(&f->sim, &f->rec, NULL, NULL, &err),
                     DRL_EDIVERGE);
    assert_msg_has(&err, "penetration per revolution");
    for (size_t i = 0; i < f->rec.n; i++)
        assert_true(isfinite(f->rec.rows[i].rn));
}

static void sim_rejects_runs_too_long_to_count_and_huge_recorders(void **state)
{
    fixture *f = *state;
    drl_err err;
    f->cfg.t_max = 5e14;
    assert_int_equal(init_open(f, &err), DRL_EINVAL);
    assert_msg_has(&err, "time limit");
    drl_rec r;
    assert_int_equal(drl_rec_init(&r, SIZE_MAX / 8, &err), DRL_ENOMEM);
    assert_null(r.rows);
}
int main(void)
{
    const struct CMUnitTest tests[] = {
        T(sim_init_rejects_nonpositive_dt),
        T(sim_init_rejects_nonpositive_time_limit),
        T(sim_init_rejects_stop_depth_above_start),
        T(sim_init_rejects_decimation_below_one),
        T(sim_init_rejects_no_controller_and_no_schedule),
        T(sim_init_rejects_controller_period_not_whole_multiple),
        T(sim_init_rejects_actuator_rate_not_whole_multiple),
        T(sim_init_rejects_empty_strata),
        T(sim_depth_integrates_constant_rop_exactly),
        T(sim_time_limit_stops_after_t_max),
        T(sim_stop_depth_stops_at_first_row_at_or_below),
        T(sim_decimation_gives_expected_row_count),
        T(sim_reset_reruns_identically),
        T(sim_csv_sink_writes_header_and_one_line_per_row),
        T(sim_diverging_run_reports_block_and_time),
        T(sim_sink_failure_stops_with_eio),
        T(sim_recorder_too_small_gives_enomem),
        T(sim_no_thrust_before_schedule_drills_nothing),
        T(sim_reinit_from_its_own_cfg_and_drill),
        T(sim_nonfinite_rn_alone_is_divergence),
        T(sim_rejects_runs_too_long_to_count_and_huge_recorders),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
