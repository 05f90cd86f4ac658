/* fx.c - the effects a model may lack, stepped: on the commands (backlash),
 * on the actuators' outputs (gain, slew limit, asymmetric lag), in the
 * plant (droop, wear, a rock band) and on the sensors (gain, offset,
 * delay).  drl_replay runs these on a whole log; a simulation or a
 * virtual drill steps them one plant step at a time. */
#include <math.h>
#include <string.h>

#include "drl.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN, C_MODE, C_MSE };

static const char *const fx_names[DRL_NFX] = {
    "gain", "offset", "delay", "slew_limit", "deadband", "asymmetric_lag",
    "droop", "wear", "rock_band", "command_delay"};
static const int fx_np[DRL_NFX] = {1, 1, 1, 2, 1, 2, 1, 1, 3, 1};
static const char *const fx_pn[DRL_NFX][DRL_FX_MAXP] = {
    {"g"}, {"b"}, {"tau"}, {"up", "down"}, {"width"}, {"tau_up", "tau_down"},
    {"k"}, {"rate"}, {"top", "bottom", "factor"}, {"tau"}};

const char *drl_fx_name(int k) { return k >= 0 && k < DRL_NFX ? fx_names[k] : NULL; }
int drl_fx_nparams(int k) { return k >= 0 && k < DRL_NFX ? fx_np[k] : 0; }

const char *drl_fx_param(int k, int i)
{
    return k >= 0 && k < DRL_NFX && i >= 0 && i < fx_np[k] ? fx_pn[k][i] : NULL;
}

int drl_fx_find(const char *name)
{
    for (int k = 0; k < DRL_NFX; k++)
        if (!strcmp(fx_names[k], name)) return k;
    return -1;
}

int drl_fx_applies(int kind, int c)
{
    switch (kind) {
    case DRL_FX_GAIN:
    case DRL_FX_OFFSET:
    case DRL_FX_DELAY: /* sensors */
        return c == C_FEED || c == C_RPM || c == C_PROT || c == C_RN ||
               c == C_ROP;
    case DRL_FX_SLEW:
    case DRL_FX_ASYM_LAG: return c == C_FEED || c == C_RPM;
    case DRL_FX_DEADBAND:
    case DRL_FX_CMD_DELAY: return c == C_FEED_CMD || c == C_RPM_CMD;
    case DRL_FX_DROOP: return c == C_RPM;
    case DRL_FX_WEAR:
    case DRL_FX_ROCK_BAND: return c == C_ROP;
    }
    return 0;
}

/* a negative value where none means anything: the effect's parameter */
static int negative_param(const drl_fx *x)
{
    switch (x->kind) {
    case DRL_FX_DELAY: case DRL_FX_DEADBAND: case DRL_FX_DROOP: case DRL_FX_WEAR:
    case DRL_FX_CMD_DELAY:
        return x->p[0] < 0;
    case DRL_FX_SLEW: case DRL_FX_ASYM_LAG:
        return x->p[0] < 0 || x->p[1] < 0;
    default: return 0;
    }
}

drl_status drl_fxcore_init(drl_fxcore *c, const drl_fx *fx, int nfx,
                           double feed_gain, double rot_gain, double plant_dt,
                           drl_err *err)
{
    memset(c, 0, sizeof *c);
    if (!(plant_dt > 0) || !isfinite(plant_dt))
        return drl_err_set(err, DRL_EINVAL, "effects: the plant step must be "
                           "positive, got %g s", plant_dt);
    if (nfx < 0 || (nfx > 0 && !fx))
        return drl_err_set(err, DRL_EINVAL, "effects: %d effects", nfx);
    c->dt = plant_dt;
    c->k[0] = feed_gain > 0 ? feed_gain : 1;
    c->k[1] = rot_gain > 0 ? rot_gain : 1;
    c->band_bottom = -1; /* no band: bottom above top */
    c->band_f = 1;
    for (int i = 0; i < DRL_NCOLS; i++) c->g[i] = 1;
    for (int i = 0; i < nfx; i++) {
        const drl_fx *x = &fx[i];
        if (x->kind < 0 || x->kind >= DRL_NFX)
            return drl_err_set(err, DRL_EINVAL, "effects: no effect of kind %d",
                               (int)x->kind);
        if (x->channel < 0 || x->channel >= DRL_NCOLS ||
            !drl_fx_applies(x->kind, x->channel))
            return drl_err_set(err, DRL_EINVAL, "%s does not act on %s",
                               fx_names[x->kind],
                               x->channel >= 0 && x->channel < DRL_NCOLS
                                   ? drl_col_names[x->channel] : "?");
        for (int j = 0; j < fx_np[x->kind]; j++)
            if (!isfinite(x->p[j]))
                return drl_err_set(err, DRL_EINVAL, "%s on %s: %s is not finite",
                                   fx_names[x->kind], drl_col_names[x->channel],
                                   fx_pn[x->kind][j]);
        if (negative_param(x))
            return drl_err_set(err, DRL_EINVAL, "%s on %s: a parameter is "
                               "negative", fx_names[x->kind],
                               drl_col_names[x->channel]);
        int a = x->channel == C_FEED || x->channel == C_FEED_CMD ? 0 : 1;
        switch (x->kind) {
        case DRL_FX_GAIN: c->g[x->channel] = x->p[0]; c->on_sensors = 1; break;
        case DRL_FX_OFFSET: c->b[x->channel] = x->p[0]; c->on_sensors = 1; break;
        case DRL_FX_DELAY: c->delay[x->channel] = x->p[0]; c->on_sensors = 1; break;
        case DRL_FX_SLEW:
            c->slew[a] = 1;
            c->up[a] = x->p[0] * plant_dt;
            c->down[a] = x->p[1] * plant_dt;
            break;
        case DRL_FX_ASYM_LAG:
            c->asym[a] = 1;
            c->a_up[a] = x->p[0] > 0 ? 1.0 - exp(-plant_dt / x->p[0]) : 1.0;
            c->a_down[a] = x->p[1] > 0 ? 1.0 - exp(-plant_dt / x->p[1]) : 1.0;
            break;
        case DRL_FX_DEADBAND: c->db[a] = x->p[0]; break;
        case DRL_FX_CMD_DELAY: c->cdelay[a] = x->p[0]; break;
        case DRL_FX_DROOP:
            c->droop_set = 1;
            c->droop = x->p[0];
            break;
        case DRL_FX_WEAR: c->wear = x->p[0]; break;
        case DRL_FX_ROCK_BAND:
            c->band_top = x->p[0];
            c->band_bottom = x->p[1];
            c->band_f = x->p[2];
            break;
        default: break;
        }
    }
    for (int a = 0; a < 2; a++)
        c->on_actuators |= c->slew[a] || c->asym[a] || c->db[a] != 0 ||
                           c->cdelay[a] > 0;
    return DRL_OK;
}

void drl_fxcore_reset(drl_fxcore *c, double feed_cmd, double rpm_cmd,
                      double depth)
{
    c->bl[0] = feed_cmd;
    c->bl[1] = rpm_cmd;
    c->primed[0] = c->primed[1] = 0;
    c->d_first = depth;
}

/* the output moves only once the input has taken up the play */
static double backlash(double u, double *y, double w)
{
    if (u > *y + 0.5 * w) *y = u - 0.5 * w;
    else if (u < *y - 0.5 * w) *y = u + 0.5 * w;
    return *y;
}

void drl_fx_command(drl_fxcore *c, double *feed_cmd, double *rpm_cmd)
{
    if (c->db[0] > 0) *feed_cmd = backlash(*feed_cmd, &c->bl[0], c->db[0]);
    if (c->db[1] > 0) *rpm_cmd = backlash(*rpm_cmd, &c->bl[1], c->db[1]);
}

/* slew limit, then asymmetric lag, on actuator a's output x */
static double output(drl_fxcore *c, int a, double x)
{
    if (!c->primed[a]) {
        c->y_slew[a] = c->y_asym[a] = x;
        c->primed[a] = 1;
        return x;
    }
    if (c->slew[a]) {
        double d = x - c->y_slew[a], up = c->up[a], dn = c->down[a];
        c->y_slew[a] += d > up ? up : (d < -dn ? -dn : d);
        x = c->y_slew[a];
    }
    if (c->asym[a]) {
        double g = x > c->y_asym[a] ? c->a_up[a] : c->a_down[a];
        c->y_asym[a] += g * (x - c->y_asym[a]);
        x = c->y_asym[a];
    }
    return x;
}

void drl_fx_actuators(drl_fxcore *c, drl_drill *d, double feed_cmd,
                      double rpm_cmd, double *w, double *n)
{
    *w = output(c, 0, c->k[0] * drl_act_step(&d->feed, feed_cmd));
    *n = output(c, 1, c->k[1] * drl_act_step(&d->rot, rpm_cmd));
}

void drl_fx_plantcfg(const drl_fxcore *c, drl_plantcfg *pc)
{
    if (c->droop_set) pc->droop = c->droop;
}

double drl_fx_penetration(const drl_fxcore *c, double depth)
{
    double f = 1;
    if (c->wear > 0) f *= exp(-c->wear * fabs(depth - c->d_first));
    if (depth >= c->band_top && depth < c->band_bottom) f *= c->band_f;
    return f;
}

/* ------------------------------------------------ the per-step engine */

void drl_fx_delay_split(double tau, double plant_dt, long *whole, double *frac)
{
    double steps = tau / plant_dt, w = floor(steps);
    if (steps - w > 1 - 1e-9) w += 1;
    double f = steps - w;
    *whole = (long)w;
    *frac = f < 1e-9 ? 0 : f;
}

drl_status drl_fxstate_init(drl_fxstate *s, const drl_fx *fx, int nfx,
                            double feed_gain, double rot_gain, double plant_dt,
                            drl_err *err)
{
    drl_status st = drl_fxcore_init(&s->c, fx, nfx, feed_gain, rot_gain,
                                    plant_dt, err);
    if (st) return st;
    s->nlines = 0;
    for (int col = 0; col < DRL_NCOLS; col++) {
        double tau = s->c.delay[col];
        if (!(tau > 0)) continue;
        double steps = tau / plant_dt;
        if (steps > DRL_FX_DELAY_STEPS)
            return drl_err_set(err, DRL_EINVAL, "delay on %s: %g s is more "
                               "than a sensor delay line holds, %d plant steps "
                               "(%g s at this plant step of %g s)",
                               drl_col_names[col], tau, DRL_FX_DELAY_STEPS,
                               DRL_FX_DELAY_STEPS * plant_dt, plant_dt);
        int i = s->nlines++;
        s->line_col[i] = col;
        drl_fx_delay_split(tau, plant_dt, &s->line_whole[i], &s->line_frac[i]);
    }
    for (int a = 0; a < 2; a++) {
        double tau = s->c.cdelay[a];
        s->cline_whole[a] = 0;
        s->cline_frac[a] = 0;
        if (!(tau > 0)) continue;
        if (tau / plant_dt > DRL_FX_DELAY_STEPS)
            return drl_err_set(err, DRL_EINVAL, "command_delay on %s: %g s is "
                               "more than a delay line holds, %d plant steps "
                               "(%g s at this plant step of %g s)",
                               a ? "rpm_cmd" : "feed_cmd", tau,
                               DRL_FX_DELAY_STEPS, DRL_FX_DELAY_STEPS * plant_dt,
                               plant_dt);
        drl_fx_delay_split(tau, plant_dt, &s->cline_whole[a], &s->cline_frac[a]);
    }
    drl_fxstate_reset(s, 0, 0, 0);
    return DRL_OK;
}

void drl_fxstate_reset(drl_fxstate *s, double feed_cmd, double rpm_cmd,
                       double depth)
{
    drl_fxcore_reset(&s->c, feed_cmd, rpm_cmd, depth);
    drl_plantcache_reset(&s->pc);
    s->primed = 0;
    s->head = 0;
    s->cprimed = 0;
    s->chead = 0;
}

/* the commands through their delay lines, in place: before the first
 * command the line holds it */
static void delay_commands(drl_fxstate *fx, double *u)
{
    if (!(fx->c.cdelay[0] > 0) && !(fx->c.cdelay[1] > 0)) return;
    const unsigned mask = DRL_FX_RING - 1;
    fx->chead = (fx->chead + 1) & mask;
    for (int a = 0; a < 2; a++) {
        float *ln = fx->cline[a];
        if (!fx->cprimed)
            for (unsigned j = 0; j < DRL_FX_RING; j++) ln[j] = (float)u[a];
        ln[fx->chead] = (float)u[a];
        if (!(fx->c.cdelay[a] > 0)) continue;
        unsigned w = (unsigned)fx->cline_whole[a];
        double ya = ln[(fx->chead - w) & mask], fr = fx->cline_frac[a];
        u[a] = fr > 0 ? (1 - fr) * ya + fr * ln[(fx->chead - w - 1u) & mask] : ya;
    }
    fx->cprimed = 1;
}

void drl_plant_advance_fx(drl_drill *d, const drl_strata *st, drl_fxstate *fx,
                          double feed_cmd, double rpm_cmd, double dt,
                          drl_plantsig *s)
{
    s->feed_cmd = feed_cmd;
    s->rpm_cmd = rpm_cmd;
    double w, n, u[2] = {feed_cmd, rpm_cmd};
    delay_commands(fx, u);
    feed_cmd = u[0];
    rpm_cmd = u[1];
    drl_fx_command(&fx->c, &feed_cmd, &rpm_cmd);
    drl_fx_actuators(&fx->c, d, feed_cmd, rpm_cmd, &w, &n);
    s->layer = drl_strata_find(st, s->depth, s->layer);
    drl_plantcfg pc = d->cfg;
    drl_fx_plantcfg(&fx->c, &pc);
    drl_plant_eval_c(&pc, &st->rock[s->layer], w, n, s, &fx->pc);
    double f = drl_fx_penetration(&fx->c, s->depth);
    s->rop *= f;
    s->rn *= f;
    s->mse = drl_mse(&pc, w, s->rpm, s->prot, s->rop);
    s->depth += s->rop * dt / 3600.0;
}

void drl_fx_sense(drl_fxstate *fx, const drl_plantsig *s, double *row)
{
    const drl_fxcore *c = &fx->c;
    row[C_DEPTH] = drl_fx_reading(c, C_DEPTH, s->depth);
    row[C_FEED_CMD] = drl_fx_reading(c, C_FEED_CMD, s->feed_cmd);
    row[C_FEED] = drl_fx_reading(c, C_FEED, s->feed);
    row[C_RPM_CMD] = drl_fx_reading(c, C_RPM_CMD, s->rpm_cmd);
    row[C_RPM] = drl_fx_reading(c, C_RPM, s->rpm);
    row[C_ROP] = drl_fx_reading(c, C_ROP, s->rop);
    row[C_PROT] = drl_fx_reading(c, C_PROT, s->prot);
    row[C_RN] = drl_fx_reading(c, C_RN, s->rn);
    row[C_MSE] = drl_fx_reading(c, C_MSE, s->mse);
    if (!fx->nlines) return;
    const unsigned mask = DRL_FX_RING - 1;
    fx->head = (fx->head + 1) & mask;
    for (int i = 0; i < fx->nlines; i++) {
        float *ln = fx->line[i];
        int col = fx->line_col[i];
        float y = (float)row[col];
        if (!fx->primed)
            for (unsigned j = 0; j < DRL_FX_RING; j++) ln[j] = y;
        ln[fx->head] = y;
        double ya = ln[(fx->head - (unsigned)fx->line_whole[i]) & mask];
        double fr = fx->line_frac[i];
        if (fr > 0) {
            double yb = ln[(fx->head - (unsigned)fx->line_whole[i] - 1u) & mask];
            row[col] = (1 - fr) * ya + fr * yb;
        } else {
            row[col] = ya;
        }
    }
    fx->primed = 1;
}
