/*
 * drl_field.h - the interlocks that stand between a controller and a real
 * drill: whatever the controller computes, the command written is inside
 * its hard limits and slew limits, and stale, missing or implausible
 * sensor data turns into the safe action until the data is good again and
 * the run is re-armed.
 *
 * Rules, as in drl.h: no globals, no printing; the guard is a plain
 * struct the caller owns, and its step never allocates or fails.
 */
#ifndef DRL_FIELD_H
#define DRL_FIELD_H

#include "drl.h"

/* a command's hard limits and slew limit (units per second; 0: none) */
typedef struct {
    double lo, hi;
    double rate;
} drl_cmd_limit;

/* a sensor's checks: its plausible range, its largest plausible rate of
 * change (0: none), and how long it may read the same value before it
 * counts as frozen (0: never) */
typedef struct {
    int signal;        /* a drl_row column: prot, rn, feed, rpm, ... */
    double lo, hi;
    double max_rate;   /* units per second */
    double frozen;     /* s */
} drl_sensor_check;

typedef enum {
    DRL_SAFE_RAMP,     /* feed down to zero at ramp_rate; rpm held (default) */
    DRL_SAFE_HOLD,     /* both commands held where they were */
    DRL_SAFE_RETRACT   /* feed to retract_feed at once (within its slew) */
} drl_safe_kind;

#define DRL_GUARD_MAXSENS 8
typedef struct {
    drl_cmd_limit feed, rpm;
    int nsens;
    drl_sensor_check sens[DRL_GUARD_MAXSENS];
    double watchdog;       /* s without fresh sensor data: the safe action */
    drl_safe_kind safe;
    double ramp_rate;      /* psi/s, for DRL_SAFE_RAMP */
    double retract_feed;   /* psi, for DRL_SAFE_RETRACT */
} drl_guard_cfg;

typedef enum {
    DRL_EV_NONE = 0,
    DRL_EV_CLAMP = 1,      /* a command was clamped into its limits */
    DRL_EV_SLEW = 2,       /* a command was slew-limited */
    DRL_EV_WATCHDOG = 4,   /* no fresh data within the watchdog period */
    DRL_EV_NAN = 8,        /* a sensor read NaN or infinite */
    DRL_EV_RANGE = 16,     /* a sensor left its range */
    DRL_EV_FROZEN = 32,    /* a sensor stopped changing */
    DRL_EV_RATE = 64,      /* a sensor changed faster than it can */
    DRL_EV_SAFE = 128      /* the safe action took over (this step) */
} drl_guard_event;

typedef struct {
    drl_guard_cfg c;
    int primed;
    int safe;              /* the safe action is in force */
    int why;               /* the events that tripped it */
    int why_sensor;        /* the sensor's index, or -1 */
    double t_trip;
    double t_fresh;        /* when data was last fresh */
    double feed, rpm;      /* the commands last written */
    double t_last;         /* the last step's time */
    double last[DRL_GUARD_MAXSENS], t_changed[DRL_GUARD_MAXSENS];
    double t_prev_sens;
} drl_guard;

drl_status drl_guard_init(drl_guard *g, const drl_guard_cfg *c, drl_err *err);
/* One period at time t (s): the sensors (values by drl_row column, as a
 * drl_row's doubles), whether they are fresh, and the controller's
 * commands; writes the commands to send into *feed and *rpm and returns
 * the events of this step (a bit set of drl_guard_event). */
int drl_guard_step(drl_guard *g, double t, const double *sensors, int fresh,
                   double feed_cmd, double rpm_cmd, double *feed, double *rpm);
/* Back to control after a trip: only when the sensors are fresh and pass
 * every check now; returns 1 when re-armed. */
int drl_guard_rearm(drl_guard *g, double t, const double *sensors, int fresh);
/* "watchdog", "sensor prot NaN", ... for the event log */
const char *drl_guard_event_name(int ev);

#endif
