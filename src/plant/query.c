/* query.c - signal queries over a recorded run */
#include <math.h>

#include "drl.h"

/* columns are read through their offsets: these loops run over every
 * logged row, and a switch per value costs more than the work */
static int inwin(const drl_row *r, size_t xo, drl_window w)
{
    double x = drl_row_col(r, xo);
    return x >= w.x0 && x <= w.x1;
}

static int badcol(int col) { return col < 0 || col >= DRL_NCOLS; }

/* a mapped record's pages are given back every so many rows, so that a
 * query over a long spilled run does not make it resident again */
#define REL_ROWS 65536
static void done_to(const drl_rec *r, size_t i)
{
    if (i % REL_ROWS == 0) drl_rec_release(r, i - REL_ROWS, i);
}
static void done_all(const drl_rec *r)
{
    drl_rec_release(r, r->n - r->n % REL_ROWS, r->n);
}

double drl_q_mean(const drl_rec *r, int col, drl_window w)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < r->n; i++) {
        if (inwin(&r->rows[i], xo, w)) {
            s += drl_row_col(&r->rows[i], o);
            n++;
        }
        done_to(r, i + 1);
    }
    done_all(r);
    return n ? s / (double)n : NAN;
}

/* the window holds every row (x, time or depth, never falls) */
static int whole(const drl_rec *r, size_t xo, drl_window w)
{
    return r->has_ext && r->n && inwin(&r->rows[0], xo, w) &&
           inwin(&r->rows[r->n - 1], xo, w);
}

static double extreme(const drl_rec *r, int col, drl_window w, int want_max)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    if (whole(r, xo, w)) return want_max ? r->hi[col] : r->lo[col];
    int e = r->env && col >= DRL_ENV_COL0 ? col - DRL_ENV_COL0 : -1;
    double m = NAN;
    for (size_t i = 0; i < r->n; i++) {
        if (inwin(&r->rows[i], xo, w)) {
            double v = drl_row_col(&r->rows[i], o);
            if (e >= 0) {
                double x = want_max ? r->env[i].hi[e] : r->env[i].lo[e];
                if (want_max ? x > v : x < v) v = x;
            }
            if (isnan(m) || (want_max ? v > m : v < m)) m = v;
        }
        done_to(r, i + 1);
    }
    done_all(r);
    return m;
}

double drl_q_max(const drl_rec *r, int col, drl_window w)
{
    return extreme(r, col, w, 1);
}

double drl_q_min(const drl_rec *r, int col, drl_window w)
{
    return extreme(r, col, w, 0);
}

double drl_q_time_above(const drl_rec *r, int col, double level, drl_window w)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    double s = 0;
    for (size_t i = 0; i + 1 < r->n; i++)
        if (inwin(&r->rows[i], xo, w) && drl_row_col(&r->rows[i], o) > level)
            s += r->rows[i + 1].t - r->rows[i].t;
    return s;
}

double drl_q_first_cross(const drl_rec *r, int col, double level, int xcol,
                         double x0)
{
    for (size_t i = 1; i < r->n; i++) {
        if (drl_row_get(&r->rows[i], xcol) < x0) continue;
        if (drl_row_get(&r->rows[i - 1], col) < level &&
            drl_row_get(&r->rows[i], col) >= level)
            return drl_row_get(&r->rows[i], xcol);
    }
    return NAN;
}
