/* eval.c - the .drl evaluator: environments, expressions, statements */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <limits.h>
#include <dirent.h>

#include "interp.h"

/* a scope: its names in the order they were defined (the REPL lists
 * them), with a hash index once it holds more than a few, so a script of
 * 100 000 lets defines and looks up each in constant time */
struct env {
    env *up;
    int n, cap;
    const char **names;
    int *lens;
    value *vals;
    const node **where;
    int *slot;      /* open addressing: 1 + entry, 0 empty; NULL while small */
    unsigned nslot; /* a power of two, at least twice cap */
};
#define ENV_SMALL 8 /* up to this many names a scan is as quick */

/* ------------------------------------------------------------ errors */

void ev_diag(interp *in, const srcfile *f, int line, int col, const char *msg)
{
    in->ndiag_seen++;
    if (in->ndiag == in->capdiag && in->ndiag < EV_MAXDIAG) {
        int cap = in->capdiag ? 2 * in->capdiag : 8;
        if (cap > EV_MAXDIAG) cap = EV_MAXDIAG;
        /* the message that says the arena is full must find room: the
         * diagnostics are few (EV_MAXDIAG) and may pass its limit */
        size_t limit = in->a.limit;
        in->a.limit = 0;
        drl_diag *d = ar_alloc(&in->a, (size_t)cap * sizeof *d);
        in->a.limit = limit;
        if (!d) return;
        if (in->ndiag) memcpy(d, in->diags, (size_t)in->ndiag * sizeof *d);
        in->diags = d;
        in->capdiag = cap;
    }
    drl_diag *d;
    if (in->ndiag < EV_MAXDIAG) {
        d = &in->diags[in->ndiag++];
    } else {
        /* the first ones, a count of those left out, and the latest (the
         * error that stopped the script, often) */
        d = &in->diags[EV_MAXDIAG - 2];
        memset(d, 0, sizeof *d);
        snprintf(d->msg, sizeof d->msg, "(%d more messages not shown)",
                 in->ndiag_seen - (EV_MAXDIAG - 1));
        d = &in->diags[EV_MAXDIAG - 1];
    }
    memset(d, 0, sizeof *d);
    d->file = f ? f->name : NULL;
    d->line = line;
    d->col = col;
    snprintf(d->msg, sizeof d->msg, "%s", msg);
    if (f && line > 0) {
        /* from the last line found, when it is on the way: an assert that
         * fails on each pass of a loop does not rescan the file */
        const char *p = f->text;
        int l = f->line0 > 0 ? f->line0 : 1;
        if (in->dline_f == f && in->dline <= line) {
            p = in->dline_p;
            l = in->dline;
        }
        for (; l < line && *p; p++)
            if (*p == '\n') l++;
        in->dline_f = f;
        in->dline = l;
        in->dline_p = p;
        const char *e = p;
        while (*e && *e != '\n') e++;
        d->src_line = p;
        d->src_len = (int)(e - p);
    }
}

void ev_error(interp *in, const node *at, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    ev_diag(in, at ? at->f : NULL, at ? at->line : 0, at ? at->col : 0, msg);
    if (in->status == DRL_SCRIPT_OK) in->status = DRL_SCRIPT_ERROR;
    longjmp(*in->jb, 1);
}

void ev_oom(interp *in, const node *at)
{
    in->status = DRL_SCRIPT_INTERNAL;
    /* the arena's own limit, or the system's memory (a log's series) */
    if (in->a.used + (1u << 16) >= in->a.limit)
        ev_error(in, at, "out of memory: the script passed its limit of %zu MB "
                 "for values, names and results", in->a.limit >> 20);
    ev_error(in, at, "out of memory: the system gave no more");
}


static void *ealloc(interp *in, const node *at, size_t n)
{
    void *p = ar_alloc(&in->a, n);
    if (!p) ev_oom(in, at);
    return p;
}

/* ------------------------------------------------------------ values */

value ev_nil(void)
{
    value v;
    memset(&v, 0, sizeof v);
    return v;
}

value ev_num(double x, dim d)
{
    value v = ev_nil();
    v.k = V_NUM;
    v.x = x;
    v.d = d;
    return v;
}

value ev_str(const char *s, size_t n)
{
    value v = ev_nil();
    v.k = V_STR;
    v.s = s;
    v.slen = (int)n;
    return v;
}

value ev_bool(int b)
{
    value v = ev_nil();
    v.k = V_BOOL;
    v.b = b;
    return v;
}

value ev_rec_new(interp *in, const node *at, int n)
{
    value r = ev_nil();
    r.k = V_REC;
    /* one more than asked: a record of no fields is not a zero-size block */
    r.items = ar_alloc(&in->a, (size_t)(n + 1) * sizeof(value));
    r.keys = ar_alloc(&in->a, (size_t)(n + 1) * sizeof(char *));
    r.klens = ar_alloc(&in->a, (size_t)(n + 1) * sizeof(int));
    if (!r.items || !r.keys || !r.klens) ev_oom(in, at);
    return r;
}

void ev_rec_put(value *r, const char *key, value v, const node *at)
{
    if (!v.at) v.at = at;
    r->items[r->n] = v;
    r->keys[r->n] = key;
    r->klens[r->n] = (int)strlen(key);
    r->n++;
}

static const char *const okind_name[] = {
    "rock", "strata", "transfer function", "actuator", "drill", "piv",
    "presets", "controller", "schedule", "data log", "model", "effect",
    "driver", "guard", "register point"};

const char *ev_kindname(const value *v, char *buf, size_t n)
{
    switch (v->k) {
    case V_NIL: return "nothing";
    case V_NUM:
        if (dim_none(v->d)) return "a number";
        snprintf(buf, n, "a %s", un_dimname(v->d, buf + n / 2, n / 2));
        return buf;
    case V_BOOL: return "true/false";
    case V_STR: return "a string";
    case V_SYM: snprintf(buf, n, "the choice '%.*s'", v->slen, v->s); return buf;
    case V_LIST: return "a list";
    case V_REC: return "a record";
    case V_FN: return "a function";
    case V_BUILTIN: return "a builtin function";
    case V_OBJ: snprintf(buf, n, "a %s", okind_name[v->ok]); return buf;
    case V_RUN: return "a run";
    case V_SIGNAL: return "a signal";
    case V_WINDOW: return "a window";
    case V_RANGE: return "a range";
    }
    return "?";
}

static void show_num(double x, dim d, char *buf, size_t n)
{
    double f;
    char tmp[64];
    const char *u = un_show(d, &f, tmp, sizeof tmp);
    if (isnan(x)) snprintf(buf, n, "(not simulated)%s%s", *u ? " " : "", u);
    else snprintf(buf, n, "%.6g%s%s", x * f, *u ? " " : "", u);
}

/* nested lists show to this depth, then "[...]": a list can nest as
 * deep as a script has lets, and the text is short anyway */
#define SHOW_DEPTH 8

static void show(const value *v, char *buf, size_t n, int depth)
{
    switch (v->k) {
    case V_NUM: show_num(v->x, v->d, buf, n); return;
    case V_BOOL: snprintf(buf, n, "%s", v->b ? "true" : "false"); return;
    case V_STR: snprintf(buf, n, "%.*s", v->slen, v->s); return;
    case V_SYM: snprintf(buf, n, "%.*s", v->slen, v->s); return;
    case V_LIST: {
        if (depth >= SHOW_DEPTH) {
            snprintf(buf, n, "[...]");
            return;
        }
        size_t k = 0;
        k += (size_t)snprintf(buf + k, n - k, "[");
        for (int i = 0; i < v->n && k < n; i++) {
            char one[96];
            show(&v->items[i], one, sizeof one, depth + 1);
            k += (size_t)snprintf(buf + k, n - k, "%s%s", i ? ", " : "", one);
        }
        if (k < n) snprintf(buf + k, n - k, "]");
        return;
    }
    case V_RUN:
        snprintf(buf, n, "run %.*s", v->run->nlen, v->run->name);
        return;
    case V_SIGNAL:
        snprintf(buf, n, "%.*s.%s", v->run->nlen, v->run->name,
                 drl_col_names[v->col]);
        return;
    case V_WINDOW: {
        char a[48], b[48];
        show_num(v->x, v->d, a, sizeof a);
        show_num(v->hi, v->d, b, sizeof b);
        snprintf(buf, n, "%s %s .. %s", v->b ? "depth" : "time", a, b);
        return;
    }
    case V_RANGE: {
        char a[48], b[48];
        show_num(v->x, v->d, a, sizeof a);
        show_num(v->hi, v->d, b, sizeof b);
        snprintf(buf, n, v->b ? "logscale(%s .. %s)" : "%s .. %s", a, b);
        return;
    }
    default: {
        char tmp[64];
        snprintf(buf, n, "<%s>", ev_kindname(v, tmp, sizeof tmp));
    }
    }
}

void ev_show(const value *v, char *buf, size_t n) { show(v, buf, n, 0); }

/* equality of strings, choices, and lists of numbers, strings and
 * true/false; 0 when the two cannot be compared, -1 when lists nest
 * deeper than EV_MAXDEPTH (the C stack bounds the comparison) */
static int equal(const value *a, const value *b, int *eq, int depth)
{
    if ((a->k == V_STR || a->k == V_SYM) && a->k == b->k) {
        *eq = a->slen == b->slen && !memcmp(a->s, b->s, (size_t)a->slen);
        return 1;
    }
    if (a->k == V_NUM && b->k == V_NUM) {
        *eq = dim_eq(a->d, b->d) && a->x == b->x;
        return 1;
    }
    if (a->k == V_BOOL && b->k == V_BOOL) {
        *eq = a->b == b->b;
        return 1;
    }
    if (a->k == V_LIST && b->k == V_LIST) {
        if (depth >= EV_MAXDEPTH) return -1;
        *eq = a->n == b->n;
        for (int i = 0; *eq && i < a->n; i++) {
            int e, r = equal(&a->items[i], &b->items[i], &e, depth + 1);
            if (r <= 0) return r;
            *eq = e;
        }
        return 1;
    }
    return 0;
}

int ev_equal(const value *a, const value *b, int *eq)
{
    return equal(a, b, eq, 0) > 0;
}

int ev_sym_is(const value *v, const char *s)
{
    return v->k == V_SYM && (int)strlen(s) == v->slen &&
           memcmp(v->s, s, (size_t)v->slen) == 0;
}

double ev_want_num(interp *in, const node *at, const value *v, dim d,
                   const char *what)
{
    char b1[96], b2[96];
    if (v->k == V_NUM && isnan(v->x)) in->nan_arg = 1;
    if (v->k != V_NUM)
        ev_error(in, at, "%s: expected %s, found %s", what,
                 dim_none(d) ? "a number" : un_dimname(d, b1, sizeof b1),
                 ev_kindname(v, b2, sizeof b2));
    if (!dim_eq(v->d, d)) {
        /* a plain number stands for the thesis unit of the parameter */
        if (dim_none(v->d)) {
            double f;
            char t[64];
            un_show(d, &f, t, sizeof t);
            return v->x / f;
        }
        ev_error(in, at, "%s: expected %s, found %s", what,
                 dim_none(d) ? "a plain number" : un_dimname(d, b1, sizeof b1),
                 ev_kindname(v, b2, sizeof b2));
    }
    return v->x;
}

void *ev_want_obj(interp *in, const node *at, const value *v, okind k,
                  const char *what)
{
    char b[96];
    if (v->k != V_OBJ || v->ok != k)
        ev_error(in, at, "%s: expected a %s, found %s", what, okind_name[k],
                 ev_kindname(v, b, sizeof b));
    return v->obj;
}

static int arg_n(int argc, const char *const *names, const int *nlens,
                 const char *name, int l, int pos)
{
    for (int i = 0; i < argc; i++)
        if (names[i] && nlens[i] == l && memcmp(names[i], name, (size_t)l) == 0)
            return i;
    if (pos >= 0 && pos < argc && !names[pos]) return pos;
    return -1;
}

int ev_arg(int argc, const char *const *names, const int *nlens,
           const char *name, int pos)
{
    return arg_n(argc, names, nlens, name, (int)strlen(name), pos);
}

static void out(interp *in, const char *line);

/* ------------------------------------------------------------ envs */

static env *env_new(interp *in, env *up, const node *at)
{
    env *e = ealloc(in, at, sizeof *e);
    e->up = up;
    return e;
}

/* empty again, its arrays kept: a loop's pass or a call reuses its scope
 * (nothing refers to a scope once its pass or call is over: values are
 * copied out, and functions are not closures) */
static void env_reset(env *e)
{
    e->n = 0;
    if (e->slot) memset(e->slot, 0, e->nslot * sizeof *e->slot);
}

static unsigned env_hash(const char *s, int len)
{
    unsigned h = 2166136261u; /* FNV-1a */
    for (int i = 0; i < len; i++) h = (h ^ (unsigned char)s[i]) * 16777619u;
    return h;
}

static int env_find_here(const env *e, const char *s, int len)
{
    if (!e->slot) {
        for (int i = e->n - 1; i >= 0; i--)
            if (e->lens[i] == len && memcmp(e->names[i], s, (size_t)len) == 0)
                return i;
        return -1;
    }
    unsigned m = e->nslot - 1;
    for (unsigned h = env_hash(s, len) & m; e->slot[h]; h = (h + 1) & m) {
        int i = e->slot[h] - 1;
        if (e->lens[i] == len && memcmp(e->names[i], s, (size_t)len) == 0)
            return i;
    }
    return -1;
}

static void env_slot_add(env *e, int i)
{
    unsigned m = e->nslot - 1, h = env_hash(e->names[i], e->lens[i]) & m;
    while (e->slot[h]) h = (h + 1) & m;
    e->slot[h] = i + 1;
}

/* the hash index, sized for cap entries at most half full */
static void env_index(interp *in, env *e, const node *at)
{
    unsigned ns = 32;
    while (ns < 2u * (unsigned)e->cap) ns *= 2;
    if (ns != e->nslot) {
        e->slot = ealloc(in, at, ns * sizeof *e->slot);
        e->nslot = ns;
    } else {
        memset(e->slot, 0, ns * sizeof *e->slot);
    }
    for (int i = 0; i < e->n; i++) env_slot_add(e, i);
}

/* the choice words: names a script may not take, what each one is (for
 * the refusal and for drl help) */
static const struct { const char *word, *what; } choices[] = {
    {"thesis", "a switched actuator's mode (switched { mode: thesis })"},
    {"bumpless", "a switched actuator's mode (switched { mode: bumpless })"},
    {"plain", "an rn_prot controller's logic (rn_prot { logic: plain })"},
    {"section_7_4", "an rn_prot controller's logic (the thesis' Section 7.4)"},
    {"none", "a piv loop's antiwindup, or no limit (tune's limits; an enip driver's route)"},
    {"clamp", "a piv loop's antiwindup"},
    {"backcalc", "a piv loop's antiwindup (back-calculation, with tt)"},
    {"conditional", "a piv loop's antiwindup (conditional integration)"},
    {"time", "a window's axis (time a .. b), a plot's x, or until: time >= T"},
    {"depth", "a window's axis (depth a .. b), a plot's x, or until: depth >= D"},
    {"worst", "tune's combine: the worst scenario's cost"},
    {"penalty", "tune's constraints: the limits as penalties"},
    {"nlopt", "tune's constraints: the limits as NLopt constraints"},
    {"float32", "a Modbus point's type (input(addr, float32))"},
    {"uint16", "a Modbus point's type"},
    {"int16", "a Modbus point's type"},
    {"uint32", "a Modbus point's type"},
    {"int32", "a Modbus point's type"},
    {"ABCD", "a Modbus point's word order"},
    {"CDAB", "a Modbus point's word order"},
    {"BADC", "a Modbus point's word order"},
    {"DCBA", "a Modbus point's word order"},
    {"ramp", "a guard's safe action (feed down at the ramp rate)"},
    {"hold", "a guard's safe action (the commands hold)"},
    {"retract", "a guard's safe action (feed to the retract pressure)"},
    {"resume", "a guard's on_trip (control comes back)"},
    {"stop", "a guard's on_trip, or a rule's action (the run ends)"},
    {"on_change", "a modbus driver's write_policy"},
    {"every_period", "a modbus driver's write_policy"},
    {"real", "an enip tag's type (tag(\"Feed\", real))"},
    {"dint", "an enip tag's type"},
    {"int", "an enip tag's type"},
    {"sint", "an enip tag's type"},
    {"bool", "an enip tag's type"},
};

const char *ev_choice(int i, const char **what)
{
    if (i < 0 || i >= EV_COUNT(choices)) return NULL;
    if (what) *what = choices[i].what;
    return choices[i].word;
}

/* 'peak' is a builtin, 'hold' a guard's safe action: the refusal says
 * which */
static void reserved(interp *in, const node *at, const char *s, int len)
{
    const char *what;
    for (int i = 0; ev_choice(i, &what); i++)
        if ((int)strlen(choices[i].word) == len &&
            !memcmp(choices[i].word, s, (size_t)len)) {
            /* the part before ' (' */
            int wl = (int)strcspn(what, "(");
            while (wl > 0 && what[wl - 1] == ' ') wl--;
            ev_error(in, at, "'%.*s' is %.*s; pick another name", len, s, wl,
                     what);
        }
    ev_error(in, at, "'%.*s' is a builtin; pick another name", len, s);
}

static value *env_get(env *e, const char *s, int len)
{
    for (; e; e = e->up) {
        int i = env_find_here(e, s, len);
        if (i >= 0) return &e->vals[i];
    }
    return NULL;
}

static void env_put(interp *in, env *e, const node *at, const char *s, int len,
                    value v)
{
    /* builtin names (the global frame's entries without a place) are
     * reserved in every scope, not just at top level */
    if (at && e != in->global) {
        int g = env_find_here(in->global, s, len);
        if (g >= 0 && !in->global->where[g]) reserved(in, at, s, len);
    }
    int i = env_find_here(e, s, len);
    if (i >= 0 && in->repl && e == in->global && e->where[i] && at) {
        /* the REPL: the later definition wins, and says so */
        const node *w = e->where[i];
        char line[200];
        snprintf(line, sizeof line, "'%.*s' redefined (was %s:%d)", len, s,
                 w->f->name, w->line);
        e->vals[i] = v;
        e->where[i] = at;
        out(in, line);
        return;
    }
    if (i >= 0) {
        const node *w = e->where[i];
        if (w)
            ev_error(in, at, "'%.*s' is already defined at %s:%d:%d", len, s,
                     w->f->name, w->line, w->col);
        reserved(in, at, s, len);
    }
    if (e->n == e->cap) {
        int cap = e->cap ? 2 * e->cap : 16;
        const char **nn = ealloc(in, at, (size_t)cap * sizeof *nn);
        int *nl = ealloc(in, at, (size_t)cap * sizeof *nl);
        value *nv = ealloc(in, at, (size_t)cap * sizeof *nv);
        const node **nw = ealloc(in, at, (size_t)cap * sizeof *nw);
        if (e->n) {
            memcpy(nn, e->names, (size_t)e->n * sizeof *nn);
            memcpy(nl, e->lens, (size_t)e->n * sizeof *nl);
            memcpy(nv, e->vals, (size_t)e->n * sizeof *nv);
            memcpy(nw, e->where, (size_t)e->n * sizeof *nw);
        }
        e->names = nn;
        e->lens = nl;
        e->vals = nv;
        e->where = nw;
        e->cap = cap;
        if (e->slot) env_index(in, e, at);
    }
    e->names[e->n] = s;
    e->lens[e->n] = len;
    e->vals[e->n] = v;
    e->where[e->n] = at;
    e->n++;
    if (e->slot) env_slot_add(e, e->n - 1);
    else if (e->n > ENV_SMALL) env_index(in, e, at);
}

const char *ev_nearest(const char *s, int len, const char *const *cands,
                       int n)
{
    return sx_nearest(s, len, cands, n);
}

const char *drl_lang_nearest(const char *word, const char *const *cands, int n)
{
    return sx_nearest(word, (int)strlen(word), cands, n);
}

const char *ev_suggest(char *buf, size_t n, const char *s, int len,
                       const char *const *cands, int nc)
{
    const char *near = ev_nearest(s, len, cands, nc);
    if (near) snprintf(buf, n, "; did you mean '%s'?", near);
    else if (n) buf[0] = 0;
    return buf;
}

const char *ev_suggest_signal(char *buf, size_t n, const char *s, int len)
{
    return ev_suggest(buf, n, s, len, drl_col_names, DRL_NCOLS);
}

static void unknown_name(interp *in, env *e, const node *at, const char *s,
                         int len)
{
    const char *best = NULL;
    int bl = 0, k = len > 4 ? 2 : 1, bd = k + 1;
    /* the builtins and the latest SUGGEST_LAST names of each scope: the
     * work per unknown name stays bounded, or a REPL session of 10 000
     * names and as many mistyped lines would be quadratic */
    enum { SUGGEST_LAST = 1000 };
    for (env *x = e; x; x = x->up) {
        int fixed = x == in->global ? in->nfixed : 0;
        int from = x->n - SUGGEST_LAST > fixed ? x->n - SUGGEST_LAST : fixed;
        for (int i = 0; i < x->n; i++) {
            if (i == fixed && i < from) i = from;
            int d = sx_edit_distance(s, len, x->names[i], x->lens[i], k);
            if (d < bd && d < len) { bd = d; best = x->names[i]; bl = x->lens[i]; }
        }
    }
    if (best)
        ev_error(in, at, "unknown name '%.*s'; did you mean '%.*s'?", len, s,
                 bl, best);
    ev_error(in, at, "unknown name '%.*s'", len, s);
}

/* ------------------------------------------------------------ exprs */

static value eval(interp *in, env *e, const node *n);

static __attribute__((noinline)) value eval_call(interp *in, env *e,
                                                const node *n)
{
    const node *fnn = n->u.list.fn;
    value f = eval(in, e, fnn);
    int argc = n->u.list.n;
    value *argv = ealloc(in, n, (size_t)(argc ? argc : 1) * sizeof *argv);
    const char **names = ealloc(in, n, (size_t)(argc ? argc : 1) * sizeof *names);
    int *nlens = ealloc(in, n, (size_t)(argc ? argc : 1) * sizeof *nlens);
    for (int i = 0; i < argc; i++) {
        const item *it = &n->u.list.it[i];
        argv[i] = eval(in, e, it->v);
        argv[i].at = it->v;
        names[i] = it->name;
        nlens[i] = it->nlen;
    }
    if (f.k == V_BUILTIN) {
        /* f { a: 1, b: 2 } is f(a = 1, b = 2) */
        if (argc == 1 && !names[0] && argv[0].k == V_REC &&
            argv[0].tkeys == NULL) {
            value r = argv[0];
            argc = r.n;
            argv = r.items;
            names = r.keys;
            nlens = r.klens;
        }
        if (argc > 32)
            ev_error(in, n, "too many arguments (a builtin takes at most 32)");
        value r = f.bi->fn(in, n, argc, argv, names, nlens);
        r.at = n;
        return r;
    }
    if (f.k != V_FN) {
        char b[64];
        ev_error(in, fnn, "'%.*s' is %s, not a function", fnn->srclen,
                 fnn->src, ev_kindname(&f, b, sizeof b));
    }
    const node *def = f.fn;
    for (int i = 0; i < in->ncall; i++)
        if (in->callstack[i] == def) {
            char chain[200] = "";
            size_t k = 0;
            for (int j = i; j < in->ncall && k < sizeof chain - 40; j++)
                k += (size_t)snprintf(chain + k, sizeof chain - k, "%.*s -> ",
                                      in->callstack[j]->u.st.nlen,
                                      in->callstack[j]->u.st.name);
            ev_error(in, n, "fn %.*s calls itself (%s%.*s): recursion is not "
                     "supported, nothing could end it", def->u.st.nlen,
                     def->u.st.name, chain, def->u.st.nlen, def->u.st.name);
        }
    if (in->ncall >= EV_MAXCALL)
        ev_error(in, n, "calls nested deeper than %d", EV_MAXCALL);
    int np = def->u.st.nparam;
    if (argc != np)
        ev_error(in, n, "fn %.*s takes %d argument%s, got %d", def->u.st.nlen,
                 def->u.st.name, np, np == 1 ? "" : "s", argc);
    /* one scope per call depth, reused (recursion is refused above, so
     * the call at this depth is the only one using it) */
    env *fe = in->callenv[in->ncall];
    if (!fe) fe = in->callenv[in->ncall] = env_new(in, in->global, n);
    env_reset(fe);
    for (int i = 0; i < np; i++) {
        int k = arg_n(argc, names, nlens, def->u.st.param[i],
                      def->u.st.plen[i], i);
        if (k < 0)
            ev_error(in, n, "fn %.*s: missing argument '%.*s'", def->u.st.nlen,
                     def->u.st.name, def->u.st.plen[i], def->u.st.param[i]);
        env_put(in, fe, def, def->u.st.param[i], def->u.st.plen[i], argv[k]);
    }
    in->callstack[in->ncall++] = def;
    value r = eval(in, fe, def->u.st.v);
    in->ncall--;
    return r;
}

static __attribute__((noinline)) value arith(interp *in, const node *n,
                                            toktype op, value a, value b)
{
    char b1[96], b2[96];
    if (a.k != V_NUM || b.k != V_NUM)
        ev_error(in, n, "%s needs numbers, found %s and %s", tok_name(op),
                 ev_kindname(&a, b1, sizeof b1), ev_kindname(&b, b2, sizeof b2));
    switch (op) {
    case T_PLUS:
    case T_MINUS:
        if (!dim_eq(a.d, b.d))
            ev_error(in, n, "unit mismatch: cannot %s %s and %s",
                     op == T_PLUS ? "add" : "subtract",
                     un_dimname(a.d, b1, sizeof b1), un_dimname(b.d, b2, sizeof b2));
        return ev_num(op == T_PLUS ? a.x + b.x : a.x - b.x, a.d);
    case T_STAR: return ev_num(a.x * b.x, dim_mul(a.d, b.d));
    case T_SLASH:
        if (b.x == 0 && !isnan(b.x)) ev_error(in, n, "division by zero");
        return ev_num(a.x / b.x, dim_div(a.d, b.d));
    case T_CARET: {
        if (!dim_none(b.d)) ev_error(in, n, "an exponent must be a plain number");
        if (!dim_none(a.d)) {
            if (b.x != floor(b.x) || fabs(b.x) > 8)
                ev_error(in, n, "a quantity with a unit takes only a whole "
                         "power from -8 to 8");
            return ev_num(pow(a.x, b.x), dim_pow(a.d, (int)b.x));
        }
        return ev_num(pow(a.x, b.x), DIM_NONE);
    }
    default: break;
    }
    ev_error(in, n, "internal: operator %s", tok_name(op));
}

static __attribute__((noinline)) value eval_bin(interp *in, env *e,
                                               const node *n)
{
    toktype op = n->u.op.op;
    char b1[96], b2[96];
    if (op == T_AND || op == T_OR) {
        value a = eval(in, e, n->u.op.a);
        if (a.k != V_BOOL)
            ev_error(in, n->u.op.a, "%s needs true/false, found %s",
                     tok_name(op), ev_kindname(&a, b1, sizeof b1));
        if (!in->dry && (op == T_AND ? !a.b : a.b)) return a;
        value b = eval(in, e, n->u.op.b);
        if (b.k != V_BOOL)
            ev_error(in, n->u.op.b, "%s needs true/false, found %s",
                     tok_name(op), ev_kindname(&b, b1, sizeof b1));
        if (in->dry) a.b = 1;
        else a.b = b.b;
        return a;
    }
    value a = eval(in, e, n->u.op.a), b = eval(in, e, n->u.op.b);
    if (op == T_DOTDOT) { /* lo .. hi: bounds of a tuned parameter */
        if (a.k != V_NUM || b.k != V_NUM)
            ev_error(in, n, "'..' needs two numbers, found %s and %s",
                     ev_kindname(&a, b1, sizeof b1),
                     ev_kindname(&b, b2, sizeof b2));
        if (!dim_eq(a.d, b.d))
            ev_error(in, n, "unit mismatch: a range from %s to %s",
                     un_dimname(a.d, b1, sizeof b1),
                     un_dimname(b.d, b2, sizeof b2));
        value r = ev_nil();
        r.k = V_RANGE;
        r.x = a.x;
        r.hi = b.x;
        r.d = a.d;
        r.at = n;
        return r;
    }
    if (op >= T_LT && op <= T_NE) {
        value r = ev_nil();
        r.k = V_BOOL;
        if (a.k == V_NUM && b.k == V_NUM) {
            if (!dim_eq(a.d, b.d))
                ev_error(in, n, "unit mismatch: cannot compare %s with %s",
                         un_dimname(a.d, b1, sizeof b1),
                         un_dimname(b.d, b2, sizeof b2));
            double x = a.x, y = b.x;
            switch (op) {
            case T_LT: r.b = x < y; break;
            case T_LE: r.b = x <= y; break;
            case T_GT: r.b = x > y; break;
            case T_GE: r.b = x >= y; break;
            case T_EQEQ: r.b = x == y; break;
            default: r.b = x != y; break;
            }
            return r;
        }
        if ((op == T_EQEQ || op == T_NE) && a.k == V_BOOL && b.k == V_BOOL) {
            r.b = (a.b == b.b) == (op == T_EQEQ);
            return r;
        }
        int eq, cmp = op == T_EQEQ || op == T_NE ? equal(&a, &b, &eq, 0) : 0;
        if (cmp < 0)
            ev_error(in, n, "cannot compare lists nested deeper than %d levels",
                     EV_MAXDEPTH);
        if (cmp) {
            r.b = eq == (op == T_EQEQ);
            return r;
        }
        if (a.k == V_SIGNAL || b.k == V_SIGNAL)
            ev_error(in, n, "a signal is a whole trace: compare a query of it, "
                     "such as 'peak(%s) < ...'",
                     a.k == V_SIGNAL ? "run.rn" : "run.rn");
        ev_error(in, n, "cannot compare %s with %s",
                 ev_kindname(&a, b1, sizeof b1), ev_kindname(&b, b2, sizeof b2));
    }
    value r = arith(in, n, op, a, b);
    if (!isfinite(r.x) && !(in->dry && isnan(r.x)) && !isnan(a.x) && !isnan(b.x))
        ev_error(in, n, "the result is out of range (%s)", tok_name(op));
    return r;
}


/* the cases of eval, each in its own frame: eval recurses through them and
 * must keep a small stack frame (EV_MAXDEPTH levels deep) */
#define NOINLINE __attribute__((noinline))

static NOINLINE value eval_aggr(interp *in, env *e, const node *n)
{
    value v = ev_nil();
    v.at = n;

        int cnt = n->u.list.n;
        v.k = n->k == N_LIST ? V_LIST : V_REC;
        v.n = cnt;
        v.items = ealloc(in, n, (size_t)(cnt ? cnt : 1) * sizeof(value));
        if (n->k == N_REC) {
            v.keys = ealloc(in, n, (size_t)(cnt ? cnt : 1) * sizeof(char *));
            v.klens = ealloc(in, n, (size_t)(cnt ? cnt : 1) * sizeof(int));
        }
        for (int i = 0; i < cnt; i++) {
            const item *it = &n->u.list.it[i];
            v.items[i] = eval(in, e, it->v);
            v.items[i].at = it->v;
            if (n->k == N_REC) {
                if (it->key) {
                    if (!v.tkeys)
                        v.tkeys = ealloc(in, n, (size_t)cnt * sizeof(value));
                    v.tkeys[i] = eval(in, e, it->key);
                    v.tkeys[i].at = it->key;
                } else {
                    if (i + 1 == n->u.list.dup)
                        ev_error(in, it->v, "field '%.*s' is given twice",
                                 it->nlen, it->name);
                    v.keys[i] = it->name;
                    v.klens[i] = it->nlen;
                }
            }
        }
        if (n->k == N_REC && v.tkeys)
            for (int i = 0; i < cnt; i++)
                if (!n->u.list.it[i].key)
                    ev_error(in, n->u.list.it[i].v, "a table mixes 'key: value' "
                             "rows with named fields");
    return v;
}

static NOINLINE value eval_field(interp *in, env *e, const node *n)
{
        value a = eval(in, e, n->u.field.a);
        const char *s = n->u.field.name;
        int l = n->u.field.nlen;
        if (a.k == V_RUN) {
            char nm[32];
            snprintf(nm, sizeof nm, "%.*s", l, s);
            int col = drl_col_index(nm);
            char sg[48];
            if (col < 0)
                ev_error(in, n, "a run has no signal '%.*s'%s (it has t, depth, "
                         "feed_cmd, feed, rpm_cmd, rpm, rop, prot, rn, mode, "
                         "mse)", l, s, ev_suggest_signal(sg, sizeof sg, s, l));
            value v = ev_nil();
            v.k = V_SIGNAL;
            v.run = a.run;
            v.col = col;
            return v;
        }
        if (a.k == V_REC && !a.tkeys) {
            for (int i = 0; i < a.n; i++)
                if (a.klens[i] == l && !memcmp(a.keys[i], s, (size_t)l)) {
                    /* a placeholder read from a record (margins() of a
                     * run left unsimulated), as from a name */
                    const value *f = &a.items[i];
                    if (f->k == V_NUM && isnan(f->x) && !in->dry)
                        in->touched_unsim = 1;
                    return *f;
                }
            const char *keys[64];
            int nk = 0;
            for (int i = 0; i < a.n && nk < 64; i++)
                if (a.keys[i] && a.klens[i] < 40) {
                    char *k = ealloc(in, n, (size_t)a.klens[i] + 1);
                    memcpy(k, a.keys[i], (size_t)a.klens[i]);
                    keys[nk++] = k;
                }
            char sg[64];
            ev_error(in, n, "the record has no field '%.*s'%s", l, s,
                     ev_suggest(sg, sizeof sg, s, l, keys, nk));
        }
        char b[64];
        ev_error(in, n, "'.%.*s': %s has no fields", l, s,
                 ev_kindname(&a, b, sizeof b));
}

static NOINLINE value eval_index(interp *in, env *e, const node *n)
{
        value a = eval(in, e, n->u.index.a), i = eval(in, e, n->u.index.b);
        if (a.k != V_LIST) ev_error(in, n, "only a list can be indexed");
        if (i.k == V_NUM && isnan(i.x) && a.n > 0) /* a placeholder */
            return a.items[0];
        if (i.k != V_NUM || !dim_none(i.d) || i.x != floor(i.x))
            ev_error(in, n->u.index.b, "an index is a whole plain number");
        if (i.x < 0 || i.x >= a.n)
            ev_error(in, n->u.index.b, "index %g is outside the list (0 to %d)",
                     i.x, a.n - 1);
        return a.items[(int)i.x];
}

static NOINLINE value eval_unary(interp *in, env *e, const node *n)
{
    value v;
        value a = eval(in, e, n->u.op.a);
        char b[64];
        if (n->u.op.op == T_MINUS) {
            if (a.k != V_NUM)
                ev_error(in, n, "'-' needs a number, found %s",
                         ev_kindname(&a, b, sizeof b));
            v = ev_num(-a.x, a.d);
        } else {
            if (a.k != V_BOOL)
                ev_error(in, n, "'not' needs true/false, found %s",
                         ev_kindname(&a, b, sizeof b));
            v = a;
            v.b = !a.b;
        }
    return v;
}

static NOINLINE value eval_window(interp *in, env *e, const node *n)
{
    value v = ev_nil();
        value lo = eval(in, e, n->u.win.lo), hi = eval(in, e, n->u.win.hi);
        dim d = n->u.win.by_depth ? DIM_FT : DIM_S;
        const char *w = n->u.win.by_depth ? "depth window" : "time window";
        v.k = V_WINDOW;
        v.b = n->u.win.by_depth;
        v.d = d;
        v.x = ev_want_num(in, n->u.win.lo, &lo, d, w);
        v.hi = ev_want_num(in, n->u.win.hi, &hi, d, w);
        if (!isnan(v.x) && !isnan(v.hi) && !(v.hi >= v.x))
            ev_error(in, n, "%s: the end is before the start", w);
    return v;
}

static value eval(interp *in, env *e, const node *n)
{
    /* every construct nests eval: bound the C stack it can take */
    if (++in->edepth > EV_MAXDEPTH)
        ev_error(in, n, "expression nested too deeply (more than %d levels, "
                 "counting calls)", EV_MAXDEPTH);
    value v;
    switch (n->k) {
    case N_NUM:
        v = ev_num(n->u.num.x, n->u.num.d);
        break;
    case N_STR:
        v = ev_nil();
        v.k = V_STR;
        v.s = n->u.str.s;
        v.slen = n->u.str.len;
        break;
    case N_BOOL:
        v = ev_nil();
        v.k = V_BOOL;
        v.b = n->u.b;
        break;
    case N_NAME: {
        value *p = env_get(e, n->u.str.s, n->u.str.len);
        if (!p) unknown_name(in, e, n, n->u.str.s, n->u.str.len);
        v = *p;
        /* NaN only comes from a query of a run left unsimulated */
        if (v.k == V_NUM && isnan(v.x) && !in->dry) in->touched_unsim = 1;
        break;
    }
    case N_LIST:
    case N_REC: v = eval_aggr(in, e, n); break;
    case N_CALL: v = eval_call(in, e, n); break;
    case N_FIELD: v = eval_field(in, e, n); break;
    case N_INDEX: v = eval_index(in, e, n); break;
    case N_UNARY: v = eval_unary(in, e, n); break;
    case N_BIN: v = eval_bin(in, e, n); break;
    case N_WINDOW: v = eval_window(in, e, n); break;
    default:
        ev_error(in, n, "internal: statement used as a value");
    }
    v.at = n;
    in->edepth--;
    return v;
}

value ev_eval_global(interp *in, const node *n) { return eval(in, in->global, n); }

/* ------------------------------------------------------------ files */

const srcfile *ev_text_source(interp *in, const char *name, const char *text,
                              int line0)
{
    srcfile *f = ar_alloc(&in->a, sizeof *f);
    char *t = f ? ar_strndup(&in->a, text, strlen(text)) : NULL;
    if (!t) return NULL;
    f->name = name;
    f->text = t;
    f->len = strlen(t);
    f->line0 = line0;
    return f;
}

int ev_load_file(interp *in, const node *at, const char *path,
                 const srcfile **out)
{
    size_t n = 0;
    drl_err e;
    char *buf = drl_read_text(path, 64u << 20, &n, &e);
    if (!buf) {
        in->status = e.code == DRL_EPARSE ? DRL_SCRIPT_ERROR
                     : e.code == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL
                                            : DRL_SCRIPT_NOINPUT;
        if (at) ev_error(in, at, "%s", e.msg);
        ev_diag(in, NULL, 0, 0, e.msg);
        return -1;
    }
    srcfile *sf = ar_alloc(&in->a, sizeof *sf);
    char *text = sf ? ar_strndup(&in->a, buf, n) : NULL;
    char *name = text ? ar_strndup(&in->a, path, strlen(path)) : NULL;
    free(buf);
    if (!name) ev_oom(in, at);
    sf->name = name;
    sf->text = text;
    sf->len = n;
    *out = sf;
    return 0;
}

static void perr_cb(void *ctx, const srcfile *f, int line, int col,
                    const char *msg)
{
    ev_diag((interp *)ctx, f, line, col, msg);
}

static void exec_block(interp *in, env *e, const node *b);

/* parse and run one file into the global environment */
int ev_run_source(interp *in, const srcfile *f)
{
    int nerr = 0;
    node *b = ps_parse(&in->a, f, perr_cb, in, &nerr);
    if (nerr || !b) {
        if (in->status == DRL_SCRIPT_OK) in->status = DRL_SCRIPT_ERROR;
        return -1;
    }
    exec_block(in, in->global, b);
    return 0;
}

static void dir_of(const char *path, char *buf, size_t n)
{
    const char *s = strrchr(path, '/');
    if (!s) snprintf(buf, n, ".");
    else snprintf(buf, n, "%.*s", (int)(s - path), path);
}

/* "; did you mean 'thesis'?" among the stdlib's files, for a bare name */
static void stdlib_suggest(interp *in, const char *name, char *buf, size_t n)
{
    buf[0] = 0;
    DIR *d = in->o->stdlib_dir ? opendir(in->o->stdlib_dir) : NULL;
    if (!d) return;
    char names[64][64];
    const char *cands[64];
    int k = 0;
    for (struct dirent *de; k < 64 && (de = readdir(d));) {
        size_t l = strlen(de->d_name);
        if (l > 4 && l < 64 && !strcmp(de->d_name + l - 4, ".drl")) {
            snprintf(names[k], sizeof names[k], "%.*s", (int)(l - 4), de->d_name);
            cands[k] = names[k];
            k++;
        }
    }
    closedir(d);
    ev_suggest(buf, n, name, (int)strlen(name), cands, k);
}

static void exec_use(interp *in, const node *st)
{
    char name[256], path[PATH_MAX + 64];
    snprintf(name, sizeof name, "%.*s", st->u.st.nlen, st->u.st.name);
    int bare = !strchr(name, '/') && !strstr(name, ".drl");
    size_t nl = strlen(name);
    /* only scripts: a parse error quotes its line, and another file's
     * first line is not the script's to show */
    if (!bare && (nl < 4 || strcmp(name + nl - 4, ".drl")))
        ev_error(in, st, "use: '%s' is not a .drl file: 'use' loads scripts "
                 "only, as in 'use \"thesis\"' or 'use \"lib/rocks.drl\"'", name);
    char dir[400];
    dir_of(st->f->name, dir, sizeof dir);
    path[0] = 0;
    if (bare) {
        /* the script's own folder first, then the stdlib */
        snprintf(path, sizeof path, "%s/%s.drl", dir, name);
        FILE *t = fopen(path, "rb");
        if (t) fclose(t);
        else if (in->o->stdlib_dir)
            snprintf(path, sizeof path, "%s/%s.drl", in->o->stdlib_dir, name);
    } else if (name[0] == '/') {
        snprintf(path, sizeof path, "%s", name);
    } else {
        snprintf(path, sizeof path, "%s/%s", dir, name);
    }
    /* compare canonical names, so "a/../b.drl" is "b.drl"; show the
     * path as written */
    char canon[PATH_MAX + 64];
    if (!realpath(path, canon)) {
        snprintf(canon, sizeof canon, "%s", path);
        if (!bare) goto compare;
        in->status = DRL_SCRIPT_NOINPUT;
        char sg[300];
        stdlib_suggest(in, name, sg, sizeof sg);
        if (sg[0])
            ev_error(in, st, "cannot find '%s'%s (a file of the stdlib)", name,
                     sg);
        ev_error(in, st, "cannot find '%s': looked for %s/%s.drl and %s/%s.drl",
                 name, dir, name, in->o->stdlib_dir ? in->o->stdlib_dir : ".",
                 name);
    }
compare:
    for (int i = 0; i < in->nloading; i++)
        if (!strcmp(in->loading[i], canon))
            ev_error(in, st, "use cycle: '%s' is already being loaded (it uses "
                     "itself through this file)", name);
    for (int i = 0; i < in->nfiles; i++)
        if (!strcmp(in->fcanon[i], canon)) return; /* once per file */
    if (in->nfiles >= EV_MAXFILES || in->nloading >= EV_MAXFILES)
        ev_error(in, st, "more than %d files in use", EV_MAXFILES);
    const srcfile *f;
    ev_load_file(in, st, path, &f);
    const char *cn = ar_strndup(&in->a, canon, strlen(canon));
    if (!cn) ev_oom(in, st);
    int nfiles = in->nfiles;
    in->fcanon[in->nfiles] = cn;
    in->files[in->nfiles++] = f;
    in->loading[in->nloading++] = cn;
    jmp_buf *saved = in->jb, mine;
    volatile int rc = -1;
    in->jb = &mine;
    if (setjmp(mine) == 0) rc = ev_run_source(in, f);
    in->jb = saved;
    in->nloading--;
    if (rc || in->status != DRL_SCRIPT_OK) {
        /* forget the failed file, so a REPL can 'use' it again once fixed */
        in->nfiles = nfiles;
        longjmp(*in->jb, 1);
    }
}

/* ------------------------------------------------------------ statements */

/* by okind: the definition kinds ("" for kinds no definition names) */
static const char *const kind_names[] = {"rock", "strata", "tf", "actuator",
                                         "drill", "piv", "presets",
                                         "controller", "schedule", "",
                                         "model", "", "driver", "guard", ""};

static void check_kind(interp *in, const node *st, const value *v)
{
    for (int k = 0; k < EV_COUNT(kind_names); k++)
        if ((int)strlen(kind_names[k]) == st->u.st.klen &&
            !memcmp(kind_names[k], st->u.st.kind, (size_t)st->u.st.klen)) {
            if (v->k != V_OBJ || v->ok != (okind)k) {
                char b[96];
                ev_error(in, st->u.st.v, "'%.*s %.*s' must be a %s, but the "
                         "value is %s", st->u.st.klen, st->u.st.kind,
                         st->u.st.nlen, st->u.st.name, okind_name[k],
                         ev_kindname(v, b, sizeof b));
            }
            return;
        }
}


static void out(interp *in, const char *line)
{
    if (!in->dry && in->o->out) in->o->out(in->o->out_ctx, line);
}

/* A list of records of one shape (margins(run), a table of results)
 * prints as a table: a line of field names, then a line a record, in
 * columns; a column of numbers of one unit carries the unit in its
 * heading, and "-" stands for nothing.  0 when v is not such a list. */
#define TABLE_COLS 32
#define TABLE_CELL 48
static int show_table(interp *in, const value *v)
{
    if (v->k != V_LIST || v->n < 1) return 0;
    const value *r0 = &v->items[0];
    if (r0->k != V_REC || r0->tkeys || r0->n < 1 || r0->n > TABLE_COLS) return 0;
    int nc = r0->n, nr = v->n;
    for (int i = 1; i < nr; i++) {
        const value *r = &v->items[i];
        if (r->k != V_REC || r->tkeys || r->n != nc) return 0;
        for (int c = 0; c < nc; c++)
            if (r->klens[c] != r0->klens[c] ||
                memcmp(r->keys[c], r0->keys[c], (size_t)r0->klens[c]))
                return 0;
    }
    if (in->dry || !in->o->out) return 1;
    char *cells = malloc((size_t)(nr + 1) * (size_t)nc * TABLE_CELL);
    if (!cells) return 0;
    int w[TABLE_COLS], right[TABLE_COLS];
    for (int c = 0; c < nc; c++) {
        /* one unit for the column, or each cell says its own */
        int nums = 0, same = 1;
        dim d = DIM_NONE;
        for (int i = 0; i < nr; i++) {
            const value *x = &v->items[i].items[c];
            if (x->k != V_NUM) continue;
            if (nums++ && !dim_eq(x->d, d)) same = 0;
            d = x->d;
        }
        double f = 1;
        char ub[64];
        const char *u = same && nums ? un_show(d, &f, ub, sizeof ub) : "";
        right[c] = nums > 0;
        char *h = cells + (size_t)c * TABLE_CELL;
        snprintf(h, TABLE_CELL, "%.*s%s%s%s", r0->klens[c], r0->keys[c],
                 *u ? " (" : "", u, *u ? ")" : "");
        w[c] = (int)strlen(h);
        for (int i = 0; i < nr; i++) {
            const value *x = &v->items[i].items[c];
            char *t = cells + ((size_t)(i + 1) * (size_t)nc + (size_t)c) * TABLE_CELL;
            if (x->k == V_NUM && same && !isnan(x->x))
                snprintf(t, TABLE_CELL, "%.4g", x->x * f);
            else if (x->k == V_NUM && same)
                snprintf(t, TABLE_CELL, "(not simulated)");
            else if (x->k == V_NIL)
                snprintf(t, TABLE_CELL, "-");
            else if (x->k == V_RUN)
                snprintf(t, TABLE_CELL, "%.*s", x->run->nlen, x->run->name);
            else if (x->k == V_LIST || x->k == V_REC)
                snprintf(t, TABLE_CELL, "%s", x->k == V_LIST ? "[...]" : "{...}");
            else
                show(x, t, TABLE_CELL, SHOW_DEPTH);
            if ((int)strlen(t) > w[c]) w[c] = (int)strlen(t);
        }
    }
    for (int i = 0; i <= nr; i++) {
        char line[TABLE_COLS * (TABLE_CELL + 2) + 1];
        size_t k = 0;
        for (int c = 0; c < nc; c++) {
            const char *t = cells + ((size_t)i * (size_t)nc + (size_t)c) * TABLE_CELL;
            int pad = c + 1 < nc || right[c] ? w[c] : 0;
            k += (size_t)snprintf(line + k, sizeof line - k, "%s%*s", c ? "  " : "",
                                  right[c] ? pad : -pad, t);
        }
        while (k && line[k - 1] == ' ') line[--k] = 0;
        out(in, line);
    }
    free(cells);
    return 1;
}

/* The one rule for every file a script writes: a relative name without
 * '..', inside --out DIR, or the script's folder without one.  A script
 * from elsewhere cannot write where it likes. */
const char *ev_out_path(interp *in, const node *at, const char *p,
                        const char *what)
{
    int up = 0;
    for (const char *s = p;; s++) {
        size_t n = strcspn(s, "/");
        if (n == 2 && s[0] == '.' && s[1] == '.') up = 1;
        s += n;
        if (!*s) break;
    }
    if (!*p || p[0] == '/' || up || p[strlen(p) - 1] == '/')
        ev_error(in, at, "%s: '%s' is not a file inside the output folder: a "
                 "script writes only inside --out DIR (or its own folder "
                 "without one), by a relative name without '..', such as "
                 "'log.csv' or 'logs/log.csv'", what, p);
    if (!in->o->out_dir) return ev_script_path(in, at, p);
    size_t n = strlen(in->o->out_dir) + strlen(p) + 2;
    char *out = ar_alloc(&in->a, n);
    if (!out) ev_oom(in, at);
    snprintf(out, n, "%s/%s", in->o->out_dir, p);
    return out;
}

const char *ev_script_path(interp *in, const node *st, const char *p)
{
    if (p[0] == '/') return p;
    const char *f = st->f->name, *sl = strrchr(f, '/');
    if (!sl) return p;
    size_t dl = (size_t)(sl - f) + 1, n = dl + strlen(p) + 1;
    char *out = ar_alloc(&in->a, n);
    if (!out) ev_oom(in, st);
    memcpy(out, f, dl);
    memcpy(out + dl, p, strlen(p) + 1);
    return out;
}

void ev_say(interp *in, const char *fmt, ...)
{
    if (in->dry || !in->o->out) return;
    char line[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    out(in, line);
}

void ev_say_lines(interp *in, const char *text)
{
    while (text && *text) {
        const char *nl = strchr(text, '\n');
        int n = nl ? (int)(nl - text) : (int)strlen(text);
        ev_say(in, "%.*s", n, text);
        if (!nl) break;
        text = nl + 1;
    }
}

const value *ev_field(const value *r, const char *name)
{
    int l = (int)strlen(name);
    for (int i = 0; i < r->n; i++)
        if (r->keys[i] && r->klens[i] == l && !memcmp(r->keys[i], name, (size_t)l))
            return &r->items[i];
    return NULL;
}

/* where a record's field is named: the caret under the name, when the
 * value follows on its line */
static node field_at(const item *it)
{
    node at = *it->v;
    if (at.src > it->name && at.col > at.src - it->name &&
        !memchr(it->name, '\n', (size_t)(at.src - it->name)))
        at.col -= (int)(at.src - it->name);
    return at;
}

void ev_check_fdocs(interp *in, const node *rn, const char *what,
                    const ev_fdoc *fields, int n)
{
    for (int i = 0; i < rn->u.list.n; i++) {
        const item *it = &rn->u.list.it[i];
        if (!it->name || it->v->k == N_WHEN) continue;
        int ok = 0;
        for (int k = 0; k < n && !ok; k++)
            ok = (int)strlen(fields[k].name) == it->nlen &&
                 !memcmp(fields[k].name, it->name, (size_t)it->nlen);
        if (ok) continue;
        const char *cands[64];
        char list[600];
        size_t used = 0;
        list[0] = 0;
        for (int k = 0; k < n; k++) {
            if (k < 64) cands[k] = fields[k].name;
            if (used + strlen(fields[k].name) + 8 < sizeof list)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                                         k ? ", " : "", fields[k].name);
        }
        const char *near = ev_nearest(it->name, it->nlen, cands, n < 64 ? n : 64);
        node at = field_at(it);
        if (near)
            ev_error(in, &at, "%s: unknown field '%.*s'; did you mean '%s'?",
                     what, it->nlen, it->name, near);
        ev_error(in, &at, "%s: unknown field '%.*s' (it takes %s)", what,
                 it->nlen, it->name, list);
    }
}

static void exec_stmt(interp *in, env *e, const node *st, const char *sfx);

typedef struct { interp *in; env *e; } evctx;
static value eval_cb(void *ctx, const node *n)
{
    evctx *c = ctx;
    return eval(c->in, c->e, n);
}

/* a run's or a tune's record: every field but 'until', which is a
 * condition on the run and is analysed, not evaluated */
/* --set STMT.FIELD=VALUE: the index of the override of field f (len fl)
 * of statement st, or -1; f NULL: the first such override not yet taken */
static int set_field(interp *in, const node *st, const char *f, int fl)
{
    if (!in->nfiles || st->f != in->files[0]) return -1;
    for (int i = 0; i < in->o->nset; i++) {
        const char *n = in->o->set_name[i], *dot = strchr(n, '.');
        if (!dot || (int)(dot - n) != st->u.st.nlen ||
            memcmp(n, st->u.st.name, (size_t)st->u.st.nlen))
            continue;
        if (f ? ((int)strlen(dot + 1) == fl && !memcmp(dot + 1, f, (size_t)fl))
              : !in->set_used[i])
            return i;
    }
    return -1;
}

static value run_fields(interp *in, env *e, const node *rn,
                        const node **until, const char *what, const node *st,
                        const stmt_def *d)
{
    /* the field analysed by the statement itself, not evaluated */
    const char *lazy = d && d->until == 2 ? "where" : "until";
    value rec = ev_nil();
    rec.k = V_REC;
    int cap = rn->u.list.n + in->o->nset + 1;
    rec.items = ealloc(in, rn, (size_t)cap * sizeof(value));
    rec.keys = ealloc(in, rn, (size_t)cap * sizeof(char *));
    rec.klens = ealloc(in, rn, (size_t)cap * sizeof(int));
    for (int i = 0; i < in->o->nset; i++) in->set_used[i] &= ~2;
    for (int i = 0; i < rn->u.list.n; i++) {
        const item *it = &rn->u.list.it[i];
        if (!it->name)
            ev_error(in, it->key ? it->key : it->v, "%s: fields are "
                     "'name: value'", what);
        if (i + 1 == rn->u.list.dup)
            ev_error(in, it->v, "field '%.*s' is given twice", it->nlen,
                     it->name);
        if (it->v->k == N_WHEN) {
            /* a field run's rule: compiled by the field run itself */
            if (strcmp(what, "run"))
                ev_error(in, it->v, "%s: 'when' rules belong to field runs "
                         "(a run with a 'driver')", what);
            continue;
        }
        /* --set STMT.FIELD: its value in the field's place */
        const node *vx = it->v;
        int si = it->name ? set_field(in, st, it->name, it->nlen) : -1;
        if (si >= 0) {
            vx = in->set_expr[si];
            in->set_used[si] = 1 | 2;
        }
        if ((int)strlen(lazy) == it->nlen && !memcmp(it->name, lazy, (size_t)it->nlen)) {
            if (*until) ev_error(in, it->v, "field '%s' is given twice", lazy);
            *until = vx;
            continue;
        }
        rec.items[rec.n] = eval(in, e, vx);
        rec.items[rec.n].at = vx;
        rec.keys[rec.n] = it->name;
        rec.klens[rec.n] = it->nlen;
        rec.n++;
    }
    /* --set STMT.FIELD of a field the statement does not write: added,
     * when the statement takes it */
    for (int i = 0; i < in->o->nset; i++) {
        const char *n = in->o->set_name[i], *dot = strchr(n, '.');
        if (in->set_used[i] & 2 || !dot || set_field(in, st, dot + 1,
                                                      (int)strlen(dot + 1)) != i)
            continue;
        const char *f = dot + 1;
        int fl = (int)strlen(f), ok = !d || !d->fields;
        for (int k = 0; d && k < d->nfields && !ok; k++)
            ok = !strcmp(d->fields[k].name, f);
        if (!ok) {
            const char *cands[64];
            int nc = 0;
            for (int k = 0; k < d->nfields && nc < 64; k++)
                cands[nc++] = d->fields[k].name;
            char sg[64], msg[256];
            snprintf(msg, sizeof msg, "--set %s: %s %.*s has no field '%s'%s",
                     n, what, st->u.st.nlen, st->u.st.name, f,
                     ev_suggest(sg, sizeof sg, f, fl, cands, nc));
            /* no place in the script: the name came from the command line */
            ev_diag(in, NULL, 0, 0, msg);
            in->status = DRL_SCRIPT_ERROR;
            longjmp(*in->jb, 1);
        }
        in->set_used[i] = 1;
        if (!strcmp(f, lazy)) {
            *until = in->set_expr[i];
            continue;
        }
        rec.items[rec.n] = eval(in, e, in->set_expr[i]);
        rec.items[rec.n].at = in->set_expr[i];
        rec.keys[rec.n] = f;
        rec.klens[rec.n] = fl;
        rec.n++;
    }
    return rec;
}

void ev_run_summary(interp *in, const runres *r)
{
    char line[320];
    drl_window all = {0, -INFINITY, INFINITY};
    snprintf(line, sizeof line,
             "run %.*s: %.3f ft at %.2f s, %d mode switch%s, peak feed %.0f "
             "psi, peak prot %.0f psi, peak rn %.3f in/rev",
             r->nlen, r->name, r->depth_end, r->t_end, r->switches,
             r->switches == 1 ? "" : "es",
             drl_q_max(&r->rec, 3, all), drl_q_max(&r->rec, 7, all),
             drl_q_max(&r->rec, 8, all));
    out(in, line);
}

/* a summary figure: four significant digits, whole above 10^4 (a long
 * run's seconds) */
static void fig(char *buf, size_t n, double x, const char *unit)
{
    snprintf(buf, n, fabs(x) >= 1e4 ? "%.0f%s%s" : "%.4g%s%s", x,
             *unit ? " " : "", unit);
}

/* The REPL's view of a signal: its rows, min, mean and max in the log's
 * unit, and where the max is.  The mean is of the logged rows; min and max
 * are the run's own, at the plant rate (as peak() and trough() give them),
 * and the max is placed at the logged row whose interval holds it. */
static void signal_summary(interp *in, const value *v)
{
    const runres *r = v->run;
    int col = v->col;
    const char *u = drl_col_units[col];
    char line[320];
    int k = snprintf(line, sizeof line, "%.*s.%s: ", r->nlen, r->name,
                     drl_col_names[col]);
    size_t rest = sizeof line - (size_t)k;
    size_t n = 0, imax = 0;
    double sum = 0, top_max = -INFINITY;
    for (size_t i = 0; r->simulated && i < r->rec.n; i++) {
        double x = drl_row_get(&r->rec.rows[i], col);
        if (isnan(x)) continue;
        n++;
        sum += x;
        double top = x;
        if (r->rec.env && col >= DRL_ENV_COL0)
            top = r->rec.env[i].hi[col - DRL_ENV_COL0];
        if (top > top_max) {
            top_max = top;
            imax = i;
        }
    }
    drl_window all = {0, -INFINITY, INFINITY};
    double lo = n ? drl_q_min(&r->rec, col, all) : NAN;
    double hi = n ? drl_q_max(&r->rec, col, all) : NAN;
    if (!r->simulated)
        snprintf(line + k, rest, "(not simulated)");
    else if (r->absent & (1u << col))
        snprintf(line + k, rest, "not in the log %s", r->file ? r->file : "");
    else if (n == 0)
        snprintf(line + k, rest, "%zu rows, no values", r->rec.n);
    else {
        char a[48], b[48], c[48], d[48], t[48];
        fig(a, sizeof a, lo, u);
        fig(b, sizeof b, sum / (double)n, u);
        fig(c, sizeof c, hi, u);
        fig(d, sizeof d, r->rec.rows[imax].depth, drl_col_units[1]);
        fig(t, sizeof t, r->rec.rows[imax].t, drl_col_units[0]);
        snprintf(line + k, rest, "%zu rows, min %s, mean %s, max %s (at %s, %s)",
                 n, a, b, c, d, t);
    }
    out(in, line);
}

/* an expression's source on one line, for messages: runs of white space
 * become one space, long text ends in "..." */
static void src_text(const node *x, char *buf, size_t n)
{
    size_t k = 0;
    int sp = 0;
    for (int i = 0; i < x->srclen && k + 4 < n; i++) {
        char c = x->src[i];
        if (c == '\n' || c == '\t' || c == '\r' || c == ' ') {
            sp = 1;
            continue;
        }
        if (sp && k) buf[k++] = ' ';
        sp = 0;
        buf[k++] = c;
    }
    if (k + 4 >= n) memcpy(buf + k, "...", 3), k += 3;
    buf[k] = 0;
}

static void exec_assert(interp *in, env *e, const node *st)
{
    const node *x = st->u.st.v;
    in->touched_unsim = 0;
    value v = eval(in, e, x);
    if (v.k != V_BOOL) {
        char b[64];
        ev_error(in, x, "assert needs a true/false condition, found %s",
                 ev_kindname(&v, b, sizeof b));
    }
    if (in->dry) return;
    if (in->touched_unsim) {
        char msg[200];
        snprintf(msg, sizeof msg, "assert skipped at %s:%d: it reads a run "
                 "that --only left out", x->f->name, x->line);
        out(in, msg);
        return;
    }
    in->asserts_run++;
    if (in->narec == in->caparec && in->narec < 100000) {
        int cap = in->caparec ? 2 * in->caparec : 16;
        struct ev_assert *r = ar_alloc(&in->a, (size_t)cap * sizeof *r);
        if (r) {
            if (in->narec) memcpy(r, in->arec, (size_t)in->narec * sizeof *r);
            in->arec = r;
            in->caparec = cap;
        }
    }
    if (in->narec < in->caparec)
        in->arec[in->narec++] = (struct ev_assert){x->f->name, x->line, v.b};
    if (st->u.st.kind) { /* a known failure: it must keep failing */
        char msg[400], src[120];
        src_text(x, src, sizeof src);
        if (v.b) {
            in->asserts_failed++;
            snprintf(msg, sizeof msg, "assert now holds: %s (remove its "
                     "'else known')", src);
            ev_diag(in, x->f, x->line, x->col, msg);
        } else {
            snprintf(msg, sizeof msg, "known failure at %s:%d: %.*s", x->f->name,
                     x->line, st->u.st.klen < 200 ? st->u.st.klen : 200,
                     st->u.st.kind);
            out(in, msg);
        }
        return;
    }
    if (v.b) return;
    in->asserts_failed++;
    char msg[448], detail[256] = "";
    /* in 'a and b and ...' name the part that failed */
    const node *y = x;
    while (y->k == N_BIN && y->u.op.op == T_AND) {
        value l = eval(in, e, y->u.op.a);
        y = (l.k == V_BOOL && !l.b) ? y->u.op.a : y->u.op.b;
    }
    if (y->k == N_BIN && y->u.op.op >= T_LT && y->u.op.op <= T_NE) {
        value a = eval(in, e, y->u.op.a), b = eval(in, e, y->u.op.b);
        char sa[64], sb[64];
        ev_show(&a, sa, sizeof sa);
        ev_show(&b, sb, sizeof sb);
        if (y == x) {
            snprintf(detail, sizeof detail, ": measured %s, bound %s", sa, sb);
        } else {
            char part[64];
            src_text(y, part, sizeof part);
            snprintf(detail, sizeof detail, ": %s fails, measured %s, bound %s",
                     part, sa, sb);
        }
    }
    char src[120];
    src_text(x, src, sizeof src);
    snprintf(msg, sizeof msg, "assert failed: %s%s", src, detail);
    ev_diag(in, x->f, y->line, y->col, msg); /* at the part that failed */
}

static int node_has_field(const node *rn, const char *name)
{
    int l = (int)strlen(name);
    for (int i = 0; i < rn->u.list.n; i++)
        if (rn->u.list.it[i].name && rn->u.list.it[i].nlen == l &&
            !memcmp(rn->u.list.it[i].name, name, (size_t)l))
            return 1;
    return 0;
}

/* the statement a library registered for keyword, given the fields
 * written in its record (rn) */
static const stmt_def *find_stmt(interp *in, const char *kw, const node *rn)
{
    for (int l = 0; in->libs[l]; l++)
        for (int i = 0; i < in->libs[l]->nstmts; i++) {
            const stmt_def *d = &in->libs[l]->stmts[i];
            if (!strcmp(d->keyword, kw) &&
                (!d->needs || node_has_field(rn, d->needs)))
                return d;
        }
    return NULL;
}

static int same_name(const runres *r, const char *s, int len)
{
    return r->nlen == len && (!len || !memcmp(r->name, s, (size_t)len));
}

/* the runs by name: a hash index over in->runs, brought up to date when
 * asked (the libraries prepend their runs to the list), so a loop of
 * 10 000 runs does not compare each name with every earlier one */
static void runs_index(interp *in, const node *at)
{
    int k = 0;
    for (runres *r = in->runs; r != in->runs_indexed; r = r->next) k++;
    if (!k) return;
    if (2u * (unsigned)(in->nruns_indexed + k) > in->nrunslot) {
        unsigned ns = in->nrunslot ? in->nrunslot : 64;
        while (ns < 2u * (unsigned)(in->nruns_indexed + k)) ns *= 2;
        in->runslot = ealloc(in, at, ns * sizeof *in->runslot);
        in->nrunslot = ns;
        in->runs_indexed = NULL; /* index them all again */
        in->nruns_indexed = 0;
        k = 0;
        for (runres *r = in->runs; r; r = r->next) k++;
    }
    unsigned m = in->nrunslot - 1;
    /* newest first: a name already there from this pass is newer */
    runres *stop = in->runs_indexed;
    int seq = in->nruns_indexed + k;
    for (runres *r = in->runs; r != stop; r = r->next, seq--) {
        unsigned h = env_hash(r->name, r->nlen) & m;
        for (; in->runslot[h].r; h = (h + 1) & m)
            if (same_name(in->runslot[h].r, r->name, r->nlen)) break;
        if (!in->runslot[h].r || in->runslot[h].seq < seq) {
            in->runslot[h].r = r;
            in->runslot[h].seq = seq;
        }
    }
    in->runs_indexed = in->runs;
    in->nruns_indexed += k;
}

static const runres *run_named(interp *in, const node *at, const char *s,
                               int len)
{
    runs_index(in, at);
    if (!in->nrunslot) return NULL;
    unsigned m = in->nrunslot - 1;
    for (unsigned h = env_hash(s, len) & m; in->runslot[h].r; h = (h + 1) & m)
        if (same_name(in->runslot[h].r, s, len)) return in->runslot[h].r;
    return NULL;
}

/* keyword name { fields }: run, tune, data, compare, ..., whichever
 * library registered it */
static void exec_named(interp *in, env *e, const node *st, const char *sfx)
{
    char kw[16];
    snprintf(kw, sizeof kw, "%.*s", st->u.st.klen, st->u.st.kind);
    const node *until = NULL;
    const stmt_def *d = find_stmt(in, kw, st->u.st.v);
    if (!d) ev_error(in, st, "internal: no library runs '%s'", kw);
    /* the names first: a misspelt field is named as such before its value
     * is evaluated ('untill: depth >= 2 ft' is not a comparison to fail) */
    if (d->fields) {
        /* a field the other form of the statement takes ('guard' in a run
         * without a 'driver'): say which form it belongs to */
        const node *rn = st->u.st.v;
        for (int i = 0; i < rn->u.list.n; i++) {
            const item *it = &rn->u.list.it[i];
            if (!it->name || it->v->k == N_WHEN) continue;
            int mine = 0;
            for (int k = 0; k < d->nfields && !mine; k++)
                mine = (int)strlen(d->fields[k].name) == it->nlen &&
                       !memcmp(d->fields[k].name, it->name, (size_t)it->nlen);
            for (int l = 0; !mine && in->libs[l]; l++)
                for (int j = 0; j < in->libs[l]->nstmts; j++) {
                    const stmt_def *o = &in->libs[l]->stmts[j];
                    if (o == d || strcmp(o->keyword, kw) || !o->needs) continue;
                    for (int k = 0; k < o->nfields; k++)
                        if ((int)strlen(o->fields[k].name) == it->nlen &&
                            !memcmp(o->fields[k].name, it->name, (size_t)it->nlen)) {
                            node at = field_at(it);
                            ev_error(in, &at, "%s: '%.*s' belongs to a %s "
                                     "with a '%s' (drl help field-run)", kw,
                                     it->nlen, it->name, kw, o->needs);
                        }
                }
        }
        ev_check_fdocs(in, rn, d->needs ? "field run" : kw, d->fields,
                       d->nfields);
    }
    if (in->o->nset && st->f == in->files[0] &&
        in->nset_seen < EV_COUNT(in->set_seen))
        in->set_seen[in->nset_seen++] = st;
    value rec = run_fields(in, e, st->u.st.v, &until, kw, st, d);
    if (until && !d->until) ev_error(in, until, "%s: no field 'until'", kw);
    /* the name at its full length: "name", or in loops "name_2_1" (the
     * index of each enclosing loop): reports, files and runs stay apart */
    size_t cap = (size_t)st->u.st.nlen + strlen(sfx) + 1;
    char *name = ar_alloc(&in->a, cap);
    if (!name) ev_oom(in, st);
    int nl = snprintf(name, cap, "%.*s%s", st->u.st.nlen, st->u.st.name, sfx);
    const runres *dup;
    if (st->k == N_RUN && !in->repl && (dup = run_named(in, st, name, nl)))
        ev_error(in, st, "run '%s' is already defined at %s:%d", name,
                 dup->at->f->name, dup->at->line);
    evctx c = {in, e};
    stmt_args sa = {st, name, nl, &rec, until, eval_cb, &c};
    value v = d->exec(in, &sa);
    /* the REPL replaces a run of the same name, but only once the new one
     * has succeeded: a failed attempt keeps the old results */
    if (st->k == N_RUN)
        for (runres *r = in->runs; r && in->repl; r = r->next)
            if (r != v.run && r->nlen == nl &&
                !memcmp(r->name, name, (size_t)nl))
                r->replaced = 1;
    env_put(in, e, st, st->u.st.name, st->u.st.nlen, v);
}

static void exec_stmt(interp *in, env *e, const node *st, const char *sfx)
{
    char buf[512];
    switch (st->k) {
    case N_USE:
        if (e != in->global)
            ev_error(in, st, "'use' belongs at the top of a file, not inside a "
                     "loop");
        exec_use(in, st);
        break;
    case N_LET: {
        const node *vx = st->u.st.v;
        if (e == in->global && in->nfiles > 0 && st->f == in->files[0] &&
            in->o->nset && in->nset_seen < EV_COUNT(in->set_seen))
            in->set_seen[in->nset_seen++] = st;
        if (e == in->global && in->nfiles > 0 && st->f == in->files[0])
            for (int i = 0; i < in->o->nset; i++)
                if ((int)strlen(in->o->set_name[i]) == st->u.st.nlen &&
                    !memcmp(in->o->set_name[i], st->u.st.name,
                            (size_t)st->u.st.nlen)) {
                    vx = in->set_expr[i];
                    in->set_used[i] = 1;
                }
        value v = eval(in, e, vx);
        if (st->u.st.kind) check_kind(in, st, &v);
        env_put(in, e, st, st->u.st.name, st->u.st.nlen, v);
        break;
    }
    case N_FNDEF: {
        value v = ev_nil();
        v.k = V_FN;
        v.fn = st;
        env_put(in, e, st, st->u.st.name, st->u.st.nlen, v);
        break;
    }
    case N_RUN:
    case N_STMT:
        exec_named(in, e, st, sfx);
        break;
    case N_FOR: {
        value l = eval(in, e, st->u.st.v);
        if (l.k != V_LIST) {
            char b[64];
            ev_error(in, st->u.st.v, "'for' needs a list, found %s",
                     ev_kindname(&l, b, sizeof b));
        }
        const node *body = st->u.st.body;
        /* a scope for each loop depth, emptied before each pass, and the
         * names' suffix written in place in in->sfx: a pass allocates
         * nothing of its own (10^5 passes of five nested loops) */
        int depth = in->nloop;
        size_t base = strlen(sfx);
        if (depth >= EV_MAXLOOP || base + 12 > sizeof in->sfx)
            ev_error(in, st, "loops nested deeper than %d", EV_MAXLOOP);
        env *le = in->loopenv[depth];
        if (!le) le = in->loopenv[depth] = env_new(in, e, st);
        le->up = e;
        if (sfx != in->sfx) memcpy(in->sfx, sfx, base + 1);
        in->nloop++;
        for (int i = 0; i < l.n; i++) {
            if (++in->passes > EV_MAXPASSES) {
                in->status = DRL_SCRIPT_ERROR;
                ev_error(in, st, "more than %d loop passes in all: the script "
                         "would run too long (the limit on loop passes)",
                         EV_MAXPASSES);
            }
            if (in->o->interrupt && *in->o->interrupt) {
                *in->o->interrupt = 0;
                in->status = DRL_SCRIPT_STOPPED;
                ev_error(in, st, "interrupted in pass %d of the loop", i + 1);
            }
            env_reset(le);
            env_put(in, le, st, st->u.st.name, st->u.st.nlen, l.items[i]);
            snprintf(in->sfx + base, sizeof in->sfx - base, "_%d", i + 1);
            for (int j = 0; j < body->u.block.n; j++)
                exec_stmt(in, le, body->u.block.s[j], in->sfx);
        }
        in->sfx[base] = 0;
        in->nloop = depth;
        break;
    }
    case N_PRINT: {
        size_t k = 0;
        buf[0] = 0;
        if (st->u.block.n == 1) {
            value v = eval(in, e, st->u.block.s[0]);
            if (show_table(in, &v)) break;
            ev_show(&v, buf, sizeof buf);
            out(in, buf);
            break;
        }
        for (int i = 0; i < st->u.block.n; i++) {
            value v = eval(in, e, st->u.block.s[i]);
            char one[256];
            ev_show(&v, one, sizeof one);
            k += (size_t)snprintf(buf + k, sizeof buf - k, "%s%s", i ? " " : "",
                                  one);
            if (k >= sizeof buf) k = sizeof buf - 1;
        }
        out(in, buf);
        break;
    }
    case N_ASSERT:
        exec_assert(in, e, st);
        break;
    case N_SHOW: { /* the REPL: a bare expression shows its value */
        value v = eval(in, e, st->u.st.v);
        if (v.k == V_RUN) {
            ev_run_summary(in, v.run);
        } else if (v.k == V_SIGNAL) {
            signal_summary(in, &v);
        } else if (!show_table(in, &v)) {
            char one[256];
            ev_show(&v, one, sizeof one);
            out(in, one);
        }
        break;
    }
    default:
        ev_error(in, st, "internal: not a statement");
    }
}

/* one statement under its own jump target; -1 when it failed */
static int exec_one(interp *in, env *e, const node *st)
{
    jmp_buf jb, *volatile saved = in->jb;
    volatile int depth = in->edepth, nloop = in->nloop;
    in->jb = &jb;
    if (setjmp(jb)) {
        in->jb = saved;
        in->edepth = depth; /* the unwound evals did not count down */
        in->nloop = nloop;  /* nor the loops */
        return -1;
    }
    exec_stmt(in, e, st, "");
    in->jb = saved;
    return 0;
}

static void exec_block(interp *in, env *e, const node *b)
{
    for (int i = 0; i < b->u.block.n; i++)
        if (exec_one(in, e, b->u.block.s[i])) {
            /* the first evaluation error ends the file: later statements
             * would only repeat it */
            if (in->jb) longjmp(*in->jb, 1);
            return;
        }
}

/* ------------------------------------------------------------ set-up */

interp *ev_new(const drl_script_opts *o, const ev_lib *const *libs)
{
    arena a = {NULL, 0, 256u << 20};
    interp *in = ar_alloc(&a, sizeof *in);
    if (!in) return NULL;
    in->a = a;
    in->o = o;
    jmp_buf jb;
    in->jb = &jb;
    if (setjmp(jb)) {
        arena dead = in->a; /* in lives in the arena it frees */
        ar_free(&dead);
        return NULL;
    }
    in->global = env_new(in, NULL, NULL);
    in->libs = libs;
    for (int l = 0; libs[l]; l++)
        for (int i = 0; i < libs[l]->nbuiltins; i++) {
            const builtin *b = &libs[l]->builtins[i];
            value v = ev_nil();
            v.k = V_BUILTIN;
            v.bi = b;
            env_put(in, in->global, NULL, b->name, (int)strlen(b->name), v);
        }
    /* the choices, as names */
    const char *w;
    for (int i = 0; (w = ev_choice(i, NULL)); i++) {
        value v = ev_nil();
        v.k = V_SYM;
        v.s = w;
        v.slen = (int)strlen(w);
        env_put(in, in->global, NULL, w, v.slen, v);
    }
    in->nfixed = in->global->n;
    in->jb = NULL;
    return in;
}

/* the end of a script or of one REPL input: whatever an error unwound,
 * nothing is under way any more */
static drl_script_status ev_finish(interp *in)
{
    in->jb = NULL;
    in->ncall = 0;
    in->edepth = 0;
    in->nloop = 0;
    in->nloading = 0;
    if (in->status == DRL_SCRIPT_OK && in->asserts_failed)
        return DRL_SCRIPT_ASSERT;
    return in->status;
}

/* the start of one REPL input: its own diagnostics and status */
static void ev_begin(interp *in)
{
    in->status = DRL_SCRIPT_OK;
    in->ndiag = 0;
    in->ndiag_seen = 0;
    in->passes = 0;
    in->asserts_failed = 0;
}

/* NAME or NAME.FIELD, each a name of the language */
static int set_name_ok(const char *s)
{
    int parts = 0;
    for (;;) {
        if (!(*s == '_' || (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z')))
            return 0;
        while (*s == '_' || (*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') ||
               (*s >= '0' && *s <= '9'))
            s++;
        parts++;
        if (!*s) return parts <= 2;
        if (*s++ != '.') return 0;
    }
}

/* an override nothing took: say what --set accepts in this script */
static void set_unused(interp *in, int i)
{
    const char *n = in->o->set_name[i], *dot = strchr(n, '.');
    const char *cands[64];
    int nc = 0;
    char list[160] = "", fields[200] = "";
    size_t ul = 0, uf = 0;
    for (int k = 0; k < in->nset_seen; k++) {
        const node *st = in->set_seen[k];
        int isl = st->k == N_LET;
        if (isl == !dot) {
            char *c = ar_strndup(&in->a, st->u.st.name, (size_t)st->u.st.nlen);
            if (c && nc < 64) cands[nc++] = c;
        }
        if (isl && ul + (size_t)st->u.st.nlen + 8 < sizeof list)
            ul += (size_t)snprintf(list + ul, sizeof list - ul, "%s%.*s",
                                   ul ? ", " : "", st->u.st.nlen, st->u.st.name);
        if (!isl && uf + (size_t)st->u.st.nlen + 16 < sizeof fields)
            uf += (size_t)snprintf(fields + uf, sizeof fields - uf, "%s%.*s",
                                   uf ? ", " : "", st->u.st.nlen, st->u.st.name);
    }
    char sg[120], msg[1024];
    int l = dot ? (int)(dot - n) : (int)strlen(n);
    ev_suggest(sg, sizeof sg, n, l, cands, nc);
    /* '--set evals=...' with no 'let evals' but a statement that takes
     * 'evals': that statement's field is what was meant */
    for (int k = 0; !dot && !sg[0] && k < in->nset_seen; k++) {
        const node *st = in->set_seen[k];
        if (st->k == N_LET) continue;
        char kw[16];
        snprintf(kw, sizeof kw, "%.*s", st->u.st.klen, st->u.st.kind);
        const stmt_def *d = find_stmt(in, kw, st->u.st.v);
        for (int f = 0; d && d->fields && f < d->nfields; f++)
            if (!strcmp(d->fields[f].name, n)) {
                snprintf(sg, sizeof sg, "; did you mean --set %.*s.%s?",
                         st->u.st.nlen, st->u.st.name, n);
                break;
            }
    }
    char lets[300], stmts[300];
    snprintf(lets, sizeof lets, ul ? "--set NAME takes a top-level let: %s"
             : "the script has no top-level let for --set NAME%s", ul ? list : "");
    snprintf(stmts, sizeof stmts, uf ? "--set STATEMENT.FIELD takes a field of: %s"
             : "no named statement for --set STATEMENT.FIELD%s", uf ? fields : "");
    if (dot)
        snprintf(msg, sizeof msg, "--set %s: the script has no statement "
                 "'%.*s'%s (%s; %s)", n, l, n, sg, stmts, lets);
    else
        snprintf(msg, sizeof msg, "--set %s: the script has no top-level "
                 "'let %s'%s (%s; %s)", n, n, sg, lets, stmts);
    ev_diag(in, NULL, 0, 0, msg);
    in->status = DRL_SCRIPT_ERROR;
}

/* top level: the outermost jump target */
drl_script_status ev_run_top(interp *in, const srcfile *f)
{
    jmp_buf jb;
    in->jb = &jb;
    if (setjmp(jb) == 0) {
        /* --set NAME=VALUE: VALUE is an expression, parsed on its own */
        for (int i = 0; i < in->o->nset; i++) {
            char *txt = ar_alloc(&in->a, strlen(in->o->set_name[i]) +
                                             strlen(in->o->set_value[i]) + 16);
            srcfile *sf = ar_alloc(&in->a, sizeof *sf);
            if (!txt || !sf) ev_oom(in, NULL);
            /* NAME (a let) or STMT.FIELD: the name is matched, not parsed */
            const char *nm = in->o->set_name[i];
            if (!set_name_ok(nm)) {
                char msg[200];
                snprintf(msg, sizeof msg, "--set %s: NAME is a top-level let "
                         "(evals) or STATEMENT.FIELD (search.evals)", nm);
                ev_diag(in, NULL, 0, 0, msg);
                in->status = DRL_SCRIPT_ERROR;
                longjmp(jb, 1);
            }
            sprintf(txt, "let %s = %s", strchr(nm, '.') ? "set_" : nm,
                    in->o->set_value[i]);
            sf->name = "--set";
            sf->text = txt;
            sf->len = strlen(txt);
            int nerr = 0;
            node *b = ps_parse(&in->a, sf, perr_cb, in, &nerr);
            if (nerr || !b || b->u.block.n != 1 || b->u.block.s[0]->k != N_LET) {
                in->status = DRL_SCRIPT_ERROR;
                if (!nerr)
                    ev_diag(in, sf, 1, 1, "--set expects NAME=VALUE or "
                            "STATEMENT.FIELD=VALUE");
                longjmp(jb, 1);
            }
            in->set_expr[i] = b->u.block.s[0]->u.st.v;
        }
        /* the loading chain holds canonical paths (see exec_use) */
        char canon[PATH_MAX];
        const char *cn = realpath(f->name, canon)
                             ? ar_strndup(&in->a, canon, strlen(canon)) : f->name;
        in->fcanon[in->nfiles] = cn ? cn : f->name;
        in->files[in->nfiles++] = f;
        in->loading[in->nloading++] = in->fcanon[0];
        ev_run_source(in, f);
        if (in->o->only && !in->only_matched &&
            in->status == DRL_SCRIPT_OK) {
            char msg[200];
            snprintf(msg, sizeof msg, "--only %s: the script has no run of "
                     "that name", in->o->only);
            ev_diag(in, NULL, 0, 0, msg);
            in->status = DRL_SCRIPT_ERROR;
        }
        for (int i = 0; i < in->o->nset; i++)
            if (!in->set_used[i] && in->status == DRL_SCRIPT_OK) set_unused(in, i);
    }
    return ev_finish(in);
}

int ev_eval_text(interp *in, const char *name, const char *text, value *v,
                 char *err, size_t n)
{
    static const char pre[] = "let eval_ = ";
    size_t l = strlen(text);
    char *t = ar_alloc(&in->a, sizeof pre + l + 1);
    srcfile *sf = ar_alloc(&in->a, sizeof *sf);
    if (!t || !sf) {
        snprintf(err, n, "%s: out of memory", name);
        return -1;
    }
    memcpy(t, pre, sizeof pre - 1);
    memcpy(t + sizeof pre - 1, text, l + 1);
    if (n) *err = 0;
    *sf = (srcfile){name, t, strlen(t), 0};
    int nd = in->ndiag, ns = in->ndiag_seen, rc = -1;
    drl_script_status st = in->status;
    jmp_buf jb, *old = in->jb;
    in->jb = &jb;
    if (setjmp(jb) == 0) {
        int nerr = 0;
        node *b = ps_parse(&in->a, sf, perr_cb, in, &nerr);
        if (!nerr && b && b->u.block.n == 1 && b->u.block.s[0]->k == N_LET) {
            *v = eval(in, in->global, b->u.block.s[0]->u.st.v);
            rc = 0;
        } else if (!nerr)
            snprintf(err, n, "%s: one expression expected", name);
    }
    in->jb = old;
    in->ncall = in->edepth = in->nloop = 0;
    if (rc && in->ndiag > nd) {
        const drl_diag *d = &in->diags[in->ndiag - 1];
        int col = d->col - (int)(sizeof pre - 1);
        if (d->line > 0 && col > 0) snprintf(err, n, "%s:%d: %s", name, col, d->msg);
        else snprintf(err, n, "%s: %s", name, d->msg);
    } else if (rc && !*err)
        snprintf(err, n, "%s: cannot be evaluated", name);
    in->ndiag = nd;
    in->ndiag_seen = ns;
    in->status = st;
    return rc;
}

/* ------------------------------------------------------------ the REPL */

const char *ev_global_name(interp *in, int i, int *len)
{
    env *g = in->global;
    if (i < 0 || i >= g->n) return NULL;
    *len = g->lens[i];
    return g->names[i];
}

/* completion after "a.b.": the i-th field of the value a path names
 * (a run's signals, a record's fields); NULL past the end or when the
 * path names nothing with fields */
const char *ev_global_field(interp *in, const char *path, int i, int *len)
{
    const char *dot = strchr(path, '.');
    int l = dot ? (int)(dot - path) : (int)strlen(path);
    int at = env_find_here(in->global, path, l);
    if (at < 0 || i < 0) return NULL;
    const value *v = &in->global->vals[at];
    while (dot) {
        const char *p = dot + 1;
        dot = strchr(p, '.');
        l = dot ? (int)(dot - p) : (int)strlen(p);
        const value *f = NULL;
        for (int k = 0; v->k == V_REC && !v->tkeys && k < v->n && !f; k++)
            if (v->klens[k] == l && !memcmp(v->keys[k], p, (size_t)l))
                f = &v->items[k];
        if (!f) return NULL;
        v = f;
    }
    if (v->k == V_RUN) {
        if (i >= DRL_NCOLS) return NULL;
        *len = (int)strlen(drl_col_names[i]);
        return drl_col_names[i];
    }
    if (v->k != V_REC || v->tkeys || i >= v->n) return NULL;
    *len = v->klens[i];
    return v->keys[i];
}

const node *ev_global_def(interp *in, const char *s, int len)
{
    int i = env_find_here(in->global, s, len);
    return i >= 0 ? in->global->where[i] : NULL;
}

const value *ev_global_value(interp *in, const char *s, int len)
{
    int i = env_find_here(in->global, s, len);
    return i >= 0 ? &in->global->vals[i] : NULL;
}

static void quiet_cb(void *ctx, const srcfile *f, int line, int col,
                     const char *msg)
{
    (void)ctx; (void)f; (void)line; (void)col; (void)msg;
}

drl_script_status ev_feed(interp *in, const char *name, const char *text,
                          int line0, int *incomplete, char *open)
{
    ev_begin(in);
    *incomplete = 0;
    /* a first, silent parse decides whether the input is finished: the
     * parser's own end-of-input state, not a count of braces */
    srcfile probe = {name, text, strlen(text), line0};
    arena tmp = {NULL, 0, 64u << 20};
    int nerr = 0;
    ps_parse_repl(&tmp, &probe, quiet_cb, NULL, &nerr, incomplete, open);
    ar_free(&tmp);
    if (*incomplete) return DRL_SCRIPT_OK;
    const srcfile *f = ev_text_source(in, name, text, line0);
    if (!f) return DRL_SCRIPT_INTERNAL;
    node *b = ps_parse_repl(&in->a, f, perr_cb, in, &nerr, incomplete, open);
    *incomplete = 0;
    if (nerr || !b) return DRL_SCRIPT_ERROR;
    jmp_buf jb;
    in->jb = &jb;
    if (setjmp(jb) == 0) {
        if (in->nfiles == 0) {
            in->fcanon[0] = name;
            in->files[in->nfiles++] = f;
        }
        exec_block(in, in->global, b);
    }
    return ev_finish(in);
}

/* :load FILE - run a file into the session (again, if it was loaded) */
drl_script_status ev_load_into(interp *in, const char *path)
{
    ev_begin(in);
    jmp_buf jb;
    in->jb = &jb;
    if (setjmp(jb) == 0) {
        const srcfile *f = NULL;
        if (ev_load_file(in, NULL, path, &f) == 0) ev_run_source(in, f);
    }
    return ev_finish(in);
}
