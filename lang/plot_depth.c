/* plot_depth.c - logs drawn by depth, as MWD logs are (stmt_plot.c's
 * plot { data: LOG }, and plots and reports of a depth log read back):
 * depth down the page, a track per quantity - ROP on a log scale (its
 * errors are multiplicative), the bit's load (feed pressure W or weight
 * on bit), N, Prot or torque - the layer tops across them, and with a
 * model its rock laws at each depth: R = a1 W^a2 N^a3 and Prot = a6 W^a7
 * + c0 + c1 N of the layer there, on the log's own W and N (no dynamics:
 * a depth log has no time to run them on). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "plot/drl_plot.h"
#include "plot_depth.h"

/* a log as the figure takes it: depth and each signal it has, by sample */
typedef struct {
    size_t n;
    double *depth;
    double *sig[DRL_MEAS_NSIG]; /* NULL: not in the log */
    char name[64];
} pdlog;

#define PD_MAXLOG 8

/* the tracks of an MWD log, in the order they are drawn */
static const int mwd[] = {6, 3, DRL_MEAS_WOB, 5, 7, DRL_MEAS_TORQUE};

/* a track's scale, short: six must fit across a page */
static const char *track_label(int s, char *buf, size_t n)
{
    switch (s) {
    case 6: return "ROP (ft/hr)";
    case 3: return "feed W (psi)";
    case DRL_MEAS_WOB: return "WOB (lbf)";
    case 5: return "N (rpm)";
    case 7: return "Prot (psi)";
    case DRL_MEAS_TORQUE: return "torque (ft*lbf)";
    default:
        snprintf(buf, n, "%s (%s)", drl_meas_signal_name(s),
                 drl_meas_signal_unit(s)[0] ? drl_meas_signal_unit(s) : "-");
        return buf;
    }
}

static double *arr(interp *in, const node *st, size_t n)
{
    double *a = ar_alloc(&in->a, (n ? n : 1) * sizeof *a);
    if (!a) ev_oom(in, st);
    return a;
}

int pd_is_depth_log(const runres *r)
{
    /* a run simulated or a time log read back has its time */
    return r->log || ((r->absent & 1u) && !(r->absent & 2u));
}

static void log_of_meas(interp *in, const node *st, const drl_meas *m,
                        const char *name, pdlog *L)
{
    memset(L, 0, sizeof *L);
    snprintf(L->name, sizeof L->name, "%s", name);
    const float *d = drl_meas_series(m, 1);
    if (!m->by_depth && !d)
        ev_error(in, st, "plot: the log %s is indexed by time and has no depth "
                 "column: it cannot be drawn by depth", name);
    L->n = m->n;
    L->depth = arr(in, st, m->n);
    for (size_t i = 0; i < m->n; i++)
        L->depth[i] = m->by_depth ? m->x0 + (double)i * m->dx : d[i];
    for (int s = 2; s < DRL_MEAS_NSIG; s++) {
        const float *v = drl_meas_series(m, s);
        if (!v) continue;
        L->sig[s] = arr(in, st, m->n);
        for (size_t i = 0; i < m->n; i++) L->sig[s][i] = v[i];
    }
}

static void log_of_run(interp *in, const node *st, const runres *r, pdlog *L)
{
    char name[64];
    snprintf(name, sizeof name, "%.*s", r->nlen, r->name);
    if (r->log) {
        log_of_meas(in, st, r->log, name, L);
        return;
    }
    memset(L, 0, sizeof *L);
    snprintf(L->name, sizeof L->name, "%s", name);
    L->n = r->rec.n;
    L->depth = arr(in, st, L->n);
    for (size_t i = 0; i < L->n; i++) L->depth[i] = r->rec.rows[i].depth;
    for (int c = 2; c < DRL_NCOLS; c++) {
        if (r->absent & (1u << c)) continue;
        L->sig[c] = arr(in, st, L->n);
        for (size_t i = 0; i < L->n; i++) L->sig[c][i] = drl_row_get(&r->rec.rows[i], c);
    }
}

/* the signals the tracks draw: those named, each one some log has, or
 * the MWD ones any log has */
static int tracks_of(interp *in, const node *st, const char *name, const pdlog *L,
                     int nl, const value *sv, int *sig)
{
    int n = 0;
    if (!sv) {
        for (size_t k = 0; k < sizeof mwd / sizeof mwd[0]; k++) {
            int any = 0;
            for (int j = 0; j < nl; j++) any |= L[j].sig[mwd[k]] != NULL;
            if (any) sig[n++] = mwd[k];
        }
        if (!n)
            ev_error(in, st, "plot %s: the log has none of rop, feed, wob, rpm, prot, "
                     "torque to draw by depth", name);
        return n;
    }
    if (sv->k != V_LIST || sv->n < 1)
        ev_error(in, ev_at(sv, st), "plot %s: 'signals' is a list of signal names, "
                 "as [\"rop\", \"wob\"]", name);
    for (int i = 0; i < sv->n; i++) {
        const value *v = &sv->items[i];
        char b[32] = "";
        if (v->k == V_STR) snprintf(b, sizeof b, "%.*s", v->slen, v->s);
        int s = drl_meas_signal_find(b);
        char sg[48];
        if (s < 2)
            ev_error(in, ev_at(v, st), "plot %s: no signal '%s' to draw by depth%s "
                     "(rop, feed, wob, rpm, prot, torque, feed_cmd, rpm_cmd, rn, mode, "
                     "mse)", name, b, ev_suggest_signal(sg, sizeof sg, b, (int)strlen(b)));
        int any = 0;
        for (int j = 0; j < nl; j++) any |= L[j].sig[s] != NULL;
        if (!any)
            ev_error(in, ev_at(v, st), "plot %s: the log%s %s no '%s'", name,
                     nl > 1 ? "s" : "", nl > 1 ? "have" : "has", b);
        int seen = 0;
        for (int k = 0; k < n; k++) seen |= sig[k] == s;
        if (seen) continue;
        if (n == DRL_PLOT_MAXPANEL)
            ev_error(in, ev_at(v, st), "plot %s: at most %d tracks", name,
                     DRL_PLOT_MAXPANEL);
        sig[n++] = s;
    }
    return n;
}

/* the window's depths, checked: a depth log has no time */
static void window_of(interp *in, const node *st, const char *name, const value *w,
                      double *lo, double *hi)
{
    *lo = -INFINITY;
    *hi = INFINITY;
    if (!w) return;
    if (w->k != V_WINDOW || !w->b)
        ev_error(in, ev_at(w, st), "plot %s: a log drawn by depth takes 'window' as "
                 "depth a .. b", name);
    *lo = w->x;
    *hi = w->hi;
}

/* the series of signal s of log L, inside the window, on a log scale
 * only what is above zero */
static const double *series_of(interp *in, const node *st, const pdlog *L, int s,
                               double lo, double hi, int logy)
{
    double *y = arr(in, st, L->n);
    for (size_t i = 0; i < L->n; i++) {
        double v = L->sig[s][i], d = L->depth[i];
        y[i] = d >= lo && d <= hi && (!logy || v > 0) ? v : NAN;
    }
    return y;
}

static int any_finite(const double *y, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (isfinite(y[i])) return 1;
    return 0;
}

/* the model's rock laws at each depth of the log, on its W and N */
typedef struct {
    const double *rop, *prot, *torque; /* by sample of the log; NULL: none */
    const drl_strata *strata;
    char label[80];
} pdmodel;

static void model_of(interp *in, const node *st, const char *name, const value *mv,
                     const drl_meas *m, pdmodel *pm)
{
    memset(pm, 0, sizeof *pm);
    drl_model md;
    int r = ms_model_of(in, ev_at(mv, st), mv, &md);
    if (r == -1) {
        char b[64];
        ev_error(in, ev_at(mv, st), "plot %s: 'model' is a model, found %s", name,
                 ev_kindname(mv, b, sizeof b));
    }
    if (r < 0) return;
    if (!md.strata || md.strata->n < 1)
        ev_error(in, ev_at(mv, st), "plot %s: the model has no strata", name);
    const node *at = mv->at;
    if (at && at->k == N_NAME)
        snprintf(pm->label, sizeof pm->label, "model %.*s", at->u.str.len, at->u.str.s);
    else
        snprintf(pm->label, sizeof pm->label, "model");
    drl_depthlog dl;
    drl_err e;
    if (drl_depth_inputs(&dl, m, &md.drill.cfg, &e))
        ev_error(in, ev_at(mv, st), "plot %s: the model on the log: %s", name, e.msg);
    /* into the arena before anything can unwind past dl */
    double *rop = ar_alloc(&in->a, (dl.n ? dl.n : 1) * sizeof *rop);
    double *prot = dl.prot ? ar_alloc(&in->a, (dl.n ? dl.n : 1) * sizeof *prot) : NULL;
    double *tq = dl.prot ? ar_alloc(&in->a, (dl.n ? dl.n : 1) * sizeof *tq) : NULL;
    if (!rop || (dl.prot && (!prot || !tq))) {
        drl_depth_free(&dl);
        ev_oom(in, st);
    }
    const drl_plantcfg *c = &md.drill.cfg;
    int hint = 0;
    for (size_t i = 0; i < dl.n; i++) {
        rop[i] = NAN;
        if (prot) prot[i] = tq[i] = NAN;
        if (!drl_depth_usable(&dl, i)) continue;
        hint = drl_strata_find(md.strata, dl.depth[i], hint);
        drl_rockout o;
        drl_rock_eval(&md.strata->rock[hint], dl.w[i], dl.rpm[i], &o);
        if (o.rop > 0 && isfinite(o.rop)) rop[i] = o.rop;
        if (prot) {
            prot[i] = o.pdist + c->c0 + c->c1 * dl.rpm[i];
            tq[i] = prot[i] * c->ftlbf_per_psi;
        }
    }
    drl_depth_free(&dl);
    pm->rop = rop;
    pm->prot = prot;
    pm->torque = tq;
    pm->strata = md.strata;
}

/* the figure: a track per signal, each log in its colour, the model in
 * the next; the layer tops of the strata across */
static void draw(interp *in, const node *st, const char *name, const pdlog *L, int nl,
                 const pdmodel *pm, const pd_opts *o, drl_plot *p)
{
    int sig[DRL_PLOT_MAXPANEL];
    int nt = tracks_of(in, st, name, L, nl, o->signals, sig);
    double lo, hi;
    window_of(in, st, name, o->window, &lo, &hi);
    p->tracks = 1;
    snprintf(p->xlabel, sizeof p->xlabel, "depth (ft)");
    double dmin = INFINITY, dmax = -INFINITY;
    for (int k = 0; k < nt; k++) {
        char b[64];
        int s = sig[k];
        int t = drl_plot_panel_add(p, track_label(s, b, sizeof b));
        p->panel[t].logy = s == 6;
        for (int j = 0; j < nl; j++) {
            if (!L[j].sig[s]) continue;
            const double *y = series_of(in, st, &L[j], s, lo, hi, s == 6);
            if (!any_finite(y, L[j].n))
                ev_error(in, o->window ? ev_at(o->window, st) : st, "plot %s: the log "
                         "%s has no %s to draw%s", name, L[j].name,
                         drl_meas_signal_name(s), s == 6 ? " (above zero, on the log "
                         "scale)" : o->window ? " in the window" : "");
            /* one log alone needs no key */
            int q = drl_plot_series_add(p, t, nl > 1 || pm ? L[j].name : "", L[j].depth,
                                        y, L[j].n, 1);
            p->panel[t].ser[q].colour = 1 + j;
            for (size_t i = 0; i < L[j].n; i++)
                if (isfinite(y[i])) {
                    if (L[j].depth[i] < dmin) dmin = L[j].depth[i];
                    if (L[j].depth[i] > dmax) dmax = L[j].depth[i];
                }
        }
        const double *my = !pm ? NULL : s == 6 ? pm->rop : s == 7 ? pm->prot
                           : s == DRL_MEAS_TORQUE ? pm->torque : NULL;
        if (my) {
            double *y = arr(in, st, L[0].n);
            for (size_t i = 0; i < L[0].n; i++)
                y[i] = L[0].depth[i] >= lo && L[0].depth[i] <= hi ? my[i] : NAN;
            if (any_finite(y, L[0].n)) {
                int q = drl_plot_series_add(p, t, pm->label, L[0].depth, y, L[0].n, 1);
                p->panel[t].ser[q].colour = 1 + nl;
                p->panel[t].ser[q].dash = 1; /* the log shows through */
            }
        }
    }
    if (o->window) {
        p->xlo = lo;
        p->xhi = hi;
        dmin = lo;
        dmax = hi;
    }
    /* the layers the drawn depths cross, cut to them */
    const drl_strata *sa = o->strata ? o->strata : pm ? pm->strata : NULL;
    if (!o->layers || !sa || !(dmax > dmin)) return;
    for (int i = 0; i < sa->n && p->nband < DRL_PLOT_MAXBAND; i++) {
        double a = sa->top[i], b = i + 1 < sa->n ? sa->top[i + 1] : dmax;
        if (a < dmin) a = dmin;
        if (b > dmax) b = dmax;
        if (!(b > a)) continue;
        p->band[p->nband].lo = a;
        p->band[p->nband].hi = b;
        snprintf(p->band[p->nband].label, sizeof p->band[0].label, "%s",
                 sa->rock[i].name);
        p->nband++;
    }
}

void pd_data(interp *in, const node *st, const char *name, const value *data,
             const value *model, const pd_opts *o, drl_plot *p)
{
    const value *lv = data->k == V_REC ? ev_field(data, "log") : NULL;
    if (!lv) {
        char b[64];
        ev_error(in, ev_at(data, st), "plot %s: 'data' is a data log (a data "
                 "statement's name), found %s", name, ev_kindname(data, b, sizeof b));
    }
    const measres *ml = ev_want_obj(in, ev_at(data, st), lv, O_DATA, "plot: 'data'");
    if (model && !(model->k == V_OBJ && model->ok == O_MODEL)) {
        char b[64];
        ev_error(in, ev_at(model, st), "plot %s: 'model' is a model, found %s", name,
                 ev_kindname(model, b, sizeof b));
    }
    double lo, hi;
    window_of(in, st, name, o->window, &lo, &hi);
    if (in->dry) return;
    pdlog L;
    log_of_meas(in, ev_at(data, st), &ml->m, ml->name, &L);
    pdmodel pm;
    if (model) model_of(in, st, name, model, &ml->m, &pm);
    draw(in, st, name, &L, 1, model ? &pm : NULL, o, p);
}

void pd_runs(interp *in, const node *st, const char *name, const runres *const *runs,
             int nruns, const pd_opts *o, drl_plot *p)
{
    if (nruns > PD_MAXLOG)
        ev_error(in, st, "plot %s: at most %d depth logs a figure", name, PD_MAXLOG);
    pdlog L[PD_MAXLOG];
    for (int i = 0; i < nruns; i++) log_of_run(in, st, runs[i], &L[i]);
    /* the run's own layers when it knows them (load_log's strata) */
    pd_opts oo = *o;
    for (int i = 0; !oo.strata && i < nruns; i++) oo.strata = runs[i]->strata;
    draw(in, st, name, L, nruns, NULL, &oo, p);
}
