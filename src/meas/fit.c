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
    o->criterion = DRL_FIT_BIC;
    o->min_thickness = 10;
    o->max_layers = 60;
    o->holdout = 0.2;
    o->tau = 0.25;
    o->trim = 3.5;
    drl_plantcfg pc; /* the drill's own Prot constants */
    drl_plantcfg_default(&pc);
    o->c0 = pc.c0;
    o->c1 = pc.c1;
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
    double *B;                      /* prefix sums: the buffers about
                                       held-out stretches (fitted by
                                       neither, scored by neither) */
    double q;                       /* rows per independent sample */
    double hold;                    /* rows per reading */
    unsigned char *rep;             /* a reading's first row */
    unsigned char *lev;             /* ln W or ln N beyond 5 robust sd of
                                       the log's: off bottom, a dropout */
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
    memset(f->B, 0, NM * sizeof *f->B);
    for (size_t i = 0; i < f->n; i++) {
        double *p = f->P + (i + 1) * NM, *q = f->Q + (i + 1) * NM;
        double *bu = f->B + (i + 1) * NM;
        memcpy(p, p - NM, NM * sizeof *p);
        memcpy(q, q - NM, NM * sizeof *q);
        memcpy(bu, bu - NM, NM * sizeof *bu);
        if (f->out[i]) continue;
        moments_add(f->held[i] == 1 ? q : f->held[i] ? bu : p, f->x2[i], f->x3[i], f->y[i]);
    }
}

/* the moments of samples [a, b): which 0 the fitted ones, 1 all kept, 2
 * the held-out ones */
static void seg(const fd *f, int which, size_t a, size_t b, double *m)
{
    const double *pa = f->P + a * NM, *pb = f->P + b * NM;
    const double *qa = f->Q + a * NM, *qb = f->Q + b * NM;
    const double *ba = f->B + a * NM, *bb = f->B + b * NM;
    for (int k = 0; k < NM; k++)
        m[k] = which == 0 ? pb[k] - pa[k]
               : which == 1 ? pb[k] - pa[k] + qb[k] - qa[k] + bb[k] - ba[k]
                            : qb[k] - qa[k];
}

/* the ridge regression of y on (1, x2, x3), a2 and a3 drawn toward g2, g3
 * by lam: b, its covariance per unit noise variance (cov, may be NULL),
 * the residual sum of squares and the penalised objective; -1 when the
 * system is singular */
static int solve0(const double *m, double lam, double g2, double g3, double *b,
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

/* a layer's exponents outside this range are not a rock's but a layer
 * whose W or N hardly vary (or vary with something else): the ridge is
 * raised until both are inside, or it has the global law's */
#define A_LO (-1.0)
#define A_HI 3.0

/* solve0 with the ridge raised, 4x a time, while a2 or a3 leaves the
 * plausible range (lam 0: no ridge asked, none raised); *esc: the times
 * raised (may be NULL) */
static int solve(const double *m, double lam, double g2, double g3, double *b,
                 double *cov, double *rss, double *obj, int *esc)
{
    int k = 0, bad = solve0(m, lam, g2, g3, b, cov, rss, obj);
    while (!bad && lam > 0 && k < 12 &&
           (b[1] < A_LO || b[1] > A_HI || b[2] < A_LO || b[2] > A_HI)) {
        lam *= 4, k++;
        bad = solve0(m, lam, g2, g3, b, cov, rss, obj);
    }
    if (esc) *esc = k;
    return bad;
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
    /* a law of three coefficients needs readings, not rows: 8 of them
     * (a reading held for many rows is one) */
    if (m[M_N] < 4 || m[M_N] < 8 * f->hold) return INFINITY;
    if (solve(m, f->lam, f->g2, f->g3, bb, NULL, &rss, &obj, NULL)) return INFINITY;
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
    int esc;
    if (solve(m, lam, g2, g3, bb, cov, &rss, &obj, &esc)) return -1;
    /* the noise variance from the residual; the intervals count the
     * layer's independent samples, n / q (rows holding one reading, a
     * residual that runs on), not its rows: the variance times q */
    double df = m[M_N] - 3, dfe = m[M_N] / f->q - 3;
    double s2 = df >= 1 ? rss / df * f->q : NAN;
    double t = drl_fit_t975(dfe >= 1 ? dfe : 1);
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
    for (int q = 0; q < esc; q++) lam *= 4;
    L->shrunk = (lam > 0 && lam > n * v2 ? 1 : 0) | (lam > 0 && lam > n * v3 ? 2 : 0) |
                (esc ? 3 : 0);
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
        double dfe = n / f->q - 2;
        double s2 = rss / (n - 2) * f->q, t = drl_fit_t975(dfe >= 1 ? dfe : 1);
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
static double part_sse(const fd *f, const part *p, double lam, double g2,
                       double g3, int kind, size_t *cnt)
{
    double s = 0;
    size_t c = 0;
    for (int j = 0; j < p->k; j++) {
        double m[NM], b[3], rss, obj;
        seg(f, f->which, p->cut[j], p->cut[j + 1], m);
        if (solve(m, lam, g2, g3, b, NULL, &rss, &obj, NULL)) continue;
        for (size_t i = p->cut[j]; i < p->cut[j + 1]; i++) {
            int held = f->held[i], out = f->out[i];
            if (f->lev[i]) continue;
            if ((kind == 1 && out) || (kind == 2 && (out || held != 1)) ||
                (kind == 4 && held != 1))
                continue;
            double e = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
            s += e * e;
            c++;
        }
    }
    *cnt = c;
    return s;
}

/* Held-out samples about a top that the fit without them put among them
 * are taken out of the held-out figures of both laws (held 1 -> 3), and
 * counted: the top's place between the fitted samples either side is a
 * guess no fit without them can better, and a sample on the wrong side
 * of it is scored by its neighbour layer's law, which says nothing of
 * how the laws generalise (on a generated log, with a fifth of it held
 * out in short stretches, most tops fall in such a gap: held-out error
 * 0.20 where the laws' own is 0.08) */
static size_t hide_ambiguous(fd *f, const part *tr)
{
    size_t c = 0;
    f->which = 0;
    for (int j = 1; j < tr->k; j++) {
        size_t a = tr->cut[j], b = tr->cut[j];
        while (a > tr->cut[j - 1] && !seen(f, a - 1)) a--;
        while (b < tr->cut[j + 1] && !seen(f, b)) b++;
        for (size_t i = a; i < b; i++)
            if (f->held[i] == 1) f->held[i] = 3, c++;
    }
    return c;
}


/* the lag-1 correlation, reading to reading, of a partition's residual
 * on the kept samples; 0 to 0.95 */
static double part_rho(const fd *f, const part *p, double lam, double g2, double g3)
{
    double s01 = 0, s00 = 0, prev = NAN;
    for (int j = 0; j < p->k; j++) {
        double m[NM], b[3], rss, obj;
        seg(f, 1, p->cut[j], p->cut[j + 1], m);
        if (solve(m, lam, g2, g3, b, NULL, &rss, &obj, NULL)) {
            prev = NAN;
            continue;
        }
        for (size_t i = p->cut[j]; i < p->cut[j + 1]; i++) {
            if (f->out[i] || !f->rep[i]) continue;
            double e = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
            if (prev == prev) s01 += e * prev;
            s00 += e * e;
            prev = e;
        }
    }
    double r = s00 > 0 ? s01 / s00 : 0;
    return r < 0 ? 0 : r > 0.95 ? 0.95 : r;
}

/* the global law of f->which: g2, g3 and its cost */
static int global_law(const fd *f, double *b)
{
    double m[NM], rss, obj;
    seg(f, f->which, 0, f->n, m);
    return solve(m, 0, 0, 0, b, NULL, &rss, &obj, NULL);
}

/* rows per independent sample, from the log alone (so the same whatever
 * the layer search does): the rows a reading is held for (a logger
 * repeating its last reading, a log resampled finer than its source:
 * n over the count of rows that differ from the one before) times the
 * correlation time (1 + rho) / (1 - rho) of one law's residual from
 * reading to reading.  rho from the residual's variogram at lags 1 and 2
 * readings, by medians: for AR(1) noise gamma(2) / gamma(1) = 1 + rho,
 * and a layer's top or a spike, rare among the differences, moves a
 * median little (a mean square would take a layered log's steps for
 * noise that runs on) */
static double indep(fd *f, double *ell, double *rho, size_t *nread, double *tmp)
{
    double b[3];
    size_t n = f->n, nr = 0;
    *ell = 1, *rho = 0, *nread = n;
    if (global_law(f, b)) return 1;
    double *e = tmp, *dd = tmp + n;
    /* runs of equal rows; the run the middle row is in gives the hold,
     * and a run under a quarter of it is the resampling's blend of two
     * readings, not a reading */
    size_t nrun = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i + 1;
        while (j < n && f->x2[j] == f->x2[i] && f->x3[j] == f->x3[i] && f->y[j] == f->y[i]) j++;
        dd[nrun++] = (double)(j - i);
        i = j;
    }
    double hold = 1;
    {
        size_t acc = 0;
        for (size_t j = 0; j < nrun; j++) e[j] = dd[j];
        qsort(e, nrun, sizeof *e, drl_cmp_double);
        for (size_t j = 0; j < nrun && acc < n / 2; j++) acc += (size_t)e[j], hold = e[j];
    }
    for (size_t i = 0, j = 0; i < n; j++) {
        size_t len = (size_t)dd[j];
        f->rep[i] = (double)len >= hold / 4;
        if (f->rep[i]) e[nr++] = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
        i += len;
    }
    *nread = nr;
    double g[2] = {0, 0};
    for (int k = 1; k <= 2 && nr > 8; k++) {
        size_t c = 0;
        for (size_t j = (size_t)k; j < nr; j++) dd[c++] = fabs(e[j] - e[j - (size_t)k]);
        qsort(dd, c, sizeof *dd, drl_cmp_double);
        g[k - 1] = dd[c / 2] * dd[c / 2];
    }
    /* capped at 0.8 (9 readings): a residual that runs on longer cannot
     * be told from layers thinner than a stretch by the log alone, and
     * a stretch must stay short against the layers */
    double r = g[0] > 0 ? g[1] / g[0] - 1 : 0;
    r = r < 0 ? 0 : r > 0.8 ? 0.8 : r;
    *rho = r;
    *ell = (1 + r) / (1 - r);
    return (double)n / (double)(nr ? nr : 1);
}

/* one law for the whole log from its own residuals: least squares on
 * the samples of kind (0: those fitted, not held out nor buffered; 1:
 * all usable), then again without those beyond trim robust sd of the
 * first (marked in gout); b in the centred variables */
static int global_own(const fd *f, int kind, double trim, double *b,
                      unsigned char *gout, double *tmp)
{
    double m[NM], rss, obj;
    memset(gout, 0, f->n);
    for (int ps = 0; ps < 2; ps++) {
        memset(m, 0, sizeof m);
        for (size_t i = 0; i < f->n; i++)
            if (!gout[i] && !f->lev[i] && (kind || !f->held[i]))
                moments_add(m, f->x2[i], f->x3[i], f->y[i]);
        if (solve0(m, 0, 0, 0, b, NULL, &rss, &obj)) return -1;
        if (ps || !(trim > 0)) break;
        size_t k = 0;
        for (size_t i = 0; i < f->n; i++)
            if ((kind || !f->held[i]) && !f->lev[i])
                tmp[k++] = fabs(f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i]);
        if (k < 8) break;
        qsort(tmp, k, sizeof *tmp, drl_cmp_double);
        double sd = tmp[k / 2] / 0.6745;
        for (size_t i = 0; i < f->n; i++)
            gout[i] = (kind || !f->held[i]) &&
                      fabs(f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i]) > trim * sd;
    }
    return 0;
}

/* a law's ln R residual sum of squares on the samples of kind (1: not in
 * gout; 2: held out, not in gout; 3: all usable; 4: all held out) */
static double law_sse(const fd *f, const double *b, int kind, const unsigned char *gout,
                      size_t *cnt)
{
    double s = 0;
    size_t c = 0;
    for (size_t i = 0; i < f->n; i++) {
        if (((kind == 1 || kind == 2) && gout[i]) || (kind >= 2 && kind != 3 && f->held[i] != 1) ||
            f->lev[i])
            continue;
        double e = f->y[i] - b[0] - b[1] * f->x2[i] - b[2] * f->x3[i];
        s += e * e;
        c++;
    }
    *cnt = c;
    return s;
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
/* the K of the least BIC, n' ln(RSS/n) + (4K - 1) ln n', over the best
 * partitions bf[K - 1] of nk samples with ne of them independent (8 at
 * least) */
static int bic_pick(const part *bf, int kmax, double nk, double ne)
{
    if (ne < 8) ne = 8;
    double best = INFINITY;
    int kb = 1;
    for (int k = 1; k <= kmax; k++)
        if (bf[k - 1].obj < INFINITY) {
            double b = ne * log(bf[k - 1].obj / nk + 1e-300) + (4.0 * k - 1) * log(ne);
            if (b < best) best = b, kb = k;
        }
    return kb;
}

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
    /* the ridge weighs against the layer's independent samples, not its
     * rows: a reading held for q rows is one reading */
    double lam = o->tau > 0 && s == s ? f->q * s * s / (o->tau * o->tau) : 0;
    if (o->mode == DRL_FIT_DECLARED) {
        declared_part(f, o->strata, fin);
        *tr = *fin;
        *kchosen = fin->k;
        r->k_bic = r->k_holdout = fin->k;
        f->lam = lam;
        f->which = 1;
        r->rho = part_rho(f, fin, lam, gbf[1], gbf[2]);
        f->q = f->hold * (1 + r->rho) / (1 - r->rho);
        r->neff = (double)f->n / f->q;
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
    double nk = 0, hbest = INFINITY;
    size_t c;
    for (size_t i = 0; i < n; i++) nk += !f->out[i];
    int kb = 1, kh = 1;
    double *h = tmp; /* the held-out error of each K */
    size_t nh = 0;
    for (int k = 1; k <= kmax; k++) {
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
    double nhe = (double)nh / f->q;
    double tol = nh ? 1 + 0.5 * sqrt(2.0 / (nhe > 1 ? nhe : 1)) : 1;
    for (int k = kmax; k >= 1; k--)
        if (h[k - 1] <= hbest * tol) kh = k;
    /* BIC counts independent samples: n / q, q the rows per reading
     * times the correlation time (1 + rho) / (1 - rho) of the residual,
     * reading to reading, of the layers BIC picks counting readings alone
     * (the fewer layers, the more of them left in the residual: the pick
     * of the held-out error, when it picks too few, would trap BIC) */
    f->which = 1;
    int k0 = bic_pick(bf, kmax, nk, nk / f->hold);
    double rho = part_rho(f, &bf[k0 - 1], lam, gbf[1], gbf[2]);
    f->q = f->hold * (1 + rho) / (1 - rho);
    r->rho = rho;
    r->neff = nk / f->q;
    kb = bic_pick(bf, kmax, nk, nk / f->q);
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
    f.held = calloc(n, 6);
    f.P = malloc((n + 1) * NM * sizeof(double));
    f.Q = malloc((n + 1) * NM * sizeof(double));
    f.B = malloc((n + 1) * NM * sizeof(double));
    if (!blk || !f.held || !f.P || !f.Q || !f.B) {
        free(blk), free(f.held), free(f.P), free(f.Q), free(f.B);
        return drl_err_set(err, DRL_ENOMEM, "out of memory for %zu samples", n);
    }
    f.out = f.held + n;
    unsigned char *gout = f.held + 2 * n; /* the global law's own outliers */
    unsigned char *tmp2 = f.held + 3 * n;  /* the same, fitted without the held out */
    f.rep = f.held + 4 * n;
    f.lev = f.held + 5 * n;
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
    /* leverage: a sample whose ln W or ln N is beyond 2.5 times the
     * log's 10-90 % spread from its median (6.4 sd of a Gaussian; a
     * spread, not a MAD, as a layer drilled at one set point makes the
     * MAD small) is off bottom or a dropout, not drilling (a log
     * unfiltered by where: keeps wob 0.01 t among 5 t); one would swing
     * every law, so none fits or scores it (counted) */
    for (int v = 0; v < 2; v++) {
        const double *x = v ? f.x3 : f.x2;
        for (k = 0; k < n; k++) tmp[k] = x[k];
        qsort(tmp, n, sizeof *tmp, drl_cmp_double);
        double med = tmp[n / 2], sp = tmp[n - 1 - n / 10] - tmp[n / 10];
        for (k = 0; k < n && sp > 0; k++) f.lev[k] |= fabs(x[k] - med) > 2.5 * sp;
    }
    for (k = 0; k < n; k++) {
        f.out[k] = f.lev[k];
        r->n_leverage += f.lev[k];
    }
    /* the step: the median gap between samples */
    for (k = 1; k < n; k++) tmp[k - 1] = f.d[k] - f.d[k - 1];
    qsort(tmp, n - 1, sizeof *tmp, drl_cmp_double);
    f.step = tmp[(n - 1) / 2];
    /* the independent samples (q rows each), then the held-out stretches:
     * from the log alone, so one law's figures are the log's; a stretch
     * twice the residual's correlation time long (4 readings at least),
     * every 1/holdout-th, and a buffer of one correlation time either side
     * that neither the fits nor the scores see (a residual that runs on
     * would carry a fitted neighbour's error into the held-out one) */
    f.q = 1;
    prefix(&f);
    {
        double ell, rho;
        size_t nread;
        f.hold = indep(&f, &ell, &rho, &nread, tmp);
        if (!(f.hold >= 1)) f.hold = 1;
        f.q = f.hold;
        r->n_read = nread;
        r->rho = rho;
        double rl = n > 1 ? (f.d[n - 1] - f.d[0]) / (double)(nread > 1 ? nread - 1 : 1) : f.step;
        if (!(rl > 0)) rl = f.step;
        double L = o->stretch > 0 ? o->stretch : fmax(4, ceil(ell)) * rl;
        double bu = ceil(ell) * rl;
        r->stretch = L;
        r->buffer = bu;
        if (o->holdout > 0) {
            double per = L / o->holdout, mid = per / 2;
            for (k = 0; k < n; k++) {
                double z = fmod(f.d[k] - f.d[0], per);
                f.held[k] = z >= mid - L / 2 && z < mid + L / 2 ? 1
                            : z >= mid - L / 2 - bu && z < mid + L / 2 + bu ? 2 : 0;
                r->n_holdout += f.held[k] == 1;
            }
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
            int bad = solve(m, f.lam, gb[1], gb[2], b, NULL, &rss, &obj, NULL);
            for (size_t i = fin.cut[j]; i < fin.cut[j + 1]; i++)
                tmp[i] = bad ? NAN : fabs(f.y[i] - b[0] - b[1] * f.x2[i] - b[2] * f.x3[i]);
        }
        double *srt = tmp + n;
        for (size_t i = 0; i < n; i++)
            if (tmp[i] == tmp[i]) srt[c++] = tmp[i];
        if (c < 8) break;
        qsort(srt, c, sizeof *srt, drl_cmp_double);
        double sd = srt[c / 2] / 0.6745;
        for (size_t i = 0; i < n; i++) f.out[i] = tmp[i] > o->trim * sd && !f.lev[i];
        /* a spike is short: a run of such samples a quarter of the least
         * thickness long, and of 8 readings (as a layer needs), is a
         * layer the first pass lacked, kept */
        for (size_t i = 0; i < n;) {
            size_t j = i;
            while (j < n && f.out[j]) j++;
            if (j > i && f.d[j - 1] - f.d[i] + f.step >= o->min_thickness / 4 &&
                (double)(j - i) >= 8 * f.hold)
                memset(f.out + i, 0, j - i);
            i = j > i ? j : i + 1;
        }
        size_t nt = 0;
        for (size_t i = 0; i < n; i++) nt += f.out[i], f.out[i] |= f.lev[i];
        r->trimmed = nt;
        } while (0);
    }
    if (st) goto done;
    /* the figures: the global law and the layers, on every usable sample
     * and on the kept ones; the held-out ones from fits without them */
    {
        double gbf[3], gown[3], gtr[3];
        size_t c;
        f.which = 1;
        global_law(&f, gbf); /* the ridge's target, as the search had it */
        /* one law: fitted and trimmed on its own residuals, on all usable
         * samples and (held out) on the fitted ones, whatever the layers */
        global_own(&f, 1, o->trim, gown, gout, tmp);
        r->rmse_before = sqrt(law_sse(&f, gown, 3, gout, &c) / (double)c);
        r->rmse_kept_before = sqrt(law_sse(&f, gown, 1, gout, &c) / (double)c);
        double e0 = law_sse(&f, gown, 1, gout, &c);
        r->bic_before = (double)c * log(e0 / (double)c + 1e-300) + 3 * log((double)c);
        r->rmse_after = sqrt(part_sse(&f, &fin, f.lam, gbf[1], gbf[2], 3, &c) / (double)c);
        double e1 = part_sse(&f, &fin, f.lam, gbf[1], gbf[2], 1, &c);
        r->n = c;
        r->rmse_kept_after = sqrt(e1 / (double)c);
        r->bic_after = (double)c * log(e1 / (double)c + 1e-300) +
                       (4.0 * fin.k - 1) * log((double)c);
        r->holdout_before = r->holdout_after = NAN;
        r->holdout_kept_before = r->holdout_kept_after = NAN;
        if (o->holdout > 0) {
            double gbt[3];
            f.which = 0;
            if (global_law(&f, gbt)) memcpy(gbt, gbf, sizeof gbt);
            size_t c0, c1;
            unsigned char *tout = tmp2;
            if (global_own(&f, 0, o->trim, gtr, tout, tmp)) memcpy(gtr, gown, sizeof gtr);
            /* every held-out sample, both fits without them; then the
             * figures without outliers (each fit's own) */
            r->n_ambiguous = hide_ambiguous(&f, &tr);
            double h0 = law_sse(&f, gtr, 4, tout, &c0);
            double h1 = part_sse(&f, &tr, f.lam, gbt[1], gbt[2], 4, &c1);
            if (c0 && c1) {
                r->holdout_before = sqrt(h0 / (double)c0);
                r->holdout_after = sqrt(h1 / (double)c1);
            }
            /* tout marks the global's outliers among the fitted samples:
             * the held-out ones' by the same rule */
            size_t kk = 0;
            for (size_t i = 0; i < n; i++)
                if (!f.held[i])
                    tmp[kk++] = fabs(f.y[i] - gtr[0] - gtr[1] * f.x2[i] - gtr[2] * f.x3[i]);
            if (kk >= 8 && o->trim > 0) {
                qsort(tmp, kk, sizeof *tmp, drl_cmp_double);
                double sd = tmp[kk / 2] / 0.6745;
                for (size_t i = 0; i < n; i++)
                    if (f.held[i])
                        tout[i] = fabs(f.y[i] - gtr[0] - gtr[1] * f.x2[i] -
                                       gtr[2] * f.x3[i]) > o->trim * sd;
            }
            h0 = law_sse(&f, gtr, 2, tout, &c0);
            h1 = part_sse(&f, &tr, f.lam, gbt[1], gbt[2], 2, &c1);
            if (c0 && c1) {
                r->holdout_kept_before = sqrt(h0 / (double)c0);
                r->holdout_kept_after = sqrt(h1 / (double)c1);
            }
            for (size_t i = 0; i < n; i++)
                if (f.held[i] == 3) f.held[i] = 1;
        }
        /* one layer found is the one law: its figures are the law's
         * (trimmed as the law is, not as the layer search was) */
        if (fin.k == 1 && o->mode == DRL_FIT_DISCOVER) {
            r->rmse_after = r->rmse_before;
            r->rmse_kept_after = r->rmse_kept_before;
            r->holdout_after = r->holdout_before;
            r->holdout_kept_after = r->holdout_kept_before;
        }
        /* the global law as reported: on its own kept samples */
        f.which = 1;
        drl_fit_layer *G = &r->global;
        unsigned char *lout = f.out;
        for (size_t i = 0; i < n; i++) gout[i] |= f.lev[i];
        f.out = gout;
        prefix(&f);
        layer_law(&f, 0, n, 0, 0, 0, G);
        G->trimmed = 0;
        for (size_t i = 0; i < n; i++) G->trimmed += gout[i];
        G->shrunk = 0;
        G->top = f.d[0] - f.step / 2 > 0 ? f.d[0] - f.step / 2 : 0;
        G->bottom = edge(&f, n);
        G->rmse = r->rmse_kept_before;
        pdist_law(&f, 0, n, NAN, G);
        f.out = lout;
        prefix(&f);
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
            int ok = !solve(m, f.lam, gbf[1], gbf[2], bb, NULL, &rss, &obj, NULL);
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
    free(blk), free(f.held), free(f.P), free(f.Q), free(f.B);
    if (st == DRL_ESTOP || f.stopped) return drl_err_set(err, DRL_ESTOP, "interrupted");
    return st;
}
