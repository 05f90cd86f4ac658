/*
 * drl_plot.h - figures as gnuplot scripts: stacked panels sharing an x
 * axis, series (lines or impulses), shaded and labelled x bands (the rock
 * layers), marks (rise and settling times, the -3 dB point) and
 * horizontal lines (the 99 % bands), written with the data inline so one
 * script is the whole figure.
 *
 * Rules, as in drl.h: no globals, no printing; the script goes to the
 * caller's FILE, and running gnuplot is the caller's business.
 */
#ifndef DRL_PLOT_H
#define DRL_PLOT_H

#include <stdio.h>

#include "drl.h"

/* A series: n points, x[i * stride] and y[i * stride] (stride in doubles:
 * 1 for plain arrays, DRL_ROW_STRIDE for a log's rows). */
#define DRL_ROW_STRIDE (sizeof(drl_row) / sizeof(double))
typedef struct {
    char label[80];
    const double *x, *y;
    size_t n, stride;
    int impulses;      /* bars from zero (correlations), not lines */
    int dashed;
} drl_plot_series;

#define DRL_PLOT_MAXSER 12
typedef struct {
    char ylabel[64];
    int nser;
    drl_plot_series ser[DRL_PLOT_MAXSER];
    int logy;
    int nhline;
    struct { double y; char label[48]; } hline[4];
} drl_plot_panel;

#define DRL_PLOT_MAXPANEL 6
#define DRL_PLOT_MAXBAND 64
#define DRL_PLOT_MAXMARK 8
typedef struct {
    char title[160], xlabel[64];
    int logx;
    double xlo, xhi;   /* the x range; NaN: the data's */
    int npanel;
    drl_plot_panel panel[DRL_PLOT_MAXPANEL];
    int nband;         /* x bands on every panel, shaded in turn */
    struct { double lo, hi; char label[48]; } band[DRL_PLOT_MAXBAND];
    int nmark;         /* vertical marks: a line and a label */
    struct { double x; int panel; char label[64]; } mark[DRL_PLOT_MAXMARK];
    int width, height; /* pixels (0: 900 by 300 a panel) */
    int key;           /* the legend: 0 top right, 1 bottom right, 2 bottom
                          left */
    size_t max_points; /* longer series are thinned to this by min/max
                          buckets, keeping the peaks (0: 4000) */
} drl_plot;

void drl_plot_init(drl_plot *p);
/* a panel (the new one's index, or -1 when full) and a series in it
 * (-1 when full) */
int drl_plot_panel_add(drl_plot *p, const char *ylabel);
int drl_plot_series_add(drl_plot *p, int panel, const char *label,
                        const double *x, const double *y, size_t n,
                        size_t stride);

typedef enum { DRL_PLOT_SVG, DRL_PLOT_PNG } drl_plot_format;
/* the gnuplot script of the figure, writing the image to out (a path,
 * quoted for gnuplot here), or to gnuplot's standard output when out is
 * NULL; errors: an empty figure, a series with no finite point, a log
 * axis on values <= 0, a path that drl_plot_quote would change */
drl_status drl_plot_script(const drl_plot *p, drl_plot_format fmt,
                           const char *out, FILE *f, drl_err *err);

/* s as a gnuplot string that gnuplot takes as plain text, whatever s
 * holds: in single quotes, a quote doubled, a backquote written as U+2018,
 * a control character as a space, a byte that is not UTF-8 as '?'.  Every
 * text of a script goes through it.  The number of bytes it changed;
 * with f NULL it only counts them. */
size_t drl_plot_quote(FILE *f, const char *s);

/* the script piped into gnuplot (prog: "gnuplot" or a path), its
 * standard output copied into img (NULL: dropped): 0 done (msg may hold
 * its warnings), 1 gnuplot is not there, -1 it failed or img could not
 * take the output (msg says why).  Nothing reaches our stderr; a gnuplot
 * silent for 30 s is killed. */
int drl_gnuplot(const char *prog, const char *script, size_t len, FILE *img,
                char *msg, size_t msgn);

#endif
