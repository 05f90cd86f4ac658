/* drv_plc.h - what the PLC drivers (drv_modbus.c, drv_enip.c) share: the
 * meaning of a point's signal, the heartbeat's freshness, and when the
 * commands are written; inside src/field only. */
#ifndef DRL_FIELD_DRV_PLC_H
#define DRL_FIELD_DRV_PLC_H

#include "field/drl_field.h"

/* a period's read, point by point */
typedef struct {
    int beat_seen, ready;
    unsigned beat;
} drl_plc_read;

/* a new link: no heartbeat known, no command written */
void drl_plc_connected(drl_plc_state *s);
/* before any link: no command written (last_w NaN) */
void drl_plc_init(drl_plc_state *s);
/* the start of a period's read */
void drl_plc_read_init(drl_plc_read *r);
/* one point read: a sensor's value into sens, or the heartbeat or the
 * ready bit into r */
void drl_plc_point(drl_plc_read *r, int signal, double v, double *sens);
/* the read's freshness (DRL_FRESH_*), the heartbeat kept for the next */
int drl_plc_fresh(drl_plc_state *s, const drl_plc_read *r);
/* the command a write point of signal carries (NaN: none) */
double drl_plc_command(int signal, double feed, double rpm, int in_control);
/* whether the commands v[0..n) are to be written at t: always, unless
 * on_change and they are the last written and keepalive has not passed */
int drl_plc_due(const drl_plc_state *s, const double *v, int n, int on_change,
                double keepalive, double t);
/* the write at t went out whole (each point's last_w set as it went) */
void drl_plc_wrote(drl_plc_state *s, double t);

#endif
