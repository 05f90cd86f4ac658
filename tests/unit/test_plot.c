/* test_plot.c - a figure's gnuplot script: one data block per series,
 * long series thinned without losing their peaks, bands and marks
 * written, bad figures refused; and the pipe to gnuplot: missing,
 * failing and working */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "plot/drl_plot.h"

static char *script(const drl_plot *p, drl_status *st)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    drl_err e;
    *st = drl_plot_script(p, DRL_PLOT_SVG, "out.svg", f, &e);
    fclose(f);
    /* a copy: gcc 12 takes open_memstream's buffer for a local */
    char *s = malloc(len + 1);
    memcpy(s, buf, len + 1);
    free(buf);
    return s;
}

static int count(const char *s, const char *w)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, w)); p += strlen(w)) n++;
    return n;
}

static void each_series_is_a_data_block_and_bands_and_marks_are_drawn(void **st)
{
    (void)st;
    static double x[3] = {0, 1, 2}, y1[3] = {1, 2, 3}, y2[3] = {3, 2, 1};
    drl_plot p;
    drl_plot_init(&p);
    snprintf(p.title, sizeof p.title, "a \"quoted\" title");
    int a = drl_plot_panel_add(&p, "feed (psi)"), b = drl_plot_panel_add(&p, "rn");
    drl_plot_series_add(&p, a, "one", x, y1, 3, 1);
    drl_plot_series_add(&p, a, "two", x, y2, 3, 1);
    drl_plot_series_add(&p, b, "three", x, y1, 3, 1);
    p.nband = 2;
    p.band[0].lo = 0; p.band[0].hi = 1; strcpy(p.band[0].label, "Sandy Shale");
    p.band[1].lo = 1; p.band[1].hi = 5; strcpy(p.band[1].label, "Lawson Shale");
    p.nmark = 1;
    p.mark[0].x = 1.5;
    strcpy(p.mark[0].label, "rise");
    drl_status r;
    char *s = script(&p, &r);
    assert_int_equal(r, DRL_OK);
    assert_int_equal(count(s, " << EOD\n"), 3);
    assert_int_equal(count(s, "set multiplot layout 2,1"), 1);
    /* bands on both panels, cut to the data (the second ends at 2) */
    assert_int_equal(count(s, "set object 1 rect from 0, graph 0 to 1,"), 2);
    assert_int_equal(count(s, "set object 2 rect from 1, graph 0 to 2,"), 2);
    assert_non_null(strstr(s, "\"Lawson Shale\""));
    assert_int_equal(count(s, "set arrow 1 from 1.5, graph 0"), 1);
    assert_non_null(strstr(s, "\"a \\\"quoted\\\" title\""));
    free(s);
}

static void long_series_are_thinned_and_keep_their_peaks(void **st)
{
    (void)st;
    size_t n = 200000;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; i++) {
        x[i] = (double)i;
        y[i] = sin((double)i * 1e-3);
    }
    y[123457] = 17.25;  /* a spike */
    y[54321] = -9.5;
    drl_plot p;
    drl_plot_init(&p);
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "s", x, y, n, 1);
    p.max_points = 1000;
    drl_status r;
    char *s = script(&p, &r);
    assert_int_equal(r, DRL_OK);
    const char *d = strstr(s, "$d1 << EOD\n");
    assert_non_null(d);
    int lines = 0;
    for (const char *q = d + strlen("$d1 << EOD\n"); *q && strncmp(q, "EOD\n", 4); q++)
        lines += *q == '\n';
    assert_true(lines <= 1002 && lines >= 900);
    assert_non_null(strstr(s, "123457 17.25\n"));
    assert_non_null(strstr(s, "54321 -9.5\n"));
    free(s);
    free(x);
    free(y);
}

static void bad_figures_are_refused(void **st)
{
    (void)st;
    drl_plot p;
    drl_status r;
    drl_plot_init(&p);
    free(script(&p, &r));
    assert_int_equal(r, DRL_EINVAL);  /* nothing to draw */
    static double x[2] = {1, 2}, y[2] = {NAN, NAN}, z[2] = {0, 1};
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "nan", x, y, 2, 1);
    free(script(&p, &r));
    assert_int_equal(r, DRL_EINVAL);  /* no finite point */
    drl_plot_init(&p);
    int k = drl_plot_panel_add(&p, "y");
    drl_plot_series_add(&p, k, "z", x, z, 2, 1);
    p.panel[k].logy = 1;
    free(script(&p, &r));
    assert_int_equal(r, DRL_EINVAL);  /* zero on a log axis */
    drl_plot_init(&p);
    drl_plot_panel_add(&p, "empty");
    free(script(&p, &r));
    assert_int_equal(r, DRL_EINVAL);  /* a panel without series */
}

static void the_pipe_to_gnuplot_tells_missing_failing_and_working(void **st)
{
    (void)st;
    char msg[600];
    const char ok[] = "set terminal dumb\nset output '/dev/null'\nplot sin(x)\n";
    assert_int_equal(drl_gnuplot("/nonexistent/gnuplot", ok, sizeof ok - 1, msg,
                                 sizeof msg), 1);
    assert_non_null(strstr(msg, "/nonexistent/gnuplot"));
    /* a program that reads nothing and fails: no SIGPIPE, an error */
    assert_int_equal(drl_gnuplot("false", ok, sizeof ok - 1, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "gnuplot failed"));
    assert_int_equal(drl_gnuplot("gnuplot", ok, sizeof ok - 1, msg, sizeof msg), 0);
    const char bad[] = "set terminal dumb\nset output '/dev/null'\nplot $nothing\n";
    assert_int_equal(drl_gnuplot("gnuplot", bad, sizeof bad - 1, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "gnuplot failed: "));
    assert_non_null(strstr(msg, "nothing"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_series_is_a_data_block_and_bands_and_marks_are_drawn),
        cmocka_unit_test(long_series_are_thinned_and_keep_their_peaks),
        cmocka_unit_test(bad_figures_are_refused),
        cmocka_unit_test(the_pipe_to_gnuplot_tells_missing_failing_and_working),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
