/* lib_loop.c - loop analysis: margins(run), each feed loop of a simulated
 * closed-loop run linearised (src/loop) at the operating point of each
 * layer's tail, or of one depth, time or window, as a table of records */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "loop/drl_loop.h"
#include "libs.h"

/* a margins() row's fields, in order: the checker has none to check (the
 * builtin makes them), drl help and the reference list them */
#define MARGINS_FIELDS(X)                                                    \
    X("layer", "a string", "the rock")                                       \
    X("from", "a depth (ft)", "the layer's top (of a point: its depth)")     \
    X("loop", "a string", "\"rn\" (R/N) or \"prot\" (Prot)")                 \
    X("active", "true or false", "this loop is the one in control there")  \
    X("mode", "a number", "the supervisor's mode there: 0 R/N, 1 Prot")    \
    X("gm_db", "a number (dB)", "gain margin; inf: the phase never reaches " \
      "-180 degrees")                                                        \
    X("pm_deg", "a number (degrees)", "phase margin; inf: |L| never reaches 1") \
    X("dm", "a time (s)", "delay margin: the delay that would destabilise") \
    X("ms", "a number", "the peak of the sensitivity |S|")                   \
    X("fc", "a frequency (Hz)", "the gain crossover (nothing when none)")   \
    X("bw", "a frequency (Hz)", "closed-loop bandwidth, |T| 3 dB down "      \
      "(nothing: not below the Nyquist frequency)")                          \
    X("f180", "a frequency (Hz)", "where the phase crosses -180 degrees "    \
      "(nothing when it does not)")                                          \
    X("stable", "true or false", "the linear closed loop is stable")        \
    X("w0", "a pressure (psi)", "the feed pressure there (tail mean)")     \
    X("n0", "a speed (rpm)", "the rotary speed there (tail mean)")          \
    X("slope", "a number", "d(measured)/d(feed): in/rev per psi (rn), psi " \
      "per psi (prot)")                                                      \
    X("source", "a run", "the run it was taken from")
static const ev_fdoc row_fd[] = {MARGINS_FIELDS(EV_FDOC)};
enum { NROW = EV_COUNT(row_fd) };

/* an operating point: the layer's index, where it was taken, w0 (psi),
 * n0 (rpm), the mode */
typedef struct {
    int layer;
    double from, w0, n0;
    int mode;
} oppoint;

/* a frequency the core gives as NaN when there is none: nothing */
static value hzv(double x)
{
    return isnan(x) ? ev_nil() : ev_num(x, DIM_HZ);
}

/* why a run has no loop to linearise, or NULL */
static const char *no_loop(const runres *r)
{
    if (r->file) return "is a log read back: it has no drill model or "
                        "controller to linearise";
    if (!r->drill || !r->strata) return "was not simulated from a drill "
                                        "model (a field run): nothing to "
                                        "linearise";
    if (!r->ctl) return "is open loop ('feed', no 'controller'): it has no "
                        "loop to linearise";
    return NULL;
}

runres *lo_loop_run(interp *in, const node *at, const value *v,
                    const char *what)
{
    char b[64];
    if (v->k != V_RUN)
        ev_error(in, ev_at(v, at), "%s: expected a closed-loop run, such as "
                 "'sec7_4', found %s", what, ev_kindname(v, b, sizeof b));
    runres *r = v->run;
    const char *why = no_loop(r);
    if (why)
        ev_error(in, ev_at(v, at), "%s: run %.*s %s", what, r->nlen, r->name,
                 why);
    return r;
}

/* the run's runtime drill, built once (it is large: the actuators'
 * histories) */
static const drl_drill *drill_of(interp *in, const node *at, runres *r)
{
    if (!r->loop_drill) {
        drl_drill *d = bi_mkobj(in, at, sizeof *d);
        lp_drill_build(in, at, r->drill, d);
        r->loop_drill = d;
    }
    return r->loop_drill;
}

/* the loop of kind k at p in run r, and its margins; a core error is
 * located at 'at' and names the point */
static void loop_at(interp *in, const node *at, runres *r, int k,
                    const oppoint *p, drl_loop *l, drl_margins *m,
                    const char *what)
{
    const drl_drill *d = drill_of(in, at, r);
    const drl_pivcfg *piv = k == DRL_LOOP_RN ? &r->ctl->rn : &r->ctl->prot;
    drl_err e;
    /* the row's n0 is the speed logged; the loop takes the actuator's */
    const drl_rock *rk = &r->strata->rock[p->layer];
    drl_status st = drl_loop_at(l, (drl_loop_kind)k, d, rk, p->w0,
                                drl_loop_nact(d, rk, p->w0, p->n0), piv, &e);
    if (!st) st = drl_loop_margins(l, m, &e);
    if (st)
        ev_error(in, at, "%s: run %.*s, %s at %.3f ft (%s loop, %.0f psi, "
                 "%.0f rpm): %s", what, r->nlen, r->name,
                 r->strata->rock[p->layer].name, p->from,
                 k == DRL_LOOP_RN ? "R/N" : "Prot", p->w0, p->n0, e.msg);
}

static value row_of(interp *in, const node *at, runres *r, int k,
                    const oppoint *p, int placeholder)
{
    drl_loop l;
    drl_margins m;
    double nan = NAN;
    if (placeholder) {
        memset(&l, 0, sizeof l);
        l.slope = nan;
        m = (drl_margins){nan, nan, nan, nan, nan, nan, nan, nan, 1};
    } else {
        loop_at(in, at, r, k, p, &l, &m, "margins");
    }
    value row = ev_rec_new(in, at, NROW);
    row.at = at;
    const drl_rock *rk = &r->strata->rock[p->layer];
    value run = ev_nil();
    run.k = V_RUN;
    run.run = r;
    const char *kn = k == DRL_LOOP_RN ? "rn" : "prot";
    /* a placeholder's frequencies stay numbers, so that the script's
     * uses of them check */
    value v[NROW] = {
        ev_str(rk->name, strnlen(rk->name, sizeof rk->name)),
        ev_num(p->from, DIM_FT),
        ev_str(kn, strlen(kn)),
        ev_bool(p->mode == k),
        ev_num(p->mode, DIM_NONE),
        ev_num(m.gm_db, DIM_NONE),
        ev_num(m.pm_deg, DIM_NONE),
        ev_num(m.dm, DIM_S),
        ev_num(m.ms, DIM_NONE),
        placeholder ? ev_num(nan, DIM_HZ) : hzv(m.fc),
        placeholder ? ev_num(nan, DIM_HZ) : hzv(m.bw),
        placeholder ? ev_num(nan, DIM_HZ) : hzv(m.f180),
        ev_bool(m.stable),
        ev_num(p->w0, DIM_PSI),
        ev_num(p->n0 * (1.0 / 60.0), DIM_RPM),
        ev_num(l.slope, DIM_NONE),
        run,
    };
    for (int i = 0; i < NROW; i++) ev_rec_put(&row, row_fd[i].name, v[i], at);
    return row;
}

/* the operating point of the rows [i0, i1): means of feed and rpm, the
 * mode their mean rounds to; 0 when there are none */
static int point_of(const drl_rec *rec, drl_window w, oppoint *p)
{
    p->w0 = drl_q_mean(rec, 3, w);
    p->n0 = drl_q_mean(rec, 5, w);
    double md = drl_q_mean(rec, 9, w);
    if (isnan(p->w0) || isnan(p->n0) || isnan(md)) return 0;
    p->mode = md >= 0.5;
    return 1;
}

value lo_margins(interp *in, const node *at, runres *r, const value *where,
                 int placeholder)
{
    const drl_strata *sa = r->strata;
    oppoint pt[DRL_STRATA_MAX];
    int np = 0;
    placeholder |= !r->simulated || r->rec.n == 0;
    if (placeholder && !in->dry) in->touched_unsim = 1;
    if (where && placeholder) {
        /* one point, somewhere: the real pass finds it */
        pt[np++] = (oppoint){0, sa->top[0], NAN, NAN, 0};
    } else if (where && where->k == V_WINDOW) {
        drl_window w = {where->b ? 1 : 0, where->x, where->hi};
        oppoint *p = &pt[np];
        if (!point_of(&r->rec, w, p))
            ev_error(in, ev_at(where, at), "margins: run %.*s has no rows in the "
                     "window", r->nlen, r->name);
        /* the window's rock: where its rows' mean depth lies */
        double dm = drl_q_mean(&r->rec, 1, w);
        p->from = where->b ? where->x : dm;
        p->layer = drl_strata_find(sa, dm, 0);
        np++;
    } else if (where) {
        int xcol = dim_eq(where->d, DIM_FT) ? 1 : 0;
        const drl_rec *rec = &r->rec;
        size_t i = 0;
        while (i < rec->n && drl_row_get(&rec->rows[i], xcol) < where->x) i++;
        if (i == rec->n)
            ev_error(in, ev_at(where, at), "margins: run %.*s never reached %g %s",
                     r->nlen, r->name, where->x, xcol ? "ft" : "s");
        const drl_row *row = &rec->rows[i];
        pt[np++] = (oppoint){drl_strata_find(sa, row->depth, 0), row->depth,
                             row->feed, row->rpm, row->mode >= 0.5};
    } else {
        double dend = placeholder ? INFINITY : r->rec.rows[r->rec.n - 1].depth;
        for (int l = 0; l < sa->n; l++) {
            /* the last layer ends at the stack's declared bottom, when
             * it has one, so its tail is the tails stdlib's */
            double lo = sa->top[l],
                   hi = l + 1 < sa->n ? sa->top[l + 1]
                        : sa->bottom > lo ? sa->bottom : dend;
            if (placeholder) {
                pt[np++] = (oppoint){l, lo, NAN, NAN, 0};
                continue;
            }
            if (!(hi > lo) || lo >= dend) continue;
            if (hi > dend) hi = dend;
            /* the tail: the layer's last 40 %, as the report's table */
            drl_window w = {1, lo + 0.6 * (hi - lo), hi};
            oppoint p = {l, lo, 0, 0, 0};
            if (point_of(&r->rec, w, &p)) pt[np++] = p;
        }
        if (!np)
            ev_error(in, at, "margins: run %.*s has no rows in any layer's tail",
                     r->nlen, r->name);
    }
    value list = ev_nil();
    list.k = V_LIST;
    list.items = bi_mkobj(in, at, (size_t)(2 * np) * sizeof(value));
    list.at = at;
    for (int i = 0; i < np; i++)
        for (int k = 0; k < 2; k++)
            list.items[list.n++] = row_of(in, at, r, k, &pt[i], placeholder);
    return list;
}

static value b_margins(interp *in, const node *call, int argc,
                       const value *argv, const char *const *names,
                       const int *nlens)
{
    BI_BEGIN("margins");
    const value *rv = bi_need(&a, "run", 0);
    int wi = bi_find(&a, "where", 1);
    bi_done(&a, "run and where (a depth, a time or a window)");
    runres *r = lo_loop_run(in, call, rv, "margins");
    const value *where = wi >= 0 ? &argv[wi] : NULL;
    if (where) {
        if (where->k == V_RANGE)
            ev_error(in, bi_where(&a, wi), "margins: a window needs 'depth' or "
                     "'time' in front of its range, as in 'depth 1 ft .. 2 ft'");
        int ok = where->k == V_WINDOW ||
                 (where->k == V_NUM && (dim_eq(where->d, DIM_FT) ||
                                        dim_eq(where->d, DIM_S)));
        if (!ok) {
            char b[64];
            ev_error(in, bi_where(&a, wi), "margins: 'where' is a depth (ft), a "
                     "time (s) or a window (depth a .. b, time a .. b), found %s",
                     ev_kindname(where, b, sizeof b));
        }
    }
    /* a where read off a run not simulated: placeholders */
    int unsim = where && (isnan(where->x) ||
                          (where->k == V_WINDOW && isnan(where->hi)));
    return lo_margins(in, call, r, where, unsim);
}

int lo_row_loop(interp *in, const node *at, const value *row, drl_loop *l,
                drl_margins *m, char *label, size_t n)
{
    const value *rv = row->k == V_REC ? ev_field(row, "source") : NULL;
    const value *fv = rv ? ev_field(row, "from") : NULL;
    const value *kv = fv ? ev_field(row, "loop") : NULL;
    const value *wv = kv ? ev_field(row, "w0") : NULL;
    const value *nv = wv ? ev_field(row, "n0") : NULL;
    const value *mv = nv ? ev_field(row, "mode") : NULL;
    int k = kv && ev_field(row, "loop")->k == V_STR
                ? (kv->slen == 2 && !memcmp(kv->s, "rn", 2)     ? 0
                   : kv->slen == 4 && !memcmp(kv->s, "prot", 4) ? 1 : -1)
                : -1;
    char b[64];
    if (!mv || rv->k != V_RUN || fv->k != V_NUM || !dim_eq(fv->d, DIM_FT) ||
        k < 0 || wv->k != V_NUM || !dim_eq(wv->d, DIM_PSI) || nv->k != V_NUM ||
        !dim_eq(nv->d, DIM_RPM) || mv->k != V_NUM)
        ev_error(in, ev_at(row, at), "plot: expected a row of margins() (a record with "
                 "source, from, loop, w0, n0 and mode), found %s",
                 ev_kindname(row, b, sizeof b));
    runres *r = rv->run;
    const char *why = no_loop(r);
    if (why)
        ev_error(in, ev_at(row, at), "run %.*s %s", r->nlen, r->name, why);
    if (isnan(fv->x) || isnan(wv->x) || isnan(nv->x)) return 0;
    oppoint p = {drl_strata_find(r->strata, fv->x, 0), fv->x, wv->x,
                 nv->x * 60.0, (int)mv->x};
    loop_at(in, ev_at(row, at), r, k, &p, l, m, "plot");
    snprintf(label, n, "%.*s%s%.40s %s", r->nlen, r->name, r->nlen ? " " : "",
             r->strata->rock[p.layer].name, k ? "Prot" : "R/N");
    return 1;
}

static const builtin lo_builtins[] = {
    {"margins", "margins(run, [where])",
     "the gain, phase and delay margins, Ms, crossover and bandwidth of both "
     "feed loops of a closed-loop run, linearised at the tail (last 40 %) of "
     "each layer, or at a depth, time or window: a list of rows, two a point"
     MARGINS_FIELDS(EV_FTEXT),
     b_margins},
};

const ev_lib lo_lib = {lo_builtins, EV_COUNT(lo_builtins), NULL, 0};
