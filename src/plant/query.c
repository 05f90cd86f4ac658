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

double drl_q_mean(const drl_rec *r, int col, drl_window w)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < r->n; i++)
        if (inwin(&r->rows[i], xo, w)) {
            s += drl_row_col(&r->rows[i], o);
            n++;
        }
    return n ? s / (double)n : NAN;
}

double drl_q_max(const drl_rec *r, int col, drl_window w)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    double m = NAN;
    for (size_t i = 0; i < r->n; i++)
        if (inwin(&r->rows[i], xo, w)) {
            double v = drl_row_col(&r->rows[i], o);
            if (isnan(m) || v > m) m = v;
        }
    return m;
}

double drl_q_min(const drl_rec *r, int col, drl_window w)
{
    if (badcol(col) || badcol(w.xcol)) return NAN;
    size_t o = drl_col_offset[col], xo = drl_col_offset[w.xcol];
    double m = NAN;
    for (size_t i = 0; i < r->n; i++)
        if (inwin(&r->rows[i], xo, w)) {
            double v = drl_row_col(&r->rows[i], o);
            if (isnan(m) || v < m) m = v;
        }
    return m;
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
