/* explain.c - from a residual to the effect a model lacks: every candidate
 * effect is fitted (a coarse grid, then NLopt), judged on held-out
 * stretches of the log and by BIC, and the best added while effects pay;
 * what remains is named (a spectral peak: periodic) or described. */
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
}

typedef struct {
    drl_model *md;
    const drl_meas *m;
    int nout;
    int out[DRL_EXPLAIN_MAXCH];
    const float *y[DRL_EXPLAIN_MAXCH];
    double s2[DRL_EXPLAIN_MAXCH];   /* noise variance of each channel */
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

static int score(ctx *c, double *jfit, double *jho, size_t *nfit)
{
    const drl_meas *m = c->m;
    int nw = c->full || c->nwin == 0 ? 1 : c->nwin;
    double a = 0, b = 0;
    size_t na = 0;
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
            const float *y = c->y[i], *yh = c->yh[i];
            double wt = 1.0 / c->s2[i];
            for (size_t k = k0; k < k0 + kn; k++) {
                if (!isfinite(y[k]) || !isfinite(yh[k])) continue;
                double e = (double)y[k] - yh[k];
                if (!c->all && held_out(k, m->n)) b += wt * e * e;
                else {
                    a += wt * e * e;
                    na++;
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
} fitctx;

static double fit_cost(void *p, const double *x, double *con, int *abort)
{
    (void)con;
    fitctx *f = p;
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

typedef struct {
    drl_fx fx;
    double j, jho;
} cand;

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

/* fits one candidate into md->fx[md->nfx] (md->nfx is raised for the
 * fit and restored); the best parameters into cd */
static drl_status fit_one(ctx *c, const drl_explain_opts *o, drl_fx_kind kind,
                          int chan, cand *cd, drl_err *err)
{
    drl_model *md = c->md;
    int base = md->nfx;
    drl_fx *slot = &md->fx[base];
    memset(slot, 0, sizeof *slot);
    slot->kind = kind;
    slot->channel = chan;
    md->nfx = base + 1;
    int np = drl_fx_nparams(kind);
    double lo[3] = {0}, hi[3] = {0}, x0[3] = {0};
    int lg[3] = {0};
    const float *ym = drl_meas_series(c->m, chan);
    double r = ym ? span(ym, c->m->n) : 1;
    const float *dd = drl_meas_series(c->m, C_DEPTH);
    switch (kind) {
    case DRL_FX_GAIN: lo[0] = 0.5; hi[0] = 2; x0[0] = 1; break;
    case DRL_FX_OFFSET: lo[0] = -0.5 * r; hi[0] = 0.5 * r; x0[0] = 0; break;
    case DRL_FX_DELAY: lo[0] = 0; hi[0] = 2; x0[0] = 0.05; break;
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
    fitctx fc = {c, slot, np};
    /* fit on the channel the effect shows in first: another effect's
     * error elsewhere (a gain on prot, say) cannot pull it off; judged
     * below on every channel */
    int own = kind == DRL_FX_DEADBAND ? (chan == C_FEED_CMD ? C_FEED : C_RPM)
              : kind == DRL_FX_DROOP ? C_RPM
              : kind == DRL_FX_WEAR || kind == DRL_FX_ROCK_BAND
                  ? (drl_meas_series(c->m, C_ROP) ? C_ROP : C_RN)
                  : chan;
    c->only = -1;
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
        return st;
    }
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
    double jf, jh;
    if (score(c, &jf, &jh, NULL)) {
        c->failed = 0;
        jf = jh = INFINITY;
    }
    cd->j = jf;
    cd->jho = jh;
    md->nfx = base;
    return DRL_OK;
}

/* ------------------------------------------------------- spectrum */


static void fft(double *re, double *im, size_t n)
{
    for (size_t i = 1, j = 0; i < n; i++) {
        size_t bit = n >> 1;
        for (; j & bit; bit >>= 1) j ^= bit;
        j ^= bit;
        if (i < j) {
            double t = re[i]; re[i] = re[j]; re[j] = t;
            t = im[i]; im[i] = im[j]; im[j] = t;
        }
    }
    for (size_t len = 2; len <= n; len <<= 1) {
        double a = -2 * M_PI / (double)len;
        for (size_t i = 0; i < n; i += len)
            for (size_t k = 0; k < len / 2; k++) {
                double wr = cos(a * (double)k), wi = sin(a * (double)k);
                double xr = re[i + k + len / 2] * wr - im[i + k + len / 2] * wi;
                double xi = re[i + k + len / 2] * wi + im[i + k + len / 2] * wr;
                re[i + k + len / 2] = re[i + k] - xr;
                im[i + k + len / 2] = im[i + k] - xi;
                re[i + k] += xr;
                im[i + k] += xi;
            }
    }
}

/* the residual's strongest spectral line: its frequency and how far it
 * stands above the median power (0 when there is none) */
static double peak_line(const float *y, const float *yh, size_t n, double dx,
                        double *freq)
{
    /* block means bring it to at most 2^15 points (and filter what would
     * alias) */
    size_t blk = 1;
    while (n / blk > 32768) blk *= 2;
    size_t np = 1;
    while (np * 2 <= n / blk) np *= 2;
    double *re = calloc(np, sizeof *re), *im = calloc(np, sizeof *im);
    double *pw = malloc(np / 2 * sizeof *pw);
    if (!re || !im || !pw) {
        free(re); free(im); free(pw);
        return 0;
    }
    double mean = 0;
    size_t cnt = 0;
    for (size_t i = 0; i < np; i++) {
        double s = 0;
        size_t c = 0;
        for (size_t k = i * blk; k < (i + 1) * blk && k < n; k++)
            if (isfinite(y[k]) && isfinite(yh[k])) {
                s += (double)y[k] - yh[k];
                c++;
            }
        re[i] = c ? s / (double)c : 0;
        mean += re[i];
        cnt++;
    }
    mean /= (double)cnt;
    for (size_t i = 0; i < np; i++) {
        double w = 0.5 - 0.5 * cos(2 * M_PI * (double)i / (double)(np - 1));
        re[i] = (re[i] - mean) * w; /* Hann */
    }
    fft(re, im, np);
    size_t best = 2, nb = np / 2;
    for (size_t i = 0; i < nb; i++) {
        pw[i] = re[i] * re[i] + im[i] * im[i];
        if (i >= 2 && pw[i] > pw[best]) best = i;
    }
    double pk = pw[best];
    /* against its neighbourhood, not the whole spectrum: red noise rises
     * smoothly toward low frequencies, a line stands alone */
    double loc[64];
    int nl = 0;
    for (long i = (long)best - 32; i <= (long)best + 32 && nl < 64; i++)
        if (i >= 1 && (size_t)i < nb && labs(i - (long)best) > 2) loc[nl++] = pw[i];
    double med = 0;
    if (nl > 4) {
        qsort(loc, (size_t)nl, sizeof *loc, drl_cmp_double);
        med = loc[nl / 2];
    }
    free(re);
    free(im);
    free(pw);
    *freq = (double)best / ((double)np * (double)blk * dx);
    return med > 0 ? pk / med : 0;
}

/* ------------------------------------------------------- explain */

typedef struct {
    ctx *c;
} freectx;

static double free_cost(void *p, const double *x, double *con, int *abort)
{
    (void)con;
    ctx *c = ((freectx *)p)->c;
    if (c->failed) {
        *abort = 1;
        return 0;
    }
    for (int i = 0; i < c->md->nfree; i++) drl_model_set(c->md, c->md->free_id[i], x[i]);
    double j;
    if (score(c, &j, NULL, NULL)) {
        c->failed = 0;
        return DRL_OPT_BAD;
    }
    return j;
}

static drl_status fit_free(ctx *c, const drl_explain_opts *o, drl_explain_result *r,
                           drl_err *err)
{
    drl_model *md = c->md;
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    snprintf(oc.algorithm, sizeof oc.algorithm, "LN_BOBYQA");
    oc.n = md->nfree;
    for (int i = 0; i < md->nfree; i++) {
        int id = md->free_id[i];
        double v = drl_model_get(md, id);
        r->free_id[i] = id;
        r->free_before[i] = v;
        switch (id) {
        case DRL_FREE_FEED_GAIN:
        case DRL_FREE_ROT_GAIN: oc.lo[i] = 0.5 * v; oc.hi[i] = 2 * v; break;
        case DRL_FREE_C0: oc.lo[i] = v - 1000; oc.hi[i] = v + 1000; break;
        case DRL_FREE_C1: oc.lo[i] = 0; oc.hi[i] = 4 * v + 1; break;
        default: oc.lo[i] = 0; oc.hi[i] = 0.05; break;
        }
        oc.x0[i] = v;
    }
    oc.max_evals = 60 * md->nfree + 60;
    oc.xtol_rel = 1e-7;
    oc.step = 0.05;
    oc.interrupt = o->interrupt;
    freectx fc = {c};
    drl_opt_result res;
    drl_status st = drl_opt_run(&oc, free_cost, &fc, &res, err);
    if (st) return st;
    for (int i = 0; i < md->nfree; i++) {
        drl_model_set(md, md->free_id[i], res.x[i]);
        r->free_after[i] = res.x[i];
    }
    r->nfree = md->nfree;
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
    drl_status st = fit_one(c, o, (drl_fx_kind)rc->kinds[i], rc->chans[i],
                            &co->cd, err);
    co->replays = c->replays - r0;
    c->failed = 0;
    if (st == DRL_ESTOP) return st;
    if (st) {
        char why[sizeof err->msg];
        snprintf(why, sizeof why, "%s", err->msg);
        return drl_err_set(err, st, "%s on %s: %s", drl_fx_name(rc->kinds[i]),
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

drl_status drl_explain(drl_model *md, const drl_meas *m,
                       const drl_explain_opts *o, drl_explain_result *r,
                       drl_err *err)
{
    memset(r, 0, sizeof *r);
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
        double s = drl_noise_floor(y, m->n);
        if (!(s > 0)) s = 1e-6 * span(y, m->n);
        c.out[c.nout] = outs[i];
        c.y[c.nout] = y;
        c.s2[c.nout] = s * s;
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
    double j0, h0;
    size_t nfit;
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
    size_t nall = 0;
    for (int j = 0; j < c.nout; j++)
        for (size_t k = 0; k < m->n; k++)
            nall += in_window(&c, k) && isfinite(c.y[j][k]) && isfinite(c.yh[j][k]);
    double nho = (double)nall - (double)nfit;
    /* the model's own free parameters first: its calibration, before any
     * effect is sought */
    if (md->nfree > 0) {
        jwhole = NAN; /* the calibration changes the model */
        drl_status st = fit_free(&c, o, r, err);
        if (st) {
            free_ctx(&c);
            return st;
        }
        if (score(&c, &j0, &h0, &nfit)) {
            free_ctx(&c);
            return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
        }
    }
    /* candidates while they pay */
    while (md->nfx < o->max_effects && md->nfx < DRL_MODEL_MAXFX) {
        /* explained to the noise floor: nothing more to claim */
        if (j0 <= o->floor_ratio * o->floor_ratio * (double)nfit) break;
        /* the round's candidates, in a fixed order: the best is the
         * first of the lowest cost, however many fitted them */
        int kinds[DRL_NFX * DRL_NCOLS], chans[DRL_NFX * DRL_NCOLS], ncand = 0;
        for (int k = 0; k < DRL_NFX; k++)
            for (int ch = 0; ch < DRL_NCOLS; ch++) {
                if (!drl_fx_applies(k, ch)) continue;
                /* the effect's channel must be in play */
                int ok = 0;
                if (k == DRL_FX_DEADBAND)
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
                if (!ok) continue;
                kinds[ncand] = k;
                chans[ncand++] = ch;
            }
        /* for progress: the rounds left could each fit as many */
        int rounds = o->max_effects - md->nfx, round0 = r->candidates;
        if (rounds > DRL_MODEL_MAXFX - md->nfx) rounds = DRL_MODEL_MAXFX - md->nfx;
        cand best;
        memset(&best, 0, sizeof best);
        best.j = best.jho = INFINITY;
        if (ncand == 0) break;
        /* handed out the costliest first (the most parameters: the most
         * replays), so that no long fit starts last and leaves the other
         * threads idle; judged in the fixed order still */
        int perm[DRL_NFX * DRL_NCOLS], at[DRL_NFX * DRL_NCOLS], np_ = 0;
        for (int want = DRL_FX_MAXP; want >= 1; want--)
            for (int i = 0; i < ncand; i++)
                if (drl_fx_nparams(kinds[i]) == want) perm[np_++] = i;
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
        for (int i = 0; i < ncand; i++) {
            const candout *ri = &res[at[i]];
            c.replays += ri->replays;
            if (ri->cd.j < best.j) best = ri->cd;
        }
        r->candidates += ncand;
        free(res);
        if (!isfinite(best.j)) break;
        double dbic;
        if (!drl_explain_pays(o, drl_fx_nparams(best.fx.kind), j0, best.j,
                              (double)nfit, h0, best.jho, nho, 1, 1, &dbic))
            break;
        if (c.nwin) { /* found on windows: it must pay on the whole log */
            double fb = jwhole, fa;
            c.full = 1;
            int e1 = isnan(fb) ? score(&c, &fb, NULL, NULL) : 0;
            md->fx[md->nfx] = best.fx;
            md->nfx++;
            int e2 = score(&c, &fa, NULL, NULL);
            md->nfx--;
            c.full = 0;
            c.failed = 0;
            whole_fresh = 0; /* the buffers hold the model with it */
            if (e1 || e2 || !(fa < fb)) break;
            jwhole = fa; /* the model with it, as it is added below */
            whole_fresh = 1;
        }
        md->fx[md->nfx] = best.fx;
        r->fx[r->nfx] = best.fx;
        r->dbic[r->nfx] = dbic;
        r->nfx++;
        md->nfx++;
        j0 = best.j;
        h0 = best.jho;
    }
    c.full = 1;
    /* the last whole-log replay was of the model as it ended: the buffers
     * hold the figures after (a replay is deterministic) */
    if (!whole_fresh && score(&c, &j0, &h0, &nfit)) {
        free_ctx(&c);
        return drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
    }
    channel_stats(&c, r, 1);
    /* what remains */
    for (int j = 0; j < c.nout; j++) {
        drl_explain_chan *ch = &r->ch[j];
        if (!(ch->rmse_after > o->floor_ratio * ch->noise)) continue;
        drl_unexplained *u = &r->un[r->nun++];
        u->channel = c.out[j];
        u->excess = sqrt(fmax(0, ch->rmse_after * ch->rmse_after -
                                     ch->noise * ch->noise));
        double f = 0;
        double ratio = peak_line(c.y[j], c.yh[j], m->n, m->dx, &f);
        if (ratio > 50) {
            u->periodic = 1;
            u->freq = f;
            snprintf(u->signature, sizeof u->signature,
                     "a line at %.4g Hz, %.0f times the median power", f, ratio);
        } else {
            double bias = 0;
            size_t n = 0;
            for (size_t k = 0; k < m->n; k++)
                if (isfinite(c.y[j][k]) && isfinite(c.yh[j][k])) {
                    bias += (double)c.y[j][k] - c.yh[j][k];
                    n++;
                }
            snprintf(u->signature, sizeof u->signature,
                     "rms %.4g above a noise floor of %.4g; bias %.4g",
                     ch->rmse_after, ch->noise, n ? bias / (double)n : 0);
        }
    }
    r->nch = c.nout;
    r->replays = c.replays;
    free_ctx(&c);
    return DRL_OK;
}
