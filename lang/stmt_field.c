/* stmt_field.c - the language side of field runs: the driver backends
 * (sim, replay, stdio, modbus, enip) and their points, the guard (the
 * interlocks), the supervisory rules ('when cond for time: action') and
 * a run with a 'driver', which runs in the field instead of simulating */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "field/drl_field.h"
#include "libs.h"

/* a driver as the script describes it; built into a drl_drv per run */
typedef enum { FD_SIM, FD_REPLAY, FD_STDIO, FD_MODBUS, FD_ENIP } fd_kind;
typedef struct {
    fd_kind kind;
    const void *drill;           /* sim: a drill value's description */
    const drl_strata *strata;
    double d0, dt;
    const drl_meas *log;         /* replay */
    double t0;
    const char *in, *out;        /* stdio: paths, "-" for stdin/stdout */
    drl_mb_cfg mb;               /* modbus */
    drl_eip_cfg eip;             /* enip */
    double timeout;              /* modbus, enip: a period's answers, s */
    double backoff_min, backoff_max, give_up; /* modbus, enip: reconnection */
    double speed;                /* sim and replay: 0 as fast as they go */
} drvspec;

typedef struct {
    drl_guard_cfg g;
    int stop_on_trip;
    double rearm_after, finish;
} guardspec;

static char *fl_str(interp *in, const node *at, const value *v, const char *what)
{
    if (v->k != V_STR) ev_error(in, at, "%s: expected a string in quotes", what);
    char *s = ar_strndup(&in->a, v->s, (size_t)v->slen);
    if (!s) ev_oom(in, at);
    return s;
}

/* --------------------------------------------------- register points */

/* the signals a point may carry, by the name a script gives them */
static const struct { const char *name; int sig; } sigs[] = {
    {"depth", 1}, {"feed", 3}, {"rpm", 5}, {"rop", 6}, {"prot", 7}, {"rn", 8},
    {"heartbeat", DRL_MB_HEARTBEAT}, {"ready", DRL_MB_READY},
};

/* a point as written: its scale and offset keep their units until the
 * point is bound to a signal */
typedef struct {
    drl_mb_point p;         /* a Modbus point */
    drl_eip_point e;        /* an EtherNet/IP point, when eip */
    int eip;
    value scale, offset;    /* V_NIL when not given */
} ptspec;

static value b_point(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    const node *fn = call->u.list.fn;
    char fname[16];
    snprintf(fname, sizeof fname, "%.*s", fn->u.str.len, fn->u.str.s);
    bi_args a = {in, call, fname, argc, argv, names, nlens, 0};
    ptspec *ps = bi_mkobj(in, call, sizeof *ps);
    ps->scale = ps->offset = ev_nil();
    drl_mb_point *p = &ps->p;
    p->table = !strcmp(fname, "input") ? DRL_MB_INPUT
               : !strcmp(fname, "holding") ? DRL_MB_HOLDING
               : !strcmp(fname, "coil") ? DRL_MB_COIL : DRL_MB_DISCRETE;
    double addr = bi_num(&a, "addr", 0, DIM_NONE);
    if (addr != floor(addr) || addr < 0 || addr > 65535)
        ev_error(in, bi_where(&a, bi_find(&a, "addr", 0)), "%s: the address is a "
                 "whole number 0 to 65535", fname);
    p->addr = (int)addr;
    p->type = DRL_MB_U16;
    p->order = DRL_MB_ABCD;
    p->scale = 1;
    p->offset = 0;
    int bit = p->table == DRL_MB_COIL || p->table == DRL_MB_DISCRETE;
    if (!bit) {
        int i = bi_find(&a, "type", 1);
        if (i >= 0) {
            static const char *const tn[] = {"uint16", "int16", "uint32", "int32",
                                             "float32"};
            int k = -1;
            for (int j = 0; j < 5; j++)
                if (ev_sym_is(&argv[i], tn[j])) k = j;
            if (k < 0)
                ev_error(in, bi_where(&a, i), "%s: the type is uint16, int16, "
                         "uint32, int32 or float32", fname);
            p->type = (drl_mb_type)k;
        }
        i = bi_find(&a, "order", 2);
        if (i >= 0) {
            static const char *const on[] = {"ABCD", "CDAB", "BADC", "DCBA"};
            int k = -1;
            for (int j = 0; j < 4; j++)
                if (ev_sym_is(&argv[i], on[j])) k = j;
            if (k < 0)
                ev_error(in, bi_where(&a, i), "%s: the word order is ABCD, CDAB, "
                         "BADC or DCBA", fname);
            p->order = (drl_mb_order)k;
        }
        /* scale and offset are read against the signal's unit when the
         * point is bound to one: kept as given until then */
        i = bi_find(&a, "scale", 3);
        if (i >= 0) {
            if (argv[i].k != V_NUM)
                ev_error(in, bi_where(&a, i), "%s: 'scale' is a number", fname);
            ps->scale = argv[i];
            ps->scale.at = bi_where(&a, i);
        }
        i = bi_find(&a, "offset", 4);
        if (i >= 0) {
            if (argv[i].k != V_NUM)
                ev_error(in, bi_where(&a, i), "%s: 'offset' is a number", fname);
            ps->offset = argv[i];
            ps->offset.at = bi_where(&a, i);
        }
    }
    bi_done(&a, bit ? "addr" : "addr, type, order, scale, offset");
    return bi_objv(O_POINT, ps);
}

/* a point's scale and offset for a signal, in the core's unit */
static void bind_scale(interp *in, const ptspec *ps, int sig, const char *what,
                       double *scale, double *offset)
{
    *scale = 1;
    *offset = 0;
    if (sig < 0 || sig >= DRL_NCOLS) return;
    /* a plain number is in the signal's thesis unit, a quantity must have
     * its dimension: canonical, then the core's unit */
    dim d = un_col_dim(sig);
    double f = un_col_scale(sig);
    char w[80];
    if (ps->scale.k == V_NUM) {
        snprintf(w, sizeof w, "%s: 'scale'", what);
        *scale = ev_want_num(in, ps->scale.at, &ps->scale, d, w) / f;
    }
    if (ps->offset.k == V_NUM) {
        snprintf(w, sizeof w, "%s: 'offset'", what);
        *offset = ev_want_num(in, ps->offset.at, &ps->offset, d, w) / f;
    }
}

/* a point bound to a signal: its scale and offset into the core's unit */
static void bind_point(interp *in, const value *pv, const value *src,
                       drl_mb_point *out, int sig, const char *what)
{
    const ptspec *ps = ev_want_obj(in, ev_at(pv, src->at), pv, O_POINT, what);
    if (ps->eip)
        ev_error(in, ev_at(pv, src->at), "%s: a %s() point is for an enip "
                 "driver; a Modbus point is input(), holding(), coil() or "
                 "discrete()", what, ps->e.file ? "file" : "tag");
    *out = ps->p;
    out->signal = sig;
    bind_scale(in, ps, sig, what, &out->scale, &out->offset);
}

/* the signal the record's key i names */
static int map_signal(interp *in, const value *rec, int i, int writing,
                      const char *what)
{
    int sig = -1;
    const char *k = rec->keys[i];
    int kl = rec->klens[i];
    if (writing) {
        if (kl == 4 && !memcmp(k, "feed", 4)) sig = 2;
        else if (kl == 3 && !memcmp(k, "rpm", 3)) sig = 4;
        else if (kl == 6 && !memcmp(k, "enable", 6)) sig = DRL_MB_ENABLE;
    } else {
        for (size_t j = 0; j < sizeof sigs / sizeof sigs[0]; j++)
            if ((int)strlen(sigs[j].name) == kl && !memcmp(sigs[j].name, k, (size_t)kl))
                sig = sigs[j].sig;
    }
    static const char *const wr[] = {"feed", "rpm", "enable"};
    static const char *const rd[] = {"depth", "feed", "rpm", "rop", "prot",
                                     "rn", "heartbeat", "ready"};
    char sg[48];
    if (sig == -1)
        ev_error(in, ev_at(&rec->items[i], rec->at), "%s: no signal '%.*s' "
                 "to %s%s (%s)", what, kl, k, writing ? "write" : "read",
                 writing ? ev_suggest(sg, sizeof sg, k, kl, wr, 3)
                         : ev_suggest(sg, sizeof sg, k, kl, rd, 8),
                 writing ? "feed, rpm, enable"
                         : "depth, feed, rpm, rop, prot, rn, heartbeat, ready");
    return sig;
}

static void bind_map(interp *in, const value *rec, drl_mb_point *pts, int *n,
                     int writing, const char *what)
{
    if (rec->k != V_REC || rec->tkeys)
        ev_error(in, rec->at, "%s: a record of signal: point, as in { prot: "
                 "input(8, float32) }", what);
    *n = 0;
    for (int i = 0; i < rec->n; i++) {
        int sig = map_signal(in, rec, i, writing, what);
        const char *k = rec->keys[i];
        int kl = rec->klens[i];
        if (*n >= DRL_MB_MAXPT)
            ev_error(in, rec->at, "%s: at most %d points", what, DRL_MB_MAXPT);
        bind_point(in, &rec->items[i], rec, &pts[*n], sig, what);
        if (writing && (pts[*n].table == DRL_MB_INPUT || pts[*n].table == DRL_MB_DISCRETE))
            ev_error(in, ev_at(&rec->items[i], rec->at), "%s: '%.*s' cannot be "
                     "written to an input %s: use holding() or coil()", what, kl,
                     k, pts[*n].table == DRL_MB_INPUT ? "register" : "bit");
        if (sig == DRL_MB_ENABLE && pts[*n].table != DRL_MB_COIL &&
            pts[*n].type == DRL_MB_F32)
            ev_error(in, ev_at(&rec->items[i], rec->at), "%s: 'enable' is a coil "
                     "or an integer register", what);
        (*n)++;
    }
}

/* --------------------------------------------- EtherNet/IP points */

static const char *const eip_types[] = {"real", "dint", "int", "sint", "bool"};

/* scale and offset, kept as given until bound (not for a bit) */
static void pt_scale_args(bi_args *a, ptspec *ps, int pos, int bit)
{
    static const char *const nm[2] = {"scale", "offset"};
    for (int k = 0; k < 2; k++) {
        int i = bi_find(a, nm[k], pos + k);
        if (i < 0) continue;
        if (bit)
            ev_error(a->in, bi_where(a, i), "%s: a bit takes no '%s'", a->fname,
                     nm[k]);
        if (a->argv[i].k != V_NUM)
            ev_error(a->in, bi_where(a, i), "%s: '%s' is a number", a->fname, nm[k]);
        value *v = k ? &ps->offset : &ps->scale;
        *v = a->argv[i];
        v->at = bi_where(a, i);
    }
}

/* a Logix tag name: members of letters, digits and _ (the first a
 * program's "Program:Name" may hold a colon), joined by '.' */
static int tag_name_ok(const char *s)
{
    size_t n = strlen(s);
    if (n < 1 || n >= DRL_EIP_TAGLEN) return 0;
    int start = 1;
    for (const char *c = s; *c; c++) {
        int alpha = (*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || *c == '_';
        int digit = *c >= '0' && *c <= '9';
        if (*c == '.') {
            if (start) return 0;
            start = 1;
        } else if (start) {
            if (!alpha) return 0;
            start = 0;
        } else if (!alpha && !digit && *c != ':') {
            return 0;
        }
    }
    return !start;
}

static value b_tag(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "tag", argc, argv, names, nlens, 0};
    ptspec *ps = bi_mkobj(in, call, sizeof *ps);
    ps->scale = ps->offset = ev_nil();
    ps->eip = 1;
    drl_eip_point *p = &ps->e;
    p->bit = -1;
    p->scale = 1;
    int i = bi_find(&a, "name", 0);
    if (i < 0) ev_error(in, call, "tag: missing the tag's name, as in tag(\"Feed\", real)");
    const char *nm = fl_str(in, bi_where(&a, i), &argv[i], "tag: the name");
    if (!tag_name_ok(nm))
        ev_error(in, bi_where(&a, i), "tag: '%s' is not a Logix tag name: 1 to "
                 "%d letters, digits and _, members joined by '.'", nm,
                 DRL_EIP_TAGLEN - 1);
    snprintf(p->tag, sizeof p->tag, "%s", nm);
    p->type = DRL_EIP_REAL;
    i = bi_find(&a, "type", 1);
    if (i >= 0) {
        int k = -1;
        for (int j = 0; j < 5; j++)
            if (ev_sym_is(&argv[i], eip_types[j])) k = j;
        if (k < 0) {
            char sg[48] = "";
            if (argv[i].k == V_SYM)
                ev_suggest(sg, sizeof sg, argv[i].s, argv[i].slen, eip_types, 5);
            ev_error(in, bi_where(&a, i), "tag: the type is real, dint, int, sint "
                     "or bool%s", sg);
        }
        p->type = (drl_eip_type)k;
    }
    pt_scale_args(&a, ps, 2, p->type == DRL_EIP_BOOL);
    bi_done(&a, "name, type, scale, offset");
    return bi_objv(O_POINT, ps);
}

/* "N7:3", "F8:10", "B3:0/1" into p; NULL, or what is wrong */
static const char *file_addr(const char *s, drl_eip_point *p)
{
    const char *c = s;
    if (*c != 'N' && *c != 'F' && *c != 'B')
        return "the file type is N (INT), F (REAL) or B (bits), as in N7:0";
    p->file = *c++;
    long v[3] = {0, 0, -1};
    int slash = 0;
    for (int k = 0; k < 3; k++) {
        if (k == 2 && !slash) break;
        if (*c < '0' || *c > '9')
            return k == 0 ? "expected the file number after its type, as in N7:0"
                 : k == 1 ? "expected the element number after ':', as in N7:0"
                          : "expected the bit number after '/', as in B3:0/1";
        v[k] = 0;
        while (*c >= '0' && *c <= '9' && v[k] < 100000) v[k] = 10 * v[k] + (*c++ - '0');
        if (k == 0 && *c++ != ':') return "expected ':' after the file number, as in N7:0";
        if (k == 1 && *c) {
            if (*c++ != '/') return "expected '/' and a bit, or the end, after the element";
            slash = 1;
        }
    }
    if (*c) return "unexpected characters after the address";
    if (v[0] > 255) return "the file number is 0 to 255";
    if (v[1] > 255) return "the element is 0 to 255";
    if (v[2] > 15) return "the bit is 0 to 15";
    if (p->file != 'B' && v[2] >= 0)
        return "only a B file's address names a bit (B3:0/1)";
    if (p->file == 'B' && v[2] < 0) return "a B file's address names its bit, as in B3:0/1";
    p->fnum = (int)v[0];
    p->elem = (int)v[1];
    p->bit = (int)v[2];
    return NULL;
}

static value b_file(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "file", argc, argv, names, nlens, 0};
    ptspec *ps = bi_mkobj(in, call, sizeof *ps);
    ps->scale = ps->offset = ev_nil();
    ps->eip = 1;
    drl_eip_point *p = &ps->e;
    p->scale = 1;
    int i = bi_find(&a, "addr", 0);
    if (i < 0) ev_error(in, call, "file: missing the address, as in file(\"N7:0\")");
    const char *ad = fl_str(in, bi_where(&a, i), &argv[i], "file: the address");
    const char *why = file_addr(ad, p);
    if (why) ev_error(in, bi_where(&a, i), "file: '%s': %s", ad, why);
    p->type = p->file == 'F' ? DRL_EIP_REAL : p->file == 'B' ? DRL_EIP_BOOL : DRL_EIP_INT;
    pt_scale_args(&a, ps, 1, p->file == 'B');
    bi_done(&a, p->file == 'B' ? "addr" : "addr, scale, offset");
    return bi_objv(O_POINT, ps);
}

static void bind_emap(interp *in, const value *rec, drl_eip_point *pts, int *n,
                      int writing, const char *what)
{
    if (rec->k != V_REC || rec->tkeys)
        ev_error(in, rec->at, "%s: a record of signal: point, as in { prot: "
                 "tag(\"Prot\", real) }", what);
    *n = 0;
    for (int i = 0; i < rec->n; i++) {
        int sig = map_signal(in, rec, i, writing, what);
        const node *at = ev_at(&rec->items[i], rec->at);
        if (*n >= DRL_EIP_MAXPT)
            ev_error(in, rec->at, "%s: at most %d points", what, DRL_EIP_MAXPT);
        const ptspec *ps = ev_want_obj(in, at, &rec->items[i], O_POINT, what);
        if (!ps->eip)
            ev_error(in, at, "%s: '%.*s' is a Modbus point; an enip driver's "
                     "points are tag(name, type) or file(\"N7:0\")", what,
                     rec->klens[i], rec->keys[i]);
        drl_eip_point *p = &pts[(*n)++];
        *p = ps->e;
        p->signal = sig;
        bind_scale(in, ps, sig, what, &p->scale, &p->offset);
        if (sig == DRL_MB_ENABLE && p->type == DRL_EIP_REAL)
            ev_error(in, at, "%s: 'enable' is a bool or integer tag, a B bit or "
                     "an N word, not a REAL", what);
    }
}

/* ------------------------------------------------------------ drivers */

/* the drivers' fields: what each takes (bi_done_fdocs) and drl help's text;
 * PLC_FIELDS, those a PLC's driver has whatever its protocol */
#define PLC_FIELDS(X)                                                        \
    X("write", "a record", "the commands' points: feed, rpm, enable")      \
    X("write_policy", "every_period or on_change", "when commands are "     \
      "written; default every_period")                                       \
    X("keepalive", "a time (s)", "on_change: the longest gap between "      \
      "writes; default 1 s")                                                 \
    X("reconnect", "a range (s)", "the back-off between reconnections, as " \
      "100 ms .. 2 s (the default)")                                         \
    X("give_up", "a time (s)", "no answer this long ends the run; default " \
      "30 s, at most 3600 s")                                                \
    X("speed", "a number", "a virtual PLC run faster than real time; default 1")
#define MODBUS_FIELDS(X)                                                     \
    X("host", "a string", "the PLC's address; default \"127.0.0.1\"")       \
    X("port", "a number", "TCP port; default 502")                         \
    X("unit", "a number", "the Modbus unit id, 0 to 255; default 1")        \
    X("timeout", "a time (s)", "an answer's deadline; default 50 ms")      \
    X("read", "a record", "the sensors' points, as { prot: input(8, "       \
      "float32), rn: ... }: depth, feed, rpm, rop, prot, rn, heartbeat, ready") \
    PLC_FIELDS(X)
#define ENIP_FIELDS(X)                                                       \
    X("host", "a string", "the PLC's address; default \"127.0.0.1\"")       \
    X("port", "a number", "TCP port; default 44818")                       \
    X("slot", "a number", "the controller's slot: every request goes in an " \
      "Unconnected Send to port 1, slot N; default 0")                       \
    X("route", "none", "send direct, with no Unconnected Send (an SLC 5/05, " \
      "a MicroLogix, a CompactLogix's own port)")                            \
    X("timeout", "a time (s)", "a period's answers' deadline; default 50 ms") \
    X("read", "a record", "the sensors' points, as { prot: tag(\"Prot\", "  \
      "real), rn: ... } or { feed: file(\"F8:2\"), ... }: depth, feed, rpm, " \
      "rop, prot, rn, heartbeat, ready")                                     \
    PLC_FIELDS(X)
#define SIM_FIELDS(X)                                                        \
    X("drill", "a drill", "the simulated drill")                           \
    X("strata", "a strata", "its rock")                                    \
    X("from", "a depth (ft)", "start depth; default 0 ft")                 \
    X("dt", "a time (s)", "plant step; default 2.5 ms")                    \
    X("speed", "a number", "times real time; default 0: as fast as it goes")
#define REPLAY_FIELDS(X)                                                     \
    X("data", "a data log", "a time-indexed log whose channels are read")  \
    X("from", "a time (s)", "where in the log to start; default its start") \
    X("speed", "a number", "times real time; default 0: as fast as it goes")
#define STDIO_FIELDS(X)                                                      \
    X("in", "a string", "the sensors' CSV, one line a period; default \"-\" " \
      "(standard input)")                                                    \
    X("out", "a string", "the commands' CSV (inside --out DIR); default "   \
      "\"-\" (standard output)")
static const ev_fdoc modbus_fd[] = {MODBUS_FIELDS(EV_FDOC)};
static const ev_fdoc enip_fd[] = {ENIP_FIELDS(EV_FDOC)};
static const ev_fdoc sim_fd[] = {SIM_FIELDS(EV_FDOC)};
static const ev_fdoc replay_fd[] = {REPLAY_FIELDS(EV_FDOC)};
static const ev_fdoc stdio_fd[] = {STDIO_FIELDS(EV_FDOC)};

/* a bus's reconnection: the field loop's defaults unless given */
static void backoff_args(bi_args *a, drvspec *d)
{
    drl_field_cfg fc;
    drl_field_cfg_default(&fc);
    d->backoff_min = fc.backoff_min;
    d->backoff_max = fc.backoff_max;
    d->give_up = fc.give_up;
    int i = bi_find(a, "reconnect", -1);
    if (i >= 0) {
        const value *v = &a->argv[i];
        if (v->k != V_RANGE)
            ev_error(a->in, bi_where(a, i), "%s: 'reconnect' is the back-off's "
                     "range, as in 100 ms .. 2 s", a->fname);
        value lo = ev_num(v->x, v->d), hi = ev_num(v->hi, v->d);
        d->backoff_min = ev_want_num(a->in, bi_where(a, i), &lo, DIM_S, "reconnect");
        d->backoff_max = ev_want_num(a->in, bi_where(a, i), &hi, DIM_S, "reconnect");
        if (!(d->backoff_min > 0) || !(d->backoff_max >= d->backoff_min))
            ev_error(a->in, bi_where(a, i), "%s: 'reconnect' needs 0 < first <= "
                     "longest wait", a->fname);
    }
    d->give_up = bi_num_or(a, "give_up", -1, DIM_S, d->give_up);
    /* an hour without the drill is long past any reason to wait */
    if (!(d->give_up > 0) || d->give_up > 3600)
        ev_error(a->in, bi_where(a, bi_find(a, "give_up", -1)), "%s: 'give_up' "
                 "is above 0 and at most 3600 s, got %g s", a->fname, d->give_up);
}

/* what a bus driver's fields share: the server, its time-out, the write
 * policy, the speed and the reconnection */
static void bus_args(bi_args *a, drvspec *d, char *host, size_t hn, int dport,
                     int *port, double *timeout, int *on_change, double *keepalive)
{
    interp *in = a->in;
    snprintf(host, hn, "127.0.0.1");
    int i = bi_find(a, "host", -1);
    if (i >= 0) {
        char w[32];
        snprintf(w, sizeof w, "%s: 'host'", a->fname);
        const char *h = fl_str(in, bi_where(a, i), &a->argv[i], w);
        if (strlen(h) >= hn || !*h)
            ev_error(in, bi_where(a, i), "%s: 'host' is 1 to %zu characters",
                     a->fname, hn - 1);
        snprintf(host, hn, "%s", h);
    }
    double pn = bi_num_or(a, "port", -1, DIM_NONE, dport);
    if (pn != floor(pn) || pn < 1 || pn > 65535)
        ev_error(in, bi_where(a, bi_find(a, "port", -1)), "%s: 'port' is 1 "
                 "to 65535", a->fname);
    *port = (int)pn;
    *timeout = d->timeout = bi_num_or(a, "timeout", -1, DIM_S, 0.05);
    if (!(*timeout > 0) || *timeout > 60)
        ev_error(in, bi_where(a, bi_find(a, "timeout", -1)), "%s: 'timeout' "
                 "is above 0 and at most 60 s", a->fname);
    i = bi_find(a, "write_policy", -1);
    if (i >= 0) {
        if (ev_sym_is(&a->argv[i], "on_change")) *on_change = 1;
        else if (!ev_sym_is(&a->argv[i], "every_period"))
            ev_error(in, bi_where(a, i), "%s: 'write_policy' is every_period "
                     "or on_change", a->fname);
    }
    *keepalive = bi_num_or(a, "keepalive", -1, DIM_S, 1.0);
    /* a virtual PLC run faster than real time (drl plc --speed) */
    d->speed = bi_num_or(a, "speed", -1, DIM_NONE, 1);
    if (!(d->speed > 0)) ev_error(in, a->call, "%s: 'speed' must be positive", a->fname);
    backoff_args(a, d);
}

/* the controller's inputs among the read signals, feed among the written */
static void bus_needs(bi_args *a, const int *rsig, int nr, const int *wsig, int nw)
{
    int has_sensor = 0, has_feed = 0;
    for (int k = 0; k < nr; k++)
        if (rsig[k] == 7 || rsig[k] == 8 || rsig[k] == 6) has_sensor = 1;
    if (!has_sensor)
        ev_error(a->in, bi_where(a, bi_find(a, "read", -1)), "%s: 'read' needs "
                 "prot and rn (or rop and rpm), the controller's inputs", a->fname);
    for (int k = 0; k < nw; k++) has_feed |= wsig[k] == 2;
    if (!has_feed)
        ev_error(a->in, bi_where(a, bi_find(a, "write", -1)), "%s: 'write' needs "
                 "feed", a->fname);
}

static value b_modbus(interp *in, const node *call, int argc, const value *argv,
                      const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "modbus", argc, argv, names, nlens, 0};
    drvspec *d = bi_mkobj(in, call, sizeof *d);
    d->kind = FD_MODBUS;
    drl_mb_cfg *c = &d->mb;
    bus_args(&a, d, c->host, sizeof c->host, 502, &c->port, &c->timeout,
             &c->on_change, &c->keepalive);
    double unit = bi_num_or(&a, "unit", -1, DIM_NONE, 1);
    if (unit != floor(unit) || unit < 0 || unit > 247)
        ev_error(in, bi_where(&a, bi_find(&a, "unit", -1)), "modbus: 'unit' is 0 "
                 "to 247");
    c->unit = (int)unit;
    int i = bi_find(&a, "read", -1);
    if (i < 0) ev_error(in, call, "modbus: missing 'read' (the sensors' points)");
    bind_map(in, &argv[i], c->read, &c->nread, 0, "modbus: 'read'");
    i = bi_find(&a, "write", -1);
    if (i < 0) ev_error(in, call, "modbus: missing 'write' (the commands' points)");
    bind_map(in, &argv[i], c->write, &c->nwrite, 1, "modbus: 'write'");
    int rs[DRL_MB_MAXPT], ws[DRL_MB_MAXPT];
    for (int k = 0; k < c->nread; k++) rs[k] = c->read[k].signal;
    for (int k = 0; k < c->nwrite; k++) ws[k] = c->write[k].signal;
    bus_needs(&a, rs, c->nread, ws, c->nwrite);
    bi_done_fdocs(&a, modbus_fd, EV_COUNT(modbus_fd));
    drl_drv dd;
    drl_drv_modbus mm;
    drl_err e;
    if (drl_drv_modbus_init(&dd, &mm, c, &e)) ev_error(in, call, "%s", e.msg);
    return bi_objv(O_DRIVER, d);
}

static value b_enip(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "enip", argc, argv, names, nlens, 0};
    drvspec *d = bi_mkobj(in, call, sizeof *d);
    d->kind = FD_ENIP;
    drl_eip_cfg *c = &d->eip;
    bus_args(&a, d, c->host, sizeof c->host, 44818, &c->port, &c->timeout,
             &c->on_change, &c->keepalive);
    int is = bi_find(&a, "slot", -1), ir = bi_find(&a, "route", -1);
    if (is >= 0 && ir >= 0)
        ev_error(in, bi_where(&a, ir), "enip: 'route: none' sends direct and "
                 "'slot' routes to a backplane slot: give one of them");
    double slot = bi_num_or(&a, "slot", -1, DIM_NONE, 0);
    if (slot != floor(slot) || slot < 0 || slot > 255)
        ev_error(in, bi_where(&a, is), "enip: 'slot' is 0 to 255 (the "
                 "controller's slot in its chassis)");
    c->slot = (int)slot;
    if (ir >= 0) {
        if (!ev_sym_is(&argv[ir], "none"))
            ev_error(in, bi_where(&a, ir), "enip: 'route' is none (no Unconnected "
                     "Send: an SLC 5/05, a MicroLogix, a CompactLogix's own "
                     "port); leave it out and give 'slot' to route");
        c->slot = -1;
    }
    int i = bi_find(&a, "read", -1);
    if (i < 0) ev_error(in, call, "enip: missing 'read' (the sensors' points)");
    bind_emap(in, &argv[i], c->read, &c->nread, 0, "enip: 'read'");
    int iw = bi_find(&a, "write", -1);
    if (iw < 0) ev_error(in, call, "enip: missing 'write' (the commands' points)");
    bind_emap(in, &argv[iw], c->write, &c->nwrite, 1, "enip: 'write'");
    /* tags or files: a Logix controller or an SLC, not both at once */
    c->pccc = c->read[0].file != 0;
    for (int k = 0; k < c->nread + c->nwrite; k++) {
        int w = k >= c->nread;
        const drl_eip_point *p = w ? &c->write[k - c->nread] : &c->read[k];
        if ((p->file != 0) == c->pccc) continue;
        const value *rec = &argv[w ? iw : i];
        int j = w ? k - c->nread : k;
        ev_error(in, ev_at(&rec->items[j], bi_where(&a, w ? iw : i)), "enip: "
                 "'%s': '%.*s' is a %s point but '%.*s' in 'read' is a %s: one "
                 "driver uses tags or files, not both", w ? "write" : "read",
                 rec->klens[j], rec->keys[j], p->file ? "file" : "tag",
                 argv[i].klens[0], argv[i].keys[0], c->pccc ? "file" : "tag");
    }
    int rs[DRL_EIP_MAXPT], ws[DRL_EIP_MAXPT];
    for (int k = 0; k < c->nread; k++) rs[k] = c->read[k].signal;
    for (int k = 0; k < c->nwrite; k++) ws[k] = c->write[k].signal;
    bus_needs(&a, rs, c->nread, ws, c->nwrite);
    bi_done_fdocs(&a, enip_fd, EV_COUNT(enip_fd));
    drl_drv dd;
    drl_drv_enip mm;
    drl_err e;
    if (drl_drv_enip_init(&dd, &mm, c, &e)) ev_error(in, call, "%s", e.msg);
    return bi_objv(O_DRIVER, d);
}

static value b_sim(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "sim", argc, argv, names, nlens, 0};
    drvspec *d = bi_mkobj(in, call, sizeof *d);
    d->kind = FD_SIM;
    int i = bi_find(&a, "drill", 0);
    if (i < 0) ev_error(in, call, "sim: missing 'drill'");
    d->drill = ev_want_obj(in, bi_where(&a, i), &argv[i], O_DRILL, "sim: 'drill'");
    i = bi_find(&a, "strata", 1);
    if (i < 0) ev_error(in, call, "sim: missing 'strata'");
    d->strata = ev_want_obj(in, bi_where(&a, i), &argv[i], O_STRATA, "sim: 'strata'");
    d->d0 = bi_num_or(&a, "from", -1, DIM_FT, 0);
    d->dt = bi_num_or(&a, "dt", -1, DIM_S, 0.0025);
    if (!(d->dt > 0)) ev_error(in, call, "sim: 'dt' must be positive");
    d->speed = bi_num_or(&a, "speed", -1, DIM_NONE, 0);
    if (d->speed < 0) ev_error(in, call, "sim: 'speed' is 0 (as fast as it goes) "
                               "or a positive factor on real time");
    bi_done_fdocs(&a, sim_fd, EV_COUNT(sim_fd));
    return bi_objv(O_DRIVER, d);
}

static value b_replay(interp *in, const node *call, int argc, const value *argv,
                      const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "replay", argc, argv, names, nlens, 0};
    drvspec *d = bi_mkobj(in, call, sizeof *d);
    d->kind = FD_REPLAY;
    int i = bi_find(&a, "data", 0);
    if (i < 0) ev_error(in, call, "replay: missing 'data' (a data statement's log)");
    const value *lv = &argv[i];
    if (lv->k == V_REC) {
        const value *l = ev_field(lv, "log");
        if (l) lv = l;
    }
    d->log = &((measres *)ev_want_obj(in, bi_where(&a, i), lv, O_DATA,
                                      "replay: 'data'"))->m;
    d->t0 = NAN;
    i = bi_find(&a, "from", -1);
    if (i >= 0) d->t0 = bi_num(&a, "from", -1, DIM_S);
    d->speed = bi_num_or(&a, "speed", -1, DIM_NONE, 0);
    if (d->speed < 0) ev_error(in, call, "replay: 'speed' is 0 (as fast as it "
                               "goes) or a positive factor on real time");
    bi_done_fdocs(&a, replay_fd, EV_COUNT(replay_fd));
    if (d->log->by_depth)
        ev_error(in, bi_where(&a, 0), "replay: the log is indexed by depth; a "
                 "replay plays a log indexed by time");
    return bi_objv(O_DRIVER, d);
}

static value b_stdio(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "stdio", argc, argv, names, nlens, 0};
    drvspec *d = bi_mkobj(in, call, sizeof *d);
    d->kind = FD_STDIO;
    d->in = "-";
    d->out = "-";
    int i = bi_find(&a, "in", -1);
    /* the input is read beside the script; the output is written where
     * every file a script writes goes (ev_out_path) */
    if (i >= 0) d->in = fl_str(in, bi_where(&a, i), &argv[i], "stdio: 'in'");
    if (strcmp(d->in, "-")) d->in = ev_script_path(in, call, d->in);
    i = bi_find(&a, "out", -1);
    if (i >= 0) d->out = fl_str(in, bi_where(&a, i), &argv[i], "stdio: 'out'");
    /* "-" is standard output, "/dev/null" throws the commands away */
    if (strcmp(d->out, "-") && strcmp(d->out, "/dev/null"))
        d->out = ev_out_path(in, bi_where(&a, i), d->out, "stdio: 'out'");
    bi_done_fdocs(&a, stdio_fd, EV_COUNT(stdio_fd));
    return bi_objv(O_DRIVER, d);
}

/* -------------------------------------------------------------- guard */

static void range_of(bi_args *a, int i, dim d, double *lo, double *hi)
{
    const value *v = &a->argv[i];
    char w[80];
    snprintf(w, sizeof w, "%s: '%.*s'", a->fname, a->nlens[i], a->names[i]);
    if (v->k != V_RANGE)
        ev_error(a->in, bi_where(a, i), "%s: expected a range lo .. hi", w);
    value l = ev_num(v->x, v->d), h = ev_num(v->hi, v->d);
    l.at = h.at = v->at;
    *lo = ev_want_num(a->in, bi_where(a, i), &l, d, w);
    *hi = ev_want_num(a->in, bi_where(a, i), &h, d, w);
    if (!(*lo <= *hi))
        ev_error(a->in, bi_where(a, i), "%s: the range must increase", w);
}

static void cmd_limit(bi_args *a, const char *name, const char *rate, dim d,
                      double f, drl_cmd_limit *l, double lo, double hi)
{
    l->lo = lo;
    l->hi = hi;
    int i = bi_find(a, name, -1);
    if (i >= 0) {
        range_of(a, i, d, &l->lo, &l->hi);
        l->lo /= f;
        l->hi /= f;
    }
    l->rate = bi_num_or(a, rate, -1, dim_div(d, DIM_S), 0) / f;
    if (l->rate < 0) ev_error(a->in, a->call, "guard: '%s' must be positive", rate);
}

/* guard's fields: what b_guard takes and drl help shows */
#define GUARD_FIELDS(X)                                                      \
    X("feed", "a range (psi)", "hard limits; default 0 psi .. 4600 psi")   \
    X("feed_rate", "a rate (psi/s)", "slew limit; default none")           \
    X("rpm", "a range (rpm)", "hard limits; default 0 rpm .. 200 rpm")     \
    X("rpm_rate", "a rate (rpm/s)", "slew limit; default none")            \
    X("watchdog", "a time (s)", "no fresh data for longer is a trip; "      \
      "default 100 ms, at most 10 s")                                        \
    X("safe", "ramp, hold or retract", "the safe action; default ramp")    \
    X("ramp", "a rate (psi/s)", "the safe ramp's rate; default 1000 psi/s") \
    X("retract", "a pressure (psi)", "retract's feed; default 0 psi")      \
    X("sensors", "a record", "per signal { range, rate, frozen }: its "     \
      "plausible range, rate and how long it may read the same")             \
    X("on_trip", "resume or stop", "after a trip; default resume")         \
    X("rearm_after", "a time (s)", "good data this long before control "    \
      "resumes; default 1 s, at most 600 s")                                 \
    X("finish", "a time (s)", "the safe action at the end of a run, at "    \
      "most; default 10 s, at most 600 s")
static const ev_fdoc guard_fd[] = {GUARD_FIELDS(EV_FDOC)};

static value b_guard(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "guard", argc, argv, names, nlens, 0};
    guardspec *gs = bi_mkobj(in, call, sizeof *gs);
    drl_guard_cfg *g = &gs->g;
    cmd_limit(&a, "feed", "feed_rate", DIM_PSI, 1, &g->feed, 0, 4600);
    cmd_limit(&a, "rpm", "rpm_rate", DIM_RPM, un_col_scale(5), &g->rpm, 0, 200);
    g->watchdog = bi_num_or(&a, "watchdog", -1, DIM_S, 0.1);
    /* a drill feeds through a rock layer in seconds: data older than 10 s
     * is no measurement of it, and a longer watchdog is no interlock */
    if (!(g->watchdog > 0) || g->watchdog > 10)
        ev_error(in, bi_where(&a, bi_find(&a, "watchdog", -1)), "guard: "
                 "'watchdog' is above 0 and at most 10 s, got %g s", g->watchdog);
    g->safe = DRL_SAFE_RAMP;
    int i = bi_find(&a, "safe", -1);
    if (i >= 0) {
        if (ev_sym_is(&argv[i], "ramp")) g->safe = DRL_SAFE_RAMP;
        else if (ev_sym_is(&argv[i], "hold")) g->safe = DRL_SAFE_HOLD;
        else if (ev_sym_is(&argv[i], "retract")) g->safe = DRL_SAFE_RETRACT;
        else ev_error(in, bi_where(&a, i), "guard: 'safe' is ramp, hold or retract");
    }
    g->ramp_rate = bi_num_or(&a, "ramp", -1, dim_div(DIM_PSI, DIM_S), 1000);
    if (!(g->ramp_rate > 0)) ev_error(in, call, "guard: 'ramp' must be positive");
    g->retract_feed = bi_num_or(&a, "retract", -1, DIM_PSI, 0);
    i = bi_find(&a, "sensors", -1);
    if (i >= 0) {
        const value *r = &argv[i];
        if (r->k != V_REC || r->tkeys)
            ev_error(in, bi_where(&a, i), "guard: 'sensors' is a record of signal: "
                     "{ range, rate, frozen }");
        for (int k = 0; k < r->n; k++) {
            int sig = -1;
            for (size_t j = 0; j < 6; j++)
                if ((int)strlen(sigs[j].name) == r->klens[k] &&
                    !memcmp(sigs[j].name, r->keys[k], (size_t)r->klens[k]))
                    sig = sigs[j].sig;
            const value *sv = &r->items[k];
            if (sig < 0)
                ev_error(in, ev_at(sv, bi_where(&a, i)), "guard: no sensor '%.*s' "
                         "(depth, feed, rpm, rop, prot, rn)", r->klens[k], r->keys[k]);
            if (sv->k != V_REC)
                ev_error(in, ev_at(sv, bi_where(&a, i)), "guard: sensor '%.*s' takes "
                         "{ range: lo .. hi, rate: ..., frozen: ... }", r->klens[k],
                         r->keys[k]);
            if (g->nsens >= DRL_GUARD_MAXSENS)
                ev_error(in, bi_where(&a, i), "guard: at most %d sensors", DRL_GUARD_MAXSENS);
            drl_sensor_check *sc = &g->sens[g->nsens++];
            sc->signal = sig;
            sc->lo = -INFINITY;
            sc->hi = INFINITY;
            bi_args sa = {in, sv->at ? sv->at : call, "guard: sensor", sv->n, sv->items,
                        sv->keys, sv->klens, 0};
            dim d = un_col_dim(sig);
            double f = un_col_scale(sig);
            int ri = bi_find(&sa, "range", -1);
            if (ri >= 0) {
                range_of(&sa, ri, d, &sc->lo, &sc->hi);
                sc->lo /= f;
                sc->hi /= f;
            }
            sc->max_rate = bi_num_or(&sa, "rate", -1, dim_div(d, DIM_S), 0) / f;
            sc->frozen = bi_num_or(&sa, "frozen", -1, DIM_S, 0);
            bi_done(&sa, "range, rate, frozen");
        }
    }
    gs->stop_on_trip = 0;
    i = bi_find(&a, "on_trip", -1);
    if (i >= 0) {
        if (ev_sym_is(&argv[i], "stop")) gs->stop_on_trip = 1;
        else if (!ev_sym_is(&argv[i], "resume"))
            ev_error(in, bi_where(&a, i), "guard: 'on_trip' is resume (control "
                     "comes back on good data) or stop (the run ends)");
    }
    gs->rearm_after = bi_num_or(&a, "rearm_after", -1, DIM_S, 1.0);
    gs->finish = bi_num_or(&a, "finish", -1, DIM_S, 10.0);
    if (!(gs->rearm_after >= 0 && gs->rearm_after <= 600) ||
        !(gs->finish >= 0 && gs->finish <= 600))
        ev_error(in, call, "guard: 'rearm_after' and 'finish' are from 0 to "
                 "600 s");
    bi_done_fdocs(&a, guard_fd, EV_COUNT(guard_fd));
    drl_guard gg;
    drl_err e;
    if (drl_guard_init(&gg, g, &e)) ev_error(in, call, "%s", e.msg);
    return bi_objv(O_GUARD, gs);
}

/* -------------------------------------------------------------- rules */

typedef struct {
    interp *in;
    drl_cond *c;
    const drl_presets *p;
    env_eval_fn ev;
    void *ctx;
    dim st[24];
    int isb[24];
    int sp;
} rcomp;

static void rc_emit(rcomp *r, const node *at, drl_rc_op op, double k)
{
    if (r->c->n >= DRL_RULE_MAX)
        ev_error(r->in, at, "when: more than %d operations", DRL_RULE_MAX);
    r->c->op[r->c->n] = (unsigned char)op;
    r->c->k[r->c->n++] = k;
}

static void rc_push(rcomp *r, const node *at, dim d, int b)
{
    if (r->sp >= 16) ev_error(r->in, at, "when: the condition is too deep");
    r->st[r->sp] = d;
    r->isb[r->sp++] = b;
}

static int name_is(const node *n, const char *s)
{
    return n->k == N_NAME && (int)strlen(s) == n->u.str.len &&
           !memcmp(n->u.str.s, s, (size_t)n->u.str.len);
}

static void rc(rcomp *r, const node *n)
{
    interp *in = r->in;
    char b1[64], b2[64];
    switch (n->k) {
    case N_NUM:
        rc_emit(r, n, DRL_RC_CONST, n->u.num.x);
        rc_push(r, n, n->u.num.d, 0);
        return;
    case N_BOOL:
        rc_emit(r, n, DRL_RC_CONST, n->u.b);
        rc_push(r, n, DIM_NONE, 1);
        return;
    case N_NAME: {
        static const struct { const char *s; int col; } live[] = {
            {"t", 0}, {"time", 0}, {"depth", 1}, {"feed_cmd", 2}, {"feed", 3},
            {"rpm_cmd", 4}, {"rpm", 5}, {"rop", 6}, {"prot", 7}, {"rn", 8},
            {"mode", 9}};
        for (size_t i = 0; i < sizeof live / sizeof live[0]; i++)
            if (name_is(n, live[i].s)) {
                int col = live[i].col;
                rc_emit(r, n, DRL_RC_SIG, col);
                if (un_col_scale(col) != 1) {
                    rc_emit(r, n, DRL_RC_CONST, un_col_scale(col));
                    rc_emit(r, n, DRL_RC_MUL, 0);
                }
                rc_push(r, n, un_col_dim(col), 0);
                return;
            }
        /* the controller's presets, by their names */
        static const char *const pn[] = {"rn_max", "rn_set", "pr_max", "pr_set",
                                         "prot_max", "prot_set"};
        for (int i = 0; i < 6; i++)
            if (name_is(n, pn[i])) {
                double v = i == 0 ? r->p->rn_max / 12 : i == 1 ? r->p->rn_set / 12
                           : (i == 2 || i == 4) ? r->p->pr_max : r->p->pr_set;
                rc_emit(r, n, DRL_RC_CONST, v);
                rc_push(r, n, i < 2 ? DIM_INREV : DIM_PSI, 0);
                return;
            }
        value v = r->ev(r->ctx, n);
        if (v.k == V_BOOL) {
            rc_emit(r, n, DRL_RC_CONST, v.b);
            rc_push(r, n, DIM_NONE, 1);
            return;
        }
        if (v.k != V_NUM)
            ev_error(in, n, "when: '%.*s' is %s; a condition reads signals "
                     "(t, depth, feed, rpm, rop, prot, rn, feed_cmd, rpm_cmd, "
                     "mode), the presets and numbers", n->u.str.len, n->u.str.s,
                     ev_kindname(&v, b1, sizeof b1));
        rc_emit(r, n, DRL_RC_CONST, v.x);
        rc_push(r, n, v.d, 0);
        return;
    }
    case N_UNARY:
        rc(r, n->u.op.a);
        if (n->u.op.op == T_NOT) {
            if (!r->isb[r->sp - 1])
                ev_error(in, n, "when: 'not' needs a condition");
            rc_emit(r, n, DRL_RC_NOT, 0);
        } else {
            if (r->isb[r->sp - 1]) ev_error(in, n, "when: '-' needs a number");
            rc_emit(r, n, DRL_RC_NEG, 0);
        }
        return;
    case N_BIN: {
        toktype op = n->u.op.op;
        rc(r, n->u.op.a);
        rc(r, n->u.op.b);
        dim db = r->st[--r->sp], da = r->st[r->sp - 1];
        int bb = r->isb[r->sp], ba = r->isb[r->sp - 1];
        if (op == T_AND || op == T_OR) {
            if (!ba || !bb)
                ev_error(in, n, "when: '%s' joins conditions", op == T_AND ? "and" : "or");
            rc_emit(r, n, op == T_AND ? DRL_RC_AND : DRL_RC_OR, 0);
            r->isb[r->sp - 1] = 1;
            return;
        }
        if (ba || bb) ev_error(in, n, "when: arithmetic and comparisons take numbers");
        int cmp = op == T_LT || op == T_LE || op == T_GT || op == T_GE ||
                  op == T_EQEQ || op == T_NE;
        if ((cmp || op == T_PLUS || op == T_MINUS) && !dim_eq(da, db))
            ev_error(in, n, "when: unit mismatch: %s and %s",
                     un_dimname(da, b1, sizeof b1), un_dimname(db, b2, sizeof b2));
        drl_rc_op o;
        switch (op) {
        case T_PLUS: o = DRL_RC_ADD; break;
        case T_MINUS: o = DRL_RC_SUB; break;
        case T_STAR: o = DRL_RC_MUL; r->st[r->sp - 1] = dim_mul(da, db); break;
        case T_SLASH: o = DRL_RC_DIV; r->st[r->sp - 1] = dim_div(da, db); break;
        case T_LT: o = DRL_RC_LT; break;
        case T_LE: o = DRL_RC_LE; break;
        case T_GT: o = DRL_RC_GT; break;
        case T_GE: o = DRL_RC_GE; break;
        case T_EQEQ: o = DRL_RC_EQ; break;
        case T_NE: o = DRL_RC_NE; break;
        default: ev_error(in, n, "when: the operators are + - * / < <= > >= == != "
                          "and or not");
        }
        rc_emit(r, n, o, 0);
        if (cmp) {
            r->st[r->sp - 1] = DIM_NONE;
            r->isb[r->sp - 1] = 1;
        }
        return;
    }
    case N_CALL: {
        const node *f = n->u.list.fn;
        if (name_is(f, "abs") && n->u.list.n == 1) {
            rc(r, n->u.list.it[0].v);
            rc_emit(r, n, DRL_RC_ABS, 0);
            return;
        }
        if ((name_is(f, "min") || name_is(f, "max")) && n->u.list.n == 2) {
            rc(r, n->u.list.it[0].v);
            rc(r, n->u.list.it[1].v);
            dim db = r->st[--r->sp];
            if (!dim_eq(db, r->st[r->sp - 1]))
                ev_error(in, n, "when: unit mismatch in %s", name_is(f, "min") ? "min" : "max");
            rc_emit(r, n, name_is(f, "min") ? DRL_RC_MIN : DRL_RC_MAX, 0);
            return;
        }
        break;
    }
    default:
        break;
    }
    ev_error(in, n, "when: a condition uses signals, presets, numbers, + - * /, "
             "comparisons, and or not, abs, min and max");
}

static void compile_rule(interp *in, const node *w, const drl_presets *p,
                         env_eval_fn ev, void *ctx, drl_rule *ru)
{
    memset(ru, 0, sizeof *ru);
    rcomp r = {in, &ru->cond, p, ev, ctx, {{{0}}}, {0}, 0};
    rc(&r, w->u.when.cond);
    if (!r.isb[0])
        ev_error(in, w->u.when.cond, "when: expected a condition (a comparison), "
                 "as in 'when prot > pr_max + 300 psi: stop'");
    drl_err e;
    if (drl_cond_check(&ru->cond, &e)) ev_error(in, w, "when: %s", e.msg);
    if (w->u.when.hold) {
        value h = ev(ctx, w->u.when.hold);
        ru->hold = ev_want_num(in, w->u.when.hold, &h, DIM_S, "when: 'for'");
        if (ru->hold < 0) ev_error(in, w->u.when.hold, "when: 'for' is a duration");
    }
    const node *a = w->u.when.act;
    if (name_is(a, "stop")) ru->act = DRL_RULE_STOP;
    else if (name_is(a, "trip")) ru->act = DRL_RULE_SAFE;
    else if (a->k == N_STR) ru->act = DRL_RULE_WARN;
    else
        ev_error(in, a, "when: the action is stop (the safe action, then the "
                 "run ends), trip (the safe action until the condition clears "
                 "and the data is good) or a warning in quotes");
    int k = 0;
    const char *s = w->src;
    for (int i = 0; i < w->srclen && k < (int)sizeof ru->text - 1; i++) {
        char ch = s[i] == '\n' || s[i] == '\t' ? ' ' : s[i];
        if (ch == ' ' && k && ru->text[k - 1] == ' ') continue;
        ru->text[k++] = ch;
    }
    ru->text[k] = 0;
}

/* ---------------------------------------------------------- field run */

typedef struct {
    interp *in;
    runres *rr;
    int nomem, echo;
    const char *name;
    int nlen;
} fctx;

static int keep_row(void *p, const drl_row *row)
{
    fctx *c = p;
    drl_rec *r = &c->rr->rec;
    if (r->n == r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 4096;
        if (c->in->rows_total + cap - r->cap > EV_MAXROWS) { c->nomem = 1; return 0; }
        drl_row *nr = realloc(r->rows, cap * sizeof *nr);
        if (!nr) { c->nomem = 1; return 0; }
        c->in->rows_total += cap - r->cap;
        r->rows = nr;
        r->cap = cap;
    }
    r->rows[r->n++] = *row;
    return 0;
}

static void echo_event(void *p, double t, const char *kind, const char *detail)
{
    fctx *c = p;
    /* limits that bind are in the event log; the console keeps to what
     * changes the run's course */
    if (c->echo && strcmp(kind, "limit")) ev_say(c->in, "run %.*s: %.3f s %s: %s", c->nlen, c->name, t, kind, detail);
}

static FILE *open_log(const char *dir, const char *name, const char *suffix,
                      char *path, size_t n)
{
    snprintf(path, n, "%s/%s%s", dir, name, suffix);
    FILE *f = fopen(path, "w");
    /* whole periods in one write: a kill leaves only complete lines */
    if (f) setvbuf(f, NULL, _IOFBF, 1 << 16);
    return f;
}

static runres *field_run(interp *in, const node *at, const char *name,
                         int nlen, const value *rec, const node *until,
                         env_eval_fn ev, void *ctx)
{
    /* its fields were checked against FIELD_RUN_FIELDS */
    runres *rr = bi_mkobj(in, at, sizeof *rr);
    rr->name = name;
    rr->nlen = nlen;
    rr->at = at;
    rr->next = in->runs;
    in->runs = rr;
    /* many copies of the script at once (ranks, a sweep's cases): a
     * drill takes one commander */
    if (in->o->no_field)
        ev_error(in, at, "run %s: a field run %s", name, in->o->no_field);
    const value *v = ev_field(rec, "driver");
    const drvspec *ds = ev_want_obj(in, v->at, v, O_DRIVER, "run: 'driver'");
    if (!(v = ev_field(rec, "controller")))
        ev_error(in, at, "run %s: a field run needs 'controller'", name);
    const drl_ctlspec *cs = ev_want_obj(in, v->at, v, O_CTL, "run: 'controller'");
    drl_ctl *ctl = bi_mkobj(in, at, sizeof *ctl);
    drl_err e;
    if (drl_ctl_init(ctl, &cs->rn, &cs->prot, &cs->p, cs->logic, cs->bumpless, &e))
        ev_error(in, v->at, "run: %s", e.msg);
    drl_field_cfg *fc = bi_mkobj(in, at, sizeof *fc);
    drl_field_cfg_default(fc);
    drl_simcfg sc;
    drl_simcfg_default(&sc);
    if (!(v = ev_field(rec, "rpm")))
        ev_error(in, at, "run %s: needs 'rpm'", name);
    fc->rpm_sched = run_rpm_arg(in, v, &sc, "run");
    fc->rpm_set = sc.rpm_set;
    sc.t_max = 3600;
    run_cfg(in, at, rec, until, ev, ctx, &sc, "run");
    fc->t_max = sc.t_max;
    fc->depth_stop = sc.depth_stop;
    int bus = ds->kind == FD_MODBUS || ds->kind == FD_ENIP;
    const char *busname = ds->kind == FD_ENIP ? "EtherNet/IP" : "Modbus";
    if (bus) { /* the local drivers keep the defaults */
        fc->backoff_min = ds->backoff_min;
        fc->backoff_max = ds->backoff_max;
        fc->give_up = ds->give_up;
    }
    /* the interlocks: declared apart from the controller; a real drill
     * must have them written down */
    guardspec gdef;
    const guardspec *gs;
    if ((v = ev_field(rec, "guard"))) {
        gs = ev_want_obj(in, v->at, v, O_GUARD, "run: 'guard'");
    } else if (bus) {
        ev_error(in, at, "run %s: a field run on %s %s drill needs 'guard' "
                 "(its hard and slew limits, watchdog and safe action)", name,
                 ds->kind == FD_ENIP ? "an" : "a", busname);
    } else {
        memset(&gdef, 0, sizeof gdef);
        gdef.g.feed.lo = 0;
        gdef.g.feed.hi = cs->prot.umax > cs->rn.umax ? cs->prot.umax : cs->rn.umax;
        gdef.g.rpm.lo = 0;
        gdef.g.rpm.hi = 200;
        gdef.g.watchdog = 0.1;
        gdef.g.safe = DRL_SAFE_RAMP;
        gdef.g.ramp_rate = 1000;
        gdef.rearm_after = 1;
        gdef.finish = 10;
        gs = &gdef;
    }
    drl_guard *g = bi_mkobj(in, at, sizeof *g);
    if (drl_guard_init(g, &gs->g, &e)) ev_error(in, at, "run: %s", e.msg);
    if (gs->g.watchdog < ctl->ts)
        ev_error(in, v ? v->at : at, "run %s: the watchdog (%g s) is shorter "
                 "than the controller's period (%g s)", name, gs->g.watchdog, ctl->ts);
    if (bus && ds->timeout * ds->speed >= gs->g.watchdog)
        ev_error(in, v ? v->at : at, "run %s: the %s timeout (%g s) must be "
                 "shorter than the watchdog (%g s of run time): a stalled PLC "
                 "would hold the loop past it", name, busname, ds->timeout,
                 gs->g.watchdog / ds->speed);
    fc->stop_on_trip = gs->stop_on_trip;
    fc->rearm_after = gs->rearm_after;
    fc->finish = gs->finish;
    /* the rules */
    const node *rn = at->u.st.v;
    for (int i = 0; i < rn->u.list.n; i++) {
        const node *w = rn->u.list.it[i].v;
        if (w->k != N_WHEN) continue;
        if (fc->nrules >= DRL_FIELD_MAXRULES)
            ev_error(in, w, "run %s: at most %d rules", name, DRL_FIELD_MAXRULES);
        compile_rule(in, w, &cs->p, ev, ctx, &fc->rules[fc->nrules++]);
    }
    const drl_drill *plant_drill = NULL;
    drl_drill *dr = NULL;
    if ((v = ev_field(rec, "drill"))) {
        const void *dsp = ev_want_obj(in, v->at, v, O_DRILL, "run: 'drill'");
        dr = bi_mkobj(in, at, sizeof *dr);
        lp_drill_build(in, v->at, dsp, dr);
        plant_drill = dr;
    }
    if (ds->kind == FD_SIM) {
        dr = bi_mkobj(in, at, sizeof *dr);
        lp_drill_build(in, at, ds->drill, dr);
    }
    /* a drill's layers as the crew knows them, for layer_metrics */
    const drl_strata *known = NULL;
    if ((v = ev_field(rec, "strata")))
        known = ev_want_obj(in, v->at, v, O_STRATA, "run: 'strata'");
    rr->strata = known;
    rr->ctl = cs;
    int picked = !in->o->only || (strlen(in->o->only) == (size_t)nlen &&
                                  !memcmp(in->o->only, name, (size_t)nlen));
    if (in->o->only && picked) in->only_matched = 1;
    if (in->dry || !picked) return rr;

    /* the driver */
    drl_drv drv;
    drl_drv_sim *dsim = NULL;
    drl_drv_replay drep;
    drl_drv_stdio *dstd = NULL;
    drl_drv_modbus *dmb = NULL;
    drl_drv_enip *dep = NULL;
    FILE *fin = NULL, *fout = NULL;
    drl_status st = DRL_OK;
    const char *where = "";
    char wbuf[128];
    fctx fx = {in, rr, 0, 1, name, nlen};
    switch (ds->kind) {
    case FD_SIM:
        dsim = bi_mkobj(in, at, sizeof *dsim);
        st = drl_drv_sim_init(&drv, dsim, dr, ds->strata, ds->d0, ds->dt, &e);
        where = "the in-process plant";
        break;
    case FD_REPLAY:
        st = drl_drv_replay_init(&drv, &drep, ds->log, ds->t0, &e);
        where = "a replayed log";
        break;
    case FD_STDIO:
        dstd = bi_mkobj(in, at, sizeof *dstd);
        fin = strcmp(ds->in, "-") ? fopen(ds->in, "r") : stdin;
        if (!fin) {
            in->status = DRL_SCRIPT_NOINPUT;
            ev_error(in, at, "run %s: cannot read '%s': %s", name, ds->in, strerror(errno));
        }
        fout = strcmp(ds->out, "-") ? fopen(ds->out, "w") : stdout;
        if (!fout) {
            if (fin != stdin) fclose(fin);
            in->status = DRL_SCRIPT_IO;
            ev_error(in, at, "run %s: cannot write '%s': %s", name, ds->out, strerror(errno));
        }
        /* the command stream owns stdout: no echo there */
        if (fout == stdout) fx.echo = 0;
        st = drl_drv_stdio_init(&drv, dstd, fin, strcmp(ds->in, "-") ? ds->in : "<stdin>",
                                fout, &e);
        where = "stdio";
        break;
    case FD_MODBUS:
        dmb = bi_mkobj(in, at, sizeof *dmb);
        st = drl_drv_modbus_init(&drv, dmb, &ds->mb, &e);
        snprintf(wbuf, sizeof wbuf, "modbus %s:%d", ds->mb.host, ds->mb.port);
        where = wbuf;
        break;
    case FD_ENIP:
        dep = bi_mkobj(in, at, sizeof *dep);
        st = drl_drv_enip_init(&drv, dep, &ds->eip, &e);
        snprintf(wbuf, sizeof wbuf, "enip %s:%d", ds->eip.host, ds->eip.port);
        where = wbuf;
        break;
    }
    if (st) ev_error(in, at, "run %s: %s", name, e.msg);
    if (ds->speed > 0) {
        drv.realtime = 1;
        fc->speed = ds->speed;
    }
    if (plant_drill) drv.plant = &plant_drill->cfg;
    /* the logs: always, a field run is its record */
    const char *dir = in->o->out_dir ? in->o->out_dir : ".";
    char lpath[1100], epath[1100];
    fc->log = open_log(dir, name, ".csv", lpath, sizeof lpath);
    fc->events = fc->log ? open_log(dir, name, ".events.csv", epath, sizeof epath) : NULL;
    if (!fc->events) {
        int en = errno;
        if (fc->log) fclose(fc->log);
        if (fin && fin != stdin) fclose(fin);
        if (fout && fout != stdout) fclose(fout);
        in->status = DRL_SCRIPT_IO;
        ev_error(in, at, "run %s: cannot write '%s': %s", name,
                 fc->log ? epath : lpath, strerror(en));
    }
    fc->stop = in->o->interrupt;
    fc->sink = keep_row;
    fc->sink_ctx = &fx;
    fc->on_event = echo_event;
    fc->event_ctx = &fx;
    /* the lateness of each period, for the jitter in the summary (the
     * first hour at 100 Hz; later periods are run, not measured) */
    if (drv.realtime) {
        fc->late_cap = 360000;
        fc->late = malloc(fc->late_cap * sizeof *fc->late);
        if (!fc->late) fc->late_cap = 0;
    }
    drl_field_result res;
    st = drl_field_run(fc, &drv, ctl, g, &res, &e);
    char jit[160] = "";
    if (fc->late && res.nlate > 0) {
        qsort(fc->late, res.nlate, sizeof *fc->late, drl_cmp_double);
        size_t n = res.nlate;
        snprintf(jit, sizeof jit, "; period %.0f ms late by median %.3f ms, "
                 "p99 %.3f ms, worst %.3f ms, %ld missed", ctl->ts * 1e3 / fc->speed,
                 fc->late[n / 2] * 1e3, fc->late[(size_t)(0.99 * (double)(n - 1))] * 1e3,
                 fc->late[n - 1] * 1e3, res.missed);
    }
    free(fc->late);
    fc->late = NULL;
    int bad = fclose(fc->log) | fclose(fc->events);
    if (fin && fin != stdin) fclose(fin);
    if (fout && fout != stdout && fclose(fout)) bad = 1;
    if (st) {
        in->status = st == DRL_EIO ? DRL_SCRIPT_IO : DRL_SCRIPT_ERROR;
        ev_error(in, at, "run %s: %s", name, e.msg);
    }
    if (bad) {
        in->status = DRL_SCRIPT_IO;
        ev_error(in, at, "run %s: cannot write its logs in '%s'", name, dir);
    }
    if (fx.nomem) {
        in->status = DRL_SCRIPT_INTERNAL;
        ev_error(in, at, "run %s: out of memory for its log (the files are "
                 "complete)", name);
    }
    rr->simulated = 1;
    rr->dt_log = ctl->ts;
    if (ds->kind == FD_SIM && !known) rr->strata = ds->strata;
    rr->switches = res.switches;
    rr->t_end = res.t_end;
    rr->depth_end = res.depth_end;
    in->runs_done++;
    if (fx.echo) {
        drl_window all = {0, -INFINITY, INFINITY};
        ev_say(in, "run %s: field run on %s: %.3f ft at %.2f s, %d mode switch%s, "
               "peak feed command %.0f psi, %d interlock trip%s, %d reconnect%s; "
               "%s%s", name, where, res.depth_end, res.t_end, res.switches,
               res.switches == 1 ? "" : "es",
               rr->rec.n ? drl_q_max(&rr->rec, 2, all) : 0.0, res.trips,
               res.trips == 1 ? "" : "s", res.reconnects, res.reconnects == 1 ? "" : "s",
               res.why, jit);
        ev_say(in, "run %s: logs %s, %s", name, lpath, epath);
    }
    switch (res.end) {
    case DRL_END_OPERATOR:
        /* the stop is spent: a REPL goes on with a clear flag */
        if (in->o->interrupt) *in->o->interrupt = 0;
        in->status = DRL_SCRIPT_STOPPED;
        ev_error(in, at, "run %s: operator stop at t = %.2f s (the safe action "
                 "ran)", name, res.t_end);
    case DRL_END_INTERLOCK:
    case DRL_END_FAULT:
        in->status = DRL_SCRIPT_INTERLOCK;
        ev_error(in, at, "run %s: stopped at t = %.2f s: %s", name, res.t_end, res.why);
    default:
        break;
    }
    return rr;
}

/* a run with a 'driver' is a field run */
static value s_run(interp *in, const stmt_args *a)
{
    value v = ev_nil();
    v.k = V_RUN;
    v.run = field_run(in, a->st, a->name, a->nlen, a->rec, a->until, a->ev,
                      a->ctx);
    return v;
}

static const builtin fl_builtins[] = {
    {"modbus", "modbus { host, port, unit, timeout, read, write, write_policy, "
     "keepalive, reconnect, give_up, speed }",
     "a Modbus TCP drill: its sensors' and commands' points, for a field run's "
     "'driver'" MODBUS_FIELDS(EV_FTEXT), b_modbus},
    {"enip", "enip { host, port, slot, route, timeout, read, write, "
     "write_policy, keepalive, reconnect, give_up, speed }",
     "an EtherNet/IP drill (Allen-Bradley Logix tags or SLC/MicroLogix data "
     "files): its sensors' and commands' points, for a field run's 'driver'"
     ENIP_FIELDS(EV_FTEXT), b_enip},
    {"sim", "sim { drill, strata, from = 0 ft, dt = 2.5 ms, speed = 0 }",
     "the plant in process as a field run's 'driver' (speed 0: as fast as it "
     "goes)" SIM_FIELDS(EV_FTEXT), b_sim},
    {"replay", "replay { data, from, speed = 0 }",
     "a measured log's channels as a field run's sensors" REPLAY_FIELDS(EV_FTEXT),
     b_replay},
    {"stdio", "stdio { in = \"-\", out = \"-\" }",
     "CSV sensors in, one line a period, and commands out, for a field run's "
     "'driver'" STDIO_FIELDS(EV_FTEXT), b_stdio},
    {"input", "input(addr, type = uint16, order = ABCD, scale = 1, offset = 0)",
     "a Modbus input register point: value = scale x raw + offset", b_point},
    {"holding", "holding(addr, type = uint16, order = ABCD, scale = 1, offset = 0)",
     "a Modbus holding register point", b_point},
    {"coil", "coil(addr)", "a Modbus coil point (a bit, read or written)",
     b_point},
    {"discrete", "discrete(addr)", "a Modbus discrete input point (a bit)",
     b_point},
    {"tag", "tag(name, type = real, scale = 1, offset = 0)",
     "an EtherNet/IP Logix tag point (type real, dint, int, sint or bool): "
     "value = scale x raw + offset", b_tag},
    {"file", "file(addr, scale = 1, offset = 0)",
     "an SLC/MicroLogix data file point: \"N7:3\" (INT), \"F8:2\" (REAL) or "
     "\"B3:0/1\" (a bit)", b_file},
    {"guard", "guard { feed, feed_rate, rpm, rpm_rate, watchdog, safe, ramp, "
     "retract, sensors, on_trip, rearm_after, finish }",
     "a field run's interlocks: hard and slew limits, watchdog, sensor checks "
     "and the safe action" GUARD_FIELDS(EV_FTEXT), b_guard},
};

#define FIELD_RUN_FIELDS(X)                                                  \
    X("driver", "a driver", "modbus { }, enip { }, sim { }, replay { } or " \
      "stdio { }")                                                           \
    X("controller", "a controller", "closed loop; its ts is the period")   \
    X("rpm", "a speed (rpm) or a schedule", "the rotary speed command")    \
    X("guard", "a guard", "the interlocks; needed with modbus and enip, "   \
      "else a "                                                              \
      "default guard")                                                       \
    X("until", "a condition", "as in run")                                  \
    X("limit", "a time (s)", "as in run; default 3600 s")                   \
    X("drill", "a drill", "gives the mse column a bit")                     \
    X("strata", "a strata", "the layers the bit is believed to cross: "     \
      "layer_metrics judges the run by them")
static const ev_fdoc field_run_fd[] = {FIELD_RUN_FIELDS(EV_FDOC)};

static const stmt_def fl_stmts[] = {
    {"run", "driver", 1, s_run,
     "run NAME { driver, controller, rpm, guard, until, limit, drill, "
     "strata, when cond [for time]: action }",
     "a field run (a run with a 'driver'): reads, checks the rules, "
     "controls, guards and writes each period; 'when' rules: action stop, "
     "trip or a warning string" FIELD_RUN_FIELDS(EV_FTEXT), field_run_fd,
     EV_COUNT(field_run_fd)},
};

const ev_lib fl_lib = {fl_builtins, EV_COUNT(fl_builtins),
                       fl_stmts, EV_COUNT(fl_stmts)};
