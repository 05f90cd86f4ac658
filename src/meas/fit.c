/* fit.c - rock laws fitted to a log by depth: one law for the whole log,
 * a law per declared layer, or layers found as change points in depth.
 *
 * A layer's ROP law is a linear regression of ln R on ln W and ln N, so
 * the fit of any stretch of samples follows in O(1) from cumulative sums
 * of the ten moments (n, sums, cross products); the optimal partition
 * into K layers, for every K at once, is a dynamic programme over tops on
 * a grid (O(K m^2) for m candidates), each top then moved to the sample
 * that fits best.  Two passes: the second leaves out the first's
 * outliers (spikes in real logs), so one spike neither makes a layer nor
 * bends a law. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_fit.h"

enum { C_PROT = 7 };
enum { M_N, M_S2, M_S3, M_S22, M_S23, M_S33, M_SY, M_S2Y, M_S3Y, M_SYY, NM };

void drl_fit_default(drl_fit_opts *o)
{
    memset(o, 0, sizeof *o);
    o->mode = DRL_FIT_DISCOVER;
    o->criterion = DRL_FIT_HOLDOUT;
    o->min_thickness = 10;
    o->max_layers = 60;
    o->holdout = 0.2;
    o->tau = 0.25;
    o->trim = 3.5;
    o->c0 = 325;
    o->c1 = 1.8443;
}

double drl_fit_t975(double df)
{
    static const double t[] = {NAN, 12.7062, 4.3027, 3.1824, 2.7764, 2.5706,
                               2.4469, 2.3646, 2.3060, 2.2622, 2.2281};
    if (!(df >= 1)) return NAN;
    if (df <= 10 && df == floor(df)) return t[(int)df];
    /* Cornish-Fisher about the normal quantile: 1e-4 from df 10 on */
    double z = 1.959964, z2 = z * z, v = df;
    return z + (z2 * z + z) / (4 * v) +
           (5 * z2 * z2 * z + 16 * z2 * z + 3 * z) / (96 * v * v) +
           (3 * z2 * z2 * z2 * z + 19 * z2 * z2 * z + 17 * z2 * z - 15 * z) /
               (384 * v * v * v);
}

/* the log's usable samples by depth, centred, and their moments' sums */
typedef struct {
    size_t n;
    double *d, *x2, *x3, *y, *pz;   /* pz: ln(Prot - c0 - c1 N), NaN */
    double *lw;                     /* ln W, for the Pdist fit */
    double m2, m3, my;              /* the means taken out */
    unsigned char *held, *out;
    double *P, *Q;                  /* prefix sums: fitted, held-out */
    double step;
    const drl_fit_opts *o;
    double lam, g2, g3;             /* the ridge and its target */
    int which;                      /* 0: fitted samples only; 1: all kept */
    int stopped;
    double s_prev;                  /* the first pass's layered residual sd */
} fd;

static void moments_add(double *m, double x2, double x3, double y)
{
    m[M_N] += 1;
    m[M_S2] += x2;
    m[M_S3] += x3;
    m[M_S22] += x2 * x2;
    m[M_S23] += x2 * x3;
    m[M_S33] += x3 * x3;
    m[M_SY] += y;
    m[M_S2Y] += x2 * y;
    m[M_S3Y] += x3 * y;
    m[M_SYY] += y * y;
}

static void prefix(fd *f)
{
    memset(f->P, 0, NM * sizeof *f->P);
    memset(f->Q, 0, NM * sizeof *f->Q);
    for (size_t i = 0; i < f->n; i++) {
        double *p = f->P + (i + 1) * NM, *q = f->Q + (i + 1) * NM;
        memcpy(p, p - NM, NM * sizeof *p);
        memcpy(q, q - NM, NM * sizeof *q);
        if (f->out[i]) continue;
        moments_add(f->held[i] ? q : p, f->x2[i], f->x3[i], f->y[i]);
    }
}

/* the moments of samples [a, b): which 0 the fitted ones, 1 all kept, 2
 * the held-out ones */
static void seg(const fd *f, int which, size_t a, size_t b, double *m)
{
    const double *pa = f->P + a * NM, *pb = f->P + b * NM;
    const double *qa = f->Q + a * NM, *qb = f->Q + b * NM;
    for (int k = 0; k < NM; k++)
        m[k] = which == 0 ? pb[k] - pa[k]
               : which == 1 ? pb[k] - pa[k] + qb[k] - qa[k] : qb[k] - qa[k];
}

/* the ridge regression of y on (1, x2, x3), a2 and a3 drawn toward g2, g3
 * by lam: b, its covariance per unit noise variance (cov, may be NULL),
 * the residual sum of squares and the penalised objective; -1 when the
 * system is singular */
static int solve(const double *m, double lam, double g2, double g3, double *b,
                 double *cov, double *rss, double *obj)
{
    double A[3][3] = {{m[M_N], m[M_S2], m[M_S3]},
                      {m[M_S2], m[M_S22] + lam, m[M_S23]},
                      {m[M_S3], m[M_S23], m[M_S33] + lam}};
    double r[3] = {m[M_SY], m[M_S2Y] + lam * g2, m[M_S3Y] + lam * g3};
    double c00 = A[1][1] * A[2][2] - A[1][2] * A[2][1];
    double c01 = A[1][2] * A[2][0] - A[1][0] * A[2][2];
    double c02 = A[1][0] * A[2][1] - A[1][1] * A[2][0];
    double det = A[0][0] * c00 + A[0][1] * c01 + A[0][2] * c02;
    double scale = (A[0][0] + A[1][1] + A[2][2]);
    if (!(m[M_N] >= 1) || !(fabs(det) > 1e-12 * scale * scale * scale))
        return -1;
    double inv[3][3];
    inv[0][0] = c00 / det;
    inv[0][1] = c01 / det;
    inv[0][2] = c02 / det;
    inv[1][1] = (A[0][0] * A[2][2] - A[0][2] * A[2][0]) / det;
    inv[1][2] = (A[0][2] * A[1][0] - A[0][0] * A[1][2]) / det;
    inv[2][2] = (A[0][0] * A[1][1] - A[0][1] * A[1][0]) / det;
    inv[1][0] = inv[0][1];
    inv[2][0] = inv[0][2];
    inv[2][1] = inv[1][2];
    for (int i = 0; i < 3; i++)
        b[i] = inv[i][0] * r[0] + inv[i][1] * r[1] + inv[i][2] * r[2];
    if (cov) memcpy(cov, inv, sizeof inv);
    /* sum (y - Xb)^2 = Syy - 2 b.Sxy + b' Sxx b */
    double sxy[3] = {m[M_SY], m[M_S2Y], m[M_S3Y]};
    double sxx[3][3] = {{m[M_N], m[M_S2], m[M_S3]},
                        {m[M_S2], m[M_S22], m[M_S23]},
                        {m[M_S3], m[M_S23], m[M_S33]}};
    double q = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) q += b[i] * sxx[i][j] * b[j];
    double e = m[M_SYY] - 2 * (b[0] * sxy[0] + b[1] * sxy[1] + b[2] * sxy[2]) + q;
    if (e < 0) e = 0;
    *rss = e;
    *obj = e + lam * ((b[1] - g2) * (b[1] - g2) + (b[2] - g3) * (b[2] - g3));
    return 0;
}

/* the depth at the edge before sample i (i = n: past the last) */
static double edge(const fd *f, size_t i)
{
    if (i == 0) return f->d[0] - f->step / 2;
    if (i >= f->n) return f->d[f->n - 1] + f->step / 2;
    return (f->d[i - 1] + f->d[i]) / 2;
}

/* a layer of samples [a, b): its penalised cost, INFINITY when too thin
 * or too few samples to fit */
static double cost(const fd *f, size_t a, size_t b)
{
    if (edge(f, b) - edge(f, a) < f->o->min_thickness - 1e-9) return INFINITY;
    double m[NM], bb[3], rss, obj;
    seg(f, f->which, a, b, m);
    if (m[M_N] < 4) return INFINITY;
    if (solve(m, f->lam, f->g2, f->g3, bb, NULL, &rss, &obj)) return INFINITY;
    return obj;
}

/* a partition: tops as sample indices, cut[0] = 0 < ... < cut[k] = n */
typedef struct {
    int k;
    size_t cut[DRL_STRATA_MAX + 1];
    double obj;
} part;

static double part_cost(const fd *f, const part *p)
{
    double s = 0;
    for (int j = 0; j < p->k; j++) s += cost(f, p->cut[j], p->cut[j + 1]);
    return s;
}

static int seen(const fd *f, size_t i)
{
    return !f->out[i] && (f->which || !f->held[i]);
}

/* each inner top moved, within g samples, to where its two layers cost
 * least; twice over */
static void refine(const fd *f, part *p, size_t g)
{
    for (int pass = 0; pass < 2; pass++)
        for (int j = 1; j < p->k; j++) {
            size_t lo = p->cut[j - 1] + 1, hi = p->cut[j + 1] - 1;
            size_t a = p->cut[j] > g ? p->cut[j] - g : 0, b = p->cut[j] + g;
            if (a < lo) a = lo;
            if (b > hi) b = hi;
            size_t best = p->cut[j];
            double bc = cost(f, p->cut[j - 1], best) + cost(f, best, p->cut[j + 1]);
            for (size_t t = a; t <= b; t++) {
                double c = cost(f, p->cut[j - 1], t) + cost(f, t, p->cut[j + 1]);
                if (c < bc) {
                    bc = c;
                    best = t;
                }
            }
            p->cut[j] = best;
        }
    /* a top among samples the fit does not see (held out, trimmed) costs
     * the same anywhere between the seen ones: the middle is the least
     * wrong on the held-out samples */
    for (int j = 1; j < p->k; j++) {
        size_t a = p->cut[j], b = p->cut[j];
        while (a > p->cut[j - 1] + 1 && !seen(f, a - 1)) a--;
        while (b < p->cut[j + 1] - 1 && !seen(f, b)) b++;
        if (b > a) p->cut[j] = a + (b - a + 1) / 2;
    }
    p->obj = part_cost(f, p);
}

/* the best partition into k layers for k = 1..kmax (best[k-1]; obj
 * INFINITY where none fits); the grid is every g samples */
static drl_status search(fd *f, int kmax, size_t g, part *best, int *grid,
                         double done0, double total, drl_err *err)
{
    size_t n = f->n, m = (n + g - 1) / g;
    size_t *c = malloc((m + 1) * sizeof *c);
    double *C = malloc((m + 1) * m / 2 * sizeof *C + sizeof *C);
    double *F = malloc((size_t)(kmax + 1) * (m + 1) * sizeof *F);
    int *arg = malloc((size_t)(kmax + 1) * (m + 1) * sizeof *arg);
    if (!c || !C || !F || !arg) {
        free(c), free(C), free(F), free(arg);
        return drl_err_set(err, DRL_ENOMEM, "out of memory for a grid of %zu tops", m);
    }
    for (size_t j = 0; j < m; j++) c[j] = j * g;
    c[m] = n;
    *grid = (int)m;
    /* C(i, j), i < j: row i holds j = i+1..m */
#define CI(i, j) ((i) * (2 * m - (i) + 1) / 2 + ((j) - (i) - 1))
    for (size_t i = 0; i < m; i++) {
        if (f->o->interrupt && *f->o->interrupt) {
            free(c), free(C), free(F), free(arg);
            f->stopped = 1;
            return drl_err_set(err, DRL_ESTOP, "interrupted");
        }
        for (size_t j = i + 1; j <= m; j++) C[CI(i, j)] = cost(f, c[i], c[j]);
        if (f->o->progress && (i & 63) == 0)
            f->o->progress(f->o->progress_ctx, done0 + (double)i / (double)m, total);
    }
    for (size_t j = 0; j <= m; j++) F[j] = j == 0 ? 0 : INFINITY;
    for (int k = 1; k <= kmax; k++) {
        double *Fk = F + (size_t)k * (m + 1), *Fp = Fk - (m + 1);
        int *ak = arg + (size_t)k * (m + 1);
        Fk[0] = INFINITY;
        for (size_t j = 1; j <= m; j++) {
            double bv = INFINITY;
            int ba = -1;
            for (size_t i = (size_t)k - 1; i < j; i++) {
                if (Fp[i] == INFINITY) continue;
                double v = Fp[i] + C[CI(i, j)];
                if (v < bv) {
                    bv = v;
                    ba = (int)i;
                }
            }
            Fk[j] = bv;
            ak[j] = ba;
        }
        part *p = &best[k - 1];
        p->k = k;
        p->obj = Fk[m];
        if (Fk[m] == INFINITY) continue;
        size_t j = m;
        for (int q = k; q >= 1; q--) {
            p->cut[q] = c[j];
            j = (size_t)arg[(size_t)q * (m + 1) + j];
        }
        p->cut[0] = 0;
        refine(f, p, g);
    }
#undef CI
    free(c), free(C), free(F), free(arg);
    return DRL_OK;
}

/* a layer's law from samples [a, b) of f->which, with its intervals */
static int layer_law(const fd *f, size_t a, size_t b, double lam, double g2,
                     double g3, drl_fit_layer *L)
{
    double m[NM], bb[3], cov[9], rss, obj;
    seg(f, f->which, a, b, m);
    for (int i = 1; i <= 10; i++) L->a[i] = L->lo[i] = L->hi[i] = NAN;
    L->n = (size_t)m[M_N];
    if (solve(m, lam, g2, g3, bb, cov, &rss, &obj)) return -1;
    /* the noise variance: the residual's, or the ridge's own where the
     * layer has fewer samples than laws */
    double df = m[M_N] - 3;
    double s2 = df >= 1 ? rss / df : NAN;
    double t = drl_fit_t975(df >= 1 ? df : 1);
    /* ln a1 in the uncentred variables: my + b0 - b1 m2 - b2 m3 */
    double cc[3] = {1, -f->m2, -f->m3};
    double v0 = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) v0 += cc[i] * cov[i * 3 + j] * cc[j];
    double la1 = f->my + bb[0] - bb[1] * f->m2 - bb[2] * f->m3;
    double h1 = t * sqrt(s2 * v0), h2 = t * sqrt(s2 * cov[4]), h3 = t * sqrt(s2 * cov[8]);
    L->a[1] = exp(la1);
    L->lo[1] = exp(la1 - h1);
    L->hi[1] = exp(la1 + h1);
    L->a[2] = bb[1];
    L->lo[2] = bb[1] - h2;
    L->hi[2] = bb[1] + h2;
    L->a[3] = bb[2];
    L->lo[3] = bb[2] - h3;
    L->hi[3] = bb[2] + h3;
    /* R/N = R / 5N: a8 = a1/5, a9 = a2, a10 = a3 - 1 */
    L->a[8] = L->a[1] / 5;
    L->lo[8] = L->lo[1] / 5;
    L->hi[8] = L->hi[1] / 5;
    L->a[9] = L->a[2];
    L->lo[9] = L->lo[2];
    L->hi[9] = L->hi[2];
    L->a[10] = L->a[3] - 1;
    L->lo[10] = L->lo[3] - 1;
    L->hi[10] = L->hi[3] - 1;
    double n = m[M_N];
    double v2 = m[M_S22] / n - (m[M_S2] / n) * (m[M_S2] / n);
    double v3 = m[M_S33] / n - (m[M_S3] / n) * (m[M_S3] / n);
    L->shrunk = (lam > 0 && lam > n * v2 ? 1 : 0) | (lam > 0 && lam > n * v3 ? 2 : 0);
    return 0;
}

/* Pdist = a6 W^a7 on the kept samples of [a, b) where Prot is logged and
 * above c0 + c1 N; a7 from the global fit (ga7) where W hardly varies */
static void pdist_law(const fd *f, size_t a, size_t b, double ga7, drl_fit_layer *L)
{
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (size_t i = a; i < b; i++) {
        if (f->out[i] || (f->which == 0 && f->held[i]) || !(f->pz[i] == f->pz[i]))
            continue;
        double x = f->lw[i], y = f->pz[i];
        n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y;
    }
    L->n_pdist = (size_t)n;
    if (n < 1) return;
    double vx = sxx - sx * sx / n;
    double b1, b0;
    /* a layer's own a7 where Prot stands above c0 + c1 N on most of it and
     * W varies; else the global a7 and a6 to the layer's level */
    size_t all = 0;
    for (size_t i = a; i < b; i++) all += !f->out[i] && (f->which || !f->held[i]);
    int own = n >= 20 && n >= 0.5 * (double)all && vx > 1e-3 * n;
    if (own) {
        double t1 = (sxy - sx * sy / n) / vx;
        own = t1 > 0 && t1 < 2;
    }
    if (own) {
        b1 = (sxy - sx * sy / n) / vx;
        b0 = (sy - b1 * sx) / n;
        double rss = syy - sy * sy / n - b1 * (sxy - sx * sy / n);
        if (rss < 0) rss = 0;
        double s2 = rss / (n - 2), t = drl_fit_t975(n - 2);
        double mx = sx / n;
        double h7 = t * sqrt(s2 / vx), h6 = t * sqrt(s2 * (1 / n + mx * mx / vx));
        L->a[6] = exp(b0), L->lo[6] = exp(b0 - h6), L->hi[6] = exp(b0 + h6);
        L->a[7] = b1, L->lo[7] = b1 - h7, L->hi[7] = b1 + h7;
    } else if (ga7 == ga7) {
        b1 = ga7;
        b0 = (sy - b1 * sx) / n;
        L->a[6] = exp(b0);
        L->a[7] = b1;
        L->shrunk |= 4;
    } else {
        L->n_pdist = 0;
    }
}

/* the ln R residual sum of squares of a partition's laws on samples
 * [0, n) of kind (1: kept; 2: held-out kept; 3: all usable; 4: all
 * held-out usable), the laws from f->which; global: one law */
static double part_sse_x(const fd *f, const part *p, double lam, double g2,
                         double g3, int kind, const part *xp, size_t *cnt)
{
    /* held out: a top the fit without them put among held-out samples
     * (its place between the fitted samples either side is a guess no
     * fit can better) leaves those samples out of the score */
    size_t xa[DRL_STRATA_MAX], xb[DRL_STRATA_MAX];
    int nx = 0, q = 0;
    if ((kind == 2 || kind == 4) && f->which == 0 && xp)
        for (int j = 1; j < xp->k; j++) {
            size_t a = xp->cut[j], b = xp->cut[j];
            while (a > xp->cut[j - 1] && !seen(f, a - 1)) a--;
            while (b < xp->cut[j + 1] && !seen(f, b)) b++;
            if (b > a) xa[nx] = a, xb[nx++] = b;
        }
    double s = 0;
    size_t c = 0;
    for (int j = 0; j < p->k; j++) {
        double m[NM], b[3], rss, obj;
        seg(f, f->which, p->cut[j], p->cut[j + 1], m);
        if (solve(m, lam, g2, g3, b, NULL, &rss, &obj)) continue;
        for (size_t i = p->cut[j]; i < p->cut[j + 1]; i++) {
            int held = f->held[i], out = f->out[i];
            if ((kind == 1 && out) || (kind == 2 && (out || !held)) ||
                (kind == 4 && !held))
                continue;
            while (q < nx && i >= xb[q]) q++;
            if (q < nx && i >= xa[q]) continue;
            double e = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
            s += e * e;
            c++;
        }
    }
    *cnt = c;
    return s;
}

static double part_sse(const fd *f, const part *p, double lam, double g2,
                       double g3, int kind, size_t *cnt)
{
    return part_sse_x(f, p, lam, g2, g3, kind, NULL, cnt);
}

/* the lag-1 correlation of a partition's residual on the kept samples,
 * in depth order; 0 to 0.99 */
static double part_rho(const fd *f, const part *p, double lam, double g2, double g3)
{
    double s01 = 0, s00 = 0, prev = NAN;
    for (int j = 0; j < p->k; j++) {
        double m[NM], b[3], rss, obj;
        seg(f, 1, p->cut[j], p->cut[j + 1], m);
        if (solve(m, lam, g2, g3, b, NULL, &rss, &obj)) {
            prev = NAN;
            continue;
        }
        for (size_t i = p->cut[j]; i < p->cut[j + 1]; i++) {
            if (f->out[i]) continue;
            double e = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
            if (prev == prev) s01 += e * prev;
            s00 += e * e;
            prev = e;
        }
    }
    double r = s00 > 0 ? s01 / s00 : 0;
    return r < 0 ? 0 : r > 0.99 ? 0.99 : r;
}

/* the global law of f->which: g2, g3 and its cost */
static int global_law(const fd *f, double *b)
{
    double m[NM], rss, obj;
    seg(f, f->which, 0, f->n, m);
    return solve(m, 0, 0, 0, b, NULL, &rss, &obj);
}

/* the robust spread of the global law's residual: 1.4826 MAD */
static double noise_sd(const fd *f, const double *gb, double *tmp)
{
    size_t k = 0;
    for (size_t i = 0; i < f->n; i++) {
        if (f->out[i]) continue;
        tmp[k++] = fabs(f->y[i] - gb[0] - gb[1] * f->x2[i] - gb[2] * f->x3[i]);
    }
    if (k < 2) return NAN;
    qsort(tmp, k, sizeof *tmp, drl_cmp_double);
    double med = k % 2 ? tmp[k / 2] : (tmp[k / 2 - 1] + tmp[k / 2]) / 2;
    return med / 0.6745;
}

/* the partition of a declared strata: layer l from its top (an empty
 * layer, where the log has no sample, keeps its place) */
static void declared_part(const fd *f, const drl_strata *s, part *p)
{
    p->k = s->n;
    p->cut[0] = 0;
    size_t i = 0;
    for (int l = 1; l < s->n; l++) {
        while (i < f->n && f->d[i] < s->top[l]) i++;
        p->cut[l] = i;
    }
    p->cut[s->n] = f->n;
}

static int by_depth(const void *a, const void *b)
{
    const double *x = a, *y = b;
    return x[0] < y[0] ? -1 : x[0] > y[0] ? 1 : (x[1] > y[1]) - (x[1] < y[1]);
}

/* one pass: the layers and every figure, on f's kept samples */
static drl_status pass(fd *f, drl_fit_result *r, part *fin, part *tr, int *kchosen,
                       double *tmp, double done0, drl_err *err)
{
    const drl_fit_opts *o = f->o;
    int kmax = o->max_layers;
    double gbf[3], gbt[3];
    f->which = 1;
    if (global_law(f, gbf))
        return drl_err_set(err, DRL_EINVAL, "W and N do not vary over the log: "
                           "the exponents a2, a3 cannot be fitted");
    f->which = 0;
    if (global_law(f, gbt)) memcpy(gbt, gbf, sizeof gbt);
    /* the noise of ln R the ridge weighs against: the first pass's
     * layered residual (f->s_prev), else the global residual's robust
     * spread, an upper bound (successive differences would not do: an
     * MWD log resampled finer than its rows is smooth from row to row) */
    double s = f->s_prev > 0 ? f->s_prev : noise_sd(f, gbf, tmp);
    r->noise = s;
    double lam = o->tau > 0 && s == s ? s * s / (o->tau * o->tau) : 0;
    if (o->mode == DRL_FIT_DECLARED) {
        declared_part(f, o->strata, fin);
        *tr = *fin;
        *kchosen = fin->k;
        r->k_bic = r->k_holdout = fin->k;
        f->lam = lam;
        return DRL_OK;
    }
    size_t n = f->n;
    size_t g = (n + DRL_FIT_GRID - 1) / DRL_FIT_GRID;
    if (g < 1) g = 1;
    part *bt = malloc(2 * (size_t)kmax * sizeof *bt);
    if (!bt) return drl_err_set(err, DRL_ENOMEM, "out of memory");
    part *bf = bt + kmax;
    /* the fitted samples alone: the held-out error of each K */
    f->which = 0, f->lam = lam, f->g2 = gbt[1], f->g3 = gbt[2];
    drl_status st = search(f, kmax, g, bt, &r->grid, done0, 4, err);
    if (!st) {
        f->which = 1, f->g2 = gbf[1], f->g3 = gbf[2];
        st = search(f, kmax, g, bf, &r->grid, done0 + 1, 4, err);
    }
    if (st) {
        free(bt);
        return st;
    }
    double nk = 0, bbest = INFINITY, hbest = INFINITY;
    size_t c;
    for (size_t i = 0; i < n; i++) nk += !f->out[i];
    int kb = 1, kh = 1, kb0 = 1;
    double *h = tmp; /* the held-out error of each K */
    size_t nh = 0;
    for (int k = 1; k <= kmax; k++) {
        if (bf[k - 1].obj < INFINITY) {
            double b = nk * log(bf[k - 1].obj / nk + 1e-300) + (4.0 * k - 1) * log(nk);
            if (b < bbest) bbest = b, kb0 = k;
        }
        h[k - 1] = INFINITY;
        if (bt[k - 1].obj < INFINITY && o->holdout > 0) {
            f->which = 0;
            h[k - 1] = part_sse(f, &bt[k - 1], lam, gbt[1], gbt[2], 2, &c);
            nh = c;
            if (h[k - 1] < hbest) hbest = h[k - 1];
        }
    }
    /* the fewest layers within half a standard error of the best held-out
     * error (a squared Gaussian error's spread is sqrt 2 its mean): a
     * layer must pay beyond the held-out sample's own chance */
    double tol = nh ? 1 + 0.5 * sqrt(2.0 / (double)nh) : 1;
    for (int k = kmax; k >= 1; k--)
        if (h[k - 1] <= hbest * tol) kh = k;
    if (!(o->holdout > 0)) kh = kb0;
    /* BIC counts independent samples: a log sampled finer than its noise
     * decorrelates (an MWD log's residual runs on for feet) has fewer, n
     * (1 - rho) / (1 + rho) for a lag-1 correlation rho of the residual
     * (of the layers the held-out error picks) */
    f->which = 1;
    int kf = kmax;
    while (kf > 1 && !(bf[kf - 1].obj < INFINITY)) kf--;
    double rho = part_rho(f, &bf[kf - 1], lam, gbf[1], gbf[2]);
    double ne = nk * (1 - rho) / (1 + rho);
    if (ne < 8) ne = 8;
    r->rho = rho;
    bbest = INFINITY;
    for (int k = 1; k <= kmax; k++)
        if (bf[k - 1].obj < INFINITY) {
            double b = ne * log(bf[k - 1].obj / nk + 1e-300) + (4.0 * k - 1) * log(ne);
            if (b < bbest) bbest = b, kb = k;
        }
    r->k_bic = kb;
    r->k_holdout = o->holdout > 0 ? kh : kb;
    *kchosen = o->criterion == DRL_FIT_HOLDOUT ? r->k_holdout : kb;
    *fin = bf[*kchosen - 1];
    *tr = bt[*kchosen - 1].obj < INFINITY ? bt[*kchosen - 1] : *fin;
    free(bt);
    return DRL_OK;
}

drl_status drl_fit(const drl_depthlog *dl, const drl_fit_opts *o,
                   drl_fit_result *r, drl_err *err)
{
    memset(r, 0, sizeof *r);
    if (!(o->min_thickness > 0) || !isfinite(o->min_thickness))
        return drl_err_set(err, DRL_EINVAL, "the minimum thickness must be above 0 ft");
    if (o->max_layers < 1 || o->max_layers > DRL_STRATA_MAX)
        return drl_err_set(err, DRL_EINVAL, "max_layers is 1 to %d", DRL_STRATA_MAX);
    if (!(o->holdout >= 0 && o->holdout <= 0.5))
        return drl_err_set(err, DRL_EINVAL, "the held-out share is 0 to 0.5");
    if (o->criterion == DRL_FIT_HOLDOUT && !(o->holdout > 0))
        return drl_err_set(err, DRL_EINVAL, "the held-out criterion needs a "
                           "held-out share above 0");
    if (o->mode == DRL_FIT_DECLARED && (!o->strata || o->strata->n < 1))
        return drl_err_set(err, DRL_EINVAL, "declared layers need a strata");
    if (!(o->tau >= 0) || !(o->trim >= 0) || !(o->stretch >= 0))
        return drl_err_set(err, DRL_EINVAL, "tau, trim and the stretch are not negative");
    size_t n = dl->usable;
    if (n < 8)
        return drl_err_set(err, DRL_EINVAL, "%zu usable samples (depth, W, N and "
                           "R finite, above 0): too few to fit laws", n);
    fd f = {0};
    f.o = o;
    f.n = n;
    double *blk = malloc(n * 9 * sizeof(double));
    f.held = calloc(n, 2);
    f.P = malloc((n + 1) * NM * sizeof(double));
    f.Q = malloc((n + 1) * NM * sizeof(double));
    if (!blk || !f.held || !f.P || !f.Q) {
        free(blk), free(f.held), free(f.P), free(f.Q);
        return drl_err_set(err, DRL_ENOMEM, "out of memory for %zu samples", n);
    }
    f.out = f.held + n;
    f.d = blk, f.x2 = blk + n, f.x3 = blk + 2 * n, f.y = blk + 3 * n;
    f.pz = blk + 4 * n, f.lw = blk + 5 * n;
    double *tmp = blk + 6 * n; /* 3n: the sort's pairs, then scratch */
    /* the usable samples, by depth (a time log's depth may not be sorted) */
    size_t k = 0;
    for (size_t i = 0; i < dl->n; i++)
        if (drl_depth_usable(dl, i)) {
            tmp[2 * k] = dl->depth[i];
            tmp[2 * k + 1] = (double)i;
            k++;
        }
    qsort(tmp, n, 2 * sizeof *tmp, by_depth);
    double s2 = 0, s3 = 0, sy = 0;
    for (k = 0; k < n; k++) {
        size_t i = (size_t)tmp[2 * k + 1];
        f.d[k] = dl->depth[i];
        f.lw[k] = log(dl->w[i]);
        f.x2[k] = f.lw[k];
        f.x3[k] = log(dl->rpm[i]);
        f.y[k] = log(dl->rop[i]);
        double z = dl->prot ? dl->prot[i] - o->c0 - o->c1 * dl->rpm[i] : NAN;
        f.pz[k] = z > 0 && isfinite(z) ? log(z) : NAN;
        s2 += f.x2[k], s3 += f.x3[k], sy += f.y[k];
    }
    f.m2 = s2 / (double)n, f.m3 = s3 / (double)n, f.my = sy / (double)n;
    for (k = 0; k < n; k++) f.x2[k] -= f.m2, f.x3[k] -= f.m3, f.y[k] -= f.my;
    /* the step: the median gap between samples */
    for (k = 1; k < n; k++) tmp[k - 1] = f.d[k] - f.d[k - 1];
    qsort(tmp, n - 1, sizeof *tmp, drl_cmp_double);
    f.step = tmp[(n - 1) / 2];
    /* held out: every 1/holdout-th stretch of the depth, in its middle */
    double L = o->stretch > 0 ? o->stretch : o->min_thickness / 2;
    if (o->holdout > 0) {
        long every = lround(1 / o->holdout);
        if (every < 2) every = 2;
        for (k = 0; k < n; k++) {
            long b = (long)floor((f.d[k] - f.d[0]) / L);
            f.held[k] = b % every == every / 2;
            r->n_holdout += f.held[k];
        }
    }
    part fin, tr;
    int kc = 1;
    drl_status st = DRL_OK;
    for (int ps = 0; ps < 2 && !st; ps++) {
        prefix(&f);
        st = pass(&f, r, &fin, &tr, &kc, tmp, 2.0 * ps, err);
        if (st || ps == 1) break;
        {
            size_t c1;
            f.which = 1;
            double e1 = part_sse(&f, &fin, f.lam, f.g2, f.g3, 1, &c1);
            double df = (double)c1 - 3.0 * fin.k;
            f.s_prev = df > 0 ? sqrt(e1 / df) : 0;
        }
        /* the first pass's outliers: beyond trim robust sd of its layers */
        if (o->trim > 0) do {
        double gb[3];
        f.which = 1;
        if (global_law(&f, gb)) break;
        size_t c = 0;
        for (int j = 0; j < fin.k; j++) {
            double m[NM], b[3], rss, obj;
            seg(&f, 1, fin.cut[j], fin.cut[j + 1], m);
            int bad = solve(m, f.lam, gb[1], gb[2], b, NULL, &rss, &obj);
            for (size_t i = fin.cut[j]; i < fin.cut[j + 1]; i++)
                tmp[i] = bad ? NAN : fabs(f.y[i] - b[0] - b[1] * f.x2[i] - b[2] * f.x3[i]);
        }
        double *srt = tmp + n;
        for (size_t i = 0; i < n; i++)
            if (tmp[i] == tmp[i]) srt[c++] = tmp[i];
        if (c < 8) break;
        qsort(srt, c, sizeof *srt, drl_cmp_double);
        double sd = srt[c / 2] / 0.6745;
        for (size_t i = 0; i < n; i++) f.out[i] = tmp[i] > o->trim * sd;
        /* a spike is short: a run of such samples a quarter of the least
         * thickness long is a layer the first pass lacked, kept */
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && f.out[j]) j++;
            if (j > i && f.d[j - 1] - f.d[i] + f.step >= o->min_thickness / 4)
                memset(f.out + i, 0, j - i);
            i = j > i ? j : i + 1;
        }
        size_t nt = 0;
        for (size_t i = 0; i < n; i++) nt += f.out[i];
        r->trimmed = nt;
        } while (0);
    }
    if (st) goto done;
    /* the figures: the global law and the layers, on every usable sample
     * and on the kept ones; the held-out ones from fits without them */
    {
        double gbf[3], gbt[3];
        size_t c;
        f.which = 1;
        global_law(&f, gbf);
        part one = {1, {0, n}, 0};
        double e0 = part_sse(&f, &one, 0, 0, 0, 1, &c);
        r->n = c;
        r->rmse_kept_before = sqrt(e0 / (double)c);
        double e1 = part_sse(&f, &fin, f.lam, gbf[1], gbf[2], 1, &c);
        r->rmse_kept_after = sqrt(e1 / (double)c);
        r->bic_before = (double)c * log(e0 / (double)c + 1e-300) + 3 * log((double)c);
        r->bic_after = (double)c * log(e1 / (double)c + 1e-300) +
                       (4.0 * fin.k - 1) * log((double)c);
        r->rmse_before = sqrt(part_sse(&f, &one, 0, 0, 0, 3, &c) / (double)c);
        r->rmse_after = sqrt(part_sse(&f, &fin, f.lam, gbf[1], gbf[2], 3, &c) / (double)c);
        r->holdout_before = r->holdout_after = NAN;
        r->holdout_kept_before = r->holdout_kept_after = NAN;
        if (o->holdout > 0) {
            f.which = 0;
            if (global_law(&f, gbt)) memcpy(gbt, gbf, sizeof gbt);
            /* the criterion chose on every held-out sample; the figures
             * leave out those about a top of the fit without them, for
             * one law and the layers alike */
            size_t c0, c1;
            double h0 = part_sse_x(&f, &one, 0, 0, 0, 2, &tr, &c0);
            double h1 = part_sse_x(&f, &tr, f.lam, gbt[1], gbt[2], 2, &tr, &c1);
            if (c0 && c1) {
                r->holdout_kept_before = sqrt(h0 / (double)c0);
                r->holdout_kept_after = sqrt(h1 / (double)c1);
            }
            h0 = part_sse_x(&f, &one, 0, 0, 0, 4, &tr, &c0);
            h1 = part_sse_x(&f, &tr, f.lam, gbt[1], gbt[2], 4, &tr, &c1);
            if (c0 && c1) {
                r->holdout_before = sqrt(h0 / (double)c0);
                r->holdout_after = sqrt(h1 / (double)c1);
            }
            size_t call;
            part_sse(&f, &one, 0, 0, 0, 4, &call);
            r->n_ambiguous = call - c1;
        }
        /* the laws on all kept samples */
        f.which = 1;
        drl_fit_layer *G = &r->global;
        layer_law(&f, 0, n, 0, 0, 0, G);
        G->shrunk = 0;
        G->top = f.d[0] - f.step / 2 > 0 ? f.d[0] - f.step / 2 : 0;
        G->bottom = edge(&f, n);
        G->rmse = r->rmse_kept_before;
        pdist_law(&f, 0, n, NAN, G);
        double ga7 = G->a[7];
        drl_strata_clear(&r->strata);
        r->nlayers = fin.k;
        for (int j = 0; j < fin.k; j++) {
            drl_fit_layer *Ly = &r->layer[j];
            size_t a = fin.cut[j], b = fin.cut[j + 1];
            Ly->top = j == 0 ? G->top : edge(&f, a);
            Ly->bottom = edge(&f, b);
            if (o->mode == DRL_FIT_DECLARED) {
                Ly->top = o->strata->top[j];
                if (j + 1 < fin.k) Ly->bottom = o->strata->top[j + 1];
                else if (Ly->bottom < Ly->top) Ly->bottom = Ly->top; /* past the log */
            }
            /* a declared layer's own rock; else the strata's at its middle */
            const drl_rock *dr = o->mode == DRL_FIT_DECLARED ? &o->strata->rock[j]
                                 : o->strata ? &o->strata->rock[drl_strata_find(
                                       o->strata, (Ly->top + Ly->bottom) / 2, 0)]
                                             : NULL;
            if (layer_law(&f, a, b, f.lam, gbf[1], gbf[2], Ly)) {
                /* no sample to fit: the declared rock, as it was */
                Ly->declared_only = 1;
                for (int q = 1; q <= 10; q++)
                    Ly->a[q] = dr ? dr->a[q] : NAN, Ly->lo[q] = Ly->hi[q] = NAN;
            } else {
                pdist_law(&f, a, b, ga7, Ly);
                if (!Ly->n_pdist)
                    for (int q = 6; q <= 7; q++)
                        Ly->a[q] = dr ? dr->a[q] : NAN, Ly->lo[q] = Ly->hi[q] = NAN;
            }
            size_t cnt = 0, nt = 0;
            double e = 0;
            double m[NM], bb[3], rss, obj;
            seg(&f, 1, a, b, m);
            int ok = !solve(m, f.lam, gbf[1], gbf[2], bb, NULL, &rss, &obj);
            for (size_t i = a; i < b && ok; i++) {
                nt += f.out[i];
                if (f.out[i]) continue;
                double q = f.y[i] - bb[0] - bb[1] * f.x2[i] - bb[2] * f.x3[i];
                e += q * q;
                cnt++;
            }
            Ly->trimmed = nt;
            Ly->rmse = cnt ? sqrt(e / (double)cnt) : NAN;
            drl_rock rk;
            memset(&rk, 0, sizeof rk);
            for (int q = 1; q <= 10; q++) rk.a[q] = q == 4 || q == 5 ? 0 : Ly->a[q];
            if (dr) {
                rk.a[4] = dr->a[4];
                rk.a[5] = dr->a[5];
            }
            /* as drl_strata_add would, unchecked: a6, a7 may be NaN (no
             * Prot logged, no strata given), for the caller to fill */
            snprintf(rk.name, sizeof rk.name, "layer %d", j + 1);
            r->strata.top[j] = Ly->top;
            r->strata.rock[j] = rk;
            r->strata.n = j + 1;
        }
    }
done:
    free(blk), free(f.held), free(f.P), free(f.Q);
    if (st == DRL_ESTOP || f.stopped) return drl_err_set(err, DRL_ESTOP, "interrupted");
    return st;
}
