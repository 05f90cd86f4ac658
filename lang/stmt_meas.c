/* stmt_meas.c - measured data in the language: the data statement (a CSV
 * log read and mapped, or a log generated from a model), compare,
 * identify and explain, and the builtins column, effect and model */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

enum { C_T, C_DEPTH, C_FEED_CMD, C_FEED, C_RPM_CMD, C_RPM, C_ROP, C_PROT,
       C_RN };

static char *str_of(interp *in, const value *v, const node *st, const char *what)
{
    if (v->k != V_STR)
        ev_error(in, ev_at(v, st), "%s: expected a string in quotes", what);
    char *s = ar_strndup(&in->a, v->s, (size_t)v->slen);
    if (!s) ev_oom(in, st);
    return s;
}

/* a signal named in a string: its drl_row column */
static int signal_of(interp *in, const value *v, const node *st, const char *what)
{
    char *s = str_of(in, v, st, what);
    int c = drl_col_index(s);
    char sg[48];
    if (c < 0 || c == C_T || c >= 9)
        ev_error(in, ev_at(v, st), "%s: no signal '%s'%s (depth, feed_cmd, feed, "
                 "rpm_cmd, rpm, rop, prot or rn)", what, s,
                 ev_suggest_signal(sg, sizeof sg, s, (int)strlen(s)));
    return c;
}

/* a quantity of a signal's unit into the core's unit */
static double sig_value(interp *in, const value *v, const node *st, int col,
                        const char *what)
{
    return ev_want_num(in, ev_at(v, st), v, un_col_dim(col), what) /
           un_col_scale(col);
}

/* the signals a log's column maps to: the model's (but t, mode, mse)
 * and the log's own wob (lbf) and torque (ft*lbf) */
static const char *const map_names[] = {"depth", "feed_cmd", "feed", "rpm_cmd",
                                        "rpm", "rop", "prot", "rn", "wob",
                                        "torque"};
#define MAP_LIST "depth, feed_cmd, feed, rpm_cmd, rpm, rop, prot, rn, wob, torque"

static int map_signal(const char *s)
{
    int c = drl_meas_signal_find(s);
    return c < 0 || c == C_T || (c >= 9 && c < DRL_NCOLS) ? -1 : c;
}

/* a mapped signal's dimension (wob and torque: lbf and ft*lbf, canonical
 * units, as the core keeps them) */
static dim map_dim(int sig)
{
    static const dim force = {{0, 0, 0, 0, 1, 0, 0}}, torque = {{1, 0, 0, 0, 1, 0, 0}};
    return sig == DRL_MEAS_WOB ? force : sig == DRL_MEAS_TORQUE ? torque
                                                                : un_col_dim(sig);
}

static double map_value(interp *in, const value *v, const node *st, int sig,
                        const char *what)
{
    if (sig >= DRL_NCOLS) return ev_want_num(in, ev_at(v, st), v, map_dim(sig), what);
    return sig_value(in, v, st, sig, what);
}

/* ------------------------------------------------------- where */

/* where: a condition on the row's mapped signals, compiled to the core's
 * row filter.  Signals enter in canonical units (as numbers in the
 * script are), so their units are checked like any other */
typedef struct {
    interp *in;
    drl_meas_where *w;
    const drl_meas_opts *o;
    env_eval_fn ev;
    void *ctx;
    dim st[DRL_MEAS_WHERE_DEPTH];
    int isb[DRL_MEAS_WHERE_DEPTH];
    int sp;
} wcomp;

static void wc_emit(wcomp *c, const node *at, int op, double k)
{
    if (c->w->n >= DRL_MEAS_WHERE_MAX)
        ev_error(c->in, at, "where: more than %d operations", DRL_MEAS_WHERE_MAX);
    c->w->op[c->w->n] = (unsigned char)op;
    c->w->k[c->w->n++] = k;
}

static void wc_push(wcomp *c, const node *at, dim d, int b)
{
    if (c->sp >= DRL_MEAS_WHERE_DEPTH - 1) ev_error(c->in, at, "where: the condition is too deep");
    c->st[c->sp] = d;
    c->isb[c->sp++] = b;
}

/* the names of the mapped signals, for messages */
static const char *mapped_list(const drl_meas_opts *o, char *buf, size_t n)
{
    size_t l = 0;
    buf[0] = 0;
    for (int i = 0; i < o->nch && l < n; i++)
        l += (size_t)snprintf(buf + l, n - l, "%s%s", i ? ", " : "",
                              drl_meas_signal_name(o->ch[i].signal));
    return buf;
}

static void wc(wcomp *c, const node *n)
{
    interp *in = c->in;
    char b1[96], b2[96];
    switch (n->k) {
    case N_NUM:
        wc_emit(c, n, DRL_MW_NUM, n->u.num.x);
        wc_push(c, n, n->u.num.d, 0);
        return;
    case N_BOOL:
        wc_emit(c, n, DRL_MW_NUM, n->u.b);
        wc_push(c, n, DIM_NONE, 1);
        return;
    case N_NAME: {
        char s[48];
        snprintf(s, sizeof s, "%.*s", n->u.str.len, n->u.str.s);
        int sig = n->u.str.len < 40 ? map_signal(s) : -1;
        if (sig >= 0) {
            int ok = 0;
            for (int i = 0; i < c->o->nch && !ok; i++) ok = c->o->ch[i].signal == sig;
            if (!ok)
                ev_error(in, n, "where: '%s' is not mapped in 'columns' (mapped: %s)",
                         s, mapped_list(c->o, b1, sizeof b1));
            wc_emit(c, n, DRL_MW_SIG, sig);
            double f = sig < DRL_NCOLS ? un_col_scale(sig) : 1;
            if (f != 1) {
                wc_emit(c, n, DRL_MW_NUM, f);
                wc_emit(c, n, DRL_MW_MUL, 0);
            }
            wc_push(c, n, map_dim(sig), 0);
            return;
        }
        /* a name near a signal's is a misspelt signal, not a variable */
        const char *near = ev_nearest(n->u.str.s, n->u.str.len, map_names,
                                      (int)(sizeof map_names / sizeof *map_names));
        if (near)
            ev_error(in, n, "where: no signal '%s'; did you mean '%s'? (mapped: %s)",
                     s, near, mapped_list(c->o, b1, sizeof b1));
        value v = c->ev(c->ctx, n);
        if (v.k == V_BOOL) {
            wc_emit(c, n, DRL_MW_NUM, v.b);
            wc_push(c, n, DIM_NONE, 1);
            return;
        }
        if (v.k != V_NUM)
            ev_error(in, n, "where: '%s' is %s; a condition reads the mapped "
                     "signals (%s) and numbers", s, ev_kindname(&v, b1, sizeof b1),
                     mapped_list(c->o, b2, sizeof b2));
        wc_emit(c, n, DRL_MW_NUM, v.x);
        wc_push(c, n, v.d, 0);
        return;
    }
    case N_UNARY:
        wc(c, n->u.op.a);
        if (n->u.op.op == T_NOT) {
            if (!c->isb[c->sp - 1]) ev_error(in, n, "where: 'not' needs a condition");
            wc_emit(c, n, DRL_MW_NOT, 0);
        } else {
            if (c->isb[c->sp - 1]) ev_error(in, n, "where: '-' needs a number");
            wc_emit(c, n, DRL_MW_NEG, 0);
        }
        return;
    case N_BIN: {
        toktype op = n->u.op.op;
        wc(c, n->u.op.a);
        wc(c, n->u.op.b);
        dim db = c->st[--c->sp], da = c->st[c->sp - 1];
        int bb = c->isb[c->sp], ba = c->isb[c->sp - 1];
        if (op == T_AND || op == T_OR) {
            if (!ba || !bb)
                ev_error(in, n, "where: '%s' joins conditions", op == T_AND ? "and" : "or");
            wc_emit(c, n, op == T_AND ? DRL_MW_AND : DRL_MW_OR, 0);
            return;
        }
        if (ba || bb) ev_error(in, n, "where: arithmetic and comparisons take numbers");
        int cmp = op == T_LT || op == T_LE || op == T_GT || op == T_GE ||
                  op == T_EQEQ || op == T_NE;
        double scale_back = 0;
        if ((cmp || op == T_PLUS || op == T_MINUS) && !dim_eq(da, db)) {
            /* a plain number stands for the other side's thesis unit */
            int na = dim_none(da), nb = dim_none(db);
            if (na == nb)
                ev_error(in, n, "where: unit mismatch: %s and %s",
                         un_dimname(da, b1, sizeof b1), un_dimname(db, b2, sizeof b2));
            double f;
            char t[64];
            un_show(na ? db : da, &f, t, sizeof t);
            if (f <= 0 || !isfinite(f)) f = 1;
            if (nb) {
                wc_emit(c, n, DRL_MW_NUM, 1 / f); /* to canonical */
                wc_emit(c, n, DRL_MW_MUL, 0);
            } else {
                /* the left side is on the stack below: the right one goes
                 * to the thesis unit instead, and a sum comes back */
                wc_emit(c, n, DRL_MW_NUM, f);
                wc_emit(c, n, DRL_MW_MUL, 0);
                scale_back = (op == T_PLUS || op == T_MINUS) ? 1 / f : 0;
                da = db;
            }
            db = da;
        }
        int o;
        switch (op) {
        case T_PLUS: o = DRL_MW_ADD; break;
        case T_MINUS: o = DRL_MW_SUB; break;
        case T_STAR: o = DRL_MW_MUL; c->st[c->sp - 1] = dim_mul(da, db); break;
        case T_SLASH: o = DRL_MW_DIV; c->st[c->sp - 1] = dim_div(da, db); break;
        case T_LT: o = DRL_MW_LT; break;
        case T_LE: o = DRL_MW_LE; break;
        case T_GT: o = DRL_MW_GT; break;
        case T_GE: o = DRL_MW_GE; break;
        case T_EQEQ: o = DRL_MW_EQ; break;
        case T_NE: o = DRL_MW_NE; break;
        default:
            ev_error(in, n, "where: the operators are + - * / < <= > >= == != "
                     "and or not");
        }
        wc_emit(c, n, o, 0);
        if (scale_back) {
            wc_emit(c, n, DRL_MW_NUM, scale_back);
            wc_emit(c, n, DRL_MW_MUL, 0);
        }
        if (op == T_PLUS || op == T_MINUS) c->st[c->sp - 1] = da;
        if (cmp) {
            c->st[c->sp - 1] = DIM_NONE;
            c->isb[c->sp - 1] = 1;
        }
        return;
    }
    default:
        break;
    }
    ev_error(in, n, "where: a condition compares the mapped signals (%s) with "
             "numbers, joined by and, or, not", mapped_list(c->o, b1, sizeof b1));
}

static void compile_where(interp *in, const node *n, drl_meas_opts *o,
                          env_eval_fn ev, void *ctx)
{
    memset(&o->where, 0, sizeof o->where);
    wcomp c = {in, &o->where, o, ev, ctx, {{{0}}}, {0}, 0};
    wc(&c, n);
    if (!c.isb[0])
        ev_error(in, n, "where: expected a condition (a comparison, or several "
                 "joined by and, or, not), as in 'where: rpm > 10 rpm and wob > "
                 "2 klbf'");
    drl_err e;
    if (drl_meas_where_check(&o->where, o, &e)) ev_error(in, n, "internal: %s", e.msg);
}

/* ------------------------------------------------------- builtins */

static value b_column(interp *in, const node *call, int argc, const value *argv,
                      const char *const *names, const int *nlens)
{
    /* a record { column, scale, offset } with the numbers as given: the
     * data statement reads them against the signal's unit */
    value r = ev_nil();
    r.k = V_REC;
    r.items = ar_alloc(&in->a, 3 * sizeof(value));
    r.keys = ar_alloc(&in->a, 3 * sizeof(char *));
    r.klens = ar_alloc(&in->a, 3 * sizeof(int));
    if (!r.items || !r.keys || !r.klens) ev_oom(in, call);
    static const char *const k[3] = {"column", "scale", "offset"};
    value dflt[3] = {ev_nil(), ev_num(1, DIM_NONE), ev_num(0, DIM_NONE)};
    int seen[3] = {0, 0, 0};
    for (int i = 0; i < argc; i++) {
        int pos = -1;
        if (names[i]) {
            for (int j = 0; j < 3; j++)
                if ((int)strlen(k[j]) == nlens[i] && !memcmp(k[j], names[i], (size_t)nlens[i]))
                    pos = j;
            if (pos < 0 && nlens[i] == 4 && !memcmp(names[i], "name", 4)) pos = 0;
            if (pos < 0)
                ev_error(in, argv[i].at ? argv[i].at : call, "column: no "
                         "parameter '%.*s' (name, scale, offset)", nlens[i], names[i]);
        } else {
            pos = i;
            if (pos > 2) ev_error(in, call, "column: at most 3 arguments");
        }
        dflt[pos] = argv[i];
        seen[pos] = 1;
    }
    if (!seen[0] || dflt[0].k != V_STR)
        ev_error(in, call, "column: the first argument is the column's name "
                 "in quotes");
    for (int j = 0; j < 3; j++) {
        r.items[j] = dflt[j];
        if (!r.items[j].at) r.items[j].at = call;
        r.keys[j] = k[j];
        r.klens[j] = (int)strlen(k[j]);
    }
    r.n = 3;
    return r;
}

/* the unit of an effect's parameter: of the channel, per second, s, ... */
static double fx_param(interp *in, const node *at, const value *v, int kind,
                       int i, int col)
{
    char what[64];
    snprintf(what, sizeof what, "effect %s: '%s'", drl_fx_name(kind),
             drl_fx_param(kind, i));
    switch (kind) {
    case DRL_FX_GAIN: return ev_want_num(in, at, v, DIM_NONE, what);
    case DRL_FX_OFFSET:
    case DRL_FX_DEADBAND: return sig_value(in, v, at, col, what);
    case DRL_FX_DELAY:
    case DRL_FX_CMD_DELAY:
    case DRL_FX_ASYM_LAG: return ev_want_num(in, at, v, DIM_S, what);
    case DRL_FX_SLEW: {
        /* a plain number is psi/s or rpm/s, as the report writes them */
        if (v->k == V_NUM && dim_none(v->d)) return v->x;
        dim d = dim_div(un_col_dim(col), DIM_S);
        return ev_want_num(in, at, v, d, what) / un_col_scale(col);
    }
    case DRL_FX_DROOP:
        return ev_want_num(in, at, v, DIM_RPMPSI, what) * 60.0;
    case DRL_FX_WEAR: return ev_want_num(in, at, v, dim_pow(DIM_FT, -1), what);
    case DRL_FX_ROCK_BAND:
        return i < 2 ? ev_want_num(in, at, v, DIM_FT, what)
                     : ev_want_num(in, at, v, DIM_NONE, what);
    }
    return NAN;
}

static value b_effect(interp *in, const node *call, int argc, const value *argv,
                      const char *const *names, const int *nlens)
{
    if (argc < 2 || names[0] || names[1] || argv[0].k != V_STR || argv[1].k != V_STR)
        ev_error(in, call, "effect: expected the kind and the signal in quotes, "
                 "then the parameters, as in effect(\"gain\", \"prot\", g = 0.85)");
    char kind[32], sig[32];
    snprintf(kind, sizeof kind, "%.*s", argv[0].slen, argv[0].s);
    int k = drl_fx_find(kind);
    if (k < 0)
        ev_error(in, argv[0].at ? argv[0].at : call, "effect: no effect '%s' "
                 "(gain, offset, delay, command_delay, slew_limit, deadband, "
                 "asymmetric_lag, droop, wear, rock_band)", kind);
    snprintf(sig, sizeof sig, "%.*s", argv[1].slen, argv[1].s);
    int col = drl_col_index(sig);
    if (col < 0 || !drl_fx_applies(k, col))
        ev_error(in, argv[1].at ? argv[1].at : call, "effect: %s does not act "
                 "on '%s'", kind, sig);
    drl_fx *fx = ar_alloc(&in->a, sizeof *fx);
    if (!fx) ev_oom(in, call);
    fx->kind = (drl_fx_kind)k;
    fx->channel = col;
    int np = drl_fx_nparams(k), got[DRL_FX_MAXP] = {0};
    for (int i = 2; i < argc; i++) {
        int p = -1;
        for (int j = 0; j < np; j++)
            if (names[i] && (int)strlen(drl_fx_param(k, j)) == nlens[i] &&
                !memcmp(drl_fx_param(k, j), names[i], (size_t)nlens[i]))
                p = j;
        if (!names[i] && i - 2 < np) p = i - 2;
        if (p < 0)
            ev_error(in, argv[i].at ? argv[i].at : call, "effect %s: no "
                     "parameter '%.*s'", kind, names[i] ? nlens[i] : 1,
                     names[i] ? names[i] : "?");
        fx->p[p] = fx_param(in, argv[i].at ? argv[i].at : call, &argv[i], k, p, col);
        got[p] = 1;
    }
    for (int j = 0; j < np; j++)
        if (!got[j])
            ev_error(in, call, "effect %s: needs '%s'", kind, drl_fx_param(k, j));
    /* the ranges where each block means something */
    int okp = 1;
    for (int j = 0; j < np; j++) okp &= isfinite(fx->p[j]);
    switch (k) {
    case DRL_FX_GAIN: okp &= fx->p[0] > 0; break;
    case DRL_FX_DELAY:
    case DRL_FX_CMD_DELAY: okp &= fx->p[0] >= 0 && fx->p[0] <= 60; break;
    case DRL_FX_SLEW: okp &= fx->p[0] > 0 && fx->p[1] > 0; break;
    case DRL_FX_DEADBAND: okp &= fx->p[0] >= 0; break;
    case DRL_FX_ASYM_LAG: okp &= fx->p[0] >= 0 && fx->p[1] >= 0; break;
    case DRL_FX_DROOP: okp &= fx->p[0] >= 0; break;
    case DRL_FX_WEAR: okp &= fx->p[0] >= 0; break;
    case DRL_FX_ROCK_BAND: okp &= fx->p[0] < fx->p[1] && fx->p[2] > 0; break;
    default: break;
    }
    if (!okp)
        ev_error(in, call, "effect %s: the parameters are out of range (a gain, "
                 "rates and a band's factor are positive; a delay is 0 to 60 "
                 "s; widths, lags, droop and wear are not negative; a band's "
                 "top is above its bottom)", kind);
    value v = ev_nil();
    v.k = V_OBJ;
    v.ok = O_EFFECT;
    v.obj = fx;
    return v;
}

typedef struct {
    const void *drill;     /* the drill's description (lib_plant.c) */
    const drl_strata *strata;
    drl_replay_mode mode;
    double d0;
    int nfx;
    drl_fx fx[DRL_MODEL_MAXFX];
    const char *drill_name, *strata_name;
    int nfree, free_id[DRL_NFREE];   /* the refits explain may try */
    int setmask;                     /* values given (set:) or fitted */
    drl_meas_init initial;           /* where a replay starts the actuators */
    double set[DRL_NFREE];
    int unfitted;                    /* explain's model in check mode: the
                                        declared one, the effects not found */
} modelspec;

/* a free parameter's value in the language's units into the core's */
static double free_value(interp *in, const node *at, const value *v, int id)
{
    char what[48];
    snprintf(what, sizeof what, "model: '%s'", drl_free_name(id));
    switch (id) {
    case DRL_FREE_C0: return ev_want_num(in, at, v, DIM_PSI, what);
    case DRL_FREE_C1: /* psi per rpm */
        return ev_want_num(in, at, v, dim_div(DIM_PSI, DIM_RPM), what) / 60.0;
    case DRL_FREE_DROOP: return ev_want_num(in, at, v, DIM_RPMPSI, what) * 60.0;
    default: {
        /* the gains, the time scales and the rock's factor */
        double x = ev_want_num(in, at, v, DIM_NONE, what);
        if (!(x > 0) || !isfinite(x))
            ev_error(in, at, "%s: a factor is positive", what);
        return x;
    }
    }
}

#define FREE_LIST "feed_gain, rot_gain, c0, c1, droop, feed_tau, rot_tau, rock_factor"

/* initial: where a replay starts the actuators */
static const char *const init_names[] = {"auto", "steady", "logged"};

static drl_meas_init initial_of(interp *in, const value *v, const node *st,
                                const char *what)
{
    if (v->k == V_STR)
        for (int i = 0; i < 3; i++)
            if ((int)strlen(init_names[i]) == v->slen &&
                !memcmp(init_names[i], v->s, (size_t)v->slen))
                return (drl_meas_init)i;
    ev_error(in, ev_at(v, st), "%s: 'initial' is \"auto\" (the default: the "
             "log's first outputs where it has them, else the steady state of "
             "the first command), \"logged\" or \"steady\"", what);
    return DRL_INIT_AUTO;
}

static void free_text(sbuf *s, int id, double v)
{
    sb_num(s, v);
    sb_add(s, "%s", id == DRL_FREE_C0 ? " psi" : id == DRL_FREE_C1 ? " psi/rpm"
                    : id == DRL_FREE_DROOP ? " rpm/psi" : "");
}

static value b_model(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    modelspec *m = ar_alloc(&in->a, sizeof *m);
    if (!m) ev_oom(in, call);
    m->mode = DRL_REPLAY_COMMANDS;
    int have_d = 0, have_s = 0;
    for (int i = 0; i < argc; i++) {
        const value *v = &argv[i];
        const node *at = v->at ? v->at : call;
        const char *nm = names[i];
        int l = nlens[i];
        for (int j = 0; j < i; j++)
            if (nm && names[j] && nlens[j] == l && !memcmp(names[j], nm, (size_t)l))
                ev_error(in, at, "model: '%.*s' is given twice", l, nm);
#define IS(s) (nm && l == (int)strlen(s) && !memcmp(nm, s, (size_t)l))
        if (IS("drill")) {
            m->drill = ev_want_obj(in, at, v, O_DRILL, "model: 'drill'");
            if (at->k == N_NAME) m->drill_name = ar_strndup(&in->a, at->u.str.s, (size_t)at->u.str.len);
            have_d = 1;
        } else if (IS("strata")) {
            m->strata = ev_want_obj(in, at, v, O_STRATA, "model: 'strata'");
            if (at->k == N_NAME) m->strata_name = ar_strndup(&in->a, at->u.str.s, (size_t)at->u.str.len);
            have_s = 1;
        } else if (IS("mode")) {
            char *s = v->k == V_STR ? ar_strndup(&in->a, v->s, (size_t)v->slen) : NULL;
            if (s && !strcmp(s, "commands")) m->mode = DRL_REPLAY_COMMANDS;
            else if (s && !strcmp(s, "actuators")) m->mode = DRL_REPLAY_ACTUATORS;
            else ev_error(in, at, "model: 'mode' is \"commands\" (replay the "
                          "measured commands) or \"actuators\" (the measured "
                          "feed and rpm)");
        } else if (IS("from")) {
            m->d0 = ev_want_num(in, at, v, DIM_FT, "model: 'from'");
        } else if (IS("effects")) {
            const value *it = v->k == V_LIST ? v->items : v;
            int n = v->k == V_LIST ? v->n : 1;
            if (m->nfx + n > DRL_MODEL_MAXFX)
                ev_error(in, at, "model: at most %d effects", DRL_MODEL_MAXFX);
            for (int j = 0; j < n; j++)
                m->fx[m->nfx++] = *(drl_fx *)ev_want_obj(in, it[j].at ? it[j].at : at,
                                                         &it[j], O_EFFECT,
                                                         "model: each effect");
        } else if (IS("free")) {
            const value *it = v->k == V_LIST ? v->items : v;
            int n = v->k == V_LIST ? v->n : 1;
            for (int j = 0; j < n; j++) {
                char fn[32];
                if (it[j].k != V_STR)
                    ev_error(in, it[j].at ? it[j].at : at, "model: 'free' lists "
                             "parameter names in quotes");
                snprintf(fn, sizeof fn, "%.*s", it[j].slen, it[j].s);
                int id = drl_free_find(fn);
                if (id < 0)
                    ev_error(in, it[j].at ? it[j].at : at, "model: '%s' is not a "
                             "free parameter (" FREE_LIST ")", fn);
                for (int q = 0; q < m->nfree; q++)
                    if (m->free_id[q] == id)
                        ev_error(in, it[j].at ? it[j].at : at, "model: '%s' is "
                                 "free twice", fn);
                m->free_id[m->nfree++] = id;
            }
        } else if (IS("set")) {
            if (v->k != V_REC || v->tkeys)
                ev_error(in, at, "model: 'set' is a record, as in { feed_gain: "
                         "0.9, c0: 400 psi }");
            for (int j = 0; j < v->n; j++) {
                char fn[32];
                snprintf(fn, sizeof fn, "%.*s", v->klens[j], v->keys[j]);
                int id = drl_free_find(fn);
                if (id < 0)
                    ev_error(in, v->items[j].at ? v->items[j].at : at, "model: "
                             "'%s' is not a model parameter (" FREE_LIST ")", fn);
                m->set[id] = free_value(in, v->items[j].at ? v->items[j].at : at,
                                        &v->items[j], id);
                m->setmask |= 1 << id;
            }
        } else if (IS("initial")) {
            m->initial = initial_of(in, v, at, "model");
        } else {
            ev_error(in, at, "model: no field '%.*s' (drill, strata, mode, from, "
                     "initial, effects, free, set)", nm ? l : 1, nm ? nm : "?");
        }
#undef IS
    }
    if (!have_d || !have_s)
        ev_error(in, call, "model: needs 'drill' and 'strata'");
    value r = ev_nil();
    r.k = V_OBJ;
    r.ok = O_MODEL;
    r.obj = m;
    return r;
}

/* the runtime model of a description, in malloc'ed memory (large) */
/* ---------------------------------------------- progress, Ctrl-C
 * A replay calls back every 4096 samples and an explain after each fit:
 * the program hears how far the work has come (drl_script_opts.work) and
 * an interrupt stops it there (exit 130). */
typedef struct {
    interp *in;
    const char *kind, *name;
    int report;        /* 0: only watch for an interrupt */
} workctx;

static int interrupted(const interp *in)
{
    return in->o->interrupt && *in->o->interrupt;
}

static void work(interp *in, const char *kind, const char *name, double done,
                 double total, const char *unit)
{
    if (in->dry || !in->o->work) return;
    drl_work w = {kind, name, done, total, unit};
    in->o->work(in->o->work_ctx, &w);
}

static int replay_progress(void *p, size_t done, size_t total)
{
    workctx *c = p;
    if (c->report) work(c->in, c->kind, c->name, (double)done, (double)total,
                        "samples");
    return interrupted(c->in);
}

static void explain_progress(void *p, int done, int planned)
{
    workctx *c = p;
    work(c->in, c->kind, c->name, done, planned, "fits");
}

/* a core call that returned st: an interrupt is a stop (exit 130), not
 * an error of the script */
static void stop_if_interrupted(interp *in, const node *st, const char *kind,
                                const char *name, drl_status s)
{
    (void)s; /* the core stopped on the flag, which is still up */
    if (!interrupted(in)) return;
    *in->o->interrupt = 0;
    in->status = DRL_SCRIPT_STOPPED;
    ev_error(in, st, "%s %s: interrupted", kind, name);
}

static drl_model *model_build(interp *in, const node *at, const modelspec *ms)
{
    /* the drill is built first, into the arena: a failed build unwinds
     * with nothing malloc'ed yet */
    drl_drill *dr = ar_alloc(&in->a, sizeof *dr);
    if (!dr) ev_oom(in, at);
    lp_drill_build(in, at, ms->drill, dr);
    drl_model *md = calloc(1, sizeof *md);
    if (!md) ev_oom(in, at);
    md->drill = *dr;
    md->strata = ms->strata;
    md->mode = ms->mode;
    md->d0 = ms->d0;
    md->nfx = ms->nfx;
    memcpy(md->fx, ms->fx, sizeof md->fx);
    for (int id = 0; id < DRL_NFREE; id++)
        if (ms->setmask & (1 << id)) drl_model_set(md, id, ms->set[id]);
    md->nfree = ms->nfree;
    memcpy(md->free_id, ms->free_id, sizeof md->free_id);
    md->initial = ms->initial;
    return md;
}

/* a law times f: the program and a multiply by f, in the arena */
static const drl_expr *law_times(interp *in, const node *at, const drl_expr *e,
                                 double f, const char *what)
{
    drl_expr *x = ar_alloc(&in->a, sizeof *x);
    if (!x) ev_oom(in, at);
    *x = *e;
    drl_err err;
    if (x->n + 2 <= DRL_EXPR_MAX) {
        x->op[x->n] = DRL_OP_CONST;
        x->k[x->n++] = f;
        x->op[x->n++] = DRL_OP_MUL;
    }
    if (x->n != e->n + 2 || drl_expr_check(x, &err))
        ev_error(in, at, "%s: rock_factor: a rock's law is too long to scale",
                 what);
    return x;
}

void ms_model_parts(interp *in, const node *at, const value *model,
                    const char *what, ms_simmodel *out)
{
    const modelspec *ms = ev_want_obj(in, ev_at(model, at), model, O_MODEL, what);
    memset(out, 0, sizeof *out);
    out->model = ms;
    out->drill = ms->drill;
    out->strata = ms->strata;
    /* the refits explain writes back (set: feed_tau, rot_tau,
     * rock_factor) act in a simulation as in a replay: the actuators'
     * time constants stretched, their delays kept (drl_tf_timescale),
     * every layer's R and R/N scaled; copies, the drill and strata stay
     * as declared */
    double ft = ms->setmask & (1 << DRL_FREE_FEED_TAU) ? ms->set[DRL_FREE_FEED_TAU] : 1;
    double rt = ms->setmask & (1 << DRL_FREE_ROT_TAU) ? ms->set[DRL_FREE_ROT_TAU] : 1;
    double rf = ms->setmask & (1 << DRL_FREE_ROCK) ? ms->set[DRL_FREE_ROCK] : 1;
    if (ft != 1 || rt != 1) {
        drillspec *ds = ar_alloc(&in->a, sizeof *ds);
        if (!ds) ev_oom(in, at);
        *ds = *(const drillspec *)ms->drill;
        drl_err e;
        drl_status st = drl_tf_timescale(&ds->feed.up, &ds->feed.up, ft, &e);
        if (!st) st = drl_tf_timescale(&ds->feed.down, &ds->feed.down, ft, &e);
        if (!st) st = drl_tf_timescale(&ds->rot.up, &ds->rot.up, rt, &e);
        if (!st) st = drl_tf_timescale(&ds->rot.down, &ds->rot.down, rt, &e);
        if (st) ev_error(in, ev_at(model, at), "%s: %s", what, e.msg);
        out->drill = ds;
    }
    if (rf != 1 && ms->strata) {
        drl_strata *sc = ar_alloc(&in->a, sizeof *sc);
        if (!sc) ev_oom(in, at);
        *sc = *ms->strata;
        for (int i = 0; i < sc->n; i++) {
            drl_rock *r = &sc->rock[i];
            r->a[1] *= rf; /* R = a1 W^a2 N^a3 */
            r->a[8] *= rf; /* R/N = a8 W^a9 N^a10 */
            if (r->rop_law) r->rop_law = law_times(in, ev_at(model, at), r->rop_law, rf, what);
            if (r->rn_law) r->rn_law = law_times(in, ev_at(model, at), r->rn_law, rf, what);
        }
        out->strata = sc;
    }
    out->d0 = ms->d0;
    out->nfx = ms->nfx;
    memcpy(out->fx, ms->fx, sizeof out->fx);
    if (ms->setmask & (1 << DRL_FREE_FEED_GAIN)) out->feed_gain = ms->set[DRL_FREE_FEED_GAIN];
    if (ms->setmask & (1 << DRL_FREE_ROT_GAIN)) out->rot_gain = ms->set[DRL_FREE_ROT_GAIN];
}

void ms_model_apply(const ms_simmodel *m, drl_drill *dr)
{
    const modelspec *ms = m->model;
    if (ms->setmask & (1 << DRL_FREE_C0)) dr->cfg.c0 = ms->set[DRL_FREE_C0];
    if (ms->setmask & (1 << DRL_FREE_C1)) dr->cfg.c1 = ms->set[DRL_FREE_C1];
    if (ms->setmask & (1 << DRL_FREE_DROOP)) dr->cfg.droop = ms->set[DRL_FREE_DROOP];
}

static value objv(okind k, void *p, const node *at);

int ms_model_of(interp *in, const node *at, const value *v, drl_model *md)
{
    if (v->k != V_OBJ || v->ok != O_MODEL) return -1;
    const modelspec *ms = v->obj;
    if (ms->unfitted) return -2;
    drl_model *b = model_build(in, at, ms);
    *md = *b;
    free(b);
    return 0;
}

static const drl_meas *data_of(interp *in, const value *v, const node *st,
                               const char *what);

/* ------------------------------------------------------- data */

float *ms_simulate(interp *in, const node *st, const value *model,
                   const value *data, int col, const drl_meas **log)
{
    const modelspec *ms = ev_want_obj(in, ev_at(model, st), model, O_MODEL,
                                      "plot: 'model'");
    const drl_meas *m = data_of(in, data, st, "plot: 'data'");
    *log = m;
    if (!drl_meas_series(m, col))
        ev_error(in, ev_at(data, st), "plot: the log has no %s column",
                 drl_col_names[col]);
    float *out[DRL_NCOLS] = {0};
    out[col] = malloc(m->n * sizeof(float));
    if (!out[col]) ev_oom(in, st);
    drl_model *md = model_build(in, st, ms);
    workctx wc = {in, "plot", "", 0};
    md->progress = replay_progress;
    md->progress_ctx = &wc;
    drl_err e;
    drl_status r = drl_replay(md, m, out, &e);
    free(md);
    if (r) {
        free(out[col]);
        stop_if_interrupted(in, st, "plot", "", r);
        ev_error(in, st, "plot: %s", e.msg);
    }
    return out[col];
}

/* a data statement's value is a record: the log itself, its file and
 * size */
static const drl_meas *data_of(interp *in, const value *v, const node *st,
                               const char *what)
{
    if (!v) ev_error(in, st, "%s: missing", what);
    const value *lv = v->k == V_REC ? ev_field(v, "log") : NULL;
    if (!lv) {
        char b[64];
        ev_error(in, ev_at(v, st), "%s: expected a data log (a data "
                 "statement's name), found %s", what, ev_kindname(v, b, sizeof b));
    }
    return &((measres *)ev_want_obj(in, ev_at(v, st), lv, O_DATA, what))->m;
}

/* commands: when a log's commands act against its readings */
static const char *const cmd_names[] = {"before_reading", "after_reading", "auto"};

static value data_value(interp *in, const node *st, measres *l, const char *file,
                        const char *commands)
{
    value r = ev_rec_new(in, st, 10);
    ev_rec_put(&r, "log", objv(O_DATA, l, st), st);
    value f = ev_nil();
    f.k = V_STR;
    f.s = file ? file : "";
    f.slen = (int)strlen(f.s);
    ev_rec_put(&r, "file", f, st);
    ev_rec_put(&r, "samples", ev_num(in->dry ? NAN : (double)l->m.n, DIM_NONE), st);
    dim ix = l->m.by_depth ? DIM_FT : DIM_S;
    ev_rec_put(&r, "step", ev_num(in->dry ? NAN : l->m.dx, ix), st);
    /* what the reader kept, dropped and ignored */
    ev_rec_put(&r, "rows", ev_num(in->dry ? NAN : (double)l->m.rows, DIM_NONE), st);
    ev_rec_put(&r, "dropped_repeat", ev_num(in->dry ? NAN : (double)l->m.dropped_repeat, DIM_NONE), st);
    ev_rec_put(&r, "dropped_where", ev_num(in->dry ? NAN : (double)l->m.dropped_where, DIM_NONE), st);
    ev_rec_put(&r, "ignored_columns", ev_num(in->dry ? NAN : (double)l->m.ignored_columns, DIM_NONE), st);
    ev_rec_put(&r, "jitter", ev_num(in->dry ? NAN : l->m.jitter, ix), st);
    value c = ev_nil();
    c.k = V_STR;
    c.s = commands;
    c.slen = (int)strlen(c.s);
    ev_rec_put(&r, "commands", c, st);
    return r;
}

static measres *new_log(interp *in, const node *st, const char *name)
{
    measres *l = ar_alloc(&in->a, sizeof *l);
    if (!l) ev_oom(in, st);
    snprintf(l->name, sizeof l->name, "%s", name);
    l->next = in->logs;
    in->logs = l;
    return l;
}

static value objv(okind k, void *p, const node *at)
{
    value v = ev_nil();
    v.k = V_OBJ;
    v.ok = k;
    v.obj = p;
    v.at = at;
    return v;
}

static double gauss(unsigned long long *s)
{
    double a = drl_uniform(s), b = drl_uniform(s);
    return sqrt(-2 * log(a + 1e-300)) * cos(2 * M_PI * b);
}

static void write_csv(interp *in, const node *st, const drl_meas *m, const char *path)
{
    FILE *f = fopen(path, "w");
    int bad = !f;
    if (!bad) {
        bad = fputs("t", f) < 0;
        for (int c = 0; c < m->nch && !bad; c++)
            bad = fprintf(f, ",%s", drl_col_names[m->signal[c]]) < 0;
        bad = bad || fputc('\n', f) == EOF;
        for (size_t k = 0; k < m->n && !bad; k++) {
            bad = fprintf(f, "%.6f", m->x0 + (double)k * m->dx) < 0;
            for (int c = 0; c < m->nch && !bad; c++) {
                float v = m->v[c][k];
                bad = isfinite(v) ? fprintf(f, ",%.7g", v) < 0 : fputs(",", f) < 0;
            }
            bad = bad || fputc('\n', f) == EOF;
        }
    }
    if (f && fclose(f)) bad = 1;
    if (bad) {
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "data: cannot write '%s'", path);
    }
}

/* a log generated from a model with effects: commands from schedules,
 * outputs from the replay, noise of 'noise' times each channel's span */
static void generate(interp *in, const node *st, const value *rec, measres *l)
{
    const value *v;
    modelspec *ms = ev_want_obj(in, ev_at(ev_field(rec, "model"), st), ev_field(rec, "model"),
                                O_MODEL, "data: 'model'");
    double dur = 60, step = 0.0025, noise = 0, amp = 0, hz = 0;
    unsigned long long seed = 1;
    int dist_col = C_PROT;
    const drl_sched *fs = NULL, *rs = NULL;
    if ((v = ev_field(rec, "duration"))) dur = ev_want_num(in, ev_at(v, st), v, DIM_S, "data: 'duration'");
    if ((v = ev_field(rec, "step"))) step = ev_want_num(in, ev_at(v, st), v, DIM_S, "data: 'step'");
    if ((v = ev_field(rec, "noise"))) noise = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "data: 'noise'");
    if ((v = ev_field(rec, "seed"))) seed = (unsigned long long)ev_want_num(in, ev_at(v, st), v, DIM_NONE, "data: 'seed'");
    if ((v = ev_field(rec, "feed_cmd"))) fs = ev_want_obj(in, ev_at(v, st), v, O_SCHED, "data: 'feed_cmd'");
    if ((v = ev_field(rec, "rpm_cmd"))) rs = ev_want_obj(in, ev_at(v, st), v, O_SCHED, "data: 'rpm_cmd'");
    if ((v = ev_field(rec, "disturb"))) {
        if (v->k != V_REC)
            ev_error(in, ev_at(v, st), "data: 'disturb' is { on: \"prot\", amp: "
                     "0.03, hz: 0.7 Hz }");
        const value *w;
        if ((w = ev_field(v, "on"))) dist_col = signal_of(in, w, st, "data: 'disturb'");
        if ((w = ev_field(v, "amp"))) amp = ev_want_num(in, ev_at(w, st), w, DIM_NONE, "data: 'disturb' amp");
        if ((w = ev_field(v, "hz"))) hz = ev_want_num(in, ev_at(w, st), w, DIM_HZ, "data: 'disturb' hz");
    }
    if (!fs || !rs)
        ev_error(in, st, "data: a generated log needs 'feed_cmd' and 'rpm_cmd' "
                 "schedules");
    if (!(dur > 0) || !(step > 0) || dur / step > 5e7 || dur / step < 2 ||
        !(noise >= 0) || !isfinite(noise))
        ev_error(in, st, "data: 'duration' and 'step' must be positive, with 2 "
                 "to 50 million samples, and 'noise' zero or more");
    if (ms->mode != DRL_REPLAY_COMMANDS)
        ev_error(in, st, "data: a log is generated from the commands: the "
                 "model's mode must be \"commands\"");
    if (in->dry) return; /* checked; the log is made when the script runs */
    drl_meas *m = &l->m;
    memset(m, 0, sizeof *m);
    m->n = m->cap = (size_t)llround(dur / step);
    m->dx = step;
    static const int sig[7] = {C_FEED_CMD, C_RPM_CMD, C_DEPTH, C_FEED, C_RPM, C_PROT, C_ROP};
    for (int c = 0; c < 7; c++) {
        m->signal[c] = sig[c];
        m->v[c] = malloc(m->n * sizeof(float));
        m->nch = c + 1;
        if (!m->v[c]) ev_error(in, st, "data: out of memory for %zu samples", m->n);
    }
    m->nch = 2; /* the replay sees the commands alone */
    int h1 = 0, h2 = 0;
    for (size_t k = 0; k < m->n; k++) {
        double t = (double)k * step;
        m->v[0][k] = (float)drl_sched_at(fs, t, &h1);
        m->v[1][k] = (float)drl_sched_at(rs, t, &h2);
    }
    float *out[DRL_NCOLS] = {0};
    for (int c = 2; c < 7; c++) out[sig[c]] = m->v[c];
    drl_model *md = model_build(in, st, ms);
    workctx wc = {in, "data", l->name, 1};
    md->progress = replay_progress;
    md->progress_ctx = &wc;
    drl_err e;
    drl_status stt = drl_replay(md, m, out, &e);
    free(md);
    m->nch = 7;
    stop_if_interrupted(in, st, "data", l->name, stt);
    if (stt) ev_error(in, st, "data: %s", e.msg);
    unsigned long long s = seed;
    for (int c = 3; c < 7; c++) {
        float lo = m->v[c][0], hi = lo;
        for (size_t k = 0; k < m->n; k++) {
            if (m->v[c][k] < lo) lo = m->v[c][k];
            if (m->v[c][k] > hi) hi = m->v[c][k];
        }
        double sd = noise * (hi - lo), a = sig[c] == dist_col ? amp * (hi - lo) : 0;
        for (size_t k = 0; k < m->n; k++)
            m->v[c][k] = (float)(m->v[c][k] + sd * gauss(&s) +
                                 a * sin(2 * M_PI * hz * (double)k * step));
    }
    m->rows = m->n;
}

static value data_stmt(interp *in, const stmt_args *a)
{
    const node *st = a->st;
    const char *name = a->name;
    const value *rec = a->rec;
    /* its fields were checked against DATA_FIELDS */
    measres *l = new_log(in, st, name);
    const value *v;
    if (ev_field(rec, "model")) {
        if (ev_field(rec, "file") || ev_field(rec, "columns"))
            ev_error(in, st, "data: give 'file' (a log to read) or 'model' (a "
                     "log to generate), not both");
        if ((v = ev_field(rec, "commands")))
            ev_error(in, ev_at(v, st), "data: 'commands' is a read log's: a "
                     "generated one's readings follow its commands");
        if (a->until)
            ev_error(in, a->until, "data: 'where' filters a read log's rows");
        /* a written log goes to --out DIR, else beside the script */
        const char *full = NULL;
        if ((v = ev_field(rec, "write"))) {
            full = ev_out_path(in, ev_at(v, st), str_of(in, v, st, "data: 'write'"),
                               "data: 'write'");
        }
        generate(in, st, rec, l); /* in check mode: its fields only */
        if (in->dry) return data_value(in, st, l, full, cmd_names[0]);
        if (full) {
            write_csv(in, st, &l->m, full);
            ev_say(in, "data %s: wrote %s (%zu samples, %d channels)", name, full,
                l->m.n, l->m.nch);
        }
        return data_value(in, st, l, full, cmd_names[0]);
    } else {
        drl_meas_opts o;
        drl_meas_opts_default(&o);
        if (!(v = ev_field(rec, "file")))
            ev_error(in, st, "data %s: needs 'file' (a CSV log) or 'model' (to "
                     "generate one)", name);
        /* a file named in the script is beside it; another data
         * statement's file (generated.file) is used as it is */
        const char *path = in->o->data_path ? in->o->data_path
                           : v->at && v->at->k == N_STR
                               ? ev_script_path(in, st, str_of(in, v, st, "data: 'file'"))
                               : str_of(in, v, st, "data: 'file'");
        const value *tv = ev_field(rec, "time"), *dv = ev_field(rec, "depth");
        if (!tv == !dv)
            ev_error(in, st, "data %s: name the index column: 'time' or "
                     "'depth'", name);
        o.by_depth = dv != NULL;
        snprintf(o.index, sizeof o.index, "%s", str_of(in, tv ? tv : dv, st, "data: the index"));
        /* depth_unit for a depth index; time_unit also, as before */
        const value *du = ev_field(rec, "depth_unit");
        if ((v = ev_field(rec, "time_unit")) && du)
            ev_error(in, ev_at(du, st), "data: give 'time_unit' or 'depth_unit', "
                     "not both");
        if (du && !o.by_depth)
            ev_error(in, ev_at(du, st), "data: 'depth_unit' is a depth index's "
                     "unit; a depth channel takes column(\"name\", scale = 1 m)");
        if (du) v = du;
        if (v)
            o.index_scale = ev_want_num(in, ev_at(v, st), v, o.by_depth ? DIM_FT : DIM_S,
                                        du ? "data: 'depth_unit'" : "data: 'time_unit'");
        if ((v = ev_field(rec, "skip"))) {
            double x = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "data: 'skip'");
            if (!(x >= 0 && x < 1e6 && x == floor(x)))
                ev_error(in, ev_at(v, st), "data: 'skip' is a whole number of lines");
            o.skip = (int)x;
        }
        if ((v = ev_field(rec, "sep"))) {
            char *s = str_of(in, v, st, "data: 'sep'");
            if (strlen(s) != 1 || !strchr(",;\t", s[0]))
                ev_error(in, ev_at(v, st), "data: 'sep' is \",\", \";\" or a tab");
            o.sep = s[0];
        }
        if ((v = ev_field(rec, "missing")))
            snprintf(o.missing, sizeof o.missing, "%s", str_of(in, v, st, "data: 'missing'"));
        if ((v = ev_field(rec, "step")))
            o.step = ev_want_num(in, ev_at(v, st), v, o.by_depth ? DIM_FT : DIM_S, "data: 'step'");
        if ((v = ev_field(rec, "gap")))
            o.max_gap = ev_want_num(in, ev_at(v, st), v, o.by_depth ? DIM_FT : DIM_S, "data: 'gap'");
        /* a drl field log writes a row's command after reading the row:
         * unless told, such a log (by its header) has its commands moved
         * a row later, to act where drl_replay assumes they do */
        o.commands = DRL_MEAS_CMD_AUTO;
        if ((v = ev_field(rec, "commands"))) {
            char *s = str_of(in, v, st, "data: 'commands'");
            int ci = -1;
            for (int i = 0; i < 3; i++)
                if (!strcmp(s, cmd_names[i])) ci = i;
            if (ci < 0)
                ev_error(in, ev_at(v, st), "data: 'commands' is \"auto\" (the "
                         "default), \"after_reading\" (written after the row's "
                         "readings, as a drl field log) or \"before_reading\" "
                         "(the readings respond to them, as drl's simulator)");
            o.commands = (drl_meas_cmd)ci;
        }
        if ((v = ev_field(rec, "repeats"))) {
            char *s = str_of(in, v, st, "data: 'repeats'");
            if (!o.by_depth)
                ev_error(in, ev_at(v, st), "data: 'repeats' is a depth index's "
                         "policy; time that repeats or goes back is an error");
            if (!strcmp(s, "deepest")) o.repeats = DRL_MEAS_REPEATS_DEEPEST;
            else if (!strcmp(s, "error")) o.repeats = DRL_MEAS_REPEATS_ERROR;
            else
                ev_error(in, ev_at(v, st), "data: 'repeats' is \"deepest\" (the "
                         "default: rows that add no footage are dropped) or "
                         "\"error\"");
        }
        if (!(v = ev_field(rec, "columns")) || v->k != V_REC || v->tkeys || v->n == 0)
            ev_error(in, v ? ev_at(v, st) : st, "data %s: 'columns' maps signals "
                     "to the log's columns, as in { feed: \"FeedP\", rpm: "
                     "column(\"RPM\", scale = 1) }", name);
        drl_err e;
        for (int i = 0; i < v->n; i++) {
            const value *c = &v->items[i];
            char sg[40];
            snprintf(sg, sizeof sg, "%.*s", v->klens[i], v->keys[i]);
            int col = map_signal(sg);
            char sug[48];
            if (col < 0)
                ev_error(in, ev_at(c, st), "data: no signal '%s' to map%s ("
                         MAP_LIST ")", sg,
                         ev_suggest(sug, sizeof sug, sg, (int)strlen(sg), map_names,
                                    (int)(sizeof map_names / sizeof *map_names)));
            const char *cn;
            double scale = 1, off = 0;
            if (c->k == V_STR) {
                cn = str_of(in, c, st, "data: a column");
            } else if (c->k == V_REC && ev_field(c, "column")) {
                cn = str_of(in, ev_field(c, "column"), st, "data: a column");
                /* scale carries the signal's unit per cell (a plain number:
                 * the signal's thesis unit); the offset the signal's unit */
                const value *sv = ev_field(c, "scale"), *ov = ev_field(c, "offset");
                if (sv) scale = map_value(in, sv, st, col, "column: 'scale'");
                if (ov) off = map_value(in, ov, st, col, "column: 'offset'");
            } else {
                ev_error(in, ev_at(c, st), "data: '%s' maps to a column name in "
                         "quotes or column(\"name\", scale, offset)", sg);
            }
            if (drl_meas_map(&o, cn, col, scale, off, &e))
                ev_error(in, ev_at(c, st), "%s", e.msg);
        }
        if (a->until) compile_where(in, a->until, &o, a->ev, a->ctx);
        /* check mode reads no file: a generated one does not exist yet */
        if (in->dry) {
            l->m.by_depth = o.by_depth; /* its steps are in ft; compare and explain pick their domain by it */
            if ((v = ev_field(rec, "hole"))) ev_want_num(in, ev_at(v, st), v, DIM_NONE, "data: 'hole'");
            if ((v = ev_field(rec, "surface"))) ev_want_num(in, ev_at(v, st), v, DIM_FT, "data: 'surface'");
            if ((v = ev_field(rec, "min_footage"))) ev_want_num(in, ev_at(v, st), v, DIM_FT, "data: 'min_footage'");
            return data_value(in, st, l, path, cmd_names[o.commands]);
        }
        drl_status stt = drl_meas_read(&l->m, path, &o, &e);
        if (stt) {
            in->status = stt == DRL_EIO ? DRL_SCRIPT_NOINPUT
                         : stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
            ev_error(in, st, "data %s: %s", name, e.msg);
        }
        int after = o.commands == DRL_MEAS_CMD_AFTER ||
                    (o.commands == DRL_MEAS_CMD_AUTO && l->m.field_log);
        const char *iu = o.by_depth ? "ft" : "s";
        char kept[160] = "", jit[64] = "", ign[48] = "";
        const drl_meas *lm = &l->m;
        if (lm->dropped_repeat || lm->dropped_where)
            snprintf(kept, sizeof kept, "; %zu kept, %zu dropped (%zu repeat or "
                     "go back up the depth, %zu by where)",
                     lm->rows - lm->dropped_repeat - lm->dropped_where,
                     lm->dropped_repeat + lm->dropped_where, lm->dropped_repeat,
                     lm->dropped_where);
        /* jitter under 0.05 % of the step is the rounding of the stamps */
        if (lm->jitter > 5e-4 * lm->row_step)
            snprintf(jit, sizeof jit, "; the log's median step %.4g %s, jitter "
                     "%.2g %s", lm->row_step, iu, lm->jitter, iu);
        if (lm->ignored_columns)
            snprintf(ign, sizeof ign, "; %d column%s ignored", lm->ignored_columns,
                     lm->ignored_columns == 1 ? "" : "s");
        ev_say(in, "data %s: %zu rows of %s, %zu samples every %g %s, %d channels, "
            "%zu cells missing%s%s%s%s%s", name, lm->rows, path, lm->n, lm->dx, iu,
            lm->nch, lm->missing, kept, jit, ign,
            lm->cmd_shift ? "; commands act from the next row" : "",
            !lm->cmd_shift ? ""
            : o.commands == DRL_MEAS_CMD_AUTO ? " (a drl field log: written after its readings)"
                                              : " (commands: \"after_reading\")");
        if ((v = ev_field(rec, "hole"))) {
            /* one hole's drilling stretch of a long log (Section 4.2):
             * holes run collar to collar, a cleaning pass is left out */
            double hn = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "data: 'hole'");
            double surf = 0.5, foot = 1.0;
            const value *w;
            if ((w = ev_field(rec, "surface"))) surf = ev_want_num(in, ev_at(w, st), w, DIM_FT, "data: 'surface'");
            if ((w = ev_field(rec, "min_footage"))) foot = ev_want_num(in, ev_at(w, st), w, DIM_FT, "data: 'min_footage'");
            drl_hole holes[256];
            int nh = 0;
            if (drl_meas_holes(&l->m, surf, foot, holes, 256, &nh, &e))
                ev_error(in, ev_at(v, st), "data %s: %s", name, e.msg);
            if (!(hn >= 1 && hn <= nh && hn == floor(hn)))
                ev_error(in, ev_at(v, st), "data %s: hole %g of %d in the log "
                         "(holes are numbered from 1)", name, hn, nh);
            const drl_hole *h = &holes[(int)hn - 1];
            size_t cnt = h->i1 - h->i0 + 1;
            for (int c = 0; c < l->m.nch; c++)
                memmove(l->m.v[c], l->m.v[c] + h->i0, cnt * sizeof(float));
            l->m.x0 += (double)h->i0 * l->m.dx;
            l->m.n = cnt;
            ev_say(in, "data %s: hole %d of %d, %.2f to %.2f ft, %zu samples from "
                "%g %s", name, (int)hn, nh, h->d0, h->d1, cnt, l->m.x0,
                o.by_depth ? "ft" : "s");
        }
        return data_value(in, st, l, path, cmd_names[after]);
    }
    return data_value(in, st, l, NULL, cmd_names[0]);
}

/* ------------------------------------------------------- reports */

/* adds a statement's JSON object to the report file; frees obj's text
 * before an error unwinds */
void ms_report_add(interp *in, const node *st, const char *kind, sbuf *obj)
{
    if (!in->o->json_path || in->dry || !in->o->json_kind ||
        strcmp(in->o->json_kind, kind))
        return;
    if (!in->reports) {
        in->reports = ar_alloc(&in->a, sizeof *in->reports);
        if (!in->reports) ev_oom(in, st);
    }
    sbuf *r = in->reports;
    sb_add(r, "%s{\"statement\": \"%s\", ", r->n ? ",\n" : "", kind);
    sb_add(r, "%s", obj->b ? obj->b + 1 : "}"); /* obj starts with '{' */
    in->nreports++;
    /* the file: one report is the top level, several a list */
    sbuf out = {0};
    if (in->nreports > 1) sb_add(&out, "{\"reports\": [\n%s]}\n", r->b);
    else sb_add(&out, "%s\n", r->b);
    int bad = out.bad || r->bad || sb_write(&out, in->o->json_path);
    sb_free(&out);
    if (bad) {
        sb_free(obj); /* the caller's text: the error unwinds past it */
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "%s: cannot write the JSON report '%s'", kind,
                 in->o->json_path);
    }
}

/* a channel's figure with the signal's unit */
static value sigv(double core, int col)
{
    return ev_num(core * un_col_scale(col), un_col_dim(col));
}

/* check mode: a placeholder record for every channel a log may have */
static value placeholder_channels(interp *in, const node *st, const char *const *keys,
                                  int nkeys)
{
    static const int outs[] = {C_FEED, C_RPM, C_PROT, C_RN, C_ROP, C_DEPTH};
    value r = ev_rec_new(in, st, 6);
    for (int i = 0; i < 6; i++) {
        value ch = ev_rec_new(in, st, nkeys);
        for (int k = 0; k < nkeys; k++)
            ev_rec_put(&ch, keys[k], k && !strcmp(keys[k], "fit")
                                      ? ev_num(NAN, DIM_NONE) : sigv(NAN, outs[i]), st);
        ev_rec_put(&r, drl_col_names[outs[i]], ch, st);
    }
    return r;
}

/* a compared channel: its line of the table and its JSON object; ins
 * names the inputs (NULL: their columns' names), sfx the figures' names
 * in the JSON ("_ln" for a log-space channel) */
static void fitstat_out(interp *in, sbuf *js, int *first, const char *label,
                        const char *key, const drl_fitstat *fs,
                        const char *const *ins, const char *sfx)
{
    char lags[200] = "";
    size_t L = 0;
    L += (size_t)snprintf(lags + L, sizeof lags - L, "acf %d", fs->nout_acf);
    for (int i = 0; i < fs->nout_acf && i < 6 && L < sizeof lags; i++)
        L += (size_t)snprintf(lags + L, sizeof lags - L, "%s%d", i ? "," : " (", fs->acf_out[i]);
    if (fs->nout_acf && L < sizeof lags)
        L += (size_t)snprintf(lags + L, sizeof lags - L, "%s)", fs->nout_acf > 6 ? ",..." : "");
    for (int j = 0; j < fs->ninputs && L < sizeof lags; j++)
        L += (size_t)snprintf(lags + L, sizeof lags - L, "; x %s %d",
                              ins ? ins[j] : drl_col_names[fs->input[j]], fs->nout_ccf[j]);
    char fit[16] = "-";
    if (isfinite(fs->fit)) snprintf(fit, sizeof fit, "%.2f", fs->fit);
    ev_say(in, "  %-8s %12.5g %8s %12.5g %12.5g %10.4g  %s", label,
        fs->rmse, fit, fs->bias, fs->maxerr, fs->noise, lags);
    char k[32];
    sb_add(js, "%s\"%s\": {", *first ? "" : ", ", key);
    if (*sfx) sb_add(js, "\"space\": \"ln\", \"n\": %zu, ", fs->n);
    snprintf(k, sizeof k, "rmse%s", sfx);
    sb_add(js, "\"%s\": ", k);
    *first = 0;
    js_num(js, fs->rmse);
    js_field(js, "fit", fs->fit);
    snprintf(k, sizeof k, "bias%s", sfx);
    js_field(js, k, fs->bias);
    snprintf(k, sizeof k, "max_error%s", sfx);
    js_field(js, k, fs->maxerr);
    snprintf(k, sizeof k, "noise%s", sfx);
    js_field(js, k, fs->noise);
    js_field(js, "band", fs->band);
    sb_add(js, ", \"acf_outside\": [");
    for (int i = 0; i < fs->nout_acf; i++) sb_add(js, "%s%d", i ? ", " : "", fs->acf_out[i]);
    sb_add(js, "], \"ccf_outside\": {");
    for (int j = 0; j < fs->ninputs; j++) {
        sb_add(js, "%s\"%s\": [", j ? ", " : "",
               ins ? ins[j] : drl_col_names[fs->input[j]]);
        for (int i = 0; i < fs->nout_ccf[j]; i++)
            sb_add(js, "%s%d", i ? ", " : "", fs->ccf_out[j][i]);
        sb_add(js, "]");
    }
    sb_add(js, "}}");
}

/* ------------------------------------------------------- window */

/* a compare's or explain's stretch of the log: 'window: time a .. b' or
 * 'depth a .. b', a view borrowing the log's series (drl_meas_window);
 * the log itself without one.  Check mode reads no log: the value's kind
 * only. */
typedef struct {
    int on, by_depth;
    double a, b;
} winspec;

static const drl_meas *window_of(interp *in, const node *st, const value *rec,
                                 const drl_meas *m, const char *kind,
                                 const char *name, drl_meas *view, winspec *w)
{
    memset(w, 0, sizeof *w);
    const value *v = ev_field(rec, "window");
    if (!v) return m;
    if (v->k == V_RANGE)
        ev_error(in, ev_at(v, st), "%s: a window needs 'depth' or 'time' in "
                 "front of its range, as in 'time 10 s .. 20 s'", kind);
    if (v->k != V_WINDOW)
        ev_error(in, ev_at(v, st), "%s: 'window' is a window such as 'time 10 s "
                 ".. 20 s' or 'depth 1 ft .. 2 ft'", kind);
    *w = (winspec){1, v->b, v->x, v->hi};
    if (in->dry) return m;
    drl_err e;
    if (drl_meas_window(m, v->b, v->x, v->hi, view, &e))
        ev_error(in, ev_at(v, st), "%s %s: %s", kind, name, e.msg);
    return view;
}

static void window_say(sbuf *s, const winspec *w)
{
    if (!w->on) return;
    const char *u = w->by_depth ? "ft" : "s";
    sb_add(s, " (window: %s ", w->by_depth ? "depth" : "time");
    sb_num(s, w->a);
    sb_add(s, " %s .. ", u);
    sb_num(s, w->b);
    sb_add(s, " %s)", u);
}

static void window_json(sbuf *js, const winspec *w)
{
    if (!w->on) return;
    sb_add(js, ", \"window\": {\"by\": \"%s\"", w->by_depth ? "depth" : "time");
    js_field(js, "from", w->a);
    js_field(js, "to", w->b);
    sb_add(js, "}");
}

/* 'initial' on compare and explain: the model's own unless given; by
 * depth there are no actuators to start */
static void initial_field(interp *in, const node *st, const value *rec,
                          int depth, const char *kind, modelspec *ms)
{
    const value *v = ev_field(rec, "initial");
    if (!v) return;
    char what[32];
    snprintf(what, sizeof what, "%s", kind);
    drl_meas_init i = initial_of(in, v, st, what);
    if (depth)
        ev_error(in, ev_at(v, st), "%s: 'initial' starts a replay's actuators; "
                 "by depth there are none (the log gives W and N)", kind);
    ms->initial = i;
}

/* ------------------------------------------------------- by depth */

/* what a depth-domain analysis read the log as, for its summary */
typedef struct {
    size_t n, usable;
    double top, bottom;
    int w_from_wob, prot_from_torque, have_prot;
    double lbf_per_psi, ftlbf_per_psi, c0, c1;
    int ignored;
} depthinfo;

/* compare's and explain's domain: 1 by depth, 0 by time; a depth-indexed
 * log is by depth, a time log by time unless told */
static int domain_of(interp *in, const node *st, const value *rec,
                     const drl_meas *m, const char *kind, const char *name)
{
    const value *v = ev_field(rec, "domain");
    if (!v) return m->by_depth;
    char *s = str_of(in, v, st, "'domain'");
    int d = !strcmp(s, "depth") ? 1 : !strcmp(s, "time") ? 0 : -1;
    if (d < 0)
        ev_error(in, ev_at(v, st), "%s: 'domain' is \"depth\" (the rock laws "
                 "at each depth, on the log's W and N) or \"time\" (the model "
                 "replayed on the log's commands)", kind);
    if (d == 0 && m->by_depth)
        ev_error(in, ev_at(v, st), "%s %s: a depth-indexed log has no time to "
                 "replay the model on: its domain is \"depth\"", kind, name);
    return d;
}

static depthinfo depth_info(const drl_depthlog *dl, const drl_model *md, int ignored)
{
    depthinfo di;
    memset(&di, 0, sizeof di);
    di.n = dl->n;
    di.usable = dl->usable;
    di.top = INFINITY;
    di.bottom = -INFINITY;
    for (size_t k = 0; k < dl->n; k++)
        if (drl_depth_usable(dl, k)) {
            if (dl->depth[k] < di.top) di.top = dl->depth[k];
            if (dl->depth[k] > di.bottom) di.bottom = dl->depth[k];
        }
    di.w_from_wob = dl->w_from_wob;
    di.prot_from_torque = dl->prot_from_torque;
    di.have_prot = dl->prot != NULL;
    di.lbf_per_psi = dl->lbf_per_psi;
    di.ftlbf_per_psi = dl->ftlbf_per_psi;
    di.c0 = md->drill.cfg.c0;
    di.c1 = md->drill.cfg.c1;
    di.ignored = ignored;
    return di;
}

/* the log as the model sees it by depth: where W and Prot came from and
 * the constants used */
static void depth_say(interp *in, const depthinfo *di)
{
    sbuf s = {0};
    if (di->w_from_wob) {
        sb_add(&s, "W = wob / ");
        sb_num(&s, di->lbf_per_psi);
        sb_add(&s, " lbf/psi");
    } else {
        sb_add(&s, "W = feed");
    }
    if (!di->have_prot) {
        sb_add(&s, "; no Prot (the log has neither prot nor torque)");
    } else {
        if (di->prot_from_torque) {
            sb_add(&s, "; Prot = torque / ");
            sb_num(&s, di->ftlbf_per_psi);
            sb_add(&s, " ft*lbf/psi");
        } else {
            sb_add(&s, "; Prot = prot");
        }
        sb_add(&s, ", against Pdist + c0 + c1 N, c0 = ");
        free_text(&s, DRL_FREE_C0, di->c0);
        sb_add(&s, ", c1 = ");
        free_text(&s, DRL_FREE_C1, di->c1);
    }
    ev_say(in, "  %s", s.b ? s.b : "");
    sb_free(&s);
    if (di->ignored)
        ev_say(in, "  %d of the model's effects mean nothing by depth (a delay, "
            "slew limit, deadband, lag or droop): left out", di->ignored);
}

static void depth_json(sbuf *js, const depthinfo *di)
{
    sb_add(js, ", \"domain\": \"depth\", \"usable\": %zu", di->usable);
    js_field(js, "top", di->top);
    js_field(js, "bottom", di->bottom);
    sb_add(js, ", \"w_from\": \"%s\"", di->w_from_wob ? "wob" : "feed");
    js_field(js, "lbf_per_psi", di->w_from_wob ? di->lbf_per_psi : NAN);
    sb_add(js, ", \"prot_from\": %s", !di->have_prot ? "null"
           : di->prot_from_torque ? "\"torque\"" : "\"prot\"");
    js_field(js, "ftlbf_per_psi", di->prot_from_torque ? di->ftlbf_per_psi : NAN);
    js_field(js, "c0", di->c0);
    js_field(js, "c1", di->c1);
    sb_add(js, ", \"ignored_effects\": %d", di->ignored);
}

/* check mode: the channels a depth-domain analysis may report; rop's and
 * rn's figures are of ln y, plain numbers */
static value placeholder_depth(interp *in, const node *st, const char *const *lnkeys,
                               const char *const *keys, int nkeys)
{
    static const int outs[] = {C_ROP, C_RN, C_PROT};
    value r = ev_rec_new(in, st, 3);
    for (int i = 0; i < 3; i++) {
        value ch = ev_rec_new(in, st, nkeys);
        for (int k = 0; k < nkeys; k++) {
            const char *key = outs[i] == C_PROT ? keys[k] : lnkeys[k];
            int plain = outs[i] != C_PROT || !strcmp(key, "fit") || !strcmp(key, "n");
            ev_rec_put(&ch, key, plain ? ev_num(NAN, DIM_NONE) : sigv(NAN, C_PROT), st);
        }
        ev_rec_put(&r, drl_col_names[outs[i]], ch, st);
    }
    return r;
}

/* the log by depth with the model's drill constants; md is freed on an
 * error */
static void depth_inputs(interp *in, const node *st, const char *kind,
                         const char *name, drl_model *md, const drl_meas *m,
                         drl_depthlog *dl)
{
    drl_err e;
    drl_status stt = drl_depth_inputs(dl, m, &md->drill.cfg, &e);
    if (!stt) return;
    free(md);
    in->status = stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
    ev_error(in, st, "%s %s: %s", kind, name, e.msg);
}

static value compare_depth(interp *in, const node *st, const char *name,
                           const modelspec *ms, const drl_meas *m,
                           const winspec *win)
{
    static const char *const lnkeys[] = {"rmse_ln", "fit", "bias_ln",
                                         "max_error_ln", "noise_ln", "n"};
    static const char *const keys[] = {"rmse", "fit", "bias", "max_error",
                                       "noise", "n"};
    if (in->dry) return placeholder_depth(in, st, lnkeys, keys, 6);
    drl_model *md = model_build(in, st, ms);
    drl_depthlog dl;
    depth_inputs(in, st, "compare", name, md, m, &dl);
    drl_depth_cmp cr;
    drl_err e;
    drl_status stt = drl_depth_compare(md, &dl, &cr, &e);
    depthinfo di = depth_info(&dl, md, stt ? 0 : cr.ignored);
    drl_depth_free(&dl);
    free(md);
    if (stt) {
        in->status = stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
        ev_error(in, st, "compare %s: %s", name, e.msg);
    }
    work(in, "compare", name, (double)m->n, (double)m->n, "samples");
    ev_say(in, "compare %s: %zu samples by depth, %g to %g ft (%zu usable: W, N "
        "and R above zero), the rock laws at each depth on the log's W and N",
        name, di.n, di.top, di.bottom, di.usable);
    depth_say(in, &di);
    ev_say(in, "  %-8s %12s %8s %12s %12s %10s  %s", "channel", "rmse", "fit %",
        "bias", "max error", "noise", "resid: lags outside the 99 % band");
    sbuf js = {0};
    sb_add(&js, "{\"name\": ");
    js_str(&js, name);
    sb_add(&js, ", \"samples\": %zu", m->n);
    window_json(&js, win);
    depth_json(&js, &di);
    sb_add(&js, ", \"channels\": {");
    value r = ev_rec_new(in, st, cr.nch);
    static const char *const ins[2] = {"W", "N"};
    int first = 1;
    for (int i = 0; i < cr.nch; i++) {
        const drl_fitstat *fs = &cr.st[i];
        int c = cr.channel[i], ln = cr.ln[i];
        char label[16];
        snprintf(label, sizeof label, "%s%s", ln ? "ln " : "", drl_col_names[c]);
        fitstat_out(in, &js, &first, label, drl_col_names[c], fs, ins, ln ? "_ln" : "");
        const char *const *k = ln ? lnkeys : keys;
        value ch = ev_rec_new(in, st, 6);
        double fig[6] = {fs->rmse, fs->fit, fs->bias, fs->maxerr, fs->noise,
                         (double)fs->n};
        for (int j = 0; j < 6; j++)
            ev_rec_put(&ch, k[j], ln || j == 1 || j == 5 ? ev_num(fig[j], DIM_NONE)
                                                         : sigv(fig[j], c), st);
        ev_rec_put(&r, drl_col_names[c], ch, st);
    }
    sb_add(&js, "}}");
    ms_report_add(in, st, "compare", &js);
    sb_free(&js);
    return r;
}

/* ------------------------------------------------------- compare */

static value compare_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    if (!ev_field(rec, "model") || !ev_field(rec, "data"))
        ev_error(in, st, "compare %s: needs 'model' and 'data'", name);
    const modelspec *ms = ev_want_obj(in, ev_at(ev_field(rec, "model"), st), ev_field(rec, "model"),
                                      O_MODEL, "compare: 'model'");
    const drl_meas *m = data_of(in, ev_field(rec, "data"), st, "compare: 'data'");
    static const int outs[] = {C_FEED, C_RPM, C_PROT, C_RN, C_ROP, C_DEPTH};
    int ins[2] = {ms->mode == DRL_REPLAY_COMMANDS ? C_FEED_CMD : C_FEED,
                  ms->mode == DRL_REPLAY_COMMANDS ? C_RPM_CMD : C_RPM};
    int depth = domain_of(in, st, rec, m, "compare", name);
    modelspec *msw = ar_alloc(&in->a, sizeof *msw);
    if (!msw) ev_oom(in, st);
    *msw = *ms;
    initial_field(in, st, rec, depth, "compare", msw);
    ms = msw;
    drl_meas view;
    winspec win;
    m = window_of(in, st, rec, m, "compare", name, &view, &win);
    if (depth) return compare_depth(in, st, name, ms, m, &win);
    static const char *const keys[] = {"rmse", "fit", "bias", "max_error", "noise"};
    if (in->dry) return placeholder_channels(in, st, keys, 5);
    value r = ev_rec_new(in, st, 6);
    drl_model *md = model_build(in, st, ms);
    workctx wc = {in, "compare", name, 1};
    md->progress = replay_progress;
    md->progress_ctx = &wc;
    float *out[DRL_NCOLS] = {0};
    int ok = 1;
    for (int i = 0; i < 6; i++) {
        int c = outs[i];
        if (!drl_meas_series(m, c) || c == ins[0] || c == ins[1]) continue;
        if (c == C_DEPTH && drl_meas_series(m, C_DEPTH)) continue; /* an input */
        out[c] = malloc(m->n * sizeof(float));
        if (!out[c]) ok = 0;
    }
    drl_err e;
    drl_status stt = ok ? drl_replay(md, m, out, &e)
                        : drl_err_set(&e, DRL_ENOMEM, "out of memory");
    free(md);
    if (stt) {
        for (int c = 0; c < DRL_NCOLS; c++) free(out[c]);
        stop_if_interrupted(in, st, "compare", name, stt);
        in->status = stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
        ev_error(in, st, "compare %s: %s", name, e.msg);
    }
    work(in, "compare", name, (double)m->n, (double)m->n, "samples");
    const float *us[2] = {drl_meas_series(m, ins[0]), drl_meas_series(m, ins[1])};
    sbuf js = {0}, ws = {0};
    sb_add(&js, "{\"name\": ");
    js_str(&js, name);
    sb_add(&js, ", \"samples\": %zu", m->n);
    window_json(&js, &win);
    sb_add(&js, ", \"initial\": \"%s\", \"channels\": {", init_names[ms->initial]);
    window_say(&ws, &win);
    ev_say(in, "compare %s: %zu samples every %g s%s, the model replayed on the "
        "measured %s", name, m->n, m->dx, ws.b ? ws.b : "",
        ms->mode == DRL_REPLAY_COMMANDS ? "commands" : "feed and rpm");
    sb_free(&ws);
    ev_say(in, "  %-8s %12s %8s %12s %12s %10s  %s", "channel", "rmse", "fit %",
        "bias", "max error", "noise", "resid: lags outside the 99 % band");
    int first = 1;
    for (int c = 0; c < DRL_NCOLS; c++) {
        if (!out[c]) continue;
        drl_fitstat fs;
        if (drl_compare(m, c, out[c], ins, 2, us, &fs, &e)) {
            for (int k = 0; k < DRL_NCOLS; k++) free(out[k]);
            sb_free(&js);
            ev_error(in, st, "compare %s: %s", name, e.msg);
        }
        fitstat_out(in, &js, &first, drl_col_names[c], drl_col_names[c], &fs,
                    NULL, "");
        value ch = ev_rec_new(in, st, 5);
        ev_rec_put(&ch, "rmse", sigv(fs.rmse, c), st);
        ev_rec_put(&ch, "fit", ev_num(fs.fit, DIM_NONE), st);
        ev_rec_put(&ch, "bias", sigv(fs.bias, c), st);
        ev_rec_put(&ch, "max_error", sigv(fs.maxerr, c), st);
        ev_rec_put(&ch, "noise", sigv(fs.noise, c), st);
        ev_rec_put(&r, drl_col_names[c], ch, st);
    }
    sb_add(&js, "}}");
    for (int c = 0; c < DRL_NCOLS; c++) free(out[c]);
    ms_report_add(in, st, "compare", &js);
    sb_free(&js);
    return r;
}

/* a statement's .drl text: printed, and written to --out DIR/name.drl;
 * on a write error the texts are freed before the error unwinds */
static void put_snippet(interp *in, const node *st, const char *kind,
                        const char *name, sbuf *snip, sbuf *js, sbuf *more)
{
    ev_say_lines(in, snip->b);
    if (!in->o->out_dir) return;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.drl", in->o->out_dir, name);
    if (sb_write(snip, path)) {
        sb_free(snip);
        sb_free(js);
        if (more) sb_free(more);
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "%s %s: cannot write '%s'", kind, name, path);
    }
    ev_say(in, "%s %s: wrote %s", kind, name, path);
}

/* ------------------------------------------------------- identify */

static void tf_drl(sbuf *s, const char *name, const drl_ident_fit *f, double ts)
{
    if (f->order == 1) {
        sb_add(s, "tf %s = lag1(gain = ", name);
        sb_num(s, f->p[0]);
        sb_add(s, ", tau = ");
        sb_num(s, f->p[2]);
        sb_add(s, " s, delay = ");
        sb_num(s, f->p[1]);
        sb_add(s, " s, ts = ");
        sb_num(s, ts);
        sb_add(s, " s)\n");
    } else {
        sb_add(s, "tf %s = ztf(num = [", name);
        for (int i = 0; i < f->tf.nb; i++) {
            if (i) sb_add(s, ", ");
            sb_num(s, f->tf.b[i]);
        }
        sb_add(s, "], den = [");
        for (int i = 0; i < f->tf.na; i++) {
            if (i) sb_add(s, ", ");
            sb_num(s, f->tf.a[i]);
        }
        sb_add(s, "], ts = ");
        sb_num(s, ts);
        sb_add(s, " s, delay = %d)  # two modes: gain ", f->tf.delay);
        sb_num(s, f->p[0]);
        sb_add(s, ", tau ");
        sb_num(s, f->p[2]);
        sb_add(s, " s and ");
        sb_num(s, f->p[3]);
        sb_add(s, " s, slow share ");
        sb_num(s, f->p[4]);
        sb_add(s, "\n");
    }
}

static value identify_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    const value *v;
    if (!ev_field(rec, "data")) ev_error(in, st, "identify %s: needs 'data'", name);
    const drl_meas *m = data_of(in, ev_field(rec, "data"), st, "identify: 'data'");
    int ui = C_FEED_CMD, yo = C_FEED;
    if ((v = ev_field(rec, "input"))) ui = signal_of(in, v, st, "identify: 'input'");
    if ((v = ev_field(rec, "output"))) yo = signal_of(in, v, st, "identify: 'output'");
    drl_ident_opts o;
    drl_ident_default(&o);
    if ((v = ev_field(rec, "order"))) {
        double x = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "identify: 'order'");
        if (x != 0 && x != 1 && x != 2)
            ev_error(in, ev_at(v, st), "identify: 'order' is 1, 2 or 0 (chosen by BIC)");
        o.order = (int)x;
    }
    if ((v = ev_field(rec, "delay"))) {
        if (v->k != V_BOOL) ev_error(in, ev_at(v, st), "identify: 'delay' is true or false");
        o.with_delay = v->b;
    }
    if ((v = ev_field(rec, "ts"))) {
        o.ts = ev_want_num(in, ev_at(v, st), v, DIM_S, "identify: 'ts'");
        if (!(o.ts > 0) || !isfinite(o.ts))
            ev_error(in, ev_at(v, st), "identify: 'ts' must be positive");
    }
    if ((v = ev_field(rec, "min_hold"))) {
        o.min_hold = ev_want_num(in, ev_at(v, st), v, DIM_S, "identify: 'min_hold'");
        if (!(o.min_hold >= 0) || !isfinite(o.min_hold))
            ev_error(in, ev_at(v, st), "identify: 'min_hold' must be zero or more");
    }
    value r = ev_rec_new(in, st, 2);
    if (in->dry) {
        static const char *const dn[2] = {"up", "down"};
        for (int d = 0; d < 2; d++) {
            value x = ev_rec_new(in, st, 4);
            ev_rec_put(&x, "tr", ev_num(NAN, DIM_S), st);
            ev_rec_put(&x, "ts", ev_num(NAN, DIM_S), st);
            ev_rec_put(&x, "gain", ev_num(NAN, DIM_NONE), st);
            ev_rec_put(&x, "bw3db", ev_num(NAN, DIM_HZ), st);
            ev_rec_put(&r, dn[d], x, st);
        }
        return r;
    }
    if (m->by_depth)
        ev_error(in, st, "identify %s: a step test is indexed by time, not "
                 "depth", name);
    const float *u = drl_meas_series(m, ui), *y = drl_meas_series(m, yo);
    if (!u || !y)
        ev_error(in, st, "identify %s: the log has no '%s' channel", name,
                 drl_col_names[u ? yo : ui]);
    drl_ident_result res;
    drl_err e;
    /* one fit of both directions, under a second on logs of hours: its
     * start and end, and Ctrl-C heard as it ends */
    work(in, "identify", name, 0, 1, "fits");
    drl_status ist = drl_identify(u, y, m->n, m->dx, &o, &res, &e);
    stop_if_interrupted(in, st, "identify", name, DRL_OK);
    if (ist) ev_error(in, st, "identify %s: %s", name, e.msg);
    work(in, "identify", name, 1, 1, "fits");
    double ts = o.ts > 0 ? o.ts : m->dx;
    ev_say(in, "identify %s: %s from %s, %d steps used (%d too short, %d slew-limited)",
        name, drl_col_names[yo], drl_col_names[ui],
        res.up.steps + res.down.steps, res.dropped_short, res.dropped_slew);
    ev_say(in, "  %-10s %5s %5s %8s %8s %8s %9s %9s", "", "order", "steps", "tr s",
        "ts s", "gain", "-3 dB Hz", "rmse");
    sbuf js = {0}, snip = {0};
    sb_add(&js, "{\"name\": ");
    js_str(&js, name);
    sb_add(&js, ", \"input\": \"%s\", \"output\": \"%s\"", drl_col_names[ui], drl_col_names[yo]);
    sb_add(&snip, "# %s: identified by drl from %s (%s from %s)\n", name,
           st->f->name, drl_col_names[yo], drl_col_names[ui]);
    static const char *const dir[2] = {"up", "down"};
    for (int d = 0; d < 2; d++) {
        const drl_ident_fit *fit = d ? &res.down : &res.up;
        if (!(d ? res.have_down : res.have_up)) continue;
        ev_say(in, "  %-10s %5d %5d %8.3f %8.3f %8.4f %9.4f %9.4g",
            d ? "decreases" : "increases", fit->order, fit->steps, fit->si.rise,
            fit->si.settle, fit->si.dcgain, fit->si.bw3db, fit->rmse);
        sb_add(&js, ", \"%s\": {\"order\": %d, \"steps\": %d, \"tr\": ", dir[d],
               fit->order, fit->steps);
        js_num(&js, fit->si.rise);
        js_field(&js, "ts", fit->si.settle);
        js_field(&js, "gain", fit->si.dcgain);
        js_field(&js, "bw3db", fit->si.bw3db);
        js_field(&js, "rmse", fit->rmse);
        sb_add(&js, "}");
        char tn[128];
        snprintf(tn, sizeof tn, "%s_%s", name, dir[d]);
        tf_drl(&snip, tn, fit, ts);
        value x = ev_rec_new(in, st, 4);
        ev_rec_put(&x, "tr", ev_num(fit->si.rise, DIM_S), st);
        ev_rec_put(&x, "ts", ev_num(fit->si.settle, DIM_S), st);
        ev_rec_put(&x, "gain", ev_num(fit->si.dcgain, DIM_NONE), st);
        ev_rec_put(&x, "bw3db", ev_num(fit->si.bw3db, DIM_HZ), st);
        ev_rec_put(&r, dir[d], x, st);
    }
    if (res.have_up && res.have_down)
        sb_add(&snip, "actuator %s = switched { up: %s_up, down: %s_down }\n", name,
               name, name);
    sb_add(&js, ", \"snippet\": ");
    js_str(&js, snip.b ? snip.b : "");
    sb_add(&js, "}");
    put_snippet(in, st, "identify", name, &snip, &js, NULL);
    sb_free(&snip);
    ms_report_add(in, st, "identify", &js);
    sb_free(&js);
    return r;
}

/* ------------------------------------------------------- explain */

/* a signal's unit as the report writes its values (the core's units) */
static const char *col_unit(int c)
{
    switch (c) {
    case C_FEED:
    case C_FEED_CMD:
    case C_PROT: return " psi";
    case C_RPM:
    case C_RPM_CMD: return " rpm";
    case C_ROP: return " ft/hr";
    case C_RN: return " in/rev";
    case C_DEPTH: return " ft";
    default: return "";
    }
}

/* an effect's parameter i's unit, as fx_text writes it */
static const char *fx_unit(int kind, int c, int i)
{
    switch (kind) {
    case DRL_FX_OFFSET:
    case DRL_FX_DEADBAND: return col_unit(c);
    case DRL_FX_DELAY:
    case DRL_FX_CMD_DELAY:
    case DRL_FX_ASYM_LAG: return " s";
    case DRL_FX_SLEW: return c == C_FEED ? " psi/s" : " rpm/s";
    case DRL_FX_DROOP: return " rpm/psi";
    case DRL_FX_WEAR: return " ft^-1";
    case DRL_FX_ROCK_BAND: return i < 2 ? " ft" : "";
    default: return "";
    }
}

static void fx_text(sbuf *s, const drl_fx *fx)
{
    sb_add(s, "effect(\"%s\", \"%s\"", drl_fx_name(fx->kind), drl_col_names[fx->channel]);
    for (int i = 0; i < drl_fx_nparams(fx->kind); i++) {
        sb_add(s, ", %s = ", drl_fx_param(fx->kind, i));
        sb_num(s, fx->p[i]);
        sb_add(s, "%s", fx_unit(fx->kind, fx->channel, i));
    }
    sb_add(s, ")");
}

/* an effect's parameter in the language's units, as fx_text writes it */
static value fx_num(int kind, int col, int i, double x)
{
    switch (kind) {
    case DRL_FX_OFFSET:
    case DRL_FX_DEADBAND: return sigv(x, col);
    case DRL_FX_DELAY:
    case DRL_FX_CMD_DELAY:
    case DRL_FX_ASYM_LAG: return ev_num(x, DIM_S);
    case DRL_FX_SLEW:
        return ev_num(x * un_col_scale(col), dim_div(un_col_dim(col), DIM_S));
    case DRL_FX_DROOP: return ev_num(x / 60.0, DIM_RPMPSI);
    case DRL_FX_WEAR: return ev_num(x, dim_pow(DIM_FT, -1));
    case DRL_FX_ROCK_BAND: return ev_num(x, i < 2 ? DIM_FT : DIM_NONE);
    default: return ev_num(x, DIM_NONE);
    }
}

/* a model parameter in the language's units (free_value's inverse) */
static value free_num(int id, double x)
{
    switch (id) {
    case DRL_FREE_C0: return ev_num(x, DIM_PSI);
    case DRL_FREE_C1: return ev_num(x * 60.0, dim_div(DIM_PSI, DIM_RPM));
    case DRL_FREE_DROOP: return ev_num(x / 60.0, DIM_RPMPSI);
    default: return ev_num(x, DIM_NONE);
    }
}

/* a string value, copied into the arena */
static value strv(interp *in, const node *st, const char *t)
{
    char *c = ar_strndup(&in->a, t, strlen(t));
    if (!c) ev_oom(in, st);
    return ev_str(c, strlen(c));
}

/* an interval worth reporting: finite and not empty; else NaN, NaN */
static void iv_clean(double *lo, double *hi)
{
    if (!(isfinite(*lo) && isfinite(*hi) && *hi > *lo)) *lo = *hi = NAN;
}

/* the 95 % interval of finding i's parameter j: an effect's from lo/hi
 * (by its index in fx[]), a refit's (and any the core gives only there)
 * from par[] */
static void find_iv(const drl_explain_result *r, int i, int j, double *lo,
                    double *hi)
{
    *lo = *hi = NAN;
    int k = r->find_fx[i];
    if (!r->find[i].refit && k >= 0 && k < r->nfx && j < DRL_FX_MAXP) {
        *lo = r->lo[k][j];
        *hi = r->hi[k][j];
        iv_clean(lo, hi);
    }
    for (int q = 0; q < r->npar && q < DRL_EXPLAIN_MAXPAR && isnan(*lo); q++)
        if (r->par[q].f == i && r->par[q].j == j) {
            *lo = r->par[q].lo;
            *hi = r->par[q].hi;
            iv_clean(lo, hi);
        }
}

/* a refit in a sentence: "feed tau", "rotary gain", "c0" */
static const char *refit_label(int id)
{
    switch (id) {
    case DRL_FREE_FEED_GAIN: return "feed gain";
    case DRL_FREE_ROT_GAIN: return "rotary gain";
    case DRL_FREE_FEED_TAU: return "feed tau";
    case DRL_FREE_ROT_TAU: return "rotary tau";
    case DRL_FREE_ROCK: return "rock factor";
    default: return drl_free_name(id) ? drl_free_name(id) : "?";
    }
}

static int refit_is_tau(int id)
{
    return id == DRL_FREE_FEED_TAU || id == DRL_FREE_ROT_TAU;
}

/* a factor on the declared model rather than a value of its own */
static int refit_is_factor(int id)
{
    return id == DRL_FREE_FEED_GAIN || id == DRL_FREE_ROT_GAIN ||
           refit_is_tau(id) || id == DRL_FREE_ROCK;
}

/* a model parameter as a report reads it: 4 digits and its unit */
static void free_short(sbuf *s, int id, double v)
{
    sb_add(s, "%.4g%s", v, id == DRL_FREE_C0 ? " psi" : id == DRL_FREE_C1 ? " psi/rpm"
                             : id == DRL_FREE_DROOP ? " rpm/psi" : "");
}

/* an actuator's time constants at a time factor f: "0.9 s", or "0.9 s
 * up, 1.2 s down" when its two models differ; tau0 per unit factor */
static void tau_short(sbuf *s, const double tau0[2], double f)
{
    double u = tau0[0] * f, d = tau0[1] * f;
    if (isfinite(d) && fabs(d - u) > 0.01 * fabs(u))
        sb_add(s, "%.3g s up, %.3g s down", u, d);
    else
        sb_add(s, "%.3g s", u);
}

/* "feed tau 0.9 s -> 1 s (x1.11, 95 %: 1.1 .. 1.12)", "c0 325 psi ->
 * 410 psi (95 %: 400 psi .. 420 psi)"; a factor's interval as a factor
 * on the declared value */
static void refit_text(sbuf *s, const drl_finding *f, double lo, double hi,
                       const double tau0[2][2])
{
    int id = f->param, a = id == DRL_FREE_ROT_TAU;
    sb_add(s, "%s ", refit_label(id));
    if (refit_is_tau(id) && isfinite(tau0[a][0])) {
        tau_short(s, tau0[a], f->declared);
        sb_add(s, " -> ");
        tau_short(s, tau0[a], f->fitted);
    } else {
        free_short(s, id, f->declared);
        sb_add(s, " -> ");
        free_short(s, id, f->fitted);
    }
    int iv = !isnan(lo);
    /* a time scale reads in s, so its factor is shown; a gain's value is
     * its factor unless the model declared another */
    if (refit_is_factor(id) && f->declared > 0 &&
        (refit_is_tau(id) || f->declared != 1)) {
        sb_add(s, " (x%.3g", f->fitted / f->declared);
        if (iv) sb_add(s, ", 95 %%: %.3g .. %.3g", lo / f->declared, hi / f->declared);
        sb_add(s, ")");
    } else if (iv) {
        sb_add(s, " (95 %%: ");
        free_short(s, id, lo);
        sb_add(s, " .. ");
        free_short(s, id, hi);
        sb_add(s, ")");
    }
}

/* a finding in a sentence: "offset on prot", "the model's feed tau" */
static void finding_short(sbuf *s, const drl_finding *f)
{
    if (f->refit) sb_add(s, "the model's %s", refit_label(f->param));
    else sb_add(s, "%s on %s", drl_fx_name(f->fx.kind), drl_col_names[f->fx.channel]);
}

/* a finding's short name: "gain on rpm" or "model off: feed_tau" (why.found) */
static void finding_name(char *b, size_t n, const drl_finding *f)
{
    if (f->refit)
        snprintf(b, n, "model off: %s", drl_free_name(f->param) ? drl_free_name(f->param) : "?");
    else
        snprintf(b, n, "%s on %s", drl_fx_name(f->fx.kind), drl_col_names[f->fx.channel]);
}

/* a finding with its values, for "not identifiable": "offset on prot
 * (b = 85 psi)", "the model's c0 (410 psi)" */
static void finding_say(sbuf *s, const drl_finding *f, const double tau0[2][2])
{
    if (f->refit) {
        sb_add(s, "the model's %s (", refit_label(f->param));
        if (refit_is_tau(f->param) && isfinite(tau0[f->param == DRL_FREE_ROT_TAU][0]))
            tau_short(s, tau0[f->param == DRL_FREE_ROT_TAU], f->fitted);
        else if (refit_is_factor(f->param) && f->declared > 0)
            sb_add(s, "x%.3g", f->fitted / f->declared);
        else
            free_short(s, f->param, f->fitted);
        sb_add(s, ")");
        return;
    }
    const drl_fx *x = &f->fx;
    sb_add(s, "%s on %s (", drl_fx_name(x->kind), drl_col_names[x->channel]);
    for (int i = 0; i < drl_fx_nparams(x->kind); i++)
        sb_add(s, "%s%s = %.4g%s", i ? ", " : "", drl_fx_param(x->kind, i), x->p[i],
               fx_unit(x->kind, x->channel, i));
    sb_add(s, ")");
}

/* a fitted parameter's name: "gain_rpm.g" (as why.effects names it),
 * "feed_tau" */
static void par_name(char *b, size_t n, const drl_explain_result *r,
                     const drl_explain_par *p)
{
    if (p->f >= 0 && p->f < r->nfind) {
        const drl_finding *f = &r->find[p->f];
        if (f->refit)
            snprintf(b, n, "%s", drl_free_name(f->param) ? drl_free_name(f->param) : "?");
        else
            snprintf(b, n, "%s_%s.%s", drl_fx_name(f->fx.kind),
                     drl_col_names[f->fx.channel],
                     drl_fx_param(f->fx.kind, p->j) ? drl_fx_param(f->fx.kind, p->j) : "?");
    } else if (p->f < 0 && p->j >= 0 && p->j < r->nfree) {
        snprintf(b, n, "%s", drl_free_name(r->free_id[p->j]));
    } else {
        snprintf(b, n, "?");
    }
}

/* one finding as JSON: an effect (name, channel, params, lo, hi) or a
 * refit (parameter, declared, fitted, lo, hi, and a time scale's time
 * constants in s); i its index in find[], -1 for an alternative */
static void finding_json(sbuf *js, const drl_explain_result *r, const drl_finding *f,
                         int i, const double tau0[2][2])
{
    if (f->refit) {
        int id = f->param;
        sb_add(js, "{\"kind\": \"refit\", \"parameter\": ");
        js_str(js, drl_free_name(id) ? drl_free_name(id) : "?");
        js_field(js, "declared", f->declared);
        js_field(js, "fitted", f->fitted);
        double lo = NAN, hi = NAN;
        if (i >= 0) find_iv(r, i, 0, &lo, &hi);
        js_field(js, "lo", lo);
        js_field(js, "hi", hi);
        if (refit_is_tau(id)) {
            const double *t = tau0[id == DRL_FREE_ROT_TAU];
            js_field(js, "tau_declared", t[0] * f->declared);
            js_field(js, "tau_fitted", t[0] * f->fitted);
            js_field(js, "tau_down_declared", t[1] * f->declared);
            js_field(js, "tau_down_fitted", t[1] * f->fitted);
        }
    } else {
        const drl_fx *x = &f->fx;
        int np = drl_fx_nparams(x->kind);
        sb_add(js, "{\"kind\": \"effect\", \"name\": \"%s\", \"channel\": \"%s\"",
               drl_fx_name(x->kind), drl_col_names[x->channel]);
        double lo[DRL_FX_MAXP], hi[DRL_FX_MAXP];
        for (int p = 0; p < np; p++) {
            lo[p] = hi[p] = NAN;
            if (i >= 0) find_iv(r, i, p, &lo[p], &hi[p]);
        }
        static const char *const part[3] = {"params", "lo", "hi"};
        for (int q = 0; q < 3; q++) {
            sb_add(js, ", \"%s\": {", part[q]);
            for (int p = 0; p < np; p++) {
                sb_add(js, "%s\"%s\": ", p ? ", " : "", drl_fx_param(x->kind, p));
                js_num(js, q == 0 ? x->p[p] : q == 1 ? lo[p] : hi[p]);
            }
            sb_add(js, "}");
        }
    }
    if (i >= 0) {
        js_field(js, "delta_bic", r->find_dbic[i]);
        if (r->has_alt[i]) {
            sb_add(js, ", \"not_identifiable_with\": ");
            finding_json(js, r, &r->alt[i], -1, tau0);
            js_field(js, "delta_bic_between", r->alt_dbic[i]);
        }
    }
    sb_add(js, "}");
}

/* explain's effects by kind and channel (why.effects.slew_limit_feed.up):
 * every pair an effect can take, found or not, its parameters NaN (no
 * value, as in check mode) when not, so that a script may judge a value
 * it expects; each parameter's 95 % interval beside it (g_lo, g_hi) */
static value fx_found(interp *in, const node *st, const drl_explain_result *res)
{
    int nfx = res ? res->nfx : 0;
    int n = 0;
    for (int k = 0; k < DRL_NFX; k++)
        for (int c = 0; c < DRL_NCOLS; c++) n += drl_fx_applies(k, c);
    value r = ev_rec_new(in, st, n);
    for (int k = 0; k < DRL_NFX; k++)
        for (int c = 0; c < DRL_NCOLS; c++) {
            if (!drl_fx_applies(k, c)) continue;
            int fi = -1;
            for (int i = 0; i < nfx; i++)
                if ((int)res->fx[i].kind == k && res->fx[i].channel == c) fi = i;
            const drl_fx *f = fi >= 0 ? &res->fx[fi] : NULL;
            value e = ev_rec_new(in, st, 3 * drl_fx_nparams(k) + 1);
            ev_rec_put(&e, "found", ev_bool(f != NULL), st);
            for (int i = 0; i < drl_fx_nparams(k); i++) {
                double lo = f ? res->lo[fi][i] : NAN, hi = f ? res->hi[fi][i] : NAN;
                iv_clean(&lo, &hi);
                ev_rec_put(&e, drl_fx_param(k, i), fx_num(k, c, i, f ? f->p[i] : NAN), st);
                char kl[40], kh[40];
                snprintf(kl, sizeof kl, "%s_lo", drl_fx_param(k, i));
                snprintf(kh, sizeof kh, "%s_hi", drl_fx_param(k, i));
                char *cl = ar_strndup(&in->a, kl, strlen(kl));
                char *ch = ar_strndup(&in->a, kh, strlen(kh));
                if (!cl || !ch) ev_oom(in, st);
                ev_rec_put(&e, cl, fx_num(k, c, i, lo), st);
                ev_rec_put(&e, ch, fx_num(k, c, i, hi), st);
            }
            char key[48];
            snprintf(key, sizeof key, "%s_%s", drl_fx_name(k), drl_col_names[c]);
            char *kc = ar_strndup(&in->a, key, strlen(key));
            if (!kc) ev_oom(in, st);
            ev_rec_put(&r, kc, e, st);
        }
    return r;
}

/* the refits by parameter (why.refits.feed_tau): found, declared and
 * fitted values in their units, the fitted one's 95 % interval; every
 * parameter, NaN where not refitted */
static value refits_found(interp *in, const node *st, const drl_explain_result *res)
{
    value r = ev_rec_new(in, st, DRL_NFREE);
    for (int id = 0; id < DRL_NFREE; id++) {
        int fi = -1;
        for (int i = 0; res && i < res->nfind; i++)
            if (res->find[i].refit && res->find[i].param == id) fi = i;
        double d = NAN, f = NAN, lo = NAN, hi = NAN;
        if (fi >= 0) {
            d = res->find[fi].declared;
            f = res->find[fi].fitted;
            find_iv(res, fi, 0, &lo, &hi);
        }
        value e = ev_rec_new(in, st, 5);
        ev_rec_put(&e, "found", ev_bool(fi >= 0), st);
        ev_rec_put(&e, "declared", free_num(id, d), st);
        ev_rec_put(&e, "fitted", free_num(id, f), st);
        ev_rec_put(&e, "lo", free_num(id, lo), st);
        ev_rec_put(&e, "hi", free_num(id, hi), st);
        ev_rec_put(&r, drl_free_name(id), e, st);
    }
    return r;
}

/* the rock bands found, in depth order of finding: top, bottom, factor
 * and (by depth) the factor's 95 % interval */
static value bands_of(interp *in, const node *st, const drl_explain_result *res,
                      int depth)
{
    value l = ev_nil();
    l.k = V_LIST;
    l.items = ar_alloc(&in->a, (size_t)(res->nfx + 1) * sizeof(value));
    if (!l.items) ev_oom(in, st);
    for (int i = 0; i < res->nfx; i++) {
        const drl_fx *x = &res->fx[i];
        if (x->kind != DRL_FX_ROCK_BAND) continue;
        value b = ev_rec_new(in, st, 5);
        ev_rec_put(&b, "top", ev_num(x->p[0], DIM_FT), st);
        ev_rec_put(&b, "bottom", ev_num(x->p[1], DIM_FT), st);
        ev_rec_put(&b, "factor", ev_num(x->p[2], DIM_NONE), st);
        ev_rec_put(&b, "factor_lo", ev_num(depth ? res->lo[i][2] : NAN, DIM_NONE), st);
        ev_rec_put(&b, "factor_hi", ev_num(depth ? res->hi[i][2] : NAN, DIM_NONE), st);
        l.items[l.n++] = b;
    }
    return l;
}

static value empty_list(void)
{
    value l = ev_nil();
    l.k = V_LIST;
    return l;
}

/* what remained above the noise floor (why.unexplained): channel,
 * periodic, freq, p, outliers, excess, signature; res NULL (check mode)
 * gives as many as a run may report, of no value, as bands does */
static value unexplained_of(interp *in, const node *st, const drl_explain_result *res)
{
    int n = res ? res->nun : DRL_EXPLAIN_MAXCH;
    value l = empty_list();
    l.items = ar_alloc(&in->a, (size_t)(n + 1) * sizeof(value));
    if (!l.items) ev_oom(in, st);
    for (int i = 0; i < n; i++) {
        const drl_unexplained *u = res ? &res->un[i] : NULL;
        int per = u && u->periodic;
        value e = ev_rec_new(in, st, 7);
        ev_rec_put(&e, "channel", strv(in, st, u ? drl_col_names[u->channel] : ""), st);
        ev_rec_put(&e, "periodic", ev_bool(per), st);
        ev_rec_put(&e, "freq", ev_num(per ? u->freq : NAN, DIM_HZ), st);
        ev_rec_put(&e, "p", ev_num(per ? u->p : NAN, DIM_NONE), st);
        ev_rec_put(&e, "outliers", ev_num(u ? u->outliers : NAN, DIM_NONE), st);
        ev_rec_put(&e, "excess", ev_num(u ? u->excess : NAN, DIM_NONE), st);
        ev_rec_put(&e, "signature", strv(in, st, u ? u->signature : ""), st);
        l.items[l.n++] = e;
    }
    return l;
}

/* a core that fills fx[] alone (the depth domain) lists its effects as
 * the findings, in the same order */
static void findings_of_effects(drl_explain_result *r)
{
    if (r->nfind > 0 || r->nfx == 0) return;
    for (int i = 0; i < r->nfx && i < DRL_MODEL_MAXFX; i++) {
        memset(&r->find[i], 0, sizeof r->find[i]);
        r->find[i].fx = r->fx[i];
        r->find_fx[i] = i;
        r->find_dbic[i] = r->dbic[i];
        r->has_alt[i] = 0;
    }
    r->nfind = r->nfx;
}

static value explain_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    if (!ev_field(rec, "model") || !ev_field(rec, "data"))
        ev_error(in, st, "explain %s: needs 'model' and 'data'", name);
    const node *mat = ev_at(ev_field(rec, "model"), st);
    const modelspec *ms0 = ev_want_obj(in, mat, ev_field(rec, "model"), O_MODEL,
                                       "explain: 'model'");
    const drl_meas *m = data_of(in, ev_field(rec, "data"), st, "explain: 'data'");
    int depth = domain_of(in, st, rec, m, "explain", name);
    drl_meas view;
    winspec win;
    m = window_of(in, st, rec, m, "explain", name, &view, &win);
    drl_explain_opts o;
    drl_explain_default(&o);
    const value *v;
    if ((v = ev_field(rec, "max_effects"))) {
        double x = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "explain: 'max_effects'");
        if (!(x >= 0 && x <= DRL_MODEL_MAXFX - ms0->nfx && x == floor(x)))
            ev_error(in, ev_at(v, st), "explain: 'max_effects' is a whole number "
                     "from 0 to %d", DRL_MODEL_MAXFX - ms0->nfx);
        o.max_effects = ms0->nfx + (int)x;
    } else {
        /* by depth a hole may lack a band for each of many formations */
        o.max_effects = depth ? DRL_MODEL_MAXFX : ms0->nfx + 3;
    }
    if ((v = ev_field(rec, "evals"))) {
        double x = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "explain: 'evals'");
        if (!(x >= 1 && x <= 1e6)) ev_error(in, ev_at(v, st), "explain: 'evals' from 1");
        o.evals = (int)x;
    }
    if ((v = ev_field(rec, "refits"))) {
        if (v->k != V_BOOL)
            ev_error(in, ev_at(v, st), "explain: 'refits' is true (the default: "
                     "the model's own parameters compete with the effects) or "
                     "false");
        if (depth)
            ev_error(in, ev_at(v, st), "explain: 'refits' are a time replay's; by "
                     "depth a free c0 or c1 is fitted first, in closed form");
        o.refits = v->b;
    }
    o.interrupt = in->o->interrupt;
    o.par = in->o->par;
    /* the model as explained (with this statement's 'initial'), and its
     * copy that takes what explain finds */
    modelspec *decl = ar_alloc(&in->a, sizeof *decl);
    modelspec *after = ar_alloc(&in->a, sizeof *after);
    if (!decl || !after) ev_oom(in, st);
    *decl = *ms0;
    initial_field(in, st, rec, depth, "explain", decl);
    *after = *decl;
    const modelspec *ms = decl;
    value r = ev_rec_new(in, st, 8);
    if (in->dry) {
        after->unfitted = 1;
        ev_rec_put(&r, "model", objv(O_MODEL, after, st), st);
        ev_rec_put(&r, "found", empty_list(), st);
        static const char *const keys[] = {"rmse_before", "rmse_after", "noise"};
        ev_rec_put(&r, "channels", depth ? placeholder_depth(in, st, keys, keys, 3)
                                          : placeholder_channels(in, st, keys, 3), st);
        ev_rec_put(&r, "effects", fx_found(in, st, NULL), st);
        ev_rec_put(&r, "refits", refits_found(in, st, NULL), st);
        ev_rec_put(&r, "not_identifiable", empty_list(), st);
        ev_rec_put(&r, "unexplained", unexplained_of(in, st, NULL), st);
        /* as many bands as a run may find, of no value: what a script
         * indexes checks */
        drl_explain_result *nb = ar_alloc(&in->a, sizeof *nb);
        if (!nb) ev_oom(in, st);
        memset(nb, 0, sizeof *nb);
        nb->nfx = DRL_MODEL_MAXFX;
        for (int i = 0; i < nb->nfx; i++) {
            nb->fx[i].kind = DRL_FX_ROCK_BAND;
            nb->fx[i].p[0] = nb->fx[i].p[1] = nb->fx[i].p[2] = NAN;
        }
        ev_rec_put(&r, "bands", bands_of(in, st, nb, 0), st);
        return r;
    }
    drl_model *md = model_build(in, st, ms);
    /* each actuator's time constants per unit time factor (up, down):
     * what a refitted time scale reads as in s */
    double tau0[2][2];
    for (int a = 0; a < 2; a++)
        for (int d = 0; d < 2; d++)
            tau0[a][d] = drl_model_tau(md, a, d) /
                         drl_model_get(md, a ? DRL_FREE_ROT_TAU : DRL_FREE_FEED_TAU);
    /* replays only listen for Ctrl-C: the fits are explain's measure */
    workctx wr = {in, "explain", name, 0}, wf = {in, "explain", name, 1};
    md->progress = replay_progress;
    md->progress_ctx = &wr;
    o.progress = explain_progress;
    o.progress_ctx = &wf;
    work(in, "explain", name, 0, 0, "fits");
    /* large (the findings' correlations): in the arena, not on the stack */
    drl_explain_result *rp = ar_alloc(&in->a, sizeof *rp);
    if (!rp) {
        free(md);
        ev_oom(in, st);
    }
    drl_explain_result *res = rp;
    drl_err e;
    drl_status stt;
    depthinfo di;
    if (depth) {
        drl_depthlog dl;
        depth_inputs(in, st, "explain", name, md, m, &dl);
        stt = drl_depth_explain(md, &dl, &o, res, &e);
        int ign = 0;
        for (int i = 0; i < ms->nfx; i++) {
            int k = ms->fx[i].kind;
            ign += k == DRL_FX_DELAY || k == DRL_FX_SLEW || k == DRL_FX_DEADBAND ||
                   k == DRL_FX_ASYM_LAG || k == DRL_FX_DROOP || k == DRL_FX_CMD_DELAY;
        }
        di = depth_info(&dl, md, ign);
        drl_depth_free(&dl);
    } else {
        stt = drl_explain(md, m, &o, res, &e);
    }
    if (!stt) {
        findings_of_effects(res);
        after->nfx = md->nfx;
        memcpy(after->fx, md->fx, sizeof after->fx);
        for (int i = 0; i < res->nfree; i++) {
            after->set[res->free_id[i]] = res->free_after[i];
            after->setmask |= 1 << res->free_id[i];
        }
        /* the refits found, written back as the model's own values */
        for (int i = 0; i < res->nfind; i++)
            if (res->find[i].refit && res->find[i].param >= 0 &&
                res->find[i].param < DRL_NFREE) {
                after->set[res->find[i].param] = res->find[i].fitted;
                after->setmask |= 1 << res->find[i].param;
            }
        /* by depth the free c0, c1 are calibrated now; in time the free
         * list names the refits explain may try, as before */
        if (depth) after->nfree = 0;
    }
    free(md);
    stop_if_interrupted(in, st, "explain", name, stt);
    if (stt) {
        in->status = stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
        ev_error(in, st, "explain %s: %s", name, e.msg);
    }
    int nrefit = 0;
    for (int i = 0; i < res->nfind; i++) nrefit += res->find[i].refit;
    char offs[64] = "";
    if (nrefit)
        snprintf(offs, sizeof offs, "; the model off in %d parameter%s", nrefit,
                 nrefit == 1 ? "" : "s");
    sbuf ws = {0};
    window_say(&ws, &win);
    if (depth) {
        ev_say(in, "explain %s: %zu samples by depth, %g to %g ft (%zu usable)%s, %d "
            "candidates fitted, %ld model evaluations: %d effect%s found%s", name,
            di.n, di.top, di.bottom, di.usable, ws.b ? ws.b : "", res->candidates,
            res->replays, res->nfx, res->nfx == 1 ? "" : "s", offs);
        depth_say(in, &di);
    } else {
        ev_say(in, "explain %s: %zu samples%s, %d candidates fitted, %ld model runs: "
            "%d effect%s found%s", name, m->n, ws.b ? ws.b : "", res->candidates,
            res->replays, res->nfx, res->nfx == 1 ? "" : "s", offs);
    }
    sb_free(&ws);
    sbuf js = {0}, fx = {0};
    for (int i = 0; i < res->nfree; i++) {
        sb_free(&fx);
        free_text(&fx, res->free_id[i], res->free_before[i]);
        sb_add(&fx, " -> ");
        free_text(&fx, res->free_id[i], res->free_after[i]);
        ev_say(in, "  free %s: %s", drl_free_name(res->free_id[i]), fx.b);
    }
    /* the findings in the order found: each effect with its parameters'
     * 95 % intervals, each refit as the model off, and what this log
     * cannot tell apart from it */
    for (int i = 0; i < res->nfind; i++) {
        const drl_finding *f = &res->find[i];
        sb_free(&fx);
        if (f->refit) {
            double lo, hi;
            find_iv(res, i, 0, &lo, &hi);
            sb_add(&fx, "the model is off: ");
            refit_text(&fx, f, lo, hi, tau0);
        } else {
            fx_text(&fx, &f->fx);
        }
        sb_add(&fx, "   (delta BIC %.4g", res->find_dbic[i]);
        for (int j = 0; !f->refit && j < drl_fx_nparams(f->fx.kind); j++) {
            double lo, hi;
            find_iv(res, i, j, &lo, &hi);
            if (isnan(lo)) continue;
            sb_add(&fx, "; %s %.4g to %.4g%s", drl_fx_param(f->fx.kind, j), lo, hi,
                   fx_unit(f->fx.kind, f->fx.channel, j));
        }
        sb_add(&fx, ")");
        ev_say(in, "  + %s", fx.b);
        if (res->has_alt[i]) {
            sb_free(&fx);
            finding_say(&fx, f, tau0);
            sb_add(&fx, " or ");
            finding_say(&fx, &res->alt[i], tau0);
            sb_add(&fx, " (delta BIC between: %.3g); kept ", res->alt_dbic[i]);
            finding_short(&fx, f);
            ev_say(in, "    not identifiable from this log: %s", fx.b);
        }
    }
    int np = res->npar < DRL_EXPLAIN_MAXPAR ? res->npar : DRL_EXPLAIN_MAXPAR;
    for (int a = 0; a < np; a++)
        for (int b = a + 1; b < np; b++) {
            double c = res->corr[a][b];
            if (!(fabs(c) > 0.8)) continue;
            char na[64], nb[64];
            par_name(na, sizeof na, res, &res->par[a]);
            par_name(nb, sizeof nb, res, &res->par[b]);
            ev_say(in, "    correlated: %s and %s (r = %.2f): this log does not "
                "tell them apart well", na, nb, c);
        }
    ev_say(in, "  %-8s %12s %12s %9s %9s %12s", "channel", "rmse before", "rmse after",
        "fit % b", "fit % a", "noise floor");
    sb_add(&js, "{\"name\": ");
    js_str(&js, name);
    sb_add(&js, ", \"samples\": %zu, \"candidates\": %d", m->n, res->candidates);
    window_json(&js, &win);
    if (depth) depth_json(&js, &di);
    else
        sb_add(&js, ", \"initial\": \"%s\", \"refits\": %s", init_names[ms->initial],
               o.refits ? "true" : "false");
    sb_add(&js, ", \"channels\": {");
    value chans = ev_rec_new(in, st, res->nch);
    for (int i = 0; i < res->nch; i++) {
        const drl_explain_chan *c = &res->ch[i];
        char fb[16] = "-", fa[16] = "-"; /* a flat channel has no fit */
        if (isfinite(c->fit_before)) snprintf(fb, sizeof fb, "%.2f", c->fit_before);
        if (isfinite(c->fit_after)) snprintf(fa, sizeof fa, "%.2f", c->fit_after);
        char label[16];
        snprintf(label, sizeof label, "%s%s", c->ln ? "ln " : "", drl_col_names[c->channel]);
        ev_say(in, "  %-8s %12.5g %12.5g %9s %9s %12.5g", label,
            c->rmse_before, c->rmse_after, fb, fa, c->noise);
        sb_add(&js, "%s\"%s\": {%s\"rmse_before\": ", i ? ", " : "",
               drl_col_names[c->channel], c->ln ? "\"space\": \"ln\", " : "");
        js_num(&js, c->rmse_before);
        js_field(&js, "rmse_after", c->rmse_after);
        js_field(&js, "fit_before", c->fit_before);
        js_field(&js, "fit_after", c->fit_after);
        js_field(&js, "noise", c->noise);
        if (!depth) { /* how the log sampled it */
            const drl_sampling *sp = &c->sampling;
            js_field(&js, "rows_per_reading", sp->rows_per_reading);
            sb_add(&js, ", \"held\": %s", sp->held ? "true" : "false");
            js_field(&js, "lsb", sp->lsb);
            js_field(&js, "rho", sp->rho);
            js_field(&js, "neff_ratio", sp->neff_ratio);
        }
        sb_add(&js, "}");
        value ch = ev_rec_new(in, st, 3);
        /* a figure of ln y is a plain number */
        ev_rec_put(&ch, "rmse_before", c->ln ? ev_num(c->rmse_before, DIM_NONE)
                                             : sigv(c->rmse_before, c->channel), st);
        ev_rec_put(&ch, "rmse_after", c->ln ? ev_num(c->rmse_after, DIM_NONE)
                                            : sigv(c->rmse_after, c->channel), st);
        ev_rec_put(&ch, "noise", c->ln ? ev_num(c->noise, DIM_NONE)
                                       : sigv(c->noise, c->channel), st);
        ev_rec_put(&chans, drl_col_names[c->channel], ch, st);
    }
    /* a slow logger's held samples and a coarse converter's steps, which
     * the noise floor and the effective count allow for */
    for (int i = 0; !depth && i < res->nch; i++) {
        const drl_sampling *sp = &res->ch[i].sampling;
        if (!sp->held && !(sp->lsb > 0)) continue;
        sb_free(&fx);
        if (sp->held) sb_add(&fx, "held, %.3g samples a reading", sp->rows_per_reading);
        if (sp->lsb > 0)
            sb_add(&fx, "%squantised to %.3g%s", sp->held ? "; " : "", sp->lsb,
                   col_unit(res->ch[i].channel));
        ev_say(in, "  %s: %s", drl_col_names[res->ch[i].channel], fx.b);
    }
    sb_add(&js, "},\n \"free\": {");
    for (int i = 0; i < res->nfree; i++) {
        sb_add(&js, "%s\"%s\": {\"before\": ", i ? ", " : "", drl_free_name(res->free_id[i]));
        js_num(&js, res->free_before[i]);
        js_field(&js, "after", res->free_after[i]);
        sb_add(&js, "}");
    }
    sb_add(&js, "},\n \"findings\": [");
    value found = empty_list(), amb = empty_list();
    found.items = ar_alloc(&in->a, (size_t)(res->nfind + 1) * sizeof(value));
    amb.items = ar_alloc(&in->a, (size_t)(res->nfind + 1) * sizeof(value));
    if (!found.items || !amb.items) {
        sb_free(&js);
        sb_free(&fx);
        ev_oom(in, st);
    }
    for (int i = 0; i < res->nfind; i++) {
        sb_add(&js, "%s", i ? ",\n  " : "");
        finding_json(&js, res, &res->find[i], i, tau0);
        char t[80], t2[80], t3[168];
        finding_name(t, sizeof t, &res->find[i]);
        found.items[found.n++] = strv(in, st, t);
        if (res->has_alt[i]) {
            finding_name(t2, sizeof t2, &res->alt[i]);
            snprintf(t3, sizeof t3, "%s or %s", t, t2);
            amb.items[amb.n++] = strv(in, st, t3);
        }
    }
    sb_add(&js, "],\n \"effects\": [");
    for (int i = 0; i < res->nfx; i++) {
        const drl_fx *x = &res->fx[i];
        sb_add(&js, "%s{\"name\": \"%s\", \"channel\": \"%s\"", i ? ", " : "",
               drl_fx_name(x->kind), drl_col_names[x->channel]);
        static const char *const part[3] = {"params", "lo", "hi"};
        for (int q = 0; q < 3; q++) {
            sb_add(&js, ", \"%s\": {", part[q]);
            for (int p = 0; p < drl_fx_nparams(x->kind); p++) {
                double lo = res->lo[i][p], hi = res->hi[i][p];
                iv_clean(&lo, &hi);
                sb_add(&js, "%s\"%s\": ", p ? ", " : "", drl_fx_param(x->kind, p));
                js_num(&js, q == 0 ? x->p[p] : q == 1 ? lo : hi);
            }
            sb_add(&js, "}");
        }
        sb_add(&js, ", \"delta_bic\": ");
        js_num(&js, res->dbic[i]);
        if (depth) {
            sb_add(&js, ", \"interval\": [");
            int lp = drl_fx_nparams(res->fx[i].kind) - 1;
            js_num(&js, res->lo[i][lp]);
            sb_add(&js, ", ");
            js_num(&js, res->hi[i][lp]);
            sb_add(&js, "]");
        }
        sb_add(&js, "}");
    }
    sb_add(&js, "],\n \"parameters\": [");
    for (int a = 0; a < np; a++) {
        char na[64];
        par_name(na, sizeof na, res, &res->par[a]);
        sb_add(&js, "%s{\"name\": ", a ? ", " : "");
        js_str(&js, na);
        js_field(&js, "value", res->par[a].value);
        js_field(&js, "lo", res->par[a].lo);
        js_field(&js, "hi", res->par[a].hi);
        sb_add(&js, "}");
    }
    sb_add(&js, "],\n \"correlations\": [");
    for (int a = 0; a < np; a++) {
        sb_add(&js, "%s[", a ? ", " : "");
        for (int b = 0; b < np; b++) {
            if (b) sb_add(&js, ", ");
            js_num(&js, res->corr[a][b]);
        }
        sb_add(&js, "]");
    }
    sb_add(&js, "],\n \"unexplained\": [");
    for (int i = 0; i < res->nun; i++) {
        const drl_unexplained *u = &res->un[i];
        ev_say(in, "  %s on %s: %s", u->periodic ? "periodic" : "unexplained",
            drl_col_names[u->channel], u->signature);
        sb_add(&js, "%s{\"kind\": \"%s\", \"channel\": \"%s\", \"periodic\": %s, "
               "\"frequency\": ", i ? ", " : "", u->periodic ? "periodic" : "unexplained",
               drl_col_names[u->channel], u->periodic ? "true" : "false");
        js_num(&js, u->periodic ? u->freq : NAN);
        js_field(&js, "freq", u->periodic ? u->freq : NAN);
        js_field(&js, "p", u->periodic ? u->p : NAN);
        sb_add(&js, ", \"outliers\": %d, \"outlier_times\": [", u->outliers);
        for (int k = 0; k < u->outliers && k < DRL_EXPLAIN_OUTLIERS; k++) {
            if (k) sb_add(&js, ", ");
            js_num(&js, u->outlier_x[k]);
        }
        sb_add(&js, "]");
        js_field(&js, "excess", u->excess);
        sb_add(&js, ", \"signature\": ");
        js_str(&js, u->signature);
        sb_add(&js, "}");
    }
    if (!res->nun) ev_say(in, "  nothing left above the noise floor");
    /* the model with its effects and refits, as .drl */
    sbuf snip = {0};
    sb_add(&snip, "# %s: the model of %s with what drl explain found\n",
           name, st->f->name);
    sb_add(&snip, "model %s = model { drill: %s, strata: %s, mode: \"%s\",\n",
           name, ms->drill_name ? ms->drill_name : "DRILL",
           ms->strata_name ? ms->strata_name : "STRATA",
           ms->mode == DRL_REPLAY_COMMANDS ? "commands" : "actuators");
    sb_add(&snip, "  from: ");
    sb_num(&snip, ms->d0);
    sb_add(&snip, " ft, ");
    if (after->initial != DRL_INIT_AUTO)
        sb_add(&snip, "initial: \"%s\", ", init_names[after->initial]);
    if (after->nfree) {
        sb_add(&snip, "free: [");
        for (int i = 0; i < after->nfree; i++)
            sb_add(&snip, "%s\"%s\"", i ? ", " : "", drl_free_name(after->free_id[i]));
        sb_add(&snip, "],\n  ");
    }
    if (after->setmask) {
        sb_add(&snip, "set: {");
        int first = 1;
        for (int id = 0; id < DRL_NFREE; id++) {
            if (!(after->setmask & (1 << id))) continue;
            sb_add(&snip, "%s %s: ", first ? "" : ",", drl_free_name(id));
            free_text(&snip, id, after->set[id]);
            first = 0;
        }
        sb_add(&snip, " },\n  ");
    }
    sb_add(&snip, "effects: [");
    for (int i = 0; i < after->nfx; i++) {
        sb_add(&snip, "%s\n    ", i ? "," : "");
        fx_text(&snip, &after->fx[i]);
    }
    sb_add(&snip, "] }\n");
    sb_add(&js, "],\n \"model\": ");
    js_str(&js, snip.b ? snip.b : "");
    sb_add(&js, "}");
    put_snippet(in, st, "explain", name, &snip, &js, &fx);
    sb_free(&snip);
    sb_free(&fx);
    ms_report_add(in, st, "explain", &js);
    sb_free(&js);
    ev_rec_put(&r, "model", objv(O_MODEL, after, st), st);
    ev_rec_put(&r, "found", found, st);
    ev_rec_put(&r, "channels", chans, st);
    ev_rec_put(&r, "effects", fx_found(in, st, res), st);
    ev_rec_put(&r, "refits", refits_found(in, st, res), st);
    ev_rec_put(&r, "not_identifiable", amb, st);
    ev_rec_put(&r, "unexplained", unexplained_of(in, st, res), st);
    ev_rec_put(&r, "bands", bands_of(in, st, res, depth), st);
    return r;
}

/* compare, identify and explain count for --json and the exit summary */
static value counted(interp *in, value r, int which)
{
    if (!in->dry) in->meas_done[which]++;
    return r;
}

static value s_data(interp *in, const stmt_args *a)
{
    return data_stmt(in, a);
}

static value s_compare(interp *in, const stmt_args *a)
{
    return counted(in, compare_stmt(in, a->st, a->name, a->rec), 0);
}

static value s_identify(interp *in, const stmt_args *a)
{
    return counted(in, identify_stmt(in, a->st, a->name, a->rec), 1);
}

static value s_explain(interp *in, const stmt_args *a)
{
    return counted(in, explain_stmt(in, a->st, a->name, a->rec), 2);
}

static const builtin ms_builtins[] = {
    {"column", "column(\"name\", scale = 1, offset = 0)",
     "a log column mapped to a signal: signal = scale x cell + offset, with "
     "the signal's unit on scale and offset", b_column},
    {"effect", "effect(\"kind\", \"signal\", params...)",
     "a block a model may lack: gain, offset, delay, command_delay, "
     "slew_limit, deadband, asymmetric_lag, droop, wear, rock_band", b_effect},
    {"model", "model { drill, strata, mode = commands, from = 0 ft, initial = "
     "auto, effects, free, set }",
     "a model to replay on a measured log: mode commands or actuators",
     b_model},
};

/* the statements' fields: what the dispatcher checks before it
 * evaluates any, and what drl help shows */
#define DATA_FIELDS(X)                                                       \
    X("file", "a string", "the CSV log to read, relative to the script")   \
    X("time", "a string", "the index column, in s (or 'depth')")           \
    X("depth", "a string", "the index column, in ft (or 'time')")          \
    X("time_unit", "a time or a length", "one index unit, as 1 ms; "        \
      "default 1 s or 1 ft")                                                 \
    X("depth_unit", "a length", "one depth index unit, as 1 m; default 1 ft") \
    X("columns", "a record", "model signals to columns: { feed: \"FeedP\", " \
      "rpm: column(\"RPM_V\", scale = 15 rpm) }")                           \
    X("skip", "a number", "preamble lines before the header; default 0")   \
    X("sep", "a string", "\",\" (default), \";\" or a tab")                  \
    X("missing", "a string", "the text of a missing value, as \"NA\"")     \
    X("step", "a time (s)", "resample to this step; default the median "   \
      "step of the log's first rows (a generated log: its step)")            \
    X("gap", "a number", "the longest run of missing values bridged; "      \
      "default 10 rows")                                                     \
    X("repeats", "a string", "a depth log's rows that add no footage: "      \
      "\"deepest\" (default: dropped) or \"error\"")                          \
    X("where", "a condition", "rows kept, as rpm > 10 rpm and wob > 2 klbf; " \
      "the others' samples are missing")                                     \
    X("commands", "a string", "\"after_reading\": a row's commands act "  \
      "from the next row; \"before_reading\"; default \"auto\" (after for "  \
      "a drl field log)")                                                    \
    X("hole", "a number", "keep only this hole's drilling stretch (from 1)") \
    X("surface", "a depth (ft)", "the bit is out of the hole at or above "  \
      "it; default 0.5 ft")                                                  \
    X("min_footage", "a depth (ft)", "a hole adds at least this; default 1 ft") \
    X("model", "a model", "generate a log instead: the model replayed")     \
    X("feed_cmd", "a schedule", "a generated log's feed command")          \
    X("rpm_cmd", "a schedule", "a generated log's rpm command")            \
    X("duration", "a time (s)", "a generated log's length")                \
    X("noise", "a number", "white noise, a fraction of each sensor's span") \
    X("seed", "a number", "the noise's seed; default 1")                    \
    X("disturb", "a record", "{ on: \"prot\", amp: 0.03, hz: 0.7 Hz }: a sine") \
    X("write", "a string", "write the generated log here (inside --out DIR)")
#define COMPARE_FIELDS(X)                                                    \
    X("model", "a model", "the model replayed on the log")                 \
    X("data", "a data log", "the measured log")                            \
    X("domain", "a string", "\"depth\": the rock laws at each depth; "     \
      "\"time\": the model replayed; default by the log's index")            \
    X("window", "a window", "a stretch of the log: time 10 s .. 20 s or "   \
      "depth 1 ft .. 2 ft; default the whole log")                           \
    X("initial", "a string", "where the actuators start: \"auto\" "        \
      "(default: the log's first outputs where it has them, else steady), " \
      "\"logged\" or \"steady\" (of the first command); default the model's")
#define IDENTIFY_FIELDS(X)                                                   \
    X("data", "a data log", "the step tests")                              \
    X("input", "a string", "the stepped signal; default \"feed_cmd\"")     \
    X("output", "a string", "the response; default \"feed\"")             \
    X("order", "1 or 2", "a first-order lag or two modes; default: by BIC") \
    X("delay", "true or false", "fit a transport delay; default true")     \
    X("ts", "a time (s)", "the model's sample time; default the log's step") \
    X("min_hold", "a time (s)", "shorter steps are left out; default 1 s")
#define EXPLAIN_FIELDS(X)                                                    \
    X("model", "a model", "the model whose residual is explained")         \
    X("data", "a data log", "the measured log")                            \
    X("domain", "a string", "\"depth\" or \"time\", as compare's")          \
    X("window", "a window", "a stretch of the log, as compare's")          \
    X("initial", "a string", "where the actuators start, as compare's")    \
    X("refits", "true or false", "the model's own parameters (its free "    \
      "list, else all but droop) compete with the effects; default true")    \
    X("max_effects", "a number", "the most effects it adds; default 3")    \
    X("evals", "a number", "NLopt evaluations of each candidate; default 120")
static const ev_fdoc data_fd[] = {DATA_FIELDS(EV_FDOC)};
static const ev_fdoc compare_fd[] = {COMPARE_FIELDS(EV_FDOC)};
static const ev_fdoc identify_fd[] = {IDENTIFY_FIELDS(EV_FDOC)};
static const ev_fdoc explain_fd[] = {EXPLAIN_FIELDS(EV_FDOC)};

static const stmt_def ms_stmts[] = {
    {"data", NULL, 2, s_data,
     "data NAME { file, time or depth, columns, ... } or { model, feed_cmd, "
     "rpm_cmd, duration, ... }",
     "reads a measured CSV log, or generates one from a model"
     DATA_FIELDS(EV_FTEXT), data_fd, EV_COUNT(data_fd)},
    {"compare", NULL, 0, s_compare, "compare NAME { model, data, window, initial }",
     "replays a model on a log: RMSE, fit %, bias, noise floor, residual "
     "whiteness per channel" COMPARE_FIELDS(EV_FTEXT), compare_fd,
     EV_COUNT(compare_fd)},
    {"identify", NULL, 0, s_identify,
     "identify NAME { data, input, output, order, delay, ts, min_hold }",
     "fits an actuator model (increase and decrease apart) to step tests"
     IDENTIFY_FIELDS(EV_FTEXT), identify_fd, EV_COUNT(identify_fd)},
    {"explain", NULL, 0, s_explain,
     "explain NAME { model, data, window, initial, refits, max_effects, evals }",
     "looks for the effects a model lacks and the parameters it has wrong, "
     "fitting each candidate to the residual" EXPLAIN_FIELDS(EV_FTEXT), explain_fd, EV_COUNT(explain_fd)},
};

const ev_lib ms_lib = {ms_builtins, EV_COUNT(ms_builtins),
                       ms_stmts, EV_COUNT(ms_stmts)};
