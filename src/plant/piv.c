/* piv.c - the PIV controller of Eq. 21 with its anti-windup choices */
#include <math.h>
#include <string.h>

#include "drl.h"

void drl_pivcfg_default(drl_pivcfg *c)
{
    memset(c, 0, sizeof *c);
    c->k = 1.0;
    c->umin = -INFINITY;
    c->umax = INFINITY;
    c->imin = -INFINITY;
    c->imax = INFINITY;
    c->aw = DRL_AW_NONE;
    c->tt = 1.0;
    c->cond_band = INFINITY;
    c->ts = 0.01;
}

drl_status drl_piv_init(drl_piv *p, const drl_pivcfg *c, drl_err *err)
{
    const struct { const char *n; double v; } fin[] = {
        {"k", c->k}, {"kp", c->kp}, {"ki", c->ki}, {"kv", c->kv},
        {"tau", c->tau}, {"preload", c->preload}, {"ts", c->ts}};
    for (size_t i = 0; i < sizeof fin / sizeof fin[0]; i++)
        if (!isfinite(fin[i].v))
            return drl_err_set(err, DRL_EINVAL,
                               "piv: %s must be a finite number", fin[i].n);
    if (!(c->ts > 0))
        return drl_err_set(err, DRL_EINVAL,
                           "piv: controller period ts must be positive, got %g",
                           c->ts);
    if (c->tau < 0)
        return drl_err_set(err, DRL_EINVAL,
                           "piv: filter constant tau must not be negative");
    if (isnan(c->umin) || isnan(c->umax) || c->umin > c->umax)
        return drl_err_set(err, DRL_EINVAL,
                           "piv: output limits inverted (umin %g > umax %g)",
                           c->umin, c->umax);
    if (isnan(c->imin) || isnan(c->imax) || c->imin > c->imax)
        return drl_err_set(err, DRL_EINVAL,
                           "piv: integrator limits inverted (imin %g > imax %g)",
                           c->imin, c->imax);
    if (c->vmax < 0 || isnan(c->vmax))
        return drl_err_set(err, DRL_EINVAL,
                           "piv: derivative limit vmax must not be negative");
    if (c->aw == DRL_AW_BACKCALC && !(c->tt > 0))
        return drl_err_set(err, DRL_EINVAL,
                           "piv: back-calculation needs a tracking time tt > 0");
    if (c->aw == DRL_AW_CONDITIONAL && !(c->cond_band >= 0))
        return drl_err_set(err, DRL_EINVAL,
                           "piv: conditional integration needs cond_band >= 0");
    if (c->aw < DRL_AW_NONE || c->aw > DRL_AW_CONDITIONAL)
        return drl_err_set(err, DRL_EINVAL, "piv: unknown anti-windup choice");
    p->c = *c;
    p->a = c->tau > 0 ? exp(-c->ts / c->tau) : 0.0;
    drl_piv_reset(p);
    return DRL_OK;
}

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

void drl_piv_reset(drl_piv *p)
{
    p->i = clampd(p->c.preload, p->c.imin, p->c.imax);
    p->yf = 0;
    p->u = p->u_unsat = 0;
    p->primed = 0;
    p->tracking = 0;
}

/* velocity term: Kv times the rate of the filtered output, limited */
static double vterm(drl_piv *p, double y)
{
    double prev = p->yf;
    if (!p->primed) {
        p->yf = y;
        p->primed = 1;
        return 0.0;
    }
    p->yf = p->a * p->yf + (1.0 - p->a) * y;
    double d = p->c.kv * (p->yf - prev) / p->c.ts;
    if (p->c.vmax > 0) d = clampd(d, -p->c.vmax, p->c.vmax);
    return d;
}

double drl_piv_step(drl_piv *p, double r, double y)
{
    const drl_pivcfg *c = &p->c;
    double e = r - y;
    double dv = vterm(p, y);
    double pt = c->k * c->kp * e;
    double di = c->k * c->ki * e * (c->ki_per_sample ? 1.0 : c->ts);
    double inew = p->i + di;
    if (p->tracking) { /* bumpless transfer: this output is track_u */
        p->tracking = 0;
        p->i = clampd(p->track_u - pt + dv, c->imin, c->imax);
        p->u_unsat = pt + p->i - dv;
        p->u = clampd(p->u_unsat, c->umin, c->umax);
        return p->u;
    }
    switch (c->aw) {
    case DRL_AW_NONE:
        p->i = inew;
        break;
    case DRL_AW_CLAMP: {
        double ut = pt + inew - dv;
        /* the increment's sign, not e's: K or Ki may be negative */
        if (!((ut > c->umax && di > 0) || (ut < c->umin && di < 0)))
            p->i = inew;
        break;
    }
    case DRL_AW_BACKCALC: {
        double ut = pt + p->i - dv;
        p->i = inew + (clampd(ut, c->umin, c->umax) - ut) * c->ts / c->tt;
        break;
    }
    case DRL_AW_CONDITIONAL:
        if (fabs(e) <= c->cond_band) p->i = inew;
        break;
    }
    p->i = clampd(p->i, c->imin, c->imax);
    p->u_unsat = pt + p->i - dv;
    p->u = clampd(p->u_unsat, c->umin, c->umax);
    return p->u;
}

void drl_piv_track(drl_piv *p, double u_now)
{
    p->track_u = u_now;
    p->tracking = 1;
}
