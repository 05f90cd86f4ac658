/* mbtcp.c - a Modbus TCP client on plain sockets, for field runs.
 *
 * Written here rather than taken from libmodbus because a field run must
 * be able to trust every reply it acts on, and bound the time it waits:
 * - each reply is checked against its request before a byte of it is
 *   used: the MBAP transaction id, protocol id 0, a length that fits the
 *   function, the unit id, the function code, the byte count, the echo of
 *   a write (libmodbus 3.1.6 checks neither the unit id nor, through an
 *   && for an ||, the protocol id of a TCP reply);
 * - a transaction has one deadline for its whole reply, so a server that
 *   drips its reply a byte at a time cannot hold the controller past it
 *   (libmodbus restarts a byte time-out at every byte);
 * - a reply that does not match, bytes nobody asked for, a time-out or a
 *   reset all close the connection: the stream can no longer be trusted,
 *   and the next transaction starts on a new one;
 * - but a read the caller cuts short (a field run's watchdog) leaves its
 *   reply owed on a link that stands: the next transaction takes in
 *   exactly that reply, by the request's own deadline, before its own.
 *
 * Frame (Modbus Messaging on TCP/IP, V1.0b), all fields big-endian:
 *   MBAP: transaction id (2), protocol id (2, 0 for Modbus), length (2:
 *         the bytes that follow, unit id included), unit id (1)
 *   PDU:  function code (1), data (at most 252 bytes)
 *   read (1 coils, 2 discrete inputs, 3 holding, 4 input registers):
 *         request  fc, address (2), quantity (2)
 *         reply    fc, byte count (1), the values (registers big-endian;
 *                  bits packed from the low bit of the first byte)
 *   write single coil (5): request fc, address, 0xFF00 or 0x0000;
 *                  reply: the same echoed
 *   write single register (6): request fc, address, value; reply: echo
 *   write multiple registers (16): request fc, address, quantity, byte
 *                  count (1), values; reply fc, address, quantity
 *   exception:   reply fc | 0x80, exception code (1)
 */
#include <errno.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "field/tcp.h"

#define MBAP 7
#define MAX_PDU 253 /* function code and 252 bytes of data */

void drl_mbtcp_init(drl_mbtcp *c)
{
    memset(c, 0, sizeof *c);
    c->fd = -1;
}

void drl_mbtcp_close(drl_mbtcp *c)
{
    if (c->fd >= 0) close(c->fd);
    c->fd = -1;
    c->owed = 0;
    c->nrx = 0;
}

static drl_status lost(drl_mbtcp *c, drl_err *err, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static drl_status lost(drl_mbtcp *c, drl_err *err, const char *fmt, ...)
{
    char msg[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    drl_mbtcp_close(c);
    return drl_err_set(err, DRL_EIO, "modbus: %s", msg);
}

drl_status drl_mbtcp_open(drl_mbtcp *c, const char *host, int port, int unit,
                          double timeout, drl_err *err)
{
    drl_mbtcp_close(c);
    c->unit = unit;
    double deadline;
    return drl_tcp_connect("modbus", host, port, timeout, &c->fd, &deadline, err);
}

/* bytes of a reply into c->rx until it holds n: 0; -1 (closed, reset,
 * the deadline: why in *why); 1 at the cut-off (0: none), when it comes
 * before the deadline */
static int take(drl_mbtcp *c, int n, double deadline, double cut, const char **why)
{
    return drl_tcp_take(c->fd, c->rx, &c->nrx, n, deadline, cut, 0, why);
}

static const char *exc_name(int code)
{
    switch (code) {
    case 1: return "illegal function";
    case 2: return "illegal data address";
    case 3: return "illegal data value";
    case 4: return "server device failure";
    case 5: return "acknowledge (busy)";
    case 6: return "server device busy";
    case 8: return "memory parity error";
    case 10: return "gateway path unavailable";
    case 11: return "gateway target device failed to respond";
    default: return "unknown exception";
    }
}

/* the caller's cut-off came: the link stands, the reply (if a request
 * went out) owed */
static drl_status cut_short(drl_mbtcp *c, drl_err *err, const char *what)
{
    c->cut_off = 1;
    if (c->owed)
        return drl_err_set(err, DRL_EPARSE, "modbus: cut off %s the reply to "
                           "transaction %u (owed: the link stands)", what, c->tid);
    return drl_err_set(err, DRL_EPARSE, "modbus: cut off before a request "
                       "could be answered (none sent)");
}

/* the owed reply, taken in and dropped: whole by its own deadline and
 * before the cut-off; its transaction id and function must be the owed
 * request's, else it answers nothing and the link is closed */
static drl_status settle(drl_mbtcp *c, double cut, drl_err *err)
{
    const char *why = "";
    int r = take(c, MBAP, c->owed_until, cut, &why);
    if (r > 0) return cut_short(c, err, "still waiting for");
    if (r < 0) return lost(c, err, "the late reply to transaction %u: %s", c->tid, why);
    const uint8_t *h = c->rx;
    unsigned tid = (unsigned)h[0] << 8 | h[1], proto = (unsigned)h[2] << 8 | h[3];
    unsigned mlen = (unsigned)h[4] << 8 | h[5];
    if (tid != c->tid || proto != 0 || mlen < 3 || mlen > 1 + MAX_PDU ||
        h[6] != (uint8_t)c->unit)
        return lost(c, err, "bytes arrived that answer no request (transaction "
                    "%u, protocol id %u, length %u, unit %u, where the late reply "
                    "to transaction %u was owed)", tid, proto, mlen, h[6], c->tid);
    r = take(c, MBAP - 1 + (int)mlen, c->owed_until, cut, &why);
    if (r > 0) return cut_short(c, err, "still waiting for");
    if (r < 0) return lost(c, err, "the late reply to transaction %u: %s", c->tid, why);
    if ((c->rx[MBAP] & 0x7F) != c->owed_fc)
        return lost(c, err, "a late reply to function %d, not %d", c->rx[MBAP],
                    c->owed_fc);
    c->owed = 0;
    c->nrx = 0;
    return DRL_OK;
}

/* One transaction: the request PDU req[0..n) out, the reply's PDU into
 * rsp (MAX_PDU bytes), its length returned in *nrsp; a read (cut_reply)
 * waits for its reply only until the caller's cut-off. */
static drl_status call(drl_mbtcp *c, const uint8_t *req, int n, uint8_t *rsp,
                       int *nrsp, double deadline, int cut_reply, drl_err *err)
{
    c->cut_off = 0;
    if (c->fd < 0) return drl_err_set(err, DRL_EIO, "modbus: not connected");
    double cut = c->cut > 0 && c->cut < deadline ? c->cut : 0;
    if (c->owed) {
        drl_status st = settle(c, cut, err);
        if (st) return st;
    }
    /* no time left for an answer: no request (none owed after it) */
    if (cut_reply && cut > 0 && drl_mono() >= cut) return cut_short(c, err, "");
    /* bytes waiting before a request are an answer to nothing: a late or
     * doubled reply, or a server writing what it likes */
    uint8_t junk;
    ssize_t j = recv(c->fd, &junk, 1, MSG_PEEK | MSG_DONTWAIT);
    if (j > 0) return lost(c, err, "bytes arrived that answer no request");
    if (j == 0) return lost(c, err, "the server closed the connection");
    c->tid = (uint16_t)(c->tid + 1);
    uint8_t f[MBAP + MAX_PDU];
    f[0] = (uint8_t)(c->tid >> 8);
    f[1] = (uint8_t)c->tid;
    f[2] = f[3] = 0;
    f[4] = (uint8_t)((n + 1) >> 8);
    f[5] = (uint8_t)(n + 1);
    f[6] = (uint8_t)c->unit;
    memcpy(f + MBAP, req, (size_t)n);
    int w = drl_tcp_send(c->fd, f, MBAP + n, deadline);
    if (w > 0) return lost(c, err, "the request could not be sent in time");
    if (w < 0) return lost(c, err, "send: %s", strerror(errno));
    c->nrx = 0;
    c->owed_fc = req[0];
    c->owed_until = deadline;
    const char *why = "";
    int r = take(c, MBAP, deadline, cut_reply ? cut : 0, &why);
    if (r > 0) { c->owed = 1; return cut_short(c, err, "before"); }
    if (r < 0) return lost(c, err, "%s", why);
    const uint8_t *h = c->rx;
    unsigned tid = (unsigned)h[0] << 8 | h[1], proto = (unsigned)h[2] << 8 | h[3];
    unsigned mlen = (unsigned)h[4] << 8 | h[5];
    /* the last transaction's id again: a second reply to a request already
     * answered, which the peek above met only because it came late */
    if (tid == (uint16_t)(c->tid - 1))
        return lost(c, err, "bytes arrived that answer no request (a second "
                    "reply to transaction %u)", tid);
    if (tid != c->tid)
        return lost(c, err, "a reply for transaction %u, not %u", tid, c->tid);
    if (proto != 0)
        return lost(c, err, "a reply with protocol id %u, not 0 (Modbus)", proto);
    if (mlen < 3 || mlen > 1 + MAX_PDU)
        return lost(c, err, "a reply length of %u bytes (3 to %d are possible)",
                    mlen, 1 + MAX_PDU);
    if (h[6] != (uint8_t)c->unit)
        return lost(c, err, "a reply from unit %u, not %d", h[6], c->unit);
    r = take(c, MBAP - 1 + (int)mlen, deadline, cut_reply ? cut : 0, &why);
    if (r > 0) { c->owed = 1; return cut_short(c, err, "before the whole of"); }
    if (r < 0) return lost(c, err, "%s", why);
    *nrsp = (int)mlen - 1;
    memcpy(rsp, c->rx + MBAP, (size_t)*nrsp);
    c->nrx = 0;
    if (rsp[0] == (req[0] | 0x80)) {
        if (*nrsp != 2)
            return lost(c, err, "an exception reply of %d bytes, not 2", *nrsp);
        return drl_err_set(err, DRL_EPARSE, "modbus: exception %d (%s)", rsp[1],
                           exc_name(rsp[1]));
    }
    if (rsp[0] != req[0])
        return lost(c, err, "a reply to function %d, not %d", rsp[0], req[0]);
    return DRL_OK;
}

drl_status drl_mbtcp_read(drl_mbtcp *c, int fc, int addr, int count,
                          uint16_t *regs, uint8_t *bits, double deadline,
                          drl_err *err)
{
    uint8_t q[5] = {(uint8_t)fc, (uint8_t)(addr >> 8), (uint8_t)addr,
                    (uint8_t)(count >> 8), (uint8_t)count};
    uint8_t r[MAX_PDU];
    int n;
    drl_status st = call(c, q, 5, r, &n, deadline, 1, err);
    if (st) return st;
    int isbit = fc == 1 || fc == 2;
    int want = isbit ? (count + 7) / 8 : 2 * count;
    if (n != 2 + want || r[1] != want)
        return lost(c, err, "a read reply of %d bytes (byte count %d) for %d "
                    "%s", n, r[1], count, isbit ? "bits" : "registers");
    for (int i = 0; i < count; i++) {
        if (isbit) bits[i] = (uint8_t)((r[2 + i / 8] >> (i % 8)) & 1);
        else regs[i] = (uint16_t)(r[2 + 2 * i] << 8 | r[3 + 2 * i]);
    }
    return DRL_OK;
}

drl_status drl_mbtcp_write(drl_mbtcp *c, int fc, int addr, int count,
                           const uint16_t *regs, double deadline, drl_err *err)
{
    uint8_t q[6 + 2 * 2], r[MAX_PDU];
    int n = 0, got;
    q[n++] = (uint8_t)fc;
    q[n++] = (uint8_t)(addr >> 8);
    q[n++] = (uint8_t)addr;
    if (fc == 5 || fc == 6) {
        uint16_t v = fc == 5 ? (regs[0] ? 0xFF00 : 0) : regs[0];
        q[n++] = (uint8_t)(v >> 8);
        q[n++] = (uint8_t)v;
    } else {
        /* 16: at most the two registers of a 32-bit point */
        if (count < 1 || count > 2)
            return drl_err_set(err, DRL_EINVAL, "modbus: %d registers in one "
                               "write", count);
        q[n++] = 0;
        q[n++] = (uint8_t)count;
        q[n++] = (uint8_t)(2 * count);
        for (int i = 0; i < count; i++) {
            q[n++] = (uint8_t)(regs[i] >> 8);
            q[n++] = (uint8_t)regs[i];
        }
    }
    drl_status st = call(c, q, n, r, &got, deadline, 0, err);
    if (st) return st;
    /* 5 and 6 echo the request; 16 echoes its address and quantity */
    int echo = fc == 16 ? 5 : n;
    if (got != echo || memcmp(r, q, (size_t)echo))
        return lost(c, err, "a write reply that does not echo the write at %d",
                    addr);
    return DRL_OK;
}
