/* test_meas.c - measured logs: mapping, resampling, missing values, the
 * located errors of bad input, and holes */
#define _GNU_SOURCE /* fopencookie: a stream that counts what is read */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>
#include <unistd.h>

#include "meas/drl_meas.h"

enum { S_T = 0, S_DEPTH = 1, S_FEED_CMD = 2, S_FEED = 3, S_RPM = 5 };

static drl_status read_text(const char *text, const drl_meas_opts *o,
                            drl_meas *m, drl_err *e)
{
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    assert_non_null(f);
    drl_status st = drl_meas_read_file(m, f, "log.csv", o, e);
    fclose(f);
    return st;
}

static void opts_feed(drl_meas_opts *o)
{
    drl_meas_opts_default(o);
    snprintf(o->index, sizeof o->index, "time");
    drl_err e;
    assert_int_equal(drl_meas_map(o, "FeedV", S_FEED, 460, -10, &e), DRL_OK);
    assert_int_equal(drl_meas_map(o, "rpm", S_RPM, 1, 0, &e), DRL_OK);
}

static void maps_columns_with_scale_and_offset_through_bom_crlf_and_quotes(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    o.skip = 2;
    const char *text = "\xEF\xBB\xBF" "logger 7, site B\r\n"
                       "channels: 3\r\n"
                       "\"time\",\"rpm\",note,\"FeedV\"\r\n"
                       "0.0,100,\"a, b\",1.0\r\n"
                       "0.5,101,x,2.0\r\n"
                       "1.0,102,,3.0\r\n";
    drl_meas m;
    drl_err e;
    drl_status s = read_text(text, &o, &m, &e);
    if (s) fail_msg("%s", e.msg);
    assert_int_equal(m.rows, 3);
    assert_int_equal(m.n, 3);
    assert_true(m.x0 == 0 && m.dx == 0.5);
    const float *f = drl_meas_series(&m, S_FEED), *r = drl_meas_series(&m, S_RPM);
    assert_non_null(f);
    assert_true(f[0] == 450 && f[1] == 910 && f[2] == 1370);
    assert_true(r[2] == 102);
    assert_null(drl_meas_series(&m, S_DEPTH));
    drl_meas_free(&m);
}

static void maps_wob_and_torque_on_a_depth_index_in_metres(void **st)
{
    (void)st;
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    snprintf(o.index, sizeof o.index, "MD");
    o.by_depth = 1;
    o.index_scale = 1 / 0.3048; /* m */
    drl_err e;
    assert_int_equal(drl_meas_map(&o, "WOB", DRL_MEAS_WOB, 1000, 0, &e), DRL_OK);
    assert_int_equal(drl_meas_map(&o, "TQ", DRL_MEAS_TORQUE, 737.56, 0, &e), DRL_OK);
    assert_int_not_equal(drl_meas_map(&o, "W2", DRL_MEAS_WOB, 1, 0, &e), DRL_OK);
    assert_int_not_equal(drl_meas_map(&o, "X", DRL_MEAS_NSIG, 1, 0, &e), DRL_OK);
    drl_meas m;
    drl_status s = read_text("MD,WOB,TQ\n0.3048,10,1\n0.6096,20,2\n", &o, &m, &e);
    if (s) fail_msg("%s", e.msg);
    assert_true(m.by_depth && m.n == 2);
    assert_true(fabs(m.x0 - 1) < 1e-9 && fabs(m.dx - 1) < 1e-9);
    const float *w = drl_meas_series(&m, DRL_MEAS_WOB), *q = drl_meas_series(&m, DRL_MEAS_TORQUE);
    assert_non_null(w);
    assert_non_null(q);
    assert_true(w[0] == 10000 && w[1] == 20000);
    assert_true(fabsf(q[1] - 1475.12f) < 0.01f);
    drl_meas_free(&m);
}

static void resamples_onto_the_model_step_by_linear_interpolation(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    o.step = 0.025;
    /* 10 Hz rows of a ramp: feed = 460 (t + 1) - 10 */
    char text[4096] = "time,FeedV,rpm\n";
    for (int i = 0; i <= 20; i++) {
        size_t l = strlen(text);
        snprintf(text + l, sizeof text - l, "%g,%g,%d\n", 0.1 * i, 0.1 * i + 1, 60);
    }
    drl_meas m;
    drl_err e;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_OK);
    assert_int_equal(m.n, 81); /* 0 .. 2 s in 25 ms */
    const float *f = drl_meas_series(&m, S_FEED);
    for (size_t k = 0; k < m.n; k++) {
        double t = 0.025 * (double)k;
        if (fabs(f[k] - (460 * (t + 1) - 10)) > 1e-3)
            fail_msg("sample %zu: %g, expected %g", k, f[k], 460 * (t + 1) - 10);
    }
    drl_meas_free(&m);
}

static void bridges_short_gaps_and_leaves_long_ones_missing(void **st)
{
    (void)st;
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    snprintf(o.index, sizeof o.index, "t");
    drl_err e;
    assert_int_equal(drl_meas_map(&o, "p", 7, 1, 0, &e), DRL_OK);
    o.max_gap = 2.5; /* samples 1 s apart: gaps up to 2.5 s are bridged */
    const char *text = "t,p\n0,10\n1,\n2,30\n3,NA\n4,NA\n5,NA\n6,70\n7,80\n";
    drl_meas m;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_OK);
    assert_int_equal(m.n, 8);
    assert_int_equal(m.missing, 4);
    const float *p = drl_meas_series(&m, 7);
    assert_true(p[0] == 10 && fabs(p[1] - 20) < 1e-6 && p[2] == 30);
    assert_true(isnan(p[3]) && isnan(p[4]) && isnan(p[5]));
    assert_true(p[6] == 70 && p[7] == 80);
    drl_meas_free(&m);
}

typedef struct {
    const char *name, *text, *msg;
} badcase;

static void bad_input_gets_an_error_that_names_the_place(void **st)
{
    (void)st;
    static const badcase cases[] = {
        {"ragged", "time,FeedV,rpm\n0,1,2\n1,2\n", "log.csv:3: expected 3 cells, as in the header, found 2"},
        {"non-numeric", "time,FeedV,rpm\n0,1,2\n1,x2,3\n", "log.csv:3:3: expected a number in column 'FeedV', found 'x2'"},
        {"missing header", "0,1,2\n1,2,3\n", "log.csv:1: expected a header row of column names, found numbers"},
        {"nan", "time,FeedV,rpm\n0,nan,2\n", "log.csv:2:3: column 'FeedV' holds 'nan'; a missing value is an empty cell or 'NA'"},
        {"inf", "time,FeedV,rpm\n0,1,-Inf\n", "log.csv:2:5: column 'rpm' holds '-Inf'"},
        {"backwards", "time,FeedV,rpm\n0,1,2\n1,1,2\n0.5,1,2\n", "log.csv:4:1: the time goes backwards (0.5 after 1 at line 3)"},
        {"repeats", "time,FeedV,rpm\n0,1,2\n1,1,2\n1,1,2\n", "log.csv:4:1: the time repeats (1 after 1 at line 3)"},
        {"empty", "", "log.csv: the log is empty (no header row)"},
        {"no column", "time,Feed,rpm\n0,1,2\n", "log.csv:1: no column 'FeedV' (mapped to feed) in the header"},
        {"no time", "t,FeedV,rpm\n0,1,2\n", "log.csv:1: no column 'time' for the time in the header"},
        {"too short", "time,FeedV,rpm\n0,1,2\n", "log.csv: 1 data row; a log needs at least 2"},
        {"header only", "time,FeedV,rpm\n", "log.csv: 0 data rows; a log needs at least 2"},
        {"bad time", "time,FeedV,rpm\n0,1,2\n,1,2\n", "log.csv:3:1: expected the time in column 'time', found ''"},
        {"quote", "time,FeedV,rpm\n0,\"1,2\n", "log.csv:2:3: a quote that does not close"},
        {"hex", "time,FeedV,rpm\n0,0x10,2\n", "log.csv:2:3: expected a number in column 'FeedV', found '0x10'"},
        {"duplicate", "time,FeedV,FeedV,rpm\n0,1,1,2\n", "log.csv:1:12: column 'FeedV' appears twice (also at column 6)"},
        {"cr only", "time,FeedV,rpm\r0,1,2\r1,1,2\r", "log.csv:1:15: a carriage return inside a line"},
        {"out of range", "time,FeedV,rpm\n0,1e300,2\n", "log.csv:2:3: 1e+300 in column 'FeedV' is out of range"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        drl_meas_opts o;
        opts_feed(&o);
        drl_meas m;
        drl_err e;
        drl_status s = read_text(cases[i].text, &o, &m, &e);
        if (s == DRL_OK) fail_msg("%s: accepted", cases[i].name);
        if (!strstr(e.msg, cases[i].msg))
            fail_msg("%s: '%s' lacks '%s'", cases[i].name, e.msg, cases[i].msg);
        /* nothing is left allocated */
        for (int c = 0; c < DRL_MEAS_MAXCH; c++) assert_null(m.v[c]);
    }
}

static void a_nul_byte_is_refused_with_its_place(void **st)
{
    (void)st;
    static const char text[] = "time,FeedV,rpm\n0,1,2\n1,2\0x,3\n";
    drl_meas_opts o;
    opts_feed(&o);
    FILE *f = fmemopen((void *)text, sizeof text - 1, "r");
    drl_meas m;
    drl_err e;
    assert_int_equal(drl_meas_read_file(&m, f, "log.csv", &o, &e), DRL_EPARSE);
    fclose(f);
    assert_true(strstr(e.msg, "log.csv:3:4: a NUL byte") != NULL);
}

/* a row "t,1,2" padded with blanks to n bytes before its line end */
static char *padded_log(size_t n, const char *eol)
{
    char *t = malloc(n + 64);
    assert_non_null(t);
    int h = sprintf(t, "time,FeedV,rpm\n0,1,2\n");
    size_t row = (size_t)h;
    memcpy(t + row, "1,1,2", 5);
    memset(t + row + 5, ' ', n - 5);
    strcpy(t + row + n, eol);
    return t;
}

static void a_line_past_the_limit_is_refused_with_its_line_number(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    drl_meas m;
    drl_err e;
    char *t = padded_log(70000, "\n");
    assert_int_equal(read_text(t, &o, &m, &e), DRL_EPARSE);
    if (!strstr(e.msg, "log.csv:3: a line longer than 65536 bytes"))
        fail_msg("%s", e.msg);
    free(t);
    /* the limit itself is a line, also before a CR */
    static const char *const eol[2] = {"\n", "\r\n"};
    for (int i = 0; i < 2; i++) {
        t = padded_log(65536, eol[i]);
        if (read_text(t, &o, &m, &e)) fail_msg("%d: %s", i, e.msg);
        assert_int_equal(m.rows, 2);
        drl_meas_free(&m);
        free(t);
    }
    t = padded_log(65537, "\n");
    assert_int_equal(read_text(t, &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "log.csv:3: a line longer than 65536 bytes"));
    free(t);
}

/* an endless line (a device, a sparse file): how much of it is read */
typedef struct {
    char fill;
    size_t left, pulled;
} endless;

static ssize_t endless_read(void *c, char *buf, size_t n)
{
    endless *z = c;
    if (n > z->left) n = z->left;
    memset(buf, z->fill, n);
    z->left -= n;
    z->pulled += n;
    return (ssize_t)n;
}

static void an_endless_line_is_read_in_bounded_pieces(void **st)
{
    (void)st;
    static const char fill[2] = {0, 'x'};
    for (int i = 0; i < 2; i++) {
        /* 64 MB with no newline: reading it whole once took the lot */
        endless z = {fill[i], (size_t)64 << 20, 0};
        cookie_io_functions_t io = {endless_read, NULL, NULL, NULL};
        FILE *f = fopencookie(&z, "r", io);
        assert_non_null(f);
        drl_meas_opts o;
        opts_feed(&o);
        drl_meas m;
        drl_err e;
        assert_int_equal(drl_meas_read_file(&m, f, "zero.csv", &o, &e), DRL_EPARSE);
        fclose(f);
        if (!strstr(e.msg, "zero.csv:1: a line longer than 65536 bytes"))
            fail_msg("%d: %s", i, e.msg);
        /* the line, a read-ahead chunk and stdio's buffer: no more */
        if (z.pulled > 4 * 65536)
            fail_msg("%d: %zu bytes read for one line", i, z.pulled);
    }
}

static void no_final_newline_crlf_and_an_empty_file_are_read_or_located(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    drl_meas m;
    drl_err e;
    static const char *const ok[2] = {"time,FeedV,rpm\n0,1,2\n1,2,3",
                                      "time,FeedV,rpm\r\n0,1,2\r\n1,2,3\r\n"};
    for (int i = 0; i < 2; i++) {
        if (read_text(ok[i], &o, &m, &e)) fail_msg("%d: %s", i, e.msg);
        assert_int_equal(m.rows, 2);
        const float *r = drl_meas_series(&m, S_RPM);
        assert_true(r[0] == 2 && r[1] == 3);
        drl_meas_free(&m);
    }
    char dir[] = "/tmp/drl-meas-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[64];
    snprintf(path, sizeof path, "%s/empty.csv", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fclose(f);
    assert_int_equal(drl_meas_read(&m, path, &o, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "the log is empty (no header row)"));
    unlink(path);
    rmdir(dir);
}

static void only_a_regular_file_is_read(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    drl_meas m;
    drl_err e;
    char dir[] = "/tmp/drl-meas-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char fifo[64];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    /* a FIFO with no writer once held the open for good: a hang fails */
    alarm(20);
    const char *const paths[3] = {"/dev/zero", fifo, dir};
    for (int i = 0; i < 3; i++) {
        assert_int_equal(drl_meas_read(&m, paths[i], &o, &e), DRL_EIO);
        if (!strstr(e.msg, "not a regular file")) fail_msg("%s: %s", paths[i], e.msg);
        for (int c = 0; c < DRL_MEAS_MAXCH; c++) assert_null(m.v[c]);
    }
    alarm(0);
    unlink(fifo);
    rmdir(dir);
}

static void epoch_time_stamps_keep_the_log_step(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    char text[4096] = "time,FeedV,rpm\n";
    for (int i = 0; i < 50; i++) {
        size_t l = strlen(text);
        snprintf(text + l, sizeof text - l, "%.4f,1,2\n", 1700000000.0 + 0.0025 * i);
    }
    drl_meas m;
    drl_err e;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_OK);
    assert_true(m.dx == 0.0025);
    assert_int_equal(m.n, 50);
    const float *f = drl_meas_series(&m, S_FEED);
    for (size_t k = 0; k < m.n; k++) assert_true(fabsf(f[k] - 450) < 1e-3);
    drl_meas_free(&m);
}

static void upsampling_bridges_the_rows_of_the_log(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    o.step = 0.0025; /* a 10 Hz log onto the model's 400 Hz */
    char text[4096] = "time,FeedV,rpm\n";
    for (int i = 0; i <= 20; i++) {
        size_t l = strlen(text);
        snprintf(text + l, sizeof text - l, "%g,1,2\n", 0.1 * i);
    }
    drl_meas m;
    drl_err e;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_OK);
    assert_int_equal(m.n, 801);
    const float *f = drl_meas_series(&m, S_FEED);
    for (size_t k = 0; k < m.n; k++)
        if (!isfinite(f[k])) fail_msg("sample %zu missing", k);
    drl_meas_free(&m);
}

static void a_missing_file_and_bad_mappings_are_refused(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    drl_meas m;
    drl_err e;
    assert_int_equal(drl_meas_read(&m, "/nonexistent/log.csv", &o, &e), DRL_EIO);
    assert_true(strstr(e.msg, "cannot read '/nonexistent/log.csv'") != NULL);
    assert_int_equal(drl_meas_map(&o, "again", S_FEED, 1, 0, &e), DRL_EINVAL);
    assert_true(strstr(e.msg, "'feed' is mapped twice") != NULL);
    assert_int_equal(drl_meas_map(&o, "z", S_DEPTH, 0, 0, &e), DRL_EINVAL);
}

static void a_long_log_is_bounded_by_its_limit(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    o.max_samples = 100;
    char *text = malloc(1 << 16);
    strcpy(text, "time,FeedV,rpm\n");
    for (int i = 0; i < 500; i++) {
        size_t l = strlen(text);
        snprintf(text + l, (1 << 16) - l, "%d,1,2\n", i);
    }
    drl_meas m;
    drl_err e;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_ENOMEM);
    assert_true(strstr(e.msg, "passes 100 samples") != NULL);
    free(text);
}

static void cuts_a_log_into_holes_and_leaves_out_the_cleaning_pass(void **st)
{
    (void)st;
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    snprintf(o.index, sizeof o.index, "t");
    drl_err e;
    assert_int_equal(drl_meas_map(&o, "d", S_DEPTH, 1, 0, &e), DRL_OK);
    /* hole 1: collar, drill to 10 ft, retract to 4 and return to 10
     * (cleaning), out; hole 2: drill to 6 ft, out; a 0.4 ft touch */
    static const double d[] = {0, 0, 1, 3, 5, 7, 9, 10, 7, 4, 7, 10, 5, 0,
                               0, 0.2, 2, 4, 6, 3, 0, 0, 0.4, 0.4, 0};
    char text[4096] = "t,d\n";
    int nd = (int)(sizeof d / sizeof d[0]);
    for (int i = 0; i < nd; i++) {
        size_t l = strlen(text);
        snprintf(text + l, sizeof text - l, "%d,%g\n", i, d[i]);
    }
    drl_meas m;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_OK);
    drl_hole h[4];
    int n = 0;
    assert_int_equal(drl_meas_holes(&m, 0.5, 1.0, h, 4, &n, &e), DRL_OK);
    assert_int_equal(n, 2);
    assert_int_equal(h[0].i0, 1);
    assert_int_equal(h[0].i1, 7); /* the first time at 10 ft */
    assert_true(h[0].d1 == 10);
    assert_int_equal(h[1].i0, 15);
    assert_int_equal(h[1].i1, 18);
    assert_true(h[1].d1 == 6);
    drl_meas_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(maps_columns_with_scale_and_offset_through_bom_crlf_and_quotes),
        cmocka_unit_test(maps_wob_and_torque_on_a_depth_index_in_metres),
        cmocka_unit_test(resamples_onto_the_model_step_by_linear_interpolation),
        cmocka_unit_test(bridges_short_gaps_and_leaves_long_ones_missing),
        cmocka_unit_test(bad_input_gets_an_error_that_names_the_place),
        cmocka_unit_test(a_nul_byte_is_refused_with_its_place),
        cmocka_unit_test(a_line_past_the_limit_is_refused_with_its_line_number),
        cmocka_unit_test(an_endless_line_is_read_in_bounded_pieces),
        cmocka_unit_test(no_final_newline_crlf_and_an_empty_file_are_read_or_located),
        cmocka_unit_test(only_a_regular_file_is_read),
        cmocka_unit_test(epoch_time_stamps_keep_the_log_step),
        cmocka_unit_test(upsampling_bridges_the_rows_of_the_log),
        cmocka_unit_test(a_missing_file_and_bad_mappings_are_refused),
        cmocka_unit_test(a_long_log_is_bounded_by_its_limit),
        cmocka_unit_test(cuts_a_log_into_holes_and_leaves_out_the_cleaning_pass),
    };
    return cmocka_run_group_tests_name("meas", tests, NULL, NULL);
}
