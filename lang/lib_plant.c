/* lib_plant.c - the builtins that make the core's objects: rocks and
 * strata, actuator dynamics, drills, controllers and schedules */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

/* ----------------------------------------------------------- bounds */

/* The builtins' bounds (the type, the checker and the speed, pressure
 * and depth bounds a run shares are in args.c) */
static const bi_bound B_THICK = {0, 10000, 1, "ft", "deeper than any rotary "
                                 "hole"};
/* a hole takes minutes to hours, a field run a shift */
static const bi_bound B_TIME = {0, 1e6, 0, "s", "11.6 days of drilling"};
/* hydraulics and motors answer in seconds (Tables 4 and 5: 0.9 to 4 s) */
static const bi_bound B_TAU = {0, 1000, 0, "s", "a drill's actuators answer in "
                               "seconds"};
/* wn is the inverse of a time constant: 1000 s to 10 us */
static const bi_bound B_WN = {1e-3, 1e5, 0, "rad/s", "a drill's actuators "
                              "answer in seconds"};
static const bi_bound B_ZETA = {0, 100, 0, "", "past 1 the lag is overdamped; "
                                "100 is a first-order lag"};
/* a sample period from 10 us (far finer than an actuator's milliseconds)
 * to 1 s (a slow PLC scan; beyond, lags of seconds lose their shape) */
static const bi_bound B_TS = {1e-5, 1, 0, "s", "a finer period is wasted, a "
                              "coarser one loses the lags"};
/* an actuator passes its command on: Tables 4 and 5 measure 0.65 to 1.08 */
static const bi_bound B_AGAIN = {0, 10, 0, "", "an actuator passes its command "
                                 "on; the thesis' gains are 0.65 to 1.08"};
/* the D75K's droop is 0.003 rpm/psi; 1 rpm/psi stalls 1000 rpm at
 * 1000 psi of Prot */
static const bi_bound B_DROOP = {0, 1, 0, "rpm/psi", "1 rpm/psi stalls any "
                                 "drill"};
/* Prot = Pdist + c0 + c1 N (prot.m: 325 psi and 1.84 psi/rpm); a fit may
 * give either sign */
static const bi_bound B_C0 = {-20000, 20000, 0, "psi", "four times any drill's "
                              "hydraulics"};
static const bi_bound B_C1 = {-100, 100, 0, "psi/rpm", "100 psi/rpm is 20000 "
                              "psi of Prot at 200 rpm"};
/* the drill's declared bit loading and torque per psi (defaults: the
 * P&H 120A's 150,000 lbf and 25,000 ft*lbf at 4000 psi): 1000 per psi
 * is 4,000,000 of either at 4000 psi, past any drill */
static const bi_bound B_BITLOAD = {0, 1000, 1, "lbf/psi", "4,000,000 lbf on "
                                   "the bit at 4000 psi"};
static const bi_bound B_TQPSI = {0, 1000, 1, "ft*lbf/psi", "4,000,000 ft*lbf "
                                 "at 4000 psi"};
/* the thesis' gains run from 0.05 to 5000, tuned ones to 1e5; a gain of
 * 1e7 turns a 0.01 in/rev error into 1e5 psi */
static const bi_bound B_GAIN = {-1e7, 1e7, 0, "", "a PIV gain of 1e7 turns a "
                                "0.01 in/rev error into 1e5 psi"};
/* a tricone bit cuts well under 1 in a turn (the thesis' presets: 0.5
 * and 0.6 in/rev); 20 in/rev at 100 rpm is 10000 ft/hr */
static const bi_bound B_RN = {0, 20, 0, "in/rev", "no bit cuts 20 in a turn"};
static const bi_bound B_ROP = {0, 10000, 0, "ft/hr", "five times the thesis' "
                               "fastest rock there"};

/* the message of a value out of its bound: what is, as in "lag1: 'tau'" */
/* x, argument 'name' of a builtin in the bound's unit, within b */
static double arg_in(bi_args *a, const char *name, int pos, double x,
                     const bi_bound *b)
{
    char what[80];
    snprintf(what, sizeof what, "%s: '%s'", a->fname, name);
    return bi_within(a->in, bi_where(a, bi_find(a, name, pos)), what, x, b);
}

static double num_in(bi_args *a, const char *name, int pos, dim d,
                     const bi_bound *b)
{
    return arg_in(a, name, pos, bi_num(a, name, pos, d), b);
}

/* a default (the argument not given) is not checked */
static double num_in_or(bi_args *a, const char *name, int pos, dim d,
                        double dflt, const bi_bound *b)
{
    if (bi_find(a, name, pos) < 0) return dflt;
    return num_in(a, name, pos, d, b);
}

static double want_in(interp *in, const node *at, const value *v, dim d,
                      const char *what, const bi_bound *b)
{
    return bi_within(in, at, what, ev_want_num(in, at, v, d, what), b);
}

/* ----------------------------------------------------------- rocks */

/* A rock's laws across the working range of rotary drills (100 to 5000
 * psi of feed, 10 to 300 rpm): coefficients in the wrong units give a
 * rate, a pressure or a cut per turn no rock gives (the thesis' rocks:
 * 0.7 to 1900 ft/hr, 190 to 4900 psi, 0.01 to 2.6 in/rev there) */
static void rock_sane(interp *in, const node *at, const drl_rock *r)
{
    static const double w[3] = {100, 1000, 5000}, n[3] = {10, 100, 300};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            drl_rockout o;
            drl_rock_eval(r, w[i], n[j], &o);
            const struct { const char *law; double v; const bi_bound *b; } q[3] = {
                {"rop", o.rop, &B_ROP}, {"pdist", o.pdist, &BI_PSI},
                {"rn", o.rn, &B_RN}};
            for (int k = 0; k < 3; k++) {
                char what[160];
                snprintf(what, sizeof what, "rock '%s': its %s at %g psi and "
                         "%g rpm", r->name, q[k].law, w[i], n[j]);
                /* a law that gives no number at all is out of range too */
                bi_within(in, at, what, isnan(q[k].v) ? INFINITY : q[k].v, q[k].b);
            }
        }
}

/* ------------------------------------------------ compiled rock laws */

typedef struct {
    interp *in;
    drl_expr *e;
    const node *fn; /* the fn definition */
    dim st[DRL_EXPR_STACK + 2];
    int sp;
    int depth; /* laws inlined into laws */
} lawc;

static void emit(lawc *c, const node *at, drl_opcode op, double k)
{
    if (c->e->n >= DRL_EXPR_MAX)
        ev_error(c->in, at, "rock law: more than %d operations", DRL_EXPR_MAX);
    c->e->op[c->e->n] = (unsigned char)op;
    c->e->k[c->e->n] = k;
    c->e->n++;
}

static void push_dim(lawc *c, const node *at, dim d)
{
    if (c->sp >= DRL_EXPR_STACK)
        ev_error(c->in, at, "rock law: expression too deep");
    c->st[c->sp++] = d;
}

static int is_param(const lawc *c, const node *n, int i)
{
    const node *f = c->fn;
    return i < f->u.st.nparam && n->u.str.len == f->u.st.plen[i] &&
           !memcmp(n->u.str.s, f->u.st.param[i], (size_t)n->u.str.len);
}

/* does an expression name W or N (the law's parameters)? */
static int mentions_param(const lawc *c, const node *n)
{
    switch (n->k) {
    case N_NAME: return is_param(c, n, 0) || is_param(c, n, 1);
    case N_UNARY: return mentions_param(c, n->u.op.a);
    case N_BIN: return mentions_param(c, n->u.op.a) || mentions_param(c, n->u.op.b);
    case N_CALL:
        for (int i = 0; i < n->u.list.n; i++)
            if (mentions_param(c, n->u.list.it[i].v)) return 1;
        return 0;
    default: return 0;
    }
}

static void law(lawc *c, const node *n)
{
    interp *in = c->in;
    char b1[96], b2[96];
    switch (n->k) {
    case N_NUM:
        emit(c, n, DRL_OP_CONST, n->u.num.x);
        push_dim(c, n, n->u.num.d);
        return;
    case N_NAME:
        if (is_param(c, n, 0)) { /* W, psi */
            emit(c, n, DRL_OP_W, 0);
            push_dim(c, n, DIM_PSI);
            return;
        }
        if (is_param(c, n, 1)) { /* N: the core gives rpm, canonical rev/s */
            emit(c, n, DRL_OP_N, 0);
            emit(c, n, DRL_OP_CONST, 1.0 / 60.0);
            emit(c, n, DRL_OP_MUL, 0);
            push_dim(c, n, DIM_RPM);
            return;
        } else {
            value v = ev_eval_global(in, n);
            if (v.k != V_NUM)
                ev_error(in, n, "rock law: '%.*s' must be a number",
                         n->u.str.len, n->u.str.s);
            emit(c, n, DRL_OP_CONST, v.x);
            push_dim(c, n, v.d);
            return;
        }
    case N_UNARY:
        if (n->u.op.op == T_MINUS) {
            law(c, n->u.op.a);
            emit(c, n, DRL_OP_NEG, 0);
            return;
        }
        break;
    case N_BIN: {
        toktype op = n->u.op.op;
        if (op == T_CARET) {
            law(c, n->u.op.a);
            if (mentions_param(c, n->u.op.b))
                ev_error(in, n->u.op.b, "rock law: an exponent is a constant; "
                         "it cannot depend on W or N");
            value ex = ev_eval_global(in, n->u.op.b);
            if (ex.k != V_NUM || !dim_none(ex.d))
                ev_error(in, n->u.op.b, "rock law: an exponent is a constant "
                         "plain number");
            dim d = c->st[c->sp - 1];
            if (!dim_none(d)) {
                if (fabs(ex.x) > 8)
                    ev_error(in, n, "rock law: a quantity with a unit takes "
                             "only a whole power from -8 to 8");
                if (ex.x != floor(ex.x))
                    ev_error(in, n, "rock law: a fractional power needs a plain "
                             "number: divide by the unit first, as in "
                             "(W / 1 psi)^0.614");
                c->st[c->sp - 1] = dim_pow(d, (int)ex.x);
            }
            emit(c, n, DRL_OP_CONST, ex.x);
            emit(c, n, DRL_OP_POW, 0);
            return;
        }
        if (op != T_PLUS && op != T_MINUS && op != T_STAR && op != T_SLASH) break;
        law(c, n->u.op.a);
        law(c, n->u.op.b);
        dim db = c->st[--c->sp], da = c->st[c->sp - 1];
        if ((op == T_PLUS || op == T_MINUS) && !dim_eq(da, db))
            ev_error(in, n, "unit mismatch in a rock law: %s and %s",
                     un_dimname(da, b1, sizeof b1), un_dimname(db, b2, sizeof b2));
        c->st[c->sp - 1] = op == T_STAR ? dim_mul(da, db)
                           : op == T_SLASH ? dim_div(da, db) : da;
        emit(c, n, op == T_PLUS ? DRL_OP_ADD : op == T_MINUS ? DRL_OP_SUB
                   : op == T_STAR ? DRL_OP_MUL : DRL_OP_DIV, 0);
        return;
    }
    case N_CALL: {
        const node *f = n->u.list.fn;
        int ln = f->k == N_NAME && f->u.str.len == 2 && !memcmp(f->u.str.s, "ln", 2);
        int ab = f->k == N_NAME && f->u.str.len == 3 && !memcmp(f->u.str.s, "abs", 3);
        int mn = f->k == N_NAME && f->u.str.len == 3 && !memcmp(f->u.str.s, "min", 3);
        int mx = f->k == N_NAME && f->u.str.len == 3 && !memcmp(f->u.str.s, "max", 3);
        if ((ln || ab) && n->u.list.n == 1) {
            law(c, n->u.list.it[0].v);
            if (ln && !dim_none(c->st[c->sp - 1]))
                ev_error(in, n, "rock law: ln needs a plain number");
            emit(c, n, ln ? DRL_OP_LN : DRL_OP_ABS, 0);
            return;
        }
        if (f->k == N_NAME && !ln && !ab && !mn && !mx && n->u.list.n == 2 &&
            n->u.list.it[0].v->k == N_NAME && n->u.list.it[1].v->k == N_NAME &&
            is_param(c, n->u.list.it[0].v, 0) && is_param(c, n->u.list.it[1].v, 1)) {
            /* another law of the same (w, n): inlined */
            value g = ev_eval_global(in, f);
            if (g.k == V_FN && g.fn->u.st.nparam == 2) {
                if (++c->depth > 8)
                    ev_error(in, n, "rock law: laws call each other too deep");
                const node *outer = c->fn;
                c->fn = g.fn;
                law(c, g.fn->u.st.v);
                c->fn = outer;
                c->depth--;
                return;
            }
        }
        if ((mn || mx) && n->u.list.n == 2) {
            law(c, n->u.list.it[0].v);
            law(c, n->u.list.it[1].v);
            dim db = c->st[--c->sp];
            if (!dim_eq(db, c->st[c->sp - 1]))
                ev_error(in, n, "unit mismatch in a rock law's %s", mn ? "min" : "max");
            emit(c, n, mn ? DRL_OP_MIN : DRL_OP_MAX, 0);
            return;
        }
        break;
    }
    default:
        break;
    }
    ev_error(in, n, "a rock law uses numbers, its two parameters (W, N), "
             "names of numbers, + - * / ^, ln, abs, min, max, and other laws "
             "called as f(w, n)");
}

/* compile fn(W, N) into the core's stack form, converting to what the core
 * reads: rop ft/hr, pdist psi, rn in/rev */
static drl_expr *compile_law(interp *in, const node *at, const value *fv,
                             const char *what, dim want, double to_core)
{
    if (fv->k != V_FN || fv->fn->u.st.nparam != 2)
        ev_error(in, at, "rock: '%s' is a function of W (psi) and N (rpm), as "
                 "in 'fn %s_law(w, n) = ...'", what, what);
    drl_expr *e = bi_mkobj(in, at, sizeof *e);
    lawc c = {in, e, fv->fn, {{{0}}}, 0, 0};
    law(&c, fv->fn->u.st.v);
    char b1[96], b2[96];
    if (!dim_eq(c.st[0], want))
        ev_error(in, fv->fn->u.st.v, "rock: the %s law gives %s, not %s", what,
                 un_dimname(c.st[0], b1, sizeof b1), un_dimname(want, b2, sizeof b2));
    if (to_core != 1.0) {
        emit(&c, at, DRL_OP_CONST, to_core);
        emit(&c, at, DRL_OP_MUL, 0);
    }
    drl_err err;
    bi_core(in, at, "rock", drl_expr_check(e, &err), &err);
    return e;
}

/* rock's fields: what it takes and drl help's text */
#define ROCK_FIELDS(X)                                                       \
    X("name", "a string", "shown in logs and reports; default \"rock\"")   \
    X("a1", "a number", "R = a1 W^a2 N^a3, ft/hr (W psi, N rpm)")          \
    X("a2", "a number", "the rop law's W exponent")                        \
    X("a3", "a number", "the rop law's N exponent")                        \
    X("a4", "a number", "data only (stratdata2.txt); default 0")           \
    X("a5", "a number", "data only; default 0")                            \
    X("a6", "a number", "Pdist = a6 W^a7, psi")                             \
    X("a7", "a number", "the pdist law's W exponent")                      \
    X("a8", "a number", "R/N = a8 W^a9 N^a10, in/rev; must be a1/5")       \
    X("a9", "a number", "must be a2")                                      \
    X("a10", "a number", "must be a3 - 1")                                 \
    X("rop", "a fn of (w, n)", "a law in place of a1..a3, ft/hr")          \
    X("pdist", "a fn of (w, n)", "a law in place of a6, a7, psi")          \
    X("rn", "a fn of (w, n)", "a law in place of a8..a10, in/rev; R/(5N)")
static const ev_fdoc rock_fd[] = {ROCK_FIELDS(EV_FDOC)};

static value b_rock(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    BI_BEGIN("rock");
    drl_rock *r = bi_mkobj(in, call, sizeof *r);
    static const struct { const char *f; int first, last; dim d; double k; }
        lawf[3] = {{"rop", 1, 3, {{1, -1, 0, 0, 0, 0, 0}}, 3600.0},
                   {"pdist", 6, 7, {{0, 0, 1, 0, 0, 0, 0}}, 1.0},
                   {"rn", 8, 10, {{1, 0, 0, -1, 0, 0, 0}}, 12.0}};
    int has_law[11] = {0};
    const drl_expr **slot[3] = {&r->rop_law, &r->pdist_law, &r->rn_law};
    for (int j = 0; j < 3; j++) {
        int i = bi_find(&a, lawf[j].f, -1);
        if (i < 0) continue;
        *slot[j] = compile_law(in, bi_where(&a, i), &argv[i], lawf[j].f, lawf[j].d,
                               lawf[j].k);
        for (int q = lawf[j].first; q <= lawf[j].last; q++) has_law[q] = 1;
    }
    int ni = bi_find(&a, "name", -1);
    if (ni >= 0) {
        if (argv[ni].k != V_STR) ev_error(in, bi_where(&a, ni), "rock: 'name' is a string");
        snprintf(r->name, sizeof r->name, "%.*s", argv[ni].slen, argv[ni].s);
    } else {
        snprintf(r->name, sizeof r->name, "rock");
    }
    static const char *const an[11] = {"", "a1", "a2", "a3", "a4", "a5", "a6",
                                       "a7", "a8", "a9", "a10"};
    for (int i = 1; i <= 10; i++)
        r->a[i] = (i == 4 || i == 5 || has_law[i])
                      ? bi_num_or(&a, an[i], -1, DIM_NONE, 0)
                      : bi_num(&a, an[i], -1, DIM_NONE);
    bi_done_fdocs(&a, rock_fd, EV_COUNT(rock_fd));
    drl_err e;
    bi_core(in, call, "rock", drl_rock_check(r, &e), &e);
    if (!in->nan_arg) rock_sane(in, call, r);
    /* an R/N that is not R/(5N) logs a signal the controller reads and the
     * rop does not bear out: refused, not warned (a run would go on) */
    if (!in->nan_arg && drl_rock_consistent(r, &e))
        ev_error(in, call, "rock: %s", e.msg);
    return bi_objv(O_ROCK, r);
}

static value b_layers(interp *in, const node *call, int argc,
                      const value *argv, const char *const *names,
                      const int *nlens)
{
    BI_BEGIN("layers");
    double th = bi_num(&a, "thickness", 0, DIM_FT);
    const value *l = bi_need(&a, "rocks", 1);
    double top = num_in_or(&a, "from", 2, DIM_FT, 0, &BI_DEPTH);
    bi_done(&a, "thickness, rocks and from");
    if (!(th > 0))
        ev_error(in, bi_where(&a, 0), "layers: thickness must be positive");
    arg_in(&a, "thickness", 0, th, &B_THICK);
    if (l->k != V_LIST || l->n == 0)
        ev_error(in, bi_where(&a, 1), "layers: 'rocks' is a list of rocks");
    bi_within(in, call, "layers: the last layer's top", top + (l->n - 1) * th,
              &BI_DEPTH);
    drl_strata *s = bi_mkobj(in, call, sizeof *s);
    drl_strata_clear(s);
    for (int i = 0; i < l->n; i++) {
        drl_rock *r = ev_want_obj(in, l->items[i].at ? l->items[i].at : call,
                                  &l->items[i], O_ROCK, "layers: each rock");
        drl_err e;
        bi_core(in, call, "layers", drl_strata_add(s, top + i * th, r, &e), &e);
    }
    s->bottom = top + l->n * th; /* the stack's end: runs warn below it */
    return bi_objv(O_STRATA, s);
}

static value b_table(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    (void)names;
    (void)nlens;
    if (argc != 1 || argv[0].k != V_REC || !argv[0].tkeys)
        ev_error(in, call, "table: expected rows 'top: rock', as in "
                 "'table { 0 ft: bankston_fork, 1 ft: sandy_shale }'");
    const value *r = &argv[0];
    drl_strata *s = bi_mkobj(in, call, sizeof *s);
    drl_strata_clear(s);
    for (int i = 0; i < r->n; i++) {
        double top = want_in(in, r->tkeys[i].at, &r->tkeys[i], DIM_FT,
                             "table: a layer's top", &BI_DEPTH);
        drl_rock *rk = ev_want_obj(in, r->items[i].at, &r->items[i], O_ROCK,
                                   "table: a layer's rock");
        drl_err e;
        if (drl_strata_add(s, top, rk, &e))
            ev_error(in, r->tkeys[i].at, "table: %s", e.msg);
    }
    return bi_objv(O_STRATA, s);
}

static value b_stratdata(interp *in, const node *call, int argc,
                         const value *argv, const char *const *names,
                         const int *nlens)
{
    BI_BEGIN("stratdata");
    const value *p = bi_need(&a, "file", 0);
    bi_done(&a, "file");
    if (p->k != V_STR) ev_error(in, call, "stratdata: 'file' is a string");
    char *rel = ar_strndup(&in->a, p->s, (size_t)p->slen);
    if (!rel) ev_oom(in, call);
    const char *path = ev_script_path(in, call, rel);
    const srcfile *f;
    ev_load_file(in, call, path, &f);
    drl_strata *s = bi_mkobj(in, call, sizeof *s);
    drl_err e;
    if (drl_strata_parse(s, f->text, path, &e)) {
        in->status = DRL_SCRIPT_ERROR;
        ev_error(in, call, "%s", e.msg);
    }
    for (int i = 0; i < s->n; i++) {
        char what[80];
        snprintf(what, sizeof what, "stratdata: layer %d's top", i + 1);
        bi_within(in, call, what, s->top[i], &BI_DEPTH);
        rock_sane(in, call, &s->rock[i]);
        if (drl_rock_consistent(&s->rock[i], &e))
            ev_error(in, call, "stratdata: %s: %s", path, e.msg);
    }
    return bi_objv(O_STRATA, s);
}

/* ------------------------------------------------------- dynamics */

static value b_lag1(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    BI_BEGIN("lag1");
    double k = num_in(&a, "gain", 0, DIM_NONE, &B_AGAIN);
    double tau = num_in(&a, "tau", 1, DIM_S, &B_TAU);
    double th = num_in_or(&a, "delay", 2, DIM_S, 0, &B_TAU);
    double ts = num_in_or(&a, "ts", 3, DIM_S, 1.0 / 400, &B_TS);
    bi_done(&a, "gain, tau, delay and ts");
    drl_tf *tf = bi_mkobj(in, call, sizeof *tf);
    drl_err e;
    bi_core(in, call, "lag1", drl_tf_lag1(tf, k, tau, th, ts, &e), &e);
    return bi_objv(O_TF, tf);
}

static value b_lag2(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    BI_BEGIN("lag2");
    double k = num_in(&a, "gain", 0, DIM_NONE, &B_AGAIN);
    double wn = num_in(&a, "wn", 1, DIM_HZ, &B_WN);
    double z = num_in(&a, "zeta", 2, DIM_NONE, &B_ZETA);
    double th = num_in_or(&a, "delay", 3, DIM_S, 0, &B_TAU);
    double ts = num_in_or(&a, "ts", 4, DIM_S, 1.0 / 400, &B_TS);
    bi_done(&a, "gain, wn (rad/s), zeta, delay and ts");
    drl_tf *tf = bi_mkobj(in, call, sizeof *tf);
    drl_err e;
    bi_core(in, call, "lag2", drl_tf_lag2(tf, k, wn, z, th, ts, &e), &e);
    return bi_objv(O_TF, tf);
}

static value b_two_modes(interp *in, const node *call, int argc,
                         const value *argv, const char *const *names,
                         const int *nlens)
{
    BI_BEGIN("two_modes");
    double k = num_in(&a, "gain", 0, DIM_NONE, &B_AGAIN);
    double t1 = num_in(&a, "tau1", 1, DIM_S, &B_TAU);
    double t2 = num_in(&a, "tau2", 2, DIM_S, &B_TAU);
    double c = bi_num(&a, "share", 3, DIM_NONE);
    double ts = num_in_or(&a, "ts", 4, DIM_S, 1.0 / 400, &B_TS);
    bi_done(&a, "gain, tau1, tau2, share (of tau2) and ts");
    if (!(c >= 0 && c <= 1))
        ev_error(in, call, "two_modes: 'share' must be 0 to 1, got %g", c);
    drl_tf f, s;
    drl_tf *tf = bi_mkobj(in, call, sizeof *tf);
    drl_err e;
    bi_core(in, call, "two_modes", drl_tf_lag1(&f, k * (1 - c), t1, 0, ts, &e), &e);
    bi_core(in, call, "two_modes", drl_tf_lag1(&s, k * c, t2, 0, ts, &e), &e);
    bi_core(in, call, "two_modes", drl_tf_parallel(tf, &f, &s, &e), &e);
    return bi_objv(O_TF, tf);
}

static int num_list(interp *in, const node *at, const value *v, double *out,
                    int max, const char *what)
{
    if (v->k != V_LIST)
        ev_error(in, at, "%s: expected a list of numbers", what);
    if (v->n > max) ev_error(in, at, "%s: at most %d coefficients", what, max);
    for (int i = 0; i < v->n; i++)
        out[i] = ev_want_num(in, v->items[i].at ? v->items[i].at : at,
                             &v->items[i], DIM_NONE, what);
    return v->n;
}

static value b_ztf(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    BI_BEGIN("ztf");
    double nu[DRL_TF_MAXORD + 1], de[DRL_TF_MAXORD + 1];
    int inum = bi_find(&a, "num", 0), iden = bi_find(&a, "den", 1);
    if (inum < 0 || iden < 0) ev_error(in, call, "ztf: needs 'num' and 'den'");
    int nn = num_list(in, bi_where(&a, inum), &argv[inum], nu, DRL_TF_MAXORD + 1,
                      "ztf: 'num'");
    int nd = num_list(in, bi_where(&a, iden), &argv[iden], de, DRL_TF_MAXORD + 1,
                      "ztf: 'den'");
    double ts = num_in(&a, "ts", 2, DIM_S, &B_TS);
    double dl = bi_num_or(&a, "delay", 3, DIM_NONE, 0);
    bi_done(&a, "num, den (in powers of 1/z), ts and delay (samples)");
    if (dl != floor(dl) || dl < 0 || dl > DRL_DELAY_MAX)
        ev_error(in, call, "ztf: 'delay' is a whole number of samples, 0 to %d",
                 DRL_DELAY_MAX);
    drl_tf *tf = bi_mkobj(in, call, sizeof *tf);
    drl_err e;
    bi_core(in, call, "ztf", drl_tf_init(tf, nu, nn, de, nd, (int)dl, ts, &e), &e);
    return bi_objv(O_TF, tf);
}

/* Actuators and drills are kept as their description (a few hundred
 * bytes); the runtime blocks, with their input rings, are built per run. */

static drl_status act_build(drl_act *ac, const actspec *s, drl_err *e)
{
    if (s->kind == DRL_ACT_SINGLE) return drl_act_init_single(ac, &s->up, e);
    return drl_act_init_switched(ac, s->kind, &s->up, &s->down, s->deadband, e);
}

/* validate a description the way the core would, on a scratch block */
static void act_check(interp *in, const node *at, const char *fname,
                      const actspec *s)
{
    drl_act *tmp = malloc(sizeof *tmp);
    if (!tmp) ev_oom(in, at);
    drl_err e;
    drl_status st = act_build(tmp, s, &e);
    free(tmp);
    bi_core(in, at, fname, st, &e);
}

static value b_single(interp *in, const node *call, int argc,
                      const value *argv, const char *const *names,
                      const int *nlens)
{
    BI_BEGIN("single");
    drl_tf *tf = bi_obj(&a, "model", 0, O_TF);
    bi_done(&a, "model");
    actspec *ac = bi_mkobj(in, call, sizeof *ac);
    ac->kind = DRL_ACT_SINGLE;
    ac->up = ac->down = *tf;
    act_check(in, call, "single", ac);
    return bi_objv(O_ACT, ac);
}

/* the record builtins' fields: what each takes (bi_done_fdocs) and drl
 * help's text */
#define SWITCHED_FIELDS(X)                                                   \
    X("up", "a tf", "the model while the input is above the output")       \
    X("down", "a tf", "the model while it is below")                       \
    X("deadband", "a pressure (psi) or a speed (rpm)", "no switch within "  \
      "it; default 0")                                                       \
    X("mode", "thesis or bumpless", "how the models hand over; default thesis")
#define DRILL_FIELDS(X)                                                      \
    X("feed", "an actuator", "the feed (pull-down) actuator, psi")         \
    X("rotary", "an actuator", "the rotary actuator, rpm")                 \
    X("droop", "rpm/psi", "bit loading: rpm lost per psi of Prot; default 0") \
    X("c0", "a pressure (psi)", "Prot = Pdist + c0 + c1 N; default 325 psi") \
    X("c1", "psi/rpm", "default 1.8443 psi/rpm")                          \
    X("bit_load", "lbf/psi", "bit load per psi of feed: a log's wob to W; " \
      "default 37.5 lbf/psi")                                                \
    X("torque_per_psi", "ft*lbf/psi", "torque per psi of Prot: a log's "    \
      "torque to Prot; default 6.25 ft*lbf/psi")
#define PIV_FIELDS(X)                                                        \
    X("kp", "a number", "proportional gain")                               \
    X("ki", "a number", "integral gain")                                   \
    X("kv", "a number", "velocity gain; default 0")                        \
    X("k", "a number", "overall gain (Eq. 21); default 8")                 \
    X("tau", "a time (s)", "velocity-path filter; default 50 ms")          \
    X("ts", "a time (s)", "sample period; default 20 ms")                  \
    X("umin", "a pressure (psi)", "command floor; default 0 psi")          \
    X("umax", "a pressure (psi)", "command ceiling; default 4600 psi")     \
    X("imin", "a pressure (psi)", "integrator floor; default 0 psi")       \
    X("imax", "a pressure (psi)", "integrator ceiling; default umax")      \
    X("preload", "a pressure (psi)", "the integrator's start; default imin") \
    X("vmax", "a pressure (psi)", "velocity-path limit; default 0: none")  \
    X("antiwindup", "none, clamp, backcalc or conditional", "default clamp") \
    X("tt", "a time (s)", "backcalc's tracking time; default 1 s")         \
    X("band", "a number", "conditional's error band; default none")        \
    X("ki_per_sample", "true or false", "ki per sample, not per second; "   \
      "default false")
#define PRESETS_FIELDS(X)                                                    \
    X("rn_max", "in/rev", "above it Prot control hands back to R/N")       \
    X("rn_set", "in/rev", "the R/N set-point")                             \
    X("pr_max", "a pressure (psi)", "above it (with R/N low) Prot control " \
      "takes over")                                                          \
    X("pr_set", "a pressure (psi)", "the Prot set-point")
#define RN_PROT_FIELDS(X)                                                    \
    X("rn", "a piv", "the R/N loop")                                       \
    X("prot", "a piv", "the Prot loop")                                    \
    X("presets", "presets", "the switching presets")                       \
    X("logic", "plain or section_7_4", "the switching logic; default plain") \
    X("bumpless", "true or false", "the idle loop tracks the command; "     \
      "default false")
static const ev_fdoc switched_fd[] = {SWITCHED_FIELDS(EV_FDOC)};
static const ev_fdoc drill_fd[] = {DRILL_FIELDS(EV_FDOC)};
static const ev_fdoc piv_fd[] = {PIV_FIELDS(EV_FDOC)};
static const ev_fdoc presets_fd[] = {PRESETS_FIELDS(EV_FDOC)};
static const ev_fdoc rn_prot_fd[] = {RN_PROT_FIELDS(EV_FDOC)};

static value b_switched(interp *in, const node *call, int argc,
                        const value *argv, const char *const *names,
                        const int *nlens)
{
    BI_BEGIN("switched");
    drl_tf *up = bi_obj(&a, "up", 0, O_TF);
    drl_tf *dn = bi_obj(&a, "down", 1, O_TF);
    int idb = bi_find(&a, "deadband", 2);
    double db = 0;
    if (idb >= 0) {
        const value *v = &argv[idb];
        if (v->k != V_NUM) ev_error(in, bi_where(&a, idb), "switched: 'deadband' is a quantity");
        /* in the units of the actuated signal: psi for feed, rpm for rotary */
        if (dim_eq(v->d, DIM_PSI) || dim_none(v->d))
            db = arg_in(&a, "deadband", 2, v->x, &BI_PSI);
        else if (dim_eq(v->d, DIM_RPM))
            db = arg_in(&a, "deadband", 2, v->x * 60.0, &BI_RPM);
        else ev_error(in, bi_where(&a, idb), "switched: 'deadband' is in psi or rpm");
    }
    drl_act_kind kind = DRL_ACT_THESIS;
    int im = bi_find(&a, "mode", 3);
    if (im >= 0) {
        if (ev_sym_is(&argv[im], "thesis")) kind = DRL_ACT_THESIS;
        else if (ev_sym_is(&argv[im], "bumpless")) kind = DRL_ACT_BUMPLESS;
        else ev_error(in, bi_where(&a, im), "switched: 'mode' is thesis or bumpless");
    }
    bi_done_fdocs(&a, switched_fd, EV_COUNT(switched_fd));
    actspec *ac = bi_mkobj(in, call, sizeof *ac);
    ac->kind = kind;
    ac->up = *up;
    ac->down = *dn;
    ac->deadband = db;
    act_check(in, call, "switched", ac);
    return bi_objv(O_ACT, ac);
}

static value b_drill(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    BI_BEGIN("drill");
    drillspec *d = bi_mkobj(in, call, sizeof *d);
    d->feed = *(actspec *)bi_obj(&a, "feed", 0, O_ACT);
    d->rot = *(actspec *)bi_obj(&a, "rotary", 1, O_ACT);
    for (int k = 0; k < 2; k++) {
        int i = bi_find(&a, k ? "rotary" : "feed", k);
        const node *at = i >= 0 ? argv[i].at : NULL;
        if (!at || at->k != N_NAME) continue;
        *(k ? &d->rot_name : &d->feed_name) = at->u.str.s;
        *(k ? &d->rot_nlen : &d->feed_nlen) = at->u.str.len;
    }
    drl_plantcfg_default(&d->cfg);
    d->cfg.droop = bi_num_or(&a, "droop", 2, DIM_RPMPSI, 0) * 60.0;
    d->cfg.c0 = num_in_or(&a, "c0", -1, DIM_PSI, d->cfg.c0, &B_C0);
    /* psi per rpm: canonical psi s/rev is 60 times the core's psi/rpm */
    d->cfg.c1 = bi_num_or(&a, "c1", -1, dim_div(DIM_PSI, DIM_RPM), d->cfg.c1 * 60.0) / 60.0;
    /* canonical lbf/psi and ft*lbf/psi are the core's units */
    dim force = {{0, 0, 0, 0, 1, 0, 0}}, torque = {{1, 0, 0, 0, 1, 0, 0}};
    d->cfg.lbf_per_psi = num_in_or(&a, "bit_load", -1, dim_div(force, DIM_PSI),
                                   d->cfg.lbf_per_psi, &B_BITLOAD);
    d->cfg.ftlbf_per_psi = num_in_or(&a, "torque_per_psi", -1,
                                     dim_div(torque, DIM_PSI),
                                     d->cfg.ftlbf_per_psi, &B_TQPSI);
    bi_done_fdocs(&a, drill_fd, EV_COUNT(drill_fd));
    if (!(d->cfg.droop >= 0) || !isfinite(d->cfg.droop))
        ev_error(in, call, "drill: 'droop' must be zero or positive");
    arg_in(&a, "droop", 2, d->cfg.droop, &B_DROOP);
    arg_in(&a, "c1", -1, d->cfg.c1, &B_C1);
    return bi_objv(O_DRILL, d);
}

/* ------------------------------------------------------- control */

static value b_piv(interp *in, const node *call, int argc, const value *argv,
                   const char *const *names, const int *nlens)
{
    BI_BEGIN("piv");
    drl_recon rc;
    drl_recon_default(&rc);
    drl_pivcfg *c = bi_mkobj(in, call, sizeof *c);
    drl_pivcfg_default(c);
    c->kp = num_in(&a, "kp", 0, DIM_NONE, &B_GAIN);
    c->ki = num_in(&a, "ki", 1, DIM_NONE, &B_GAIN);
    c->kv = num_in_or(&a, "kv", 2, DIM_NONE, 0, &B_GAIN);
    c->k = num_in_or(&a, "k", -1, DIM_NONE, rc.k_rn, &B_GAIN);
    c->tau = num_in_or(&a, "tau", -1, DIM_S, rc.tau_rn, &B_TAU);
    c->ts = num_in_or(&a, "ts", -1, DIM_S, rc.ctl_ts, &B_TS);
    /* limits are not bounded: one beyond reach only never binds (a plain
     * PI loop for tests); the integrator's start is a feed pressure */
    c->umin = bi_num_or(&a, "umin", -1, DIM_PSI, 0);
    c->umax = bi_num_or(&a, "umax", -1, DIM_PSI, rc.umax);
    c->imin = bi_num_or(&a, "imin", -1, DIM_PSI, 0);
    c->imax = bi_num_or(&a, "imax", -1, DIM_PSI, c->umax);
    c->preload = num_in_or(&a, "preload", -1, DIM_PSI, c->imin, &BI_PSI);
    c->vmax = bi_num_or(&a, "vmax", -1, DIM_PSI, 0);
    c->tt = num_in_or(&a, "tt", -1, DIM_S, 1.0, &B_TAU);
    c->cond_band = bi_num_or(&a, "band", -1, DIM_NONE, INFINITY);
    c->aw = DRL_AW_CLAMP;
    int iaw = bi_find(&a, "antiwindup", -1);
    if (iaw >= 0) {
        const value *v = &argv[iaw];
        if (ev_sym_is(v, "none")) c->aw = DRL_AW_NONE;
        else if (ev_sym_is(v, "clamp")) c->aw = DRL_AW_CLAMP;
        else if (ev_sym_is(v, "backcalc")) c->aw = DRL_AW_BACKCALC;
        else if (ev_sym_is(v, "conditional")) c->aw = DRL_AW_CONDITIONAL;
        else ev_error(in, bi_where(&a, iaw), "piv: 'antiwindup' is none, clamp, "
                      "backcalc or conditional");
    }
    int ips = bi_find(&a, "ki_per_sample", -1);
    if (ips >= 0) {
        if (argv[ips].k != V_BOOL)
            ev_error(in, bi_where(&a, ips), "piv: 'ki_per_sample' is true or false");
        c->ki_per_sample = argv[ips].b;
    }
    bi_done_fdocs(&a, piv_fd, EV_COUNT(piv_fd));
    drl_piv tmp;
    drl_err e;
    bi_core(in, call, "piv", drl_piv_init(&tmp, c, &e), &e);
    return bi_objv(O_PIV, c);
}

static value b_presets(interp *in, const node *call, int argc,
                       const value *argv, const char *const *names,
                       const int *nlens)
{
    BI_BEGIN("presets");
    drl_presets *p = bi_mkobj(in, call, sizeof *p);
    p->rn_max = arg_in(&a, "rn_max", 0, bi_num(&a, "rn_max", 0, DIM_INREV) * 12.0,
                       &B_RN);
    p->rn_set = arg_in(&a, "rn_set", 1, bi_num(&a, "rn_set", 1, DIM_INREV) * 12.0,
                       &B_RN);
    p->pr_max = bi_num(&a, "pr_max", 2, DIM_PSI);
    p->pr_set = bi_num(&a, "pr_set", 3, DIM_PSI);
    bi_done_fdocs(&a, presets_fd, EV_COUNT(presets_fd));
    /* a pr_max past any drill's pressure says Prot control never engages
     * (a loop under test); then pr_set, its set-point, is never used */
    if (p->pr_max <= BI_PSI.hi) arg_in(&a, "pr_set", 3, p->pr_set, &BI_PSI);
    drl_err e;
    bi_core(in, call, "presets", drl_presets_check(p, &e), &e);
    return bi_objv(O_PRESETS, p);
}

/* a controller value is drl_ctlspec: the tuner varies the same description */

static value b_rn_prot(interp *in, const node *call, int argc,
                       const value *argv, const char *const *names,
                       const int *nlens)
{
    BI_BEGIN("rn_prot");
    drl_ctlspec *c = bi_mkobj(in, call, sizeof *c);
    c->rn = *(drl_pivcfg *)bi_obj(&a, "rn", -1, O_PIV);
    c->prot = *(drl_pivcfg *)bi_obj(&a, "prot", -1, O_PIV);
    c->p = *(drl_presets *)bi_obj(&a, "presets", -1, O_PRESETS);
    c->logic = DRL_LOGIC_PLAIN;
    int il = bi_find(&a, "logic", -1);
    if (il >= 0) {
        if (ev_sym_is(&argv[il], "plain")) c->logic = DRL_LOGIC_PLAIN;
        else if (ev_sym_is(&argv[il], "section_7_4")) c->logic = DRL_LOGIC_SEC74;
        else ev_error(in, bi_where(&a, il), "rn_prot: 'logic' is plain or section_7_4");
    }
    int ib = bi_find(&a, "bumpless", -1);
    if (ib >= 0) {
        if (argv[ib].k != V_BOOL)
            ev_error(in, bi_where(&a, ib), "rn_prot: 'bumpless' is true or false");
        c->bumpless = argv[ib].b;
    }
    bi_done_fdocs(&a, rn_prot_fd, EV_COUNT(rn_prot_fd));
    drl_ctl tmp;
    drl_err e;
    bi_core(in, call, "rn_prot",
         drl_ctl_init(&tmp, &c->rn, &c->prot, &c->p, c->logic, c->bumpless, &e),
         &e);
    return bi_objv(O_CTL, c);
}

static value b_steps(interp *in, const node *call, int argc, const value *argv,
                     const char *const *names, const int *nlens)
{
    (void)names;
    (void)nlens;
    if (argc != 1 || argv[0].k != V_REC || !argv[0].tkeys)
        ev_error(in, call, "steps: expected rows 'at: value', as in "
                 "'steps { 0 s: 0 psi, 18 s: 275 psi }'");
    const value *r = &argv[0];
    if (r->n > DRL_SCHED_MAX)
        ev_error(in, call, "steps: at most %d steps", DRL_SCHED_MAX);
    double x[DRL_SCHED_MAX], v[DRL_SCHED_MAX];
    int by_depth = r->tkeys[0].k == V_NUM && dim_eq(r->tkeys[0].d, DIM_FT);
    dim vd = r->items[0].k == V_NUM ? r->items[0].d : DIM_NONE;
    if (!dim_eq(vd, DIM_PSI) && !dim_eq(vd, DIM_RPM))
        ev_error(in, r->items[0].at, "steps: values are feed (psi) or rpm");
    for (int i = 0; i < r->n; i++) {
        x[i] = want_in(in, r->tkeys[i].at, &r->tkeys[i],
                       by_depth ? DIM_FT : DIM_S,
                       by_depth ? "steps: a depth" : "steps: a time",
                       by_depth ? &BI_DEPTH : &B_TIME);
        v[i] = ev_want_num(in, r->items[i].at, &r->items[i], vd, "steps: a value");
        if (dim_eq(vd, DIM_RPM)) v[i] *= 60.0;
        int rpm = dim_eq(vd, DIM_RPM);
        bi_within(in, r->items[i].at, "steps: a value", v[i],
                  rpm ? &BI_RPM : &BI_PSI);
    }
    drl_sched *s = bi_mkobj(in, call, sizeof *s);
    drl_err e;
    bi_core(in, call, "steps", drl_sched_init(s, by_depth, x, v, r->n, &e), &e);
    value o = bi_objv(O_SCHED, s);
    o.d = vd; /* what it drives */
    return o;
}

/* ------------------------------------------------------- tuning */

static value b_logscale(interp *in, const node *call, int argc,
                        const value *argv, const char *const *names,
                        const int *nlens)
{
    BI_BEGIN("logscale");
    const value *r = bi_need(&a, "range", 0);
    bi_done(&a, "range");
    if (r->k != V_RANGE)
        ev_error(in, bi_where(&a, 0), "logscale: expected a range such as '100 .. "
                 "20000'");
    value v = *r;
    v.b = 1;
    return v;
}

static value b_random_strata(interp *in, const node *call, int argc,
                             const value *argv, const char *const *names,
                             const int *nlens)
{
    BI_BEGIN("random_strata");
    const value *l = bi_need(&a, "rocks", 0);
    int ic = bi_find(&a, "count", 1), is = bi_find(&a, "seed", 2),
        il = bi_find(&a, "layers", 3), it = bi_find(&a, "thickness", 4);
    bi_done(&a, "rocks, count, seed, layers and thickness");
    if (l->k != V_LIST || l->n == 0)
        ev_error(in, bi_where(&a, 0), "random_strata: 'rocks' is a list of rocks");
    double cnt = ic >= 0 ? ev_want_num(in, bi_where(&a, ic), &argv[ic], DIM_NONE,
                                       "random_strata: 'count'") : 1;
    double seed = is >= 0 ? ev_want_num(in, bi_where(&a, is), &argv[is], DIM_NONE,
                                        "random_strata: 'seed'") : 1;
    double nl = il >= 0 ? ev_want_num(in, bi_where(&a, il), &argv[il], DIM_NONE,
                                      "random_strata: 'layers'") : 5;
    if (!(cnt >= 1 && cnt <= 256 && cnt == floor(cnt)))
        ev_error(in, bi_where(&a, ic), "random_strata: 'count' is a whole number "
                 "from 1 to 256");
    if (!(seed >= 0 && seed <= 1e15 && seed == floor(seed)))
        ev_error(in, bi_where(&a, is), "random_strata: 'seed' is a whole number "
                 "from 0");
    if (!(nl >= 1 && nl <= DRL_STRATA_MAX && nl == floor(nl)))
        ev_error(in, bi_where(&a, il), "random_strata: 'layers' is a whole number "
                 "from 1 to %d", DRL_STRATA_MAX);
    double tmin = 0.5, tmax = 1.5;
    if (it >= 0) {
        const value *t = &argv[it];
        if (t->k != V_RANGE)
            ev_error(in, bi_where(&a, it), "random_strata: 'thickness' is a range "
                     "such as '0.5 ft .. 1.5 ft'");
        value lo = ev_num(t->x, t->d), hi = ev_num(t->hi, t->d);
        tmin = want_in(in, bi_where(&a, it), &lo, DIM_FT,
                       "random_strata: 'thickness'", &B_THICK);
        tmax = want_in(in, bi_where(&a, it), &hi, DIM_FT,
                       "random_strata: 'thickness'", &B_THICK);
    }
    drl_rock *rocks = ar_alloc(&in->a, (size_t)l->n * sizeof *rocks);
    if (!rocks) ev_oom(in, call);
    for (int i = 0; i < l->n; i++)
        rocks[i] = *(drl_rock *)ev_want_obj(in, l->items[i].at ? l->items[i].at
                                                                : call,
                                            &l->items[i], O_ROCK,
                                            "random_strata: each rock");
    int n = (int)cnt;
    value out = ev_nil();
    out.k = V_LIST;
    out.n = n;
    out.items = ar_alloc(&in->a, (size_t)n * sizeof(value));
    if (!out.items) ev_oom(in, call);
    unsigned long long state = (unsigned long long)seed;
    for (int i = 0; i < n; i++) {
        drl_strata *s = bi_mkobj(in, call, sizeof *s);
        drl_err e;
        bi_core(in, call, "random_strata",
             drl_strata_random(s, rocks, l->n, (int)nl, tmin, tmax, &state, &e),
             &e);
        out.items[i] = bi_objv(O_STRATA, s);
        out.items[i].at = call;
    }
    return out;
}

void lp_drill_build(interp *in, const node *at, const void *drill,
                    drl_drill *dr)
{
    const drillspec *ds = drill;
    drl_err e;
    dr->cfg = ds->cfg;
    bi_core(in, at, "run", act_build(&dr->feed, &ds->feed, &e), &e);
    bi_core(in, at, "run", act_build(&dr->rot, &ds->rot, &e), &e);
}

static const builtin lp_builtins[] = {
    {"rock", "rock { name, a1 .. a10 }",
     "a rock type by the power laws of Tables 6-8: R = a1 W^a2 N^a3, "
     "Pdist = a6 W^a7, R/N = a8 W^a9 N^a10 (= R/(5N))" ROCK_FIELDS(EV_FTEXT),
     b_rock},
    {"layers", "layers(thickness, [rocks], from = 0 ft)",
     "a stratigraphy of equal layers from a depth down", b_layers},
    {"table", "table { top: rock, ... }",
     "a stratigraphy from layer tops", b_table},
    {"stratdata", "stratdata(\"file\")",
     "a stratigraphy from a stratdata2.txt-style table (depth, A1..A10)",
     b_stratdata},
    {"lag1", "lag1(gain, tau, delay = 0 s, ts = 2.5 ms)",
     "a first-order lag with transport delay, discretised (ZOH)", b_lag1},
    {"lag2", "lag2(gain, wn, zeta, delay = 0 s, ts = 2.5 ms)",
     "a second-order lag (wn in rad/s), discretised (ZOH)", b_lag2},
    {"two_modes", "two_modes(gain, tau1, tau2, share, ts = 2.5 ms)",
     "a fast first-order mode plus a slow one carrying 'share' of the gain",
     b_two_modes},
    {"ztf", "ztf(num = [...], den = [...], ts, delay = 0)",
     "a transfer function by its z-domain coefficients", b_ztf},
    {"single", "single(model)", "an actuator of one model", b_single},
    {"switched", "switched { up, down, deadband, mode = thesis }",
     "an actuator with increase and decrease models picked by the sign of "
     "(input - output); mode thesis or bumpless" SWITCHED_FIELDS(EV_FTEXT),
     b_switched},
    {"drill", "drill { feed, rotary, droop = 0 rpm/psi, c0, c1 }",
     "a drill: feed and rotary actuators and the bit-loading droop"
     DRILL_FIELDS(EV_FTEXT), b_drill},
    {"piv", "piv(kp, ki, kv = 0, k = 8, tau = 50 ms, ts = 20 ms, ...)",
     "a PIV loop (Eq. 21) with limits, anti-windup, preload"
     PIV_FIELDS(EV_FTEXT), b_piv},
    {"presets", "presets { rn_max, rn_set, pr_max, pr_set }",
     "the switching presets of Section 7.2" PRESETS_FIELDS(EV_FTEXT),
     b_presets},
    {"rn_prot", "rn_prot { rn, prot, presets, logic = plain, bumpless }",
     "the R/N <-> Prot controller; logic plain or section_7_4"
     RN_PROT_FIELDS(EV_FTEXT), b_rn_prot},
    {"steps", "steps { at: value, ... }",
     "a step schedule of feed (psi) or rpm, by time (s) or depth (ft)",
     b_steps},
    {"logscale", "logscale(lo .. hi)",
     "a tuned parameter's range searched by its logarithm (gains that span "
     "decades)", b_logscale},
    {"random_strata",
     "random_strata([rocks], count = 1, seed = 1, layers = 5, thickness = "
     "0.5 ft .. 1.5 ft)",
     "a list of generated stratigraphies: random rocks and thicknesses, the "
     "same for the same seed", b_random_strata},
};

const ev_lib lp_lib = {lp_builtins, EV_COUNT(lp_builtins), NULL, 0};
