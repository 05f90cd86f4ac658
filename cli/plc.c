/* plc.c - drl plc: a virtual drill behind a Modbus TCP server.  The plant
 * (the P&H 120A of the thesis on the Table 10 bench, or a model a script
 * declares: plc_model.c) runs in real time, or
 * faster; its sensors are published in input registers, its feed and rpm
 * set-points are taken from holding registers.  It is the peer a field
 * script is commissioned against before it meets a drill.  The program's
 * side: it prints and exits; the plant is the core library's.
 *
 * Register map (word order ABCD, big-endian words as Modbus sends them):
 *   input registers (function 4), float32 pairs:
 *     0 t (s)   2 depth (ft)   4 feed (psi)   6 rpm   8 prot (psi)
 *     10 rop (ft/hr)   12 rn (in/rev)   14 feed set-point echo (psi)
 *     16 rpm set-point echo (rpm)
 *   input registers, uint16:
 *     18 heartbeat (one more every plant period, wrapping)
 *     19 status: bit 0 running, bit 1 coil 0
 *     20 feed psi   21 rpm x 10   22 prot psi   23 depth x 100 ft
 *     24 rop x 10 ft/hr   25 rn x 1000 in/rev
 *     26 write requests received (wrapping)
 *   coil 0: a controller in charge (written by its enable output),
 *     mirrored in status bit 1; discrete input 0: ready (1 while running)
 *   holding registers (functions 3, 6, 16):
 *     0 feed set-point (float32, psi)   2 rpm set-point (float32, rpm)
 *     4 feed set-point (uint16 psi)     5 rpm set-point x 10 (uint16)
 *       (a write to 4 or 5 replaces the float set-point)
 *
 * Clients: up to PLC_MAXCLIENT at once, each socket non-blocking under one
 * poll(), so no client can hold up another or the plant.  A client's bytes
 * gather in its own buffer and a request is answered only once its whole
 * frame (by the MBAP header's length) is in; the replies are built here,
 * not by modbus_reply, which sleeps half a second on some malformed
 * requests and writes a reply once, whole or not, to a socket that may be
 * full.  A frame that is not Modbus TCP (protocol id not 0, a length past
 * 260 bytes) closes its client, as does a frame or a reply stuck for
 * PLC_STALL s.
 *
 * With --proto enip (or both), EtherNet/IP clients are served in the same
 * loop from the same plant (cli/plc_enip.c, docs/enip.md): their frames
 * gather and wait the same way, up to PLC_ENIP_FRAME bytes.
 */
#define _GNU_SOURCE /* ppoll: a time-out finer than a millisecond */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/resource.h>
#include <linux/sockios.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <modbus/modbus.h>

#include "field/drl_field.h"
#include "thesis/drl_thesis.h"
#include "plc.h"
#include "plc_model.h"

#define NIN 27
#define NHOLD 6
#define PLC_MAXCLIENT 4096
#define PLC_RESERVE 16  /* descriptors kept for stdio, the listener, a spare */
#define PLC_ADU 260     /* the longest Modbus TCP frame */
#define PLC_OUT (4 * PLC_ENIP_FRAME)
#define PLC_STALL 10.0  /* s a frame may take to arrive, a reply to leave */
#define PLC_NLISTEN 2   /* poll's first entries: the Modbus and EtherNet/IP listeners */

/* float32 in two registers, word order ABCD (the high word first), by
 * the core's Modbus packing (libmodbus 3.1.6's float helpers swap bytes
 * wrongly on little endian machines) */
static const drl_mb_point f32 = {0, DRL_MB_INPUT, 0, DRL_MB_F32, DRL_MB_ABCD, 1, 0};

static void f32_set(double v, uint16_t *r)
{
    /* a value a float cannot hold is stored as the nearest it can */
    (void)drl_mb_encode(&f32, v, r);
}

static double f32_get(const uint16_t *r) { return drl_mb_decode(&f32, r); }

static volatile sig_atomic_t plc_stop;
static void on_term(int sig)
{
    (void)sig;
    plc_stop = 1;
}

static uint16_t u16(double x)
{
    return x <= 0 ? 0 : x >= 65535 ? 65535 : (uint16_t)lround(x);
}

/* the signals a fault may name, and their float register pair (index) */
static const struct { const char *name; int idx; } fsig[] = {
    {"depth", 1}, {"feed", 2}, {"rpm", 3}, {"prot", 4}, {"rop", 5}, {"rn", 6}};

int plc_parse_fault(plc_opts *o, const char *s)
{
    static const char *const kinds[] = {"nan", "range", "freeze", "garbage"};
    if (o->nfault >= 8) return -1;
    const char *at = strchr(s, '@');
    if (!at) return -1;
    int kind = -1, sig = -1;
    for (int k = 0; k < 4; k++) {
        size_t n = strlen(kinds[k]);
        if (!strncmp(s, kinds[k], n) && (s[n] == ':' || s + n == at)) {
            kind = k;
            if (s[n] == ':') {
                const char *nm = s + n + 1;
                for (size_t j = 0; j < sizeof fsig / sizeof fsig[0]; j++)
                    if (strlen(fsig[j].name) == (size_t)(at - nm) &&
                        !strncmp(nm, fsig[j].name, (size_t)(at - nm)))
                        sig = fsig[j].idx;
            }
        }
    }
    if (kind < 0 || (kind == PLC_GARBAGE) != (sig < 0)) return -1;
    char *end;
    double t = strtod(at + 1, &end);
    if (*end || !(t >= 0) || !isfinite(t)) return -1;
    o->fault[o->nfault].kind = kind;
    o->fault[o->nfault].sig = sig;
    o->fault[o->nfault].at = t;
    o->nfault++;
    return 0;
}

static void publish(modbus_mapping_t *mb, double t, const drl_plantsig *s,
                    double fset, double rset, unsigned beat, const plc_opts *o,
                    double *frozen, uint64_t *rng)
{
    uint16_t *r = mb->tab_input_registers;
    double v[9] = {t, s->depth, s->feed, s->rpm, s->prot, s->rop, s->rn, fset, rset};
    int garbage = 0;
    for (int i = 0; i < o->nfault; i++) {
        int k = o->fault[i].sig;
        if (t < o->fault[i].at) {
            if (k >= 0) frozen[k] = v[k];
            continue;
        }
        switch (o->fault[i].kind) {
        case PLC_NAN: v[k] = NAN; break;
        case PLC_RANGE: v[k] = 1e6; break;
        case PLC_FREEZE: v[k] = frozen[k]; break;
        default: garbage = 1; break;
        }
    }
    for (int i = 0; i < 9; i++) f32_set(v[i], r + 2 * i);
    r[18] = (uint16_t)beat;
    r[19] = (uint16_t)(1 | (mb->tab_bits[0] ? 2 : 0));
    r[20] = isnan(v[2]) ? 65535 : u16(v[2]);
    r[21] = isnan(v[3]) ? 65535 : u16(10 * v[3]);
    r[22] = isnan(v[4]) ? 65535 : u16(v[4]);
    r[23] = isnan(v[1]) ? 65535 : u16(100 * v[1]);
    r[24] = isnan(v[5]) ? 65535 : u16(10 * v[5]);
    r[25] = isnan(v[6]) ? 65535 : u16(1000 * v[6]);
    if (garbage) /* noise in every register but the heartbeat: it must
                  * look alive to be a garbage test, not a watchdog one */
        for (int i = 0; i < 26; i++) {
            if (i == 18) continue;
            *rng = *rng * 6364136223846793005ULL + 1442695040888963407ULL;
            r[i] = (uint16_t)(*rng >> 48);
        }
}

/* holding registers lo to hi - 1 written: a uint16 set-point among them
 * replaces its float */
static void copy_u16(uint16_t *h, int lo, int hi)
{
    if (lo <= 4 && hi > 4) f32_set(h[4], h + 0);
    if (lo <= 5 && hi > 5) f32_set(h[5] / 10.0, h + 2);
}

/* one Modbus request, a whole frame q of n bytes (MBAP header, unit id,
 * PDU), answered into r as libmodbus' modbus_reply would, from the same
 * map; the reply's length (at most PLC_ADU) */
static int answer(modbus_mapping_t *mb, const uint8_t *q, int n, uint8_t *r)
{
    const uint8_t *p = q + 7; /* the PDU: function code, then its data */
    int np = n - 7, fn = p[0], k = 0, ex = 0;
    int a = np >= 3 ? (p[1] << 8) | p[2] : 0;
    int nb = np >= 5 ? (p[3] << 8) | p[4] : 0;
    uint8_t *o = r + 7;
    uint16_t *h = mb->tab_registers;
    /* writes received, for checking a client's write policy */
    if (fn == 5 || fn == 6 || fn == 15 || fn == 16 || fn == 22 || fn == 23)
        mb->tab_input_registers[26]++;
    switch (fn) {
    case 1:
    case 2: {
        const uint8_t *bits = fn == 1 ? mb->tab_bits : mb->tab_input_bits;
        if (np != 5 || nb < 1 || nb > MODBUS_MAX_READ_BITS) ex = 3;
        else if (a + nb > (fn == 1 ? mb->nb_bits : mb->nb_input_bits)) ex = 2;
        else {
            int nbyte = (nb + 7) / 8;
            o[k++] = (uint8_t)fn;
            o[k++] = (uint8_t)nbyte;
            memset(o + k, 0, (size_t)nbyte);
            for (int i = 0; i < nb; i++)
                if (bits[a + i]) o[k + i / 8] |= (uint8_t)(1 << (i % 8));
            k += nbyte;
        }
        break;
    }
    case 3:
    case 4: {
        const uint16_t *reg = fn == 3 ? h : mb->tab_input_registers;
        if (np != 5 || nb < 1 || nb > MODBUS_MAX_READ_REGISTERS) ex = 3;
        else if (a + nb > (fn == 3 ? mb->nb_registers : mb->nb_input_registers)) ex = 2;
        else {
            o[k++] = (uint8_t)fn;
            o[k++] = (uint8_t)(2 * nb);
            for (int i = 0; i < nb; i++) {
                o[k++] = (uint8_t)(reg[a + i] >> 8);
                o[k++] = (uint8_t)reg[a + i];
            }
        }
        break;
    }
    case 5:
        if (np != 5) ex = 3;
        else if (a >= mb->nb_bits) ex = 2;
        else if (nb != 0xFF00 && nb != 0) ex = 3;
        else {
            mb->tab_bits[a] = nb ? 1 : 0;
            memcpy(o, p, 5);
            k = 5;
        }
        break;
    case 6:
        if (np != 5) ex = 3;
        else if (a >= mb->nb_registers) ex = 2;
        else {
            h[a] = (uint16_t)nb;
            copy_u16(h, a, a + 1);
            memcpy(o, p, 5);
            k = 5;
        }
        break;
    case 15:
        if (np < 6 || np != 6 + p[5] || nb < 1 || nb > MODBUS_MAX_WRITE_BITS ||
            p[5] != (nb + 7) / 8)
            ex = 3;
        else if (a + nb > mb->nb_bits) ex = 2;
        else {
            for (int i = 0; i < nb; i++) mb->tab_bits[a + i] = (p[6 + i / 8] >> (i % 8)) & 1;
            memcpy(o, p, 5);
            k = 5;
        }
        break;
    case 16:
        if (np < 6 || np != 6 + p[5] || nb < 1 || nb > MODBUS_MAX_WRITE_REGISTERS ||
            p[5] != 2 * nb)
            ex = 3;
        else if (a + nb > mb->nb_registers) ex = 2;
        else {
            for (int i = 0; i < nb; i++) h[a + i] = (uint16_t)((p[6 + 2 * i] << 8) | p[7 + 2 * i]);
            copy_u16(h, a, a + nb);
            memcpy(o, p, 5);
            k = 5;
        }
        break;
    case 22: /* mask write: (value AND and) OR (or AND NOT and) */
        if (np != 7) ex = 3;
        else if (a >= mb->nb_registers) ex = 2;
        else {
            unsigned keep = (unsigned)nb, set = (unsigned)((p[5] << 8) | p[6]);
            h[a] = (uint16_t)((h[a] & keep) | (set & ~keep));
            copy_u16(h, a, a + 1);
            memcpy(o, p, 7);
            k = 7;
        }
        break;
    case 23: { /* write, then read */
        int aw = np >= 7 ? (p[5] << 8) | p[6] : 0, nw = np >= 9 ? (p[7] << 8) | p[8] : 0;
        if (np < 10 || np != 10 + p[9] || nb < 1 || nb > MODBUS_MAX_WR_READ_REGISTERS ||
            nw < 1 || nw > MODBUS_MAX_WR_WRITE_REGISTERS || p[9] != 2 * nw)
            ex = 3;
        else if (a + nb > mb->nb_registers || aw + nw > mb->nb_registers) ex = 2;
        else {
            for (int i = 0; i < nw; i++)
                h[aw + i] = (uint16_t)((p[10 + 2 * i] << 8) | p[11 + 2 * i]);
            copy_u16(h, aw, aw + nw);
            o[k++] = (uint8_t)fn;
            o[k++] = (uint8_t)(2 * nb);
            for (int i = 0; i < nb; i++) {
                o[k++] = (uint8_t)(h[a + i] >> 8);
                o[k++] = (uint8_t)h[a + i];
            }
        }
        break;
    }
    default:
        ex = 1;
    }
    if (ex) {
        o[0] = (uint8_t)(fn | 0x80);
        o[1] = (uint8_t)ex;
        k = 2;
    }
    memcpy(r, q, 2); /* the transaction id */
    r[2] = r[3] = 0;
    r[4] = (uint8_t)((k + 1) >> 8);
    r[5] = (uint8_t)(k + 1);
    r[6] = q[6]; /* the unit id */
    return 7 + k;
}

/* a client: its partial request and its replies not yet sent */
typedef struct {
    int fd, nin, nout;
    int proto;        /* PLC_MODBUS or PLC_ENIP */
    double tin, tout; /* when the partial frame began; when the client
                         last had every reply (in our queue and in the
                         kernel's) taken: one that lets them back up is
                         dropped, whatever the buffers hold */
    plc_enip_sess es;
    uint8_t in[PLC_ENIP_FRAME];
    uint8_t out[PLC_OUT];
} plc_client;

/* a client's longest frame, and the room its replies may take */
static int in_cap(const plc_client *c) { return c->proto == PLC_ENIP ? PLC_ENIP_FRAME : PLC_ADU; }
static int out_cap(const plc_client *c) { return c->proto == PLC_ENIP ? PLC_OUT : 4 * PLC_ADU; }

/* sends what it can of c's replies; -1 when the connection is gone */
static int flush_out(plc_client *c)
{
    while (c->nout > 0) {
        ssize_t w = send(c->fd, c->out, (size_t)c->nout, MSG_NOSIGNAL);
        if (w < 0) {
            if (errno == EINTR) continue;
            return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -1;
        }
        memmove(c->out, c->out + w, (size_t)(c->nout - w));
        c->nout -= (int)w;
    }
    return 0;
}

/* answers every whole frame in c's buffer that its reply room allows;
 * -1 when the client is to be closed (not Modbus TCP) */
static int serve_frames(plc_client *c, modbus_mapping_t *mb, double now)
{
    while (c->nin >= 6) {
        int proto = (c->in[2] << 8) | c->in[3], len = (c->in[4] << 8) | c->in[5];
        if (proto != 0 || len < 2 || 6 + len > PLC_ADU) return -1;
        if (c->nin < 6 + len || out_cap(c) - c->nout < PLC_ADU) return 0;
        c->nout += answer(mb, c->in, 6 + len, c->out + c->nout);
        c->nin -= 6 + len;
        memmove(c->in, c->in + 6 + len, (size_t)c->nin);
        c->tin = now;
    }
    return 0;
}

/* the whole frames in c's buffer, by its protocol: 0, -1 to close it */
static int frames(plc_client *c, modbus_mapping_t *mb, plc_enip *en, double now)
{
    if (c->proto != PLC_ENIP) return serve_frames(c, mb, now);
    int had = c->nin, rc = plc_enip_serve(en, &c->es, c->in, &c->nin, c->out, &c->nout,
                                          out_cap(c));
    if (c->nin != had) c->tin = now;
    return rc < 0 ? -1 : 0;
}

/* a readable or writable client, or one due a check: 0, or -1 to close it */
static int serve(plc_client *c, short rev, modbus_mapping_t *mb, plc_enip *en, double now)
{
    if (rev & (POLLERR | POLLHUP | POLLNVAL)) return -1;
    int eof = 0;
    if (c->es.closing && (rev & POLLIN)) { /* what it sends now is dropped */
        uint8_t sink[256];
        ssize_t r = recv(c->fd, sink, sizeof sink, 0);
        if (r == 0 || (r < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR))
            return -1;
    } else if ((rev & POLLIN) && c->nin < in_cap(c)) {
        ssize_t r = recv(c->fd, c->in + c->nin, (size_t)(in_cap(c) - c->nin), 0);
        if (r > 0) {
            if (c->nin == 0) c->tin = now;
            c->nin += (int)r;
        } else if (r == 0) eof = 1;
        else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
    if (frames(c, mb, en, now) || flush_out(c)) return -1;
    /* the room a send made may let a waiting frame through */
    if (frames(c, mb, en, now) || flush_out(c)) return -1;
    if (eof) return -1;
    if (c->es.closing) {
        /* its last reply out, the write side is shut, and the client's
         * close awaited a moment (closing with its bytes unread would
         * reset the connection and could lose that reply) */
        if (c->nout > 0) return now - c->tin > PLC_STALL ? -1 : 0;
        if (c->es.closing == 1) {
            shutdown(c->fd, SHUT_WR);
            c->es.closing = 2;
            c->tin = now;
        }
        return now - c->tin > 1.0 ? -1 : 0;
    }
    if (c->nin > 0 && now - c->tin > PLC_STALL) return -1;
    /* replies not yet taken: ours, or the kernel's not yet acknowledged
     * (a kernel buffer can hold megabytes for a client that never reads) */
    int unsent = 0;
    if (c->nout == 0 && ioctl(c->fd, SIOCOUTQ, &unsent) < 0) unsent = 0;
    if (c->nout == 0 && unsent == 0) c->tout = now;
    else if (now - c->tout > PLC_STALL) return -1;
    return 0;
}

/* what to wait for on c: more of a request while a reply has room, and
 * room for its replies */
static short wanted(const plc_client *c)
{
    short ev = 0;
    int room = c->proto == PLC_ENIP ? PLC_ENIP_FRAME : PLC_ADU;
    if (c->es.closing || (c->nin < in_cap(c) && out_cap(c) - c->nout >= room)) ev |= POLLIN;
    if (c->nout > 0) ev |= POLLOUT;
    return ev;
}

/* how many clients the descriptors allow, the soft limit raised toward
 * the hard one when it is short */
static int client_bound(void)
{
    struct rlimit rl;
    const rlim_t want = PLC_MAXCLIENT + PLC_RESERVE;
    if (getrlimit(RLIMIT_NOFILE, &rl)) return 1;
    if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < want) {
        struct rlimit up = rl;
        up.rlim_cur = rl.rlim_max != RLIM_INFINITY && rl.rlim_max < want ? rl.rlim_max : want;
        if (!setrlimit(RLIMIT_NOFILE, &up)) rl = up;
    }
    if (rl.rlim_cur == RLIM_INFINITY || rl.rlim_cur >= want) return PLC_MAXCLIENT;
    return rl.rlim_cur > 2 * PLC_RESERVE ? (int)(rl.rlim_cur - PLC_RESERVE) : 1;
}

static int set_nonblock(int fd)
{
    int fl = fcntl(fd, F_GETFL);
    return fl < 0 ? -1 : fcntl(fd, F_SETFL, fl | O_NONBLOCK);
}

/* takes the waiting connections (a bounded batch, so that a flood cannot
 * starve the plant): past the bound, or with no descriptor left, each is
 * accepted and closed at once */
static void take_clients(int server, int proto, plc_client *cl, struct pollfd *pf, int *ncl,
                         int max, int *spare, double now)
{
    for (int k = 0; k < 256; k++) {
        int fd = accept(server, NULL, NULL);
        if (fd < 0) {
            if ((errno == EMFILE || errno == ENFILE) && *spare >= 0) {
                /* the spare descriptor lets the refusal happen rather than
                 * the listener stay readable for ever */
                close(*spare);
                fd = accept(server, NULL, NULL);
                if (fd >= 0) close(fd);
                *spare = open("/dev/null", O_RDONLY | O_CLOEXEC);
                continue;
            }
            if (errno == EINTR || errno == ECONNABORTED) continue;
            return; /* EAGAIN: none left */
        }
        int one = 1;
        if (*ncl >= max || set_nonblock(fd) || fcntl(fd, F_SETFD, FD_CLOEXEC)) {
            close(fd);
            continue;
        }
        /* a reply goes out as it is made, not held for the last one's ack */
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        plc_client *c = &cl[*ncl];
        c->fd = fd;
        c->nin = c->nout = 0;
        c->proto = proto;
        memset(&c->es, 0, sizeof c->es);
        c->tin = c->tout = now;
        pf[*ncl + PLC_NLISTEN].fd = fd;
        pf[*ncl + PLC_NLISTEN].events = POLLIN;
        pf[*ncl + PLC_NLISTEN].revents = 0;
        (*ncl)++;
    }
}

int plc_main(const plc_opts *o)
{
    int prc;
    plc_plant *pl = plc_plant_open(o->file, o->model, o->stdlib, &prc);
    if (!pl) return prc;
    int max = client_bound();
    int proto = o->proto ? o->proto : PLC_MODBUS;
    int eport = o->enip_port ? o->enip_port : 44818;
    plc_client *cl = calloc((size_t)max, sizeof *cl);
    struct pollfd *pf = calloc((size_t)max + PLC_NLISTEN, sizeof *pf);
    plc_enip *en = malloc(sizeof *en);
    /* coil 0: a controller in charge (its enable output), mirrored in
     * status bit 1; discrete input 0: ready */
    modbus_mapping_t *mb = modbus_mapping_new(1, 1, NHOLD, NIN);
    if (mb) {
        mb->tab_bits[0] = 0;
        mb->tab_input_bits[0] = 1;
    }
    modbus_t *ctx = modbus_new_tcp(o->bind, o->port);
    if (!mb || !ctx || !cl || !pf || !en) {
        fprintf(stderr, "drl: plc: cannot set up Modbus TCP on %s:%d\n", o->bind, o->port);
        plc_plant_close(pl);
        free(cl);
        free(pf);
        free(en);
        if (mb) modbus_mapping_free(mb);
        if (ctx) modbus_free(ctx);
        return 70;
    }
    /* the listeners asked for: a burst of connections waits, not retries */
    int server = -1, eserver = -1, lport = o->port;
    if (proto & PLC_MODBUS) {
        server = modbus_tcp_listen(ctx, PLC_MAXCLIENT);
        if (server >= 0 && set_nonblock(server)) {
            close(server);
            server = -1;
        }
    }
    if (server >= 0 || !(proto & PLC_MODBUS)) {
        lport = eport;
        if (proto & PLC_ENIP) eserver = plc_enip_listen(o->bind, eport, PLC_MAXCLIENT);
    }
    if (((proto & PLC_MODBUS) && server < 0) || ((proto & PLC_ENIP) && eserver < 0)) {
        fprintf(stderr, "drl: plc: cannot listen on %s:%d: %s\n", o->bind, lport,
                modbus_strerror(errno));
        if (server >= 0) close(server);
        modbus_mapping_free(mb);
        modbus_free(ctx);
        plc_plant_close(pl);
        free(cl);
        free(pf);
        free(en);
        return 74;
    }
    plc_enip_init(en, mb->tab_input_registers, mb->tab_registers, mb->tab_bits,
                  mb->tab_input_bits, o->bind, eport);
    int spare = open("/dev/null", O_RDONLY | O_CLOEXEC);
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    plc_stop = 0;
    if (proto & PLC_MODBUS)
        printf("drl plc: listening on %s:%d (%s, %g x real time, up to %d clients)\n",
               o->bind, o->port, plc_plant_what(pl), o->speed, max);
    if (proto & PLC_ENIP)
        printf("drl plc: listening on %s:%d (EtherNet/IP: Logix tags and PCCC files, "
               "%s, %g x real time, up to %d clients)\n", o->bind, eport,
               plc_plant_what(pl), o->speed, max);
    fflush(stdout);

    drl_plantsig s;
    plc_plant_start(pl, &s);
    double fset = 0, rset = 0, t = 0;
    const double period = 0.01; /* plant time published each period, s */
    const int sub = 4;          /* 2.5 ms plant steps a period */
    unsigned beat = 0;
    double frozen[9] = {0};
    uint64_t rng = 12345;
    publish(mb, t, &s, fset, rset, beat, o, frozen, &rng);
    plc_enip_publish(en, beat);
    pf[0].fd = server; /* -1 (not asked for): poll passes it by */
    pf[0].events = POLLIN;
    pf[1].fd = eserver;
    pf[1].events = POLLIN;
    int ncl = 0;
    double t0 = drl_mono(), next = t0, sweep = t0;
    int rc = 0;
    while (!plc_stop) {
        double now = drl_mono();
        if (next < now - 1.0) next = now; /* fell far behind (stopped): no burst */
        /* every period due, whatever the clients did meanwhile */
        for (int k = 0; now >= next && k < 1000; k++) {
            if (o->duration > 0 && t >= o->duration) break;
            /* the set-points as the registers hold them */
            uint16_t *h = mb->tab_registers;
            fset = f32_get(h + 0);
            rset = f32_get(h + 2);
            if (!isfinite(fset) || fset < 0) fset = 0;
            if (!isfinite(rset) || rset < 0) rset = 0;
            for (int j = 0; j < sub; j++) {
                plc_plant_step(pl, fset, rset, 0.0025, &s);
                t += 0.0025;
            }
            beat++;
            publish(mb, t, &s, fset, rset, beat, o, frozen, &rng);
            plc_enip_publish(en, beat);
            next += period / o->speed;
        }
        if (o->duration > 0 && t >= o->duration) break;
        /* at a high speed, periods are taken a millisecond's worth at a
         * time rather than waking for each */
        double wait = next - drl_mono();
        if (wait < 0.001 && o->speed > 10) wait = 0.001;
        if (wait < 0) wait = 0;
        if (wait > 0.5) wait = 0.5;
        struct timespec ts = {(time_t)wait, (long)((wait - floor(wait)) * 1e9)};
        int n = ppoll(pf, (nfds_t)ncl + PLC_NLISTEN, &ts, NULL);
        if (n < 0) {
            if (errno == EINTR) continue;
            fprintf(stderr, "drl: plc: poll: %s\n", strerror(errno));
            rc = 74;
            break;
        }
        now = drl_mono();
        int check = now >= sweep;
        if (check) sweep = now + 0.5;
        /* from the end, so that the last moved into a closed one's place
         * has been seen */
        for (int i = ncl - 1; i >= 0 && (n > 0 || check); i--) {
            short rev = pf[i + PLC_NLISTEN].revents;
            if (!rev && !check) continue;
            if (rev) n--;
            if (serve(&cl[i], rev, mb, en, now)) {
                close(cl[i].fd);
                ncl--;
                cl[i] = cl[ncl];
                pf[i + PLC_NLISTEN] = pf[ncl + PLC_NLISTEN];
            } else
                pf[i + PLC_NLISTEN].events = wanted(&cl[i]);
        }
        if (pf[0].revents & POLLIN)
            take_clients(server, PLC_MODBUS, cl, pf, &ncl, max, &spare, now);
        if (pf[1].revents & POLLIN)
            take_clients(eserver, PLC_ENIP, cl, pf, &ncl, max, &spare, now);
    }
    printf("drl plc: stopped at t = %.2f s, depth %.3f ft\n", t, s.depth);
    for (int i = 0; i < ncl; i++) close(cl[i].fd);
    if (spare >= 0) close(spare);
    if (server >= 0) close(server);
    if (eserver >= 0) close(eserver);
    free(en);
    modbus_mapping_free(mb);
    modbus_free(ctx);
    free(cl);
    free(pf);
    plc_plant_close(pl);
    return rc;
}
