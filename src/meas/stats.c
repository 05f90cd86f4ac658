/* stats.c - how a log was sampled (held samples, quantisation, the
 * noise's correlation), the noise floor it implies, and a periodic line's
 * significance test */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"

/* the k-th smallest of a[0..n) to a[k], the smaller before it (Hoare's
 * selection): a trimmed mean needs no sort, and a noise floor is taken on
 * every channel of every log */
static void select_k(double *a, size_t n, size_t k)
{
    size_t lo = 0, hi = n - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        /* the median of three as the pivot */
        if (a[mid] < a[lo]) { double t = a[mid]; a[mid] = a[lo]; a[lo] = t; }
        if (a[hi] < a[lo]) { double t = a[hi]; a[hi] = a[lo]; a[lo] = t; }
        if (a[hi] < a[mid]) { double t = a[hi]; a[hi] = a[mid]; a[mid] = t; }
        double pv = a[mid];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pv) i++;
            while (a[j] > pv) j--;
            if (i <= j) {
                double t = a[i]; a[i] = a[j]; a[j] = t;
                i++;
                if (j == 0) break;
                j--;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else return;
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* ------------------------------------------------------ held samples */

/* longest run a hold length is looked for in (a logger 1000 times slower
 * than the grid is past any log we read) */
#define HOLD_MAX 1024

/* The hold: the run length that carries most samples, when the runs are
 * regular around it (a slow logger's), and not the spread of lengths a
 * coarse converter makes of a slowly moving signal (mostly 1 and 2, then
 * a long geometric tail).  *len gets the mean run length about it (a
 * 400 Hz grid under a 30 Hz logger holds 13 or 14 rows); 0: not held. */
static void hold_of(const float *y, size_t n, double *len)
{
    *len = 0;
    size_t *h = calloc(HOLD_MAX + 1, sizeof *h);
    if (!h) return;
    for (size_t k = 0; k < n;) {
        if (!isfinite(y[k])) {
            k++;
            continue;
        }
        size_t j = k + 1;
        while (j < n && y[j] == y[k]) j++;
        size_t l = j - k;
        h[l < HOLD_MAX ? l : HOLD_MAX] += l;
        k = j;
    }
    size_t mode = 1, tot = 0;
    for (size_t l = 1; l < HOLD_MAX; l++)
        if (h[l] > h[mode]) mode = l;
    /* runs of 3 holds or more (the drill at rest, a frozen logger) tell
     * neither way */
    for (size_t l = 1; l < HOLD_MAX && l < 3 * mode; l++) tot += h[l];
    if (mode >= 2 && tot > 0) {
        /* around the mode: +-1 row of jitter (the reader's interpolation
         * between two readings), none for a hold of 2 */
        size_t w = mode >= 3 ? (mode / 20 > 1 ? mode / 20 : 1) : 0, s = 0;
        double sl = 0, sc = 0;
        for (size_t l = mode - w; l <= mode + w && l < HOLD_MAX; l++) {
            s += h[l];
            sl += (double)h[l];
            sc += (double)h[l] / (double)l;
        }
        if ((double)s >= 0.6 * (double)tot && sc > 0) *len = sl / sc;
    }
    free(h);
}

/* A held log's readings: one value per reading (a run of k holds'
 * length, two readings that happened to be equal, is k of them), NaN
 * once for a stretch of missing samples.  r has room for n. */
static size_t readings(const float *y, size_t n, double hold, float *r)
{
    size_t nr = 0;
    for (size_t k = 0; k < n;) {
        size_t j = k + 1;
        if (!isfinite(y[k])) {
            while (j < n && !isfinite(y[j])) j++;
            r[nr++] = NAN;
        } else {
            while (j < n && y[j] == y[k]) j++;
            long c = lround((double)(j - k) / hold);
            for (long i = 0; i < (c > 1 ? c : 1); i++) r[nr++] = y[k];
        }
        k = j;
    }
    return nr;
}

/* the rms of the smallest 95 % of d[0..cnt) (reorders it): steps of the
 * signal fall in the rest.  For Gaussian values it is 0.871 of the rms
 * of all.  A mean of squares, not a median: a quantised log's median is
 * coarse */
static double trimmed_rms(double *d, size_t cnt)
{
    size_t keep = cnt * 95 / 100;
    if (keep > 0 && keep < cnt) select_k(d, cnt, keep);
    double ss = 0;
    for (size_t k = 0; k < keep; k++) ss += d[k] * d[k];
    return keep ? sqrt(ss / (double)keep) / 0.8710 : NAN;
}

/* the step the readings lie on: the smallest change between two, when
 * (nearly) every change is a whole number of it; 0 when none */
static double lsb_of(const float *r, size_t nr, size_t step)
{
    double q = INFINITY;
    size_t nz = 0;
    for (size_t k = step; k < nr; k += step) {
        double d = fabs((double)r[k] - r[k - 1]);
        if (d > 0 && isfinite(d)) {
            nz++;
            if (d < q) q = d;
        }
    }
    if (nz < 20) return 0;
    size_t on = 0;
    for (size_t k = step; k < nr; k += step) {
        double d = fabs((double)r[k] - r[k - 1]);
        if (!(d > 0) || !isfinite(d)) continue;
        /* a float's own rounding of the values is no grid */
        double ulp = 4 * FLT_EPSILON * fmax(fabs((double)r[k]), fabs((double)r[k - 1]));
        if (q <= 8 * ulp) return 0;
        if (fabs(d - q * round(d / q)) <= fmax(0.02 * q, ulp)) on++;
    }
    return (double)on >= 0.99 * (double)nz ? q : 0;
}

typedef struct {
    double hold, noise, lsb, rho, rpr;
} samp;

/* the variance of AR(1) noise's second differences over two readings
 * against over one */
static double ratio2(double rho)
{
    double r2 = rho * rho;
    return (6 - 8 * r2 + 2 * r2 * r2) / (6 - 8 * rho + 2 * r2);
}

static void analyse(const float *y, size_t n, samp *s)
{
    memset(s, 0, sizeof *s);
    s->noise = NAN;
    s->rpr = 1;
    hold_of(y, n, &s->hold);
    float *buf = NULL;
    const float *r = y;
    size_t nr = n, fin = 0, nread = 0;
    if (s->hold > 0) {
        if (!(buf = malloc((n + 1) * sizeof *buf))) return;
        nr = readings(y, n, s->hold, buf);
        r = buf;
        for (size_t k = 0; k < n; k++) fin += isfinite(y[k]) != 0;
        for (size_t k = 0; k < nr; k++) nread += isfinite(r[k]) != 0;
        s->rpr = nread ? (double)fin / (double)nread : 1;
    }
    /* a subsample keeps it cheap on long logs */
    size_t step = nr > 400000 ? nr / 200000 : 1, cnt = 0;
    double *d = malloc((nr / step + 2) * sizeof *d);
    if (!d) {
        free(buf);
        return;
    }
    /* second differences: white noise of std s gives s sqrt 6 */
    for (size_t k = step; k + step < nr && k + 1 < nr; k += step) {
        double a = r[k - 1], b = r[k], c = r[k + 1];
        if (isfinite(a) && isfinite(b) && isfinite(c)) d[cnt++] = fabs(a - 2 * b + c);
    }
    if (cnt > 10) {
        s->noise = trimmed_rms(d, cnt) / sqrt(6.0);
        s->lsb = lsb_of(r, nr, step);
        /* a quantised log's differences are mostly zero: its resolution
         * sets a floor */
        if (s->lsb > 0 && s->lsb / sqrt(12.0) > s->noise) s->noise = s->lsb / sqrt(12.0);
        /* AR(1) noise: second differences over two readings against
         * over one, (6 - 8 rho^2 + 2 rho^4) / (6 - 8 rho + 2 rho^2) in
         * variance, 1 for white noise.  Second differences leave out a
         * signal's slope, which first differences read as correlation
         * (a drive's rise at 0.2 psi of noise: rho 0.95 where the noise
         * is white); a curvature over two readings is left, small at a
         * fast logger's rate */
        double v2 = NAN;
        {
            size_t c = 0;
            for (size_t k = step > 2 ? step : 2; k + 2 < nr; k += step) {
                double a = r[k - 2], b = r[k], cc = r[k + 2];
                if (isfinite(a) && isfinite(b) && isfinite(cc)) d[c++] = fabs(a - 2 * b + cc);
            }
            v2 = c > 10 ? trimmed_rms(d, c) / sqrt(6.0) : NAN;
        }
        double v1 = s->noise;
        if (s->lsb > 0 && s->lsb / sqrt(12.0) >= s->noise) v1 = NAN; /* on the grid */
        if (v1 > 0 && isfinite(v2)) {
            double q = v2 * v2 / (v1 * v1), lo = 0, hi = 0.95;
            if (q <= 1) s->rho = 0;
            else if (q >= ratio2(0.95)) s->rho = 0.95;
            else {
                for (int it = 0; it < 50; it++) {
                    double mid = 0.5 * (lo + hi);
                    if (ratio2(mid) < q) lo = mid;
                    else hi = mid;
                }
                s->rho = 0.5 * (lo + hi);
            }
        }
    }
    free(d);
    free(buf);
}

double drl_noise_floor(const float *y, size_t n)
{
    samp s;
    analyse(y, n, &s);
    return s.noise;
}

void drl_sampling_of(const float *y, size_t n, drl_sampling *s)
{
    memset(s, 0, sizeof *s);
    samp a;
    analyse(y, n, &a);
    s->rows_per_reading = a.rpr;
    s->held = a.hold > 0 && a.rpr >= 1.5;
    s->lsb = a.lsb;
    /* a held channel's readings are the logger's reads, a reading apart
     * (0.1 s at 10 Hz), and taken as independent: between so few readings
     * a drive's rise reads as correlation (rho at its cap of 0.95 on a
     * generated 10 Hz log whose noise is white), which the series alone
     * cannot tell from the noise's */
    s->rho = s->held ? 0 : a.rho;
    s->noise = a.noise;
    s->neff_ratio = (1 - s->rho) / (1 + s->rho) / a.rpr;
}

/* ------------------------------------------------------ spectral line */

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
        for (size_t k = 0; k < len / 2; k++) {
            double wr = cos(a * (double)k), wi = sin(a * (double)k);
            for (size_t i = 0; i < n; i += len) {
                size_t p = i + k, q = p + len / 2;
                double xr = re[q] * wr - im[q] * wi, xi = re[q] * wi + im[q] * wr;
                re[q] = re[p] - xr;
                im[q] = im[p] - xi;
                re[p] += xr;
                im[p] += xi;
            }
        }
    }
}

/* neighbours of a frequency the local level is taken from: up to this
 * many on each side, the 2 nearest left out (a line between two bins
 * leaks into them) */
#define LINE_HALF 32
#define LINE_GAP 2
#define LINE_PTS 32768 /* the most points the spectrum is taken on */

/* The periodogram without a taper, so that its ordinates at the Fourier
 * frequencies are independent; each is judged against the mean of its
 * neighbours on both sides alike (a one-sided neighbourhood of a red
 * spectrum, at its lowest frequencies, would make every low bin a line).
 * Against the mean of W neighbours an ordinate of a smooth spectrum is
 * F(2, 2W): its tail (1 + x/W)^-W is exact whatever the local level,
 * where Fisher's g on a periodogram divided by a noisy local level is
 * not (the division's noise alone: 5.5 % false alarms at 1 % on white
 * noise of 8192 samples, a median of 60 bins).  The smallest of these
 * p-values over the m tested frequencies, by Sidak's
 * 1 - (1 - p)^m, is the family-wise false-alarm p. */
void drl_line_test(const float *y, const float *yh, size_t n, double dx,
                   double alpha, drl_line *out)
{
    memset(out, 0, sizeof *out);
    out->p = 1;
    if (n < 64 || !(dx > 0)) return;
    /* the readings' rate bounds the frequencies: a held log says nothing
     * above half of it */
    double hold;
    hold_of(y, n, &hold);
    double rpr = hold > 1 ? hold : 1;
    /* block means bring it to at most LINE_PTS points, a power of 2: of
     * the three largest sizes, the one that leaves least of the log out */
    size_t top = 64;
    while (top * 2 <= n && top * 2 <= LINE_PTS) top *= 2;
    size_t np = top, best_used = 0;
    for (size_t c = top; c >= 64 && c * 4 >= top; c /= 2)
        if (c * (n / c) > best_used) {
            best_used = c * (n / c);
            np = c;
        }
    size_t blk = n / np;
    double *re = calloc(np, sizeof *re), *im = calloc(np, sizeof *im);
    double *pw = malloc((np / 2 + 1) * sizeof *pw);
    if (!re || !im || !pw) goto done;
    /* the residual's block means; a linear trend off (its leakage) */
    size_t fin = 0;
    double st = 0, sx = 0, stt = 0, stx = 0;
    for (size_t i = 0; i < np; i++) {
        double s = 0;
        size_t c = 0;
        for (size_t k = i * blk; k < (i + 1) * blk; k++)
            if (isfinite(y[k]) && isfinite(yh[k])) {
                s += (double)y[k] - yh[k];
                c++;
            }
        re[i] = c ? s / (double)c : NAN;
        if (c) {
            double t = (double)i;
            st += t; sx += re[i]; stt += t * t; stx += t * re[i];
            fin++;
        }
    }
    if (fin < np / 2 + 2) goto done;
    double den = (double)fin * stt - st * st;
    double b = den > 0 ? ((double)fin * stx - st * sx) / den : 0;
    double a = (sx - b * st) / (double)fin;
    for (size_t i = 0; i < np; i++)
        re[i] = isfinite(re[i]) ? re[i] - a - b * (double)i : 0;
    fft(re, im, np);
    size_t nb = np / 2;
    for (size_t i = 0; i <= nb; i++) pw[i] = re[i] * re[i] + im[i] * im[i];
    double span = (double)(np * blk) * dx;
    /* at least 5 cycles; below the readings' half rate and the blocks'
     * Nyquist (bin nb itself is one real number, left out) */
    double kmax = 0.5 * (double)(np * blk) / rpr;
    double pmin = 1, wsum = 0, wbest = 0;
    size_t kbest = 0;
    int m = 0;
    for (size_t k = 5; k < nb && (double)k < kmax; k++) {
        size_t h = LINE_HALF;
        if (h > k - 1) h = k - 1;
        if (h > nb - 1 - k) h = nb - 1 - k;
        double s = 0;
        int w = 0;
        for (size_t j = k - h; j <= k + h; j++)
            if (j + LINE_GAP < k || j > k + LINE_GAP) {
                s += pw[j];
                w++;
            }
        if (w < 2 || !(s > 0)) continue;
        double x = pw[k] / (s / w);
        double pk = exp(-(double)w * log1p(x / w));
        m++;
        wsum += x;
        if (pk < pmin || kbest == 0) {
            pmin = pk;
            kbest = k;
            wbest = x;
        }
    }
    out->tested = m;
    if (!m) goto done;
    out->p = pmin < 1e-300 ? 0 : -expm1((double)m * log1p(-pmin));
    if (out->p > 1) out->p = 1;
    out->freq = (double)kbest / span;
    out->cycles = out->freq * (double)n * dx;
    out->g = wsum > 0 ? wbest / wsum : 0;
    {
        /* its power over the median of its neighbourhood, for the report */
        double loc[2 * LINE_HALF + 1];
        int nl = 0;
        size_t h = LINE_HALF;
        for (size_t j = kbest > h ? kbest - h : 1; j <= kbest + h && j < nb; j++)
            if (j + LINE_GAP < kbest || j > kbest + LINE_GAP) loc[nl++] = pw[j];
        if (nl > 0) {
            qsort(loc, (size_t)nl, sizeof *loc, cmp_double);
            out->ratio = loc[nl / 2] > 0 ? pw[kbest] / loc[nl / 2] : 0;
        }
    }
    out->found = out->p < alpha;
done:
    free(re);
    free(im);
    free(pw);
}
