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
        {"subnormal step", "time,FeedV,rpm\n0,1,2\n1e-320,1,2\n", "log.csv: a step of 9.99989e-321 s is too small to resample on"},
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

/* a depth log as an MWD logger writes it, in a few rows */
static void opts_mwd(drl_meas_opts *o)
{
    drl_meas_opts_default(o);
    snprintf(o->index, sizeof o->index, "Depth");
    o->by_depth = 1;
    drl_err e;
    assert_int_equal(drl_meas_map(o, "WOB", DRL_MEAS_WOB, 1000, 0, &e), DRL_OK);
    assert_int_equal(drl_meas_map(o, "RPM", S_RPM, 1, 0, &e), DRL_OK);
}

static void blank_and_unmapped_header_cells_are_ignored(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_mwd(&o);
    /* an unnamed first column (a pandas index), two blank trailing ones,
     * an unmapped name twice */
    const char *text = ",Depth,WOB,x,RPM,x,,\n"
                       "0,1,2,a,60,b,,\n"
                       "1,2,3,a,61,b,,\n";
    drl_meas m;
    drl_err e;
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(m.ignored_columns, 5);
    assert_int_equal(m.n, 2);
    assert_true(m.jitter == 0 && m.row_step == 1);
    assert_true(drl_meas_series(&m, DRL_MEAS_WOB)[1] == 3000);
    drl_meas_free(&m);
    /* rows short of the header's blank trailing cells, or with empty
     * cells past it, as spreadsheets write them; text past it is ragged */
    if (read_text("Depth,WOB,RPM,,\n1,2,3\n2,3,4,,,,\n3,4,5,,\n", &o, &m, &e))
        fail_msg("%s", e.msg);
    assert_int_equal(m.n, 3);
    assert_true(drl_meas_series(&m, S_RPM)[2] == 5);
    drl_meas_free(&m);
    assert_int_equal(read_text("Depth,WOB,RPM,,\n1,2,3\n2,3,4,,,x\n", &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "log.csv:3: expected 5 cells, as in the header, found 6"));
    assert_int_equal(read_text("Depth,WOB,,RPM\n1,2\n", &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "log.csv:2: expected 4 cells"));
    /* but a mapped name or the index twice is an error naming both */
    static const char *const bad[2] = {",Depth,WOB,RPM,WOB\n0,1,2,3,4\n1,2,3,4,5\n",
                                       "Depth,WOB,RPM,,Depth\n0,1,2,,3\n"};
    static const char *const msg[2] = {"log.csv:1:16: column 'WOB' appears twice (also at column 8)",
                                       "log.csv:1:16: column 'Depth' appears twice (also at column 1)"};
    for (int i = 0; i < 2; i++) {
        assert_int_not_equal(read_text(bad[i], &o, &m, &e), DRL_OK);
        if (!strstr(e.msg, msg[i])) fail_msg("'%s' lacks '%s'", e.msg, msg[i]);
    }
}

static void a_depth_log_keeps_only_new_footage(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_mwd(&o);
    /* drilled to 3, pulled back to 1.5, reamed down, repeated 3, on to 5 */
    const char *text = "Depth,WOB,RPM\n1,1,60\n2,2,60\n3,3,60\n1.5,9,60\n2.5,9,60\n"
                       "3,9,60\n4,4,60\n5,5,60\n";
    drl_meas m;
    drl_err e;
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(m.rows, 8);
    assert_int_equal(m.dropped_repeat, 3);
    assert_int_equal(m.dropped_where, 0);
    assert_int_equal(m.n, 5);
    assert_true(m.jitter == 0); /* the steps of the rows kept */
    const float *w = drl_meas_series(&m, DRL_MEAS_WOB);
    for (int i = 0; i < 5; i++) assert_true(w[i] == 1000.0f * (float)(i + 1));
    drl_meas_free(&m);
    o.repeats = DRL_MEAS_REPEATS_ERROR;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "log.csv:5:1: the depth goes backwards (1.5 after 3 at line 4)"));
    /* a time log's repeat is an error whatever the policy */
    drl_meas_opts t;
    opts_feed(&t);
    assert_int_equal(read_text("time,FeedV,rpm\n0,1,2\n1,1,2\n1,1,2\n", &t, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "the time repeats"));
    /* fewer than 2 rows of footage */
    o.repeats = DRL_MEAS_REPEATS_DEEPEST;
    assert_int_equal(read_text("Depth,WOB,RPM\n3,1,60\n2,1,60\n1,1,60\n", &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "1 data row extends the hole (2 repeat or go back up the depth)"));
}

/* rpm > 10 rpm (canonical rev/s: the core's rpm times 1/60) */
static void where_rpm_above(drl_meas_opts *o, double rpm)
{
    drl_meas_where *w = &o->where;
    w->n = 0;
    w->op[w->n] = DRL_MW_SIG, w->k[w->n++] = S_RPM;
    w->op[w->n] = DRL_MW_NUM, w->k[w->n++] = rpm;
    w->op[w->n] = DRL_MW_GT, w->k[w->n++] = 0;
}

static void where_drops_rows_and_interpolation_does_not_bridge_them(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_mwd(&o);
    where_rpm_above(&o, 10);
    /* off bottom at 3 and 4 ft (rpm 0), and a missing rpm at 6 ft */
    const char *text = "Depth,WOB,RPM\n1,1,60\n2,2,60\n3,0,0\n4,0,0\n5,5,60\n6,6,\n"
                       "7,7,60\n";
    drl_meas m;
    drl_err e;
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    assert_int_equal(m.dropped_where, 3);
    assert_int_equal(m.n, 7);
    const float *w = drl_meas_series(&m, DRL_MEAS_WOB);
    assert_true(w[0] == 1000 && w[1] == 2000 && w[4] == 5000 && w[6] == 7000);
    assert_true(isnan(w[2]) && isnan(w[3]) && isnan(w[5]));
    drl_meas_free(&m);
    /* resampled finer: no sample between a kept and a dropped row is
     * made up */
    o.step = 0.25;
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    w = drl_meas_series(&m, DRL_MEAS_WOB);
    assert_int_equal(m.n, 25);
    assert_true(fabsf(w[1] - 1250) < 1e-3);        /* 1.25 ft: bridged */
    for (int k = 5; k <= 12; k++) assert_true(isnan(w[k])); /* 2.25 .. 4 */
    assert_true(w[16] == 5000);
    for (int k = 17; k <= 23; k++) assert_true(isnan(w[k])); /* 5.25 .. 6.75 */
    assert_true(w[24] == 7000);
    drl_meas_free(&m);
    /* every row dropped, a signal not mapped, a malformed program */
    o.step = 0;
    where_rpm_above(&o, 1000);
    assert_int_equal(read_text(text, &o, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "where: drops every row (7)"));
    o.where.k[0] = S_FEED;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "where: signal 'feed' is not mapped"));
    o.where.n = 2;
    o.where.k[0] = S_RPM;
    assert_int_equal(read_text(text, &o, &m, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "does not leave one value"));
}

static void where_programs_treat_a_missing_value_as_false(void **st)
{
    (void)st;
    double sig[DRL_MEAS_NSIG];
    for (int i = 0; i < DRL_MEAS_NSIG; i++) sig[i] = NAN;
    sig[S_RPM] = 60;
    sig[DRL_MEAS_WOB] = 500;
    /* (rpm > 10 and wob > 1000) or not (feed < 1): feed is missing */
    drl_meas_where w = {0};
    static const struct { int op; double k; } prog[] = {
        {DRL_MW_SIG, S_RPM}, {DRL_MW_NUM, 10}, {DRL_MW_GT, 0},
        {DRL_MW_SIG, DRL_MEAS_WOB}, {DRL_MW_NUM, 1000}, {DRL_MW_GT, 0},
        {DRL_MW_AND, 0}, {DRL_MW_SIG, S_FEED}, {DRL_MW_NUM, 1}, {DRL_MW_LT, 0},
        {DRL_MW_NOT, 0}, {DRL_MW_OR, 0}};
    for (size_t i = 0; i < sizeof prog / sizeof *prog; i++) {
        w.op[w.n] = (unsigned char)prog[i].op;
        w.k[w.n++] = prog[i].k;
    }
    /* false or not (unknown): unknown, so not kept */
    assert_true(isnan(drl_meas_where_eval(&w, sig)));
    sig[DRL_MEAS_WOB] = 2000; /* true or unknown: true */
    assert_true(drl_meas_where_eval(&w, sig) == 1);
    sig[S_FEED] = 0; /* false or not (feed < 1): false */
    sig[DRL_MEAS_WOB] = 500;
    assert_true(drl_meas_where_eval(&w, sig) == 0);
    sig[S_FEED] = 5;
    assert_true(drl_meas_where_eval(&w, sig) == 1);
    /* unknown and false is false; a missing value is unknown in != too */
    w.n = 0;
    w.op[w.n] = DRL_MW_SIG, w.k[w.n++] = DRL_MEAS_TORQUE;
    w.op[w.n] = DRL_MW_NUM, w.k[w.n++] = 0;
    w.op[w.n] = DRL_MW_NE, w.k[w.n++] = 0;
    assert_true(isnan(drl_meas_where_eval(&w, sig)));
    w.op[w.n] = DRL_MW_NUM, w.k[w.n++] = 0;
    w.op[w.n] = DRL_MW_AND, w.k[w.n++] = 0;
    assert_true(drl_meas_where_eval(&w, sig) == 0);
}

static void iso_8601_time_stamps_are_read_as_utc_seconds(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    /* 2021-03-04T12:34:56Z is 1614861296 s; the same instant four ways */
    const char *text = "time,FeedV,rpm\n"
                       "2021-03-04T12:34:56Z,1,60\n"
                       "2021-03-04 12:34:57,1,60\n"
                       "2021-03-04T13:34:58.000+01:00,1,60\n"
                       "2021-03-04T07:04:59,5-0530,1,60\n";
    drl_meas m;
    drl_err e;
    /* the last row's offset has a comma in it: a quoted cell is right */
    assert_int_equal(read_text(text, &o, &m, &e), DRL_EPARSE);
    text = "time,FeedV,rpm\n"
           "2021-03-04T12:34:56Z,1,60\n"
           "2021-03-04 12:34:57,1,60\n"
           "2021-03-04T13:34:58.000+01:00,1,60\n"
           "\"2021-03-04T07:04:59,5-0530\",1,60\n"
           "2021-03-04T12:35:00.5z,1,60\n";
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    assert_true(m.x0 == 1614861296.0);
    assert_true(m.dx == 1);
    assert_int_equal(m.n, 5);
    assert_true(m.jitter > 0.1 && m.jitter < 0.2); /* steps 1 1 1.5 0.5 */
    drl_meas_free(&m);
    /* leap day, and the epoch itself */
    if (read_text("time,FeedV,rpm\n2024-02-29T00:00:00Z,1,1\n2024-02-29T00:00:01Z,1,1\n",
                  &o, &m, &e))
        fail_msg("%s", e.msg);
    assert_true(m.x0 == 1709164800.0);
    drl_meas_free(&m);
    if (read_text("time,FeedV,rpm\n1970-01-01T00:00Z,1,1\n1970-01-01T00:01Z,1,1\n", &o, &m, &e))
        fail_msg("%s", e.msg);
    assert_true(m.x0 == 0 && m.dx == 60);
    drl_meas_free(&m);
    static const badcase bad[] = {
        {"month", "time,FeedV,rpm\n2021-13-04T00:00:00Z,1,1\n", "log.csv:2:1: '2021-13-04T00:00:00Z' in column 'time' is not an ISO 8601 time: no month 0 or past 12"},
        {"day", "time,FeedV,rpm\n2023-02-29 00:00:00,1,1\n", "no such day in that month"},
        {"hour", "time,FeedV,rpm\n2023-02-28 24:00:00,1,1\n", "hours run to 23"},
        {"zone", "time,FeedV,rpm\n2023-02-28 10:00:00 CET,1,1\n", "text after the time"},
        {"offset", "time,FeedV,rpm\n2023-02-28 10:00:00+1,1,1\n", "an offset from UTC is"},
        {"no time", "time,FeedV,rpm\n2023-02-28,1,1\n", "the date is followed by T"},
        {"fraction", "time,FeedV,rpm\n2023-02-28T10:00:00.Z,1,1\n", "no digits after it"},
        {"not a date", "time,FeedV,rpm\n12:00:00,1,1\n", "log.csv:2:1: expected the time in column 'time', found '12:00:00'"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_not_equal(read_text(bad[i].text, &o, &m, &e), DRL_OK);
        if (!strstr(e.msg, bad[i].msg)) fail_msg("%s: '%s' lacks '%s'", bad[i].name, e.msg, bad[i].msg);
    }
    /* a depth index takes numbers only */
    drl_meas_opts d;
    opts_mwd(&d);
    assert_int_equal(read_text("Depth,WOB,RPM\n2021-03-04T12:34:56Z,1,1\n", &d, &m, &e), DRL_EPARSE);
    assert_non_null(strstr(e.msg, "expected the depth in column 'Depth'"));
}

static void the_grid_step_is_the_median_of_the_first_rows(void **st)
{
    (void)st;
    drl_meas_opts o;
    opts_feed(&o);
    /* a first step of 0.3 s, then 0.1 s with jitter of +-0.01 s */
    char text[8192] = "time,FeedV,rpm\n0,1,2\n0.3,1,2\n";
    double t = 0.3;
    for (int i = 0; i < 200; i++) {
        t += 0.1 + (i % 2 ? 0.01 : -0.01);
        size_t l = strlen(text);
        snprintf(text + l, sizeof text - l, "%.3f,1,2\n", t);
    }
    drl_meas m;
    drl_err e;
    if (read_text(text, &o, &m, &e)) fail_msg("%s", e.msg);
    /* the median of 0.3, 0.09, 0.11, ...: 0.1 to rounding, not 0.3 */
    assert_true(fabs(m.dx - 0.1) < 0.011);
    assert_true(fabs(m.row_step - m.dx) < 1e-12);
    assert_true(fabs(m.jitter - 0.01) < 2e-3);
    assert_int_equal(m.n, (size_t)floor(t / m.dx + 1e-3) + 1);
    const float *f = drl_meas_series(&m, S_FEED);
    for (size_t k = 0; k < m.n; k++)
        if (!(fabsf(f[k] - 450) < 1e-3)) fail_msg("sample %zu: %g", k, f[k]);
    drl_meas_free(&m);
    /* a log shorter than the rows held reads the same */
    if (read_text("time,FeedV,rpm\n0,1,2\n1,1,2\n1.5,1,2\n2,1,2\n", &o, &m, &e))
        fail_msg("%s", e.msg);
    assert_true(m.dx == 0.5 && m.n == 5);
    drl_meas_free(&m);
}

static void the_header_reader_follows_the_data_reader_s_rules(void **st)
{
    (void)st;
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    o.skip = 1;
    o.sep = ';';
    const char *text = "\xEF\xBB\xBFlogger 7\r\n\r\n\"t\" ; depth;;feed\r\n0;1;;2\r\n";
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    drl_meas_header h;
    drl_err e;
    if (drl_meas_header_file(&h, f, "log.csv", &o, &e)) fail_msg("%s", e.msg);
    fclose(f);
    assert_int_equal(h.n, 4);
    assert_int_equal(h.line, 3);
    assert_string_equal(h.name[0], "t");
    assert_string_equal(h.name[1], "depth");
    assert_string_equal(h.name[2], "");
    assert_string_equal(h.name[3], "feed");
    drl_meas_header_free(&h);
    f = fmemopen((void *)"1;2;3\n", 6, "r");
    o.skip = 0;
    assert_int_equal(drl_meas_header_file(&h, f, "log.csv", &o, &e), DRL_EPARSE);
    fclose(f);
    assert_non_null(strstr(e.msg, "log.csv:1: expected a header row"));
    assert_null(h.name);
    assert_int_equal(drl_meas_read_header(&h, "/nonexistent/x.csv", &o, &e), DRL_EIO);
}

/* a window is a view of the samples in its span, by the log's time or by
 * its depth channel; an empty, reversed or outside span is refused with
 * the log's own span in the message */
static void a_window_views_the_samples_in_its_span(void **st)
{
    (void)st;
    drl_meas m;
    memset(&m, 0, sizeof m);
    float t[101], d[101];
    m.n = 101;
    m.x0 = 10;
    m.dx = 0.5;   /* 10 s .. 60 s */
    m.nch = 2;
    m.signal[0] = S_FEED;
    m.signal[1] = S_DEPTH;
    m.v[0] = t;
    m.v[1] = d;
    for (int k = 0; k < 101; k++) {
        t[k] = (float)k;
        /* the bit goes down, pulls back at sample 60 and returns */
        d[k] = (float)(k < 60 ? 0.1 * k : (k < 70 ? 6 - 0.1 * (k - 60) : 5 + 0.1 * (k - 70)));
    }
    drl_meas v;
    drl_err e;
    assert_int_equal(drl_meas_window(&m, 0, 20, 30, &v, &e), DRL_OK);
    assert_int_equal(v.n, 21);
    assert_true(v.x0 == 20 && v.v[0][0] == 20 && v.v[0][20] == 40);
    assert_int_equal(drl_meas_window(&m, 0, 20.2, 30.2, &v, &e), DRL_OK);
    assert_true(v.x0 == 20.5 && v.n == 20);
    assert_int_equal(drl_meas_window(&m, 0, 0, 1000, &v, &e), DRL_OK);
    assert_int_equal(v.n, 101);
    /* by depth: from the first sample at 2 ft to the last before 5.5 ft is
     * first passed (the pull-back's samples inside) */
    assert_int_equal(drl_meas_window(&m, 1, 2, 5.5, &v, &e), DRL_OK);
    assert_true(v.v[1][0] >= 2 - 1e-6 && v.v[0][0] == 20);
    assert_int_equal(v.n, 56 - 20);
    assert_int_equal(drl_meas_window(&m, 0, 30, 20, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "empty or reversed"));
    assert_int_equal(drl_meas_window(&m, 0, 70, 80, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "lies outside the log's 10 s .. 60 s"));
    assert_int_equal(drl_meas_window(&m, 1, 20, 30, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "outside the log's 0 ft .. 8 ft"));
    assert_int_equal(drl_meas_window(&m, 0, 20.1, 20.3, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "holds no sample"));
    m.nch = 1;
    assert_int_equal(drl_meas_window(&m, 1, 2, 3, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "no depth channel"));
    m.by_depth = 1;
    assert_int_equal(drl_meas_window(&m, 0, 2, 3, &v, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "give its window by depth"));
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
        cmocka_unit_test(blank_and_unmapped_header_cells_are_ignored),
        cmocka_unit_test(a_depth_log_keeps_only_new_footage),
        cmocka_unit_test(where_drops_rows_and_interpolation_does_not_bridge_them),
        cmocka_unit_test(where_programs_treat_a_missing_value_as_false),
        cmocka_unit_test(iso_8601_time_stamps_are_read_as_utc_seconds),
        cmocka_unit_test(the_grid_step_is_the_median_of_the_first_rows),
        cmocka_unit_test(the_header_reader_follows_the_data_reader_s_rules),
        cmocka_unit_test(a_window_views_the_samples_in_its_span),
    };
    return cmocka_run_group_tests_name("meas", tests, NULL, NULL);
}
