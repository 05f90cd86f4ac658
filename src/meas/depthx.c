/* depthx.c - the model by depth and what compare and explain make of it:
 * the rock laws at each sample on the log's W and N, no dynamics, ROP
 * judged in log space (its errors are multiplicative: a factor, not a
 * difference, is what a formation or a worn bit changes) */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN };

static double first_depth(const drl_depthlog *dl)
{
    for (size_t k = 0; k < dl->n; k++)
        if (isfinite(dl->depth[k])) return dl->depth[k];
    return 0;
}

drl_status drl_depth_eval(const drl_model *md, const drl_depthlog *dl,
                          float *rop, float *prot, float *rn, int *ignored,
                          drl_err *err)
{
    drl_fxcore fx;
    drl_err e2;
    if (drl_fxcore_init(&fx, md->fx, md->nfx, 0, 0, 1, &e2))
        return drl_err_set(err, DRL_EINVAL, "the model: %s", e2.msg);
    int skip = 0;
    for (int i = 0; i < md->nfx; i++) {
        int k = md->fx[i].kind;
        skip += k == DRL_FX_DELAY || k == DRL_FX_SLEW || k == DRL_FX_DEADBAND ||
                k == DRL_FX_ASYM_LAG || k == DRL_FX_DROOP;
    }
    if (ignored) *ignored = skip;
    if (!md->strata || md->strata->n < 1)
        return drl_err_set(err, DRL_EINVAL, "the model has no strata");
    const drl_plantcfg *cfg = &md->drill.cfg;
    double d0 = first_depth(dl);
    int layer = 0;
    for (size_t k = 0; k < dl->n; k++) {
        if (!drl_depth_usable(dl, k)) {
            if (rop) rop[k] = NAN;
            if (prot) prot[k] = NAN;
            if (rn) rn[k] = NAN;
            continue;
        }
        double d = dl->depth[k];
        /* the log reads W and N through its sensors' gain and offset */
        double w = ((double)dl->w[k] - fx.b[C_FEED]) / fx.g[C_FEED];
        double n = ((double)dl->rpm[k] - fx.b[C_RPM]) / fx.g[C_RPM];
        layer = drl_strata_find(md->strata, d, layer);
        drl_rockout o;
        drl_rock_eval(&md->strata->rock[layer], w, n, &o);
        double f = drl_model_get(md, DRL_FREE_ROCK); /* the rock's refit */
        if (fx.wear > 0) f *= exp(-fx.wear * fabs(d - d0));
        for (int i = 0; i < md->nfx; i++) {
            const drl_fx *x = &md->fx[i];
            if (x->kind == DRL_FX_ROCK_BAND && d >= x->p[0] && d < x->p[1])
                f *= x->p[2];
        }
        if (rop) rop[k] = (float)drl_fx_reading(&fx, C_ROP, o.rop * f);
        if (rn) rn[k] = (float)drl_fx_reading(&fx, C_RN, o.rn * f);
        if (prot)
            prot[k] = (float)drl_fx_reading(&fx, C_PROT,
                                            o.pdist + cfg->c0 + cfg->c1 * n);
    }
    return DRL_OK;
}

/* ln of a series where it is above zero, else NaN */
static void ln_of(const float *y, float *out, size_t n)
{
    for (size_t k = 0; k < n; k++)
        out[k] = y[k] > 0 && y[k] < 1e30f ? (float)log(y[k]) : NAN;
}

/* a one-channel view of series y for drl_compare */
static drl_meas view_of(const drl_depthlog *dl, int col, float *y)
{
    drl_meas v;
    memset(&v, 0, sizeof v);
    v.n = dl->n;
    v.by_depth = 1;
    v.dx = 1;
    v.nch = 1;
    v.signal[0] = col;
    v.v[0] = y;
    return v;
}

/* the robust spread of a residual about the medians of its blocks of 32
 * samples: what a log that holds each reading for several rows (a slow
 * logger resampled onto a finer grid) still shows, where its second
 * differences are mostly zero; a band's edge moves few blocks */
static double local_spread(const float *e, size_t n)
{
    double *d = malloc((n + 1) * sizeof *d), blk[32];
    if (!d) return NAN;
    size_t nd = 0;
    for (size_t k = 0; k < n;) {
        int m = 0;
        size_t at = nd;
        for (; k < n && m < 32; k++)
            if (isfinite(e[k])) blk[m++] = d[nd++] = e[k];
        if (m < 8) {
            nd = at;
            continue;
        }
        qsort(blk, (size_t)m, sizeof *blk, drl_cmp_double);
        double med = 0.5 * (blk[(m - 1) / 2] + blk[m / 2]);
        for (size_t j = at; j < nd; j++) d[j] = fabs(d[j] - med);
    }
    double s = NAN;
    if (nd > 20) {
        qsort(d, nd, sizeof *d, drl_cmp_double);
        s = 1.4826 * d[nd / 2];
    }
    free(d);
    return s;
}

/* a channel's noise floor by depth: of the series or of the residual,
 * whichever is lower (W and N varying sample to sample show in the
 * series' second differences, not in a residual the laws explain), and
 * never below the residual's local spread; resid is overwritten */
static double depth_noise(const float *y, float *resid, const float *yh, size_t n)
{
    for (size_t k = 0; k < n; k++) resid[k] = y[k] - yh[k];
    double s = drl_noise_floor(y, n), s2 = drl_noise_floor(resid, n);
    if (isfinite(s2) && (!isfinite(s) || s2 < s)) s = s2;
    double l = local_spread(resid, n);
    if (isfinite(l) && (!isfinite(s) || l > s)) s = l;
    return s > 0 ? s : 1e-6;
}

drl_status drl_depth_compare(const drl_model *md, const drl_depthlog *dl,
                             drl_depth_cmp *r, drl_err *err)
{
    memset(r, 0, sizeof *r);
    size_t n = dl->n;
    float *buf = malloc(6 * (n ? n : 1) * sizeof *buf);
    if (!buf) return drl_err_set(err, DRL_ENOMEM, "out of memory for %zu samples", n);
    float *yh = buf, *ly = buf + n, *lyh = buf + 2 * n, *lw = buf + 3 * n,
          *lnn = buf + 4 * n, *tmp = buf + 5 * n;
    ln_of(dl->w, lw, n);
    ln_of(dl->rpm, lnn, n);
    const int ins[2] = {C_FEED, C_RPM};
    const float *lins[2] = {lw, lnn}, *lins_p[2] = {dl->w, dl->rpm};
    const int chans[3] = {C_ROP, C_RN, C_PROT};
    const float *ys[3] = {dl->rop, dl->rn, dl->prot};
    drl_status st = DRL_OK;
    for (int c = 0; c < 3 && !st; c++) {
        if (!ys[c]) continue;
        st = drl_depth_eval(md, dl, c == 0 ? yh : NULL, c == 2 ? yh : NULL,
                            c == 1 ? yh : NULL, &r->ignored, err);
        if (st) break;
        int ln = c < 2;
        drl_meas v;
        if (ln) {
            ln_of(ys[c], ly, n);
            ln_of(yh, lyh, n);
            v = view_of(dl, chans[c], ly);
        } else {
            /* the samples the laws are judged on alone */
            for (size_t k = 0; k < n; k++)
                tmp[k] = isfinite(yh[k]) ? ys[c][k] : NAN;
            v = view_of(dl, chans[c], tmp);
        }
        st = drl_compare(&v, chans[c], ln ? lyh : yh, ins, 2, ln ? lins : lins_p,
                         &r->st[r->nch], err);
        if (st) break;
        if (!ln) memcpy(ly, tmp, n * sizeof *ly);
        r->st[r->nch].noise = depth_noise(ly, tmp, ln ? lyh : yh, n);
        r->channel[r->nch] = chans[c];
        r->ln[r->nch] = ln;
        r->nch++;
    }
    free(buf);
    return st;
}

/* ------------------------------------------------------- explain */

/* held out: 4 samples in every 20, so that a layer is judged on samples
 * its fit did not see */
static int held(size_t k)
{
    return (k / 4) % 5 == 3;
}

typedef struct {
    drl_model *md;
    const drl_depthlog *dl;
    int nout;
    int out[3], ln[3];
    float *y[3];               /* ln y or y, NaN where not usable */
    float *yh[3];
    double s2[3];
    long evals;
    drl_err err;
} dctx;

static int chan_of(const dctx *c, int col)
{
    for (int i = 0; i < c->nout; i++)
        if (c->out[i] == col) return i;
    return -1;
}

/* the model as it stands into yh; 0 on success */
static int model_now(dctx *c)
{
    int ir = chan_of(c, C_ROP), in_ = chan_of(c, C_RN), ip = chan_of(c, C_PROT);
    c->evals++;
    if (drl_depth_eval(c->md, c->dl, c->yh[ir], ip >= 0 ? c->yh[ip] : NULL,
                       in_ >= 0 ? c->yh[in_] : NULL, NULL, &c->err))
        return -1;
    for (int i = 0; i < c->nout; i++)
        if (c->ln[i]) ln_of(c->yh[i], c->yh[i], c->dl->n);
    return 0;
}

/* the cost on the channels of group g (1: the penetration's, rop and rn;
 * 2: prot; 3: all): the channels are independent by depth, so an effect
 * is judged on the share it explains of its own channels' error */
static int group_of(int col)
{
    return col == C_PROT ? 2 : 1;
}

static void cost(const dctx *c, int g, double *jf, double *jh, double *nf,
                 double *nh)
{
    double a = 0, b = 0, na = 0, nb = 0;
    for (int i = 0; i < c->nout; i++)
        for (size_t k = 0; k < c->dl->n && (group_of(c->out[i]) & g); k++) {
            double e = (double)c->y[i][k] - c->yh[i][k];
            if (!isfinite(e)) continue;
            if (held(k)) {
                b += e * e / c->s2[i];
                nb++;
            } else {
                a += e * e / c->s2[i];
                na++;
            }
        }
    *jf = a;
    if (jh) *jh = b;
    if (nf) *nf = na;
    if (nh) *nh = nb;
}

/* mean and standard error of a channel's residual on the fitting samples
 * in [k0, k1] */
static double mean_resid(const dctx *c, int i, size_t k0, size_t k1, double *se,
                         size_t *cnt)
{
    double s = 0, ss = 0;
    size_t m = 0;
    for (size_t k = k0; k <= k1 && k < c->dl->n; k++) {
        double e = (double)c->y[i][k] - c->yh[i][k];
        if (!isfinite(e) || held(k)) continue;
        s += e;
        ss += e * e;
        m++;
    }
    if (cnt) *cnt = m;
    if (m < 2) {
        *se = INFINITY;
        return m ? s : 0;
    }
    /* never tighter than the noise allows: a held reading repeats */
    double mu = s / (double)m, var = fmax((ss - s * mu) / (double)(m - 1), c->s2[i]);
    *se = sqrt(var / (double)m);
    return mu;
}

/* the stretch [*k0, *k1] of samples whose residual (e, NaN: none) departs
 * most from zero, by the change points of a shift: the largest S^2 / m of
 * a stretch's sum S over its m samples.  On a long series the search runs
 * on block sums, then each edge is refined sample by sample within two
 * blocks.  0 when there is no stretch. */
static double best_stretch(const double *e, size_t n, size_t minlen,
                           size_t *k0, size_t *k1)
{
    size_t nb = n > 1500 ? 1500 : n, bl = (n + nb - 1) / (nb ? nb : 1);
    if (bl < 1) bl = 1;
    nb = (n + bl - 1) / bl;
    double *cs = malloc((nb + 1) * sizeof *cs), *cm = malloc((nb + 1) * sizeof *cm);
    if (!cs || !cm) {
        free(cs);
        free(cm);
        return 0;
    }
    cs[0] = cm[0] = 0;
    for (size_t b = 0; b < nb; b++) {
        double s = 0, m = 0;
        for (size_t k = b * bl; k < (b + 1) * bl && k < n; k++)
            if (isfinite(e[k])) {
                s += e[k];
                m++;
            }
        cs[b + 1] = cs[b] + s;
        cm[b + 1] = cm[b] + m;
    }
    double best = 0;
    size_t bi = 0, bj = 0;
    for (size_t i = 0; i < nb; i++)
        for (size_t j = i + 1; j <= nb; j++) {
            double m = cm[j] - cm[i];
            if (m < (double)minlen) continue;
            double s = cs[j] - cs[i], g = s * s / m;
            if (g > best) {
                best = g;
                bi = i;
                bj = j;
            }
        }
    free(cs);
    free(cm);
    if (!(best > 0)) return 0;
    size_t a = bi * bl, z = bj * bl < n ? bj * bl : n; /* [a, z) */
    if (bl > 1) {
        /* each edge within two blocks of where the blocks put it */
        for (int pass = 0; pass < 2; pass++) {
            size_t lo = pass == 0 ? (a > 2 * bl ? a - 2 * bl : 0)
                                  : (z > 2 * bl ? z - 2 * bl : 0);
            size_t hi = pass == 0 ? a + 2 * bl : z + 2 * bl;
            if (hi > n) hi = n;
            double gbest = -1;
            size_t at = pass == 0 ? a : z;
            for (size_t x = lo; x <= hi; x++) {
                size_t p = pass == 0 ? x : a, q = pass == 0 ? z : x;
                if (q <= p) continue;
                double s = 0, m = 0;
                for (size_t k = p; k < q; k++)
                    if (isfinite(e[k])) {
                        s += e[k];
                        m++;
                    }
                if (m < (double)minlen) continue;
                if (s * s / m > gbest) {
                    gbest = s * s / m;
                    at = x;
                }
            }
            if (pass == 0) a = at;
            else z = at;
        }
    }
    /* trim samples without a residual at both ends */
    while (a < z && !isfinite(e[a])) a++;
    while (z > a && !isfinite(e[z - 1])) z--;
    if (z <= a) return 0;
    *k0 = a;
    *k1 = z - 1;
    return best;
}

/* a band's edges between the samples that bound the stretch */
static void band_edges(const drl_depthlog *dl, size_t k0, size_t k1, double *top,
                       double *bot)
{
    double d0 = dl->depth[k0], d1 = dl->depth[k1];
    double step = dl->n > 1 ? fabs((double)dl->depth[dl->n - 1] - dl->depth[0]) /
                                  (double)(dl->n - 1) : 1;
    if (!(step > 0)) step = 1;
    *top = k0 > 0 && isfinite(dl->depth[k0 - 1]) && dl->depth[k0 - 1] < d0
               ? 0.5 * (dl->depth[k0 - 1] + d0) : d0 - 0.5 * step;
    *bot = k1 + 1 < dl->n && isfinite(dl->depth[k1 + 1]) && dl->depth[k1 + 1] > d1
               ? 0.5 * (d1 + dl->depth[k1 + 1]) : d1 + 0.5 * step;
}

/* the residual of rop on the fitting samples (or on all: fit = 0) */
static void rop_resid(const dctx *c, double *e, int fit)
{
    int i = chan_of(c, C_ROP);
    for (size_t k = 0; k < c->dl->n; k++) {
        double r = (double)c->y[i][k] - c->yh[i][k];
        e[k] = isfinite(r) && !(fit && held(k)) ? r : NAN;
    }
}

typedef struct {
    drl_fx fx;
    double j, jho, lo, hi;
} dcand;

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

/* one candidate's level from the residual of the model as it stands, in
 * closed form on the fitting samples; 0: no candidate */
static int fit_level(dctx *c, drl_fx_kind kind, int col, double *ework,
                     dcand *cd)
{
    const drl_depthlog *dl = c->dl;
    memset(cd, 0, sizeof *cd);
    cd->fx.kind = kind;
    cd->fx.channel = col;
    int i = chan_of(c, col);
    double se;
    size_t cnt;
    switch (kind) {
    case DRL_FX_GAIN:
        if (col == C_ROP) {
            double mu = mean_resid(c, i, 0, dl->n - 1, &se, &cnt);
            cd->fx.p[0] = clamp(exp(mu), 1e-3, 1e3);
            cd->lo = exp(mu - 1.96 * se);
            cd->hi = exp(mu + 1.96 * se);
        } else { /* prot: measured = g model */
            double sxy = 0, sxx = 0, see = 0;
            size_t m = 0;
            for (size_t k = 0; k < dl->n; k++) {
                double y = c->y[i][k], x = c->yh[i][k];
                if (!isfinite(y) || !isfinite(x) || held(k)) continue;
                sxy += x * y;
                sxx += x * x;
                m++;
            }
            if (!(sxx > 0) || m < 3) return 0;
            double g = sxy / sxx;
            for (size_t k = 0; k < dl->n; k++) {
                double y = c->y[i][k], x = c->yh[i][k];
                if (isfinite(y) && isfinite(x) && !held(k))
                    see += (y - g * x) * (y - g * x);
            }
            double sg = sqrt(fmax(see / (double)(m - 1), c->s2[i]) / sxx);
            cd->fx.p[0] = clamp(g, 0.5, 2);
            cd->lo = g - 1.96 * sg;
            cd->hi = g + 1.96 * sg;
        }
        return 1;
    case DRL_FX_OFFSET: {
        double mu = mean_resid(c, i, 0, dl->n - 1, &se, &cnt);
        cd->fx.p[0] = mu;
        cd->lo = mu - 1.96 * se;
        cd->hi = mu + 1.96 * se;
        return cnt > 2;
    }
    case DRL_FX_WEAR: {
        /* ln R falls by rate x footage */
        double d0 = first_depth(dl), sxy = 0, sxx = 0, see = 0;
        size_t m = 0;
        for (size_t k = 0; k < dl->n; k++) {
            double e = (double)c->y[i][k] - c->yh[i][k], x = fabs(dl->depth[k] - d0);
            if (!isfinite(e) || held(k)) continue;
            sxy += x * e;
            sxx += x * x;
            m++;
        }
        if (!(sxx > 0) || m < 3) return 0;
        double rate = -sxy / sxx;
        if (!(rate > 0)) return 0;
        for (size_t k = 0; k < dl->n; k++) {
            double e = (double)c->y[i][k] - c->yh[i][k], x = fabs(dl->depth[k] - d0);
            if (isfinite(e) && !held(k)) see += (e + rate * x) * (e + rate * x);
        }
        double sr = sqrt(fmax(see / (double)(m - 1), c->s2[i]) / sxx);
        cd->fx.p[0] = clamp(rate, 0, 2);
        cd->lo = fmax(0, rate - 1.96 * sr);
        cd->hi = rate + 1.96 * sr;
        return 1;
    }
    case DRL_FX_ROCK_BAND: {
        /* where: the change points of the residual on the fitting samples;
         * then each edge moved to where all the samples put it (a place,
         * not a fitted level); the factor from the fitting samples */
        size_t k0 = 0, k1 = 0;
        rop_resid(c, ework, 1);
        if (!(best_stretch(ework, dl->n, 5, &k0, &k1) > 0)) return 0;
        rop_resid(c, ework, 0);
        for (int pass = 0; pass < 2; pass++) {
            size_t at = pass ? k1 : k0, lo = at > 6 ? at - 6 : 0,
                   hi = at + 6 < dl->n ? at + 6 : dl->n - 1;
            double gbest = -1;
            size_t pick = at;
            for (size_t x = lo; x <= hi; x++) {
                size_t p = pass ? k0 : x, q = pass ? x : k1;
                if (q < p + 4) continue;
                double s = 0, m = 0;
                for (size_t k = p; k <= q; k++)
                    if (isfinite(ework[k])) {
                        s += ework[k];
                        m++;
                    }
                if (m > 0 && s * s / m > gbest) {
                    gbest = s * s / m;
                    pick = x;
                }
            }
            if (pass) k1 = pick;
            else k0 = pick;
        }
        double mu = mean_resid(c, i, k0, k1, &se, &cnt);
        if (cnt < 3) return 0;
        band_edges(dl, k0, k1, &cd->fx.p[0], &cd->fx.p[1]);
        cd->fx.p[2] = clamp(exp(mu), 1e-3, 1e3);
        cd->lo = exp(mu - 1.96 * se);
        cd->hi = exp(mu + 1.96 * se);
        return cd->fx.p[1] > cd->fx.p[0];
    }
    default: return 0;
    }
}

/* free c0 and c1 by least squares on Prot - Pdist = c0 + c1 N */
static drl_status fit_free(dctx *c, drl_explain_result *r, drl_err *err)
{
    drl_model *md = c->md;
    int f0 = 0, f1 = 0;
    for (int i = 0; i < md->nfree; i++) {
        int id = md->free_id[i];
        if (id == DRL_FREE_C0) f0 = 1;
        else if (id == DRL_FREE_C1) f1 = 1;
        else
            return drl_err_set(err, DRL_EINVAL, "explain: '%s' has no meaning "
                               "by depth: the log's W and N are what the "
                               "actuators gave (free c0 and c1 only)",
                               drl_free_name(id));
    }
    int ip = chan_of(c, C_PROT);
    if (ip < 0)
        return drl_err_set(err, DRL_EINVAL, "explain: free c0 and c1 are "
                           "fitted on Prot, and the log has neither prot nor "
                           "torque");
    for (int i = 0; i < md->nfree; i++) {
        r->free_id[i] = md->free_id[i];
        r->free_before[i] = drl_model_get(md, md->free_id[i]);
    }
    /* the model's Prot less its c0 + c1 N: Pdist (with prot's gain and
     * offset as declared, which a free c0 and c1 precede) */
    double c0 = md->drill.cfg.c0, c1 = md->drill.cfg.c1;
    double sn = 0, snn = 0, sy = 0, sny = 0, m = 0;
    for (size_t k = 0; k < c->dl->n; k++) {
        double p = c->y[ip][k], ph = c->yh[ip][k], n = c->dl->rpm[k];
        if (!isfinite(p) || !isfinite(ph) || held(k)) continue;
        double y = p - (ph - c0 - c1 * n);
        sn += n;
        snn += n * n;
        sy += y;
        sny += n * y;
        m++;
    }
    if (m < 3)
        return drl_err_set(err, DRL_EINVAL, "explain: %g samples of Prot to "
                           "fit c0 and c1 on", m);
    if (f0 && f1) {
        double det = m * snn - sn * sn;
        if (!(det > 1e-9 * m * snn))
            return drl_err_set(err, DRL_EINVAL, "explain: the log's rpm barely "
                               "varies: c0 and c1 cannot be told apart (free "
                               "one of them)");
        c1 = (m * sny - sn * sy) / det;
        c0 = (sy - c1 * sn) / m;
    } else if (f0) {
        c0 = (sy - c1 * sn) / m;
    } else if (f1) {
        if (!(snn > 0))
            return drl_err_set(err, DRL_EINVAL, "explain: no rpm to fit c1 on");
        c1 = (sny - c0 * sn) / snn;
    }
    md->drill.cfg.c0 = c0;
    md->drill.cfg.c1 = c1;
    for (int i = 0; i < md->nfree; i++)
        r->free_after[i] = drl_model_get(md, md->free_id[i]);
    r->nfree = md->nfree;
    return DRL_OK;
}

static void stats(const dctx *c, drl_explain_result *r, int after)
{
    for (int i = 0; i < c->nout; i++) {
        drl_explain_chan *ch = &r->ch[i];
        ch->channel = c->out[i];
        ch->ln = c->ln[i];
        ch->noise = sqrt(c->s2[i]);
        drl_explain_chan_stats(ch, c->y[i], c->yh[i], c->dl->n, after);
    }
}

static void free_dctx(dctx *c)
{
    for (int i = 0; i < 3; i++) {
        free(c->y[i]);
        free(c->yh[i]);
        c->y[i] = c->yh[i] = NULL;
    }
}

drl_status drl_depth_explain(drl_model *md, const drl_depthlog *dl,
                             const drl_explain_opts *o, drl_explain_result *r,
                             drl_err *err)
{
    memset(r, 0, sizeof *r);
    for (int i = 0; i < DRL_MODEL_MAXFX; i++)
        for (int j = 0; j < DRL_FX_MAXP; j++) r->lo[i][j] = r->hi[i][j] = NAN;
    size_t n = dl->n;
    if (dl->usable < 200)
        return drl_err_set(err, DRL_EINVAL, "explain: %zu usable samples (W, "
                           "N and R above zero); a fit needs at least 200",
                           dl->usable);
    dctx c;
    memset(&c, 0, sizeof c);
    c.md = md;
    c.dl = dl;
    const int cols[3] = {C_ROP, C_RN, C_PROT};
    const float *ys[3] = {dl->rop, dl->rn, dl->prot};
    for (int i = 0; i < 3; i++) {
        if (!ys[i]) continue;
        int j = c.nout++;
        c.out[j] = cols[i];
        c.ln[j] = i < 2;
        c.y[j] = malloc(n * sizeof(float));
        c.yh[j] = malloc(n * sizeof(float));
        if (!c.y[j] || !c.yh[j]) {
            free_dctx(&c);
            return drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
        }
        for (size_t k = 0; k < n; k++) {
            float y = drl_depth_usable(dl, k) ? ys[i][k] : NAN;
            c.y[j][k] = c.ln[j] ? (y > 0 && y < 1e30f ? (float)log(y) : NAN) : y;
        }
    }
    double *ework = malloc(n * sizeof *ework);
    float *fw = malloc(n * sizeof *fw);
    if (!ework || !fw || model_now(&c)) {
        free(ework);
        free(fw);
        free_dctx(&c);
        return c.err.msg[0] ? drl_err_set(err, c.err.code, "explain: %s", c.err.msg)
                            : drl_err_set(err, DRL_ENOMEM, "explain: out of memory");
    }
    for (int i = 0; i < c.nout; i++) {
        double s = depth_noise(c.y[i], fw, c.yh[i], n);
        c.s2[i] = s * s;
    }
    stats(&c, r, 0);
    drl_status st = DRL_OK;
    if (md->nfree > 0) {
        if ((st = fit_free(&c, r, err)) || model_now(&c)) {
            if (!st) st = drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
            goto done;
        }
    }
    double j0, nfit;
    cost(&c, 3, &j0, NULL, &nfit, NULL);
    int ir = chan_of(&c, C_ROP), ip = chan_of(&c, C_PROT);
    while (md->nfx < o->max_effects && md->nfx < DRL_MODEL_MAXFX) {
        if (o->interrupt && *o->interrupt) {
            st = drl_err_set(err, DRL_ESTOP, "interrupted");
            goto done;
        }
        if (j0 <= o->floor_ratio * o->floor_ratio * nfit) break;
        /* each group as it stands; one explained to its floor is left */
        double gj[3], gh[3], gn[3], gnh[3];
        for (int g = 1; g <= 2; g++)
            cost(&c, g, &gj[g], &gh[g], &gn[g], &gnh[g]);
        static const int kinds[5] = {DRL_FX_GAIN, DRL_FX_WEAR, DRL_FX_ROCK_BAND,
                                     DRL_FX_OFFSET, DRL_FX_GAIN};
        static const int chs[5] = {C_ROP, C_ROP, C_ROP, C_PROT, C_PROT};
        dcand best;
        memset(&best, 0, sizeof best);
        best.j = INFINITY;
        int bq = -1;
        /* every candidate's level from the model as it stands, then each
         * judged with it */
        dcand cds[5];
        int ok[5] = {0}, planned = 0;
        for (int q = 0; q < 5; q++) {
            if ((chs[q] == C_ROP ? ir : ip) < 0) continue;
            int g = group_of(chs[q]);
            if (gj[g] <= o->floor_ratio * o->floor_ratio * gn[g]) continue;
            /* one of a kind on a channel, but bands */
            int dup = 0;
            for (int f = 0; f < md->nfx; f++)
                dup |= kinds[q] != DRL_FX_ROCK_BAND &&
                       (int)md->fx[f].kind == kinds[q] && md->fx[f].channel == chs[q];
            if (dup) continue;
            ok[q] = 1 + fit_level(&c, (drl_fx_kind)kinds[q], chs[q], ework, &cds[q]);
            planned++;
        }
        for (int q = 0; q < 5; q++) {
            if (!ok[q]) continue;
            r->candidates++;
            if (o->progress) o->progress(o->progress_ctx, r->candidates,
                                         r->candidates + --planned);
            if (ok[q] < 2) continue;
            dcand *cd = &cds[q];
            md->fx[md->nfx++] = cd->fx;
            if (model_now(&c)) {
                md->nfx--;
                st = drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
                goto done;
            }
            /* the lowest cost on all channels is the best */
            double jall;
            cost(&c, 3, &jall, NULL, NULL, NULL);
            cost(&c, group_of(chs[q]), &cd->j, &cd->jho, NULL, NULL);
            md->nfx--;
            if (jall < best.j) {
                best = *cd;
                best.j = jall;
                bq = q;
            }
        }
        if (model_now(&c)) {
            st = drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
            goto done;
        }
        if (!isfinite(best.j) || bq < 0) break;
        int g = group_of(chs[bq]);
        /* best.j is the whole cost: its group's from it less the others' */
        double j1 = best.j - (j0 - gj[g]);
        /* a band is one formation of perhaps many: it need explain only a
         * quarter of the share asked of an effect on the whole log */
        double dbic;
        if (!drl_explain_pays(o, drl_fx_nparams(best.fx.kind), gj[g], j1, gn[g],
                              gh[g], best.jho, gnh[g],
                              best.fx.kind == DRL_FX_ROCK_BAND ? 0.25 : 1, 1,
                              &dbic))
            break;
        md->fx[md->nfx++] = best.fx;
        r->fx[r->nfx] = best.fx;
        r->dbic[r->nfx] = dbic;
        int lp = drl_fx_nparams(best.fx.kind) - 1;
        r->lo[r->nfx][lp] = best.lo;
        r->hi[r->nfx][lp] = best.hi;
        /* a finding as the time domain's: the effect, its delta BIC and
         * its one interval (the level fitted in closed form) */
        if (r->nfind < DRL_MODEL_MAXFX) {
            int f = r->nfind++;
            memset(&r->find[f], 0, sizeof r->find[f]);
            r->find[f].fx = best.fx;
            r->find_fx[f] = r->nfx;
            r->find_dbic[f] = dbic;
            if (r->npar < DRL_EXPLAIN_MAXPAR) {
                int a = r->npar++;
                r->par[a] = (drl_explain_par){f, lp, best.fx.p[lp], best.lo, best.hi};
                for (int b = 0; b < DRL_EXPLAIN_MAXPAR; b++)
                    r->corr[a][b] = r->corr[b][a] = a == b ? 1 : NAN;
            }
        }
        r->nfx++;
        if (model_now(&c)) {
            st = drl_err_set(err, c.err.code, "explain: %s", c.err.msg);
            goto done;
        }
        j0 = best.j;
    }
    stats(&c, r, 1);
    /* what remains above the floor: for rop, where its residual departs
     * most */
    for (int i = 0; i < c.nout; i++) {
        drl_explain_chan *ch = &r->ch[i];
        if (!(ch->rmse_after > o->floor_ratio * ch->noise)) continue;
        drl_unexplained *u = &r->un[r->nun++];
        u->channel = c.out[i];
        u->excess = sqrt(fmax(0, ch->rmse_after * ch->rmse_after -
                                     ch->noise * ch->noise));
        double bias = 0, m = 0;
        for (size_t k = 0; k < n; k++) {
            double e = (double)c.y[i][k] - c.yh[i][k];
            if (isfinite(e)) {
                bias += e;
                m++;
            }
        }
        size_t k0 = 0, k1 = 0;
        if (c.out[i] == C_ROP) rop_resid(&c, ework, 0);
        double se = INFINITY, mu = 0;
        if (c.out[i] == C_ROP && best_stretch(ework, n, 5, &k0, &k1) > 0)
            mu = mean_resid(&c, i, k0, k1, &se, NULL);
        /* where it departs most, when that is beyond its noise and by
         * more than 2 % */
        if (fabs(mu) > 4 * se && fabs(mu) > 0.02) {
            snprintf(u->signature, sizeof u->signature,
                     "rms %.4g above a noise floor of %.4g (ln); most from "
                     "%.6g to %.6g ft, a factor %.3g", ch->rmse_after,
                     ch->noise, (double)dl->depth[k0], (double)dl->depth[k1],
                     exp(mu));
        } else {
            snprintf(u->signature, sizeof u->signature,
                     "rms %.4g above a noise floor of %.4g%s; bias %.4g",
                     ch->rmse_after, ch->noise, c.ln[i] ? " (ln)" : "",
                     m > 0 ? bias / m : 0);
        }
    }
    r->nch = c.nout;
done:
    r->replays = c.evals;
    free(ework);
    free(fw);
    free_dctx(&c);
    return st;
}
