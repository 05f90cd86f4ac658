/* replay.c - the model run on a measured log's inputs, with the effects
 * it may lack, and the comparison of its outputs with the log's */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN, C_MODE, C_MSE };

#define PLANT_DT (1.0 / 400.0)

static const char *const free_names[DRL_NFREE] = {
    "feed_gain", "rot_gain", "c0", "c1", "droop", "feed_tau", "rot_tau",
    "rock_factor"};

const char *drl_free_name(int id)
{
    return id >= 0 && id < DRL_NFREE ? free_names[id] : NULL;
}

int drl_free_find(const char *name)
{
    for (int i = 0; i < DRL_NFREE; i++)
        if (!strcmp(free_names[i], name)) return i;
    return -1;
}

double drl_model_get(const drl_model *md, int id)
{
    switch (id) {
    case DRL_FREE_FEED_GAIN: return md->feed_gain > 0 ? md->feed_gain : 1;
    case DRL_FREE_ROT_GAIN: return md->rot_gain > 0 ? md->rot_gain : 1;
    case DRL_FREE_C0: return md->drill.cfg.c0;
    case DRL_FREE_C1: return md->drill.cfg.c1;
    case DRL_FREE_DROOP: return md->drill.cfg.droop;
    case DRL_FREE_FEED_TAU: return md->feed_tau > 0 ? md->feed_tau : 1;
    case DRL_FREE_ROT_TAU: return md->rot_tau > 0 ? md->rot_tau : 1;
    case DRL_FREE_ROCK: return md->rock_factor > 0 ? md->rock_factor : 1;
    }
    return NAN;
}

void drl_model_set(drl_model *md, int id, double v)
{
    switch (id) {
    case DRL_FREE_FEED_GAIN: md->feed_gain = v; break;
    case DRL_FREE_ROT_GAIN: md->rot_gain = v; break;
    case DRL_FREE_C0: md->drill.cfg.c0 = v; break;
    case DRL_FREE_C1: md->drill.cfg.c1 = v; break;
    case DRL_FREE_DROOP: md->drill.cfg.droop = v; break;
    case DRL_FREE_FEED_TAU: md->feed_tau = v; break;
    case DRL_FREE_ROT_TAU: md->rot_tau = v; break;
    case DRL_FREE_ROCK: md->rock_factor = v; break;
    }
}

/* the slowest real pole's time constant of a model sampled at ts */
static double tf_tau(const drl_tf *tf)
{
    /* the roots of 1 + a1 z^-1 + ...: a first order has one; a higher
     * order's slowest real pole is found by bisection below 1 */
    if (tf->na < 2 || !(tf->ts > 0)) return NAN;
    int n = tf->na - 1;
    double best = NAN;
    /* scan (0, 1) for sign changes of z^n + a1 z^(n-1) + ... + an */
    double prev = 0, zprev = 0;
    for (int i = 0; i <= 4000; i++) {
        double z = i / 4000.0 * (1 - 1e-12), p = 0;
        for (int j = 0; j <= n; j++) p = p * z + tf->a[j];
        if (i > 0 && ((p <= 0) != (prev <= 0))) {
            double lo = zprev, hi = z, plo = prev;
            for (int it = 0; it < 60; it++) {
                double mid = 0.5 * (lo + hi), pm = 0;
                for (int j = 0; j <= n; j++) pm = pm * mid + tf->a[j];
                if ((pm <= 0) == (plo <= 0)) {
                    lo = mid;
                    plo = pm;
                } else {
                    hi = mid;
                }
            }
            double r = 0.5 * (lo + hi);
            if (r > 0) best = -tf->ts / log(r); /* the largest root last */
        }
        prev = p;
        zprev = z;
    }
    return best;
}

double drl_model_tau(const drl_model *md, int a, int down)
{
    const drl_act *act = a ? &md->drill.rot : &md->drill.feed;
    double f = drl_model_get(md, a ? DRL_FREE_ROT_TAU : DRL_FREE_FEED_TAU);
    return f * tf_tau(down ? &act->down : &act->up);
}

/* the last finite value up to k (a log's gaps hold the input) */
static double held(const float *s, size_t k, double *last)
{
    if (s && isfinite(s[k])) *last = s[k];
    return *last;
}

/* the last finite value at or before sample k of s, for indices that
 * only grow (a delayed reading of a command) */
typedef struct { const float *s; size_t k; double last; } follow;

static double follow_at(follow *f, long k)
{
    if (k < 0) k = 0;
    while (f->k <= (size_t)k) {
        if (isfinite(f->s[f->k])) f->last = f->s[f->k];
        f->k++;
    }
    return f->last;
}

/* the mean of a series' first 3 finite samples (NaN when none) */
static double first_mean(const float *s, size_t n)
{
    double sum = 0;
    int c = 0;
    for (size_t k = 0; s && k < n && c < 3; k++)
        if (isfinite(s[k])) {
            sum += s[k];
            c++;
        }
    return c ? sum / c : NAN;
}

static drl_status replay_run(drl_model *md, const drl_meas *m,
                             float *const out[DRL_NCOLS], drl_err *err);

/* the drive's output alone, started at y0 with its input held at u_in
 * before the log, against the logged output over the first stretch (its
 * delay and three time constants): the squared error */
static double start_cost(drl_act *act, const float *u, const float *y, size_t n,
                         long sub, double k, double b, double y0, double u_in)
{
    drl_act_reset_to(act, u_in, y0);
    double e = 0, last = u_in;
    for (size_t i = 0; i < n; i++) {
        if (isfinite(u[i])) last = u[i];
        double out = 0;
        for (long j = 0; j < sub; j++) out = drl_act_step(act, last);
        if (isfinite(y[i])) {
            double d = k * out + b - y[i];
            e += d * d;
        }
    }
    return e;
}

/* what the drive was given before the log: between at rest at its first
 * output (rest) and the first command held long (u0), the value whose
 * start fits the first stretch best (golden section) */
static double estimate_input(drl_act *act, const float *u, const float *y,
                             size_t n, long sub, double k, double b, double y0,
                             double rest, double u0, int *steady)
{
    /* the first stretch: the drive's delay and three of its slowest time
     * constants, at least 40 samples */
    double ts = act->up.ts, tau = tf_tau(&act->up);
    double win = (double)act->up.delay * ts + 3 * (isfinite(tau) ? tau : 1);
    double dx = (double)sub * (ts / (double)act->div);
    size_t nw = (size_t)(win / dx) + 1;
    if (nw < 40) nw = 40;
    if (nw > n) nw = n;
    double lo = rest < u0 ? rest : u0, hi = rest < u0 ? u0 : rest;
    const double r = 0.6180339887498949;
    double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
    double f1 = start_cost(act, u, y, nw, sub, k, b, y0, x1);
    double f2 = start_cost(act, u, y, nw, sub, k, b, y0, x2);
    for (int it = 0; it < 24; it++) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = start_cost(act, u, y, nw, sub, k, b, y0, x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = start_cost(act, u, y, nw, sub, k, b, y0, x2);
        }
    }
    /* the ends too: at rest and held long are the likely ones */
    double best = f1 < f2 ? x1 : x2, fb = f1 < f2 ? f1 : f2;
    double fr = start_cost(act, u, y, nw, sub, k, b, y0, rest);
    double fu = start_cost(act, u, y, nw, sub, k, b, y0, u0);
    if (fr <= fb) { best = rest; fb = fr; }
    if (fu < fb) { best = u0; fb = fu; }
    /* and the steady state of the first command: a log that starts at
     * rest there is started there, not at the mean of 3 noisy samples,
     * unless the estimate fits the stretch much better */
    double dc = drl_tf_dcgain(&act->up);
    double fs = start_cost(act, u, y, nw, sub, k, b, dc * u0, u0);
    *steady = fs <= 2 * fb;
    return best;
}

/* an actuator with its time constants f times as declared, for a replay;
 * saved[] keeps the declared models to put back */
static drl_status act_rescale(drl_act *a, double f, drl_tf saved[2], int *did,
                              drl_err *err)
{
    *did = 0;
    if (!(f > 0) || f == 1) return DRL_OK;
    saved[0] = a->up;
    saved[1] = a->down;
    drl_tf up, dn;
    drl_status st = drl_tf_timescale(&up, &a->up, f, err);
    if (!st) st = drl_tf_timescale(&dn, &a->down, f, err);
    if (st) return st;
    int zp = a->zero_picks_up;
    double db = a->deadband;
    st = a->kind == DRL_ACT_SINGLE ? drl_act_init_single(a, &up, err)
                                   : drl_act_init_switched(a, a->kind, &up, &dn, db, err);
    a->zero_picks_up = zp;
    *did = !st;
    return st;
}

static void act_restore(drl_act *a, const drl_tf saved[2])
{
    int zp = a->zero_picks_up;
    if (a->kind == DRL_ACT_SINGLE) drl_act_init_single(a, &saved[0], NULL);
    else drl_act_init_switched(a, a->kind, &saved[0], &saved[1], a->deadband, NULL);
    a->zero_picks_up = zp;
}

drl_status drl_replay(drl_model *md, const drl_meas *m, float *const out[DRL_NCOLS],
                      drl_err *err)
{
    drl_tf sf[2], sr[2];
    int df = 0, dr = 0;
    drl_err e2;
    drl_status st = act_rescale(&md->drill.feed, md->feed_tau, sf, &df, &e2);
    if (!st) st = act_rescale(&md->drill.rot, md->rot_tau, sr, &dr, &e2);
    if (st) st = drl_err_set(err, st, "replay: the actuators' time scale: %s",
                             e2.msg);
    else st = replay_run(md, m, out, err);
    if (df) act_restore(&md->drill.feed, sf);
    if (dr) act_restore(&md->drill.rot, sr);
    return st;
}

static drl_status replay_run(drl_model *md, const drl_meas *m,
                             float *const out[DRL_NCOLS], drl_err *err)
{
    if (m->by_depth)
        return drl_err_set(err, DRL_EINVAL, "replay: a depth-indexed log has "
                           "no time to run the model on");
    if (m->n < 1)
        return drl_err_set(err, DRL_EINVAL, "replay: the log is empty");
    double r = m->dx / PLANT_DT;
    long sub = lround(r);
    if (sub < 1 || fabs(r - (double)sub) > 1e-6 * r)
        return drl_err_set(err, DRL_EINVAL, "replay: the log's step %g s is "
                           "not a whole number of 2.5 ms plant steps: "
                           "resample it (step: 2.5 ms)", m->dx);
    const float *fc = drl_meas_series(m, C_FEED_CMD), *rc = drl_meas_series(m, C_RPM_CMD);
    const float *fm = drl_meas_series(m, C_FEED), *rm = drl_meas_series(m, C_RPM);
    const float *dm = drl_meas_series(m, C_DEPTH);
    int cmds = md->mode == DRL_REPLAY_COMMANDS;
    if (cmds ? !fc || !rc : !fm || !rm)
        return drl_err_set(err, DRL_EINVAL, "replay: the log lacks %s",
                           cmds ? (!fc ? "feed_cmd" : "rpm_cmd")
                                : (!fm ? "feed" : "rpm"));
    drl_status st;
    drl_err e2;
    if ((st = drl_act_set_rate(&md->drill.feed, PLANT_DT, &e2)) ||
        (st = drl_act_set_rate(&md->drill.rot, PLANT_DT, &e2)))
        return drl_err_set(err, st, "replay: %s", e2.msg);
    /* the effects: the plant's own (fx.c), stepped here on the log */
    drl_fxcore fx;
    if ((st = drl_fxcore_init(&fx, md->fx, md->nfx, md->feed_gain,
                              md->rot_gain, PLANT_DT, &e2)))
        return drl_err_set(err, st, "replay: %s", e2.msg);
    drl_plantcfg pcfg = md->drill.cfg;
    drl_fx_plantcfg(&fx, &pcfg);
    if (!cmds && fx.on_actuators)
        return drl_err_set(err, DRL_EINVAL, "replay: actuator effects need "
                           "the commands replayed (mode: commands)");
    /* a log's gaps hold the last value; before the first, the first */
    double lf = 0, lr = 0, ld = md->d0;
    for (size_t k = 0; fc && k < m->n; k++) if (isfinite(fc[k])) { lf = fc[k]; break; }
    for (size_t k = 0; rc && k < m->n; k++) if (isfinite(rc[k])) { lr = rc[k]; break; }
    for (size_t k = 0; dm && k < m->n; k++) if (isfinite(dm[k])) { ld = dm[k]; break; }
    double u0f = cmds ? held(fc, 0, &lf) : 0, u0r = cmds ? held(rc, 0, &lr) : 0;
    drl_act_reset(&md->drill.feed, u0f);
    drl_act_reset(&md->drill.rot, u0r);
    drl_plantsig s;
    memset(&s, 0, sizeof s);
    drl_plantcache pc;
    drl_plantcache_reset(&pc);
    double depth = dm ? held(dm, 0, &ld) : md->d0;
    drl_fxcore_reset(&fx, u0f, u0r, depth);
    /* the actuators start where the log's outputs are: read back through
     * the sensors' gain and offset, the droop and the drive's gain, and
     * the backlash taken up toward them */
    for (int a = 0; cmds && a < 2 && md->initial != DRL_INIT_STEADY; a++) {
        const float *ym = a ? rm : fm;
        double y0 = first_mean(ym, m->n);
        if (!isfinite(y0)) continue;
        int col = a ? C_RPM : C_FEED;
        double g = fx.g[col] != 0 ? fx.g[col] : 1;
        y0 = (y0 - fx.b[col]) / g;
        if (a && pcfg.droop != 0) {
            double p0 = first_mean(drl_meas_series(m, C_PROT), m->n);
            if (isfinite(p0)) y0 += pcfg.droop * p0;
        }
        y0 /= fx.k[a];
        drl_act *act = a ? &md->drill.rot : &md->drill.feed;
        double u0 = a ? u0r : u0f, dc = drl_tf_dcgain(&act->up);
        double rest = dc != 0 && isfinite(dc) ? y0 / dc : u0, uin = rest;
        if (fx.db[a] > 0) { /* the play taken up toward the output */
            double w = 0.5 * fx.db[a];
            if (uin < u0 - w) uin = u0 - w;
            if (uin > u0 + w) uin = u0 + w;
            fx.bl[a] = uin;
        } else if (md->initial == DRL_INIT_AUTO && rest != u0) {
            const float *ua = a ? rc : fc;
            double k = fx.k[a] * g, b = fx.b[col];
            drl_start_memo *me = &md->start_memo[a];
            int steady;
            if (me->u == ua && me->y == ym && me->n == m->n && me->sub == sub &&
                me->k == k && me->b == b && me->y0 == y0 && me->u0 == u0 &&
                me->kind == (int)act->kind && me->div == act->div &&
                !memcmp(&me->up, &act->up, sizeof me->up) &&
                !memcmp(&me->down, &act->down, sizeof me->down)) {
                uin = me->u_in;
                steady = me->steady;
            } else {
                uin = estimate_input(act, ua, ym, m->n, sub, k, b, y0, rest, u0,
                                     &steady);
                me->up = act->up;
                me->down = act->down;
                me->kind = (int)act->kind;
                me->div = act->div;
                me->u = ua;
                me->y = ym;
                me->n = m->n;
                me->sub = sub;
                me->k = k;
                me->b = b;
                me->y0 = y0;
                me->u0 = u0;
                me->u_in = uin;
                me->steady = steady;
            }
            if (steady) {
                drl_act_reset(act, u0);
                continue;
            }
        }
        drl_act_reset_to(act, uin, y0);
    }
    /* a command's delay: the command D plant steps back, interpolated
     * between steps as the per-step engine's lines are (fx.c) */
    long cw[2] = {0, 0};
    double cf[2] = {0, 0};
    follow fa[2][2];
    for (int a = 0; a < 2; a++) {
        drl_fx_delay_split(fx.cdelay[a], PLANT_DT, &cw[a], &cf[a]);
        for (int b = 0; b < 2; b++)
            fa[a][b] = (follow){a ? rc : fc, 0, a ? lr : lf};
    }
    int layer = drl_strata_find(md->strata, depth, 0);
    double w = 0, n = 0, dused = depth;
    double rock = md->rock_factor > 0 ? md->rock_factor : 1;
    for (size_t k = 0; k < m->n; k++) {
        if (md->progress && !(k & 4095) &&
            md->progress(md->progress_ctx, k, m->n))
            return drl_err_set(err, DRL_ESTOP, "interrupted");
        double ucf = 0, ucr = 0, logf = 0, logr = 0;
        if (cmds) {
            ucf = logf = held(fc, k, &lf);
            ucr = logr = held(rc, k, &lr);
            if (!fx.cdelay[0] && !fx.cdelay[1]) drl_fx_command(&fx, &ucf, &ucr);
        }
        if (dm) depth = held(dm, k, &ld);
        for (long j = 0; j < sub; j++) {
            if (cmds && (fx.cdelay[0] > 0 || fx.cdelay[1] > 0)) {
                /* plant step q reads the command of step q - D */
                long q = (long)k * sub + j;
                double u[2];
                for (int a = 0; a < 2; a++) {
                    if (!(fx.cdelay[a] > 0)) {
                        u[a] = a ? logr : logf;
                        continue;
                    }
                    long qa = q - cw[a];
                    double ya = follow_at(&fa[a][0], qa < 0 ? 0 : qa / sub);
                    if (cf[a] > 0) {
                        long qb = qa - 1;
                        double yb = follow_at(&fa[a][1], qb < 0 ? 0 : qb / sub);
                        ya = (1 - cf[a]) * ya + cf[a] * yb;
                    }
                    u[a] = ya;
                }
                ucf = u[0];
                ucr = u[1];
                drl_fx_command(&fx, &ucf, &ucr);
            }
            if (cmds) {
                drl_fx_actuators(&fx, &md->drill, ucf, ucr, &w, &n);
            } else {
                double a = fm[k], b = rm[k];
                if (isfinite(a)) w = a;
                if (isfinite(b)) n = b;
            }
            layer = drl_strata_find(md->strata, depth, layer);
            dused = depth; /* the depth at this sample's time */
            drl_plant_eval_c(&pcfg, &md->strata->rock[layer], w, n, &s, &pc);
            double f = drl_fx_penetration(&fx, depth) * rock;
            s.rop *= f;
            s.rn *= f;
            if (!dm) depth += s.rop * PLANT_DT / 3600.0;
        }
        if (!isfinite(s.prot) || !isfinite(s.rop) || !isfinite(w) || !isfinite(n))
            return drl_err_set(err, DRL_EDIVERGE, "replay: the model diverged "
                               "at t = %g s", m->x0 + (double)k * m->dx);
        double v[DRL_NCOLS] = {m->x0 + (double)k * m->dx, dused, ucf, w, ucr,
                               s.rpm, s.rop, s.prot, s.rn, 0, 0};
        for (int c = 0; c < DRL_NCOLS; c++)
            if (out[c]) out[c][k] = (float)drl_fx_reading(&fx, c, v[c]);
    }
    /* sensor delays: a shift of the recorded series, interpolated at the
     * log's step (drl_fx_sense's delay lines do the same at the plant's) */
    for (int c = 0; c < DRL_NCOLS; c++) {
        if (!out[c] || !(fx.delay[c] > 0)) continue;
        double sh = fx.delay[c] / m->dx;
        if (sh > (double)m->n) sh = (double)m->n;
        long whole = (long)floor(sh);
        double fr = sh - (double)whole;
        for (size_t k = m->n; k-- > 0;) {
            long a = (long)k - whole, b = a - 1;
            double ya = a >= 0 ? out[c][a] : out[c][0];
            double yb = b >= 0 ? out[c][b] : out[c][0];
            out[c][k] = (float)((1 - fr) * ya + fr * yb);
        }
    }
    return DRL_OK;
}

/* ------------------------------------------------------ comparison */

int drl_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

drl_status drl_compare(const drl_meas *m, int col, const float *ym,
                       const int *inputs, int ninputs,
                       const float *const *us, drl_fitstat *st, drl_err *err)
{
    memset(st, 0, sizeof *st);
    const float *y = drl_meas_series(m, col);
    if (!y)
        return drl_err_set(err, DRL_EINVAL, "compare: the log has no '%s' "
                           "channel", drl_col_names[col]);
    double se = 0, sy = 0, syy = 0, sum = 0, mx = 0;
    size_t cnt = 0;
    for (size_t k = 0; k < m->n; k++) {
        if (!isfinite(y[k]) || !isfinite(ym[k])) continue;
        double e = (double)y[k] - ym[k];
        se += e * e;
        sum += e;
        sy += y[k];
        syy += (double)y[k] * y[k];
        if (fabs(e) > mx) mx = fabs(e);
        cnt++;
    }
    if (cnt < 2 * DRL_WHITE_LAGS + 2)
        return drl_err_set(err, DRL_EINVAL, "compare: '%s' has %zu samples to "
                           "compare; at least %d are needed", drl_col_names[col],
                           cnt, 2 * DRL_WHITE_LAGS + 2);
    st->n = cnt;
    st->rmse = sqrt(se / (double)cnt);
    st->bias = sum / (double)cnt;
    st->maxerr = mx;
    double var = syy - sy * sy / (double)cnt; /* ||y - mean(y)||^2 */
    st->fit = var > 0 ? 100.0 * (1.0 - sqrt(se) / sqrt(var)) : NAN;
    st->noise = drl_noise_floor(y, m->n);
    /* resid: the residual's correlations, MATLAB style */
    st->band = 2.5758 / sqrt((double)cnt);
    double mean = st->bias, e0 = 0;
    for (size_t k = 0; k < m->n; k++) {
        if (!isfinite(y[k]) || !isfinite(ym[k])) continue;
        double e = (double)y[k] - ym[k] - mean;
        e0 += e * e;
    }
    st->acf[0] = 1;
    for (int lag = 1; lag <= DRL_WHITE_LAGS; lag++) {
        double s = 0;
        for (size_t k = (size_t)lag; k < m->n; k++) {
            double a = (double)y[k] - ym[k], b = (double)y[k - lag] - ym[k - lag];
            if (isfinite(a) && isfinite(b)) s += (a - mean) * (b - mean);
        }
        st->acf[lag] = e0 > 0 ? s / e0 : 0;
        if (fabs(st->acf[lag]) > st->band) st->acf_out[st->nout_acf++] = lag;
    }
    st->ninputs = ninputs > 2 ? 2 : ninputs;
    for (int i = 0; i < st->ninputs; i++) {
        const float *u = us[i];
        st->input[i] = inputs[i];
        double um = 0, uu = 0;
        size_t un = 0;
        for (size_t k = 0; k < m->n; k++)
            if (isfinite(u[k])) {
                um += u[k];
                un++;
            }
        um = un ? um / (double)un : 0;
        for (size_t k = 0; k < m->n; k++)
            if (isfinite(u[k])) uu += (u[k] - um) * (u[k] - um);
        for (int lag = -DRL_WHITE_LAGS; lag <= DRL_WHITE_LAGS; lag++) {
            double s = 0;
            for (size_t k = 0; k < m->n; k++) {
                long j = (long)k - lag;
                if (j < 0 || j >= (long)m->n) continue;
                double a = (double)y[k] - ym[k];
                if (isfinite(a) && isfinite(u[j])) s += (a - mean) * (u[j] - um);
            }
            double r = e0 > 0 && uu > 0 ? s / sqrt(e0 * uu) : 0;
            st->ccf[i][lag + DRL_WHITE_LAGS] = r;
            if (fabs(r) > st->band) st->ccf_out[i][st->nout_ccf[i]++] = lag;
        }
    }
    return DRL_OK;
}
