/* act.c - actuators: one model, or the thesis' switched up/down pair */
#include <math.h>
#include <string.h>

#include "drl.h"

static int max_na(const drl_act *a)
{
    return a->up.na > a->down.na ? a->up.na : a->down.na;
}

drl_status drl_act_init_single(drl_act *a, const drl_tf *m, drl_err *err)
{
    memset(a, 0, sizeof *a);
    a->kind = DRL_ACT_SINGLE;
    a->up = a->down = *m;
    drl_status st = drl_lti_init(&a->m_up, m, err);
    if (st) return st;
    a->div = 1;
    drl_act_reset(a, 0.0);
    return DRL_OK;
}

drl_status drl_act_init_switched(drl_act *a, drl_act_kind kind,
                                 const drl_tf *up, const drl_tf *down,
                                 double deadband, drl_err *err)
{
    if (kind != DRL_ACT_THESIS && kind != DRL_ACT_BUMPLESS)
        return drl_err_set(err, DRL_EINVAL,
                           "actuator: switching must be thesis or bumpless");
    if (!(deadband >= 0) || !isfinite(deadband))
        return drl_err_set(err, DRL_EINVAL,
                           "actuator: deadband must be zero or positive, got %g",
                           deadband);
    if (fabs(up->ts - down->ts) > 1e-12 * up->ts)
        return drl_err_set(err, DRL_EINVAL,
                           "actuator: increase and decrease models need one "
                           "sample time (%g s and %g s)", up->ts, down->ts);
    memset(a, 0, sizeof *a);
    a->kind = kind;
    a->up = *up;
    a->down = *down;
    a->deadband = deadband;
    a->zero_picks_up = 1;
    drl_status st = drl_lti_init(&a->m_up, up, err);
    if (!st) st = drl_lti_init(&a->m_down, down, err);
    if (st) return st;
    a->div = 1;
    drl_act_reset(a, 0.0);
    return DRL_OK;
}

drl_status drl_act_set_rate(drl_act *a, double plant_dt, drl_err *err)
{
    double r = a->up.ts / plant_dt;
    long d = lround(r);
    if (d < 1 || fabs(r - (double)d) > 1e-6 * r)
        return drl_err_set(err, DRL_EINVAL,
                           "actuator: model sample time %g s is not a whole "
                           "multiple of the plant step %g s", a->up.ts,
                           plant_dt);
    a->div = (int)d;
    a->phase = 0;
    return DRL_OK;
}

static int pick_up(const drl_act *a, double u, double y)
{
    double alpha = u - y;
    if (fabs(alpha) < a->deadband) alpha = 0.0; /* switching_dynamics.m */
    if (alpha > 0) return 1;
    if (alpha < 0) return 0;
    return a->zero_picks_up;
}

void drl_act_reset(drl_act *a, double u0)
{
    drl_lti_reset(&a->m_up, u0);
    a->y = a->m_up.out;
    a->using_up = 1;
    a->phase = 0;
    if (a->kind == DRL_ACT_SINGLE) return;
    drl_lti_reset(&a->m_down, u0);
    if (!pick_up(a, u0, a->y)) {
        a->using_up = 0;
        a->y = a->m_down.out;
        if (a->kind == DRL_ACT_BUMPLESS)
            drl_hist_fill(&a->m_up.h, u0, a->y);
    }
}

void drl_act_reset_to(drl_act *a, double u_in, double y0)
{
    drl_hist_fill(&a->m_up.h, u_in, y0);
    a->m_up.out = a->y = y0;
    a->using_up = 1;
    a->phase = 0;
    if (a->kind == DRL_ACT_SINGLE) return;
    drl_hist_fill(&a->m_down.h, u_in, y0);
    a->m_down.out = y0;
    a->using_up = pick_up(a, u_in, y0);
}

double drl_act_step(drl_act *a, double u)
{
    if (a->phase) {                   /* zero-order hold between samples */
        if (++a->phase == a->div) a->phase = 0;
        return a->y;
    }
    if (a->div > 1) a->phase = 1;
    switch (a->kind) {
    case DRL_ACT_SINGLE:
        a->y = drl_lti_step(&a->m_up, u);
        break;
    case DRL_ACT_THESIS: {
        /* both models always run; alpha uses the previous output, which
         * breaks the algebraic loop the Simulink diagram would have */
        a->using_up = pick_up(a, u, a->y);
        double yu = drl_lti_step(&a->m_up, u);
        double yd = drl_lti_step(&a->m_down, u);
        a->y = a->using_up ? yu : yd;
        break;
    }
    case DRL_ACT_BUMPLESS:
        a->using_up = pick_up(a, u, a->y);
        a->y = drl_hist_step(&a->m_up.h, a->using_up ? &a->up : &a->down, u,
                             max_na(a));
        break;
    }
    return a->y;
}
