/* test_drv.c - drl's Modbus driver (the core's drl_drv_modbus) against a
 * real drl plc process on 127.0.0.1: fresh data by the heartbeat, float
 * and scaled integer points agreeing, the set-points arriving, the
 * on_change write policy (counted by the PLC), the enable coil and the
 * ready input, an exception reply kept apart from a lost connection, a
 * refused connect, and the PLC killed.  Bounded: about 2 s. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <modbus/modbus.h>

#include "field/drl_field.h"
#include "plc_spawn.h"


static drl_mb_point pt(int sig, drl_mb_table tab, int addr, drl_mb_type t,
                       double scale)
{
    drl_mb_point p = {sig, tab, addr, t, DRL_MB_ABCD, scale, 0};
    return p;
}

static void cfg_base(drl_mb_cfg *c, int port)
{
    memset(c, 0, sizeof *c);
    snprintf(c->host, sizeof c->host, "127.0.0.1");
    c->port = port;
    c->unit = 1;
    c->timeout = 0.5;
    c->keepalive = 10;
}

static int counter(modbus_t *m)
{
    uint16_t r;
    return modbus_read_input_registers(m, 26, 1, &r) == 1 ? r : -1;
}

int main(void)
{
    const char *drl = getenv("DRL") ? getenv("DRL") : "build/drl";
    int port = 25000 + (int)(getpid() % 20000);
    pid_t pid;
    FILE *out;
    char line[256];
    if (plc_spawn(drl, port, "1", "60", &pid, &out, line, sizeof line)) {
        printf("FAIL: plc did not start: %s\n", line);
        return 1;
    }
    modbus_t *peer = modbus_new_tcp("127.0.0.1", port);
    modbus_set_response_timeout(peer, 1, 0);
    check("peer_connects", modbus_connect(peer) == 0, NULL);

    drl_mb_cfg c;
    cfg_base(&c, port);
    /* depth and prot twice: float32 and the scaled uint16 copies */
    c.read[c.nread++] = pt(1, DRL_MB_INPUT, 2, DRL_MB_F32, 1);
    c.read[c.nread++] = pt(7, DRL_MB_INPUT, 8, DRL_MB_F32, 1);
    c.read[c.nread++] = pt(6, DRL_MB_INPUT, 23, DRL_MB_U16, 0.01); /* depth x 100, as rop */
    c.read[c.nread++] = pt(3, DRL_MB_INPUT, 22, DRL_MB_U16, 1);    /* prot copy, as feed */
    c.read[c.nread++] = pt(DRL_MB_HEARTBEAT, DRL_MB_INPUT, 18, DRL_MB_U16, 1);
    c.read[c.nread++] = pt(DRL_MB_READY, DRL_MB_DISCRETE, 0, DRL_MB_U16, 1);
    c.write[c.nwrite++] = pt(2, DRL_MB_HOLDING, 0, DRL_MB_F32, 1);
    c.write[c.nwrite++] = pt(4, DRL_MB_HOLDING, 2, DRL_MB_F32, 1);
    c.write[c.nwrite++] = pt(DRL_MB_ENABLE, DRL_MB_COIL, 0, DRL_MB_U16, 1);
    drl_drv d;
    drl_drv_modbus m;
    drl_err e;
    check("driver_init", drl_drv_modbus_init(&d, &m, &c, &e) == DRL_OK, e.msg);
    check("driver_opens", d.ops->open(&d, &e) == DRL_OK, e.msg);
    double s[DRL_NCOLS];
    int fresh = -1;
    drl_status st = d.ops->read(&d, 0, s, &fresh, &e);
    check("first_read_after_connect_is_not_fresh", st == DRL_OK && fresh == 0, e.msg);
    /* three plant periods (6 ms of wall time): the heartbeat moves; a
     * loaded machine may not have run them yet: up to 2 s more, said */
    double w0 = wall_s();
    nap(0.03);
    st = d.ops->read(&d, 0.02, s, &fresh, &e);
    while (st == DRL_OK && fresh == 0 && wall_s() - w0 < 2) {
        nap(0.03);
        st = d.ops->read(&d, 0.02, s, &fresh, &e);
    }
    if (wall_s() - w0 > 0.1)
        printf("note: next_read_is_fresh_and_live: after %.2f s (a loaded machine)\n",
               wall_s() - w0);
    check("next_read_is_fresh_and_live", st == DRL_OK && fresh == DRL_FRESH_LIVE, e.msg);
    char b[160];
    snprintf(b, sizeof b, "depth %g / %g, prot %g / %g", s[1], s[6], s[7], s[3]);
    check("float_and_scaled_points_agree", fabs(s[1] - 0.1) < 1e-6 &&
          fabs(s[6] - s[1]) < 0.006 && fabs(s[3] - s[7]) <= 0.5 && s[7] > 300, b);
    /* two reads back to back (well inside the PLC's 10 ms period): the
     * second finds the heartbeat where it was; a pair that straddles a
     * tick is tried again */
    int stale = 0, k;
    for (k = 0; k < 5 && !stale; k++) {
        d.ops->read(&d, 0.04, s, &fresh, &e);
        st = d.ops->read(&d, 0.06, s, &fresh, &e);
        stale = st == DRL_OK && fresh == 0;
    }
    if (k > 1) printf("note: a_read_with_the_heartbeat_still_is_stale: %d pairs tried\n", k);
    check("a_read_with_the_heartbeat_still_is_stale", stale, e.msg);

    /* every period: each write sends its three points */
    int n0 = counter(peer);
    for (int i = 0; i < 3; i++) d.ops->write(&d, 0.1 + i * 0.02, 1000, 100, 1, &e);
    int n1 = counter(peer);
    snprintf(b, sizeof b, "%d requests", n1 - n0);
    check("every_period_writes_each_time", n1 - n0 == 9, b);
    uint16_t h[4];
    modbus_read_registers(peer, 0, 4, h);
    uint32_t u = ((uint32_t)h[0] << 16) | h[1];
    float f;
    memcpy(&f, &u, sizeof f);
    check("feed_set_point_arrives", f == 1000, NULL);
    uint8_t coil = 9;
    modbus_read_bits(peer, 0, 1, &coil);
    check("enable_coil_set_in_control", coil == 1, NULL);
    d.ops->write(&d, 0.2, 1000, 100, 0, &e);
    modbus_read_bits(peer, 0, 1, &coil);
    check("enable_coil_cleared_under_the_safe_action", coil == 0, NULL);

    /* on change: the same commands are not sent again until keepalive */
    drl_drv d2;
    drl_drv_modbus m2;
    c.on_change = 1;
    c.keepalive = 0.5;
    drl_drv_modbus_init(&d2, &m2, &c, &e);
    d2.ops->open(&d2, &e);
    n0 = counter(peer);
    for (int i = 0; i < 5; i++) d2.ops->write(&d2, 0.02 * i, 800, 90, 1, &e);
    n1 = counter(peer);
    d2.ops->write(&d2, 0.1, 810, 90, 1, &e); /* a change */
    int n2 = counter(peer);
    d2.ops->write(&d2, 0.7, 810, 90, 1, &e); /* the keepalive */
    int n3 = counter(peer);
    snprintf(b, sizeof b, "%d, %d, %d requests", n1 - n0, n2 - n1, n3 - n2);
    check("on_change_writes_once_then_on_change_and_keepalive",
          n1 - n0 == 3 && n2 - n1 == 3 && n3 - n2 == 3, b);
    d2.ops->close(&d2);

    /* an exception reply is the map's fault: no reconnect */
    drl_mb_cfg cb;
    cfg_base(&cb, port);
    cb.read[cb.nread++] = pt(7, DRL_MB_INPUT, 100, DRL_MB_F32, 1);
    drl_drv d3;
    drl_drv_modbus m3;
    drl_drv_modbus_init(&d3, &m3, &cb, &e);
    d3.ops->open(&d3, &e);
    st = d3.ops->read(&d3, 0, s, &fresh, &e);
    check("exception_reply_is_a_bad_reading", st == DRL_EPARSE &&
          strstr(e.msg, "illegal data address") && m3.connected, e.msg);
    d3.ops->close(&d3);

    /* nobody on the port: refused at once */
    drl_mb_cfg cr;
    cfg_base(&cr, port + 1);
    cr.read[cr.nread++] = pt(7, DRL_MB_INPUT, 8, DRL_MB_F32, 1);
    drl_drv d4;
    drl_drv_modbus m4;
    drl_drv_modbus_init(&d4, &m4, &cr, &e);
    check("refused_connect_is_io", d4.ops->open(&d4, &e) == DRL_EIO, e.msg);

    /* the PLC killed: the next read is a lost connection */
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    st = d.ops->read(&d, 1, s, &fresh, &e);
    check("killed_plc_is_a_lost_connection", st == DRL_EIO && !m.connected, e.msg);
    d.ops->close(&d);
    modbus_close(peer);
    modbus_free(peer);
    fclose(out);
    printf("drv: %d passed, %d failed\n", passed, failed);
    return failed != 0;
}
