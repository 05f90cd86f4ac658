/* explain.c - from a residual to the effect a model lacks, or to the
 * declared model's own parameter that is off: every candidate effect and
 * every refit is fitted (a coarse grid, then NLopt) on the channel it
 * shows in first, judged on every channel, on held-out stretches and by
 * BIC on the effective count, and the best added while they pay (a refit
 * before an effect that fits no better; two that fit alike are both
 * named).  The findings get intervals from the cost's curvature; what
 * remains is a significant spectral line, spikes, or its rms, never the
 * nearest wrong effect. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "tune/drl_tune.h"


enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN };

void drl_explain_default(drl_explain_opts *o)
{
    memset(o, 0, sizeof *o);
    o->max_effects = 3;
    o->min_dbic = 10;
    o->min_share = 0.2;
    o->floor_ratio = 1.1;
    o->evals = 120;
    o->refits = 1;
    o->alpha = 0.01;
    o->ambiguity = 10;
}

typedef struct {
    drl_model *md;
    const drl_meas *m;
    int nout;
    int out[DRL_EXPLAIN_MAXCH];
    const float *y[DRL_EXPLAIN_MAXCH];
    double s2[DRL_EXPLAIN_MAXCH];   /* noise variance of each channel */
    /* a squared error's weight: the channel's effective share of a
     * sample (drl_sampling's neff_ratio) over its noise variance, so that
     * a held or finely sampled channel counts its readings, not its rows */
    double neff[DRL_EXPLAIN_MAXCH], wt[DRL_EXPLAIN_MAXCH];
    /* a slow logger's channel: each reading held for rows; the model is
     * read as the logger reads it (held from each reading's first row),
     * else the hold's lag (half a reading) reads as a delay; unless the
     * same logger wrote the commands (cmds_on_readings) */
    int held[DRL_EXPLAIN_MAXCH];
    /* the last score's cost on each channel's fitting samples, and their
     * effective count (only = -1) */
    double jch[DRL_EXPLAIN_MAXCH], nch[DRL_EXPLAIN_MAXCH];
    float *yh[DRL_EXPLAIN_MAXCH];
    float *outv[DRL_NCOLS];
    long replays;
    int failed;
    int only;   /* fit on this output channel alone (-1: all) */
    /* a long log is searched on a few windows spread along it; the full
     * log is scored before and after (full = 1) */
    int nwin, full;
    size_t w0[8], wn[8];
    int all;    /* the held-out samples count too (a band's edges) */
    drl_err err;
} ctx;

/* held-out stretches: one fiftieth of the log in every five (20 %),
 * spread along it so that every part of the log is judged */
static int held_out(size_t k, size_t n)
{
    return (k * 50 / n) % 5 == 3;
}

/* the normalised squared error of the model as it stands, on the fitting
 * and on the held-out samples; 0 on success */
static int in_window(const ctx *c, size_t k)
{
    if (c->full || c->nwin == 0) return 1;
    for (int w = 0; w < c->nwin; w++)
        if (k >= c->w0[w] && k < c->w0[w] + c->wn[w]) return 1;
    return 0;
}

static int score(ctx *c, double *jfit, double *jho, double *nfit)
{
    const drl_meas *m = c->m;
    int nw = c->full || c->nwin == 0 ? 1 : c->nwin;
    double a = 0, b = 0, na = 0;
    for (int i = 0; i < c->nout; i++) c->jch[i] = c->nch[i] = 0;
    for (int w = 0; w < nw; w++) {
        size_t k0 = nw == 1 && (c->full || c->nwin == 0) ? 0 : c->w0[w];
        size_t kn = nw == 1 && (c->full || c->nwin == 0) ? m->n : c->wn[w];
        /* a view of the window: the same series from k0 on */
        drl_meas v = *m;
        v.n = kn;
        v.x0 = m->x0 + (double)k0 * m->dx;
        for (int i = 0; i < m->nch; i++) v.v[i] = m->v[i] + k0;
        /* a fit on one channel asks the replay for that channel alone:
         * the others would be written only to be passed over (a fifth
         * of the memory traffic, which two threads share) */
        float *out[DRL_NCOLS];
        for (int i = 0; i < DRL_NCOLS; i++)
            out[i] = c->outv[i] && (c->only < 0 || i == c->only) ? c->outv[i] + k0
                                                                 : NULL;
        c->replays++;
        if (drl_replay(c->md, &v, out, &c->err)) {
            c->failed = 1;
            return -1;
        }
        for (int i = 0; i < c->nout; i++) {
            if (c->only >= 0 && c->out[i] != c->only) continue;
            const float *y = c->y[i];
            float *yh = c->yh[i];
            if (c->held[i])
                for (size_t k = k0 + 1; k < k0 + kn; k++)
                    if (y[k] == y[k - 1]) yh[k] = yh[k - 1];
            double wt = c->wt[i], ne = c->neff[i];
            for (size_t k = k0; k < k0 + kn; k++) {
                if (!isfinite(y[k]) || !isfinite(yh[k])) continue;
                double e = (double)y[k] - yh[k];
                if (!c->all && held_out(k, m->n)) b += wt * e * e;
                else {
                    a += wt * e * e;
                    na += ne;
                    c->jch[i] += wt * e * e;
                    c->nch[i] += ne;
                }
            }
        }
    }
    *jfit = a;
    if (jho) *jho = b;
    if (nfit) *nfit = na;
    return 0;
}

typedef struct {
    ctx *c;
    drl_fx *slot;
    int np;
    int id;     /* a refit's parameter (DRL_FREE_*), else -1 */
} fitctx;

static double fit_cost(void *p, const double *x, double *con, int *abort)
{
    (void)con;
    fitctx *f = p;
    if (f->id >= 0) drl_model_set(f->c->md, f->id, x[0]);
    else
        for (int i = 0; i < f->np; i++) f->slot->p[i] = x[i];
    double j;
    if (f->c->md && f->c->failed) {
        *abort = 1;
        return 0;
    }
    if (score(f->c, &j, NULL, NULL)) {
        f->c->failed = 0; /* a diverging candidate is only a bad one */
        return DRL_OPT_BAD;
    }
    return j;
}

/* a robust range of a series: the spread of its middle 98 % */
static int cmpf(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

static double span(const float *y, size_t n)
{
    size_t step = n > 20000 ? n / 10000 : 1, cnt = 0;
    float *t = malloc((n / step + 1) * sizeof *t);
    if (!t) return 1;
    for (size_t k = 0; k < n; k += step)
        if (isfinite(y[k])) t[cnt++] = y[k];
    double r = 1;
    if (cnt > 2) {
        qsort(t, cnt, sizeof *t, cmpf);
        r = t[cnt * 99 / 100] - t[cnt / 100];
    }
    free(t);
    return r > 0 ? r : 1;
}

/* a candidate: an effect, or one of the model's own parameters
 * refitted (refit 1: param, its value as declared and as fitted) */
typedef struct {
    drl_fx fx;
    int refit, param;
    double declared, value;
    double j, jho;
    double dbic;
    int pays;
    int own;    /* the channel it was fitted on */
} cand;

/* a round's candidate kinds: the effects (drl_fx_kind), then a refit of
 * parameter id as DRL_NFX + id */
static int cand_np(int kind)
{
    return kind >= DRL_NFX ? 1 : drl_fx_nparams(kind);
}

static const char *cand_name(int kind)
{
    return kind >= DRL_NFX ? drl_free_name(kind - DRL_NFX) : drl_fx_name(kind);
}

/* the channel a refit shows in first, where it is fitted (-1: all) */
static int refit_channel(const drl_meas *m, int id)
{
    switch (id) {
    case DRL_FREE_FEED_GAIN: case DRL_FREE_FEED_TAU: return C_FEED;
    case DRL_FREE_ROT_GAIN: case DRL_FREE_ROT_TAU: case DRL_FREE_DROOP: return C_RPM;
    case DRL_FREE_C0: case DRL_FREE_C1: return C_PROT;
    case DRL_FREE_ROCK: return drl_meas_series(m, C_ROP) ? C_ROP : C_RN;
    }
    return -1;
}

/* a refit means something on this log: the actuators' only when they
 * run (commands mode), c0 and c1 only with a Prot, the rock with a rop
 * or rn, droop with a rpm */
static int refit_ok(const drl_model *md, const drl_meas *m, int id)
{
    int cmds = md->mode == DRL_REPLAY_COMMANDS;
    switch (id) {
    case DRL_FREE_FEED_GAIN: case DRL_FREE_FEED_TAU:
    case DRL_FREE_ROT_GAIN: case DRL_FREE_ROT_TAU: return cmds;
    case DRL_FREE_C0: case DRL_FREE_C1: return drl_meas_series(m, C_PROT) != NULL;
    case DRL_FREE_ROCK:
        return drl_meas_series(m, C_ROP) || drl_meas_series(m, C_RN);
    case DRL_FREE_DROOP: return drl_meas_series(m, C_RPM) != NULL;
    }
    return 0;
}

/* a refit's search range about its declared value v */
static void refit_bounds(int id, double v, double *lo, double *hi, double *x0,
                         int *lg)
{
    *x0 = v;
    *lg = 0;
    switch (id) {
    case DRL_FREE_FEED_GAIN: case DRL_FREE_ROT_GAIN:
        *lo = 0.5 * v; *hi = 2 * v; break;
    case DRL_FREE_FEED_TAU: case DRL_FREE_ROT_TAU: case DRL_FREE_ROCK:
        *lo = 0.3 * v; *hi = 3 * v; *lg = 1; break;
    case DRL_FREE_C0: *lo = v - 1000; *hi = v + 1000; break;
    case DRL_FREE_C1: *lo = 0; *hi = 4 * v + 1; break;
    default: *lo = 0; *hi = 0.05; break;
    }
}

/* the candidate in the model (applied) or out of it again */
static void cand_apply(drl_model *md, const cand *cd)
{
    if (cd->refit) drl_model_set(md, cd->param, cd->value);
    else md->fx[md->nfx++] = cd->fx;
}

static void cand_unapply(drl_model *md, const cand *cd)
{
    if (cd->refit) drl_model_set(md, cd->param, cd->declared);
    else md->nfx--;
}

/* of two candidates that fit as well, the one kept: a refit before an
 * effect (the declared model a little off is the likelier story), then
 * fewer parameters, then the lower cost */
static int kept_before(const cand *a, const cand *b)
{
    if (a->refit != b->refit) return a->refit;
    int na = a->refit ? 1 : drl_fx_nparams(a->fx.kind);
    int nb = b->refit ? 1 : drl_fx_nparams(b->fx.kind);
    if (na != nb) return na < nb;
    return a->j < b->j;
}

static drl_finding finding_of(const cand *cd)
{
    drl_finding f;
    memset(&f, 0, sizeof f);
    f.refit = cd->refit;
    if (cd->refit) {
        f.param = cd->param;
        f.declared = cd->declared;
        f.fitted = cd->value;
    } else {
        f.fx = cd->fx;
    }
    return f;
}

/* the rock band's start: the depth stretch whose rop residual (as a ratio)
 * departs most from zero, by a maximum-subarray scan */
static void band_start(ctx *c, double *top, double *bot, double *fac)
{
    const float *d = drl_meas_series(c->m, C_DEPTH);
    const float *y = drl_meas_series(c->m, C_ROP);
    const float *yh = c->outv[C_ROP];
    *top = 0;
    *bot = 0;
    *fac = 1;
    if (!d || !y || !yh) return;
    double best = 0, run = 0, runn = 0;
    size_t s = 0, bs = 0, be = 0;
    for (int sign = -1; sign <= 1; sign += 2) {
        run = 0;
        s = 0;
        for (size_t k = 0; k < c->m->n; k++) {
            if (!isfinite(y[k]) || !(yh[k] > 0) || !in_window(c, k)) continue;
            double r = sign * ((double)y[k] / yh[k] - 1) - 0.05;
            if (run <= 0) {
                run = 0;
                s = k;
            }
            run += r;
            if (run > best) {
                best = run;
                bs = s;
                be = k;
            }
        }
    }
    (void)runn;
    if (be > bs) {
        *top = d[bs];
        *bot = d[be];
        double sy = 0, sh = 0;
        for (size_t k = bs; k <= be; k++)
            if (isfinite(y[k]) && isfinite(yh[k]) && in_window(c, k)) {
                sy += y[k];
                sh += yh[k];
            }
        *fac = sh > 0 ? sy / sh : 1;
    }
}

static void snap_edges(ctx *c, fitctx *fc, drl_fx *slot, const float *d)
{
    size_t n = c->m->n;
    for (int e = 0; e < 2; e++) {
        double p = slot->p[e], near[9];
        /* the samples around the first crossing of the edge */
        size_t k = 1;
        while (k < n && !(isfinite(d[k - 1]) && isfinite(d[k]) && d[k - 1] < p &&
                          d[k] >= p && in_window(c, k)))
            k++;
        if (k >= n) continue;
        int m = 0;
        for (size_t j = k >= 4 ? k - 4 : 0; j <= k + 4 && j < n; j++)
            if (isfinite(d[j])) near[m++] = d[j];
        qsort(near, (size_t)m, sizeof *near, drl_cmp_double);
        double best = INFINITY, bx = p;
        for (int i = 0; i + 1 < m; i++) {
            if (near[i + 1] == near[i]) continue;
            double x[3] = {slot->p[0], slot->p[1], slot->p[2]};
            x[e] = 0.5 * (near[i] + near[i + 1]);
            int ab = 0;
            double j = fit_cost(fc, x, NULL, &ab);
            if (j < best) {
                best = j;
                bx = x[e];
            }
        }
        slot->p[e] = bx;
    }
}

/* the channel a candidate shows in first, where it is fitted */
static int own_channel(const drl_meas *m, int kind, int chan)
{
    return kind >= DRL_NFX ? refit_channel(m, kind - DRL_NFX)
           : kind == DRL_FX_DEADBAND || kind == DRL_FX_CMD_DELAY
               ? (chan == C_FEED_CMD ? C_FEED : C_RPM)
           : kind == DRL_FX_DROOP ? C_RPM
           : kind == DRL_FX_WEAR || kind == DRL_FX_ROCK_BAND
               ? (drl_meas_series(m, C_ROP) ? C_ROP : C_RN)
               : chan;
}

/* fits one candidate into md->fx[md->nfx] (md->nfx is raised for the
 * fit and restored); the best parameters into cd */
static drl_status fit_one(ctx *c, const drl_explain_opts *o, int kind,
                          int chan, cand *cd, drl_err *err)
{
    drl_model *md = c->md;
    int base = md->nfx;
    int id = kind >= DRL_NFX ? kind - DRL_NFX : -1;
    double v0 = id >= 0 ? drl_model_get(md, id) : 0;
    drl_fx *slot = &md->fx[base];
    memset(slot, 0, sizeof *slot);
    memset(cd, 0, sizeof *cd);
    if (id < 0) {
        slot->kind = (drl_fx_kind)kind;
        slot->channel = chan;
        md->nfx = base + 1;
    }
    int np = cand_np(kind);
    double lo[3] = {0}, hi[3] = {0}, x0[3] = {0};
    int lg[3] = {0};
    const float *ym = id < 0 ? drl_meas_series(c->m, chan) : NULL;
    double r = ym ? span(ym, c->m->n) : 1;
    const float *dd = drl_meas_series(c->m, C_DEPTH);
    if (id >= 0) refit_bounds(id, v0, &lo[0], &hi[0], &x0[0], &lg[0]);
    else switch (kind) {
    case DRL_FX_GAIN: lo[0] = 0.5; hi[0] = 2; x0[0] = 1; break;
    case DRL_FX_OFFSET: lo[0] = -0.5 * r; hi[0] = 0.5 * r; x0[0] = 0; break;
    case DRL_FX_DELAY:
    case DRL_FX_CMD_DELAY: lo[0] = 0; hi[0] = 2; x0[0] = 0.05; break;
    case DRL_FX_SLEW:
        for (int i = 0; i < 2; i++) {
            lo[i] = 0.01 * r;
            hi[i] = 100 * r;
            x0[i] = 10 * r;
            lg[i] = 1;
        }
        break;
    case DRL_FX_DEADBAND: lo[0] = 0; hi[0] = 0.5 * r; x0[0] = 0.01 * r; break;
    case DRL_FX_ASYM_LAG:
        for (int i = 0; i < 2; i++) {
            lo[i] = 0.005;
            hi[i] = 20;
            x0[i] = 0.2;
            lg[i] = 1;
        }
        break;
    case DRL_FX_DROOP: lo[0] = 0; hi[0] = 0.05; x0[0] = 0.001; break;
    case DRL_FX_WEAR: lo[0] = 1e-4; hi[0] = 2; x0[0] = 0.01; lg[0] = 1; break;
    case DRL_FX_ROCK_BAND: {
        double dmin = INFINITY, dmax = -INFINITY;
        for (size_t k = 0; dd && k < c->m->n; k++)
            if (isfinite(dd[k])) {
                if (dd[k] < dmin) dmin = dd[k];
                if (dd[k] > dmax) dmax = dd[k];
            }
        if (!(dmax > dmin)) {
            md->nfx = base;
            cd->j = INFINITY;
            return DRL_OK;
        }
        md->nfx = base; /* the start comes from the model without it */
        double jj;
        if (score(c, &jj, NULL, NULL)) {
            cd->j = INFINITY;
            c->failed = 0;
            return DRL_OK;
        }
        md->nfx = base + 1;
        band_start(c, &x0[0], &x0[1], &x0[2]);
        lo[0] = lo[1] = dmin;
        hi[0] = hi[1] = dmax;
        lo[2] = 0.2;
        hi[2] = 5;
        if (!(x0[1] > x0[0])) {
            x0[0] = dmin;
            x0[1] = dmax;
        }
        if (x0[2] < lo[2]) x0[2] = lo[2];
        if (x0[2] > hi[2]) x0[2] = hi[2];
        break;
    }
    default: break;
    }
    fitctx fc = {c, slot, np, id};
    /* fit on the channel the effect shows in first: another effect's
     * error elsewhere (a gain on prot, say) cannot pull it off; judged
     * below on every channel.  So is a refit: fitted on its own channel,
     * a drive's gain cannot soak up a sensor's */
    int own = own_channel(c->m, kind, chan);
    c->only = -1;
    cd->own = own;
    for (int i = 0; i < c->nout; i++)
        if (c->out[i] == own) c->only = own;
    /* a coarse scan first, so the local search starts in the right
     * valley: a grid for one parameter; for a pair, each in turn with the
     * other fixed (a slew limit's rises and falls, or a lag's, act on
     * different stretches, and a joint grid this coarse misses them: the
     * cost is flat wherever a limit does not bind) */
    if (kind != DRL_FX_ROCK_BAND) {
        enum { G = 25 };
        double bx[3] = {x0[0], x0[1], x0[2]};
        if (np == 2) /* from "no effect": limits wide open, lags short */
            for (int i = 0; i < 2; i++) bx[i] = kind == DRL_FX_SLEW ? hi[i] : lo[i];
        double best = INFINITY;
        for (int round = 0; round < (np == 1 ? 1 : 2); round++)
            for (int i = 0; i < np; i++)
                for (int t = 0; t < G; t++) {
                    double x[3] = {bx[0], bx[1], bx[2]};
                    double u = (double)t / (G - 1);
                    x[i] = lg[i] ? exp(log(lo[i]) + u * (log(hi[i]) - log(lo[i])))
                                 : lo[i] + u * (hi[i] - lo[i]);
                    int ab = 0;
                    double j = fit_cost(&fc, x, NULL, &ab);
                    if (j < best) {
                        best = j;
                        memcpy(bx, x, sizeof bx);
                    }
                }
        memcpy(x0, bx, sizeof x0);
    }
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    snprintf(oc.algorithm, sizeof oc.algorithm, "LN_BOBYQA");
    oc.n = np;
    for (int i = 0; i < np; i++) {
        oc.lo[i] = lo[i];
        oc.hi[i] = hi[i];
        oc.x0[i] = x0[i];
        oc.logscale[i] = lg[i];
    }
    oc.max_evals = o->evals;
    oc.step = kind == DRL_FX_ROCK_BAND ? 0.02 : 0.05;
    oc.xtol_rel = 1e-6;
    oc.interrupt = o->interrupt;
    drl_opt_result res;
    drl_status st = drl_opt_run(&oc, fit_cost, &fc, &res, err);
    if (st) {
        c->only = -1;
        md->nfx = base;
        if (id >= 0) drl_model_set(md, id, v0);
        return st;
    }
    if (id >= 0) drl_model_set(md, id, res.x[0]);
    else
        for (int i = 0; i < np; i++) slot->p[i] = res.x[i];
    /* a band's edges only matter between two depth samples: the cost is
     * flat in between and steps at each sample, which a local search
     * cannot see; try the gaps around each edge */
    if (kind == DRL_FX_ROCK_BAND && dd) {
        /* an edge is a place, not a fitted level: it is put where the
         * samples say, all of them (the factor came from the fit set) */
        c->all = 1;
        snap_edges(c, &fc, slot, dd);
        c->all = 0;
    }
    c->only = -1;
    cd->fx = *slot;
    if (id >= 0) {
        cd->refit = 1;
        cd->param = id;
        cd->declared = v0;
        cd->value = res.x[0];
    }
    double jf, jh;
    if (score(c, &jf, &jh, NULL)) {
        c->failed = 0;
        jf = jh = INFINITY;
    }
    cd->j = jf;
    cd->jho = jh;
    md->nfx = base;
    if (id >= 0) drl_model_set(md, id, v0);
    return DRL_OK;
}

static void free_ctx(ctx *c)
{
    for (int i = 0; i < DRL_NCOLS; i++) {
        free(c->outv[i]);
        c->outv[i] = NULL;
    }
}

void drl_explain_chan_stats(drl_explain_chan *ch, const float *y,
                            const float *yh, size_t n, int after)
{
    double se = 0, sy = 0, syy = 0;
    size_t cnt = 0;
    for (size_t k = 0; k < n; k++) {
        if (!isfinite(y[k]) || !isfinite(yh[k])) continue;
        double e = (double)y[k] - yh[k];
        se += e * e;
        sy += y[k];
        syy += (double)y[k] * y[k];
        cnt++;
    }
    double rmse = cnt ? sqrt(se / (double)cnt) : NAN;
    double var = syy - (cnt ? sy * sy / (double)cnt : 0);
    double fit = var > 0 ? 100.0 * (1.0 - sqrt(se / var)) : NAN;
    if (after) {
        ch->rmse_after = rmse;
        ch->fit_after = fit;
    } else {
        ch->rmse_before = rmse;
        ch->fit_before = fit;
    }
}

static void channel_stats(ctx *c, drl_explain_result *r, int after)
{
    for (int i = 0; i < c->nout; i++) {
        drl_explain_chan *ch = &r->ch[i];
        ch->channel = c->out[i];
        ch->noise = sqrt(c->s2[i]);
        drl_explain_chan_stats(ch, c->y[i], c->yh[i], c->m->n, after);
    }
}

/* ------------------------------------------- a round, spread out */

/* each worker fits on its own copy of the model (its blocks keep state)
 * and its own output buffers; the log and the noise floors are shared,
 * read-only */
typedef struct {
    /* apart by a cache line: two threads write their neighbours' ends */
    _Alignas(64) drl_model md;
    _Alignas(64) ctx c;
    int ready;
    char pad[64];
} worker;

typedef struct {
    ctx *c;
    const drl_explain_opts *o;
    const int *kinds, *chans;
    const int *perm;   /* item -> candidate */
    const drl_model *md;
    worker *w;
    int nw;
    int done0, planned;
} roundctx;

typedef struct {
    cand cd;
    long replays;
} candout;

/* a worker's replays look only for an interrupt: the progress shown is
 * the round's, and only one thread may draw it */
static int worker_progress(void *p, size_t done, size_t total)
{
    (void)done;
    (void)total;
    const drl_explain_opts *o = p;
    return o->interrupt && *o->interrupt;
}

static void round_free(roundctx *rc)
{
    for (int i = 0; rc->w && i < rc->nw; i++) free_ctx(&rc->w[i].c);
    free(rc->w);
    rc->w = NULL;
}

/* a worker is set up by the thread that uses it, on its first item: its
 * pages are touched first there, and its buffers come from that thread's
 * heap */
static drl_status worker_ready(roundctx *rc, worker *w)
{
    if (w->ready) return DRL_OK;
    w->md = *rc->md;
    w->md.progress = worker_progress;
    w->md.progress_ctx = (void *)rc->o;
    w->c = *rc->c;
    w->c.md = &w->md;
    w->c.replays = 0;
    for (int k = 0; k < DRL_NCOLS; k++) w->c.outv[k] = NULL;
    w->ready = 1;
    for (int k = 0; k < DRL_NCOLS; k++) {
        if (!rc->c->outv[k]) continue;
        w->c.outv[k] = malloc(rc->c->m->n * sizeof(float));
        if (!w->c.outv[k]) return DRL_ENOMEM;
    }
    for (int j = 0; j < w->c.nout; j++) w->c.yh[j] = w->c.outv[w->c.out[j]];
    return DRL_OK;
}

static drl_status fit_item(void *p, int i, int wk, void *out, drl_err *err)
{
    roundctx *rc = p;
    candout *co = out;
    if (worker_ready(rc, &rc->w[wk]))
        return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
    ctx *c = &rc->w[wk].c;
    const drl_explain_opts *o = rc->o;
    if (o->interrupt && *o->interrupt)
        return drl_err_set(err, DRL_ESTOP, "interrupted");
    co->cd.j = co->cd.jho = INFINITY;
    i = rc->perm[i];
    long r0 = c->replays;
    drl_status st = fit_one(c, o, rc->kinds[i], rc->chans[i], &co->cd, err);
    co->replays = c->replays - r0;
    c->failed = 0;
    if (st == DRL_ESTOP) return st;
    if (st) {
        char why[sizeof err->msg];
        snprintf(why, sizeof why, "%s", err->msg);
        if (rc->kinds[i] >= DRL_NFX)
            return drl_err_set(err, st, "%s refitted: %s", cand_name(rc->kinds[i]),
                               why);
        return drl_err_set(err, st, "%s on %s: %s", cand_name(rc->kinds[i]),
                           drl_col_names[rc->chans[i]], why);
    }
    return DRL_OK;
}

static void round_tick(void *p, int done, int total)
{
    (void)total;
    roundctx *rc = p;
    rc->o->progress(rc->o->progress_ctx, rc->done0 + done, rc->planned);
}

int drl_explain_pays(const drl_explain_opts *o, int np, double j0, double j1,
                     double nfit, double h0, double h1, double nho,
                     double share, double neff_ratio, double *dbic)
{
    if (!(neff_ratio > 0) || neff_ratio > 1) neff_ratio = 1;
    *dbic = (j1 - j0) * neff_ratio + np * log(nfit * neff_ratio);
    double sh = (j0 - j1) / (j0 - nfit);
    /* it must pay on the fit (BIC), on the held-out stretches, and
     * explain a real share of what lies above the noise */
    /* held out: the error above the noise there must fall too, by a
     * quarter of the share asked of the fit (another effect may weigh
     * more in those stretches) */
    double hshare = nho > 0 && h0 > nho ? (h0 - h1) / (h0 - nho) : 0;
    return *dbic <= -o->min_dbic && sh >= share * o->min_share &&
           hshare >= 0.25 * share * o->min_share;
}


/* ------------------------------------------------------- intervals */

/* a fitted parameter's place: finding f's p[j], its effect at md->fx[at],
 * or a refit's parameter id */
typedef struct {
    int f, j, at, id;
} parref;

static double par_get(const drl_model *md, const parref *q)
{
    return q->id >= 0 ? drl_model_get(md, q->id) : md->fx[q->at].p[q->j];
}

static void par_set(drl_model *md, const parref *q, double v)
{
    if (q->id >= 0) drl_model_set(md, q->id, v);
    else md->fx[q->at].p[q->j] = v;
}

/* on the fitting samples, each times the square root of its channel's
 * weight: the model's outputs (resid 0) or the residuals y - yh (1), into
 * dst (NaN where the log or the model has none; dst NULL: only counted);
 * their number */
static size_t fit_outputs(const ctx *c, float *dst, int resid)
{
    size_t at = 0;
    for (int i = 0; i < c->nout; i++) {
        double w = sqrt(c->wt[i]);
        for (size_t k = 0; k < c->m->n; k++) {
            if (!in_window(c, k) || held_out(k, c->m->n)) continue;
            int ok = isfinite(c->y[i][k]) && isfinite(c->yh[i][k]);
            double v = resid ? (double)c->y[i][k] - c->yh[i][k] : c->yh[i][k];
            if (dst) dst[at] = ok ? (float)(w * v) : NAN;
            at++;
        }
    }
    return at;
}

/* a symmetric matrix's inverse, scaled to a unit diagonal first (the
 * parameters' units differ by decades); 0 when singular */
static int sym_inverse(int n, double a[][DRL_EXPLAIN_MAXPAR],
                       double inv[][DRL_EXPLAIN_MAXPAR])
{
    double d[DRL_EXPLAIN_MAXPAR], w[DRL_EXPLAIN_MAXPAR][2 * DRL_EXPLAIN_MAXPAR];
    for (int i = 0; i < n; i++) {
        if (!(a[i][i] > 0)) return 0;
        d[i] = sqrt(a[i][i]);
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 2 * n; j++)
            w[i][j] = j < n ? a[i][j] / (d[i] * d[j]) : (j - n == i);
    for (int col = 0; col < n; col++) {
        int piv = col;
        for (int i = col + 1; i < n; i++)
            if (fabs(w[i][col]) > fabs(w[piv][col])) piv = i;
        if (!(fabs(w[piv][col]) > 1e-12)) return 0;
        for (int j = 0; j < 2 * n; j++) {
            double t = w[col][j];
            w[col][j] = w[piv][j];
            w[piv][j] = t;
        }
        double p = w[col][col];
        for (int j = 0; j < 2 * n; j++) w[col][j] /= p;
        for (int i = 0; i < n; i++) {
            if (i == col || w[i][col] == 0) continue;
            double f = w[i][col];
            for (int j = 0; j < 2 * n; j++) w[i][j] -= f * w[col][j];
        }
    }
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) inv[i][j] = w[i][n + j] / (d[i] * d[j]);
    return 1;
}

/* a parameter that may take either sign: an offset, c0 */
static int signed_par(const drl_explain_result *r, const parref *q)
{
    return q->id >= 0 ? q->id == DRL_FREE_C0 : r->find[q->f].fx.kind == DRL_FX_OFFSET;
}

/* the findings' parameters as the model now holds them, into r */
static void par_record(drl_explain_result *r, const drl_model *md, const parref *q,
                       int np)
{
    for (int a = 0; a < np; a++) {
        double v = par_get(md, &q[a]);
        r->par[a].value = v;
        drl_finding *f = &r->find[q[a].f];
        if (f->refit) {
            f->fitted = v;
        } else {
            f->fx.p[q[a].j] = v;
            r->fx[r->find_fx[q[a].f]].p[q[a].j] = v;
        }
    }
}

/* what each channel's residual correlation from one reading to the next
 * adds to the variance of what was fitted on it, beyond the noise's own
 * (already in the effective count): (1 + rho_r) / (1 - rho_r) over the
 * same of the noise's rho, at least 1.  A residual left white changes
 * nothing; one with structure the findings do not describe (commands
 * logged up to a reading late, which no parameter can take up) is fewer
 * independent errors than it looks.  Pairs are of samples both fitted,
 * a reading apart.  infl[i] per channel; end[i] the end of channel i's
 * block in fit_outputs' order */
static void resid_inflation(const ctx *c, const drl_explain_result *r,
                            double *infl, size_t *end)
{
    const drl_meas *m = c->m;
    size_t at = 0;
    for (int i = 0; i < c->nout; i++) {
        size_t lag = (size_t)lround(r->ch[i].sampling.rows_per_reading);
        if (lag < 1) lag = 1;
        double sxy = 0, sxx = 0;
        for (size_t k = 0; k < m->n; k++) {
            if (!in_window(c, k) || held_out(k, m->n)) continue;
            at++;
            size_t k2 = k + lag;
            if (k2 >= m->n || !in_window(c, k2) || held_out(k2, m->n)) continue;
            double x = (double)c->y[i][k] - c->yh[i][k];
            double y = (double)c->y[i][k2] - c->yh[i][k2];
            if (!isfinite(x) || !isfinite(y)) continue;
            sxy += x * y;
            sxx += x * x;
        }
        end[i] = at;
        double rr = sxx > 0 ? sxy / sxx : 0, rn = r->ch[i].sampling.rho;
        if (rr > 0.95) rr = 0.95;
        if (!(rn >= 0) || rn > 0.95) rn = 0;
        double f = rr > 0 ? (1 + rr) / (1 - rr) / ((1 + rn) / (1 - rn)) : 1;
        infl[i] = f > 1 ? f : 1;
    }
}

/* 95 % intervals and correlations of every finding's parameters, from
 * the Gauss-Newton curvature J'J of the weighted residuals on the
 * fitting samples (central differences of the model's outputs), on the
 * effective count; the scale is the fit's own when it ends above the
 * noise.  Each finding was fitted in its round on its own channel: one
 * Gauss-Newton step first brings them together on every channel, where
 * the curvature speaks for them (kept when it lowers the cost).  A
 * replay that fails leaves the intervals NaN. */
static drl_status intervals(ctx *c, drl_explain_result *r, int nfx0, drl_err *err)
{
    drl_model *md = c->md;
    parref q[DRL_EXPLAIN_MAXPAR];
    int np = 0;
    for (int f = 0; f < r->nfind; f++) {
        if (r->find[f].refit) {
            if (np < DRL_EXPLAIN_MAXPAR) q[np++] = (parref){f, 0, -1, r->find[f].param};
            continue;
        }
        for (int j = 0; j < drl_fx_nparams(r->find[f].fx.kind); j++)
            if (np < DRL_EXPLAIN_MAXPAR)
                q[np++] = (parref){f, j, nfx0 + r->find_fx[f], -1};
    }
    r->npar = np;
    for (int a = 0; a < np; a++) {
        r->par[a] = (drl_explain_par){q[a].f, q[a].j, par_get(md, &q[a]), NAN, NAN};
        for (int b = 0; b < np; b++) r->corr[a][b] = a == b ? 1 : NAN;
    }
    if (np == 0) return DRL_OK;
    c->full = 0;
    c->only = -1;
    double j, nf;
    if (score(c, &j, NULL, &nf)) {
        c->failed = 0;
        return DRL_OK;
    }
    size_t nr = fit_outputs(c, NULL, 0);
    float *jac = malloc(nr * (size_t)np * sizeof *jac), *plus = malloc(nr * sizeof *plus);
    float *res = malloc(nr * sizeof *res);
    if (!jac || !plus || !res) {
        free(jac);
        free(plus);
        free(res);
        return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
    }
    fit_outputs(c, res, 1);
    double infl[DRL_EXPLAIN_MAXCH];
    size_t end[DRL_EXPLAIN_MAXCH];
    resid_inflation(c, r, infl, end);
    /* a sample's weight in the curvature: its channel's 1 / inflation */
    float *wgt = malloc(nr * sizeof *wgt);
    if (!wgt) {
        free(jac);
        free(plus);
        free(res);
        return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
    }
    for (int i = 0, t = 0; i < c->nout; i++)
        for (; (size_t)t < end[i] && (size_t)t < nr; t++) wgt[t] = (float)(1 / infl[i]);
    int ok = 1;
    double jj;
    for (int a = 0; a < np && ok; a++) {
        double v = par_get(md, &q[a]);
        double h = 3e-3 * (fabs(v) > 0 ? fabs(v) : 1);
        double vp = v + h, vm = v - h;
        if (vm < 0 && !signed_par(r, &q[a])) vm = v; /* a delay, a width: >= 0 */
        float *col = jac + (size_t)a * nr;
        par_set(md, &q[a], vp);
        ok = !score(c, &jj, NULL, NULL);
        if (ok) fit_outputs(c, plus, 0);
        par_set(md, &q[a], vm);
        ok = ok && !score(c, &jj, NULL, NULL);
        if (ok) fit_outputs(c, col, 0);
        par_set(md, &q[a], v);
        for (size_t t = 0; ok && t < nr; t++)
            col[t] = isfinite(plus[t]) && isfinite(col[t])
                         ? (float)(((double)plus[t] - col[t]) / (vp - vm))
                         : 0.0f;
    }
    c->failed = 0;
    /* g, the curvature, steps; gw, each channel's weighed down by its
     * residual's correlation, gives the covariance */
    double g[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR], cov[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR];
    double gw[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR];
    double grad[DRL_EXPLAIN_MAXPAR] = {0};
    for (int a = 0; ok && a < np; a++) {
        const float *x = jac + (size_t)a * nr;
        for (int b = 0; b <= a; b++) {
            const float *y = jac + (size_t)b * nr;
            double sum = 0, sw = 0;
            for (size_t t = 0; t < nr; t++) {
                double p = (double)x[t] * y[t];
                sum += p;
                sw += p * wgt[t];
            }
            g[a][b] = g[b][a] = sum;
            gw[a][b] = gw[b][a] = sw;
        }
        for (size_t t = 0; t < nr; t++)
            if (isfinite(res[t])) grad[a] += (double)x[t] * res[t];
    }
    free(jac);
    free(plus);
    free(res);
    free(wgt);
    if (!ok || !sym_inverse(np, gw, cov)) return DRL_OK;
    /* the step, on all but a band's edges (places between depth samples,
     * where the cost steps): no more than a tenth of a value or three of
     * its standard errors, and no sign lost */
    int sub[DRL_EXPLAIN_MAXPAR], ns = 0;
    for (int a = 0; a < np; a++)
        if (q[a].id >= 0 || r->find[q[a].f].fx.kind != DRL_FX_ROCK_BAND || q[a].j == 2)
            sub[ns++] = a;
    double gs[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR], gi[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR];
    for (int a = 0; a < ns; a++)
        for (int b = 0; b < ns; b++) gs[a][b] = g[sub[a]][sub[b]];
    double s2 = nf > np && j / (nf - np) > 1 ? j / (nf - np) : 1;
    if (ns > 0 && sym_inverse(ns, gs, gi)) {
        double v0[DRL_EXPLAIN_MAXPAR], v1[DRL_EXPLAIN_MAXPAR];
        int step_ok = 1;
        for (int a = 0; a < np; a++) v0[a] = v1[a] = par_get(md, &q[a]);
        for (int a = 0; a < ns; a++) {
            double d = 0;
            for (int b = 0; b < ns; b++) d += gi[a][b] * grad[sub[b]];
            int i = sub[a];
            double lim = fmax(0.1 * fabs(v0[i]), 3 * sqrt(s2 * gi[a][a]));
            v1[i] = v0[i] + d;
            if (!(fabs(d) <= lim) || (!signed_par(r, &q[i]) && v0[i] >= 0 && v1[i] < 0))
                step_ok = 0;
        }
        if (step_ok) {
            for (int a = 0; a < np; a++) par_set(md, &q[a], v1[a]);
            double j1, nf1;
            if (score(c, &j1, NULL, &nf1) || !(j1 < j)) {
                c->failed = 0;
                for (int a = 0; a < np; a++) par_set(md, &q[a], v0[a]);
            } else {
                j = j1;
                s2 = nf > np && j / (nf - np) > 1 ? j / (nf - np) : 1;
            }
        }
    }
    par_record(r, md, q, np);
    for (int a = 0; a < np; a++) {
        double sd = sqrt(s2 * cov[a][a]);
        if (!isfinite(sd)) continue;
        r->par[a].lo = r->par[a].value - 1.96 * sd;
        r->par[a].hi = r->par[a].value + 1.96 * sd;
        for (int b = 0; b < np; b++)
            r->corr[a][b] = cov[a][b] / sqrt(cov[a][a] * cov[b][b]);
        int f = q[a].f;
        if (!r->find[f].refit) {
            r->lo[r->find_fx[f]][q[a].j] = r->par[a].lo;
            r->hi[r->find_fx[f]][q[a].j] = r->par[a].hi;
        }
    }
    return DRL_OK;
}

/* ------------------------------------------------- what remains */

/* a channel's residual past the noise: a spectral line (drl_line_test at
 * o->alpha), spikes (past 5 robust sigmas; a held spike counts once) or
 * its rms and bias; never a guess at an effect */
static int remains(ctx *c, const drl_explain_opts *o, drl_explain_result *r)
{
    int oom = 0;
    const drl_meas *m = c->m;
    for (int j = 0; j < c->nout; j++) {
        const drl_explain_chan *ch = &r->ch[j];
        const float *y = c->y[j], *yh = c->yh[j];
        /* a held channel read beside its commands (the same slow logger,
         * c->held 0: the model is not held) cannot be met closer than the
         * model's own move within a reading: that much of the residual is
         * the holding's, not structure to explain */
        double floor2 = ch->noise * ch->noise;
        if (r->ch[j].sampling.held && !c->held[j]) {
            double he = 0, start = NAN;
            size_t nh = 0;
            for (size_t k = 0; k < m->n; k++) {
                if (!isfinite(y[k]) || !isfinite(yh[k])) {
                    start = NAN;
                    continue;
                }
                if (k == 0 || y[k] != y[k - 1] || !isfinite(start)) start = yh[k];
                he += ((double)yh[k] - start) * ((double)yh[k] - start);
                nh++;
            }
            if (nh) floor2 += he / (double)nh;
        }
        int over = ch->rmse_after > o->floor_ratio * sqrt(floor2);
        /* the residual by readings (a held channel's run of equal rows is
         * one), each against the median of the 5 around it: a spike is a
         * reading apart from its neighbours, where a transient's error
         * (a slow logger's late commands, a drive a little off) moves
         * with them */
        size_t nr = 0;
        double bias = 0;
        size_t nb = 0;
        double *rv = malloc(m->n * sizeof *rv), *dv = malloc(m->n * sizeof *dv);
        size_t *rk = malloc(m->n * sizeof *rk);
        int nout = 0;
        double first[DRL_EXPLAIN_OUTLIERS], sig = ch->noise;
        oom |= !rv || !dv || !rk;
        if (rv && dv && rk) {
            int hd = r->ch[j].sampling.held;
            for (size_t k = 0; k < m->n; k++) {
                if (!isfinite(y[k]) || !isfinite(yh[k])) continue;
                double d = (double)y[k] - yh[k];
                bias += d;
                nb++;
                if (hd && k > 0 && nr > 0 && y[k] == y[k - 1]) continue;
                rv[nr] = d;
                rk[nr++] = k;
            }
            for (size_t i = 0; i < nr; i++) {
                double w[5];
                int nw = 0;
                for (size_t t = i >= 2 ? i - 2 : 0; t <= i + 2 && t < nr; t++) w[nw++] = rv[t];
                qsort(w, (size_t)nw, sizeof *w, drl_cmp_double);
                dv[i] = rv[i] - w[nw / 2];
            }
            /* their robust spread, on a stride; never below the floor (a
             * quantised residual's may read 0) */
            size_t step = nr > 40000 ? nr / 20000 : 1, cnt = 0;
            double *e = malloc((nr / step + 1) * sizeof *e);
            if (e) {
                for (size_t i = 0; i < nr; i += step) e[cnt++] = fabs(dv[i]);
                if (cnt > 20) {
                    qsort(e, cnt, sizeof *e, drl_cmp_double);
                    /* |d| of a median-of-5 residual: 0.6745 x its sd at the
                     * median, which is about the noise's */
                    double sd = e[cnt / 2] / 0.6745;
                    if (sd > sig) sig = sd;
                }
                free(e);
            }
            int in_run = 0;
            for (size_t i = 0; i < nr; i++) {
                int out = sig > 0 && fabs(dv[i]) > 5 * sig;
                if (out && !in_run) {
                    if (nout < DRL_EXPLAIN_OUTLIERS)
                        first[nout] = m->x0 + (double)rk[i] * m->dx;
                    nout++;
                }
                in_run = out;
            }
        }
        free(rv);
        free(dv);
        free(rk);
        bias = nb ? bias / (double)nb : 0;
        if (!over && nout < 3) continue;
        drl_unexplained *u = &r->un[r->nun++];
        u->channel = c->out[j];
        u->excess = sqrt(fmax(0, ch->rmse_after * ch->rmse_after -
                                     ch->noise * ch->noise));
        u->outliers = nout;
        for (int i = 0; i < nout && i < DRL_EXPLAIN_OUTLIERS; i++)
            u->outlier_x[i] = first[i];
        u->p = 1;
        drl_line line;
        memset(&line, 0, sizeof line);
        if (over)
            drl_line_test(y, yh, m->n, m->dx, o->alpha > 0 ? o->alpha : 0.01, &line);
        const char *unit = m->by_depth ? "ft" : "s";
        if (line.found) {
            u->periodic = 1;
            u->freq = line.freq;
            u->p = line.p;
            snprintf(u->signature, sizeof u->signature,
                     "a periodic line at %.4g %s (%.0f cycles in the log, "
                     "false-alarm p %.2g), %.3g rms above the noise",
                     line.freq, m->by_depth ? "per ft" : "Hz", line.cycles,
                     line.p, u->excess);
        } else if (nout >= 3) {
            snprintf(u->signature, sizeof u->signature,
                     "%d spikes past 5 robust sigmas (%.3g), the first at "
                     "%.4g %s", nout, sig, u->outlier_x[0], unit);
        } else {
            snprintf(u->signature, sizeof u->signature,
                     "rms %.4g above a noise floor of %.4g; bias %.4g; no "
                     "periodic line, no spikes", ch->rmse_after, ch->noise, bias);
        }
    }
    return oom;
}

/* ------------------------------------------------------- explain */

/* a held channel's logger also wrote the commands: the changes of the
 * logged commands fall on its readings (4 in 5 at least: a quantised
 * reading may repeat by chance; a command of its own rate lands on one
 * in rows_per_reading).  Each command step is
 * then logged late by up to a reading, which the model, replayed on
 * them, repeats; read unheld (the model leading within each reading)
 * the two lags cancel on average, where holding the model keeps the
 * commands' */
static int cmds_on_readings(const drl_meas *m, const float *y)
{
    static const int cc[2] = {C_FEED_CMD, C_RPM_CMD};
    int steps = 0, on = 0;
    for (int i = 0; i < 2; i++) {
        const float *u = drl_meas_series(m, cc[i]);
        for (size_t k = 1; u && k < m->n; k++) {
            if (!(u[k] != u[k - 1]) || !isfinite(u[k]) || !isfinite(u[k - 1])) continue;
            on += !(isfinite(y[k]) && y[k] == y[k - 1]);
            steps++;
        }
    }
    return steps > 0 && 5 * on >= 4 * steps;
}

drl_status drl_explain(drl_model *md, const drl_meas *m,
                       const drl_explain_opts *o, drl_explain_result *r,
                       drl_err *err)
{
    memset(r, 0, sizeof *r);
    for (int i = 0; i < DRL_MODEL_MAXFX; i++)
        for (int j = 0; j < DRL_FX_MAXP; j++) r->lo[i][j] = r->hi[i][j] = NAN;
    ctx c;
    memset(&c, 0, sizeof c);
    c.only = -1;
    c.md = md;
    c.m = m;
    /* the outputs to explain: what the log measured and the model makes */
    static const int outs_cmd[] = {C_FEED, C_RPM, C_PROT, C_RN, C_ROP};
    static const int outs_act[] = {C_PROT, C_RN, C_ROP};
    const int *outs = md->mode == DRL_REPLAY_COMMANDS ? outs_cmd : outs_act;
    int nouts = md->mode == DRL_REPLAY_COMMANDS ? 5 : 3;
    for (int i = 0; i < nouts; i++) {
        const float *y = drl_meas_series(m, outs[i]);
        if (!y) continue;
        drl_sampling *sp = &r->ch[c.nout].sampling;
        drl_sampling_of(y, m->n, sp);
        double s = drl_noise_floor(y, m->n);
        if (!(s > 0)) s = 1e-6 * span(y, m->n);
        double ne = sp->neff_ratio > 0 && sp->neff_ratio <= 1 ? sp->neff_ratio : 1;
        c.out[c.nout] = outs[i];
        c.y[c.nout] = y;
        c.s2[c.nout] = s * s;
        c.neff[c.nout] = ne;
        c.held[c.nout] = sp->held && !cmds_on_readings(m, y);
        c.wt[c.nout] = ne / (s * s);
        c.nout++;
    }
    if (c.nout == 0)
        return drl_err_set(err, DRL_EINVAL, "explain: the log measures none "
                           "of the model's outputs (feed, rpm, prot, rn, rop)");
    if (m->n < 200)
        return drl_err_set(err, DRL_EINVAL, "explain: %zu samples; a fit "
                           "needs at least 200", m->n);
    for (int i = 0; i < DRL_NCOLS; i++) {
        int want = i == C_ROP; /* the band's start reads it */
        for (int j = 0; j < c.nout; j++) want |= c.out[j] == i;
        if (!want) continue;
        c.outv[i] = malloc(m->n * sizeof(float));
        if (!c.outv[i]) {
            free_ctx(&c);
            return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
        }
    }
    for (int j = 0; j < c.nout; j++) c.yh[j] = c.outv[c.out[j]];
    double j0, h0, nfit;
    c.full = 1;
    if (score(&c, &j0, &h0, &nfit)) {
        free_ctx(&c);
        return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
    }
    channel_stats(&c, r, 0);
    c.full = 0;
    /* the whole log's cost of the model as it stands, while known (each
     * costs a replay of the whole log: on a long one the most of what
     * does not run side by side), and whether the output buffers still
     * hold that model's whole-log replay */
    double jwhole = j0;
    int whole_fresh = 0;
    /* a long log: the search runs on 4 windows spread along it */
    size_t budget = o->fit_samples > 0 ? o->fit_samples : 100000;
    /* windows need the log's depth: without it each would start from the
     * model's first depth */
    if (m->n > budget && drl_meas_series(m, C_DEPTH)) {
        c.nwin = 4;
        for (int w = 0; w < c.nwin; w++) {
            c.wn[w] = budget / (size_t)c.nwin;
            c.w0[w] = (m->n - c.wn[w]) * (size_t)w / (size_t)(c.nwin - 1);
        }
        if (score(&c, &j0, &h0, &nfit)) {
            free_ctx(&c);
            return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
        }
    }
    double nall = 0;
    for (int j = 0; j < c.nout; j++)
        for (size_t k = 0; k < m->n; k++)
            if (in_window(&c, k) && isfinite(c.y[j][k]) && isfinite(c.yh[j][k]))
                nall += c.neff[j];
    double nho = nall - nfit;
    /* the refits that compete with the effects: the model's free list,
     * else every one drl_free_is_refit names; none when refits are off.
     * There is no calibration first: fitted before any effect is sought,
     * a drive's gain soaks up a sensor's */
    int ids[DRL_NFREE], nids = 0, done[DRL_NFREE] = {0}, nrefit = 0;
    for (int i = 0; o->refits && i < (md->nfree > 0 ? md->nfree : DRL_NFREE); i++) {
        int id = md->nfree > 0 ? md->free_id[i] : i;
        if (id < 0 || id >= DRL_NFREE || (md->nfree == 0 && !drl_free_is_refit(id)))
            continue;
        if (refit_ok(md, m, id)) ids[nids++] = id;
    }
    int nfx0 = md->nfx;
    enum { MAXC = DRL_NFX * DRL_NCOLS + DRL_NFREE };
    /* candidates while they pay */
    while (md->nfx + nrefit < o->max_effects && md->nfx < DRL_MODEL_MAXFX &&
           r->nfind < DRL_MODEL_MAXFX) {
        /* explained to the noise floor: nothing more to claim */
        if (j0 <= o->floor_ratio * o->floor_ratio * nfit) break;
        /* each channel's cost as the model stands: a candidate fitted on
         * a channel already at its floor cannot mend it (one replay) */
        int at_floor[DRL_NCOLS] = {0};
        {
            double ja, na_;
            if (score(&c, &ja, NULL, &na_)) {
                free_ctx(&c);
                return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
            }
            for (int i = 0; i < c.nout; i++)
                at_floor[c.out[i]] = c.jch[i] <= o->floor_ratio * o->floor_ratio * c.nch[i];
            whole_fresh = whole_fresh && !c.nwin;
        }
        /* the round's candidates, in a fixed order: the best is the
         * first of the lowest cost, however many fitted them */
        int kinds[MAXC], chans[MAXC], ncand = 0;
        for (int k = 0; k < DRL_NFX; k++)
            for (int ch = 0; ch < DRL_NCOLS; ch++) {
                if (!drl_fx_applies(k, ch)) continue;
                /* the effect's channel must be in play */
                int ok = 0;
                if (k == DRL_FX_DEADBAND || k == DRL_FX_CMD_DELAY)
                    ok = md->mode == DRL_REPLAY_COMMANDS;
                else if (k == DRL_FX_SLEW || k == DRL_FX_ASYM_LAG)
                    ok = md->mode == DRL_REPLAY_COMMANDS &&
                         drl_meas_series(m, ch) != NULL;
                else if (k == DRL_FX_WEAR || k == DRL_FX_ROCK_BAND)
                    ok = drl_meas_series(m, C_ROP) || drl_meas_series(m, C_RN);
                else if (k == DRL_FX_DROOP)
                    ok = drl_meas_series(m, C_RPM) != NULL;
                else
                    for (int j = 0; j < c.nout; j++) ok |= c.out[j] == ch;
                /* one of a kind on a channel */
                for (int f = 0; f < md->nfx; f++)
                    if (md->fx[f].kind == (drl_fx_kind)k && md->fx[f].channel == ch)
                        ok = 0;
                if (!ok || at_floor[own_channel(m, k, ch)]) continue;
                kinds[ncand] = k;
                chans[ncand++] = ch;
            }
        for (int i = 0; i < nids; i++) {
            if (done[ids[i]] || at_floor[refit_channel(m, ids[i])]) continue;
            kinds[ncand] = DRL_NFX + ids[i];
            chans[ncand++] = refit_channel(m, ids[i]);
        }
        /* for progress: the rounds left could each fit as many */
        int rounds = o->max_effects - md->nfx - nrefit, round0 = r->candidates;
        if (rounds > DRL_MODEL_MAXFX - md->nfx) rounds = DRL_MODEL_MAXFX - md->nfx;
        if (ncand == 0) break;
        /* handed out the costliest first (the most parameters: the most
         * replays), so that no long fit starts last and leaves the other
         * threads idle; judged in the fixed order still */
        int perm[MAXC], at[MAXC], np_ = 0;
        for (int want = DRL_FX_MAXP; want >= 1; want--)
            for (int i = 0; i < ncand; i++)
                if (cand_np(kinds[i]) == want) perm[np_++] = i;
        for (int i = 0; i < ncand; i++) at[perm[i]] = i;
        int nw = drl_par_workers(o->par, ncand);
        roundctx rc = {&c, o, kinds, chans, perm, md,
                       calloc((size_t)nw, sizeof(worker)), nw, r->candidates,
                       round0 + ncand * rounds};
        candout *res = calloc((size_t)ncand, sizeof *res);
        drl_err me;
        drl_status st = !rc.w || !res
            ? drl_err_set(&me, DRL_ENOMEM, "explain: out of memory")
            : drl_par_map(o->par, ncand, sizeof *res, fit_item, &rc, res,
                          o->progress ? round_tick : NULL, &rc, &me);
        round_free(&rc);
        if (st) {
            free(res);
            free_ctx(&c);
            r->replays = c.replays;
            return drl_err_set(err, st, "%s", st == DRL_ESTOP ? "interrupted" : me.msg);
        }
        /* each candidate's delta BIC; the best that pays, in the fixed
         * order */
        cand cds[MAXC];
        int bi = -1, fi = -1;
        for (int i = 0; i < ncand; i++) {
            cds[i] = res[at[i]].cd;
            c.replays += res[at[i]].replays;
            cand *cd = &cds[i];
            cd->pays = 0;
            cd->dbic = INFINITY;
            if (!isfinite(cd->j)) continue;
            cd->pays = drl_explain_pays(o, cand_np(kinds[i]), j0, cd->j, nfit, h0,
                                        cd->jho, nho, 1, 1, &cd->dbic);
            if (cd->pays && (bi < 0 || cd->dbic < cds[bi].dbic)) bi = i;
        }
        r->candidates += ncand;
        free(res);
        /* the pick: an effect beaten by a refit that does not pay is
         * dropped and the pick made again among the rest (an effect that
         * pays on another channel is still there to find) */
        int ki = -1;
        for (;;) {
            bi = -1;
            for (int i = 0; i < ncand; i++)
                if (cds[i].pays && (bi < 0 || cds[i].dbic < cds[bi].dbic)) bi = i;
            if (bi < 0) break;
            /* of those that fit as well as the best (within the
             * ambiguity), the one kept: a refit before an effect, ...
             * (kept_before) */
            ki = bi;
            for (int i = 0; i < ncand; i++)
                if (cds[i].pays && cds[i].dbic <= cds[bi].dbic + o->ambiguity &&
                    kept_before(&cds[i], &cds[ki]))
                    ki = i;
            /* an effect must beat the round's best refit of what it
             * explains (fitted on its channel) on the held-out stretches
             * too; else the refit is taken, if it pays.  A refit on
             * another channel mends another error, which the held-out
             * cost cannot weigh against this one */
            fi = -1;
            for (int i = 0; i < ncand; i++)
                if (cds[i].refit && cds[i].own == cds[ki].own && isfinite(cds[i].dbic) &&
                    (fi < 0 || cds[i].dbic < cds[fi].dbic))
                    fi = i;
            if (!cds[ki].refit && fi >= 0 && cds[fi].jho <= cds[ki].jho) {
                if (!cds[fi].pays) {
                    cds[ki].pays = 0;
                    ki = -1;
                    continue;
                }
                ki = fi;
            }
            break;
        }
        if (ki < 0) break;
        /* the runner-up, when it fits as well and pays: not identifiable */
        int ai = -1;
        for (int i = 0; i < ncand; i++)
            if (i != ki && cds[i].pays && isfinite(cds[i].dbic) &&
                fabs(cds[i].dbic - cds[ki].dbic) <= o->ambiguity &&
                (ai < 0 || cds[i].dbic < cds[ai].dbic))
                ai = i;
        cand best = cds[ki];
        if (c.nwin) { /* found on windows: it must pay on the whole log */
            double fb = jwhole, fa;
            c.full = 1;
            int e1 = isnan(fb) ? score(&c, &fb, NULL, NULL) : 0;
            cand_apply(md, &best);
            int e2 = score(&c, &fa, NULL, NULL);
            cand_unapply(md, &best);
            c.full = 0;
            c.failed = 0;
            whole_fresh = 0; /* the buffers hold the model with it */
            if (e1 || e2 || !(fa < fb)) break;
            jwhole = fa; /* the model with it, as it is added below */
            whole_fresh = 1;
        }
        cand_apply(md, &best);
        int f = r->nfind++;
        r->find[f] = finding_of(&best);
        r->find_dbic[f] = best.dbic;
        if (best.refit) {
            r->find_fx[f] = -1;
            done[best.param] = 1;
            nrefit++;
        } else {
            r->find_fx[f] = r->nfx;
            r->fx[r->nfx] = best.fx;
            r->dbic[r->nfx] = best.dbic;
            r->nfx++;
        }
        if (ai >= 0) {
            r->has_alt[f] = 1;
            r->alt[f] = finding_of(&cds[ai]);
            r->alt_dbic[f] = cds[ai].dbic - best.dbic;
        }
        j0 = best.j;
        h0 = best.jho;
    }
    drl_status st = intervals(&c, r, nfx0, err);
    if (st) {
        free_ctx(&c);
        return st;
    }
    if (r->npar) whole_fresh = 0; /* the buffers hold a nudged model */
    c.full = 1;
    /* the last whole-log replay was of the model as it ended: the buffers
     * hold the figures after (a replay is deterministic) */
    if (!whole_fresh && score(&c, &j0, &h0, &nfit)) {
        free_ctx(&c);
        return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
    }
    channel_stats(&c, r, 1);
    if (remains(&c, o, r)) {
        free_ctx(&c);
        return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
    }
    r->nch = c.nout;
    r->replays = c.replays;
    free_ctx(&c);
    return DRL_OK;
}
