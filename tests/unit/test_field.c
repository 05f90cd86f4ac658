/* test_field.c - the field run's parts without a network: Modbus values
 * in every type and word order, the compiled rule conditions, and the
 * field loop against a scripted driver (connection lost and back,
 * back-off, re-arm only on fresh data, operator stop, give-up, a NaN
 * sensor, a stopping rule, no data at all) */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "thesis/drl_thesis.h"
#include "field/drl_field.h"

/* ------------------------------------------------------ register values */

static drl_mb_point pt(drl_mb_type t, drl_mb_order o)
{
    drl_mb_point p;
    memset(&p, 0, sizeof p);
    p.type = t;
    p.order = o;
    p.scale = 1;
    return p;
}

static void float32_word_orders_lay_out_bytes_as_named(void **st)
{
    (void)st;
    /* 1.0f is 3F 80 00 00 (A B C D) */
    static const unsigned short want[4][2] = {
        {0x3F80, 0x0000}, {0x0000, 0x3F80}, {0x803F, 0x0000}, {0x0000, 0x803F}};
    for (int o = 0; o < 4; o++) {
        drl_mb_point p = pt(DRL_MB_F32, (drl_mb_order)o);
        unsigned short r[2];
        assert_int_equal(drl_mb_encode(&p, 1.0, r), 0);
        assert_int_equal(r[0], want[o][0]);
        assert_int_equal(r[1], want[o][1]);
        assert_true(drl_mb_decode(&p, r) == 1.0);
    }
}

static void every_type_and_order_round_trips_with_scale_and_offset(void **st)
{
    (void)st;
    static const double vals[5] = {12345, -1234, 3000000000.0, -2000000, 2800.25};
    for (int t = 0; t < 5; t++)
        for (int o = 0; o < 4; o++) {
            drl_mb_point p = pt((drl_mb_type)t, (drl_mb_order)o);
            p.scale = 0.5;
            p.offset = 10;
            unsigned short r[2] = {0, 0};
            double v = vals[t] * 0.5 + 10;
            assert_int_equal(drl_mb_encode(&p, v, r), 0);
            assert_true(fabs(drl_mb_decode(&p, r) - v) < 1e-9);
        }
    /* uint16 in BADC swaps its bytes */
    drl_mb_point p = pt(DRL_MB_U16, DRL_MB_BADC);
    unsigned short r[2];
    drl_mb_encode(&p, 0x1234, r);
    assert_int_equal(r[0], 0x3412);
    /* int32 -2 in CDAB: the low word first */
    p = pt(DRL_MB_I32, DRL_MB_CDAB);
    drl_mb_encode(&p, -2, r);
    assert_int_equal(r[0], 0xFFFE);
    assert_int_equal(r[1], 0xFFFF);
}

static void a_value_the_type_cannot_hold_is_clamped_and_said(void **st)
{
    (void)st;
    drl_mb_point p = pt(DRL_MB_U16, DRL_MB_ABCD);
    unsigned short r[2];
    assert_int_equal(drl_mb_encode(&p, 70000, r), -1);
    assert_int_equal(r[0], 65535);
    assert_int_equal(drl_mb_encode(&p, -3, r), -1);
    assert_int_equal(r[0], 0);
    assert_int_equal(drl_mb_encode(&p, NAN, r), -1);
    assert_int_equal(r[0], 0);
    p = pt(DRL_MB_I16, DRL_MB_ABCD);
    assert_int_equal(drl_mb_encode(&p, -40000, r), -1);
    assert_true(drl_mb_decode(&p, r) == -32768);
    /* a float register holds NaN and infinity as they are, and says so */
    p = pt(DRL_MB_F32, DRL_MB_CDAB);
    assert_int_equal(drl_mb_encode(&p, NAN, r), -1);
    assert_true(isnan(drl_mb_decode(&p, r)));
    assert_int_equal(drl_mb_encode(&p, -INFINITY, r), -1);
    assert_true(drl_mb_decode(&p, r) == -INFINITY);
}

static void modbus_config_errors_name_what_is_wrong(void **st)
{
    (void)st;
    drl_mb_cfg c;
    memset(&c, 0, sizeof c);
    strcpy(c.host, "127.0.0.1");
    c.port = 1502;
    c.unit = 1;
    c.timeout = 0.05;
    c.nread = 1;
    c.read[0] = pt(DRL_MB_F32, DRL_MB_ABCD);
    c.read[0].signal = 7;
    c.nwrite = 1;
    c.write[0] = pt(DRL_MB_F32, DRL_MB_ABCD);
    c.write[0].signal = 2;
    c.write[0].table = DRL_MB_HOLDING;
    drl_drv d;
    drl_drv_modbus m;
    drl_err e;
    assert_int_equal(drl_drv_modbus_init(&d, &m, &c, &e), DRL_OK);
    assert_int_equal(d.realtime, 1);
    c.write[0].table = DRL_MB_INPUT;
    assert_int_equal(drl_drv_modbus_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "cannot be written"));
    c.write[0].table = DRL_MB_HOLDING;
    c.read[0].scale = 0;
    assert_int_equal(drl_drv_modbus_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "scale"));
    c.read[0].scale = 1;
    c.port = 0;
    assert_int_equal(drl_drv_modbus_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "port"));
}

/* ----------------------------------------------------------- conditions */

static void conditions_evaluate_and_bad_programs_are_refused(void **st)
{
    (void)st;
    /* prot > 3300 or rn > 2 * 0.5 */
    drl_cond c = {9, {DRL_RC_SIG, DRL_RC_CONST, DRL_RC_GT, DRL_RC_SIG, DRL_RC_CONST,
                      DRL_RC_CONST, DRL_RC_MUL, DRL_RC_GT, DRL_RC_OR},
                  {7, 3300, 0, 8, 2, 0.5, 0, 0, 0}};
    drl_err e;
    assert_int_equal(drl_cond_check(&c, &e), DRL_OK);
    double s[DRL_NCOLS] = {0};
    s[7] = 3000;
    s[8] = 0.9;
    assert_true(drl_cond_eval(&c, s) == 0);
    s[8] = 1.1;
    assert_true(drl_cond_eval(&c, s) == 1);
    s[8] = 0.9;
    s[7] = 3301;
    assert_true(drl_cond_eval(&c, s) == 1);
    drl_cond under = {2, {DRL_RC_CONST, DRL_RC_ADD}, {1, 0}};
    assert_int_equal(drl_cond_check(&under, &e), DRL_EINVAL);
    drl_cond two = {2, {DRL_RC_CONST, DRL_RC_CONST}, {1, 2}};
    assert_int_equal(drl_cond_check(&two, &e), DRL_EINVAL);
    drl_cond badsig = {1, {DRL_RC_SIG}, {99}};
    assert_int_equal(drl_cond_check(&badsig, &e), DRL_EINVAL);
}

/* ------------------------------------------------- a scripted driver */

typedef struct {
    int opens, open_fail;     /* the first open_fail opens fail */
    double lost0, lost1;      /* reads fail (connection lost) in [lost0, lost1) */
    double stale0;            /* from here, reads are never fresh */
    double nan0;              /* from here, rn reads NaN */
    double stop_at;           /* sets *stop here (a signal) */
    volatile sig_atomic_t *stop;
    int nw;
    double wt[4096], wf[4096];/* what was written, when */
    int wctl[4096];
    double depth;
} fake;

static drl_status f_open(drl_drv *d, drl_err *err)
{
    fake *f = d->self;
    if (f->opens++ < f->open_fail)
        return drl_err_set(err, DRL_EIO, "refused");
    return DRL_OK;
}

static drl_status f_read(drl_drv *d, double t, double *s, int *fresh, drl_err *err)
{
    fake *f = d->self;
    if (f->stop && f->stop_at > 0 && t >= f->stop_at) *f->stop = 1;
    for (int i = 0; i < DRL_NCOLS; i++) s[i] = NAN;
    if (t >= f->lost0 && t < f->lost1) return drl_err_set(err, DRL_EIO, "reset");
    f->depth += 0.001;
    s[1] = f->depth;
    s[7] = 2000 + 100 * sin(t);
    s[8] = t >= f->nan0 ? NAN : 0.3 + 0.01 * sin(3 * t);
    s[3] = 1500;
    s[5] = 110;
    *fresh = t < f->stale0;
    return DRL_OK;
}

static drl_status f_write(drl_drv *d, double t, double feed, double rpm, int ctl,
                          drl_err *err)
{
    fake *f = d->self;
    (void)rpm;
    (void)err;
    if (f->nw < 4096) {
        f->wt[f->nw] = t;
        f->wf[f->nw] = feed;
        f->wctl[f->nw] = ctl;
        f->nw++;
    }
    return DRL_OK;
}

static void f_close(drl_drv *d) { (void)d; }
static const drl_drv_ops fake_ops = {"fake", f_open, f_read, f_write, f_close};

typedef struct {
    int n;
    double t[64];
    char kind[64][16];
    char detail[64][160];
} evlog;

static void on_ev(void *ctx, double t, const char *kind, const char *detail)
{
    evlog *l = ctx;
    if (l->n >= 64) return;
    l->t[l->n] = t;
    snprintf(l->kind[l->n], sizeof l->kind[0], "%s", kind);
    snprintf(l->detail[l->n], sizeof l->detail[0], "%s", detail);
    l->n++;
}

static double ev_last(const evlog *l, const char *kind, const char *text)
{
    for (int i = l->n - 1; i >= 0; i--)
        if (!strcmp(l->kind[i], kind) && strstr(l->detail[i], text)) return l->t[i];
    return -1;
}

static double ev_at(const evlog *l, const char *kind, const char *text)
{
    for (int i = 0; i < l->n; i++)
        if (!strcmp(l->kind[i], kind) && strstr(l->detail[i], text)) return l->t[i];
    return -1;
}

typedef struct {
    drl_drv d;
    fake f;
    drl_ctl ctl;
    drl_guard g;
    drl_field_cfg c;
    evlog ev;
    volatile sig_atomic_t stop;
} rig;

static void rig_init(rig *r)
{
    memset(r, 0, sizeof *r);
    r->d.ops = &fake_ops;
    r->d.self = &r->f;
    r->f.lost0 = r->f.lost1 = 1e9;
    r->f.stale0 = r->f.nan0 = 1e9;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_pivcfg rn, prot;
    drl_presets p;
    drl_thesis_gains(&rc, 1, &rn, &prot);
    drl_thesis_presets(&p);
    drl_err e;
    assert_int_equal(drl_ctl_init(&r->ctl, &rn, &prot, &p, DRL_LOGIC_SEC74, 0, &e), DRL_OK);
    drl_guard_cfg g;
    memset(&g, 0, sizeof g);
    g.feed = (drl_cmd_limit){0, 4600, 0};
    g.rpm = (drl_cmd_limit){0, 140, 0};
    g.nsens = 1;
    g.sens[0] = (drl_sensor_check){8, 0, 3, 0, 0};
    g.watchdog = 0.1;
    g.safe = DRL_SAFE_RAMP;
    g.ramp_rate = 2000;
    assert_int_equal(drl_guard_init(&r->g, &g, &e), DRL_OK);
    drl_field_cfg_default(&r->c);
    r->c.t_max = 4;
    r->c.rpm_set = 130;
    r->c.rearm_after = 0.5;
    r->c.finish = 3;
    r->c.on_event = on_ev;
    r->c.event_ctx = &r->ev;
    r->c.stop = &r->stop;
    r->f.stop = &r->stop;
}

static drl_field_result rig_run(rig *r)
{
    drl_field_result res;
    drl_err e;
    assert_int_equal(drl_field_run(&r->c, &r->d, &r->ctl, &r->g, &res, &e), DRL_OK);
    return res;
}

static void lost_connection_trips_retries_with_backoff_and_rearms_on_fresh_data(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->f.lost0 = 1.0;
    r->f.lost1 = 1.5;
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_GOAL);
    double lost = ev_at(&r->ev, "fault", "connection lost");
    double trip = ev_at(&r->ev, "interlock", "watchdog");
    /* the link answers connects but not reads until 1.5 s: reconnects
     * at 1.1 and 1.3 s fail at their first read, backing off 0.1, 0.2,
     * 0.4 s; the one at 1.7 s holds */
    double back = ev_last(&r->ev, "reconnect", "");
    double rearm = ev_at(&r->ev, "rearm", "");
    assert_true(fabs(lost - 1.0) < 1e-9);
    /* the watchdog: stale for more than 0.1 s, at the control period */
    assert_true(trip > lost + 0.1 - 1e-9 && trip <= lost + 0.12 + 1e-9);
    assert_true(fabs(back - 1.7) < 1e-9);
    assert_true(fabs(ev_at(&r->ev, "reconnect", "") - 1.1) < 1e-9);
    /* the first read after the reconnect is fresh: 0.5 s of it, then control */
    assert_true(fabs(rearm - (back + 0.5)) < 0.02 + 1e-9);
    assert_int_equal(res.reconnects, 3);
    assert_int_equal(res.lost, 3);
    /* nothing written while lost; the first command after the reconnect
     * is the safe ramp's, not the controller's */
    for (int i = 0; i < r->f.nw; i++) {
        assert_false(r->f.wt[i] > lost && r->f.wt[i] < back - 1e-9);
        if (r->f.wt[i] >= back - 1e-9 && r->f.wt[i] < rearm - 1e-9) {
            assert_int_equal(r->f.wctl[i], 0);
        }
    }
    test_free(r);
}

static void operator_stop_ramps_feed_to_zero_then_ends(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->c.t_max = 10;
    r->f.stop_at = 1.0;
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_OPERATOR);
    /* the flag rises during the read at 1.0 s: the next period sees it */
    double stop = ev_at(&r->ev, "stop", "operator");
    assert_true(fabs(stop - 1.02) < 1e-9);
    int n = r->f.nw;
    assert_true(r->f.wf[n - 1] == 0);
    for (int i = 1; i < n; i++)
        if (r->f.wt[i] >= stop) {
            assert_int_equal(r->f.wctl[i], 0);
            /* the ramp: down, at 2000 psi/s at most */
            assert_true(r->f.wf[i] <= r->f.wf[i - 1] + 1e-9);
            assert_true(r->f.wf[i] >= r->f.wf[i - 1] - 2000 * 0.02 - 1e-9);
        }
    assert_true(res.t_end < 1.0 + 3 + 1e-9);
    test_free(r);
}

static void a_link_that_connects_but_never_answers_gives_up(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->f.lost0 = 0.5;
    r->f.lost1 = 1e9;
    r->f.open_fail = 1; /* the first open refused, then a retry at 0.1 s */
    r->c.give_up = 1.0;
    r->c.t_max = 10;
    drl_field_result res = rig_run(r);
    /* every reconnect works, every read after it fails: the give-up
     * counts from the last answer, not the last connect */
    assert_int_equal(res.end, DRL_END_FAULT);
    assert_true(res.reconnects >= 2);
    /* the last answer at 0.48 s; 1 s on, in the period at 1.50 s, the run
     * gives up: its last whole period is 1.48 s */
    assert_true(fabs(res.t_end - 1.48) < 1e-9);
    test_free(r);
}

static void refused_connection_forever_ends_after_give_up(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->f.open_fail = 1000000;
    r->c.give_up = 1.0;
    r->c.t_max = 10;
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_FAULT);
    assert_non_null(strstr(res.why, "no connection for 1.0 s: refused"));
    assert_true(fabs(res.t_end - 1.0) < 1e-9);
    assert_int_equal(r->f.nw, 0);
    test_free(r);
}

static void nan_sensor_with_stop_on_trip_writes_the_safe_command_at_once(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->f.nan0 = 1.0;
    r->c.stop_on_trip = 1;
    r->c.t_max = 10;
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_INTERLOCK);
    double trip = ev_at(&r->ev, "interlock", "NaN");
    assert_true(fabs(trip - 1.0) < 1e-9);
    for (int i = 0; i < r->f.nw; i++)
        if (fabs(r->f.wt[i] - trip) < 1e-9) {
            assert_int_equal(r->f.wctl[i], 0);
        }
    assert_true(r->f.wf[r->f.nw - 1] == 0);
    test_free(r);
}

static void a_stopping_rule_fires_after_its_hold_time(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->c.t_max = 10;
    /* t >= 1 s, held 0.5 s */
    drl_rule *ru = &r->c.rules[r->c.nrules++];
    memset(ru, 0, sizeof *ru);
    ru->cond = (drl_cond){3, {DRL_RC_SIG, DRL_RC_CONST, DRL_RC_GE}, {0, 1.0, 0}};
    ru->hold = 0.5;
    ru->act = DRL_RULE_STOP;
    strcpy(ru->text, "t >= 1 s for 0.5 s: stop");
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_INTERLOCK);
    assert_true(fabs(ev_at(&r->ev, "stop", "rule") - 1.5) < 1e-9);
    assert_int_equal(res.rules_fired, 1);
    test_free(r);
}

static void no_fresh_data_from_the_start_trips_the_watchdog(void **st)
{
    (void)st;
    rig *r = test_malloc(sizeof *r);
    rig_init(r);
    r->f.stale0 = 0; /* reads answer, but never with new data */
    r->c.stop_on_trip = 1;
    drl_field_result res = rig_run(r);
    assert_int_equal(res.end, DRL_END_INTERLOCK);
    double trip = ev_at(&r->ev, "interlock", "since the start");
    assert_true(trip > 0.1 - 1e-9 && trip <= 0.12 + 1e-9);
    for (int i = 0; i < r->f.nw; i++) assert_true(r->f.wf[i] == 0);
    test_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(float32_word_orders_lay_out_bytes_as_named),
        cmocka_unit_test(every_type_and_order_round_trips_with_scale_and_offset),
        cmocka_unit_test(a_value_the_type_cannot_hold_is_clamped_and_said),
        cmocka_unit_test(modbus_config_errors_name_what_is_wrong),
        cmocka_unit_test(conditions_evaluate_and_bad_programs_are_refused),
        cmocka_unit_test(lost_connection_trips_retries_with_backoff_and_rearms_on_fresh_data),
        cmocka_unit_test(operator_stop_ramps_feed_to_zero_then_ends),
        cmocka_unit_test(a_link_that_connects_but_never_answers_gives_up),
        cmocka_unit_test(refused_connection_forever_ends_after_give_up),
        cmocka_unit_test(nan_sensor_with_stop_on_trip_writes_the_safe_command_at_once),
        cmocka_unit_test(a_stopping_rule_fires_after_its_hold_time),
        cmocka_unit_test(no_fresh_data_from_the_start_trips_the_watchdog),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
