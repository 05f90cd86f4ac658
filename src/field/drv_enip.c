/* drv_enip.c - the EtherNet/IP driver: one point per signal, a Logix tag
 * or an SLC/MicroLogix file element, over the checked client of enip.c,
 * with the Modbus driver's freshness, ready, enable and write policy */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "field/drv_plc.h"

/* what a file element holds: F a REAL, N an INT, B a bit */
static drl_eip_type file_type(char f)
{
    return f == 'F' ? DRL_EIP_REAL : f == 'B' ? DRL_EIP_BOOL : DRL_EIP_INT;
}

static drl_eip_type pt_type(const drl_eip_point *p)
{
    return p->file ? file_type(p->file) : p->type;
}

double drl_eip_decode(const drl_eip_point *p, double raw)
{
    drl_eip_type t = pt_type(p);
    if (t == DRL_EIP_BOOL) return raw != 0;
    /* no sensor reads a subnormal (below 1.2e-38): such a REAL is garbage
     * or uninitialised memory, not a value */
    if (t == DRL_EIP_REAL && raw != 0 && fabs(raw) < FLT_MIN) return NAN;
    return p->scale * raw + p->offset;
}

int drl_eip_encode(const drl_eip_point *p, double v, double *raw)
{
    drl_eip_type t = pt_type(p);
    if (t == DRL_EIP_BOOL) {
        *raw = isnan(v) ? 0 : v != 0;
        return isnan(v) ? -1 : 0;
    }
    double r = (v - p->offset) / p->scale;
    int bad = 0;
    if (isnan(r)) { r = 0; bad = 1; }
    double lo, hi;
    switch (t) {
    case DRL_EIP_DINT: lo = -2147483648.0; hi = 2147483647.0; break;
    case DRL_EIP_INT: lo = -32768; hi = 32767; break;
    case DRL_EIP_SINT: lo = -128; hi = 127; break;
    default: lo = -FLT_MAX; hi = FLT_MAX; break;
    }
    if (r < lo) { r = lo; bad = 1; }
    if (r > hi) { r = hi; bad = 1; }
    *raw = t == DRL_EIP_REAL ? r : nearbyint(r);
    return bad ? -1 : 0;
}

static void ep_close(drl_drv *d)
{
    drl_drv_enip *m = d->self;
    drl_enip_close(&m->ep);
    m->connected = 0;
}

static drl_status ep_open(drl_drv *d, drl_err *err)
{
    drl_drv_enip *m = d->self;
    ep_close(d);
    drl_status st = drl_enip_open(&m->ep, m->c.host, m->c.port, m->c.slot,
                                  m->c.timeout, err);
    if (st) return st;
    m->connected = 1;
    drl_plc_connected(&m->ps);
    return DRL_OK;
}

/* the point's address for a message: "Feed" or "N7:3" */
static void pt_name(const drl_eip_point *p, char *b, size_t n)
{
    if (!p->file) snprintf(b, n, "%s", p->tag);
    else if (p->bit >= 0) snprintf(b, n, "%c%d:%d/%d", p->file, p->fnum, p->elem, p->bit);
    else snprintf(b, n, "%c%d:%d", p->file, p->fnum, p->elem);
}

/* the client closed the connection on anything but an error reply */
static drl_status ep_fail(drl_drv *d, drl_status st)
{
    drl_drv_enip *m = d->self;
    if (m->ep.fd < 0) m->connected = 0;
    d->io_cut = m->ep.cut_off;
    return st;
}

/* the elements a period reads of each file, one typed read a file */
typedef struct { char file; int fnum, lo, hi; } span;

static int spans_of(const drl_eip_point *pt, int n, span *sp)
{
    int ns = 0;
    for (int i = 0; i < n; i++) {
        const drl_eip_point *p = &pt[i];
        int k = 0;
        while (k < ns && !(sp[k].file == p->file && sp[k].fnum == p->fnum)) k++;
        if (k == ns) sp[ns++] = (span){p->file, p->fnum, p->elem, p->elem};
        if (p->elem < sp[k].lo) sp[k].lo = p->elem;
        if (p->elem > sp[k].hi) sp[k].hi = p->elem;
    }
    return ns;
}

static drl_status ep_read(drl_drv *d, double t, double *sens, int *fresh,
                          drl_err *err)
{
    drl_drv_enip *m = d->self;
    (void)t;
    *fresh = 0;
    for (int i = 0; i < DRL_NCOLS; i++) sens[i] = NAN;
    if (!m->connected) return drl_err_set(err, DRL_EIO, "enip: not connected");
    /* one time-out for the period's reads, as for Modbus */
    double deadline = drl_mono() + m->c.timeout;
    /* the watchdog's expiry cuts the wait short, not the link */
    m->ep.cut = d->io_deadline;
    m->ep.cut_off = 0;
    d->io_cut = 0;
    const drl_eip_cfg *c = &m->c;
    double raw[DRL_EIP_MAXPT];
    drl_status st;
    if (!c->pccc) {
        const char *names[DRL_EIP_MAXPT];
        drl_eip_type types[DRL_EIP_MAXPT];
        for (int i = 0; i < c->nread; i++) {
            names[i] = c->read[i].tag;
            types[i] = c->read[i].type;
        }
        st = drl_enip_read_tags(&m->ep, c->nread, names, types, raw, deadline, err);
        if (st) return ep_fail(d, st);
    } else {
        span sp[DRL_EIP_MAXPT];
        int ns = spans_of(c->read, c->nread, sp);
        double w[DRL_EIP_MAXPT][118]; /* spans are checked at init */
        for (int k = 0; k < ns; k++) {
            st = drl_enip_pccc_read(&m->ep, sp[k].file, sp[k].fnum, sp[k].lo,
                                    sp[k].hi - sp[k].lo + 1, w[k], deadline, err);
            if (st) return ep_fail(d, st);
        }
        for (int i = 0; i < c->nread; i++) {
            const drl_eip_point *p = &c->read[i];
            int k = 0;
            while (!(sp[k].file == p->file && sp[k].fnum == p->fnum)) k++;
            double x = w[k][p->elem - sp[k].lo];
            raw[i] = p->bit >= 0 ? (double)(((unsigned)x >> p->bit) & 1) : x;
        }
    }
    drl_plc_read r;
    drl_plc_read_init(&r);
    for (int i = 0; i < c->nread; i++) {
        const drl_eip_point *p = &c->read[i];
        double v = drl_eip_decode(p, raw[i]);
        drl_plc_point(&r, p->signal, v, sens);
    }
    *fresh = drl_plc_fresh(&m->ps, &r);
    return DRL_OK;
}

static drl_status ep_write(drl_drv *d, double t, double feed, double rpm,
                           int in_control, drl_err *err)
{
    drl_drv_enip *m = d->self;
    const drl_eip_cfg *c = &m->c;
    if (!m->connected) return drl_err_set(err, DRL_EIO, "enip: not connected");
    double v[DRL_EIP_MAXPT];
    for (int i = 0; i < c->nwrite; i++)
        v[i] = drl_plc_command(c->write[i].signal, feed, rpm, in_control);
    if (!drl_plc_due(&m->ps, v, c->nwrite, c->on_change, c->keepalive, t))
        return DRL_OK;
    double deadline = drl_mono() + c->timeout;
    m->ep.cut = d->io_deadline;
    m->ep.cut_off = 0;
    d->io_cut = 0;
    for (int i = 0; i < c->nwrite; i++) {
        const drl_eip_point *p = &c->write[i];
        /* no command is not a command: the PLC keeps the last one */
        if (!isfinite(v[i])) continue;
        double raw;
        drl_eip_encode(p, v[i], &raw);
        drl_status st;
        if (!p->file)
            st = drl_enip_write_tag(&m->ep, p->tag, p->type, raw, deadline, err);
        else if (p->bit >= 0)
            st = drl_enip_pccc_bit(&m->ep, p->fnum, p->elem, p->bit, raw != 0,
                                   deadline, err);
        else
            st = drl_enip_pccc_write(&m->ep, p->file, p->fnum, p->elem, raw,
                                     deadline, err);
        if (st) return ep_fail(d, st);
        m->ps.last_w[i] = v[i];
    }
    drl_plc_wrote(&m->ps, t);
    return DRL_OK;
}

static const drl_drv_ops ep_ops = {"enip", ep_open, ep_read, ep_write, ep_close};

static drl_status check_point(const drl_eip_cfg *c, const drl_eip_point *p,
                              int writing, drl_err *err)
{
    char nm[DRL_EIP_TAGLEN + 16];
    pt_name(p, nm, sizeof nm);
    if (!p->file != !c->pccc)
        return drl_err_set(err, DRL_EINVAL, "enip: %s: one driver reads tags or "
                           "files, not both", nm);
    if (!p->file) {
        size_t len = strnlen(p->tag, DRL_EIP_TAGLEN);
        if (len < 1 || len >= DRL_EIP_TAGLEN)
            return drl_err_set(err, DRL_EINVAL, "enip: a tag's name is 1 to %d "
                               "characters", DRL_EIP_TAGLEN - 1);
        if (p->tag[0] == '.' || p->tag[len - 1] == '.' || strstr(p->tag, ".."))
            return drl_err_set(err, DRL_EINVAL, "enip: tag '%s': an empty member "
                               "name", p->tag);
        if ((int)p->type < 0 || p->type > DRL_EIP_BOOL)
            return drl_err_set(err, DRL_EINVAL, "enip: tag '%s': no such type", p->tag);
    } else {
        if (p->file != 'N' && p->file != 'F' && p->file != 'B')
            return drl_err_set(err, DRL_EINVAL, "enip: file type '%c' is not N, "
                               "F or B", p->file);
        if (p->fnum < 0 || p->fnum > 255 || p->elem < 0 || p->elem > 255)
            return drl_err_set(err, DRL_EINVAL, "enip: %s: the file number and "
                               "element are 0 to 255", nm);
        if ((p->file == 'B') != (p->bit >= 0) || p->bit > 15)
            return drl_err_set(err, DRL_EINVAL, "enip: %s: a B file point names "
                               "a bit 0 to 15, other files none", nm);
    }
    int bit = pt_type(p) == DRL_EIP_BOOL;
    if (!bit && (!(p->scale != 0) || !isfinite(p->scale) || !isfinite(p->offset)))
        return drl_err_set(err, DRL_EINVAL, "enip: %s: the scale must be finite "
                           "and not zero", nm);
    if (writing && p->signal == DRL_MB_ENABLE && pt_type(p) == DRL_EIP_REAL)
        return drl_err_set(err, DRL_EINVAL, "enip: %s: 'enable' is a bit or an "
                           "integer", nm);
    return DRL_OK;
}

drl_status drl_drv_enip_init(drl_drv *d, drl_drv_enip *m, const drl_eip_cfg *c,
                             drl_err *err)
{
    memset(d, 0, sizeof *d);
    memset(m, 0, sizeof *m);
    drl_enip_init(&m->ep);
    if (c->port < 1 || c->port > 65535)
        return drl_err_set(err, DRL_EINVAL, "enip: port %d is not 1 to 65535",
                           c->port);
    if (c->slot < -1 || c->slot > 255)
        return drl_err_set(err, DRL_EINVAL, "enip: slot %d is not 0 to 255",
                           c->slot);
    if (!(c->timeout > 0) || c->timeout > 60)
        return drl_err_set(err, DRL_EINVAL, "enip: the timeout must be above 0 "
                           "and at most 60 s");
    if (c->nread < 1 || c->nread > DRL_EIP_MAXPT || c->nwrite < 0 ||
        c->nwrite > DRL_EIP_MAXPT)
        return drl_err_set(err, DRL_EINVAL, "enip: 1 to %d points to read, 0 "
                           "to %d to write", DRL_EIP_MAXPT, DRL_EIP_MAXPT);
    for (int i = 0; i < c->nread + c->nwrite; i++) {
        int w = i >= c->nread;
        drl_status st = check_point(c, w ? &c->write[i - c->nread] : &c->read[i],
                                    w, err);
        if (st) return st;
    }
    if (c->pccc) {
        span sp[DRL_EIP_MAXPT];
        int ns = spans_of(c->read, c->nread, sp);
        for (int k = 0; k < ns; k++) {
            /* one typed read of a file: at most 236 bytes of data */
            int max = sp[k].file == 'F' ? 59 : 118;
            if (sp[k].hi - sp[k].lo + 1 > max)
                return drl_err_set(err, DRL_EINVAL, "enip: the read span of %c%d "
                                   "is elements %d to %d, more than one typed "
                                   "read (%d) holds", sp[k].file, sp[k].fnum,
                                   sp[k].lo, sp[k].hi, max);
        }
    }
    m->c = *c;
    drl_plc_init(&m->ps);
    int has[DRL_NCOLS] = {0};
    for (int i = 0; i < c->nread; i++)
        if (c->read[i].signal >= 0 && c->read[i].signal < DRL_NCOLS) has[c->read[i].signal] = 1;
    d->derive_rn = !has[8] && has[6] && has[5];
    d->ops = &ep_ops;
    d->self = m;
    d->realtime = 1;
    return DRL_OK;
}
