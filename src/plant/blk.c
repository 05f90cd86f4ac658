/* blk.c - saturation, slew-rate limiter, deadband, transport delay */
#include <math.h>

#include "drl.h"

drl_status drl_sat_init(drl_sat *s, double lo, double hi, drl_err *err)
{
    if (isnan(lo) || isnan(hi))
        return drl_err_set(err, DRL_EINVAL, "saturation: limits must be numbers");
    if (lo > hi)
        return drl_err_set(err, DRL_EINVAL,
                           "saturation: lower limit %g is above upper limit %g",
                           lo, hi);
    s->lo = lo;
    s->hi = hi;
    return DRL_OK;
}

drl_status drl_slew_init(drl_slew *s, double up, double down, double dt,
                         drl_err *err)
{
    if (!(up > 0) || isnan(up))
        return drl_err_set(err, DRL_EINVAL,
                           "slew limiter: rising rate must be positive, got %g",
                           up);
    if (!(down > 0) || isnan(down))
        return drl_err_set(err, DRL_EINVAL,
                           "slew limiter: falling rate must be positive, got %g",
                           down);
    if (!(dt > 0) || !isfinite(dt))
        return drl_err_set(err, DRL_EINVAL,
                           "slew limiter: sample time must be positive, got %g",
                           dt);
    s->up = up;
    s->down = down;
    s->dt = dt;
    drl_slew_reset(s, 0.0);
    return DRL_OK;
}

void drl_slew_reset(drl_slew *s, double y0)
{
    s->y = y0;
    s->primed = 1;
}

double drl_slew_step(drl_slew *s, double x)
{
    double d = x - s->y, rise = s->up * s->dt, fall = s->down * s->dt;
    if (d > rise) d = rise;
    else if (d < -fall) d = -fall;
    s->y += d;
    return s->y;
}

drl_status drl_deadband_init(drl_deadband *d, double width, drl_db_kind kind,
                             drl_err *err)
{
    if (!(width >= 0) || !isfinite(width))
        return drl_err_set(err, DRL_EINVAL,
                           "deadband: width must be zero or positive, got %g",
                           width);
    if (kind != DRL_DB_ZERO && kind != DRL_DB_SHIFT)
        return drl_err_set(err, DRL_EINVAL, "deadband: unknown kind %d",
                           (int)kind);
    d->width = width;
    d->kind = kind;
    return DRL_OK;
}

double drl_deadband_step(const drl_deadband *d, double x)
{
    if (fabs(x) < d->width) return 0.0;
    if (d->kind == DRL_DB_ZERO) return x;
    return x > 0 ? x - d->width : x + d->width;
}

drl_status drl_delay_init(drl_delay *d, int samples, drl_err *err)
{
    if (samples < 0 || samples > DRL_DELAY_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "delay: must be 0 to %d samples, got %d",
                           DRL_DELAY_MAX, samples);
    d->n = samples;
    drl_delay_reset(d, 0.0);
    return DRL_OK;
}

void drl_delay_reset(drl_delay *d, double x0)
{
    for (int i = 0; i <= d->n; i++) d->buf[i] = x0;
    d->pos = 0;
}

/* y[k] = x[k - n] exactly */
double drl_delay_step(drl_delay *d, double x)
{
    if (d->n == 0) return x;
    double y = d->buf[d->pos];
    d->buf[d->pos] = x;
    if (++d->pos == d->n) d->pos = 0;
    return y;
}
