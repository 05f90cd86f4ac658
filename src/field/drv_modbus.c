/* drv_modbus.c - the Modbus TCP driver: one point per signal, a register
 * or a bit, in any of the common types and word orders, over the checked
 * client of mbtcp.c */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "field/drv_plc.h"

int drl_mb_nregs(drl_mb_type t)
{
    return t == DRL_MB_U32 || t == DRL_MB_I32 || t == DRL_MB_F32 ? 2 : 1;
}

static uint16_t swab16(uint16_t x) { return (uint16_t)((x >> 8) | (x << 8)); }

/* the 32 bits of a two-register point, by its word order */
static uint32_t join32(drl_mb_order o, const uint16_t *r)
{
    uint16_t a = r[0], b = r[1];
    if (o == DRL_MB_BADC || o == DRL_MB_DCBA) { a = swab16(a); b = swab16(b); }
    return o == DRL_MB_ABCD || o == DRL_MB_BADC ? ((uint32_t)a << 16) | b
                                                : ((uint32_t)b << 16) | a;
}

static void split32(drl_mb_order o, uint32_t u, uint16_t *r)
{
    uint16_t hi = (uint16_t)(u >> 16), lo = (uint16_t)(u & 0xFFFF);
    if (o == DRL_MB_ABCD || o == DRL_MB_BADC) { r[0] = hi; r[1] = lo; }
    else { r[0] = lo; r[1] = hi; }
    if (o == DRL_MB_BADC || o == DRL_MB_DCBA) { r[0] = swab16(r[0]); r[1] = swab16(r[1]); }
}

double drl_mb_decode(const drl_mb_point *p, const unsigned short *r)
{
    double raw;
    uint16_t w = r[0];
    if (drl_mb_nregs(p->type) == 1 &&
        (p->order == DRL_MB_BADC || p->order == DRL_MB_DCBA))
        w = swab16(w);
    switch (p->type) {
    case DRL_MB_U16: raw = w; break;
    case DRL_MB_I16: raw = (int16_t)w; break;
    case DRL_MB_U32: raw = join32(p->order, r); break;
    case DRL_MB_I32: raw = (int32_t)join32(p->order, r); break;
    default: {
        uint32_t u = join32(p->order, r);
        float f;
        memcpy(&f, &u, sizeof f);
        /* no sensor reads a subnormal (below 1.2e-38): such a register is
         * garbage or uninitialised memory, not a value */
        raw = fpclassify(f) == FP_SUBNORMAL ? NAN : f;
    }
    }
    return p->scale * raw + p->offset;
}

int drl_mb_encode(const drl_mb_point *p, double v, unsigned short *r)
{
    if (p->type == DRL_MB_F32 && !isfinite(v)) {
        /* a float register holds NaN and the infinities as they are (a
         * virtual PLC publishing a fault); still not a usable value */
        float f = (float)v;
        uint32_t u;
        memcpy(&u, &f, sizeof u);
        split32(p->order, u, r);
        return -1;
    }
    double raw = (v - p->offset) / p->scale;
    int bad = !isfinite(raw);
    if (bad) raw = 0;
    double lo = 0, hi = 0;
    switch (p->type) {
    case DRL_MB_U16: lo = 0; hi = 65535; break;
    case DRL_MB_I16: lo = -32768; hi = 32767; break;
    case DRL_MB_U32: lo = 0; hi = 4294967295.0; break;
    case DRL_MB_I32: lo = -2147483648.0; hi = 2147483647.0; break;
    default: lo = -3.4e38; hi = 3.4e38; break;
    }
    if (raw < lo) { raw = lo; bad = 1; }
    if (raw > hi) { raw = hi; bad = 1; }
    if (p->type == DRL_MB_F32) {
        float f = (float)raw;
        uint32_t u;
        memcpy(&u, &f, sizeof u);
        split32(p->order, u, r);
    } else if (drl_mb_nregs(p->type) == 2) {
        double q = nearbyint(raw);
        uint32_t u = p->type == DRL_MB_I32 ? (uint32_t)(int32_t)q : (uint32_t)q;
        split32(p->order, u, r);
    } else {
        double q = nearbyint(raw);
        uint16_t w = p->type == DRL_MB_I16 ? (uint16_t)(int16_t)q : (uint16_t)q;
        if (p->order == DRL_MB_BADC || p->order == DRL_MB_DCBA) w = swab16(w);
        r[0] = w;
    }
    return bad ? -1 : 0;
}

static void mb_close(drl_drv *d)
{
    drl_drv_modbus *m = d->self;
    drl_mbtcp_close(&m->mb);
    m->connected = 0;
}

static drl_status mb_open(drl_drv *d, drl_err *err)
{
    drl_drv_modbus *m = d->self;
    mb_close(d);
    drl_status st = drl_mbtcp_open(&m->mb, m->c.host, m->c.port, m->c.unit,
                                   m->c.timeout, err);
    if (st) return st;
    m->connected = 1;
    drl_plc_connected(&m->ps);
    return DRL_OK;
}

/* the client closed the connection on anything but an exception reply */
static drl_status mb_fail(drl_drv *d, drl_status st, const char *what, int addr,
                          drl_err *err)
{
    drl_drv_modbus *m = d->self;
    if (m->mb.fd < 0) m->connected = 0;
    d->io_cut = m->mb.cut_off;
    char msg[sizeof err->msg];
    const char *why = err->msg;
    if (!strncmp(why, "modbus: ", 8)) why += 8;
    snprintf(msg, sizeof msg, "%s", why);
    return drl_err_set(err, st, "modbus: %s at %d: %s", what, addr, msg);
}

/* one table's points in one request when they span few enough addresses */
static drl_status read_table(drl_drv *d, drl_mb_table tab, uint16_t *regs,
                             uint8_t *bits, int *base, double deadline,
                             drl_err *err)
{
    drl_drv_modbus *m = d->self;
    int lo = 1 << 30, hi = -1;
    for (int i = 0; i < m->c.nread; i++) {
        const drl_mb_point *p = &m->c.read[i];
        if (p->table != tab) continue;
        int n = tab == DRL_MB_COIL || tab == DRL_MB_DISCRETE ? 1 : drl_mb_nregs(p->type);
        if (p->addr < lo) lo = p->addr;
        if (p->addr + n > hi) hi = p->addr + n;
    }
    *base = lo;
    if (hi < 0) return DRL_OK;
    static const int fc[4] = {4, 3, 1, 2}; /* by drl_mb_table */
    drl_status st = drl_mbtcp_read(&m->mb, fc[tab], lo, hi - lo, regs, bits,
                                   deadline, err);
    return st ? mb_fail(d, st, "read", lo, err) : DRL_OK;
}

static drl_status mb_read(drl_drv *d, double t, double *sens, int *fresh,
                          drl_err *err)
{
    drl_drv_modbus *m = d->self;
    (void)t;
    *fresh = 0;
    for (int i = 0; i < DRL_NCOLS; i++) sens[i] = NAN;
    if (!m->connected)
        return drl_err_set(err, DRL_EIO, "modbus: not connected");
    /* the period's reads share one time-out: data that takes longer to
     * arrive is too old to control on, however it trickles in */
    double deadline = drl_mono() + m->c.timeout;
    /* the watchdog's expiry cuts the wait short, not the link */
    m->mb.cut = d->io_deadline;
    m->mb.cut_off = 0;
    d->io_cut = 0;
    /* spans are checked at init: at most 125 registers, 2000 bits */
    uint16_t regs[2][125];
    uint8_t bits[2][2000];
    int base[4];
    drl_status r;
    if ((r = read_table(d, DRL_MB_INPUT, regs[0], NULL, &base[0], deadline, err)) ||
        (r = read_table(d, DRL_MB_HOLDING, regs[1], NULL, &base[1], deadline, err)) ||
        (r = read_table(d, DRL_MB_COIL, NULL, bits[0], &base[2], deadline, err)) ||
        (r = read_table(d, DRL_MB_DISCRETE, NULL, bits[1], &base[3], deadline, err)))
        return r;
    drl_plc_read pr;
    drl_plc_read_init(&pr);
    for (int i = 0; i < m->c.nread; i++) {
        const drl_mb_point *p = &m->c.read[i];
        double v;
        int off = p->addr - base[p->table];
        if (p->table == DRL_MB_COIL || p->table == DRL_MB_DISCRETE)
            v = bits[p->table == DRL_MB_DISCRETE][off];
        else
            v = drl_mb_decode(p, regs[p->table == DRL_MB_HOLDING] + off);
        drl_plc_point(&pr, p->signal, v, sens);
    }
    *fresh = drl_plc_fresh(&m->ps, &pr);
    return DRL_OK;
}

static drl_status mb_write(drl_drv *d, double t, double feed, double rpm,
                           int in_control, drl_err *err)
{
    drl_drv_modbus *m = d->self;
    if (!m->connected)
        return drl_err_set(err, DRL_EIO, "modbus: not connected");
    double v[DRL_MB_MAXPT];
    for (int i = 0; i < m->c.nwrite; i++)
        v[i] = drl_plc_command(m->c.write[i].signal, feed, rpm, in_control);
    if (!drl_plc_due(&m->ps, v, m->c.nwrite, m->c.on_change, m->c.keepalive, t))
        return DRL_OK;
    double deadline = drl_mono() + m->c.timeout;
    m->mb.cut = d->io_deadline;
    m->mb.cut_off = 0;
    d->io_cut = 0;
    for (int i = 0; i < m->c.nwrite; i++) {
        const drl_mb_point *p = &m->c.write[i];
        uint16_t r[2];
        int n = 1, fc = 5;
        if (p->table == DRL_MB_COIL) {
            r[0] = v[i] != 0;
        } else {
            drl_mb_encode(p, v[i], r);
            n = drl_mb_nregs(p->type);
            fc = n == 1 ? 6 : 16;
        }
        drl_status st = drl_mbtcp_write(&m->mb, fc, p->addr, n, r, deadline, err);
        if (st) return mb_fail(d, st, "write", p->addr, err);
        m->ps.last_w[i] = v[i];
    }
    drl_plc_wrote(&m->ps, t);
    return DRL_OK;
}

static const drl_drv_ops mb_ops = {"modbus", mb_open, mb_read, mb_write, mb_close};

drl_status drl_drv_modbus_init(drl_drv *d, drl_drv_modbus *m,
                               const drl_mb_cfg *c, drl_err *err)
{
    memset(d, 0, sizeof *d);
    memset(m, 0, sizeof *m);
    drl_mbtcp_init(&m->mb);
    if (c->port < 1 || c->port > 65535)
        return drl_err_set(err, DRL_EINVAL, "modbus: port %d is not 1 to 65535",
                           c->port);
    if (c->unit < 0 || c->unit > 247)
        return drl_err_set(err, DRL_EINVAL, "modbus: unit %d is not 0 to 247",
                           c->unit);
    if (!(c->timeout > 0) || c->timeout > 60)
        return drl_err_set(err, DRL_EINVAL, "modbus: the timeout must be above 0 "
                           "and at most 60 s");
    if (c->nread < 1 || c->nread > DRL_MB_MAXPT || c->nwrite < 0 ||
        c->nwrite > DRL_MB_MAXPT)
        return drl_err_set(err, DRL_EINVAL, "modbus: 1 to %d points to read, 0 "
                           "to %d to write", DRL_MB_MAXPT, DRL_MB_MAXPT);
    for (int k = 0; k < 2; k++) {
        int n = k ? c->nwrite : c->nread;
        const drl_mb_point *pt = k ? c->write : c->read;
        int lo[4] = {1 << 30, 1 << 30, 1 << 30, 1 << 30}, hi[4] = {-1, -1, -1, -1};
        for (int i = 0; i < n; i++) {
            const drl_mb_point *p = &pt[i];
            int bit = p->table == DRL_MB_COIL || p->table == DRL_MB_DISCRETE;
            int nr = bit ? 1 : drl_mb_nregs(p->type);
            if (p->addr < 0 || p->addr + nr > 65536)
                return drl_err_set(err, DRL_EINVAL, "modbus: address %d is not 0 "
                                   "to 65535", p->addr);
            if (!bit && (!(p->scale != 0) || !isfinite(p->scale) ||
                         !isfinite(p->offset)))
                return drl_err_set(err, DRL_EINVAL, "modbus: at %d: the scale "
                                   "must be finite and not zero", p->addr);
            if (k && (p->table == DRL_MB_INPUT || p->table == DRL_MB_DISCRETE))
                return drl_err_set(err, DRL_EINVAL, "modbus: at %d: input "
                                   "registers and discrete inputs cannot be "
                                   "written", p->addr);
            if (p->addr < lo[p->table]) lo[p->table] = p->addr;
            if (p->addr + nr > hi[p->table]) hi[p->table] = p->addr + nr;
        }
        for (int t = 0; t < 4 && !k; t++) {
            int max = t >= 2 ? 2000 : 125;
            if (hi[t] >= 0 && hi[t] - lo[t] > max)
                return drl_err_set(err, DRL_EINVAL, "modbus: the %s read span "
                                   "addresses %d to %d, more than one request "
                                   "(%d) holds", t == 0 ? "input register" :
                                   t == 1 ? "holding register" : t == 2 ? "coil"
                                   : "discrete input", lo[t], hi[t] - 1, max);
        }
    }
    m->c = *c;
    drl_plc_init(&m->ps);
    int has[DRL_NCOLS] = {0};
    for (int i = 0; i < c->nread; i++)
        if (c->read[i].signal >= 0 && c->read[i].signal < DRL_NCOLS) has[c->read[i].signal] = 1;
    d->derive_rn = !has[8] && has[6] && has[5];
    d->ops = &mb_ops;
    d->self = m;
    d->realtime = 1;
    return DRL_OK;
}
