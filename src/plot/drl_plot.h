/*
 * drl_plot.h - figures as gnuplot scripts: stacked panels sharing an x
 * axis, series (lines or impulses), shaded and labelled x bands (the rock
 * layers), marks (mode switches, rise and settling times, the -3 dB
 * point) and reference lines (set-points and limits), written with the
 * data inline so one script is the whole figure, in SVG, PNG, PDF or
 * EPS.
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
    char label[80];    /* its key entry ("": none) */
    const double *x, *y;
    size_t n, stride;
    int impulses;      /* bars from zero (correlations), not lines */
    int dashed;        /* a guide (a band, a limit): grey and dashed */
    int colour;        /* 1 + its palette index, so that one run keeps one
                          colour on every panel; 0: by its place */
    int dash;          /* 0 solid; 1, 2, ...: dashes of its own, for a
                          second signal of one run on a panel */
} drl_plot_series;

/* a horizontal reference line: a set-point, a limit, a reference cost;
 * drawn as a series, so the y range takes it in and the key names it */
typedef enum { DRL_REF_SET, DRL_REF_LIMIT, DRL_REF_GUIDE } drl_plot_ref;

#define DRL_PLOT_MAXSER 12
#define DRL_PLOT_MAXHLINE 8
typedef struct {
    char ylabel[128];
    int nser;
    drl_plot_series ser[DRL_PLOT_MAXSER];
    int logy;
    int nhline;
    struct { double y; char label[48]; drl_plot_ref kind; } hline[DRL_PLOT_MAXHLINE];
} drl_plot_panel;

/* where the key goes: above each panel (the default: never on the
 * data), in the right margin, in whichever inside corner holds no data
 * (above when none is empty), or nowhere */
typedef enum {
    DRL_KEY_ABOVE, DRL_KEY_RIGHT, DRL_KEY_BEST, DRL_KEY_NONE
} drl_plot_key;

#define DRL_PLOT_MAXPANEL 6
#define DRL_PLOT_MAXBAND 64
#define DRL_PLOT_MAXMARK 96
typedef struct {
    char title[160], xlabel[64];
    int logx;
    double xlo, xhi;   /* the x range; NaN: the data's */
    int npanel;
    drl_plot_panel panel[DRL_PLOT_MAXPANEL];
    /* x bands on every panel (the rock layers, in depth order): each rock
     * one pale fill within the figure, neighbours never the same, a thin
     * line at each boundary, the names in a strip above the first panel */
    int nband;
    struct { double lo, hi; char label[48]; } band[DRL_PLOT_MAXBAND];
    /* marks: at x on one panel (or -1: every panel); y NaN draws a
     * vertical dotted line across it, a finite y a point there.  The
     * label is the mark's key entry, one for all marks sharing it. */
    int nmark;
    struct {
        double x, y;
        int panel;
        int colour;    /* as a series' (0: dark grey) */
        int shape;     /* a point's: 0 circle, 1 square, 2 triangle */
        char label[64];
    } mark[DRL_PLOT_MAXMARK];
    int width, height; /* at 100 per inch: SVG pixels, PDF and EPS a
                          hundredth of an inch, PNG pixels times dpi/100
                          (0: 900 wide, a panel 250 high) */
    int dpi;           /* PNG only; 0: 100 */
    drl_plot_key key;
    size_t max_points; /* longer series are thinned to this by min/max
                          buckets, keeping the peaks (0: 2000, PDF and
                          EPS 4000) */
    /* A log by depth, as MWD logs are drawn: the panels are tracks side
     * by side, x (the depth) down the page on one axis they share, each
     * track's y across it with its scale and name on top (logy: a log
     * scale); the bands are layers across every track, a line at each
     * top, their names right of the last track; the key above each
     * track (DRL_KEY_NONE: none).  No marks or reference lines.
     * Default size 900 by 1000. */
    int tracks;
} drl_plot;

void drl_plot_init(drl_plot *p);
/* a panel (the new one's index, or -1 when full) and a series in it
 * (-1 when full) */
int drl_plot_panel_add(drl_plot *p, const char *ylabel);
int drl_plot_series_add(drl_plot *p, int panel, const char *label,
                        const double *x, const double *y, size_t n,
                        size_t stride);
/* a reference line on a panel (-1 when full or the panel is not there) */
int drl_plot_hline_add(drl_plot *p, int panel, double y, drl_plot_ref kind,
                       const char *label);
/* a mark (-1 when full) */
int drl_plot_mark_add(drl_plot *p, int panel, double x, double y, int colour,
                      int shape, const char *label);

/* phases in degrees made continuous in place: on a grid fine enough, a
 * step past half a turn is the wrap, not the model */
void drl_plot_unwrap_deg(double *deg, size_t n);

typedef enum { DRL_PLOT_SVG, DRL_PLOT_PNG, DRL_PLOT_PDF, DRL_PLOT_EPS } drl_plot_format;
/* the file name extension of a format ("svg", ...) */
const char *drl_plot_ext(drl_plot_format fmt);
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
