/* guard.c - the field interlocks: hard and slew limits on every command,
 * a watchdog on sensor freshness, sensor validation (NaN, range, frozen,
 * rate), and the safe action that holds until the data is good and the
 * run is re-armed */
#include <math.h>
#include <string.h>

#include "field/drl_field.h"

static drl_status lim_check(const drl_cmd_limit *l, const char *what, drl_err *err)
{
    if (!isfinite(l->lo) || !isfinite(l->hi) || !(l->lo <= l->hi))
        return drl_err_set(err, DRL_EINVAL, "guard: %s limits %g .. %g are not "
                           "an increasing finite range", what, l->lo, l->hi);
    if (!(l->rate >= 0) || !isfinite(l->rate))
        return drl_err_set(err, DRL_EINVAL, "guard: %s slew rate must be zero "
                           "(none) or positive", what);
    return DRL_OK;
}

drl_status drl_guard_init(drl_guard *g, const drl_guard_cfg *c, drl_err *err)
{
    memset(g, 0, sizeof *g);
    drl_status st;
    if ((st = lim_check(&c->feed, "feed", err)) || (st = lim_check(&c->rpm, "rpm", err)))
        return st;
    if (c->nsens < 0 || c->nsens > DRL_GUARD_MAXSENS)
        return drl_err_set(err, DRL_EINVAL, "guard: 0 to %d sensor checks",
                           DRL_GUARD_MAXSENS);
    for (int i = 0; i < c->nsens; i++) {
        const drl_sensor_check *s = &c->sens[i];
        if (s->signal < 0 || s->signal >= DRL_NCOLS)
            return drl_err_set(err, DRL_EINVAL, "guard: no signal %d", s->signal);
        if (!(s->lo <= s->hi) || !(s->max_rate >= 0) || !(s->frozen >= 0))
            return drl_err_set(err, DRL_EINVAL, "guard: sensor %s: its range must "
                               "increase, its rate and frozen time be zero or "
                               "positive", drl_col_names[s->signal]);
    }
    if (!(c->watchdog > 0) || !isfinite(c->watchdog))
        return drl_err_set(err, DRL_EINVAL, "guard: the watchdog period must be "
                           "positive");
    if (c->safe == DRL_SAFE_RAMP && !(c->ramp_rate > 0))
        return drl_err_set(err, DRL_EINVAL, "guard: the safe ramp needs a "
                           "positive rate");
    if (c->finite >> DRL_NCOLS)
        return drl_err_set(err, DRL_EINVAL, "guard: no signal %d to check",
                           DRL_NCOLS);
    g->c = *c;
    g->why_signal = -1;
    return DRL_OK;
}

/* the sensor checks at t; the first failing signal (a drl_row column)
 * into *which */
static int sensor_events(drl_guard *g, double t, const double *s, int fresh,
                         int *which, int update)
{
    int ev = 0;
    *which = -1;
    double dt = g->primed ? t - g->t_prev_sens : 0;
    for (int i = 0; i < g->c.nsens; i++) {
        const drl_sensor_check *c = &g->c.sens[i];
        double v = s[c->signal];
        int e = 0;
        if (!isfinite(v)) e = DRL_EV_NAN;
        else if (v < c->lo || v > c->hi) e = DRL_EV_RANGE;
        else if (g->primed && fresh && c->max_rate > 0 && dt > 0 &&
                 fabs(v - g->last[i]) / dt > c->max_rate)
            e = DRL_EV_RATE;
        else if (g->primed && c->frozen > 0 && v == g->last[i] &&
                 t - g->t_changed[i] > c->frozen)
            e = DRL_EV_FROZEN;
        if (update && fresh && isfinite(v)) {
            if (!g->primed || v != g->last[i]) g->t_changed[i] = t;
            g->last[i] = v;
        }
        if (e && *which < 0) *which = c->signal;
        ev |= e;
    }
    for (int col = 0; col < DRL_NCOLS; col++)
        if ((g->c.finite >> col & 1) && !isfinite(s[col])) {
            if (*which < 0) *which = col;
            ev |= DRL_EV_NAN;
        }
    if (update && fresh) g->t_prev_sens = t;
    return ev;
}

static double toward(double from, double to, double rate, double dt)
{
    if (!(rate > 0)) return to;
    double d = to - from, m = rate * dt;
    return d > m ? from + m : (d < -m ? from - m : to);
}

int drl_guard_step(drl_guard *g, double t, const double *sensors, int fresh,
                   double feed_cmd, double rpm_cmd, double *feed, double *rpm)
{
    const drl_guard_cfg *c = &g->c;
    int ev = 0, which = -1;
    double dt = g->primed ? t - g->t_last : 0;
    if (fresh) g->t_fresh = t;
    if (!g->primed) {
        g->t_fresh = t;
        g->feed = 0;
        g->rpm = 0;
    }
    int sev = sensor_events(g, t, sensors, fresh, &which, 1);
    /* an age of exactly the watchdog period is still within it */
    int stale = t - g->t_fresh > c->watchdog + 1e-9;
    if (stale) sev |= DRL_EV_WATCHDOG;
    g->primed = 1;
    g->t_last = t;
    if (sev && !g->safe) {
        g->safe = 1;
        g->why = sev;
        g->why_signal = which;
        g->t_trip = t;
        ev |= DRL_EV_SAFE;
    }
    ev |= sev;
    double f, r;
    if (g->safe) {
        switch (c->safe) {
        case DRL_SAFE_HOLD: f = g->feed; r = g->rpm; break;
        case DRL_SAFE_RETRACT: f = c->retract_feed; r = g->rpm; break;
        default: f = toward(g->feed, 0, c->ramp_rate, dt); r = g->rpm; break;
        }
    } else {
        /* a NaN command from a broken controller is no command: hold */
        f = isfinite(feed_cmd) ? feed_cmd : g->feed;
        r = isfinite(rpm_cmd) ? rpm_cmd : g->rpm;
    }
    double fc = f < c->feed.lo ? c->feed.lo : (f > c->feed.hi ? c->feed.hi : f);
    double rcl = r < c->rpm.lo ? c->rpm.lo : (r > c->rpm.hi ? c->rpm.hi : r);
    if (fc != f || rcl != r) ev |= DRL_EV_CLAMP;
    double fs = toward(g->feed, fc, c->feed.rate, dt);
    double rs = toward(g->rpm, rcl, c->rpm.rate, dt);
    if (fs != fc || rs != rcl) ev |= DRL_EV_SLEW;
    g->feed = fs;
    g->rpm = rs;
    *feed = fs;
    *rpm = rs;
    return ev;
}

void drl_guard_trip(drl_guard *g, double t, int why)
{
    if (g->safe) return;
    g->safe = 1;
    g->why = why;
    g->why_signal = -1;
    g->t_trip = t;
}

int drl_guard_good(drl_guard *g, double t, const double *sensors, int fresh)
{
    if (!fresh) return 0;
    int which;
    if (sensor_events(g, t, sensors, fresh, &which, 0)) return 0;
    for (int i = 0; i < g->c.nsens; i++)
        if (g->c.sens[i].frozen > 0 && g->t_changed[i] <= g->t_trip &&
            (g->why & DRL_EV_FROZEN))
            return 0;
    return 1;
}

int drl_guard_rearm(drl_guard *g, double t, const double *sensors, int fresh)
{
    if (!g->safe) return 1;
    if (!fresh) return 0;
    g->t_fresh = t;
    int which;
    /* the checks as of now, without touching the frozen timers: a frozen
     * sensor must have changed since the trip */
    int ev = sensor_events(g, t, sensors, fresh, &which, 0);
    if (ev) return 0;
    for (int i = 0; i < g->c.nsens; i++)
        if (g->c.sens[i].frozen > 0 && g->t_changed[i] <= g->t_trip &&
            (g->why & DRL_EV_FROZEN))
            return 0;
    g->safe = 0;
    g->why = 0;
    g->why_signal = -1;
    return 1;
}

const char *drl_guard_event_name(int ev)
{
    if (ev & DRL_EV_WATCHDOG) return "watchdog: no fresh sensor data";
    if (ev & DRL_EV_NAN) return "sensor NaN or infinite";
    if (ev & DRL_EV_RANGE) return "sensor out of range";
    if (ev & DRL_EV_FROZEN) return "sensor frozen";
    if (ev & DRL_EV_RATE) return "sensor rate implausible";
    if (ev & DRL_EV_SAFE) return "safe action";
    if (ev & DRL_EV_CLAMP) return "command clamped";
    if (ev & DRL_EV_SLEW) return "command slew-limited";
    return "none";
}
