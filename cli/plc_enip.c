/* plc_enip.c - drl plc over EtherNet/IP: the encapsulation (RegisterSession,
 * SendRRData, SendUnitData and the list commands), CIP explicit messaging
 * (Read/Write Tag on Logix tags, Multiple Service Packet, Unconnected Send,
 * Forward Open/Close, the Identity object, the Symbol object's tag list)
 * and PCCC in CIP (Execute PCCC: typed read, write and masked write of N7,
 * F8 and B3).  The server side only, on the frames plc.c gathers; every
 * layout it parses, every map and every status it answers with is in
 * docs/enip.md.
 *
 * Everything on the wire is little-endian.  A frame is answered whole or
 * refused with a status; nothing here trusts a length it has not checked
 * against the bytes that carry it.
 */
#define _GNU_SOURCE
#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <stdint.h>
#include <string.h>
#include <strings.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "field/drl_field.h"
#include "plc.h"

/* the Modbus float packing the registers use (plc.c's) */
static const drl_mb_point f32pt = {0, DRL_MB_INPUT, 0, DRL_MB_F32, DRL_MB_ABCD, 1, 0};

static unsigned get16(const uint8_t *p) { return (unsigned)p[0] | (unsigned)p[1] << 8; }
static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static void put16(uint8_t *p, unsigned v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
static void put32(uint8_t *p, uint32_t v)
{
    put16(p, v & 0xFFFF);
    put16(p + 2, v >> 16);
}
static float getf(const uint8_t *p)
{
    uint32_t u = get32(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static void putf(uint8_t *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    put32(p, u);
}

/* ---- the identity we answer with: no vendor's product (vendor id 0 is
 * ODVA's "reserved", so it claims none), a generic PLC device type */
#define ID_VENDOR 0
#define ID_DEVTYPE 0x0E /* programmable logic controller */
#define ID_PRODUCT 1
#define ID_REV_MAJOR 1
#define ID_REV_MINOR 0
#define ID_STATUS 0x0064 /* configured; extended status 6: run */
#define ID_SERIAL 0x44524C31u
static const char id_name[] = "drl plc virtual drill";

/* ---- the image */
static uint32_t rnd32(plc_enip *e)
{
    uint32_t v = 0;
    for (;;) {
        if (getrandom(&v, sizeof v, GRND_NONBLOCK) != (ssize_t)sizeof v) {
            /* no entropy yet: a generator seeded from the clock */
            e->rng = e->rng * 6364136223846793005ULL + 1442695040888963407ULL;
            v = (uint32_t)(e->rng >> 32);
        }
        if (v) return v;
    }
}

void plc_enip_init(plc_enip *e, uint16_t *in, uint16_t *hold, uint8_t *coil, uint8_t *dinput,
                   const char *bind, int port)
{
    memset(e, 0, sizeof *e);
    e->in = in;
    e->hold = hold;
    e->coil = coil;
    e->dinput = dinput;
    struct in_addr a;
    e->ip = inet_pton(AF_INET, bind, &a) == 1 ? ntohl(a.s_addr) : 0;
    e->port = (uint16_t)port;
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    e->rng = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 20) ^ (uint64_t)getpid();
    e->writes_seen = in[26];
}

/* a 16-bit register as an INT: the Modbus map's NaN (and saturation)
 * mark 65535 reads -1, a value past an INT's range 32767 */
static int16_t as_int(uint16_t r) { return r == 65535 ? -1 : r > 32767 ? 32767 : (int16_t)r; }

/* Modbus's writes since the count was last taken */
static void take_writes(plc_enip *e)
{
    e->writes += (uint16_t)(e->in[26] - e->writes_seen);
    e->writes_seen = e->in[26];
    e->n7[8] = (int16_t)e->in[26];
}

void plc_enip_publish(plc_enip *e, unsigned beat)
{
    const uint16_t *r = e->in;
    for (int i = 0; i < 9; i++) e->f8[i] = (float)drl_mb_decode(&f32pt, r + 2 * i);
    e->n7[0] = (int16_t)r[18];
    e->n7[1] = (int16_t)r[19];
    for (int i = 2; i < 8; i++) e->n7[i] = as_int(r[18 + i]);
    take_writes(e);
    e->f8[10] = (float)drl_mb_decode(&f32pt, e->hold + 0);
    e->f8[11] = (float)drl_mb_decode(&f32pt, e->hold + 2);
    e->n7[10] = as_int(e->hold[4]);
    e->n7[11] = as_int(e->hold[5]);
    e->b3[0] = (uint16_t)((e->coil[0] ? 1 : 0) | (e->dinput[0] ? 2 : 0));
    e->beat = (uint32_t)beat;
}

static void count_write(plc_enip *e)
{
    take_writes(e);
    e->in[26]++;
    e->writes_seen++;
    e->writes++;
    e->n7[8] = (int16_t)e->in[26];
}

/* the writable elements, as the plant takes them: a feed or rpm
 * set-point (a float in holding registers 0-3, the INTs in 4 and 5, an
 * INT replacing its float as on Modbus; a negative INT is taken as 0) and
 * the enable bit (coil 0) */
static void set_float(plc_enip *e, int i, float v)
{
    (void)drl_mb_encode(&f32pt, v, e->hold + 2 * (i - 10));
    e->f8[i] = (float)drl_mb_decode(&f32pt, e->hold + 2 * (i - 10));
}
static void set_int(plc_enip *e, int i, int v)
{
    uint16_t u = (uint16_t)(v < 0 ? 0 : v);
    e->hold[4 + (i - 10)] = u;
    e->n7[i] = (int16_t)u;
    set_float(e, i, i == 10 ? (float)u : (float)(u / 10.0));
}
static void set_enable(plc_enip *e, int on)
{
    e->coil[0] = on ? 1 : 0;
    e->b3[0] = (uint16_t)((e->b3[0] & ~1u) | (on ? 1u : 0u));
}

/* ---- the PCCC files: number, type code, element size, elements */
typedef struct { int num, type, esize, n; } pfile;
static const pfile files[] = {{3, 0x85, 2, 4}, {7, 0x89, 2, 16}, {8, 0x8A, 4, 16}};

static const pfile *find_file(int num)
{
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        if (files[i].num == num) return &files[i];
    return NULL;
}

/* a file's bytes as the wire carries them */
static void file_bytes(const plc_enip *e, const pfile *f, uint8_t *b)
{
    for (int i = 0; i < f->n; i++) {
        if (f->num == 8) putf(b + 4 * i, e->f8[i]);
        else if (f->num == 7) put16(b + 2 * i, (uint16_t)e->n7[i]);
        else put16(b + 2 * i, e->b3[i]);
    }
}

/* element i of file f is to become the bytes at b: 0, or -1 when it is
 * read-only and would change (nothing is written then: check first) */
static int elem_check(const plc_enip *e, const pfile *f, int i, const uint8_t *b)
{
    uint8_t cur[64];
    file_bytes(e, f, cur);
    int same = !memcmp(cur + f->esize * i, b, (size_t)f->esize);
    if (f->num == 3) /* B3:0/0 alone is writable */
        return i == 0 ? (((get16(b) ^ e->b3[0]) & ~1u) ? -1 : 0) : same ? 0 : -1;
    if (i == 10 || i == 11) return 0;
    return same ? 0 : -1;
}

static void elem_write(plc_enip *e, const pfile *f, int i, const uint8_t *b)
{
    if (f->num == 3) {
        if (i == 0) set_enable(e, get16(b) & 1);
    } else if (i == 10 || i == 11) {
        if (f->num == 8) set_float(e, i, getf(b));
        else set_int(e, i, (int16_t)get16(b));
    }
}

/* ---- the Logix tags: each names an element of the files, or a count */
enum { T_BOOL = 0xC1, T_SINT = 0xC2, T_INT = 0xC3, T_DINT = 0xC4, T_REAL = 0xCA };
enum { S_F8, S_N7, S_B3, S_BEAT, S_WRITES };
typedef struct { const char *name; int type, src, idx, rw; } etag;
static const etag tags[] = {
    {"T", T_REAL, S_F8, 0, 0},          {"Depth", T_REAL, S_F8, 1, 0},
    {"Feed", T_REAL, S_F8, 2, 0},       {"Rpm", T_REAL, S_F8, 3, 0},
    {"Prot", T_REAL, S_F8, 4, 0},       {"Rop", T_REAL, S_F8, 5, 0},
    {"Rn", T_REAL, S_F8, 6, 0},         {"FeedSpEcho", T_REAL, S_F8, 7, 0},
    {"RpmSpEcho", T_REAL, S_F8, 8, 0},  {"Heartbeat", T_DINT, S_BEAT, 0, 0},
    {"Status", T_INT, S_N7, 1, 0},      {"Ready", T_BOOL, S_B3, 1, 0},
    {"FeedPsi", T_INT, S_N7, 2, 0},     {"RpmX10", T_INT, S_N7, 3, 0},
    {"WriteCount", T_DINT, S_WRITES, 0, 0},
    {"FeedSp", T_REAL, S_F8, 10, 1},    {"RpmSp", T_REAL, S_F8, 11, 1},
    {"FeedSpPsi", T_INT, S_N7, 10, 1},  {"RpmSpX10", T_INT, S_N7, 11, 1},
    {"Enable", T_BOOL, S_B3, 0, 1},
};
#define NTAGS ((int)(sizeof tags / sizeof tags[0]))

static int type_size(int t) { return t == T_REAL || t == T_DINT ? 4 : t == T_INT ? 2 : 1; }

static const etag *find_tag(const uint8_t *name, int n)
{
    for (int i = 0; i < NTAGS; i++)
        if ((int)strlen(tags[i].name) == n && !strncasecmp(tags[i].name, (const char *)name, (size_t)n))
            return &tags[i];
    return NULL;
}

/* a tag's value as its type's bytes; their count */
static int tag_value(plc_enip *e, const etag *t, uint8_t *b)
{
    switch (t->src) {
    case S_F8: putf(b, e->f8[t->idx]); return 4;
    case S_N7: put16(b, (uint16_t)e->n7[t->idx]); return 2;
    case S_B3: b[0] = (e->b3[0] >> t->idx) & 1; return 1;
    case S_BEAT: put32(b, e->beat); return 4;
    default: take_writes(e); put32(b, e->writes); return 4;
    }
}

static void tag_write(plc_enip *e, const etag *t, const uint8_t *b)
{
    if (t->src == S_F8) set_float(e, t->idx, getf(b));
    else if (t->src == S_N7) set_int(e, t->idx, (int16_t)get16(b));
    else set_enable(e, b[0] != 0);
}

/* ---- CIP */
enum {
    ST_OK = 0x00, ST_CONN = 0x01, ST_PATH = 0x04, ST_DEST = 0x05, ST_PARTIAL = 0x06,
    ST_SERVICE = 0x08, ST_PRIV = 0x0F, ST_TOOBIG = 0x11, ST_SHORT = 0x13, ST_ATTR = 0x14,
    ST_LONG = 0x15, ST_EMBEDDED = 0x1E, ST_PARAM = 0x20, ST_GENERAL = 0xFF
};
#define CIP_MAX 900 /* the longest CIP reply made (and a tag list's, 480) */

/* a request's path: logical segments and at most one symbol */
typedef struct {
    int cls, inst, attr;       /* -1: not given */
    const uint8_t *sym;
    int nsym;
} cpath;

/* 0, or -1 when the path is not one we parse */
static int parse_path(const uint8_t *p, int n, cpath *c)
{
    c->cls = c->inst = c->attr = -1;
    c->sym = NULL;
    c->nsym = 0;
    int i = 0;
    while (i < n) {
        int seg = p[i], v, *dst;
        if (seg == 0x91) { /* ANSI extended symbol, padded to a word */
            if (c->sym || c->cls >= 0 || i + 2 > n) return -1;
            int len = p[i + 1];
            if (len == 0 || i + 2 + len + (len & 1) > n) return -1;
            c->sym = p + i + 2;
            c->nsym = len;
            i += 2 + len + (len & 1);
            continue;
        }
        switch (seg & 0xFC) {
        case 0x20: dst = &c->cls; break;
        case 0x24: dst = &c->inst; break;
        case 0x30: dst = &c->attr; break;
        default: return -1; /* member, element, port, data: not ours */
        }
        if (c->sym) return -1;
        switch (seg & 3) {
        case 0:
            if (i + 2 > n) return -1;
            v = p[i + 1];
            i += 2;
            break;
        case 1:
            if (i + 4 > n) return -1;
            v = (int)get16(p + i + 2);
            i += 4;
            break;
        default: return -1;
        }
        *dst = v;
    }
    return 0;
}

/* a reply's header: service, general status, extended status words */
static int reply_head(uint8_t *r, int svc, int st, const unsigned *ext, int next)
{
    r[0] = (uint8_t)(svc | 0x80);
    r[1] = 0;
    r[2] = (uint8_t)st;
    r[3] = (uint8_t)next;
    for (int i = 0; i < next; i++) put16(r + 4 + 2 * i, ext[i]);
    return 4 + 2 * next;
}
static int reply_st(uint8_t *r, int svc, int st) { return reply_head(r, svc, st, NULL, 0); }
static int reply_ext(uint8_t *r, int svc, unsigned ext)
{
    return reply_head(r, svc, ST_GENERAL, &ext, 1);
}

/* where a request was found: inside an Unconnected Send, a Multiple
 * Service Packet */
enum { IN_SEND = 1, IN_MSP = 2 };
static int cip(plc_enip *e, plc_enip_sess *s, const uint8_t *q, int n, uint8_t *r, int in);

/* ---- the tag services: Read Tag, Write Tag, Read Modify Write Tag */
static int tag_service(plc_enip *e, int svc, const etag *t, const uint8_t *d, int nd, uint8_t *r)
{
    int sz = type_size(t->type);
    if (svc == 0x4C) { /* Read Tag: element count */
        if (nd < 2) return reply_st(r, svc, ST_SHORT);
        if (nd > 2) return reply_st(r, svc, ST_LONG);
        if (get16(d) != 1) return reply_ext(r, svc, 0x2105); /* past the end: a scalar */
        int k = reply_st(r, svc, ST_OK);
        put16(r + k, (unsigned)t->type);
        return k + 2 + tag_value(e, t, r + k + 2);
    }
    if (svc == 0x4D) { /* Write Tag: type, count, value */
        count_write(e);
        if (nd < 4) return reply_st(r, svc, ST_SHORT);
        if (get16(d) != (unsigned)t->type) return reply_ext(r, svc, 0x2107);
        if (get16(d + 2) != 1) return reply_ext(r, svc, 0x2105);
        if (nd < 4 + sz) return reply_st(r, svc, ST_SHORT);
        if (nd > 4 + sz) return reply_st(r, svc, ST_LONG);
        if (!t->rw) return reply_st(r, svc, ST_PRIV);
        tag_write(e, t, d + 4);
        return reply_st(r, svc, ST_OK);
    }
    if (svc == 0x4E) { /* Read Modify Write: mask size, OR mask, AND mask */
        count_write(e);
        if (nd < 2) return reply_st(r, svc, ST_SHORT);
        if (t->type != T_INT || get16(d) != 2) return reply_ext(r, svc, 0x2107);
        if (nd < 6) return reply_st(r, svc, ST_SHORT);
        if (nd > 6) return reply_st(r, svc, ST_LONG);
        if (!t->rw) return reply_st(r, svc, ST_PRIV);
        uint8_t b[2];
        put16(b, (((uint16_t)e->n7[t->idx] | get16(d + 2)) & get16(d + 4)) & 0xFFFF);
        tag_write(e, t, b);
        return reply_st(r, svc, ST_OK);
    }
    return reply_st(r, svc, ST_SERVICE);
}

/* ---- Multiple Service Packet: count, offsets (from the count), requests */
static int msp(plc_enip *e, plc_enip_sess *s, const uint8_t *d, int nd, uint8_t *r, int in)
{
    if (nd < 2) return reply_st(r, 0x0A, ST_SHORT);
    int cnt = (int)get16(d);
    if (nd < 2 + 2 * cnt) return reply_st(r, 0x0A, ST_SHORT);
    for (int i = 0; i < cnt; i++) {
        int a = (int)get16(d + 2 + 2 * i), b = i + 1 < cnt ? (int)get16(d + 4 + 2 * i) : nd;
        if (a < 2 + 2 * cnt || b > nd || b - a < 2) return reply_st(r, 0x0A, ST_PARAM);
    }
    int k = reply_st(r, 0x0A, ST_OK), any = 0;
    uint8_t *o = r + k;
    int pos = 2 + 2 * cnt;
    if (k + pos > CIP_MAX) return reply_st(r, 0x0A, ST_TOOBIG);
    put16(o, (unsigned)cnt);
    for (int i = 0; i < cnt; i++) {
        int a = (int)get16(d + 2 + 2 * i), b = i + 1 < cnt ? (int)get16(d + 4 + 2 * i) : nd;
        uint8_t one[CIP_MAX];
        int m = cip(e, s, d + a, b - a, one, in | IN_MSP);
        if (k + pos + m > CIP_MAX) return reply_st(r, 0x0A, ST_TOOBIG);
        if (one[2]) any = 1;
        put16(o + 2 + 2 * i, (unsigned)pos);
        memcpy(o + pos, one, (size_t)m);
        pos += m;
    }
    if (any) r[2] = ST_EMBEDDED;
    return k + pos;
}

/* ---- the Identity object (class 1, instance 1) */
static int identity(int svc, const cpath *c, int nd, uint8_t *r)
{
    if (c->inst != 1 && !(c->inst == 0 && svc == 0x0E)) return reply_st(r, svc, ST_DEST);
    if (svc != 0x01 && svc != 0x0E) return reply_st(r, svc, ST_SERVICE);
    if (nd) return reply_st(r, svc, ST_LONG);
    int k = reply_st(r, svc, ST_OK), a = svc == 0x01 ? 0 : c->attr;
    uint8_t *o = r + k;
    if (c->inst == 0) { /* the class: its revision alone */
        if (a != 1) return reply_st(r, svc, ST_ATTR);
        put16(o, 1);
        return k + 2;
    }
    int n = (int)sizeof id_name - 1;
    switch (a) {
    case 0:
        put16(o, ID_VENDOR);
        put16(o + 2, ID_DEVTYPE);
        put16(o + 4, ID_PRODUCT);
        o[6] = ID_REV_MAJOR;
        o[7] = ID_REV_MINOR;
        put16(o + 8, ID_STATUS);
        put32(o + 10, ID_SERIAL);
        o[14] = (uint8_t)n;
        memcpy(o + 15, id_name, (size_t)n);
        return k + 15 + n;
    case 1: put16(o, ID_VENDOR); return k + 2;
    case 2: put16(o, ID_DEVTYPE); return k + 2;
    case 3: put16(o, ID_PRODUCT); return k + 2;
    case 4: o[0] = ID_REV_MAJOR; o[1] = ID_REV_MINOR; return k + 2;
    case 5: put16(o, ID_STATUS); return k + 2;
    case 6: put32(o, ID_SERIAL); return k + 4;
    case 7: o[0] = (uint8_t)n; memcpy(o + 1, id_name, (size_t)n); return k + 1 + n;
    default: return reply_st(r, svc, ST_ATTR);
    }
}

/* ---- the Symbol object (class 0x6B): Get Instance Attribute List from
 * an instance on, instances 1.. the tags in their order; attributes 1
 * name, 2 type, 7 element size, 8 dimensions */
static int tag_list(const cpath *c, const uint8_t *d, int nd, uint8_t *r)
{
    const int svc = 0x55;
    if (nd < 2) return reply_st(r, svc, ST_SHORT);
    int na = (int)get16(d);
    if (na < 1 || na > 8) return reply_st(r, svc, ST_PARAM);
    if (nd < 2 + 2 * na) return reply_st(r, svc, ST_SHORT);
    if (nd > 2 + 2 * na) return reply_st(r, svc, ST_LONG);
    int esz = 4;
    for (int j = 0; j < na; j++) {
        unsigned a = get16(d + 2 + 2 * j);
        if (a == 1) esz += 2 + 16;
        else if (a == 2 || a == 7) esz += 2;
        else if (a == 8) esz += 12;
        else return reply_st(r, svc, ST_ATTR);
    }
    int k = reply_st(r, svc, ST_OK), pos = k;
    for (int i = c->inst < 1 ? 0 : c->inst - 1; i < NTAGS; i++) {
        if (pos + esz > 480) {
            r[2] = ST_PARTIAL;
            break;
        }
        put32(r + pos, (uint32_t)(i + 1));
        pos += 4;
        for (int j = 0; j < na; j++) {
            unsigned a = get16(d + 2 + 2 * j);
            int n = (int)strlen(tags[i].name);
            if (a == 1) {
                put16(r + pos, (unsigned)n);
                memcpy(r + pos + 2, tags[i].name, (size_t)n);
                pos += 2 + n;
            } else if (a == 2) {
                put16(r + pos, (unsigned)tags[i].type);
                pos += 2;
            } else if (a == 7) {
                put16(r + pos, (unsigned)type_size(tags[i].type));
                pos += 2;
            } else {
                memset(r + pos, 0, 12);
                pos += 12;
            }
        }
    }
    return pos;
}

/* ---- PCCC: Execute PCCC (class 0x67) carries a requester id, then the
 * command: CMD, STS, TNS, FNC and the function's fields */
#define STS_OK 0x00
#define STS_ILLEGAL 0x10 /* illegal command or format */
#define STS_EXT 0xF0     /* the error is in EXT STS */
#define EXT_PRIV 0x0B    /* access denied, improper privilege */

/* an address field: a byte, or 0xFF and a 16-bit value; -1 past n */
static int addr_field(const uint8_t *p, int n, int *i)
{
    if (*i >= n) return -1;
    int v = p[(*i)++];
    if (v != 0xFF) return v;
    if (*i + 2 > n) return -1;
    v = (int)get16(p + *i);
    *i += 2;
    return v;
}

/* one PCCC command c of n bytes (from CMD on): its reply's status, and
 * its data into o (*no bytes) */
static int pccc_cmd(plc_enip *e, const uint8_t *c, int n, uint8_t *o, int *no, int *ext)
{
    *no = 0;
    if (c[0] == 0x06 && n >= 5 && c[4] == 0x00) { /* echo */
        if (n - 5 > 243) return STS_ILLEGAL;
        memcpy(o, c + 5, (size_t)(n - 5));
        *no = n - 5;
        return STS_OK;
    }
    if (c[0] != 0x0F || n < 5) return STS_ILLEGAL;
    int fnc = c[4];
    if (fnc != 0xA2 && fnc != 0xAA && fnc != 0xAB) return STS_ILLEGAL;
    if (fnc != 0xA2) count_write(e);
    int i = 5;
    if (i >= n) return STS_ILLEGAL;
    int size = c[i++];
    int fnum = addr_field(c, n, &i);
    if (fnum < 0 || i >= n) return STS_ILLEGAL;
    int ftype = c[i++];
    int elem = addr_field(c, n, &i), sub = addr_field(c, n, &i);
    if (elem < 0 || sub < 0) return STS_ILLEGAL;
    const pfile *f = find_file(fnum);
    /* the file, of its type; element and sub-element inside it */
    if (!f || f->type != ftype || sub != 0 || size < 1) return STS_ILLEGAL;
    int off = elem * f->esize, fbytes = f->esize * f->n;
    if (elem >= f->n || off + size > fbytes) return STS_ILLEGAL;
    uint8_t cur[64], neu[64];
    file_bytes(e, f, cur);
    if (fnc == 0xA2) {
        if (i != n) return STS_ILLEGAL;
        memcpy(o, cur + off, (size_t)size);
        *no = size;
        return STS_OK;
    }
    /* a write: whole elements, the data (AA) or mask and data (AB) */
    if (size % f->esize || n - i != (fnc == 0xAA ? size : 2 * size)) return STS_ILLEGAL;
    memcpy(neu, cur, sizeof cur);
    for (int j = 0; j < size; j++) {
        if (fnc == 0xAA) neu[off + j] = c[i + j];
        else {
            uint8_t m = c[i + j], v = c[i + size + j];
            neu[off + j] = (uint8_t)((cur[off + j] & ~m) | (v & m));
        }
    }
    for (int x = elem; x < elem + size / f->esize; x++)
        if (elem_check(e, f, x, neu + f->esize * x)) {
            *ext = EXT_PRIV;
            return STS_EXT;
        }
    for (int x = elem; x < elem + size / f->esize; x++) elem_write(e, f, x, neu + f->esize * x);
    return STS_OK;
}

static int exec_pccc(plc_enip *e, const uint8_t *d, int nd, uint8_t *r)
{
    const int svc = 0x4B;
    if (nd < 1) return reply_st(r, svc, ST_SHORT);
    int idl = d[0];
    if (idl < 7) return reply_st(r, svc, ST_PARAM);
    if (nd < idl + 4) return reply_st(r, svc, ST_SHORT);
    const uint8_t *c = d + idl;
    int n = nd - idl, ext = 0, no = 0;
    if (n > 250) return reply_st(r, svc, ST_LONG);
    int k = reply_st(r, svc, ST_OK);
    memcpy(r + k, d, (size_t)idl); /* the requester id, echoed */
    k += idl;
    uint8_t data[256];
    int sts = pccc_cmd(e, c, n, data, &no, &ext);
    r[k++] = (uint8_t)(c[0] | 0x40);
    r[k++] = (uint8_t)sts;
    r[k++] = c[2];
    r[k++] = c[3];
    if (sts == STS_EXT) r[k++] = (uint8_t)ext;
    memcpy(r + k, data, (size_t)no);
    return k + no;
}

/* ---- the Connection Manager (class 6): Unconnected Send, Forward Open,
 * Forward Close */

/* port segments (port 1, any link address) then, when mr, the Message
 * Router's class 2 instance 1: 0, or -1 with the extended status */
static int route_path(const uint8_t *p, int n, int mr, unsigned *ext)
{
    int i = 0;
    while (i < n && (p[i] & 0xE0) == 0) { /* a port segment */
        int seg = p[i];
        if ((seg & 0x0F) != 1) {
            *ext = 0x0311; /* invalid port */
            return -1;
        }
        if (seg & 0x10) { /* an extended link address: size, address, pad */
            if (i + 2 > n) break;
            i += 2 + p[i + 1] + (p[i + 1] & 1);
        } else
            i += 2;
        if (i > n) break;
    }
    static const uint8_t router[4] = {0x20, 0x02, 0x24, 0x01};
    if (i == n && !mr) return 0;
    if (i <= n && mr && n - i == 4 && !memcmp(p + i, router, 4)) return 0;
    *ext = 0x0315; /* invalid segment in the path */
    return -1;
}

static int unconnected_send(plc_enip *e, plc_enip_sess *s, const uint8_t *d, int nd, uint8_t *r,
                            int in)
{
    const int svc = 0x52;
    if (in) return reply_st(r, svc, ST_SERVICE); /* one hop, first */
    if (nd < 4) return reply_st(r, svc, ST_SHORT);
    int m = (int)get16(d + 2), at = 4 + m + (m & 1);
    if (m < 2 || at + 2 > nd) return reply_st(r, svc, ST_SHORT);
    int words = d[at];
    if (at + 2 + 2 * words != nd) return reply_st(r, svc, at + 2 + 2 * words > nd ? ST_SHORT : ST_LONG);
    unsigned ext = 0;
    if (route_path(d + at + 2, 2 * words, 0, &ext)) {
        int k = reply_head(r, svc, ST_CONN, &ext, 1);
        r[k++] = 0; /* the remaining path size */
        r[k++] = 0;
        return k;
    }
    /* delivered: the reply is the embedded request's own */
    return cip(e, s, d + 4, m, r, in | IN_SEND);
}

static int fwd_fail(uint8_t *r, int svc, unsigned ext, const uint8_t *ids)
{
    int k = reply_head(r, svc, ST_CONN, &ext, 1);
    memcpy(r + k, ids, 8); /* serial, vendor, originator's serial */
    r[k + 8] = 0;
    r[k + 9] = 0;
    return k + 10;
}

static int forward_open(plc_enip *e, plc_enip_sess *s, const uint8_t *d, int nd, uint8_t *r,
                        int in)
{
    const int svc = 0x54;
    if ((in & IN_MSP) || !s) return reply_st(r, svc, ST_SERVICE);
    if (nd < 36) return reply_st(r, svc, ST_SHORT);
    int words = d[35];
    if (nd != 36 + 2 * words) return reply_st(r, svc, nd < 36 + 2 * words ? ST_SHORT : ST_LONG);
    const uint8_t *ids = d + 10;
    unsigned ext = 0;
    if ((d[34] & 0x0F) != 3) return fwd_fail(r, svc, 0x0103, ids); /* class 3 alone */
    if (route_path(d + 36, 2 * words, 1, &ext)) return fwd_fail(r, svc, ext, ids);
    int free_at = -1;
    for (int i = 0; i < PLC_ENIP_NCONN; i++) {
        if (!s->conn[i].used) {
            if (free_at < 0) free_at = i;
            continue;
        }
        if (s->conn[i].serial == get16(d + 10) && s->conn[i].vendor == get16(d + 12) &&
            s->conn[i].oserial == get32(d + 14))
            return fwd_fail(r, svc, 0x0100, ids); /* in use */
    }
    if (free_at < 0) return fwd_fail(r, svc, 0x0113, ids); /* out of connections */
    plc_enip_conn *c = &s->conn[free_at];
    c->used = 1;
    c->ot = rnd32(e);
    c->to = get32(d + 6);
    c->serial = (uint16_t)get16(d + 10);
    c->vendor = (uint16_t)get16(d + 12);
    c->oserial = get32(d + 14);
    int k = reply_st(r, svc, ST_OK);
    put32(r + k, c->ot);
    put32(r + k + 4, c->to);
    memcpy(r + k + 8, ids, 8);
    memcpy(r + k + 16, d + 22, 4); /* the actual intervals: as asked */
    memcpy(r + k + 20, d + 28, 4);
    r[k + 24] = 0; /* no application reply */
    r[k + 25] = 0;
    return k + 26;
}

static int forward_close(plc_enip_sess *s, const uint8_t *d, int nd, uint8_t *r, int in)
{
    const int svc = 0x4E;
    if ((in & IN_MSP) || !s) return reply_st(r, svc, ST_SERVICE);
    if (nd < 12) return reply_st(r, svc, ST_SHORT);
    int words = d[10];
    if (nd != 12 + 2 * words) return reply_st(r, svc, nd < 12 + 2 * words ? ST_SHORT : ST_LONG);
    for (int i = 0; i < PLC_ENIP_NCONN; i++)
        if (s->conn[i].used && s->conn[i].serial == get16(d + 2) &&
            s->conn[i].vendor == get16(d + 4) && s->conn[i].oserial == get32(d + 6)) {
            s->conn[i].used = 0;
            int k = reply_st(r, svc, ST_OK);
            memcpy(r + k, d + 2, 8);
            r[k + 8] = 0;
            r[k + 9] = 0;
            return k + 10;
        }
    return fwd_fail(r, svc, 0x0107, d + 2); /* no such connection */
}

/* one CIP request q of n bytes, answered into r (at most CIP_MAX bytes):
 * the reply's length.  in: where it was found (IN_*); s NULL on a
 * connection (no Forward Open there). */
static int cip(plc_enip *e, plc_enip_sess *s, const uint8_t *q, int n, uint8_t *r, int in)
{
    if (n < 2) return reply_st(r, n ? q[0] & 0x7F : 0, ST_PATH);
    int svc = q[0], pb = 2 * q[1];
    if (svc & 0x80) return reply_st(r, svc & 0x7F, ST_SERVICE);
    if (2 + pb > n) return reply_st(r, svc, ST_PATH);
    const uint8_t *d = q + 2 + pb;
    int nd = n - 2 - pb;
    cpath c;
    if (parse_path(q + 2, pb, &c)) return reply_st(r, svc, ST_PATH);
    if (c.sym) {
        const etag *t = find_tag(c.sym, c.nsym);
        if (!t) return reply_st(r, svc, ST_PATH);
        return tag_service(e, svc, t, d, nd, r);
    }
    switch (c.cls) {
    case 0x01: return identity(svc, &c, nd, r);
    case 0x02:
        if (c.inst != 1) return reply_st(r, svc, ST_DEST);
        if (svc != 0x0A) return reply_st(r, svc, ST_SERVICE);
        if (in & IN_MSP) return reply_st(r, svc, ST_SERVICE); /* no nesting */
        return msp(e, s, d, nd, r, in);
    case 0x06:
        if (c.inst != 1) return reply_st(r, svc, ST_DEST);
        if (svc == 0x52) return unconnected_send(e, s, d, nd, r, in);
        if (svc == 0x54) return forward_open(e, s, d, nd, r, in);
        if (svc == 0x4E) return forward_close(s, d, nd, r, in);
        return reply_st(r, svc, ST_SERVICE);
    case 0x67:
        if (c.inst != 1) return reply_st(r, svc, ST_DEST);
        if (svc != 0x4B) return reply_st(r, svc, ST_SERVICE);
        return exec_pccc(e, d, nd, r);
    case 0x6B:
        if (c.inst < 0) return reply_st(r, svc, ST_DEST);
        if (svc != 0x55) return reply_st(r, svc, ST_SERVICE);
        return tag_list(&c, d, nd, r);
    default: return reply_st(r, svc, ST_DEST);
    }
}

/* ---- the encapsulation: a 24-byte header (command, length, session
 * handle, status, sender context, options), then length bytes */
enum {
    E_OK = 0x0000, E_COMMAND = 0x0001, E_DATA = 0x0003, E_SESSION = 0x0064,
    E_LENGTH = 0x0065, E_VERSION = 0x0069
};

static int encap_reply(uint8_t *r, int status, int len)
{
    put16(r + 2, (unsigned)len);
    put32(r + 8, (uint32_t)status);
    return 24 + len;
}

/* the identity item of ListIdentity: 0x0C */
static int identity_item(const plc_enip *e, uint8_t *o)
{
    int n = (int)sizeof id_name - 1;
    put16(o, 1); /* one item */
    put16(o + 2, 0x000C);
    uint8_t *p = o + 6;
    put16(p, 1); /* protocol version */
    p[2] = 0; /* socket address, big-endian: AF_INET, port, address */
    p[3] = AF_INET;
    p[4] = (uint8_t)(e->port >> 8);
    p[5] = (uint8_t)e->port;
    p[6] = (uint8_t)(e->ip >> 24);
    p[7] = (uint8_t)(e->ip >> 16);
    p[8] = (uint8_t)(e->ip >> 8);
    p[9] = (uint8_t)e->ip;
    memset(p + 10, 0, 8);
    put16(p + 18, ID_VENDOR);
    put16(p + 20, ID_DEVTYPE);
    put16(p + 22, ID_PRODUCT);
    p[24] = ID_REV_MAJOR;
    p[25] = ID_REV_MINOR;
    put16(p + 26, ID_STATUS);
    put32(p + 28, ID_SERIAL);
    p[32] = (uint8_t)n;
    memcpy(p + 33, id_name, (size_t)n);
    p[33 + n] = 0x03; /* state: operational */
    put16(o + 4, (unsigned)(34 + n));
    return 6 + 34 + n;
}

/* SendRRData or SendUnitData: interface handle, timeout, two CPF items */
static int send_data(plc_enip *e, plc_enip_sess *s, int cmd, const uint8_t *d, int len, uint8_t *r)
{
    uint8_t *o = r + 24;
    if (len < 8 + 8) return encap_reply(r, E_LENGTH, 0);
    if (get32(d) != 0 || get16(d + 6) != 2) return encap_reply(r, E_DATA, 0);
    int t0 = (int)get16(d + 8), n0 = (int)get16(d + 10);
    if (16 + n0 > len) return encap_reply(r, E_LENGTH, 0);
    const uint8_t *i1 = d + 12 + n0;
    int t1 = (int)get16(i1), n1 = (int)get16(i1 + 2);
    if (16 + n0 + n1 != len) return encap_reply(r, E_LENGTH, 0);
    const uint8_t *msg = i1 + 4;
    memset(o, 0, 6); /* interface handle, timeout */
    put16(o + 6, 2);
    if (cmd == 0x006F) {
        if (t0 != 0x0000 || n0 != 0 || t1 != 0x00B2) return encap_reply(r, E_DATA, 0);
        put16(o + 8, 0x0000);
        put16(o + 10, 0);
        put16(o + 12, 0x00B2);
        int m = cip(e, s, msg, n1, o + 16, 0);
        put16(o + 14, (unsigned)m);
        return encap_reply(r, E_OK, 16 + m);
    }
    /* connected: the connection's id, then a sequence count and the request */
    if (t0 != 0x00A1 || n0 != 4 || t1 != 0x00B1 || n1 < 2) return encap_reply(r, E_DATA, 0);
    uint32_t id = get32(d + 12);
    int ci = -1;
    for (int i = 0; i < PLC_ENIP_NCONN; i++)
        if (s->conn[i].used && s->conn[i].ot == id) ci = i;
    if (ci < 0) return encap_reply(r, E_DATA, 0);
    put16(o + 8, 0x00A1);
    put16(o + 10, 4);
    put32(o + 12, s->conn[ci].to);
    put16(o + 16, 0x00B1);
    memcpy(o + 20, msg, 2);
    int m = cip(e, NULL, msg + 2, n1 - 2, o + 22, 0);
    put16(o + 18, (unsigned)(2 + m));
    return encap_reply(r, E_OK, 22 + m);
}

/* one whole frame q (24 + its length bytes) answered into r: the reply's
 * length (0: none) */
static int frame(plc_enip *e, plc_enip_sess *s, const uint8_t *q, uint8_t *r)
{
    int cmd = (int)get16(q), len = (int)get16(q + 2);
    uint32_t handle = get32(q + 4);
    const uint8_t *d = q + 24;
    if (get32(q + 20) != 0) return 0; /* options: such a frame is dropped */
    memcpy(r, q, 24); /* command, session, context as asked */
    put32(r + 8, 0);
    put32(r + 20, 0);
    switch (cmd) {
    case 0x0000: return 0; /* NOP: never answered */
    case 0x0004: /* ListServices: one, CIP over TCP */
        put16(r + 24, 1);
        put16(r + 26, 0x0100);
        put16(r + 28, 20);
        put16(r + 30, 1);
        put16(r + 32, 0x0020);
        memset(r + 34, 0, 16);
        memcpy(r + 34, "Communications", 14);
        return encap_reply(r, E_OK, 26);
    case 0x0063: return encap_reply(r, E_OK, identity_item(e, r + 24));
    case 0x0064: put16(r + 24, 0); return encap_reply(r, E_OK, 2);
    case 0x0065: /* RegisterSession: protocol version 1, options */
        if (len != 4) return encap_reply(r, E_LENGTH, 0);
        if (s->session) return encap_reply(r, E_COMMAND, 0);
        put16(r + 24, 1);
        put16(r + 26, 0);
        if (get16(d) != 1) return encap_reply(r, E_VERSION, 4);
        s->session = rnd32(e);
        put32(r + 4, s->session);
        return encap_reply(r, E_OK, 4);
    case 0x0066: /* UnRegisterSession: no reply, the connection closes */
    case 0x006F:
    case 0x0070:
        if (!s->session || handle != s->session) {
            s->closing = 1;
            return encap_reply(r, E_SESSION, 0);
        }
        if (cmd == 0x0066) {
            s->closing = 1;
            return 0;
        }
        return send_data(e, s, cmd, d, len, r);
    default: return encap_reply(r, E_COMMAND, 0);
    }
}

int plc_enip_serve(plc_enip *e, plc_enip_sess *s, uint8_t *in, int *nin, uint8_t *out, int *nout,
                   int cap)
{
    while (*nin >= 24 && !s->closing) {
        int n = 24 + (int)get16(in + 2);
        if (n > PLC_ENIP_FRAME) return -1;
        if (*nin < n || cap - *nout < PLC_ENIP_FRAME) return 0;
        *nout += frame(e, s, in, out + *nout);
        *nin -= n;
        memmove(in, in + n, (size_t)*nin);
    }
    return s->closing ? 1 : 0;
}

int plc_enip_listen(const char *addr, int port, int backlog)
{
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    if (inet_pton(AF_INET, addr, &a.sin_addr) != 1) {
        errno = EINVAL;
        return -1;
    }
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0), one = 1;
    if (fd < 0) return -1;
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) ||
        bind(fd, (struct sockaddr *)&a, sizeof a) || listen(fd, backlog)) {
        int err = errno;
        close(fd);
        errno = err;
        return -1;
    }
    return fd;
}
