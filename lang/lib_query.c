/* lib_query.c - the builtins that read a run's signals (peak, mean, at,
 * ...) and plain math */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

/* a query of a run that was not simulated (check mode, --only) */
static value unsim(interp *in, dim d)
{
    if (!in->dry) in->touched_unsim = 1;
    return ev_num(NAN, d);
}

static const value *signal_arg(bi_args *a, int pos)
{
    const value *s = bi_need(a, "signal", pos);
    if (s->k != V_SIGNAL)
        ev_error(a->in, bi_where(a, pos), "%s: expected a run's signal, such as "
                 "'sec7_4.rn'", a->fname);
    return s;
}

static drl_window window_arg(bi_args *a, int pos)
{
    drl_window w = {0, -INFINITY, INFINITY};
    int i = bi_find(a, "window", pos);
    if (i < 0) return w;
    const value *v = &a->argv[i];
    if (v->k == V_RANGE)
        ev_error(a->in, bi_where(a, i), "%s: a window needs 'depth' or 'time' in "
                 "front of its range, as in 'depth 1 ft .. 2 ft'", a->fname);
    if (v->k != V_WINDOW)
        ev_error(a->in, bi_where(a, i), "%s: expected a window such as 'depth 1 ft "
                 ".. 2 ft' or 'time 10 s .. 20 s'", a->fname);
    w.xcol = v->b ? 1 : 0;
    w.x0 = v->x;
    w.x1 = v->hi;
    return w;
}

static value query(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens, const char *fname,
                   int which)
{
    BI_BEGIN(fname);
    const value *s = signal_arg(&a, 0);
    drl_window w = window_arg(&a, 1);
    bi_done(&a, "signal and window");
    /* a log by depth read back has no time: the whole of it is by depth */
    if (w.xcol == 0 && isinf(w.x0) && isinf(w.x1) && (s->run->absent & 1u))
        w.xcol = 1;
    if (!s->run->simulated || isnan(w.x0) || isnan(w.x1))
        return unsim(in, un_col_dim(s->col));
    double r = which == 0 ? drl_q_max(&s->run->rec, s->col, w)
               : which == 1 ? drl_q_min(&s->run->rec, s->col, w)
                            : drl_q_mean(&s->run->rec, s->col, w);
    if (isnan(r))
        ev_error(in, call, "%s: no samples of %s in the window", fname,
                 drl_col_names[s->col]);
    return ev_num(r * un_col_scale(s->col), un_col_dim(s->col));
}

static value b_peak(interp *in, const node *c, int n, const value *v,
                    const char *const *nm, const int *nl)
{
    return query(in, c, n, v, nm, nl, "peak", 0);
}
static value b_trough(interp *in, const node *c, int n, const value *v,
                      const char *const *nm, const int *nl)
{
    return query(in, c, n, v, nm, nl, "trough", 1);
}
static value b_mean(interp *in, const node *c, int n, const value *v,
                    const char *const *nm, const int *nl)
{
    return query(in, c, n, v, nm, nl, "mean", 2);
}

static value b_at(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens)
{
    BI_BEGIN("at");
    const value *s = signal_arg(&a, 0);
    const value *x = bi_need(&a, "where", 1);
    bi_done(&a, "signal and where (a depth or a time)");
    int xcol;
    if (x->k == V_NUM && dim_eq(x->d, DIM_FT)) xcol = 1;
    else if (x->k == V_NUM && dim_eq(x->d, DIM_S)) xcol = 0;
    else ev_error(in, bi_where(&a, 1), "at: 'where' is a depth (ft) or a time (s)");
    if (!s->run->simulated || isnan(x->x)) return unsim(in, un_col_dim(s->col));
    const drl_rec *r = &s->run->rec;
    for (size_t i = 0; i < r->n; i++)
        if (drl_row_get(&r->rows[i], xcol) >= x->x)
            return ev_num(drl_row_get(&r->rows[i], s->col) * un_col_scale(s->col),
                          un_col_dim(s->col));
    ev_error(in, call, "at: the run never reached %g %s", x->x,
             xcol ? "ft" : "s");
}

static value b_time_above(interp *in, const node *call, int argc,
                          const value *argv, const char *const *names,
                          const int *nlens)
{
    BI_BEGIN("time_above");
    const value *s = signal_arg(&a, 0);
    double level = bi_num(&a, "level", 1, un_col_dim(s->col));
    drl_window w = window_arg(&a, 2);
    bi_done(&a, "signal, level and window");
    if (!s->run->simulated || isnan(level) || isnan(w.x0) || isnan(w.x1))
        return unsim(in, DIM_S);
    return ev_num(drl_q_time_above(&s->run->rec, s->col,
                                   level / un_col_scale(s->col), w),
                  DIM_S);
}

static value b_first_depth(interp *in, const node *call, int argc,
                           const value *argv, const char *const *names,
                           const int *nlens)
{
    BI_BEGIN("first_depth");
    const value *s = signal_arg(&a, 0);
    double level = bi_num(&a, "level", 1, un_col_dim(s->col));
    double from = bi_num_or(&a, "from", 2, DIM_FT, -INFINITY);
    bi_done(&a, "signal, level and from");
    if (!s->run->simulated || isnan(level) || isnan(from))
        return unsim(in, DIM_FT);
    double d = drl_q_first_cross(&s->run->rec, s->col,
                                 level / un_col_scale(s->col), 1, from);
    if (isnan(d))
        ev_error(in, call, "first_depth: %s never reaches the level",
                 drl_col_names[s->col]);
    return ev_num(d, DIM_FT);
}

static value b_abs(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    BI_BEGIN("abs");
    const value *x = bi_need(&a, "x", 0);
    bi_done(&a, "x");
    if (x->k != V_NUM) ev_error(in, call, "abs: expected a number");
    return ev_num(fabs(x->x), x->d);
}

static value b_ln(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens)
{
    BI_BEGIN("ln");
    double x = bi_num(&a, "x", 0, DIM_NONE);
    bi_done(&a, "x");
    if (isnan(x)) return ev_num(NAN, DIM_NONE); /* a placeholder stays one */
    if (!(x > 0)) ev_error(in, call, "ln: needs a positive number, got %g", x);
    return ev_num(log(x), DIM_NONE);
}

static value minmax(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens, int want_max)
{
    BI_BEGIN(want_max ? "max" : "min");
    const value *x = bi_need(&a, "a", 0), *y = bi_need(&a, "b", 1);
    bi_done(&a, "a and b");
    if (x->k != V_NUM || y->k != V_NUM)
        ev_error(in, call, "%s: expected two numbers", a.fname);
    if (!dim_eq(x->d, y->d))
        ev_error(in, call, "%s: unit mismatch between its arguments", a.fname);
    if (isnan(x->x) || isnan(y->x)) return ev_num(NAN, x->d); /* placeholder */
    return ev_num(want_max ? fmax(x->x, y->x) : fmin(x->x, y->x), x->d);
}
static value b_max(interp *in, const node *c, int n, const value *v,
                   const char *const *nm, const int *nl)
{
    return minmax(in, c, n, v, nm, nl, 1);
}
static value b_min(interp *in, const node *c, int n, const value *v,
                   const char *const *nm, const int *nl)
{
    return minmax(in, c, n, v, nm, nl, 0);
}

static value b_contains(interp *in, const node *call, int argc,
                        const value *argv, const char *const *names,
                        const int *nlens)
{
    BI_BEGIN("contains");
    const value *l = bi_need(&a, "list", 0), *x = bi_need(&a, "value", 1);
    bi_done(&a, "list and value");
    if (l->k != V_LIST) ev_error(in, bi_where(&a, 0), "contains: expected a list");
    value r = ev_nil();
    r.k = V_BOOL;
    for (int i = 0; i < l->n && !r.b; i++) {
        int eq;
        if (ev_equal(&l->items[i], x, &eq) && eq) r.b = 1;
    }
    if (in->dry) r.b = 1; /* check mode: results are placeholders */
    return r;
}

static value b_len(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    BI_BEGIN("len");
    const value *l = bi_need(&a, "list", 0);
    bi_done(&a, "list");
    if (l->k != V_LIST && l->k != V_STR)
        ev_error(in, bi_where(&a, 0), "len: expected a list or a string");
    return ev_num(l->k == V_LIST ? l->n : l->slen, DIM_NONE);
}

static const builtin lq_builtins[] = {
    {"peak", "peak(signal, [window])", "the largest value of a signal",
     b_peak},
    {"trough", "trough(signal, [window])", "the smallest value of a signal",
     b_trough},
    {"mean", "mean(signal, [window])", "the mean of a signal", b_mean},
    {"at", "at(signal, depth or time)",
     "a signal's value where the run first reaches a depth or a time", b_at},
    {"time_above", "time_above(signal, level, [window])",
     "seconds the signal spends above a level", b_time_above},
    {"first_depth", "first_depth(signal, level, from = 0 ft)",
     "the depth where the signal first rises to a level", b_first_depth},
    {"abs", "abs(x)", "the magnitude of a number", b_abs},
    {"ln", "ln(x)", "the natural logarithm of a plain number", b_ln},
    {"max", "max(a, b)", "the larger of two numbers of one unit", b_max},
    {"min", "min(a, b)", "the smaller of two numbers of one unit", b_min},
    {"contains", "contains(list, value)", "whether a list holds a value",
     b_contains},
    {"len", "len(list)", "the length of a list or a string", b_len},
};

const ev_lib lq_lib = {lq_builtins, EV_COUNT(lq_builtins), NULL, 0};
