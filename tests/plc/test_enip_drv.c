/* test_enip_drv.c - drl's EtherNet/IP driver (the core's drl_drv_enip and
 * the client under it) against a real `drl plc --proto enip` on
 * 127.0.0.1: Logix tags through Unconnected Send and direct, PCCC files,
 * fresh data by the heartbeat, the set-points and the enable echoed, the
 * on_change policy (counted by the PLC's WriteCount), error replies kept
 * apart from lost connections (an unknown tag, an unknown file, a type
 * mismatch, a read-only tag), a wrong session handle, a refused connect
 * and the PLC killed.  Bounded: about 2 s. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "field/drl_field.h"
#include "plc_spawn.h"

/* drl plc --proto enip --enip-port PORT --duration 60: 0 when it listens */
static int spawn_enip(const char *drl, int port, pid_t *pid, FILE **out, char *line,
                      size_t n)
{
    char ps[16];
    snprintf(ps, sizeof ps, "%d", port);
    int pfd[2];
    line[0] = 0;
    if (pipe(pfd)) return -1;
    *pid = fork();
    if (*pid == 0) {
        dup2(pfd[1], 1);
        close(pfd[0]);
        execl(drl, drl, "plc", "--proto", "enip", "--enip-port", ps, "--duration",
              "60", (char *)NULL);
        _exit(127);
    }
    close(pfd[1]);
    *out = fdopen(pfd[0], "r");
    if (*out && fgets(line, (int)n, *out) && strstr(line, "listening on 127.0.0.1:") &&
        strstr(line, "EtherNet/IP"))
        return 0;
    kill(*pid, SIGKILL);
    waitpid(*pid, NULL, 0);
    return -1;
}

static drl_eip_point tag(int sig, const char *name, drl_eip_type t, double scale)
{
    drl_eip_point p;
    memset(&p, 0, sizeof p);
    p.signal = sig;
    snprintf(p.tag, sizeof p.tag, "%s", name);
    p.type = t;
    p.bit = -1;
    p.scale = scale;
    return p;
}

static drl_eip_point file(int sig, char f, int fnum, int elem, int bit, double scale)
{
    drl_eip_point p;
    memset(&p, 0, sizeof p);
    p.signal = sig;
    p.file = f;
    p.type = f == 'F' ? DRL_EIP_REAL : f == 'B' ? DRL_EIP_BOOL : DRL_EIP_INT;
    p.fnum = fnum;
    p.elem = elem;
    p.bit = bit;
    p.scale = scale;
    return p;
}

static void cfg_base(drl_eip_cfg *c, int port, int slot, int pccc)
{
    memset(c, 0, sizeof *c);
    snprintf(c->host, sizeof c->host, "127.0.0.1");
    c->port = port;
    c->slot = slot;
    c->timeout = 0.5;
    c->keepalive = 10;
    c->pccc = pccc;
}

/* one tag's raw value through a client of its own (a second session) */
static double peek(drl_enip *c, const char *name, drl_eip_type t)
{
    double v = NAN;
    drl_err e;
    const char *nm[1] = {name};
    if (drl_enip_read_tags(c, 1, nm, &t, &v, drl_mono() + 1, &e)) return NAN;
    return v;
}

/* a tag's value once it is within tol of want (the echoes follow the
 * plant's next step: up to 2 s on a loaded machine); the last read */
static double settle(drl_enip *c, const char *name, drl_eip_type t, double want,
                     double tol)
{
    double w0 = wall_s(), v;
    while (!(fabs((v = peek(c, name, t)) - want) <= tol) && wall_s() - w0 < 2) nap(0.01);
    return v;
}

/* reads until the heartbeat moves (up to 2 s on a loaded machine) */
static drl_status read_fresh(drl_drv *d, double *s, int *fresh, drl_err *e)
{
    double w0 = wall_s();
    drl_status st;
    do {
        nap(0.03);
        st = d->ops->read(d, 0.02, s, fresh, e);
    } while (st == DRL_OK && *fresh == 0 && wall_s() - w0 < 2);
    if (wall_s() - w0 > 0.2) printf("note: fresh after %.2f s (a loaded machine)\n",
                                    wall_s() - w0);
    return st;
}

int main(void)
{
    const char *drl = getenv("DRL") ? getenv("DRL") : "build/drl";
    int port = 23100 + (int)(getpid() % 800);
    pid_t pid;
    FILE *out;
    char line[256], b[200];
    if (spawn_enip(drl, port, &pid, &out, line, sizeof line)) {
        printf("FAIL: plc did not start: %s\n", line);
        return 1;
    }
    drl_err e;
    drl_enip peer;
    drl_enip_init(&peer);
    check("peer_opens_a_session", drl_enip_open(&peer, "127.0.0.1", port, -1, 1.0, &e)
          == DRL_OK && peer.session != 0, e.msg);

    /* ---- Logix tags, routed to slot 0 */
    drl_eip_cfg c;
    cfg_base(&c, port, 0, 0);
    c.read[c.nread++] = tag(1, "Depth", DRL_EIP_REAL, 1);
    c.read[c.nread++] = tag(7, "Prot", DRL_EIP_REAL, 1);
    c.read[c.nread++] = tag(8, "Rn", DRL_EIP_REAL, 1);
    c.read[c.nread++] = tag(3, "FeedPsi", DRL_EIP_INT, 1); /* feed, rounded */
    c.read[c.nread++] = tag(5, "RpmX10", DRL_EIP_INT, 0.1);
    c.read[c.nread++] = tag(DRL_MB_HEARTBEAT, "Heartbeat", DRL_EIP_DINT, 1);
    c.read[c.nread++] = tag(DRL_MB_READY, "ready", DRL_EIP_BOOL, 1); /* any case */
    c.write[c.nwrite++] = tag(2, "FeedSp", DRL_EIP_REAL, 1);
    c.write[c.nwrite++] = tag(4, "RpmSpX10", DRL_EIP_INT, 0.1);
    c.write[c.nwrite++] = tag(DRL_MB_ENABLE, "Enable", DRL_EIP_BOOL, 1);
    drl_drv d;
    drl_drv_enip m;
    check("driver_init", drl_drv_enip_init(&d, &m, &c, &e) == DRL_OK, e.msg);
    check("driver_opens", d.ops->open(&d, &e) == DRL_OK, e.msg);
    double s[DRL_NCOLS];
    int fresh = -1;
    drl_status st = d.ops->read(&d, 0, s, &fresh, &e);
    check("first_read_after_connect_is_not_fresh", st == DRL_OK && fresh == 0, e.msg);
    st = read_fresh(&d, s, &fresh, &e);
    check("next_read_is_fresh_and_live", st == DRL_OK && fresh == DRL_FRESH_LIVE, e.msg);
    snprintf(b, sizeof b, "depth %g prot %g rn %g feed %g rpm %g", s[1], s[7], s[8],
             s[3], s[5]);
    /* an idle drill: no set-point yet, the bit at 0.1 ft on the bench */
    check("tags_read_as_numbers", fabs(s[1] - 0.1) < 1e-6 && s[7] > 100 && s[8] >= 0 &&
          s[3] >= 0 && s[5] >= 0, b);
    /* two reads back to back, inside the PLC's 10 ms: the second finds the
     * heartbeat still (a pair straddling a tick is tried again) */
    int stale = 0, k;
    for (k = 0; k < 5 && !stale; k++) {
        d.ops->read(&d, 0.04, s, &fresh, &e);
        st = d.ops->read(&d, 0.06, s, &fresh, &e);
        stale = st == DRL_OK && fresh == 0;
    }
    check("a_read_with_the_heartbeat_still_is_stale", stale, e.msg);

    /* the set-points and the enable, echoed by the PLC */
    double w0 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    for (int i = 0; i < 3; i++) st = d.ops->write(&d, 0.1 + 0.02 * i, 1234.5, 77.7, 1, &e);
    check("writes_go_through", st == DRL_OK, e.msg);
    double w1 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    snprintf(b, sizeof b, "%g writes", w1 - w0);
    check("every_period_writes_each_point_each_time", w1 - w0 == 9, b);
    double fe = settle(&peer, "FeedSpEcho", DRL_EIP_REAL, 1234.5, 0);
    snprintf(b, sizeof b, "FeedSpEcho %g", fe);
    check("feed_set_point_echoed", fe == 1234.5, b);
    double rpm = settle(&peer, "RpmSpEcho", DRL_EIP_REAL, 77.7, 0.051);
    snprintf(b, sizeof b, "RpmSpEcho %g", rpm);
    check("scaled_int_rpm_set_point_echoed", fabs(rpm - 77.7) < 0.051, b);
    check("enable_set_in_control", peek(&peer, "Enable", DRL_EIP_BOOL) == 1, NULL);
    check("status_says_enabled", settle(&peer, "Status", DRL_EIP_INT, 3, 0) == 3, NULL);
    d.ops->write(&d, 0.2, 1234.5, 77.7, 0, &e);
    check("enable_cleared_under_the_safe_action", peek(&peer, "Enable", DRL_EIP_BOOL) == 0,
          NULL);

    /* on change: the same commands are not sent again until keepalive */
    drl_drv d2;
    drl_drv_enip m2;
    c.on_change = 1;
    c.keepalive = 0.5;
    drl_drv_enip_init(&d2, &m2, &c, &e);
    d2.ops->open(&d2, &e);
    double n0 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    for (int i = 0; i < 5; i++) d2.ops->write(&d2, 0.02 * i, 800, 90, 1, &e);
    double n1 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    d2.ops->write(&d2, 0.1, 810, 90, 1, &e);
    double n2 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    d2.ops->write(&d2, 0.7, 810, 90, 1, &e);
    double n3 = peek(&peer, "WriteCount", DRL_EIP_DINT);
    snprintf(b, sizeof b, "%g, %g, %g writes", n1 - n0, n2 - n1, n3 - n2);
    check("on_change_writes_once_then_on_change_and_keepalive",
          n1 - n0 == 3 && n2 - n1 == 3 && n3 - n2 == 3, b);
    d2.ops->close(&d2);
    c.on_change = 0;

    /* direct, and routed to another slot: the same tags */
    for (int slot = -1; slot <= 3; slot += 4) {
        drl_drv d3;
        drl_drv_enip m3;
        c.slot = slot;
        drl_drv_enip_init(&d3, &m3, &c, &e);
        st = d3.ops->open(&d3, &e);
        if (!st) st = d3.ops->read(&d3, 0, s, &fresh, &e);
        check(slot < 0 ? "route_none_reads_direct" : "slot_3_routes_too",
              st == DRL_OK && s[7] > 100, e.msg);
        d3.ops->close(&d3);
    }
    c.slot = 0;

    /* ---- PCCC files */
    drl_eip_cfg cf;
    cfg_base(&cf, port, -1, 1);
    cf.read[cf.nread++] = file(1, 'F', 8, 1, -1, 1);
    cf.read[cf.nread++] = file(7, 'F', 8, 4, -1, 1);
    cf.read[cf.nread++] = file(8, 'F', 8, 6, -1, 1);
    cf.read[cf.nread++] = file(3, 'N', 7, 2, -1, 1);    /* feed psi */
    cf.read[cf.nread++] = file(5, 'N', 7, 3, -1, 0.1);  /* rpm x 10 */
    cf.read[cf.nread++] = file(DRL_MB_HEARTBEAT, 'N', 7, 0, -1, 1);
    cf.read[cf.nread++] = file(DRL_MB_READY, 'B', 3, 0, 1, 1);
    cf.write[cf.nwrite++] = file(2, 'F', 8, 10, -1, 1);
    cf.write[cf.nwrite++] = file(4, 'N', 7, 11, -1, 0.1);
    cf.write[cf.nwrite++] = file(DRL_MB_ENABLE, 'B', 3, 0, 0, 1);
    drl_drv df;
    drl_drv_enip mf;
    check("pccc_driver_init", drl_drv_enip_init(&df, &mf, &cf, &e) == DRL_OK, e.msg);
    check("pccc_driver_opens", df.ops->open(&df, &e) == DRL_OK, e.msg);
    df.ops->read(&df, 0, s, &fresh, &e);
    st = read_fresh(&df, s, &fresh, &e);
    check("pccc_heartbeat_moves", st == DRL_OK && fresh == DRL_FRESH_LIVE, e.msg);
    snprintf(b, sizeof b, "prot %g rn %g feed %g rpm %g", s[7], s[8], s[3], s[5]);
    check("files_read_as_numbers", fabs(s[1] - 0.1) < 0.01 && s[7] > 100 && s[8] >= 0 &&
          s[3] >= 0 && s[5] >= 0, b);
    st = df.ops->write(&df, 0.1, 1500, 66.6, 1, &e);
    check("pccc_writes_go_through", st == DRL_OK, e.msg);
    snprintf(b, sizeof b, "FeedSp %g", peek(&peer, "FeedSp", DRL_EIP_REAL));
    check("f8_10_is_the_feed_set_point", peek(&peer, "FeedSp", DRL_EIP_REAL) == 1500, b);
    rpm = peek(&peer, "RpmSp", DRL_EIP_REAL);
    snprintf(b, sizeof b, "RpmSp %g", rpm);
    check("n7_11_replaces_the_rpm_set_point", fabs(rpm - 66.6) < 0.051, b);
    check("b3_0_0_is_enable", peek(&peer, "Enable", DRL_EIP_BOOL) == 1, NULL);
    settle(&peer, "FeedSpEcho", DRL_EIP_REAL, 1500, 0);
    double echo[9];
    st = drl_enip_pccc_read(&peer, 'F', 8, 0, 9, echo, drl_mono() + 1, &e);
    check("f8_7_echoes_the_feed_set_point", st == DRL_OK && echo[7] == 1500, e.msg);
    df.ops->write(&df, 0.2, 1500, 66.6, 0, &e);
    check("b3_0_0_cleared_under_the_safe_action", peek(&peer, "Enable", DRL_EIP_BOOL) == 0,
          NULL);

    /* ---- error replies: a bad reading, the link kept */
    const char *nm[1] = {"NoSuchTag"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double v;
    st = drl_enip_read_tags(&peer, 1, nm, ty, &v, drl_mono() + 1, &e);
    check("unknown_tag_is_an_error_reply", st == DRL_EPARSE && peer.fd >= 0 &&
          strstr(e.msg, "NoSuchTag"), e.msg);
    st = drl_enip_write_tag(&peer, "FeedSp", DRL_EIP_DINT, 5, drl_mono() + 1, &e);
    check("type_mismatch_is_an_error_reply", st == DRL_EPARSE && peer.fd >= 0 &&
          strstr(e.msg, "0x2107"), e.msg);
    st = drl_enip_write_tag(&peer, "Depth", DRL_EIP_REAL, 5, drl_mono() + 1, &e);
    check("read_only_tag_is_an_error_reply", st == DRL_EPARSE && peer.fd >= 0, e.msg);
    st = drl_enip_pccc_read(&peer, 'N', 9, 0, 1, &v, drl_mono() + 1, &e);
    check("unknown_file_is_an_error_reply", st == DRL_EPARSE && peer.fd >= 0 &&
          strstr(e.msg, "STS"), e.msg);
    /* a tag read as another type than it is: the reply is not trusted */
    ty[0] = DRL_EIP_DINT;
    nm[0] = "Prot";
    st = drl_enip_read_tags(&peer, 1, nm, ty, &v, drl_mono() + 1, &e);
    check("type_code_other_than_declared_is_a_lost_link", st == DRL_EIO && peer.fd < 0,
          e.msg);
    check("peer_reopens", drl_enip_open(&peer, "127.0.0.1", port, -1, 1.0, &e) == DRL_OK,
          e.msg);
    check("the_link_still_answers", peek(&peer, "Prot", DRL_EIP_REAL) > 100, NULL);

    /* a wrong session handle: the server says so and closes */
    m.ep.session ^= 0x5A5A5A5A;
    st = d.ops->read(&d, 0.3, s, &fresh, &e);
    check("wrong_session_handle_is_a_lost_connection", st == DRL_EIO && !m.connected &&
          strstr(e.msg, "session"), e.msg);
    check("driver_reconnects", d.ops->open(&d, &e) == DRL_OK &&
          d.ops->read(&d, 0.4, s, &fresh, &e) == DRL_OK, e.msg);

    /* nobody on the port: refused at once */
    drl_eip_cfg cr = c;
    cr.port = port + 1;
    drl_drv d4;
    drl_drv_enip m4;
    drl_drv_enip_init(&d4, &m4, &cr, &e);
    check("refused_connect_is_io", d4.ops->open(&d4, &e) == DRL_EIO, e.msg);

    /* the PLC killed: the next read is a lost connection */
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    st = d.ops->read(&d, 1, s, &fresh, &e);
    check("killed_plc_is_a_lost_connection", st == DRL_EIO && !m.connected, e.msg);
    d.ops->close(&d);
    df.ops->close(&df);
    drl_enip_close(&peer);
    fclose(out);
    printf("enip drv: %d passed, %d failed\n", passed, failed);
    return failed != 0;
}
