/* plot_loop.c - the figures of a linearised loop (stmt_plot.c's kinds
 * loop and nyquist): Bode magnitude and phase of L with the crossovers
 * and margins marked, and the Nyquist plot of L with the -1 point, the
 * unit circle and the 1/Ms circle.  Each loop is rebuilt from its
 * margins() row (lib_loop.c), so a row is all a figure needs. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plot/drl_plot.h"
#include "plot_loop.h"

#define PLOOP_MAX 8 /* loops a figure: one colour each */
#define PLOOP_POINTS 600

typedef struct {
    drl_loop l;
    drl_margins m;
    char label[80];
} ploop;

static double *arr(interp *in, const node *st, size_t n)
{
    double *a = ar_alloc(&in->a, n * sizeof *a);
    if (!a) ev_oom(in, st);
    return a;
}

/* the rows v stands for: a margins() row, a list of them, or a run (the
 * rows of its loops in control, one a layer); *n of them into out.  0
 * when one is a placeholder (check mode, or a run --only left out) */
static int loops_of(interp *in, const node *st, const char *what, const value *v,
                    ploop *out, int *n)
{
    value rows;
    if (v->k == V_RUN) {
        char w[32];
        snprintf(w, sizeof w, "plot: '%s'", what);
        runres *r = lo_loop_run(in, st, v, w);
        value all = lo_margins(in, ev_at(v, st), r, NULL, 0);
        rows = all;
        rows.n = 0;
        for (int i = 0; i < all.n; i++) {
            const value *a = ev_field(&all.items[i], "active");
            if (a && a->b) rows.items[rows.n++] = all.items[i];
        }
    } else if (v->k == V_LIST) {
        rows = *v;
    } else {
        rows = ev_nil();
        rows.k = V_LIST;
        rows.items = (value *)v;
        rows.n = 1;
    }
    if (rows.n < 1)
        ev_error(in, ev_at(v, st), "plot: '%s' is an empty list", what);
    if (rows.n > PLOOP_MAX)
        ev_error(in, ev_at(v, st), "plot: '%s': at most %d loops a figure, "
                 "found %d (index margins() rows, or give a run: the loops in "
                 "control)", what, PLOOP_MAX, rows.n);
    int real = 1;
    *n = rows.n;
    for (int i = 0; i < rows.n; i++)
        real &= lo_row_loop(in, st, &rows.items[i], &out[i].l, &out[i].m,
                            out[i].label, sizeof out[i].label);
    return real;
}

static void freq_at(const ploop *q, double hz, double *re, double *im, double *db,
                    double *deg)
{
    drl_loop_freq(&q->l, hz, re, im);
    if (db) *db = 20 * log10(hypot(*re, *im));
    if (deg) *deg = atan2(*im, *re) * 180 / M_PI;
}

/* the grid: three decades below the lowest crossover (or 1 mHz) up to
 * the controller's Nyquist frequency */
static void grid(const ploop *q, int n, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = 0;
    for (int i = 0; i < n; i++) {
        double f = isfinite(q[i].m.fc) && q[i].m.fc > 0 ? q[i].m.fc : 1;
        if (f / 1000 < *lo) *lo = f / 1000;
        double ny = 0.5 / q[i].l.piv.ts * 0.999;
        if (ny > *hi) *hi = ny;
    }
    if (!(*lo < *hi)) *lo = *hi / 1e5;
}

int plo_bode(interp *in, const node *st, const value *v, drl_plot *p)
{
    ploop q[PLOOP_MAX];
    int n = 0;
    if (!loops_of(in, st, "loop", v, q, &n)) return in->dry ? 0 : 1;
    if (in->dry) return 0;
    drl_plot_panel_add(p, "magnitude of L (dB)");
    drl_plot_panel_add(p, "phase of L (degrees)");
    drl_plot_hline_add(p, 0, 0, DRL_REF_GUIDE, "0 dB");
    drl_plot_hline_add(p, 1, -180, DRL_REF_GUIDE, "-180 deg");
    p->logx = 1;
    double flo, fhi;
    grid(q, n, &flo, &fhi);
    for (int i = 0; i < n; i++) {
        double ny = 0.5 / q[i].l.piv.ts * 0.999, top = fhi < ny ? fhi : ny;
        double *x = arr(in, st, PLOOP_POINTS), *db = arr(in, st, PLOOP_POINTS),
               *ph = arr(in, st, PLOOP_POINTS);
        for (int k = 0; k < PLOOP_POINTS; k++) {
            double re, im;
            x[k] = flo * pow(top / flo, (double)k / (PLOOP_POINTS - 1));
            freq_at(&q[i], x[k], &re, &im, &db[k], &ph[k]);
        }
        drl_plot_unwrap_deg(ph, PLOOP_POINTS);
        const drl_margins *m = &q[i].m;
        /* a margin with no crossover to mark is named in the key */
        char lab[160];
        snprintf(lab, sizeof lab, "%.50s, Ms %.3g%s%s%s", q[i].label, m->ms,
                 isfinite(m->pm_deg) ? "" : ", PM inf",
                 isfinite(m->gm_db) ? "" : ", GM inf",
                 m->stable ? "" : " (unstable)");
        int j = drl_plot_series_add(p, 0, lab, x, db, PLOOP_POINTS, 1);
        p->panel[0].ser[j].colour = i + 1;
        j = drl_plot_series_add(p, 1, "", x, ph, PLOOP_POINTS, 1);
        p->panel[1].ser[j].colour = i + 1;
        char mk[64];
        if (isfinite(m->pm_deg) && m->fc > 0) {
            snprintf(mk, sizeof mk, "PM %.0f deg at %.2g Hz", m->pm_deg, m->fc);
            drl_plot_mark_add(p, -1, m->fc, NAN, i + 1, 0, mk);
            /* on the phase curve as drawn (unwrapped) */
            int k = 0;
            while (k + 1 < PLOOP_POINTS && x[k + 1] < m->fc) k++;
            drl_plot_mark_add(p, 1, m->fc, ph[k], i + 1, 0, "gain crossover");
        }
        if (isfinite(m->gm_db) && m->f180 > 0) {
            snprintf(mk, sizeof mk, "GM %.1f dB at %.2g Hz", m->gm_db, m->f180);
            drl_plot_mark_add(p, -1, m->f180, NAN, i + 1, 0, mk);
            drl_plot_mark_add(p, 0, m->f180, -m->gm_db, i + 1, 1, "-180 deg crossing");
        }
    }
    snprintf(p->xlabel, sizeof p->xlabel, "frequency (Hz)");
    return 0;
}

/* a circle as a series: centre (cx, 0), radius r */
static void circle(interp *in, const node *st, drl_plot *p, double cx, double r,
                   const char *label, int colour)
{
    const int m = 181;
    double *x = arr(in, st, m), *y = arr(in, st, m);
    for (int k = 0; k < m; k++) {
        double a = 2 * M_PI * k / (m - 1);
        x[k] = cx + r * cos(a);
        y[k] = r * sin(a);
    }
    int j = drl_plot_series_add(p, 0, label, x, y, (size_t)m, 1);
    if (j < 0) return;
    p->panel[0].ser[j].dashed = 1;
    p->panel[0].ser[j].colour = colour;
}

/* L is drawn out to this radius: its low frequencies (the integrator)
 * run off to infinity and would squash the -1 point */
#define NYQ_RADIUS 4.0

int plo_nyquist(interp *in, const node *st, const value *v, drl_plot *p)
{
    ploop q[PLOOP_MAX];
    int n = 0;
    if (!loops_of(in, st, "nyquist", v, q, &n)) return in->dry ? 0 : 1;
    if (in->dry) return 0;
    /* two series a loop, and the unit circle */
    if (2 * n + 1 > DRL_PLOT_MAXSER)
        ev_error(in, ev_at(v, st), "plot: 'nyquist': at most %d loops a figure",
                 (DRL_PLOT_MAXSER - 1) / 2);
    drl_plot_panel_add(p, "Im L");
    /* nearer square than a signal's strip, so the circles stay round-ish */
    if (!p->width && !p->height) {
        p->width = 800;
        p->height = 700;
    }
    double flo, fhi;
    grid(q, n, &flo, &fhi);
    circle(in, st, p, 0, 1, "unit circle", 0);
    for (int i = 0; i < n; i++) {
        double ny = 0.5 / q[i].l.piv.ts * 0.999, top = fhi < ny ? fhi : ny;
        const int m = 4 * PLOOP_POINTS;
        double *x = arr(in, st, (size_t)m), *y = arr(in, st, (size_t)m);
        for (int k = 0; k < m; k++) {
            double f = flo * pow(top / flo, (double)k / (m - 1));
            freq_at(&q[i], f, &x[k], &y[k], NULL, NULL);
            if (hypot(x[k], y[k]) > NYQ_RADIUS) x[k] = NAN;
        }
        const drl_margins *mg = &q[i].m;
        int j = drl_plot_series_add(p, 0, q[i].label, x, y, (size_t)m, 1);
        p->panel[0].ser[j].colour = i + 1;
        char lab[80];
        snprintf(lab, sizeof lab, "1/Ms circle, Ms %.3g", mg->ms);
        if (mg->ms > 0 && isfinite(mg->ms)) circle(in, st, p, -1, 1 / mg->ms, lab, i + 1);
        char mk[64];
        double re, im;
        if (isfinite(mg->pm_deg) && mg->fc > 0) {
            freq_at(&q[i], mg->fc, &re, &im, NULL, NULL);
            snprintf(mk, sizeof mk, "PM %.0f deg at %.2g Hz", mg->pm_deg, mg->fc);
            drl_plot_mark_add(p, 0, re, im, i + 1, 0, mk);
        }
        if (isfinite(mg->gm_db) && mg->f180 > 0) {
            freq_at(&q[i], mg->f180, &re, &im, NULL, NULL);
            snprintf(mk, sizeof mk, "GM %.1f dB at %.2g Hz", mg->gm_db, mg->f180);
            drl_plot_mark_add(p, 0, re, im, i + 1, 1, mk);
        }
    }
    drl_plot_mark_add(p, 0, -1, 0, 0, 2, "the -1 point");
    snprintf(p->xlabel, sizeof p->xlabel, "Re L");
    return 0;
}
