/* ident.c - actuator models from step tests (thesis Chapter 5): the log is
 * cut at each step of the command, increases and decreases are fitted
 * apart, slew-limited steps are left out (Section 5.2.1.2), and the kept
 * steps of a direction are fitted together (Section 5.2.1) as a first-order
 * lag or a two-mode lag, each with an optional delay; BIC picks the order */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "tune/drl_tune.h"

void drl_ident_default(drl_ident_opts *o)
{
    memset(o, 0, sizeof *o);
    o->order = 0;
    o->with_delay = 1;
    o->ts = 0;
    o->slew_share = 0.3;
    o->min_hold = 1.0;
}

typedef struct {
    size_t i0, i1;  /* samples of the step's response: [i0, i1) */
    double u0, du;  /* command before, and the step */
    double y0;      /* output before (a mean of the last samples) */
} seg;

/* the unit step response at time t after the step */
static double resp(int order, const double *p, double t)
{
    double k = p[0], th = p[1];
    if (t <= th) return 0;
    double x = t - th;
    if (order == 1) return k * (1 - exp(-x / p[2]));
    double c = p[4];
    return k * ((1 - c) * (1 - exp(-x / p[2])) + c * (1 - exp(-x / p[3])));
}

typedef struct {
    const float *y;
    const seg *s;
    int ns;
    double dx;
    int order;
    int with_delay;
    double sse;
} fitd;

/* p: K, delay, tau1[, tau2, share] */
static double sse_of(void *ctx, const double *x, double *con, int *abort)
{
    (void)con;
    (void)abort;
    fitd *f = ctx;
    double p[5] = {x[0], f->with_delay ? x[1] : 0, x[2], 0, 0};
    if (f->order == 2) {
        p[3] = x[3];
        p[4] = x[4];
    }
    double s = 0;
    for (int j = 0; j < f->ns; j++) {
        const seg *g = &f->s[j];
        for (size_t k = g->i0; k < g->i1; k++) {
            if (!isfinite(f->y[k])) continue;
            double t = (double)(k - g->i0) * f->dx;
            double e = f->y[k] - (g->y0 + g->du * resp(f->order, p, t));
            s += e * e;
        }
    }
    return s;
}

/* A response that climbs at one rate for long is a slew limit, not the
 * actuator's dynamics: a lag is at its top rate only at the start, a
 * drive that slews stays there for most of the move.  The move is judged
 * between its 10 % and 90 % points (a lag's rate falls 9 to 1 there, a
 * slew's stays), its slope taken over a tenth of that rise: the scale
 * of the move itself, not of the hold, so that a step held 120 s is
 * judged as one held 5 s (over a twentieth of the hold, 60 s holds made
 * a 0.3 s lag's slope a secant of 3 s, at its top for most of the move).
 * The top rate is the 95th percentile of the slopes (noise makes the
 * largest one an outlier). */
static int slew_limited(const float *y, const seg *g, double dx, double share)
{
    size_t n = g->i1 - g->i0;
    if (n < 40) return 0;
    /* where the move ends: the mean of the step's last tenth */
    size_t tail = n / 10, c = 0;
    double yf = 0;
    for (size_t k = g->i1 - tail; k < g->i1; k++)
        if (isfinite(y[k])) {
            yf += y[k];
            c++;
        }
    if (!c) return 0;
    yf /= (double)c;
    double mv = yf - g->y0;
    if (!(fabs(mv) > 0)) return 0;
    /* its 90 % point, the first; its 10 % point, the last before it (a
     * noisy sample before the move does not start it) */
    size_t i90 = 0, i10 = 0;
    for (size_t k = g->i0; k < g->i1 && !i90; k++)
        if (isfinite(y[k]) && (y[k] - g->y0) / mv >= 0.9) i90 = k;
    if (!i90) return 0;
    i10 = g->i0;
    for (size_t k = i90; k-- > g->i0;)
        if (isfinite(y[k]) && (y[k] - g->y0) / mv < 0.1) {
            i10 = k + 1;
            break;
        }
    size_t rise = i90 - i10;
    if (rise < 8) return 0; /* a few samples tell no slew from a lag */
    size_t w = rise / 10 < 2 ? 2 : rise / 10, m = rise - w + 1;
    double *sl = malloc(m * sizeof *sl), *so = malloc(m * sizeof *so);
    if (!sl || !so) {
        free(sl);
        free(so);
        return 0;
    }
    size_t ns = 0;
    for (size_t k = 0; k < m; k++) {
        double a = y[i10 + k], b = y[i10 + k + w];
        if (!isfinite(a) || !isfinite(b)) continue;
        sl[ns] = (b - a) / ((double)w * dx) * (mv > 0 ? 1 : -1);
        so[ns] = sl[ns];
        ns++;
    }
    int lim = 0;
    if (ns >= 4) {
        qsort(so, ns, sizeof *so, drl_cmp_double);
        double top = so[ns * 95 / 100];
        size_t near = 0;
        for (size_t k = 0; k < ns; k++)
            if (sl[k] >= 0.85 * top) near++;
        lim = top > 0 && (double)near / (double)ns > share;
    }
    free(sl);
    free(so);
    return lim;
}

static drl_status fit_dir(const float *y, const seg *s, int ns, double dx,
                          int order, int with_delay, double *p, double *sse,
                          drl_err *err)
{
    /* a start from the data: the gain from the final values, the time
     * constant from the 63 % point */
    double kk = 0, kn = 0;
    for (int j = 0; j < ns; j++) {
        const seg *g = &s[j];
        size_t n = g->i1 - g->i0, tail = n / 10 ? n / 10 : 1;
        double m = 0;
        size_t c = 0;
        for (size_t k = g->i1 - tail; k < g->i1; k++)
            if (isfinite(y[k])) {
                m += y[k];
                c++;
            }
        if (c && g->du != 0) {
            kk += (m / (double)c - g->y0) / g->du;
            kn++;
        }
    }
    double k0 = kn ? kk / kn : 1;
    double tau0 = 1;
    {
        const seg *g = &s[0];
        for (size_t k = g->i0; k < g->i1; k++)
            if (isfinite(y[k]) && (y[k] - g->y0) / (k0 * g->du) >= 0.632) {
                tau0 = (double)(k - g->i0) * dx;
                break;
            }
        if (!(tau0 > 0)) tau0 = dx * 10;
    }
    double seglen = (double)(s[0].i1 - s[0].i0) * dx;
    fitd f = {y, s, ns, dx, order, with_delay, 0};
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    snprintf(oc.algorithm, sizeof oc.algorithm, "LN_BOBYQA");
    oc.n = order == 1 ? 3 : 5;
    double lo[5] = {0.2 * k0, 0, 0.05 * tau0, 0.5 * tau0, 0.001};
    double hi[5] = {5 * k0 + 1e-9, with_delay ? 0.5 * tau0 + 2 * dx : 1e-9,
                    5 * tau0, seglen, 0.5};
    if (k0 < 0) {
        double t = lo[0];
        lo[0] = hi[0];
        hi[0] = t;
    }
    double x0[5] = {k0, with_delay ? 0.1 * tau0 : 0, 0.8 * tau0, 3 * tau0, 0.05};
    for (int i = 0; i < oc.n; i++) {
        oc.lo[i] = lo[i];
        oc.hi[i] = hi[i] > lo[i] ? hi[i] : lo[i] + 1e-9;
        oc.x0[i] = x0[i] < oc.lo[i] ? oc.lo[i] : (x0[i] > oc.hi[i] ? oc.hi[i] : x0[i]);
    }
    oc.logscale[2] = 1;
    if (order == 2) oc.logscale[3] = 1;
    oc.max_evals = 3000;
    oc.xtol_rel = 1e-9;
    oc.step = 0.05;
    drl_opt_result r;
    /* a global look first for the two-mode split, then the polish */
    if (order == 2) {
        snprintf(oc.global, sizeof oc.global, "GN_DIRECT_L");
        oc.global_evals = 1500;
    }
    drl_status st = drl_opt_run(&oc, sse_of, &f, &r, err);
    if (st) return st;
    p[0] = r.x[0];
    p[1] = with_delay ? r.x[1] : 0;
    p[2] = r.x[2];
    p[3] = order == 2 ? r.x[3] : 0;
    p[4] = order == 2 ? r.x[4] : 0;
    *sse = r.f;
    return DRL_OK;
}

static drl_status to_tf(int order, const double *p, double ts, drl_tf *tf,
                        drl_err *err)
{
    if (order == 1) return drl_tf_lag1(tf, p[0], p[2], p[1], ts, err);
    drl_tf f, s;
    drl_status st;
    if ((st = drl_tf_lag1(&f, p[0] * (1 - p[4]), p[2], p[1], ts, err)) ||
        (st = drl_tf_lag1(&s, p[0] * p[4], p[3], p[1], ts, err)))
        return st;
    return drl_tf_parallel(tf, &f, &s, err);
}

drl_status drl_identify(const float *u, const float *y, size_t n, double dx,
                        const drl_ident_opts *o, drl_ident_result *r,
                        drl_err *err)
{
    memset(r, 0, sizeof *r);
    if (n < 50)
        return drl_err_set(err, DRL_EINVAL, "identify: %zu samples; a step "
                           "test needs at least 50", n);
    /* the steps: where the command changes */
    double umin = INFINITY, umax = -INFINITY;
    for (size_t k = 0; k < n; k++)
        if (isfinite(u[k])) {
            if (u[k] < umin) umin = u[k];
            if (u[k] > umax) umax = u[k];
        }
    if (!(umax > umin))
        return drl_err_set(err, DRL_EINVAL, "identify: the command never "
                           "steps");
    /* a step is a change of more than 0.1 % of the command's range: a
     * noisy command does not make a step of every sample */
    double tol = 1e-3 * (umax - umin);
    seg *s = malloc((n + 1) * sizeof *s);
    if (!s) return drl_err_set(err, DRL_ENOMEM, "identify: out of memory");
    int ns = 0;
    size_t last = 0;
    double ulast = NAN;
    for (size_t k = 0; k < n && isnan(ulast); k++) if (isfinite(u[k])) ulast = u[k];
    for (size_t k = 1; k <= n; k++) {
        int end = k == n;
        if (!end && (!isfinite(u[k]) || fabs(u[k] - ulast) <= tol)) continue;
        if (last > 0) { /* the previous step's response ends here */
            s[ns - 1].i1 = k;
        }
        if (end) break;
        size_t pre = (size_t)(0.2 / dx) + 1, c = 0;
        double m = 0;
        for (size_t j = k > pre ? k - pre : 0; j < k; j++)
            if (isfinite(y[j])) {
                m += y[j];
                c++;
            }
        s[ns].i0 = k;
        s[ns].i1 = n;
        s[ns].u0 = ulast;
        s[ns].du = u[k] - ulast;
        s[ns].y0 = c ? m / (double)c : y[k];
        ns++;
        last = k;
        ulast = u[k];
    }
    /* keep the steps held long enough, and not slew-limited */
    seg *up = malloc((size_t)(ns + 1) * sizeof *up), *dn = malloc((size_t)(ns + 1) * sizeof *dn);
    if (!up || !dn) {
        free(s); free(up); free(dn);
        return drl_err_set(err, DRL_ENOMEM, "identify: out of memory");
    }
    int nu = 0, nd = 0;
    for (int j = 0; j < ns; j++) {
        if ((double)(s[j].i1 - s[j].i0) * dx < o->min_hold) {
            r->dropped_short++;
            continue;
        }
        if (slew_limited(y, &s[j], dx, o->slew_share)) {
            r->dropped_slew++;
            continue;
        }
        if (s[j].du > 0) up[nu++] = s[j];
        else dn[nd++] = s[j];
    }
    free(s);
    drl_status st = DRL_OK;
    double ts = o->ts > 0 ? o->ts : dx;
    for (int dir = 0; dir < 2 && !st; dir++) {
        seg *g = dir ? dn : up;
        int ng = dir ? nd : nu;
        drl_ident_fit *fit = dir ? &r->down : &r->up;
        if (!ng) continue;
        size_t cnt = 0;
        for (int j = 0; j < ng; j++) cnt += g[j].i1 - g[j].i0;
        double best_bic = INFINITY;
        for (int order = 1; order <= 2 && !st; order++) {
            if (o->order && order != o->order) continue;
            double p[5], sse;
            st = fit_dir(y, g, ng, dx, order, o->with_delay, p, &sse, err);
            if (st) break;
            int np = (order == 1 ? 3 : 5) - (o->with_delay ? 0 : 1);
            double bic = (double)cnt * log(sse / (double)cnt + 1e-300) +
                         np * log((double)cnt);
            if (bic < best_bic - 10 || fit->order == 0) {
                best_bic = bic;
                fit->order = order;
                memcpy(fit->p, p, sizeof p);
                fit->rmse = sqrt(sse / (double)cnt);
            }
        }
        if (st) break;
        fit->steps = ng;
        st = to_tf(fit->order, fit->p, ts, &fit->tf, err);
        if (!st) st = drl_tf_stepinfo(&fit->tf, &fit->si, err);
        if (dir) r->have_down = 1;
        else r->have_up = 1;
    }
    free(up);
    free(dn);
    if (!st && !r->have_up && !r->have_down)
        st = drl_err_set(err, DRL_EINVAL, "identify: no step is long enough "
                         "or free of slew limiting to fit (%d too short, %d "
                         "slew-limited)", r->dropped_short, r->dropped_slew);
    return st;
}
