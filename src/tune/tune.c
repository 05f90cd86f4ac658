/* tune.c - the controller tuner: which parameters, the cost's blocks,
 * scenarios, and the search through opt.c.  Each scenario's simulator is
 * built once; an evaluation re-initialises the controller, resets the
 * simulators and streams their rows through the cost, so the search
 * allocates nothing per evaluation. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tune/drl_tune.h"

/* ------------------------------------------------------- parameters */

enum { L_RN, L_PROT, L_PRESETS };
typedef struct {
    const char *name;
    int loop;
    size_t off;
    const char *unit;
} param;

#define PIV(l, f, u) {#l "_" #f, L_##l, offsetof(drl_pivcfg, f), u}
/* loop prefixes in lower case for the names */
#define L_rn L_RN
#define L_prot L_PROT
static const param params[] = {
    PIV(rn, kp, ""), PIV(rn, ki, ""), PIV(rn, kv, ""), PIV(rn, k, ""),
    PIV(rn, tau, "s"), PIV(rn, preload, "psi"), PIV(rn, imin, "psi"),
    PIV(rn, imax, "psi"), PIV(rn, umax, "psi"), PIV(rn, vmax, "psi"),
    PIV(rn, tt, "s"),
    PIV(prot, kp, ""), PIV(prot, ki, ""), PIV(prot, kv, ""), PIV(prot, k, ""),
    PIV(prot, tau, "s"), PIV(prot, preload, "psi"), PIV(prot, imin, "psi"),
    PIV(prot, imax, "psi"), PIV(prot, umax, "psi"), PIV(prot, vmax, "psi"),
    PIV(prot, tt, "s"),
    {"rn_max", L_PRESETS, offsetof(drl_presets, rn_max), "in/rev"},
    {"rn_set", L_PRESETS, offsetof(drl_presets, rn_set), "in/rev"},
    {"pr_max", L_PRESETS, offsetof(drl_presets, pr_max), "psi"},
    {"pr_set", L_PRESETS, offsetof(drl_presets, pr_set), "psi"},
};
#define NPARAMS ((int)(sizeof params / sizeof params[0]))

int drl_tune_nparams(void) { return NPARAMS; }

int drl_tune_param(const char *name, size_t len)
{
    for (int i = 0; i < NPARAMS; i++)
        if (strlen(params[i].name) == len && !memcmp(params[i].name, name, len))
            return i;
    return -1;
}

const char *drl_tune_param_name(int id)
{
    return id >= 0 && id < NPARAMS ? params[id].name : NULL;
}

const char *drl_tune_param_unit(int id)
{
    return id >= 0 && id < NPARAMS ? params[id].unit : NULL;
}

const char *drl_tune_param_list(void)
{
    return "rn_ or prot_ followed by kp, ki, kv, k, tau, preload, imin, imax, "
           "umax, vmax or tt; or the presets rn_max, rn_set, pr_max, pr_set";
}

static double *slot(drl_ctlspec *c, int id)
{
    const param *p = &params[id];
    char *base = p->loop == L_RN     ? (char *)&c->rn
                 : p->loop == L_PROT ? (char *)&c->prot
                                     : (char *)&c->p;
    return (double *)(void *)(base + p->off);
}

double drl_tune_get(const drl_ctlspec *c, int id)
{
    return *slot((drl_ctlspec *)c, id);
}

void drl_tune_set(drl_ctlspec *c, int id, double v) { *slot(c, id) = v; }

/* ------------------------------------------------------- cost */

static const char *const term_names[DRL_NTERMS] = {
    "iae", "ise", "itae", "rn_peak", "prot_over", "time", "effort"};
static const char *const mc_names[DRL_NMC] = {"ms", "pm", "gm"};

const char *drl_mc_name(int k)
{
    return k >= 0 && k < DRL_NMC ? mc_names[k] : NULL;
}
static const char *const limit_names[DRL_NLIMS] = {"prot", "rn", "feed"};

const char *drl_term_name(int t)
{
    return t >= 0 && t < DRL_NTERMS ? term_names[t] : NULL;
}

int drl_term_find(const char *name, size_t len)
{
    for (int i = 0; i < DRL_NTERMS; i++)
        if (strlen(term_names[i]) == len && !memcmp(term_names[i], name, len))
            return i;
    return -1;
}

const char *drl_limit_name(int l)
{
    return l >= 0 && l < DRL_NLIMS ? limit_names[l] : NULL;
}

void drl_costcfg_default(drl_costcfg *c)
{
    memset(c, 0, sizeof *c);
    c->w[DRL_TERM_IAE] = 1;
    c->penalty = 1000;
}

/* ------------------------------------------------------- tuner */

drl_status drl_tuner_init(drl_tuner *t, const drl_ctlspec *start,
                          const drl_costcfg *cost, drl_err *err)
{
    memset(t, 0, sizeof *t);
    t->start = *start;
    t->cost = *cost;
    for (int i = 0; i < DRL_NTERMS; i++)
        if (!(cost->w[i] >= 0) || !isfinite(cost->w[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "cost: the weight of '%s' must be zero or "
                               "positive, got %g", term_names[i], cost->w[i]);
    for (int i = 0; i < DRL_NLIMS; i++)
        if (isnan(cost->limit[i]) || isinf(cost->limit[i]))
            return drl_err_set(err, DRL_EINVAL, "limits: '%s' must be finite",
                               limit_names[i]);
    if (cost->window && !(cost->win_lo <= cost->win_hi))
        return drl_err_set(err, DRL_EINVAL, "cost: the window %g .. %g is "
                           "empty", cost->win_lo, cost->win_hi);
    const double mb[DRL_NMC] = {cost->ms_max, cost->pm_min, cost->gm_min};
    for (int i = 0; i < DRL_NMC; i++)
        if (!(mb[i] >= 0) || !isfinite(mb[i]))
            return drl_err_set(err, DRL_EINVAL, "constraints: '%s' must be "
                               "zero (none) or positive, got %g", mc_names[i],
                               mb[i]);
    if (cost->ms_max > 0 && !(cost->ms_max > 1))
        return drl_err_set(err, DRL_EINVAL, "constraints: 'ms' is the peak of "
                           "|S|, which no loop keeps below 1; got %g",
                           cost->ms_max);
    if (!(cost->penalty >= 0) || !isfinite(cost->penalty))
        return drl_err_set(err, DRL_EINVAL,
                           "cost: the penalty weight must be zero or positive");
    drl_status st = drl_ctl_init(&t->ctl, &start->rn, &start->prot, &start->p,
                                 start->logic, start->bumpless, err);
    if (st) return st;
    t->rn_ref = start->p.rn_set;
    t->pr_ref = start->p.pr_set;
    t->u_ref = start->rn.umax > start->prot.umax ? start->rn.umax
                                                  : start->prot.umax;
    if (!(t->u_ref > 0)) t->u_ref = 1;
    if (cost->ms_max > 0 || cost->pm_min > 0 || cost->gm_min > 0)
        t->cost.margins = 1;
    return DRL_OK;
}

drl_status drl_tuner_vary(drl_tuner *t, int id, double lo, double hi,
                          int logscale, drl_err *err)
{
    if (id < 0 || id >= NPARAMS)
        return drl_err_set(err, DRL_EINVAL, "no tunable parameter %d", id);
    for (int i = 0; i < t->nvar; i++)
        if (t->var[i].id == id)
            return drl_err_set(err, DRL_EINVAL, "'%s' is varied twice",
                               params[id].name);
    if (t->nvar == DRL_OPT_MAXN)
        return drl_err_set(err, DRL_EINVAL, "at most %d parameters are tuned "
                           "at once", DRL_OPT_MAXN);
    if (!isfinite(lo) || !isfinite(hi) || !(lo < hi))
        return drl_err_set(err, DRL_EINVAL,
                           "'%s': the bounds %g .. %g are not an increasing "
                           "range", params[id].name, lo, hi);
    if (logscale && !(lo > 0))
        return drl_err_set(err, DRL_EINVAL,
                           "'%s': a log scale needs a positive lower bound, "
                           "got %g", params[id].name, lo);
    t->var[t->nvar++] = (drl_tune_var){id, lo, hi, logscale};
    return DRL_OK;
}

drl_status drl_tuner_scenario(drl_tuner *t, const drl_simcfg *cfg,
                              const drl_drill *drill, const drl_strata *strata,
                              const drl_sched *rpm, drl_err *err)
{
    if (t->nsc == DRL_TUNE_MAXSC)
        return drl_err_set(err, DRL_EINVAL, "at most %d scenarios",
                           DRL_TUNE_MAXSC);
    drl_sim *ns = realloc(t->sim, (size_t)(t->nsc + 1) * sizeof *ns);
    if (!ns) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    t->sim = ns;
    drl_ctl **nc = realloc(t->sctl, (size_t)(t->nsc + 1) * sizeof *nc);
    if (!nc) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    t->sctl = nc;
    drl_costval *nv = realloc(t->vals, (size_t)(t->nsc + 1) * sizeof *nv);
    if (!nv) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    t->vals = nv;
    drl_fxstate **nf = realloc(t->sfx, (size_t)(t->nsc + 1) * sizeof *nf);
    if (!nf) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    t->sfx = nf;
    nf[t->nsc] = NULL;
    size_t line = 64, sz = (sizeof(drl_ctl) + line - 1) / line * line;
    drl_ctl *c = aligned_alloc(line, sz);
    if (!c) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    *c = t->ctl;
    drl_status st = drl_sim_init(&t->sim[t->nsc], cfg, drill, strata, c, NULL,
                                 rpm, err);
    if (st) {
        free(c);
        return st;
    }
    t->sctl[t->nsc++] = c;
    return DRL_OK;
}

drl_status drl_tuner_effects(drl_tuner *t, const drl_fx *fx, int nfx,
                             double feed_gain, double rot_gain, drl_err *err)
{
    if (t->nsc == 0)
        return drl_err_set(err, DRL_EINVAL, "effects: no scenario to add "
                           "them to");
    drl_sim *sim = &t->sim[t->nsc - 1];
    drl_fxstate **slot = &t->sfx[t->nsc - 1];
    if (!*slot && !(*slot = malloc(sizeof **slot)))
        return drl_err_set(err, DRL_ENOMEM, "out of memory");
    drl_status st = drl_fxstate_init(*slot, fx, nfx, feed_gain, rot_gain,
                                     sim->cfg.dt, err);
    if (!st) st = drl_sim_effects(sim, *slot, err);
    if (st) {
        drl_sim_effects(sim, NULL, NULL);
        free(*slot);
        *slot = NULL;
    }
    return st;
}

void drl_tuner_free(drl_tuner *t)
{
    for (int i = 0; i < t->nsc; i++) {
        free(t->sctl[i]);
        if (t->sfx) free(t->sfx[i]);
    }
    free(t->sim);
    free(t->sctl);
    free(t->vals);
    free(t->sfx);
    t->sim = NULL;
    t->sctl = NULL;
    t->vals = NULL;
    t->sfx = NULL;
    t->nsc = 0;
}

/* A layer's rows in NB time buckets, merged in pairs (the width doubled)
 * whenever the layer outlasts them: its tail's means to within 2/NB of
 * the layer's time, with nothing allocated */
#define NB 64
typedef struct {
    double t0, width;
    int nb;
    double w[NB], n[NB], dt[NB], prot_dt[NB];
} tail_acc;

static void tail_start(tail_acc *ta, double t0)
{
    memset(ta, 0, sizeof *ta);
    ta->t0 = t0;
    ta->width = 0.05;
}

/* n_act: the rotary actuator's output, the speed before the droop
 * (N = n_act - droop Prot), which drl_loop_at takes */
static void tail_add(tail_acc *ta, double t, double dt, const drl_row *r,
                     double n_act)
{
    long k = (long)((t - ta->t0) / ta->width);
    while (k >= NB) {
        for (int i = 0; i < NB / 2; i++) {
            ta->w[i] = ta->w[2 * i] + ta->w[2 * i + 1];
            ta->n[i] = ta->n[2 * i] + ta->n[2 * i + 1];
            ta->dt[i] = ta->dt[2 * i] + ta->dt[2 * i + 1];
            ta->prot_dt[i] = ta->prot_dt[2 * i] + ta->prot_dt[2 * i + 1];
        }
        for (int i = NB / 2; i < NB; i++)
            ta->w[i] = ta->n[i] = ta->dt[i] = ta->prot_dt[i] = 0;
        ta->width *= 2;
        k = (long)((t - ta->t0) / ta->width);
    }
    if (k < 0) k = 0;
    ta->w[k] += r->feed * dt;
    ta->n[k] += n_act * dt;
    ta->dt[k] += dt;
    if (r->mode > 0.5) ta->prot_dt[k] += dt;
    ta->nb++;
}

/* the cost's accumulators, fed one logged row at a time */
typedef struct {
    const drl_tuner *t;
    const drl_strata *strata;
    const drl_drill *drill;
    double t_prev;
    int first, layer, hint;
    double layer_peak;
    double term[DRL_NTERMS];
    double peak[DRL_NLIMS];
    double u_prev;
    /* margins: the layer under way (every row, whatever the window) */
    int seen, mlayer;
    double t_last;
    tail_acc tail;
    drl_costval *out;
    int aborted;
} acc;

/* the layer under way is done: its tail's operating point, the loop in
 * control there, linearised, and its margins */
static void close_margins(acc *a)
{
    tail_acc *ta = &a->tail;
    drl_costval *v = a->out;
    if (ta->nb < 2 || v->nlay >= DRL_STRATA_MAX) return;
    double from = (a->t_last - ta->t0) * (1 - DRL_TAIL);
    double w = 0, n = 0, dt = 0, pdt = 0;
    for (int k = 0; k < NB; k++) {
        if ((k + 1) * ta->width <= from) continue;
        w += ta->w[k];
        n += ta->n[k];
        dt += ta->dt[k];
        pdt += ta->prot_dt[k];
    }
    drl_layer_margins *lm = &v->lay[v->nlay++];
    memset(lm, 0, sizeof *lm);
    lm->layer = a->mlayer;
    lm->mode = pdt > dt / 2;
    lm->w0 = dt > 0 ? w / dt : NAN;
    lm->n0 = dt > 0 ? n / dt : NAN;
    const drl_ctl *c = &a->t->ctl;
    drl_loop l;
    drl_err e;
    lm->ok = dt > 0 &&
             drl_loop_at(&l, lm->mode ? DRL_LOOP_PROT : DRL_LOOP_RN, a->drill,
                         &a->strata->rock[a->mlayer], lm->w0, lm->n0,
                         lm->mode ? &c->prot.c : &c->rn.c, &e) == DRL_OK &&
             drl_loop_margins(&l, &lm->m, &e) == DRL_OK;
}

static void close_layer(acc *a)
{
    double over = (a->layer_peak - a->t->rn_ref) / a->t->rn_ref;
    if (over > 0) a->term[DRL_TERM_RN_PEAK] += over;
}

static int cost_row(void *ctx, const drl_row *r)
{
    acc *a = ctx;
    const drl_tuner *t = a->t;
    if (t->interrupt && *t->interrupt) {
        a->aborted = 1;
        return 1;
    }
    double dt = a->first ? 0 : r->t - a->t_prev;
    /* every row, whatever the window: the travel and the layers' tails */
    double du = a->seen ? fabs(r->feed_cmd - a->u_prev) : 0;
    double mdt = a->seen ? r->t - a->t_last : 0;
    a->t_prev = r->t;
    a->u_prev = r->feed_cmd;
    const drl_costcfg *c = &t->cost;
    if (c->margins) {
        int ml = drl_strata_find(a->strata, r->depth, a->mlayer);
        if (!a->seen || ml != a->mlayer) {
            if (a->seen) close_margins(a);
            a->mlayer = ml;
            tail_start(&a->tail, r->t);
        }
        tail_add(&a->tail, r->t, mdt, r,
                 r->rpm + a->drill->cfg.droop * r->prot);
    }
    a->t_last = r->t;
    a->seen = 1;
    /* the limits watch the whole run; the integrals only the window */
    if (r->prot > a->peak[DRL_LIM_PROT]) a->peak[DRL_LIM_PROT] = r->prot;
    if (r->rn > a->peak[DRL_LIM_RN]) a->peak[DRL_LIM_RN] = r->rn;
    if (r->feed > a->peak[DRL_LIM_FEED]) a->peak[DRL_LIM_FEED] = r->feed;
    if (c->window) {
        double x = c->window_depth ? r->depth : r->t;
        if (x < c->win_lo || x > c->win_hi) return 0;
    }
    int layer = drl_strata_find(a->strata, r->depth, a->hint);
    a->hint = layer;
    if (a->first) {
        a->first = 0;
        a->layer = layer;
        a->layer_peak = r->rn;
    } else if (layer != a->layer) {
        close_layer(a);
        a->layer = layer;
        a->layer_peak = r->rn;
    } else if (r->rn > a->layer_peak) {
        a->layer_peak = r->rn;
    }
    double e = r->mode > 0.5 ? (t->pr_ref - r->prot) / t->pr_ref
                             : (t->rn_ref - r->rn) / t->rn_ref;
    double ae = fabs(e);
    a->term[DRL_TERM_IAE] += ae * dt;
    a->term[DRL_TERM_ISE] += e * e * dt;
    a->term[DRL_TERM_ITAE] += r->t * ae * dt;
    double po = (r->prot - t->start.p.pr_max) / t->start.p.pr_max;
    if (po > 0) a->term[DRL_TERM_PROT_OVER] += po * dt;
    a->term[DRL_TERM_EFFORT] += du / t->u_ref;
    return 0;
}

/* an unstable loop breaks every bound by this much (relative): out of
 * reach of any trade with the other terms */
#define UNSTABLE_VIOL 10.0

/* the worst margins over v's layers, and how far they break the bounds */
static void margin_figures(const drl_costcfg *c, drl_costval *v)
{
    for (int k = 0; k < DRL_NMC; k++) {
        v->mc[k] = NAN;
        v->mviol[k] = 0;
    }
    if (!c->margins) return;
    const double bound[DRL_NMC] = {c->ms_max, c->pm_min, c->gm_min};
    for (int i = 0; i < v->nlay; i++) {
        const drl_layer_margins *l = &v->lay[i];
        if (!l->ok) continue;
        const double x[DRL_NMC] = {l->m.ms, l->m.pm_deg, l->m.gm_db};
        for (int k = 0; k < DRL_NMC; k++) {
            int worse = isnan(v->mc[k]) || (k == DRL_MC_MS ? x[k] > v->mc[k]
                                                           : x[k] < v->mc[k]);
            if (worse) v->mc[k] = x[k];
            if (!(bound[k] > 0)) continue;
            double viol = !l->m.stable ? UNSTABLE_VIOL
                          : k == DRL_MC_MS ? (x[k] - bound[k]) / bound[k]
                                           : (bound[k] - x[k]) / bound[k];
            if (!(viol <= UNSTABLE_VIOL)) viol = UNSTABLE_VIOL; /* NaN too */
            if (viol > v->mviol[k]) v->mviol[k] = viol;
        }
    }
}

/* one scenario, into v; returns 1 when interrupted */
static int eval_one(drl_tuner *t, drl_sim *sim, drl_costval *v)
{
    acc a;
    memset(&a, 0, sizeof a);
    memset(v, 0, sizeof *v);
    a.t = t;
    a.strata = sim->strata;
    a.drill = &sim->drill;
    a.out = v;
    a.first = 1;
    drl_sim_reset(sim);
    drl_err e;
    drl_status st = drl_sim_run(sim, NULL, cost_row, &a, &e);
    if (a.aborted) return 1;
    if (!a.first) close_layer(&a);
    if (t->cost.margins && a.seen) close_margins(&a);
    margin_figures(&t->cost, v);
    memcpy(v->term, a.term, sizeof v->term);
    memcpy(v->peak, a.peak, sizeof v->peak);
    v->term[DRL_TERM_TIME] = sim->t;
    const drl_costcfg *c = &t->cost;
    double total = 0;
    for (int i = 0; i < DRL_NTERMS; i++) total += c->w[i] * v->term[i];
    for (int i = 0; i < DRL_NLIMS; i++) {
        double lim = c->limit[i];
        v->viol[i] = lim > 0 && v->peak[i] > lim ? (v->peak[i] - lim) / lim : 0;
        if (!c->nlopt_constraints) total += c->penalty * v->viol[i];
    }
    for (int k = 0; k < DRL_NMC && !c->nlopt_constraints; k++)
        total += c->penalty * v->mviol[k];
    const drl_simcfg *sc = &sim->cfg;
    if (st) { /* diverged: graded by how long it lasted, never NaN */
        v->diverged = 1;
        total = DRL_OPT_BAD * (2.0 - sim->t / sc->t_max);
    } else if (sc->depth_stop > 0 && sim->stopped_by != DRL_STOP_DEPTH) {
        double frac = (sim->s.depth - sc->d0) / (sc->depth_stop - sc->d0);
        if (!(frac >= 0)) frac = 0;
        if (frac > 1) frac = 1;
        v->incomplete = 1;
        total += 0.01 * DRL_OPT_BAD * (1.1 - frac);
    }
    if (!isfinite(total)) total = 2 * DRL_OPT_BAD;
    v->total = total;
    return 0;
}

/* a scenario as an item of the map: its own simulator and controller */
static drl_status eval_item(void *ctx, int s, int worker, void *out,
                            drl_err *err)
{
    (void)worker;
    drl_tuner *t = ctx;
    if (eval_one(t, &t->sim[s], out))
        return drl_err_set(err, DRL_ESTOP, "interrupted");
    return DRL_OK;
}

drl_status drl_tuner_eval(drl_tuner *t, const drl_ctlspec *c,
                          drl_costval *comb, drl_costval *per, drl_err *err)
{
    memset(comb, 0, sizeof *comb);
    if (t->nsc == 0)
        return drl_err_set(err, DRL_EINVAL, "no scenario to evaluate");
    drl_err e;
    /* the period stays (the simulators' controller step is built in) */
    int bad = drl_ctl_init(&t->ctl, &c->rn, &c->prot, &c->p, c->logic,
                           c->bumpless, &e) != DRL_OK;
    if (!bad && fabs(c->rn.ts - t->start.rn.ts) > 1e-12) {
        bad = 1;
        drl_err_set(&e, DRL_EINVAL, "the controller period %g s is not the "
                    "start's %g s", c->rn.ts, t->start.rn.ts);
    }
    if (bad) { /* a combination the controller refuses (imin above imax) */
        comb->total = DRL_OPT_BAD * 3;
        comb->diverged = 1;
        return drl_err_set(err, DRL_EINVAL, "%s", e.msg);
    }
    for (int s = 0; s < t->nsc; s++) *t->sctl[s] = t->ctl;
    /* every scenario into its own slot, then combined in scenario order */
    drl_costval *all = per ? per : t->vals;
    /* the search's interrupt is the map's stop: what follows a stopped
     * search (its result's figures, a reference) still runs */
    drl_par par = {1, NULL, NULL};
    if (t->par) par = *t->par;
    par.stop = t->interrupt;
    drl_status st = drl_par_map(&par, t->nsc, sizeof *all, eval_item, t, all,
                                NULL, NULL, &e);
    if (st) {
        if (st == DRL_ESTOP) return drl_err_set(err, DRL_ESTOP, "interrupted");
        return drl_err_set(err, st, "%s", e.msg);
    }
    t->evals += t->nsc;
    double worst = -1;
    for (int k = 0; k < DRL_NMC; k++) comb->mc[k] = NAN;
    for (int s = 0; s < t->nsc; s++) {
        const drl_costval v = all[s];
        if (t->cost.worst) {
            if (v.total > worst) {
                worst = v.total;
                memcpy(comb->term, v.term, sizeof v.term);
                comb->total = v.total;
            }
        } else {
            for (int i = 0; i < DRL_NTERMS; i++)
                comb->term[i] += v.term[i] / t->nsc;
            comb->total += v.total / t->nsc;
        }
        for (int i = 0; i < DRL_NLIMS; i++) {
            if (v.peak[i] > comb->peak[i]) comb->peak[i] = v.peak[i];
            if (v.viol[i] > comb->viol[i]) comb->viol[i] = v.viol[i];
        }
        for (int k = 0; k < DRL_NMC; k++) {
            double x = v.mc[k], y = comb->mc[k];
            if (!isnan(x) && (isnan(y) || (k == DRL_MC_MS ? x > y : x < y)))
                comb->mc[k] = x;
            if (v.mviol[k] > comb->mviol[k]) comb->mviol[k] = v.mviol[k];
        }
        comb->diverged |= v.diverged;
        comb->incomplete |= v.incomplete;
    }
    return DRL_OK;
}

/* figures not measured (an interrupt came first) */
static void nan_costval(drl_costval *v)
{
    memset(v, 0, sizeof *v);
    v->total = NAN;
    for (int i = 0; i < DRL_NTERMS; i++) v->term[i] = NAN;
    for (int i = 0; i < DRL_NLIMS; i++) v->peak[i] = v->viol[i] = NAN;
    for (int k = 0; k < DRL_NMC; k++) v->mc[k] = v->mviol[k] = NAN;
}

typedef struct {
    drl_tuner *t;
    drl_ctlspec spec;
    int nlopt_limits[DRL_NLIMS + DRL_NMC], ncon; /* past DRL_NLIMS: margins */
} search;

static double cost_at(void *ctx, const double *x, double *con, int *abort)
{
    search *s = ctx;
    drl_tuner *t = s->t;
    for (int i = 0; i < t->nvar; i++) drl_tune_set(&s->spec, t->var[i].id, x[i]);
    drl_costval v;
    drl_err e;
    drl_status st = drl_tuner_eval(t, &s->spec, &v, NULL, &e);
    if (st == DRL_ESTOP) {
        *abort = 1;
        return 0;
    }
    for (int j = 0; j < s->ncon; j++) {
        int l = s->nlopt_limits[j];
        if (l >= DRL_NLIMS) { /* a margin's bound: signed, <= 0 is met */
            int k = l - DRL_NLIMS;
            const drl_costcfg *c = &t->cost;
            double b = k == DRL_MC_MS ? c->ms_max
                       : k == DRL_MC_PM ? c->pm_min : c->gm_min;
            double g = isnan(v.mc[k]) ? -1
                       : k == DRL_MC_MS ? (v.mc[k] - b) / b : (b - v.mc[k]) / b;
            if (v.mviol[k] > g) g = v.mviol[k]; /* an unstable layer */
            if (!(g <= UNSTABLE_VIOL)) g = UNSTABLE_VIOL;
            con[j] = st ? DRL_OPT_BAD : g;
            continue;
        }
        double lim = t->cost.limit[l];
        con[j] = st ? DRL_OPT_BAD : (v.peak[l] - lim) / lim;
    }
    return v.total;
}

drl_status drl_tuner_run(drl_tuner *t, const drl_opt_cfg *oc,
                         drl_tune_result *r, drl_err *err)
{
    memset(r, 0, sizeof *r);
    if (t->nsc == 0)
        return drl_err_set(err, DRL_EINVAL, "the scenario set is empty");
    if (t->nvar == 0)
        return drl_err_set(err, DRL_EINVAL, "nothing to vary");
    drl_opt_cfg c = *oc;
    search s;
    memset(&s, 0, sizeof s);
    s.t = t;
    s.spec = t->start;
    c.n = t->nvar;
    for (int i = 0; i < t->nvar; i++) {
        c.lo[i] = t->var[i].lo;
        c.hi[i] = t->var[i].hi;
        c.logscale[i] = t->var[i].logscale;
        double x0 = drl_tune_get(&t->start, t->var[i].id);
        c.x0[i] = x0 < c.lo[i] ? c.lo[i] : (x0 > c.hi[i] ? c.hi[i] : x0);
    }
    if (t->cost.nlopt_constraints)
        for (int l = 0; l < DRL_NLIMS; l++)
            if (t->cost.limit[l] > 0) s.nlopt_limits[s.ncon++] = l;
    const double mb[DRL_NMC] = {t->cost.ms_max, t->cost.pm_min, t->cost.gm_min};
    for (int k = 0; k < DRL_NMC && t->cost.nlopt_constraints; k++)
        if (mb[k] > 0) s.nlopt_limits[s.ncon++] = DRL_NLIMS + k;
    c.ncon = s.ncon;
    c.par = t->par; /* the stop rule: rank 0 ends the search (opt.c) */
    t->interrupt = oc->interrupt;
    r->best = t->start;
    drl_status st = drl_tuner_eval(t, &t->start, &r->before, NULL, err);
    if (st == DRL_ESTOP) { /* interrupted before the search began */
        r->opt.interrupted = 1;
        r->opt.f = r->opt.f0 = NAN;
        nan_costval(&r->before);
        nan_costval(&r->after);
        t->interrupt = NULL;
        snprintf(r->opt.stop, sizeof r->opt.stop,
                 "interrupted before the search began");
        return DRL_OK;
    }
    if (st) return st;
    long sims0 = t->evals;
    st = drl_opt_run(&c, cost_at, &s, &r->opt, err);
    r->sims = t->evals - sims0;
    /* whatever follows the search (the result's figures, a reference, a
     * held-out set) finishes: the interrupt was for the search */
    t->interrupt = NULL;
    if (st) return st;
    if (r->opt.evals > 0)
        for (int i = 0; i < t->nvar; i++)
            drl_tune_set(&r->best, t->var[i].id, r->opt.x[i]);
    return drl_tuner_eval(t, &r->best, &r->after, NULL, err);
}

/* ------------------------------------------- generated stratigraphies */

unsigned long long drl_splitmix64(unsigned long long *s)
{
    unsigned long long z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

double drl_uniform(unsigned long long *s)
{
    return (double)(drl_splitmix64(s) >> 11) * (1.0 / 9007199254740992.0);
}

drl_status drl_strata_random(drl_strata *s, const drl_rock *rocks,
                             int nrocks, int nlayers, double tmin, double tmax,
                             unsigned long long *state, drl_err *err)
{
    if (nrocks < 1)
        return drl_err_set(err, DRL_EINVAL, "random strata: no rocks to pick");
    if (nlayers < 1 || nlayers > DRL_STRATA_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "random strata: 1 to %d layers, got %d",
                           DRL_STRATA_MAX, nlayers);
    if (!(tmin > 0) || !(tmax >= tmin) || !isfinite(tmax))
        return drl_err_set(err, DRL_EINVAL,
                           "random strata: thickness %g .. %g ft is not a "
                           "positive range", tmin, tmax);
    drl_strata_clear(s);
    double top = 0;
    int prev = -1;
    for (int i = 0; i < nlayers; i++) {
        int k = (int)(drl_uniform(state) * nrocks);
        if (k >= nrocks) k = nrocks - 1;
        if (k == prev && nrocks > 1) /* a repeat would merge two layers */
            k = (k + 1 + (int)(drl_uniform(state) * (nrocks - 1))) % nrocks;
        drl_status st = drl_strata_add(s, top, &rocks[k], err);
        if (st) return st;
        prev = k;
        top += tmin + (tmax - tmin) * drl_uniform(state);
    }
    s->bottom = top;
    return DRL_OK;
}
