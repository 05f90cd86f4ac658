/* test_plot.c - a figure's gnuplot script: one data block per series,
 * long series thinned without losing their peaks, bands and marks
 * written, bad figures refused, hostile text made inert (and proved so
 * by a real gnuplot); and the pipe to gnuplot: missing, failing,
 * working, its image kept, a full image reported */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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
    assert_int_equal(drl_plot_mark_add(&p, 0, 1.5, NAN, 0, 0, "rise"), 0);
    drl_status r;
    char *s = script(&p, &r);
    assert_int_equal(r, DRL_OK);
    assert_int_equal(count(s, " << EOD\n"), 3);
    assert_int_equal(count(s, "\nset multiplot\n"), 1);
    assert_int_equal(count(s, "set tmargin at screen"), 2);
    /* bands on both panels, cut to the data (the second ends at 2) */
    assert_int_equal(count(s, "set object 1 rect from 0, graph 0 to 1,"), 2);
    assert_int_equal(count(s, "set object 2 rect from 1, graph 0 to 2,"), 2);
    assert_non_null(strstr(s, "'Lawson Shale'"));
    /* the boundary on both panels, the mark on its own */
    assert_int_equal(count(s, "from 1, graph 0 to 1, graph 1 nohead lw 0.8"), 2);
    assert_int_equal(count(s, "from 1.5, graph 0 to 1.5, graph 1 nohead dt 3"), 1);
    assert_int_equal(count(s, "keyentry with lines dt 3 lw 1.2 lc rgb \"#303030\" title 'rise'"), 1);
    assert_non_null(strstr(s, "'a \"quoted\" title'"));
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

/* a script's terminal line, and its whole text, for a format */
static char *script_as(const drl_plot *p, drl_plot_format fmt)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    drl_err e;
    assert_int_equal(drl_plot_script(p, fmt, NULL, f, &e), DRL_OK);
    fclose(f);
    char *s = malloc(len + 1);
    memcpy(s, buf, len + 1);
    free(buf);
    return s;
}

/* the value after key in s ("set tmargin at screen" -> 0.87...) */
static double after(const char *s, const char *key)
{
    const char *p = strstr(s, key);
    assert_non_null(p);
    return strtod(p + strlen(key), NULL);
}

/* a log by depth: tracks side by side (their left margins apart, one top
 * and bottom), the depth range reversed so depth grows down the page,
 * each track's values on its top axis (a log scale where asked), the
 * layers across every track with a line at each top and their names
 * once, right of the last track; marks and reference lines refused */
static void depth_tracks_run_down_the_page_side_by_side(void **st)
{
    (void)st;
    static double d[4] = {10, 20, 30, 40}, r[4] = {50, 80, 20, 40}, w[4] = {1000, 1200, 900, 1100};
    drl_plot p;
    drl_plot_init(&p);
    p.tracks = 1;
    snprintf(p.xlabel, sizeof p.xlabel, "depth (ft)");
    int a = drl_plot_panel_add(&p, "ROP (ft/hr)"), b = drl_plot_panel_add(&p, "feed W (psi)");
    p.panel[a].logy = 1;
    drl_plot_series_add(&p, a, "log", d, r, 4, 1);
    drl_plot_series_add(&p, b, "log", d, w, 4, 1);
    p.nband = 2;
    p.band[0].lo = 10; p.band[0].hi = 25; strcpy(p.band[0].label, "Sandy Shale");
    p.band[1].lo = 25; p.band[1].hi = 40; strcpy(p.band[1].label, "Lawson Shale");
    drl_status rs;
    char *s = script(&p, &rs);
    assert_int_equal(rs, DRL_OK);
    assert_non_null(strstr(s, "set yrange [40:10]\n"));
    assert_int_equal(count(s, "using 2:1 axes x2y1"), 2);
    assert_int_equal(count(s, "\nset logscale x2\n"), 1);
    assert_int_equal(count(s, "\nunset logscale x2\n"), 1);
    /* two tracks: left margins apart, top and bottom shared */
    const char *l1 = strstr(s, "set lmargin at screen "), *l2 = strstr(l1 + 1, "set lmargin at screen ");
    assert_non_null(l2);
    assert_true(after(l2, "set lmargin at screen ") > after(l1, "set rmargin at screen "));
    assert_true(after(l1, "set tmargin at screen ") == after(l2, "set tmargin at screen "));
    /* the layers: a fill each on each track, a line at the inner top */
    assert_int_equal(count(s, "rect from graph 0, first 10 to graph 1, first 25"), 2);
    assert_int_equal(count(s, "from graph 0, first 25 to graph 1, first 25 nohead"), 2);
    assert_int_equal(count(s, "'Sandy Shale' at screen"), 1);
    assert_int_equal(count(s, "'Lawson Shale' at screen"), 1);
    assert_int_equal(count(s, "set ylabel 'depth (ft)'"), 1);
    free(s);
    assert_int_equal(drl_plot_mark_add(&p, 0, 20, NAN, 0, 0, "m"), 0);
    s = script(&p, &rs);
    assert_int_equal(rs, DRL_EINVAL);
    free(s);
    p.nmark = 0;
    drl_plot_hline_add(&p, 1, 1000, DRL_REF_SET, "set");
    s = script(&p, &rs);
    assert_int_equal(rs, DRL_EINVAL);
    free(s);
}

static void the_key_sits_above_its_panel_never_on_the_data(void **st)
{
    (void)st;
    static double x[3] = {0, 1, 2}, y[3] = {1, 3, 2};
    drl_plot p;
    drl_plot_init(&p);
    int k = drl_plot_panel_add(&p, "prot (psi)");
    drl_plot_series_add(&p, k, "tuned", x, y, 3, 1);
    drl_plot_series_add(&p, k, "untuned", x, y, 3, 1);
    char *s = script_as(&p, DRL_PLOT_SVG);
    double top = after(s, "set tmargin at screen ");
    const char *kl = strstr(s, "set key at screen ");
    assert_non_null(kl);
    double kx = strtod(kl + strlen("set key at screen "), NULL);
    double ky = after(kl, ", screen ");
    /* above the plot's top border, from its left edge */
    assert_true(ky > top);
    assert_true(fabs(kx - after(s, "set lmargin at screen ")) < 1e-9);
    assert_non_null(strstr(kl, "horizontal"));
    free(s);
    /* in the right margin: the plot ends before the key starts */
    p.key = DRL_KEY_RIGHT;
    s = script_as(&p, DRL_PLOT_SVG);
    double right = after(s, "set rmargin at screen ");
    kl = strstr(s, "set key at screen ");
    assert_non_null(kl);
    assert_true(strtod(kl + strlen("set key at screen "), NULL) > right);
    free(s);
    p.key = DRL_KEY_NONE;
    s = script_as(&p, DRL_PLOT_SVG);
    assert_non_null(strstr(s, "unset key\n"));
    free(s);
}

static void the_best_key_takes_an_empty_corner_or_goes_above(void **st)
{
    (void)st;
    /* a rise from the bottom left to the top right leaves the top left
     * and bottom right empty: top left comes first of those */
    double x[200], y[200], flat[200];
    for (int i = 0; i < 200; i++) {
        x[i] = i;
        y[i] = i < 100 ? 0 : 1;
        flat[i] = (i % 2) ? 0 : 1; /* a band of noise fills every corner */
    }
    drl_plot p;
    drl_plot_init(&p);
    p.key = DRL_KEY_BEST;
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "step", x, y, 200, 1);
    char *s = script_as(&p, DRL_PLOT_SVG);
    assert_non_null(strstr(s, "set key inside top left"));
    free(s);
    drl_plot_init(&p);
    p.key = DRL_KEY_BEST;
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "noise", x, flat, 200, 1);
    s = script_as(&p, DRL_PLOT_SVG);
    assert_null(strstr(s, "set key inside"));
    assert_non_null(strstr(s, "set key at screen"));
    free(s);
}

/* the fill of each band, in order, from the first panel's rectangles */
static int fills(const char *s, char out[][8], int max)
{
    int n = 0;
    const char *p = s;
    while (n < max && (p = strstr(p, " rect from "))) {
        const char *c = strstr(p, "fc rgb \"#");
        assert_non_null(c);
        memcpy(out[n], c + 8, 7);
        out[n][7] = 0;
        n++;
        p = c;
    }
    return n;
}

static void neighbouring_layers_never_share_a_fill_and_a_rock_keeps_its_own(void **st)
{
    (void)st;
    /* Siltstone over Mudstone shared a fill when it was a hash of the
     * name; and a column of 14 layers that comes back to its rocks */
    static const char *const col[14] = {
        "Siltstone", "Mudstone", "Sandstone", "Siltstone", "Coal", "Mudstone",
        "Limestone", "Shale", "Siltstone", "Dolomite", "Chert", "Granite", "Basalt",
        "Mudstone"};
    static double x[2] = {0, 14}, y[2] = {0, 1};
    drl_plot p;
    drl_plot_init(&p);
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "s", x, y, 2, 1);
    for (int i = 0; i < 14; i++) {
        p.band[i].lo = i;
        p.band[i].hi = i + 1;
        snprintf(p.band[i].label, sizeof p.band[i].label, "%s", col[i]);
    }
    p.nband = 14;
    char *s = script_as(&p, DRL_PLOT_SVG);
    char f[14][8];
    assert_int_equal(fills(s, f, 14), 14);
    for (int i = 0; i + 1 < 14; i++) assert_string_not_equal(f[i], f[i + 1]);
    for (int i = 0; i < 14; i++)
        for (int j = 0; j < 14; j++)
            if (!strcmp(col[i], col[j])) assert_string_equal(f[i], f[j]);
    /* a line at each of the 13 inner boundaries */
    assert_int_equal(count(s, "nohead lw 0.8 lc rgb \"#8c8c8c\" back"), 13);
    free(s);
}

static void layer_names_are_staggered_or_cut_and_never_overlap(void **st)
{
    (void)st;
    static double x[2] = {0, 10}, y[2] = {0, 1};
    drl_plot p;
    drl_plot_init(&p);
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "s", x, y, 2, 1);
    /* a wide band, two narrow ones, and one too narrow for any name */
    double tops[5] = {0, 6, 6.5, 7, 7.02};
    static const char *const nm[4] = {"Bankston Fork Limestone", "Sandy Shale",
                                      "Anvil Rock Sandstone", "Lawson Shale"};
    for (int i = 0; i < 4; i++) {
        p.band[i].lo = tops[i];
        p.band[i].hi = i < 3 ? tops[i + 1] : 10;
        snprintf(p.band[i].label, sizeof p.band[i].label, "%s", nm[i]);
    }
    p.band[3].lo = 7.02; /* the last band is wide again: 7.02 to 10 */
    p.band[2].hi = 7.02;
    p.nband = 4;
    char *s = script_as(&p, DRL_PLOT_SVG);
    /* the wide ones whole, on the screen strip above the plot */
    assert_non_null(strstr(s, "'Bankston Fork Limestone' at first 3, screen "));
    assert_non_null(strstr(s, "'Lawson Shale' at first 8.51, screen "));
    /* the two narrow neighbours on two rows, or cut with an ellipsis */
    const char *a = strstr(s, "'Sandy Shale' at first"), *b = strstr(s, "'Anvil Rock");
    assert_true(a != NULL || strstr(s, "\xe2\x80\xa6' at first 6.25") != NULL);
    if (a && b) {
        double ya = after(a, ", screen "), yb = after(b, ", screen ");
        assert_true(fabs(ya - yb) > 0.01);
    }
    /* every name above the plot's top */
    double top = after(s, "set tmargin at screen ");
    for (const char *q = s; (q = strstr(q, "set label 10")); q++)
        assert_true(after(q, ", screen ") > top);
    free(s);
}

static void reference_lines_are_drawn_across_and_named_in_the_key(void **st)
{
    (void)st;
    static double x[2] = {0, 5}, y[2] = {2000, 2800};
    drl_plot p;
    drl_plot_init(&p);
    int k = drl_plot_panel_add(&p, "rotation pressure Prot (psi)");
    drl_plot_series_add(&p, k, "tuned", x, y, 2, 1);
    assert_int_equal(drl_plot_hline_add(&p, k, 2800, DRL_REF_SET, "PRset 2800 psi"), 0);
    assert_int_equal(drl_plot_hline_add(&p, k, 3200, DRL_REF_LIMIT, "PRmax 3200 psi"), 1);
    assert_int_equal(drl_plot_hline_add(&p, 3, 1, DRL_REF_SET, "x"), -1);
    char *s = script_as(&p, DRL_PLOT_SVG);
    /* as plotted series across the x range: the y range takes 3200 in */
    assert_non_null(strstr(s, "[0:5] 2800 with lines dt 2 lw 1.4 lc rgb \"#3c3c3c\" "
                              "title 'PRset 2800 psi'"));
    assert_non_null(strstr(s, "[0:5] 3200 with lines dt 4 lw 1.4 lc rgb \"#000000\" "
                              "title 'PRmax 3200 psi'"));
    free(s);
}

static void point_marks_have_their_data_and_one_key_entry_a_label(void **st)
{
    (void)st;
    static double x[3] = {0, 1, 2}, y[3] = {0, 0.9, 1};
    drl_plot p;
    drl_plot_init(&p);
    int k = drl_plot_panel_add(&p, "y");
    drl_plot_series_add(&p, k, "a", x, y, 3, 1);
    drl_plot_series_add(&p, k, "b", x, y, 3, 1);
    drl_plot_mark_add(&p, k, 1, 0.9, 1, 0, "end of the rise (90 %)");
    drl_plot_mark_add(&p, k, 1.5, 0.95, 2, 0, "end of the rise (90 %)");
    drl_plot_mark_add(&p, k, 2, 1, 1, 1, "settled within 2 %");
    char *s = script_as(&p, DRL_PLOT_SVG);
    assert_int_equal(count(s, "$m1 << EOD\n1 0.9\nEOD\n"), 1);
    assert_int_equal(count(s, "$m2 << EOD\n1.5 0.95\nEOD\n"), 1);
    assert_int_equal(count(s, "with points pt 7 ps 1.3 lc rgb \"#1f5fa8\" notitle"), 1);
    assert_int_equal(count(s, "with points pt 7 ps 1.3 lc rgb \"#c0392b\" notitle"), 1);
    assert_int_equal(count(s, "title 'end of the rise (90 %)'"), 1);
    assert_int_equal(count(s, "keyentry with points pt 5"), 1);
    free(s);
    /* a mark past the x range: neither drawn (gnuplot would not clip
     * its line) nor named in the key */
    drl_plot_mark_add(&p, -1, 7, NAN, 1, 0, "mode switch");
    s = script_as(&p, DRL_PLOT_SVG);
    assert_null(strstr(s, "from 7, graph 0"));
    assert_null(strstr(s, "'mode switch'"));
    free(s);
}

static void each_format_has_its_terminal_and_png_its_resolution(void **st)
{
    (void)st;
    static double x[2] = {0, 1}, y[2] = {0, 1};
    drl_plot p;
    drl_plot_init(&p);
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "s", x, y, 2, 1);
    p.width = 800;
    p.height = 500;
    char *s = script_as(&p, DRL_PLOT_SVG);
    assert_non_null(strstr(s, "set terminal svg size 800,500 "));
    free(s);
    s = script_as(&p, DRL_PLOT_PDF);
    assert_non_null(strstr(s, "set terminal pdfcairo size 8.00in,5.00in "));
    free(s);
    s = script_as(&p, DRL_PLOT_EPS);
    assert_non_null(strstr(s, "set terminal epscairo size 8.00in,5.00in "));
    free(s);
    p.dpi = 300;
    s = script_as(&p, DRL_PLOT_PNG);
    assert_non_null(strstr(s, "set terminal pngcairo size 2400,1500 noenhanced font "
                              "\"Sans,12\" fontscale 2.5 linewidth 3 "));
    free(s);
    assert_string_equal(drl_plot_ext(DRL_PLOT_PDF), "pdf");
    assert_string_equal(drl_plot_ext(DRL_PLOT_EPS), "eps");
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
    assert_int_equal(drl_gnuplot("/nonexistent/gnuplot", ok, sizeof ok - 1, NULL, msg,
                                 sizeof msg), 1);
    assert_non_null(strstr(msg, "/nonexistent/gnuplot"));
    /* a program that reads nothing and fails: no SIGPIPE, an error */
    assert_int_equal(drl_gnuplot("false", ok, sizeof ok - 1, NULL, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "gnuplot failed"));
    assert_int_equal(drl_gnuplot("gnuplot", ok, sizeof ok - 1, NULL, msg, sizeof msg), 0);
    const char bad[] = "set terminal dumb\nset output '/dev/null'\nplot $nothing\n";
    assert_int_equal(drl_gnuplot("gnuplot", bad, sizeof bad - 1, NULL, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "gnuplot failed: "));
    assert_non_null(strstr(msg, "nothing"));
}

/* the quoted form of s, and how many bytes were changed */
static char *quoted(const char *s, size_t *changed)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    *changed = drl_plot_quote(f, s);
    fclose(f);
    char *c = malloc(len + 1);
    memcpy(c, buf, len + 1);
    free(buf);
    return c;
}

static void quoting_makes_hostile_text_inert(void **st)
{
    (void)st;
    static const struct { const char *in, *out; size_t changed; } t[] = {
        {"plain", "'plain'", 0},
        {"", "''", 0},
        {"it's", "'it''s'", 0},
        {"''", "''''''", 0},
        /* a backquote never reaches gnuplot, in any quoting */
        {"x `touch F` y", "'x \xe2\x80\x98touch F\xe2\x80\x98 y'", 2},
        {"'`id`'", "'''\xe2\x80\x98id\xe2\x80\x98'''", 2},
        /* no meaning in single quotes: kept as they are */
        {"$(touch F) @GPVAL_TERM \\ \\n \"q\" ${x}",
         "'$(touch F) @GPVAL_TERM \\ \\n \"q\" ${x}'", 0},
        {"ends in \\", "'ends in \\'", 0},
        /* a newline would end the command, and gnuplot would read on */
        {"a\nset output 'x'\r\t\x7f\x01", "'a set output ''x''    '", 5},
        /* UTF-8 kept, the rest (what would spoil the SVG) as '?' */
        {"\xc3\xa9\xe2\x80\x98\xf0\x9f\x98\x80", "'\xc3\xa9\xe2\x80\x98\xf0\x9f\x98\x80'", 0},
        {"\xff\xfe", "'?\?'", 2},
        {"cut \xe2\x82", "'cut ?\?'", 2},
        {"\xc0\xaf", "'?\?'", 2},                 /* an overlong '/' */
        {"\xed\xa0\x80", "'?\?\?'", 3},           /* a surrogate */
        {"\xef\xbf\xbe", "'?\?\?'", 3},           /* U+FFFE */
        {"\xf4\x90\x80\x80", "'?\?\?\?'", 4},     /* past U+10FFFF */
    };
    for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
        size_t ch;
        char *q = quoted(t[i].in, &ch);
        if (strcmp(q, t[i].out) || ch != t[i].changed)
            fail_msg("case %zu: got [%s] (%zu changed), expected [%s] (%zu)", i, q,
                     ch, t[i].out, t[i].changed);
        assert_null(strchr(q, '`'));
        assert_int_equal(drl_plot_quote(NULL, t[i].in), ch);
        free(q);
    }
}

/* a figure whose every text is hostile, drawn by a real gnuplot in a
 * folder of its own: nothing runs, the SVG comes back whole */
static void hostile_text_runs_nothing_in_a_real_gnuplot(void **st)
{
    (void)st;
    char dir[] = "/tmp/drl-plot-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char cwd[4096];
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(chdir(dir), 0);
    static double x[3] = {0, 1, 2}, y[3] = {1, 2, 3};
    drl_plot p;
    drl_plot_init(&p);
    snprintf(p.title, sizeof p.title, "T `touch F1` $(touch F2) @GPVAL_TERM \\ 'q' \"d\"\nN");
    snprintf(p.xlabel, sizeof p.xlabel, "x \"`touch F3`\"");
    int k = drl_plot_panel_add(&p, "y '`touch F4`'");
    drl_plot_series_add(&p, k, "s\\\"`touch F5`", x, y, 3, 1);
    p.nband = 1;
    p.band[0].lo = 0;
    p.band[0].hi = 1;
    snprintf(p.band[0].label, sizeof p.band[0].label, "rock `touch F6`\\");
    p.nmark = 1;
    p.mark[0].x = 1;
    snprintf(p.mark[0].label, sizeof p.mark[0].label, "@GPVAL_TERM `touch F7`");
    p.panel[k].nhline = 1;
    p.panel[k].hline[0].y = 2;
    snprintf(p.panel[k].hline[0].label, sizeof p.panel[k].hline[0].label, "\"; `touch F8`");
    char *sc = NULL, *img = NULL;
    size_t sl = 0, il = 0;
    FILE *f = open_memstream(&sc, &sl);
    drl_err e;
    assert_int_equal(drl_plot_script(&p, DRL_PLOT_SVG, NULL, f, &e), DRL_OK);
    fclose(f);
    assert_null(memchr(sc, '`', sl));
    assert_null(strstr(sc, "set output '"));
    FILE *im = open_memstream(&img, &il);
    char msg[600];
    int g = drl_gnuplot("gnuplot", sc, sl, im, msg, sizeof msg);
    fclose(im);
    int ran = 0;
    for (int i = 1; i <= 8; i++) {
        char fn[16];
        snprintf(fn, sizeof fn, "F%d", i);
        ran += unlink(fn) == 0;
    }
    assert_int_equal(chdir(cwd), 0);
    int left = rmdir(dir); /* empty: nothing else was written there */
    if (ran) fail_msg("gnuplot ran %d of the commands", ran);
    assert_int_equal(left, 0);
    if (g != 0) fail_msg("gnuplot: %s", msg);
    assert_true(il > 100);
    assert_non_null(strstr(img, "<svg"));
    assert_non_null(strstr(img, "</svg>"));
    /* the texts as given, but for the backquotes and the newline */
    assert_non_null(strstr(img, "T \xe2\x80\x98touch F1\xe2\x80\x98 $(touch F2) "
                           "@GPVAL_TERM \\ 'q' \"d\" N"));
    assert_non_null(strstr(img, "rock \xe2\x80\x98touch F6\xe2\x80\x98\\"));
    assert_non_null(strstr(img, "@GPVAL_TERM \xe2\x80\x98touch F7\xe2\x80\x98"));
    free(sc);
    free(img);
}

static void a_path_a_script_cannot_hold_is_refused(void **st)
{
    (void)st;
    static double x[2] = {0, 1}, y[2] = {1, 2};
    drl_plot p;
    drl_plot_init(&p);
    drl_plot_series_add(&p, drl_plot_panel_add(&p, "y"), "s", x, y, 2, 1);
    char *sc = NULL;
    size_t sl = 0;
    FILE *f = open_memstream(&sc, &sl);
    drl_err e;
    /* changed, it would write elsewhere: an error, not a guess */
    assert_int_equal(drl_plot_script(&p, DRL_PLOT_SVG, "out/`id`.svg", f, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "out/`id`.svg"));
    assert_int_equal(drl_plot_script(&p, DRL_PLOT_SVG, "out/a\nb.svg", f, &e), DRL_EINVAL);
    /* quotes and dollars are fine */
    assert_int_equal(drl_plot_script(&p, DRL_PLOT_SVG, "out/it's $(x).svg", f, &e), DRL_OK);
    fclose(f);
    assert_non_null(strstr(sc, "set output 'out/it''s $(x).svg'\n"));
    free(sc);
}

static void the_image_is_kept_and_a_full_one_is_an_error(void **st)
{
    (void)st;
    const char svg[] = "set terminal svg\nplot sin(x)\n";
    char msg[600];
    char *img = NULL;
    size_t il = 0;
    FILE *im = open_memstream(&img, &il);
    assert_int_equal(drl_gnuplot("gnuplot", svg, sizeof svg - 1, im, msg, sizeof msg), 0);
    fclose(im);
    assert_non_null(strstr(img, "</svg>"));
    free(img);
    FILE *full = fopen("/dev/full", "w");
    assert_non_null(full);
    assert_int_equal(drl_gnuplot("gnuplot", svg, sizeof svg - 1, full, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "cannot keep gnuplot's image: "));
    assert_non_null(strstr(msg, strerror(ENOSPC)));
    fclose(full);
    /* a program that leaves before reading the whole script: a failure,
     * though it exits 0 (the script is larger than a pipe holds) */
    size_t n = 1 << 20;
    char *big = malloc(n);
    memset(big, '#', n);
    big[n - 1] = '\n';
    assert_int_equal(drl_gnuplot("true", big, n, NULL, msg, sizeof msg), -1);
    assert_non_null(strstr(msg, "gnuplot failed"));
    free(big);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(each_series_is_a_data_block_and_bands_and_marks_are_drawn),
        cmocka_unit_test(long_series_are_thinned_and_keep_their_peaks),
        cmocka_unit_test(bad_figures_are_refused),
        cmocka_unit_test(the_key_sits_above_its_panel_never_on_the_data),
        cmocka_unit_test(depth_tracks_run_down_the_page_side_by_side),
        cmocka_unit_test(the_best_key_takes_an_empty_corner_or_goes_above),
        cmocka_unit_test(neighbouring_layers_never_share_a_fill_and_a_rock_keeps_its_own),
        cmocka_unit_test(layer_names_are_staggered_or_cut_and_never_overlap),
        cmocka_unit_test(reference_lines_are_drawn_across_and_named_in_the_key),
        cmocka_unit_test(point_marks_have_their_data_and_one_key_entry_a_label),
        cmocka_unit_test(each_format_has_its_terminal_and_png_its_resolution),
        cmocka_unit_test(the_pipe_to_gnuplot_tells_missing_failing_and_working),
        cmocka_unit_test(quoting_makes_hostile_text_inert),
        cmocka_unit_test(hostile_text_runs_nothing_in_a_real_gnuplot),
        cmocka_unit_test(a_path_a_script_cannot_hold_is_refused),
        cmocka_unit_test(the_image_is_kept_and_a_full_one_is_an_error),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
