/* lib_metrics.c - closed-loop metrics of a run, layer by layer: what the
 * loop did after each rock change (overshoot past its set-point, settling
 * time into a band, IAE), as a control engineer reads a step response */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

enum { C_DEPTH = 1, C_FEED = 3, C_PROT = 7, C_RN = 8, C_MODE = 9 };

/* the share of a layer's time, at its end, that is its tail: where the
 * loop in control is judged (tune's margins take the same tail) */
#define TAIL 0.4

/* one layer's rows [i0, i1) and what they give */
typedef struct {
    size_t i0, i1;
    int layer;
    int mode;          /* the loop in control over the tail: 0 R/N, 1 Prot */
    int col;           /* the signal judged */
    double sp;         /* its set-point, core units */
    double over, settle, iae;
} layer_fig;

/* the loop in control over the last TAIL of rows [i0, i1)'s time: the
 * one that held it longest */
static int tail_mode(const drl_rec *r, size_t i0, size_t i1)
{
    double t0 = r->rows[i0].t, t1 = r->rows[i1 - 1].t;
    double from = t1 - TAIL * (t1 - t0), prot = 0, rn = 0;
    for (size_t i = i0; i < i1; i++) {
        if (r->rows[i].t < from) continue;
        double dt = i + 1 < i1 ? r->rows[i + 1].t - r->rows[i].t : 0;
        if (i + 1 == i1 && prot == 0 && rn == 0) dt = 1; /* one row */
        if (r->rows[i].mode > 0.5) prot += dt;
        else rn += dt;
    }
    return prot > rn;
}

/* overshoot, settling and IAE of f->col against f->sp over its rows */
static void figures(const drl_rec *r, layer_fig *f, double band)
{
    size_t off = drl_col_offset[f->col];
    /* the peak at the plant rate: each row's envelope (peak's rule) */
    double peak = -INFINITY;
    for (size_t i = f->i0; i < f->i1; i++) {
        double y = drl_row_col(&r->rows[i], off);
        if (r->env && f->col >= DRL_ENV_COL0)
            y = r->env[i].hi[f->col - DRL_ENV_COL0];
        if (y > peak) peak = y;
    }
    f->over = peak > f->sp ? peak - f->sp : 0;
    /* settled: inside the band from a row on to the layer's last row */
    double tol = band * fabs(f->sp);
    size_t last_out = (size_t)-1;
    for (size_t i = f->i0; i < f->i1; i++)
        if (fabs(drl_row_col(&r->rows[i], off) - f->sp) > tol) last_out = i;
    if (last_out == (size_t)-1) f->settle = 0;
    else if (last_out + 1 >= f->i1) f->settle = NAN;
    else f->settle = r->rows[last_out + 1].t - r->rows[f->i0].t;
    /* each logged interval in the layer of its end, by the trapezoid:
     * the layers' IAEs add up to the run's */
    double iae = 0;
    for (size_t i = f->i0 > 0 ? f->i0 : 1; i < f->i1; i++) {
        double e0 = fabs(drl_row_col(&r->rows[i - 1], off) - f->sp);
        double e1 = fabs(drl_row_col(&r->rows[i], off) - f->sp);
        /* a field log's row before the first reading holds no error */
        if (isfinite(e0) && isfinite(e1))
            iae += 0.5 * (e0 + e1) * (r->rows[i].t - r->rows[i - 1].t);
    }
    f->iae = iae;
}

static value fig_record(interp *in, const node *at, const runres *run,
                        const layer_fig *f, int placeholder)
{
    const drl_rec *r = &run->rec;
    const drl_strata *s = run->strata;
    double sc = un_col_scale(f->col);
    dim d = un_col_dim(f->col);
    value rec = ev_rec_new(in, at, 14);
    ev_rec_put(&rec, "layer", ev_num(f->layer + 1, DIM_NONE), at);
    const char *rock = s->rock[f->layer].name, *mode = f->mode ? "prot" : "rn",
               *sig = drl_col_names[f->col];
    ev_rec_put(&rec, "rock", ev_str(rock, strlen(rock)), at);
    double from = NAN, to = NAN, start = NAN;
    if (!placeholder) {
        from = f->layer > 0 ? s->top[f->layer] : r->rows[f->i0].depth;
        if (from < r->rows[0].depth) from = r->rows[0].depth;
        to = f->i1 < r->n ? s->top[f->layer + 1] : r->rows[r->n - 1].depth;
        start = r->rows[f->i0].t;
    }
    ev_rec_put(&rec, "from", ev_num(from, DIM_FT), at);
    ev_rec_put(&rec, "to", ev_num(to, DIM_FT), at);
    ev_rec_put(&rec, "start", ev_num(start, DIM_S), at);
    ev_rec_put(&rec, "mode", ev_str(mode, strlen(mode)), at);
    ev_rec_put(&rec, "signal", ev_str(sig, strlen(sig)), at);
    ev_rec_put(&rec, "setpoint", ev_num(f->sp * sc, d), at);
    ev_rec_put(&rec, "overshoot", ev_num(placeholder ? NAN : f->over * sc, d), at);
    ev_rec_put(&rec, "overshoot_pct",
            ev_num(placeholder ? NAN : 100 * f->over / fabs(f->sp), DIM_NONE),
            at);
    /* never settled: an infinite time (MATLAB's stepinfo gives NaN, which
     * here means a run not simulated), so 'settling < 5 s' reads right */
    double st = placeholder ? NAN : isnan(f->settle) ? INFINITY : f->settle;
    ev_rec_put(&rec, "settling", ev_num(st, DIM_S), at);
    ev_rec_put(&rec, "settled", ev_bool(placeholder || !isnan(f->settle)), at);
    ev_rec_put(&rec, "iae", ev_num(placeholder ? NAN : f->iae * sc,
                                dim_mul(d, DIM_S)), at);
    /* IAE of the relative error, in s: tune's iae term, and one unit
     * whichever loop a run alone is judged on */
    ev_rec_put(&rec, "iae_rel", ev_num(placeholder ? NAN : f->iae / fabs(f->sp),
                                    DIM_S), at);
    return rec;
}

/* the set-point of column col under the run's controller, core units */
static double preset_of(interp *in, const node *at, const runres *run, int col)
{
    if (!run->ctl)
        ev_error(in, at, "layer_metrics: run %.*s has no controller (open "
                 "loop or a log read back): give its set-point, as in "
                 "'setpoint = 0.5 in/rev'", run->nlen, run->name);
    return col == C_RN ? run->ctl->p.rn_set : run->ctl->p.pr_set;
}

static value b_layer_metrics(interp *in, const node *call, int argc,
                             const value *argv, const char *const *names,
                             const int *nlens)
{
    BI_BEGIN("layer_metrics");
    const value *x = bi_need(&a, "of", 0);
    if (x->k != V_RUN && x->k != V_SIGNAL)
        ev_error(in, bi_where(&a, 0), "layer_metrics: expected a run (the "
                 "loop in control, layer by layer) or a run's signal, such "
                 "as 'r.rn'");
    runres *run = x->run;
    int col = x->k == V_SIGNAL ? x->col : -1;
    int isp = bi_find(&a, "setpoint", 1);
    double sp = NAN;
    if (isp >= 0) {
        if (col < 0)
            ev_error(in, bi_where(&a, isp), "layer_metrics: a set-point goes "
                     "with a signal, as in 'layer_metrics(r.rn, setpoint = "
                     "0.5 in/rev)'; a run alone is judged against its "
                     "controller's presets");
        sp = bi_num(&a, "setpoint", 1, un_col_dim(col)) / un_col_scale(col);
    }
    double band = bi_num_or(&a, "band", 2, DIM_NONE, 0.02);
    bi_done(&a, "a run or signal, setpoint and band");
    if (!(band > 0 && band < 1))
        ev_error(in, bi_where(&a, bi_find(&a, "band", 2)), "layer_metrics: "
                 "'band' is a fraction of the set-point in (0, 1), as 0.02 "
                 "for 2 %%; found %g", band);
    if (!run->strata)
        ev_error(in, bi_where(&a, 0), "layer_metrics: run %.*s's layers are "
                 "not known (a log read back)", run->nlen, run->name);
    if (col >= 0 && isnan(sp)) {
        if (col != C_RN && col != C_PROT)
            ev_error(in, bi_where(&a, 0), "layer_metrics: %s has no preset "
                     "set-point; give one, as in 'setpoint = 2000 psi'",
                     drl_col_names[col]);
        sp = preset_of(in, bi_where(&a, 0), run, col);
    }
    if (col < 0 && !run->ctl)
        preset_of(in, bi_where(&a, 0), run, C_RN); /* the error */
    if (col >= 0 && !(fabs(sp) > 0))
        ev_error(in, bi_where(&a, isp), "layer_metrics: a set-point of 0 has "
                 "no band to settle into");

    const drl_strata *s = run->strata;
    value list = ev_nil();
    list.k = V_LIST;
    list.items = ar_alloc(&in->a, (size_t)(s->n + 1) * sizeof(value));
    if (!list.items) ev_oom(in, call);
    if (!run->simulated) { /* check mode: a placeholder for every layer */
        if (!in->dry) in->touched_unsim = 1;
        for (int l = 0; l < s->n; l++) {
            layer_fig f = {0, 0, l, 0, col >= 0 ? col : C_RN,
                           col >= 0 ? sp : NAN, NAN, NAN, NAN};
            list.items[list.n++] = fig_record(in, call, run, &f, 1);
        }
        return list;
    }
    const drl_rec *r = &run->rec;
    int hint = 0;
    size_t i = 0;
    while (i < r->n) {
        layer_fig f;
        memset(&f, 0, sizeof f);
        f.i0 = i;
        f.layer = drl_strata_find(s, r->rows[i].depth, hint);
        hint = f.layer;
        while (i < r->n && drl_strata_find(s, r->rows[i].depth, hint) == f.layer)
            i++;
        f.i1 = i;
        /* a layer of one logged row (the run stopped as it entered, or a
         * layer drilled within one log interval) has no response to judge */
        if (f.i1 - f.i0 < 2) continue;
        f.mode = tail_mode(r, f.i0, f.i1);
        if (col >= 0) {
            f.col = col;
            f.sp = sp;
        } else {
            f.col = f.mode ? C_PROT : C_RN;
            f.sp = preset_of(in, call, run, f.col);
        }
        figures(r, &f, band);
        list.items[list.n++] = fig_record(in, call, run, &f, 0);
        if (list.n > s->n) break; /* depth only grows: cannot happen */
    }
    return list;
}

static const builtin lm_builtins[] = {
    {"layer_metrics", "layer_metrics(run or signal, setpoint, band = 0.02)",
     "per rock layer the run drilled: the loop in control, overshoot past "
     "the set-point, settling time into the band, IAE (a list of records)",
     b_layer_metrics},
};

const ev_lib lm_lib = {lm_builtins, EV_COUNT(lm_builtins), NULL, 0};
