/* sim.c - the fixed-step, multi-rate simulator */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

enum { C_PROT = 7, C_RN = 8 }; /* drl_row columns */

void drl_simcfg_default(drl_simcfg *c)
{
    c->dt = 1.0 / 400.0;
    c->t_max = 600.0;
    c->depth_stop = 0.0;
    c->d0 = 0.0;
    c->decim = 1;
    c->rpm_set = 0.0;
    c->inject_amp = c->inject_hz = c->inject_t0 = 0.0;
    c->noise_rn = c->noise_prot = 0.0;
    c->noise_seed = 0;
}

/* xorshift64* to a uniform in (0, 1), then Box-Muller: a standard normal */
static double gauss(uint64_t *x)
{
    double u[2];
    for (int i = 0; i < 2; i++) {
        *x ^= *x >> 12;
        *x ^= *x << 25;
        *x ^= *x >> 27;
        u[i] = ((double)((*x * 0x2545F4914F6CDD1DULL) >> 11) + 0.5) / 9007199254740992.0;
    }
    return sqrt(-2 * log(u[0])) * cos(2 * M_PI * u[1]);
}

drl_status drl_sim_init(drl_sim *sim, const drl_simcfg *cfg,
                        const drl_drill *drill, const drl_strata *strata,
                        drl_ctl *ctl, const drl_sched *feed_sched,
                        const drl_sched *rpm_sched, drl_err *err)
{
    if (!(cfg->dt > 0) || !isfinite(cfg->dt))
        return drl_err_set(err, DRL_EINVAL,
                           "run: plant step dt must be positive, got %g",
                           cfg->dt);
    if (!(cfg->t_max > 0) || !isfinite(cfg->t_max))
        return drl_err_set(err, DRL_EINVAL,
                           "run: time limit must be positive and finite, got %g",
                           cfg->t_max);
    if (cfg->t_max / cfg->dt > DRL_STEPS_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "run: time limit %g s is more than %.0e steps of "
                           "%g s", cfg->t_max, DRL_STEPS_MAX, cfg->dt);
    if (!isfinite(cfg->d0) || !isfinite(cfg->depth_stop))
        return drl_err_set(err, DRL_EINVAL,
                           "run: start and stop depths must be finite");
    if (cfg->depth_stop > 0 && cfg->depth_stop <= cfg->d0)
        return drl_err_set(err, DRL_EINVAL,
                           "run: stop depth %g ft is not below the start "
                           "depth %g ft", cfg->depth_stop, cfg->d0);
    if (cfg->decim < 1)
        return drl_err_set(err, DRL_EINVAL,
                           "run: recording decimation must be 1 or more");
    if (!strata)
        return drl_err_set(err, DRL_EINVAL, "run: no stratigraphy");
    drl_status st = drl_strata_check(strata, err);
    if (st) return st;
    if (!ctl && !feed_sched)
        return drl_err_set(err, DRL_EINVAL,
                           "run: needs a controller or a feed schedule");
    if (!rpm_sched && !(cfg->rpm_set >= 0 && isfinite(cfg->rpm_set)))
        return drl_err_set(err, DRL_EINVAL,
                           "run: rpm set-point must be zero or positive");
    /* cfg and drill may point into sim itself (re-initialising a run) */
    drl_simcfg c = *cfg;
    if (drill != &sim->drill) sim->drill = *drill;
    sim->cfg = c;
    drl_err e2;
    if ((st = drl_act_set_rate(&sim->drill.feed, c.dt, &e2)))
        return drl_err_set(err, st, "feed %s", e2.msg);
    if ((st = drl_act_set_rate(&sim->drill.rot, c.dt, &e2)))
        return drl_err_set(err, st, "rotary %s", e2.msg);
    sim->ctl_div = 1;
    if (ctl) {
        double r = ctl->ts / c.dt;
        long d = lround(r);
        if (d < 1 || fabs(r - (double)d) > 1e-6 * r)
            return drl_err_set(err, DRL_EINVAL,
                               "run: controller period %g s is not a whole "
                               "multiple of the plant step %g s", ctl->ts,
                               c.dt);
        sim->ctl_div = (int)d;
    }
    sim->strata = strata;
    sim->fx = NULL;
    sim->ctl = ctl;
    sim->feed_sched = feed_sched;
    sim->rpm_sched = rpm_sched;
    drl_sim_reset(sim);
    return DRL_OK;
}

void drl_sim_reset(drl_sim *sim)
{
    /* initial conditions are zero, as in the thesis' Section 7.1 */
    drl_act_reset(&sim->drill.feed, 0.0);
    drl_act_reset(&sim->drill.rot, 0.0);
    if (sim->ctl) drl_ctl_reset(sim->ctl);
    memset(&sim->s, 0, sizeof sim->s);
    sim->s.depth = sim->cfg.d0;
    sim->s.layer = drl_strata_find(sim->strata, sim->cfg.d0, 0);
    if (sim->fx) {
        drl_fxstate_reset(sim->fx, 0.0, 0.0, sim->cfg.d0);
        sim->fxcfg = sim->drill.cfg;
        drl_fx_plantcfg(&sim->fx->c, &sim->fxcfg);
    }
    drl_plant_eval(sim->fx ? &sim->fxcfg : &sim->drill.cfg,
                   &sim->strata->rock[sim->s.layer], 0.0, 0.0, &sim->s);
    /* the sensors' first reading fills their delay lines */
    if (sim->fx) drl_fx_sense(sim->fx, &sim->s, sim->sensed);
    drl_plantcache_reset(&sim->pc);
    sim->t = 0;
    sim->k = 0;
    sim->mode = 0;
    sim->stopped_by = DRL_STOP_TIME;
}

drl_status drl_sim_effects(drl_sim *sim, drl_fxstate *fx, drl_err *err)
{
    if (fx && !(fabs(fx->c.dt - sim->cfg.dt) <= 1e-9 * sim->cfg.dt))
        return drl_err_set(err, DRL_EINVAL, "run: the effects were set up "
                           "for a plant step of %g s, the run's is %g s",
                           fx->c.dt, sim->cfg.dt);
    sim->fx = fx;
    drl_sim_reset(sim);
    return DRL_OK;
}

size_t drl_sim_rows_needed(const drl_sim *sim)
{
    double steps = ceil(sim->cfg.t_max / sim->cfg.dt);
    return (size_t)(steps / sim->cfg.decim) + 3;
}

static void fill_row(const drl_sim *sim, drl_row *r)
{
    const drl_plantsig *s = &sim->s;
    r->t = sim->t;
    r->depth = s->depth;
    r->feed_cmd = s->feed_cmd;
    r->feed = s->feed;
    r->rpm_cmd = s->rpm_cmd;
    r->rpm = s->rpm;
    r->rop = s->rop;
    r->prot = s->prot;
    r->rn = s->rn;
    r->mode = sim->mode;
    r->mse = drl_mse(&sim->drill.cfg, s->feed, s->rpm, s->prot, s->rop);
}

static void env_clear(drl_sim *sim)
{
    for (int j = 0; j < DRL_NENV; j++) {
        sim->env_lo[j] = INFINITY;
        sim->env_hi[j] = -INFINITY;
    }
}

/* this plant step into the envelope of the next logged row: a few
 * compares, and MSE, which logged rows alone computed before */
static void env_step(drl_sim *sim)
{
    const drl_plantsig *s = &sim->s;
    const double v[DRL_NENV] = {
        s->feed_cmd, s->feed, s->rpm_cmd, s->rpm, s->rop, s->prot, s->rn,
        sim->mode, drl_mse(&sim->drill.cfg, s->feed, s->rpm, s->prot, s->rop)};
    for (int j = 0; j < DRL_NENV; j++) {
        if (v[j] < sim->env_lo[j]) sim->env_lo[j] = v[j];
        if (v[j] > sim->env_hi[j]) sim->env_hi[j] = v[j];
    }
}

static drl_status emit(drl_sim *sim, drl_rec *rec, drl_sink_fn sink, void *ctx,
                       drl_err *err)
{
    drl_row row;
    fill_row(sim, &row);
    if (rec) {
        drl_status st = drl_rec_push(rec, &row, sim->env_lo, sim->env_hi, err);
        if (st) return st;
        env_clear(sim);
    }
    if (sink && sink(ctx, &row))
        return drl_err_set(err, DRL_EIO,
                           "run: the log sink failed at t = %.4f s", sim->t);
    return DRL_OK;
}

/* name the first non-finite state, so a diverging run says where */
static drl_status diverged(const drl_sim *sim, drl_err *err)
{
    const drl_plantsig *s = &sim->s;
    const char *what = "plant";
    if (sim->ctl && !isfinite(sim->ctl->rn.i)) what = "R/N PIV integrator";
    else if (sim->ctl && !isfinite(sim->ctl->prot.i)) what = "Prot PIV integrator";
    else if (!isfinite(s->feed_cmd)) what = "feed command";
    else if (!isfinite(s->feed)) what = "feed actuator";
    else if (!isfinite(s->rpm)) what = "rotary actuator";
    else if (!isfinite(s->prot)) what = "rotation pressure";
    else if (!isfinite(s->rop)) what = "penetration rate";
    else if (!isfinite(s->rn)) what = "penetration per revolution";
    else if (!isfinite(s->depth)) what = "depth integrator";
    return drl_err_set(err, DRL_EDIVERGE,
                       "run: %s diverged (NaN or infinite) at t = %.4f s",
                       what, sim->t);
}

/* The run, written once and compiled twice: with_fx is a constant in
 * each call, so the loop without effects carries none of their branches
 * (the tuner's hot loop) */
#if defined(__GNUC__)
__attribute__((always_inline))
#endif
static inline drl_status run(drl_sim *sim, drl_rec *rec, drl_sink_fn sink,
                             void *ctx, drl_err *err, const int with_fx)
{
    const drl_simcfg *c = &sim->cfg;
    drl_plantsig *s = &sim->s;
    drl_fxstate *fx = with_fx ? sim->fx : NULL;
    const long kmax = (long)ceil(c->t_max / c->dt - 1e-9);
    int fh = 0, rh = 0, cphase = 0, decim = 0;
    drl_status st;
    env_clear(sim);
    /* every run of the same seed sees the same noise */
    sim->rng = 0x9E3779B97F4A7C15ULL * ((uint64_t)c->noise_seed + 1);
    for (;;) {
        sim->t = (double)sim->k * c->dt;
        /* inputs */
        if (sim->rpm_sched) {
            double x = sim->rpm_sched->by_depth ? s->depth : sim->t;
            s->rpm_cmd = drl_sched_at(sim->rpm_sched, x, &rh);
        } else {
            s->rpm_cmd = c->rpm_set;
        }
        if (sim->ctl) {
            if (cphase == 0) { /* controller samples, then holds (ZOH) */
                int sensed = with_fx && fx->c.on_sensors;
                double rn = sensed ? sim->sensed[C_RN] : s->rn;
                double prot = sensed ? sim->sensed[C_PROT] : s->prot;
                if (c->noise_rn > 0) rn += c->noise_rn * gauss(&sim->rng);
                if (c->noise_prot > 0) prot += c->noise_prot * gauss(&sim->rng);
                s->feed_cmd = drl_ctl_step(sim->ctl, rn, prot);
                sim->mode = sim->ctl->sup.mode;
            }
            if (++cphase == sim->ctl_div) cphase = 0;
        } else {
            double x = sim->feed_sched->by_depth ? s->depth : sim->t;
            s->feed_cmd = drl_sched_at(sim->feed_sched, x, &fh);
        }
        /* plant */
        double probe = 0;
        if (c->inject_amp != 0 && sim->t >= c->inject_t0)
            probe = c->inject_amp * sin(2 * M_PI * c->inject_hz * (sim->t - c->inject_t0));
        double w, n;
        if (!with_fx) {
            w = drl_act_step(&sim->drill.feed, s->feed_cmd + probe);
            n = drl_act_step(&sim->drill.rot, s->rpm_cmd);
            s->layer = drl_strata_find(sim->strata, s->depth, s->layer);
            drl_plant_eval_c(&sim->drill.cfg, &sim->strata->rock[s->layer], w,
                             n, s, &sim->pc);
        } else { /* as drl_plant_advance_fx, with the probe */
            double uf = s->feed_cmd + probe, ur = s->rpm_cmd;
            drl_fx_command(&fx->c, &uf, &ur);
            drl_fx_actuators(&fx->c, &sim->drill, uf, ur, &w, &n);
            s->layer = drl_strata_find(sim->strata, s->depth, s->layer);
            drl_plant_eval_c(&sim->fxcfg, &sim->strata->rock[s->layer], w, n,
                             s, &sim->pc);
            double f = drl_fx_penetration(&fx->c, s->depth);
            s->rop *= f;
            s->rn *= f;
            /* no sensor effect: the controller reads the plant's own */
            if (fx->c.on_sensors) drl_fx_sense(fx, s, sim->sensed);
        }
        /* one by one: a sum could overflow from finite values */
        if (!(isfinite(s->feed_cmd) && isfinite(s->feed) && isfinite(s->rpm) &&
              isfinite(s->prot) && isfinite(s->rop) && isfinite(s->rn) &&
              isfinite(s->depth)))
            return diverged(sim, err);
        if (rec) env_step(sim);
        int stop_depth = c->depth_stop > 0 && s->depth >= c->depth_stop;
        int stop_time = sim->k >= kmax;
        if (decim == 0 || stop_depth || stop_time) {
            st = emit(sim, rec, sink, ctx, err);
            if (st) return st;
        }
        if (++decim == c->decim) decim = 0;
        if (stop_depth) { sim->stopped_by = DRL_STOP_DEPTH; return DRL_OK; }
        if (stop_time) { sim->stopped_by = DRL_STOP_TIME; return DRL_OK; }
        s->depth += s->rop * c->dt / 3600.0;
        sim->k++;
    }
}

/* the copy with effects out of line: the one without keeps the
 * inlining it had alone */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static drl_status run_fx(drl_sim *sim, drl_rec *rec, drl_sink_fn sink,
                         void *ctx, drl_err *err)
{
    return run(sim, rec, sink, ctx, err, 1);
}

drl_status drl_sim_run(drl_sim *sim, drl_rec *rec, drl_sink_fn sink,
                       void *ctx, drl_err *err)
{
    if (sim->fx) return run_fx(sim, rec, sink, ctx, err);
    return run(sim, rec, sink, ctx, err, 0);
}
