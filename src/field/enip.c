/* enip.c - an EtherNet/IP client on plain sockets, for field runs on
 * Allen-Bradley PLCs: Logix tags by CIP Read/Write Tag, SLC 500 and
 * MicroLogix data files by PCCC, all as unconnected explicit messages.
 *
 * Written here, as mbtcp.c is, because no library for it is packaged in
 * Debian, and because a field run must trust every reply it acts on: each
 * reply is checked against its request before a byte of it is used, and a
 * request has one deadline for its whole reply.  A reply that does not
 * match, bytes nobody asked for, a time-out or a reset close the
 * connection (DRL_EIO); an error status from the PLC (CIP general status,
 * PCCC STS) is DRL_EPARSE and leaves the link as it was.
 *
 * Frames (ODVA CIP Vol. 1 and 2, Rockwell 1756-PM020 and 1770-6.5.16).
 * Every multi-byte field is little-endian.
 *
 * Encapsulation header, 24 bytes, before every command's data:
 *   0  command (2)        0x0065 RegisterSession, 0x0066 UnRegisterSession,
 *                         0x006F SendRRData
 *   2  length (2)         bytes of data after the header
 *   4  session handle (4) 0 in RegisterSession; the server's after it
 *   8  status (4)         0 in a request; 0 in a good reply
 *  12  sender context (8) the client's; a reply echoes it
 *  20  options (4)        0
 * RegisterSession data (4): protocol version (2) = 1, option flags (2) = 0;
 *   the reply carries the same, with the new session handle in the header.
 * UnRegisterSession: no data, no reply (the server closes).
 * SendRRData data:
 *   0  interface handle (4) = 0 (CIP)
 *   4  timeout (2) = 0 (the Unconnected Send carries its own)
 *   6  item count (2) = 2, Common Packet Format items of type (2), length (2):
 *   8  Null address item: 0x0000, 0
 *  12  Unconnected Data item: 0x00B2, N, then N bytes: the CIP request
 *   the reply has the same layout with the CIP reply as its data item.
 * CIP request: service (1), request path size in 16-bit words (1), path,
 *   service data.  A path is segments: 0x20 class (1 byte id), 0x24
 *   instance (1 byte id), 0x91 symbol: its length (1), its characters,
 *   a pad byte 0 when the length is odd (one segment per dotted member).
 * CIP reply: service | 0x80 (1), reserved 0 (1), general status (1),
 *   extended status size in words (1), extended status words, reply data.
 * Unconnected Send (0x52, path 0x20 0x06 0x24 0x01, the Connection
 *   Manager) wraps a request routed to a backplane slot:
 *   priority/time tick (1: bits 0-3, ms per tick = 2^tick), time-out ticks
 *   (1), embedded message length (2), the message, a pad byte when its
 *   length is odd, route path size in words (1) = 1, reserved (1) = 0,
 *   route path: port segment 0x01 (port 1, the backplane), slot (1).
 *   A delivered message's reply is the target's own; a failed routing
 *   answers 0xD2 with a non-zero status (and the remaining path size).
 * Read Tag (0x4C): path the tag's symbol segments; data: element count
 *   (2) = 1.  Reply 0xCC: type code (2), the value: BOOL 0xC1 (1 byte),
 *   SINT 0xC2 (1), INT 0xC3 (2), DINT 0xC4 (4), REAL 0xCA (4, IEEE 754).
 * Write Tag (0x4D): path the tag's; data: type code (2), element count
 *   (2) = 1, the value.  Reply 0xCD: no data.
 * Multiple Service Packet (0x0A, path 0x20 0x02 0x24 0x01, the Message
 *   Router): service count (2), one offset (2) per service from the start
 *   of the count, then the services.  Reply 0x8A (general status 0, or
 *   0x1E when an embedded service failed): count (2), offsets (2 each,
 *   from the count), the replies.
 * Execute PCCC (0x4B, path 0x20 0x67 0x24 0x01, the PCCC object):
 *   requestor id: its length (1) = 7, vendor id (2), serial number (4);
 *   then the PCCC command: CMD (1) = 0x0F, STS (1) = 0, TNS (2), FNC (1),
 *   and for FNC 0xA2 (protected typed logical read, 3 address fields):
 *   byte size (1), file number, file type (1: 0x89 N, 0x8A F, 0x85 B),
 *   element, sub-element; 0xAA (typed write): the same, then the data;
 *   0xAB (masked write): the same with byte size 2, then a mask (2) and
 *   the word (2).  File number, element and sub-element are one byte
 *   below 255, else 0xFF and two bytes.  Reply 0xCB: the requestor id
 *   echoed, CMD | 0x40 (1) = 0x4F, STS (1; 0 good, 0xF0: an EXT STS byte
 *   follows), TNS (2) echoed, then the data read (INT and B words 2
 *   bytes, F 4 bytes) or none for a write.
 *
 * Frame size: at most DRL_ENIP_FRAME (600) bytes either way.  An
 * unconnected CIP message is at most 504 bytes (the Connection Manager's
 * limit); with the Unconnected Send around it (15 bytes), the CPF items
 * (16) and the header (24) a frame stays under 560.  The requests built
 * here keep to 504 (a period's tags are split across Multiple Service
 * Packets to do so), and no reply to them can be longer: one that says it
 * is, is not an answer to them.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "field/tcp.h"

#define HDR 24
#define CIP_MAX 504
#define CPF 16

enum { REGISTER = 0x65, UNREGISTER = 0x66, SEND_RR = 0x6F };
enum { READ_TAG = 0x4C, WRITE_TAG = 0x4D, MSP = 0x0A, EXEC_PCCC = 0x4B,
       UNCONN_SEND = 0x52 };

static void put16(uint8_t *b, unsigned v) { b[0] = (uint8_t)v; b[1] = (uint8_t)(v >> 8); }
static void put32(uint8_t *b, uint32_t v) { put16(b, v & 0xFFFF); put16(b + 2, v >> 16); }
static unsigned get16(const uint8_t *b) { return (unsigned)b[0] | (unsigned)b[1] << 8; }
static uint32_t get32(const uint8_t *b) { return get16(b) | (uint32_t)get16(b + 2) << 16; }

void drl_enip_init(drl_enip *c)
{
    memset(c, 0, sizeof *c);
    c->fd = -1;
    c->slot = -1;
    c->timeout = 0.05;
    /* the requestor id a PLC sees in PCCC: no vendor's, a fixed serial */
    c->vendor = 0xFFFE;
    c->serial = 0x64726C31; /* "drl1" */
}

static void shut(drl_enip *c)
{
    if (c->fd >= 0) close(c->fd);
    c->fd = -1;
    c->session = 0;
    c->owed = 0;
    c->nrx = 0;
}

static drl_status lost(drl_enip *c, drl_err *err, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static drl_status lost(drl_enip *c, drl_err *err, const char *fmt, ...)
{
    char msg[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    shut(c);
    return drl_err_set(err, DRL_EIO, "enip: %s", msg);
}

static const char *encap_status(uint32_t s)
{
    switch (s) {
    case 0x01: return "invalid or unsupported command";
    case 0x02: return "insufficient memory";
    case 0x03: return "poorly formed or incorrect data";
    case 0x64: return "invalid session handle";
    case 0x65: return "invalid length";
    case 0x69: return "unsupported protocol version";
    default: return "unknown status";
    }
}

/* the caller's cut-off came: the link stands, the reply (if a request
 * went out) owed */
static drl_status cut_short(drl_enip *c, drl_err *err, const char *what)
{
    c->cut_off = 1;
    if (c->owed)
        return drl_err_set(err, DRL_EPARSE, "enip: cut off %s the reply to "
                           "sender context %llu (owed: the link stands)", what,
                           (unsigned long long)c->ctx);
    return drl_err_set(err, DRL_EPARSE, "enip: cut off before a request could "
                       "be answered (none sent)");
}

/* the owed reply, taken in and dropped: whole by its own deadline and
 * before the cut-off; its command, sender context and session must be
 * the owed request's and its status 0, else it answers nothing and the
 * link is closed */
static drl_status settle(drl_enip *c, double cut, drl_err *err)
{
    const char *why = "";
    int r = drl_tcp_take(c->fd, c->rx, &c->nrx, HDR, c->owed_until, cut, 1, &why);
    if (r > 0) return cut_short(c, err, "still waiting for");
    if (r < 0)
        return lost(c, err, "the late reply to sender context %llu: %s",
                    (unsigned long long)c->ctx, why);
    const uint8_t *h = c->rx;
    unsigned cmd = get16(h), len = get16(h + 2);
    uint64_t ctx = get32(h + 12) | (uint64_t)get32(h + 16) << 32;
    if (cmd != c->owed_cmd || len > DRL_ENIP_FRAME - HDR || ctx != c->ctx ||
        get32(h + 4) != c->session || get32(h + 8) != 0)
        return lost(c, err, "bytes arrived that answer no request (command "
                    "0x%04X, sender context %llu, where the late reply to %llu "
                    "was owed)", cmd, (unsigned long long)ctx,
                    (unsigned long long)c->ctx);
    /* the data: dropped, a piece at a time */
    while (c->nrx < HDR + (int)len) {
        uint8_t junk[DRL_ENIP_FRAME];
        int got = 0, want = HDR + (int)len - c->nrx;
        r = drl_tcp_take(c->fd, junk, &got, want, c->owed_until, cut, 1, &why);
        c->nrx += got;
        if (r > 0) return cut_short(c, err, "still waiting for");
        if (r < 0)
            return lost(c, err, "the late reply to sender context %llu: %s",
                        (unsigned long long)c->ctx, why);
    }
    c->owed = 0;
    c->nrx = 0;
    return DRL_OK;
}

/* One encapsulation exchange: command cmd with data[0..n) out; the reply's
 * data into rsp (DRL_ENIP_FRAME - HDR bytes), its length in *nrsp; a read
 * (cut_reply) waits for its reply only until the caller's cut-off, and any
 * exchange for an owed reply only until then. */
static drl_status xfer(drl_enip *c, unsigned cmd, const uint8_t *data, int n,
                       uint8_t *rsp, int *nrsp, double deadline, int cut_reply,
                       drl_err *err)
{
    c->cut_off = 0;
    if (c->fd < 0) return drl_err_set(err, DRL_EIO, "enip: not connected");
    double cut = c->cut > 0 && c->cut < deadline ? c->cut : 0;
    if (c->owed) {
        drl_status st = settle(c, cut, err);
        if (st) return st;
    }
    /* no time left for an answer: no request (none owed after it) */
    if (cut_reply && cut > 0 && drl_mono() >= cut) return cut_short(c, err, "");
    /* bytes waiting before a request answer nothing: a late or doubled
     * reply, or a server writing what it likes */
    uint8_t junk;
    ssize_t j = recv(c->fd, &junk, 1, MSG_PEEK | MSG_DONTWAIT);
    if (j > 0) return lost(c, err, "bytes arrived that answer no request");
    if (j == 0) return lost(c, err, "the server closed the connection");
    if (n > DRL_ENIP_FRAME - HDR)
        return drl_err_set(err, DRL_EINVAL, "enip: a request of %d bytes", n);
    uint8_t f[DRL_ENIP_FRAME];
    c->ctx++;
    put16(f, cmd);
    put16(f + 2, (unsigned)n);
    put32(f + 4, c->session);
    put32(f + 8, 0);
    put32(f + 12, (uint32_t)c->ctx);
    put32(f + 16, (uint32_t)(c->ctx >> 32));
    put32(f + 20, 0);
    memcpy(f + HDR, data, (size_t)n);
    if (drl_tcp_send(c->fd, f, HDR + n, deadline))
        return lost(c, err, "the request could not be sent in time");
    c->nrx = 0;
    c->owed_cmd = cmd;
    c->owed_until = deadline;
    double cr = cut_reply ? cut : 0;
    const char *why = "";
    int r = drl_tcp_take(c->fd, c->rx, &c->nrx, HDR, deadline, cr, 1, &why);
    if (r > 0) { c->owed = 1; return cut_short(c, err, "before"); }
    if (r < 0) return lost(c, err, "%s", why);
    const uint8_t *h = c->rx;
    unsigned rcmd = get16(h), len = get16(h + 2);
    uint32_t sess = get32(h + 4), status = get32(h + 8);
    uint64_t ctx = get32(h + 12) | (uint64_t)get32(h + 16) << 32;
    if (rcmd != cmd)
        return lost(c, err, "a reply to command 0x%04X, not 0x%04X", rcmd, cmd);
    if (len > DRL_ENIP_FRAME - HDR)
        return lost(c, err, "a reply of %u bytes of data (an over-long frame: "
                    "at most %d answer these requests)", len, DRL_ENIP_FRAME - HDR);
    int got = 0;
    r = drl_tcp_take(c->fd, rsp, &got, (int)len, deadline, cr, 1, &why);
    c->nrx += got;
    if (r > 0) { c->owed = 1; return cut_short(c, err, "before the whole of"); }
    if (r < 0) return lost(c, err, "%s", why);
    c->nrx = 0;
    *nrsp = (int)len;
    if (ctx != c->ctx)
        return lost(c, err, "a reply with sender context %llu, not %llu (it "
                    "answers another request)", (unsigned long long)ctx,
                    (unsigned long long)c->ctx);
    if (status)
        return lost(c, err, "encapsulation status 0x%04X (%s)", (unsigned)status,
                    encap_status(status));
    if (cmd != REGISTER && sess != c->session)
        return lost(c, err, "a reply for session 0x%08X, not 0x%08X",
                    (unsigned)sess, (unsigned)c->session);
    if (cmd == REGISTER) {
        if (!sess) return lost(c, err, "RegisterSession gave session handle 0");
        c->session = sess;
    }
    return DRL_OK;
}

drl_status drl_enip_register(drl_enip *c, double deadline, drl_err *err)
{
    uint8_t q[4], r[DRL_ENIP_FRAME];
    int n;
    put16(q, 1); /* protocol version */
    put16(q + 2, 0);
    c->session = 0;
    drl_status st = xfer(c, REGISTER, q, 4, r, &n, deadline, 0, err);
    if (st) return st;
    if (n != 4 || get16(r) != 1 || get16(r + 2) != 0)
        return lost(c, err, "a RegisterSession reply of %d bytes that is not "
                    "protocol version 1, options 0", n);
    return DRL_OK;
}

drl_status drl_enip_open(drl_enip *c, const char *host, int port, int slot,
                         double timeout, drl_err *err)
{
    drl_enip_close(c);
    c->slot = slot;
    c->timeout = timeout;
    double deadline;
    drl_status st = drl_tcp_connect("enip", host, port, timeout, &c->fd, &deadline, err);
    if (st) return st;
    return drl_enip_register(c, deadline, err);
}

void drl_enip_close(drl_enip *c)
{
    if (c->fd >= 0 && c->session) {
        /* a courtesy: the server frees the session at once, not when it
         * finds the socket gone; no reply comes */
        uint8_t f[HDR];
        memset(f, 0, sizeof f);
        put16(f, UNREGISTER);
        put32(f + 4, c->session);
        c->ctx++;
        put32(f + 12, (uint32_t)c->ctx);
        put32(f + 16, (uint32_t)(c->ctx >> 32));
        drl_tcp_send(c->fd, f, HDR, drl_mono() + 0.01);
    }
    shut(c);
}

/* --------------------------------------------------------------- CIP */

static const char *cip_status(int s)
{
    switch (s) {
    case 0x01: return "connection failure";
    case 0x02: return "resource unavailable";
    case 0x03: return "invalid parameter value";
    case 0x04: return "path segment error (no such tag?)";
    case 0x05: return "path destination unknown (no such tag?)";
    case 0x06: return "partial transfer";
    case 0x08: return "service not supported";
    case 0x09: return "invalid attribute value";
    case 0x0C: return "object state conflict";
    case 0x0F: return "privilege violation";
    case 0x10: return "device state conflict";
    case 0x13: return "not enough data";
    case 0x14: return "attribute not supported";
    case 0x15: return "too much data";
    case 0x1E: return "embedded service error";
    case 0x26: return "path size invalid";
    case 0xFF: return "general error";
    default: return "error";
    }
}

/* a CIP reply r[0..n) to service: its data, and its status (and first
 * extended status word, or -1) for the caller to judge */
static drl_status cip_reply(drl_enip *c, int service, int routed,
                            const uint8_t *r, int n, const uint8_t **data, int *nd, int *gs, int *ext,
                            drl_err *err)
{
    if (n < 4) return lost(c, err, "a CIP reply of %d bytes (4 at least)", n);
    int ne = r[3];
    if (4 + 2 * ne > n)
        return lost(c, err, "a CIP reply of %d bytes with %d extended status "
                    "words", n, ne);
    *gs = r[2];
    *ext = ne ? (int)get16(r + 4) : -1;
    *data = r + 4 + 2 * ne;
    *nd = n - 4 - 2 * ne;
    if (r[0] == (0x80 | UNCONN_SEND) && routed) {
        /* the routing failed: only an error may come this way */
        if (!*gs)
            return lost(c, err, "an Unconnected Send reply with status 0 "
                        "instead of the target's reply");
        char x[32] = "";
        if (*ext >= 0) snprintf(x, sizeof x, ", extended 0x%04X", (unsigned)*ext);
        return drl_err_set(err, DRL_EPARSE, "enip: Unconnected Send to slot %d "
                           "failed: status 0x%02X (%s%s)%s", c->slot, *gs,
                           cip_status(*gs), x, *ext == 0x0204 ? ", the target "
                           "did not answer in time" : "");
    }
    if (r[0] != (0x80 | service))
        return lost(c, err, "a CIP reply to service 0x%02X, not 0x%02X",
                    r[0] & 0x7F, service);
    return DRL_OK;
}

static drl_status cip_fail(drl_err *err, const char *what, int gs, int ext)
{
    char x[32] = "";
    if (ext >= 0) snprintf(x, sizeof x, ", extended 0x%04X", (unsigned)ext);
    return drl_err_set(err, DRL_EPARSE, "enip: %s: CIP status 0x%02X (%s%s)%s",
                       what, gs, cip_status(gs), x,
                       gs == 0xFF && ext == 0x2107 ? ": the type does not match" : "");
}

/* a CIP request out through SendRRData (in an Unconnected Send when
 * routed); the CIP reply, its items checked, into *r, *nr */
static drl_status cip_call(drl_enip *c, const uint8_t *req, int n,
                           uint8_t *buf, const uint8_t **r, int *nr,
                           double deadline, int cut_reply, drl_err *err)
{
    if (n > CIP_MAX)
        return drl_err_set(err, DRL_EINVAL, "enip: a CIP request of %d bytes "
                           "(at most %d)", n, CIP_MAX);
    uint8_t q[DRL_ENIP_FRAME];
    int k = CPF;
    put32(q, 0);       /* interface handle: CIP */
    put16(q + 4, 0);   /* timeout */
    put16(q + 6, 2);   /* two items */
    put16(q + 8, 0x0000);
    put16(q + 10, 0);
    put16(q + 12, 0x00B2);
    if (c->slot >= 0) {
        /* ms per tick 2^t: the finest tick that still counts the
         * time-out in at most 255 ticks */
        double ms = ceil(c->timeout * 1e3);
        int t = 0;
        while (t < 15 && ceil(ms / (double)(1 << t)) > 255) t++;
        int ticks = (int)ceil(ms / (double)(1 << t));
        if (ticks < 1) ticks = 1;
        if (ticks > 255) ticks = 255;
        q[k++] = UNCONN_SEND;
        q[k++] = 2;
        q[k++] = 0x20; q[k++] = 0x06; q[k++] = 0x24; q[k++] = 0x01;
        q[k++] = (uint8_t)t;
        q[k++] = (uint8_t)ticks;
        put16(q + k, (unsigned)n);
        k += 2;
        memcpy(q + k, req, (size_t)n);
        k += n;
        if (n & 1) q[k++] = 0;
        q[k++] = 1;   /* route path: one word */
        q[k++] = 0;
        q[k++] = 0x01; /* port 1, the backplane */
        q[k++] = (uint8_t)c->slot;
    } else {
        memcpy(q + k, req, (size_t)n);
        k += n;
    }
    put16(q + 14, (unsigned)(k - CPF));
    int got;
    drl_status st = xfer(c, SEND_RR, q, k, buf, &got, deadline, cut_reply, err);
    if (st) return st;
    if (got < CPF)
        return lost(c, err, "a SendRRData reply of %d bytes (a truncated frame)", got);
    unsigned items = get16(buf + 6);
    if (items != 2)
        return lost(c, err, "a SendRRData reply of %u CPF items, not 2", items);
    if (get16(buf + 8) != 0x0000 || get16(buf + 10) != 0)
        return lost(c, err, "a SendRRData reply whose first item is type 0x%04X "
                    "of %u bytes, not a Null address item", get16(buf + 8),
                    get16(buf + 10));
    if (get16(buf + 12) != 0x00B2)
        return lost(c, err, "a SendRRData reply whose second item is type "
                    "0x%04X, not Unconnected Data (0x00B2)", get16(buf + 12));
    unsigned dl = get16(buf + 14);
    if ((int)dl != got - CPF)
        return lost(c, err, "a data item of %u bytes in %d bytes of frame (%s)",
                    dl, got - CPF, (int)dl > got - CPF ? "truncated" : "over-long");
    *r = buf + CPF;
    *nr = (int)dl;
    return DRL_OK;
}

static int type_code(drl_eip_type t)
{
    static const int code[] = {0xCA, 0xC4, 0xC3, 0xC2, 0xC1};
    return code[t];
}

static int type_size(drl_eip_type t)
{
    static const int size[] = {4, 4, 2, 1, 1};
    return size[t];
}

static const char *type_name(int code)
{
    switch (code) {
    case 0xC1: return "BOOL";
    case 0xC2: return "SINT";
    case 0xC3: return "INT";
    case 0xC4: return "DINT";
    case 0xCA: return "REAL";
    case 0xA0: case 0xA2: return "a structure";
    default: return "an unknown type";
    }
}

/* a tag's symbolic path into b: its size in bytes (even), or -1 */
static int tag_path(const char *name, uint8_t *b, int cap)
{
    int k = 0;
    const char *s = name;
    for (;;) {
        const char *dot = strchr(s, '.');
        int len = dot ? (int)(dot - s) : (int)strlen(s);
        if (len < 1 || len > 255 || k + 2 + len + 1 > cap) return -1;
        b[k++] = 0x91;
        b[k++] = (uint8_t)len;
        memcpy(b + k, s, (size_t)len);
        k += len;
        if (len & 1) b[k++] = 0;
        if (!dot) return k;
        s = dot + 1;
    }
}

/* a Read Tag request for one element of name into b */
static int read_tag_req(const char *name, uint8_t *b, int cap)
{
    if (cap < 4) return -1;
    int p = tag_path(name, b + 2, cap - 4);
    if (p < 0) return -1;
    b[0] = READ_TAG;
    b[1] = (uint8_t)(p / 2);
    put16(b + 2 + p, 1);
    return 4 + p;
}

static double raw_of(drl_eip_type t, const uint8_t *v)
{
    switch (t) {
    case DRL_EIP_REAL: {
        uint32_t u = get32(v);
        float f;
        memcpy(&f, &u, sizeof f);
        return f;
    }
    case DRL_EIP_DINT: return (int32_t)get32(v);
    case DRL_EIP_INT: return (int16_t)get16(v);
    case DRL_EIP_SINT: return (int8_t)v[0];
    default: return v[0] != 0;
    }
}

/* a Read Tag reply r[0..n) for tag name of type t (routed: it may be an
 * Unconnected Send's failure; one inside a Multiple Service Packet not) */
static drl_status tag_value(drl_enip *c, const char *name, drl_eip_type t,
                            int routed, const uint8_t *r, int n, double *raw,
                            drl_err *err)
{
    const uint8_t *d;
    int nd, gs, ext;
    drl_status st = cip_reply(c, READ_TAG, routed, r, n, &d, &nd, &gs, &ext, err);
    if (st) return st;
    if (gs) {
        char w[DRL_EIP_TAGLEN + 16];
        snprintf(w, sizeof w, "reading '%s'", name);
        return cip_fail(err, w, gs, ext);
    }
    if (nd < 2)
        return lost(c, err, "a Read Tag reply for '%s' without a type code", name);
    int code = (int)get16(d);
    if (code != type_code(t))
        return lost(c, err, "'%s' reads as %s (0x%04X), declared %s", name,
                    type_name(code), (unsigned)code, type_name(type_code(t)));
    if (nd != 2 + type_size(t))
        return lost(c, err, "a Read Tag reply for '%s' of %d bytes of value, "
                    "not %d", name, nd - 2, type_size(t));
    *raw = raw_of(t, d + 2);
    return DRL_OK;
}

/* tags [i0, i1) in one Multiple Service Packet (one: a Read Tag) */
static drl_status read_batch(drl_enip *c, int i0, int i1, const char *const *names,
                             const drl_eip_type *types, double *raw,
                             double deadline, drl_err *err)
{
    uint8_t q[CIP_MAX], buf[DRL_ENIP_FRAME];
    int m = i1 - i0;
    const uint8_t *r, *d;
    int nr, nd, gs, ext;
    drl_status st;
    if (m == 1) {
        /* one tag: a plain Read Tag */
        int s = read_tag_req(names[i0], q, CIP_MAX);
        if (s < 0) return drl_err_set(err, DRL_EINVAL, "enip: tag '%s' does not "
                                      "fit a request", names[i0]);
        if ((st = cip_call(c, q, s, buf, &r, &nr, deadline, 1, err))) return st;
        return tag_value(c, names[i0], types[i0], c->slot >= 0, r, nr, &raw[i0], err);
    }
    q[0] = MSP;
    q[1] = 2;
    q[2] = 0x20; q[3] = 0x02; q[4] = 0x24; q[5] = 0x01;
    put16(q + 6, (unsigned)m);
    int k = 8 + 2 * m;
    for (int i = 0; i < m; i++) {
        put16(q + 8 + 2 * i, (unsigned)(k - 6));
        int s = read_tag_req(names[i0 + i], q + k, CIP_MAX - k);
        if (s < 0) return drl_err_set(err, DRL_EINVAL, "enip: tag '%s' does not "
                                      "fit a request", names[i0 + i]);
        k += s;
    }
    if ((st = cip_call(c, q, k, buf, &r, &nr, deadline, 1, err))) return st;
    if ((st = cip_reply(c, MSP, c->slot >= 0, r, nr, &d, &nd, &gs, &ext, err))) return st;
    if (gs && gs != 0x1E) return cip_fail(err, "Multiple Service Packet", gs, ext);
    if (nd < 2 || (int)get16(d) != m)
        return lost(c, err, "a Multiple Service Packet reply of %d replies, not %d",
                    nd < 2 ? 0 : (int)get16(d), m);
    if (nd < 2 + 2 * m)
        return lost(c, err, "a Multiple Service Packet reply too short for its "
                    "offsets");
    drl_status bad = DRL_OK;
    drl_err first = {DRL_OK, ""};
    for (int i = 0; i < m; i++) {
        int o = (int)get16(d + 2 + 2 * i);
        int e = i + 1 < m ? (int)get16(d + 4 + 2 * i) : nd;
        if (o < 2 + 2 * m || e > nd || o >= e)
            return lost(c, err, "a Multiple Service Packet reply whose reply %d "
                        "lies at bytes %d to %d of %d", i, o, e, nd);
        st = tag_value(c, names[i0 + i], types[i0 + i], 0, d + o, e - o, &raw[i0 + i], err);
        if (st == DRL_EPARSE) {
            if (!bad) first = *err;
            bad = st;
            raw[i0 + i] = NAN;
        } else if (st) {
            return st;
        }
    }
    if (bad) *err = first;
    return bad;
}

drl_status drl_enip_read_tags(drl_enip *c, int n, const char *const *names,
                              const drl_eip_type *types, double *raw,
                              double deadline, drl_err *err)
{
    drl_status bad = DRL_OK;
    drl_err first = {DRL_OK, ""};
    int i0 = 0;
    while (i0 < n) {
        /* as many tags as fit one message, their replies too (each at
         * most 10 bytes, far below their requests') */
        int k = 8, i1 = i0;
        uint8_t tmp[CIP_MAX];
        while (i1 < n) {
            int s = read_tag_req(names[i1], tmp, CIP_MAX);
            if (s < 0) return drl_err_set(err, DRL_EINVAL, "enip: tag '%s' does "
                                          "not fit a request", names[i1]);
            if (k + 2 + s > CIP_MAX) break;
            k += 2 + s;
            i1++;
        }
        if (i1 == i0) return drl_err_set(err, DRL_EINVAL, "enip: tag '%s' does "
                                         "not fit a request", names[i0]);
        drl_status st = read_batch(c, i0, i1, names, types, raw, deadline, err);
        if (st == DRL_EPARSE) {
            if (!bad) first = *err;
            bad = st;
        } else if (st) {
            return st;
        }
        i0 = i1;
    }
    if (bad) *err = first;
    return bad;
}

/* the bytes of a raw value of type t (clamped and rounded already) */
static void put_value(drl_eip_type t, double raw, uint8_t *b)
{
    switch (t) {
    case DRL_EIP_REAL: {
        float f = (float)raw;
        uint32_t u;
        memcpy(&u, &f, sizeof u);
        put32(b, u);
        break;
    }
    case DRL_EIP_DINT: put32(b, (uint32_t)(int32_t)raw); break;
    case DRL_EIP_INT: put16(b, (uint16_t)(int16_t)raw); break;
    case DRL_EIP_SINT: b[0] = (uint8_t)(int8_t)raw; break;
    default: b[0] = raw != 0; break;
    }
}

drl_status drl_enip_write_tag(drl_enip *c, const char *name, drl_eip_type type,
                              double raw, double deadline, drl_err *err)
{
    uint8_t q[CIP_MAX], buf[DRL_ENIP_FRAME];
    int p = tag_path(name, q + 2, CIP_MAX - 2 - 8);
    if (p < 0) return drl_err_set(err, DRL_EINVAL, "enip: tag '%s' does not fit "
                                  "a request", name);
    q[0] = WRITE_TAG;
    q[1] = (uint8_t)(p / 2);
    int k = 2 + p;
    put16(q + k, (unsigned)type_code(type));
    put16(q + k + 2, 1);
    put_value(type, raw, q + k + 4);
    k += 4 + type_size(type);
    const uint8_t *r, *d;
    int nr, nd, gs, ext;
    drl_status st = cip_call(c, q, k, buf, &r, &nr, deadline, 0, err);
    if (st) return st;
    if ((st = cip_reply(c, WRITE_TAG, c->slot >= 0, r, nr, &d, &nd, &gs, &ext, err))) return st;
    if (gs) {
        char w[DRL_EIP_TAGLEN + 16];
        snprintf(w, sizeof w, "writing '%s'", name);
        return cip_fail(err, w, gs, ext);
    }
    if (nd != 0)
        return lost(c, err, "a Write Tag reply for '%s' with %d bytes of data",
                    name, nd);
    return DRL_OK;
}

/* -------------------------------------------------------------- PCCC */

static int file_type(char f) { return f == 'F' ? 0x8A : f == 'B' ? 0x85 : 0x89; }
static int elem_size(char f) { return f == 'F' ? 4 : 2; }

static int addr_field(uint8_t *b, int v)
{
    if (v < 255) { b[0] = (uint8_t)v; return 1; }
    b[0] = 0xFF;
    put16(b + 1, (unsigned)v);
    return 3;
}

static const char *pccc_sts(int s)
{
    switch (s) {
    case 0x10: return "illegal command or format";
    case 0x20: return "host has a problem and will not communicate";
    case 0x30: return "remote node host is missing, disconnected or shut down";
    case 0x40: return "host could not complete the function: hardware fault";
    case 0x50: return "addressing problem or memory protect rungs";
    case 0x60: return "function not allowed due to command protection";
    case 0x70: return "processor is in program mode";
    case 0x80: return "compatibility mode file missing or communication zone problem";
    case 0xF0: return "error code in the EXT STS byte";
    default: return "error";
    }
}

static const char *ext_sts(int s)
{
    switch (s) {
    case 0x06: return "address does not point to something usable";
    case 0x07: return "file is wrong size";
    case 0x0A: return "data or file is too large";
    case 0x0E: return "command cannot be executed";
    case 0x10: return "data type not supported";
    case 0x13: return "file is open; another node owns it";
    default: return "error";
    }
}

/* one PCCC command: fnc with its address and data out, the reply's data
 * (want bytes of it) into out */
static drl_status pccc(drl_enip *c, int fnc, int size, char file, int fnum,
                       int elem, int sub, const uint8_t *data, int ndata,
                       uint8_t *out, int want, double deadline, drl_err *err)
{
    uint8_t q[64], buf[DRL_ENIP_FRAME];
    int k = 0;
    q[k++] = EXEC_PCCC;
    q[k++] = 2;
    q[k++] = 0x20; q[k++] = 0x67; q[k++] = 0x24; q[k++] = 0x01;
    q[k++] = 7;
    put16(q + k, c->vendor);
    put32(q + k + 2, c->serial);
    k += 6;
    c->tns = (uint16_t)(c->tns + 1);
    if (!c->tns) c->tns = 1;
    q[k++] = 0x0F;
    q[k++] = 0;
    put16(q + k, c->tns);
    k += 2;
    q[k++] = (uint8_t)fnc;
    q[k++] = (uint8_t)size;
    k += addr_field(q + k, fnum);
    q[k++] = (uint8_t)file_type(file);
    k += addr_field(q + k, elem);
    k += addr_field(q + k, sub);
    if (ndata) memcpy(q + k, data, (size_t)ndata);
    k += ndata;
    const uint8_t *r, *d;
    int nr, nd, gs, ext;
    drl_status st = cip_call(c, q, k, buf, &r, &nr, deadline, fnc == 0xA2, err);
    if (st) return st;
    if ((st = cip_reply(c, EXEC_PCCC, c->slot >= 0, r, nr, &d, &nd, &gs, &ext, err))) return st;
    char w[48];
    snprintf(w, sizeof w, "%s %c%d:%d", fnc == 0xA2 ? "reading" : "writing",
             file, fnum, elem);
    if (gs) return cip_fail(err, w, gs, ext);
    if (nd < 1 || d[0] != 7 || nd < 7 + 4)
        return lost(c, err, "an Execute PCCC reply of %d bytes, requestor id "
                    "length %d (7)", nd, nd ? d[0] : -1);
    if (get16(d + 1) != c->vendor || get32(d + 3) != c->serial)
        return lost(c, err, "an Execute PCCC reply for another requestor");
    const uint8_t *p = d + 7;
    int np = nd - 7;
    if (p[0] != 0x4F)
        return lost(c, err, "a PCCC reply with CMD 0x%02X, not 0x4F", p[0]);
    if (get16(p + 2) != c->tns)
        return lost(c, err, "a PCCC reply for TNS %u, not %u", get16(p + 2), c->tns);
    int sts = p[1];
    if (sts) {
        if (sts == 0xF0 && np >= 5)
            return drl_err_set(err, DRL_EPARSE, "enip: %s: PCCC STS 0x%02X, EXT "
                               "STS 0x%02X (%s)", w, sts, p[4], ext_sts(p[4]));
        return drl_err_set(err, DRL_EPARSE, "enip: %s: PCCC STS 0x%02X (%s)", w,
                           sts, pccc_sts(sts));
    }
    if (np - 4 != want)
        return lost(c, err, "a PCCC reply with %d bytes of data, not %d", np - 4, want);
    if (want) memcpy(out, p + 4, (size_t)want);
    return DRL_OK;
}

drl_status drl_enip_pccc_read(drl_enip *c, char file, int fnum, int elem,
                              int count, double *raw, double deadline,
                              drl_err *err)
{
    int es = elem_size(file), size = count * es;
    if (count < 1 || size > 236)
        return drl_err_set(err, DRL_EINVAL, "enip: %d elements of %c%d in one "
                           "read", count, file, fnum);
    uint8_t b[236];
    drl_status st = pccc(c, 0xA2, size, file, fnum, elem, 0, NULL, 0, b, size,
                         deadline, err);
    if (st) return st;
    for (int i = 0; i < count; i++)
        raw[i] = file == 'F' ? raw_of(DRL_EIP_REAL, b + 4 * i)
               : file == 'B' ? (double)get16(b + 2 * i)
                             : raw_of(DRL_EIP_INT, b + 2 * i);
    return DRL_OK;
}

drl_status drl_enip_pccc_write(drl_enip *c, char file, int fnum, int elem,
                               double raw, double deadline, drl_err *err)
{
    uint8_t b[4];
    if (file == 'F') put_value(DRL_EIP_REAL, raw, b);
    else if (file == 'B') put16(b, (unsigned)raw & 0xFFFF);
    else put_value(DRL_EIP_INT, raw, b);
    return pccc(c, 0xAA, elem_size(file), file, fnum, elem, 0, b, elem_size(file),
                NULL, 0, deadline, err);
}

drl_status drl_enip_pccc_bit(drl_enip *c, int fnum, int elem, int bit, int on,
                             double deadline, drl_err *err)
{
    if (bit < 0 || bit > 15)
        return drl_err_set(err, DRL_EINVAL, "enip: bit %d of a word", bit);
    uint8_t b[4];
    put16(b, 1u << bit);
    put16(b + 2, on ? 1u << bit : 0);
    return pccc(c, 0xAB, 2, 'B', fnum, elem, 0, b, 4, NULL, 0, deadline, err);
}
