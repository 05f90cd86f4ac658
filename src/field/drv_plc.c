/* drv_plc.c - the policy the PLC drivers share (see drv_plc.h): how a
 * point's value is read and the heartbeat judged, when commands go out. */
#include <math.h>

#include "field/drv_plc.h"

_Static_assert(DRL_MB_MAXPT <= DRL_PLC_MAXPT && DRL_EIP_MAXPT <= DRL_PLC_MAXPT,
               "a driver's write points fit drl_plc_state");

void drl_plc_connected(drl_plc_state *s)
{
    s->have_beat = 0;
    s->wrote = 0;
}

void drl_plc_init(drl_plc_state *s)
{
    for (int i = 0; i < DRL_PLC_MAXPT; i++) s->last_w[i] = NAN;
}

void drl_plc_read_init(drl_plc_read *r)
{
    r->beat_seen = 0;
    r->ready = 1;
    r->beat = 0;
}

void drl_plc_point(drl_plc_read *r, int signal, double v, double *sens)
{
    if (signal == DRL_MB_HEARTBEAT) {
        r->beat_seen = 1;
        r->beat = isfinite(v) ? (unsigned)(long long)v : 0;
    } else if (signal == DRL_MB_READY) {
        r->ready = v != 0;
    } else if (signal >= 0 && signal < DRL_NCOLS) {
        sens[signal] = v;
    }
}

int drl_plc_fresh(drl_plc_state *s, const drl_plc_read *r)
{
    int fresh = DRL_FRESH_READ;
    if (r->beat_seen) {
        /* live: the PLC's heartbeat moved since the last read (the first
         * read after a connect only finds where it stands) */
        fresh = s->have_beat && r->beat != s->heartbeat ? DRL_FRESH_LIVE : 0;
        s->heartbeat = r->beat;
        s->have_beat = 1;
    }
    return r->ready ? fresh : 0;
}

double drl_plc_command(int signal, double feed, double rpm, int in_control)
{
    return signal == 2 ? feed : signal == 4 ? rpm
         : signal == DRL_MB_ENABLE ? in_control : NAN;
}

int drl_plc_due(const drl_plc_state *s, const double *v, int n, int on_change,
                double keepalive, double t)
{
    int same = s->wrote;
    for (int i = 0; i < n; i++)
        if (v[i] != s->last_w[i]) same = 0;
    return !(on_change && same && t - s->t_w < keepalive);
}

void drl_plc_wrote(drl_plc_state *s, double t)
{
    s->t_w = t;
    s->wrote = 1;
}
