/* parse.c - recursive-descent parser for .drl; each function carries its
 * grammar rule (lang/grammar.ebnf) */
#include <setjmp.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "syntax.h"

#define PS_MAXDEPTH 200
#define PS_MAXERR 20

typedef struct {
    arena *a;
    const srcfile *f;
    lexer lx;
    token tok, peek;
    int have_peek;
    const char *prev_end; /* end of the last consumed token */
    int prev_line, prev_col; /* where it ended (end-of-input errors) */
    ps_err_fn err;
    void *ctx;
    int nerr;
    int depth;
    int no_brace_call; /* in a for header '{' opens the body, not a record */
    int brace_level;   /* ...unless inside brackets opened in the header */
    int quiet;         /* after a lexical error, until the next statement */
    int repl;          /* bare expressions show their value */
    int eof_error;     /* the first error was at the end of input */
    jmp_buf jb;
} parser;

static const char *const kinds[] = {"rock", "strata", "tf", "actuator", "drill",
                                    "piv", "presets", "controller", "schedule",
                                    "model", "driver", "guard"};

static void perr(parser *p, int line, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void perr(parser *p, int line, int col, const char *fmt, ...)
{
    if (p->quiet) return; /* a lexical error's knock-on effects */
    if (p->nerr == 0 && p->tok.t == T_EOF) p->eof_error = 1;
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (p->nerr < PS_MAXERR)
        p->err(p->ctx, p->f, line, col, msg);
    else if (p->nerr == PS_MAXERR) { /* one more: say so, and stop there */
        snprintf(msg, sizeof msg, "too many errors: stopped after the first %d",
                 PS_MAXERR);
        p->err(p->ctx, p->f, line, col, msg);
    }
    p->nerr++;
}

/* an error ends the statement: report it and unwind to the statement loop */
static void fail(parser *p, const token *t, const char *fmt, ...)
    __attribute__((format(printf, 3, 4), noreturn));
static void fail(parser *p, const token *t, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* at the end of input, point just past the last token, on its line */
    if (t->t == T_EOF && p->prev_line > 0)
        perr(p, p->prev_line, p->prev_col, "%s", msg);
    else
        perr(p, t->line, t->col, "%s", msg);
    longjmp(p->jb, 1);
}

/* a loop, not a recursion: a line of 60 000 bad characters is 60 000
 * bad tokens (the lexer skips each one's text) */
static token lex1(parser *p)
{
    for (;;) {
        token t = lx_next(&p->lx);
        if (t.t != T_BAD) return t;
        int eof = p->eof_error;
        perr(p, t.line, t.col, "%s", p->lx.err);
        /* a bad character is not the end of input: more lines cannot cure
         * it (the REPL would wait for them, and re-read them all) */
        p->eof_error = eof;
        p->quiet = 1; /* what follows in this statement only echoes it */
    }
}

static void next(parser *p)
{
    p->prev_end = p->tok.p + p->tok.len;
    if (p->tok.t != T_NL && p->tok.t != T_EOF) {
        p->prev_line = p->tok.line;
        p->prev_col = p->tok.col + p->tok.len;
    }
    if (p->have_peek) {
        p->tok = p->peek;
        p->have_peek = 0;
    } else {
        p->tok = lex1(p);
    }
}

static const token *peek(parser *p)
{
    if (!p->have_peek) {
        p->peek = lex1(p);
        p->have_peek = 1;
    }
    return &p->peek;
}

static void *alloc(parser *p, size_t n)
{
    void *m = ar_alloc(p->a, n);
    if (!m) fail(p, &p->tok, "script too large: out of memory");
    return m;
}

static node *mknode(parser *p, nkind k, const token *at)
{
    node *n = alloc(p, sizeof *n);
    n->k = k;
    n->f = p->f;
    n->line = at->line;
    n->col = at->col;
    n->src = at->p;
    return n;
}

static void finish(parser *p, node *n) { n->srclen = (int)(p->prev_end - n->src); }

static void describe(const token *t, char *buf, size_t n)
{
    if (t->t == T_NAME || t->t == T_NUM)
        snprintf(buf, n, "'%.*s'", t->len > 40 ? 40 : t->len, t->p);
    else if (t->t == T_STR)
        snprintf(buf, n, "a string");
    else
        snprintf(buf, n, "%s", tok_name(t->t));
}

static void expect(parser *p, toktype t, const char *what)
{
    if (p->tok.t != t) {
        char got[64];
        describe(&p->tok, got, sizeof got);
        fail(p, &p->tok, "expected %s%s%s, found %s", tok_name(t),
             what ? " " : "", what ? what : "", got);
    }
    next(p);
}

/* between statements: past each separator a lexical error is news again
 * (each of 20 lines of bad characters gets its message) */
static void skip_nl(parser *p)
{
    while (p->tok.t == T_NL || p->tok.t == T_SEMI) {
        p->quiet = 0;
        next(p);
    }
}

/* growable arrays in the arena */
typedef struct { void **v; int n, cap; } vec;
static void push(parser *p, vec *v, void *x)
{
    if (v->n == v->cap) {
        int cap = v->cap ? 2 * v->cap : 8;
        void **nv = alloc(p, (size_t)cap * sizeof *nv);
        if (v->n) memcpy(nv, v->v, (size_t)v->n * sizeof *nv);
        v->v = nv;
        v->cap = cap;
    }
    v->v[v->n++] = x;
}

static node *expr(parser *p);

static void enter(parser *p)
{
    if (++p->depth > PS_MAXDEPTH)
        fail(p, &p->tok, "expression nested deeper than %d", PS_MAXDEPTH);
}

/* list = "[" [ expr { "," expr } [","] ] "]" */
static node *list(parser *p)
{
    node *n = mknode(p, N_LIST, &p->tok);
    token open = p->tok;
    next(p);
    vec v = {0};
    while (p->tok.t != T_RB) {
        if (p->tok.t == T_EOF)
            fail(p, &p->tok, "expected ']' to close '[' at %d:%d, found end "
                 "of input", open.line, open.col);
        item *it = alloc(p, sizeof *it);
        it->v = expr(p);
        push(p, &v, it);
        if (p->tok.t != T_COMMA) break;
        next(p);
    }
    if (p->tok.t != T_RB) {
        char got[64];
        describe(&p->tok, got, sizeof got);
        fail(p, &p->tok, "expected ',' or ']' to close '[' at %d:%d, found %s",
             open.line, open.col, got);
    }
    next(p);
    n->u.list.n = v.n;
    n->u.list.it = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(item));
    for (int i = 0; i < v.n; i++) n->u.list.it[i] = *(item *)v.v[i];
    finish(p, n);
    return n;
}

static unsigned name_hash(const char *s, int n)
{
    unsigned h = 2166136261u;
    for (int i = 0; i < n; i++) h = (h ^ (unsigned char)s[i]) * 16777619u;
    return h;
}

static int is_field(const item *it) { return it->name && it->v->k != N_WHEN; }
static int same_name(const item *a, const item *b)
{
    return a->nlen == b->nlen && !memcmp(a->name, b->name, (size_t)a->nlen);
}

/* 1 + the index of the first field that repeats an earlier one's name, or
 * 0; a field run's 'when' rules are not fields.  Linear (a hash set in the
 * arena), so a record of 100 000 fields checks as fast as it parses. */
static int first_dup(parser *p, const item *it, int n)
{
    if (n < 2) return 0;
    if (n <= 16) {
        for (int i = 1; i < n; i++)
            for (int j = 0; is_field(&it[i]) && j < i; j++)
                if (is_field(&it[j]) && same_name(&it[j], &it[i])) return i + 1;
        return 0;
    }
    unsigned cap = 32;
    while (cap < 2u * (unsigned)n) cap *= 2;
    int *slot = alloc(p, cap * sizeof *slot); /* 1 + item index; 0 empty */
    for (int i = 0; i < n; i++) {
        if (!is_field(&it[i])) continue;
        unsigned h = name_hash(it[i].name, it[i].nlen) & (cap - 1);
        for (; slot[h]; h = (h + 1) & (cap - 1))
            if (same_name(&it[slot[h] - 1], &it[i])) return i + 1;
        slot[h] = i + 1;
    }
    return 0;
}

/* record = "{" [ field { ("," | sep) field } ] "}"
 * field  = ( name | quantity ) ":" expr */
static node *record(parser *p)
{
    node *n = mknode(p, N_REC, &p->tok);
    token open = p->tok;
    next(p);
    vec v = {0};
    for (;;) {
        while (p->tok.t == T_NL || p->tok.t == T_COMMA || p->tok.t == T_SEMI)
            next(p);
        if (p->tok.t == T_RC) break;
        if (p->tok.t == T_EOF)
            fail(p, &p->tok, "expected '}' to close '{' at %d:%d, found end "
                 "of input", open.line, open.col);
        item *it = alloc(p, sizeof *it);
        if (p->tok.t == T_WHEN && peek(p)->t != T_COLON) {
            /* a rule: when cond [for hold]: act */
            node *w = mknode(p, N_WHEN, &p->tok);
            it->name = p->tok.p;
            it->nlen = p->tok.len;
            next(p);
            w->u.when.cond = expr(p);
            if (p->tok.t == T_FOR) {
                next(p);
                w->u.when.hold = expr(p);
            }
            if (p->tok.t != T_COLON) {
                char got[64];
                describe(&p->tok, got, sizeof got);
                fail(p, &p->tok, "expected 'for' and a time, or ':' and the "
                     "action, after the rule's condition, found %s", got);
            }
            next(p);
            while (p->tok.t == T_NL) next(p);
            w->u.when.act = expr(p);
            finish(p, w);
            it->v = w;
            push(p, &v, it);
            if (p->tok.t != T_NL && p->tok.t != T_COMMA && p->tok.t != T_SEMI &&
                p->tok.t != T_RC) {
                char got[64];
                describe(&p->tok, got, sizeof got);
                fail(p, &p->tok, "expected ',', a new line or '}' after a rule, "
                     "found %s", got);
            }
            continue;
        }
        /* a keyword may name a field ("data: log") */
        if ((p->tok.t == T_NAME || (p->tok.t >= T_USE && p->tok.t <= T_REPORT)) &&
            peek(p)->t == T_COLON) {
            it->name = p->tok.p;
            it->nlen = p->tok.len;
            next(p);
        } else if (p->tok.t == T_NUM || p->tok.t == T_MINUS) {
            it->key = expr(p); /* a table row: "0 ft: bankston_fork" */
            if (p->tok.t != T_COLON) {
                char got[64];
                describe(&p->tok, got, sizeof got);
                fail(p, &p->tok, "expected ':' after a table key, found %s",
                     got);
            }
        } else {
            char got[64];
            describe(&p->tok, got, sizeof got);
            fail(p, &p->tok, "expected a field 'name: value' or '}' to close "
                 "'{' at %d:%d, found %s", open.line, open.col, got);
        }
        expect(p, T_COLON, "after the field name");
        while (p->tok.t == T_NL) next(p);
        it->v = expr(p);
        push(p, &v, it);
        if (p->tok.t != T_NL && p->tok.t != T_COMMA && p->tok.t != T_SEMI &&
            p->tok.t != T_RC) {
            char got[64];
            describe(&p->tok, got, sizeof got);
            fail(p, &p->tok, "expected ',', a new line or '}' after a field, "
                 "found %s", got);
        }
    }
    next(p);
    n->u.list.n = v.n;
    n->u.list.it = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(item));
    for (int i = 0; i < v.n; i++) n->u.list.it[i] = *(item *)v.v[i];
    n->u.list.dup = first_dup(p, n->u.list.it, v.n);
    finish(p, n);
    return n;
}

/* call = "(" [ arg { "," arg } [","] ] ")";  arg = [ name "=" ] expr */
static node *call(parser *p, node *fn)
{
    node *n = mknode(p, N_CALL, &p->tok);
    n->line = fn->line;
    n->col = fn->col;
    n->src = fn->src;
    token open = p->tok;
    next(p);
    vec v = {0};
    while (p->tok.t != T_RP) {
        if (p->tok.t == T_EOF)
            fail(p, &p->tok, "expected ')' to close '(' at %d:%d, found end "
                 "of input", open.line, open.col);
        item *it = alloc(p, sizeof *it);
        if (p->tok.t == T_NAME && peek(p)->t == T_EQ) {
            it->name = p->tok.p;
            it->nlen = p->tok.len;
            next(p);
            next(p);
        }
        it->v = expr(p);
        push(p, &v, it);
        if (p->tok.t != T_COMMA) break;
        next(p);
    }
    if (p->tok.t != T_RP) {
        char got[64];
        describe(&p->tok, got, sizeof got);
        fail(p, &p->tok, "expected ',' or ')' to close '(' at %d:%d, found %s",
             open.line, open.col, got);
    }
    next(p);
    n->u.list.fn = fn;
    n->u.list.n = v.n;
    n->u.list.it = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(item));
    for (int i = 0; i < v.n; i++) n->u.list.it[i] = *(item *)v.v[i];
    finish(p, n);
    return n;
}

static node *range(parser *p);

/* primary = quantity | string | true | false | name | "(" expr ")" | list
 *         | record | window */
static node *primary(parser *p)
{
    token t = p->tok;
    node *n;
    switch (t.t) {
    case T_NUM:
        n = mknode(p, N_NUM, &t);
        n->u.num.x = t.num;
        n->u.num.d = t.d;
        n->u.num.has_unit = t.has_unit;
        next(p);
        /* '5 fts': a name right after a number is a unit or a slip; a
         * name close to a unit's is taken for a misspelt one */
        if (!t.has_unit && p->tok.t == T_NAME && p->tok.line == t.line) {
            const char *near = un_nearest(p->tok.p, p->tok.len);
            if (near)
                fail(p, &p->tok, "unknown unit '%.*s'; did you mean '%s'?",
                     p->tok.len, p->tok.p, near);
        }
        break;
    case T_STR: {
        /* \" \\ \n \t are the escapes; others stand for themselves */
        n = mknode(p, N_STR, &t);
        char *s = alloc(p, (size_t)t.len);
        int k = 0;
        for (int i = 1; i < t.len - 1; i++) {
            char ch = t.p[i];
            if (ch == '\\' && i + 1 < t.len - 1) {
                ch = t.p[++i];
                if (ch == 'n') ch = '\n';
                else if (ch == 't') ch = '\t';
            }
            s[k++] = ch;
        }
        n->u.str.s = s;
        n->u.str.len = k;
        next(p);
        break;
    }
    case T_TRUE:
    case T_FALSE:
        n = mknode(p, N_BOOL, &t);
        n->u.b = t.t == T_TRUE;
        next(p);
        break;
    case T_NAME: {
        toktype pk = peek(p)->t;
        int win = (t.len == 5 && !memcmp(t.p, "depth", 5)) ||
                  (t.len == 4 && !memcmp(t.p, "time", 4));
        /* "depth 1 ft .. 2 ft", "time a .. b": a name then a value start */
        if (win && (pk == T_NUM || pk == T_LP || pk == T_MINUS ||
                    pk == T_NAME)) {
            /* window = ("depth" | "time") range */
            n = mknode(p, N_WINDOW, &t);
            n->u.win.by_depth = t.len == 5;
            next(p);
            node *r = range(p);
            if (r->k != N_BIN || r->u.op.op != T_DOTDOT)
                fail(p, &t, "expected a range after '%.*s', as in '%.*s 1 ft "
                     ".. 2 ft'", t.len, t.p, t.len, t.p);
            n->u.win.lo = r->u.op.a;
            n->u.win.hi = r->u.op.b;
            break;
        }
        n = mknode(p, N_NAME, &t);
        n->u.str.s = t.p;
        n->u.str.len = t.len;
        next(p);
        break;
    }
    case T_LP: {
        next(p);
        n = expr(p);
        if (p->tok.t != T_RP) {
            char got[64];
            describe(&p->tok, got, sizeof got);
            fail(p, &p->tok, "expected ')' to close '(' at %d:%d, found %s",
                 t.line, t.col, got);
        }
        next(p);
        break;
    }
    case T_LB:
        n = list(p);
        break;
    case T_LC:
        n = record(p);
        break;
    default: {
        char got[64];
        describe(&t, got, sizeof got);
        if (t.t == T_EOF && p->lx.nopen > 0) {
            int i = p->lx.nopen - 1;
            fail(p, &t, "expected a value, found end of input ('%c' at %d:%d "
                 "is never closed)", p->lx.open[i], p->lx.open_line[i],
                 p->lx.open_col[i]);
        }
        fail(p, &t, "expected a value (a number, name, string, list or "
             "record), found %s", got);
    }
    }
    finish(p, n);
    return n;
}

/* postfix = primary { call | record | "." name | "[" expr "]" } */
static node *postfix(parser *p)
{
    node *n = primary(p);
    for (int links = 0;; links++) {
        if (links > PS_MAXDEPTH)
            fail(p, &p->tok, "expression too long: more than %d calls, fields "
                 "or indexes in a row", PS_MAXDEPTH);
        if (p->tok.t == T_LP) {
            n = call(p, n);
        } else if (p->tok.t == T_LC && n->k == N_NAME &&
                   (!p->no_brace_call || p->tok.nest > p->brace_level)) {
            /* name { ... } is name({ ... }): piv { kp: 1 }, rn_prot { ... } */
            node *c = mknode(p, N_CALL, &p->tok);
            c->line = n->line;
            c->col = n->col;
            c->src = n->src;
            c->u.list.fn = n;
            c->u.list.n = 1;
            c->u.list.it = alloc(p, sizeof(item));
            c->u.list.it[0].v = record(p);
            finish(p, c);
            n = c;
        } else if (p->tok.t == T_DOT) {
            next(p);
            if (p->tok.t != T_NAME) {
                char got[64];
                describe(&p->tok, got, sizeof got);
                fail(p, &p->tok, "expected a field name after '.', found %s",
                     got);
            }
            node *f = mknode(p, N_FIELD, &p->tok);
            f->src = n->src;
            f->line = n->line;
            f->col = n->col;
            f->u.field.a = n;
            f->u.field.name = p->tok.p;
            f->u.field.nlen = p->tok.len;
            next(p);
            finish(p, f);
            n = f;
        } else if (p->tok.t == T_LB) {
            node *x = mknode(p, N_INDEX, &p->tok);
            x->src = n->src;
            next(p);
            x->u.index.a = n;
            x->u.index.b = expr(p);
            expect(p, T_RB, "to close the index");
            finish(p, x);
            n = x;
        } else {
            return n;
        }
    }
}

static node *binary(parser *p, toktype op, node *a, node *b, const token *at)
{
    int d = (a->depth > b->depth ? a->depth : b->depth) + 1;
    if (d > PS_MAXDEPTH)
        fail(p, at, "expression too long: more than %d operators deep "
             "(split it with 'let')", PS_MAXDEPTH);
    node *n = mknode(p, N_BIN, at);
    n->depth = d;
    n->src = a->src;
    n->line = a->line;
    n->col = a->col;
    n->u.op.op = op;
    n->u.op.a = a;
    n->u.op.b = b;
    finish(p, n);
    n->line = at->line; /* point errors at the operator */
    n->col = at->col;
    return n;
}

static node *unary(parser *p);

/* a trailing operator continues the line */
static void after_op(parser *p)
{
    while (p->tok.t == T_NL) next(p);
}

/* power = postfix [ "^" unary ] */
static node *power(parser *p)
{
    node *a = postfix(p);
    if (p->tok.t == T_CARET) {
        token op = p->tok;
        next(p);
        after_op(p);
        enter(p);
        node *b = unary(p);
        p->depth--;
        return binary(p, T_CARET, a, b, &op);
    }
    return a;
}

/* a prefix level: op self | sub */
static node *prefix(parser *p, toktype op_t, node *(*self)(parser *),
                    node *(*sub)(parser *))
{
    if (p->tok.t != op_t) return sub(p);
    token op = p->tok;
    next(p);
    enter(p);
    node *n = mknode(p, N_UNARY, &op);
    n->u.op.op = op_t;
    n->u.op.a = self(p);
    p->depth--;
    finish(p, n);
    return n;
}

/* unary = "-" unary | power */
static node *unary(parser *p) { return prefix(p, T_MINUS, unary, power); }

/* a left-associative level: sub { (op1 | op2) sub } */
static node *chain(parser *p, node *(*sub)(parser *), toktype op1, toktype op2)
{
    node *a = sub(p);
    while (p->tok.t == op1 || p->tok.t == op2) {
        token op = p->tok;
        next(p);
        after_op(p);
        a = binary(p, op.t, a, sub(p), &op);
    }
    return a;
}

/* product = unary { ("*" | "/") unary } */
static node *product(parser *p) { return chain(p, unary, T_STAR, T_SLASH); }

/* sum = product { ("+" | "-") product } */
static node *sum(parser *p) { return chain(p, product, T_PLUS, T_MINUS); }

/* range = sum [ ".." sum ] */
static node *range(parser *p)
{
    node *a = sum(p);
    if (p->tok.t == T_DOTDOT) {
        token op = p->tok;
        next(p);
        after_op(p);
        a = binary(p, T_DOTDOT, a, sum(p), &op);
    }
    return a;
}

/* cmp = range [ ("<" | "<=" | ">" | ">=" | "==" | "!=") range ] */
static node *cmp(parser *p)
{
    node *a = range(p);
    toktype t = p->tok.t;
    if (t == T_LT || t == T_LE || t == T_GT || t == T_GE || t == T_EQEQ ||
        t == T_NE) {
        token op = p->tok;
        next(p);
        after_op(p);
        a = binary(p, t, a, range(p), &op);
        t = p->tok.t;
        if (t == T_LT || t == T_LE || t == T_GT || t == T_GE || t == T_EQEQ ||
            t == T_NE)
            fail(p, &p->tok, "comparisons do not chain: write 'a < b and b < "
                 "c'");
    }
    return a;
}

/* not = "not" not | cmp */
static node *notx(parser *p) { return prefix(p, T_NOT, notx, cmp); }

/* and = not { "and" not } */
static node *andx(parser *p) { return chain(p, notx, T_AND, T_AND); }

/* expr = or = and { "or" and } */
static node *expr(parser *p)
{
    enter(p);
    node *a = chain(p, andx, T_OR, T_OR);
    p->depth--;
    return a;
}

static node *block(parser *p, const token *open);
static node *stmt(parser *p);

static void name_after(parser *p, node *n, const char *what)
{
    if (p->tok.t != T_NAME) {
        char got[64];
        describe(&p->tok, got, sizeof got);
        fail(p, &p->tok, "expected a name after '%s', found %s", what, got);
    }
    n->u.st.name = p->tok.p;
    n->u.st.nlen = p->tok.len;
    next(p);
}

static int is_kind(const token *t)
{
    if (t->t != T_NAME) return 0;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; i++)
        if ((int)strlen(kinds[i]) == t->len && !memcmp(kinds[i], t->p, (size_t)t->len))
            return 1;
    return 0;
}

/* run | tune | data | compare | identify | explain | plot | report
 *     = keyword name record;
 * the keyword stays in st.kind: the evaluator finds the library that runs
 * it by that name */
static node *named_record(parser *p, nkind k, const token *t, const char *kw,
                          const char *what)
{
    node *n = mknode(p, k, t);
    n->u.st.kind = t->p;
    n->u.st.klen = t->len;
    next(p);
    name_after(p, n, kw);
    if (p->tok.t != T_LC) fail(p, &p->tok, "expected '{' to open %s", what);
    n->u.st.v = record(p);
    return n;
}

/* stmt = use | let | def | fndef | run | tune | data | compare | identify
 *      | explain | for | print | assert */
static node *stmt(parser *p)
{
    token t = p->tok;
    node *n;
    switch (t.t) {
    case T_USE:
        n = mknode(p, N_USE, &t);
        next(p);
        if (p->tok.t != T_STR)
            fail(p, &p->tok, "expected a file name in quotes after 'use', as "
                 "in 'use \"thesis\"'");
        n->u.st.name = p->tok.p + 1;
        n->u.st.nlen = p->tok.len - 2;
        next(p);
        break;
    case T_LET:
        n = mknode(p, N_LET, &t);
        next(p);
        name_after(p, n, "let");
        expect(p, T_EQ, "after the name");
        after_op(p);
        n->u.st.v = expr(p);
        break;
    case T_FN: {
        n = mknode(p, N_FNDEF, &t);
        next(p);
        name_after(p, n, "fn");
        expect(p, T_LP, "to open the parameters");
        vec v = {0}, l = {0};
        while (p->tok.t == T_NAME) {
            push(p, &v, (void *)p->tok.p);
            int *len = alloc(p, sizeof *len);
            *len = p->tok.len;
            push(p, &l, len);
            next(p);
            if (p->tok.t != T_COMMA) break;
            next(p);
        }
        expect(p, T_RP, "to close the parameters");
        expect(p, T_EQ, "before the function's body");
        after_op(p);
        n->u.st.nparam = v.n;
        n->u.st.param = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(char *));
        n->u.st.plen = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(int));
        for (int i = 0; i < v.n; i++) {
            n->u.st.param[i] = v.v[i];
            n->u.st.plen[i] = *(int *)l.v[i];
        }
        n->u.st.v = expr(p);
        break;
    }
    case T_RUN:
        n = named_record(p, N_RUN, &t, "run", "the run's fields, as in 'run "
                         "name { drill: ph120a, ... }'");
        break;
    case T_TUNE:
        n = named_record(p, N_STMT, &t, "tune", "the tune's fields, as in "
                         "'tune name { controller: untuned, vary: { ... }, ... }'");
        break;
    case T_DATA:
        n = named_record(p, N_STMT, &t, "data", "the data's fields");
        break;
    case T_COMPARE:
        n = named_record(p, N_STMT, &t, "compare", "the compare's fields");
        break;
    case T_IDENTIFY:
        n = named_record(p, N_STMT, &t, "identify", "the identify's fields");
        break;
    case T_EXPLAIN:
        n = named_record(p, N_STMT, &t, "explain", "the explain's fields");
        break;
    case T_PLOT:
        n = named_record(p, N_STMT, &t, "plot", "the plot's fields, as in 'plot "
                         "name { y: run.feed, x: depth }'");
        break;
    case T_REPORT:
        n = named_record(p, N_STMT, &t, "report", "the report's fields, as in "
                         "'report name { runs: [a, b] }'");
        break;
    case T_FOR: {
        n = mknode(p, N_FOR, &t);
        next(p);
        name_after(p, n, "for");
        expect(p, T_IN, "after the loop variable");
        p->no_brace_call = 1;
        p->brace_level = p->tok.nest;
        n->u.st.v = expr(p);
        p->no_brace_call = 0;
        if (p->tok.t != T_LC)
            fail(p, &p->tok, "expected '{' to open the loop's body");
        token open = p->tok;
        n->u.st.body = block(p, &open);
        break;
    }
    case T_PRINT: {
        n = mknode(p, N_PRINT, &t);
        next(p);
        vec v = {0};
        push(p, &v, expr(p));
        while (p->tok.t == T_COMMA) {
            next(p);
            after_op(p); /* a trailing comma continues the line */
            push(p, &v, expr(p));
        }
        n->u.block.n = v.n;
        n->u.block.s = alloc(p, (size_t)v.n * sizeof(node *));
        for (int i = 0; i < v.n; i++) n->u.block.s[i] = v.v[i];
        break;
    }
    case T_ASSERT:
        /* assert = "assert" expr [ "else" "known" string ] */
        n = mknode(p, N_ASSERT, &t);
        next(p);
        n->u.st.v = expr(p);
        if (p->tok.t == T_NL && peek(p)->t == T_ELSE) next(p);
        if (p->tok.t == T_ELSE) {
            next(p);
            if (p->tok.t != T_NAME || p->tok.len != 5 ||
                memcmp(p->tok.p, "known", 5))
                fail(p, &p->tok, "expected 'known \"reason\"' after 'else'");
            next(p);
            if (p->tok.t != T_STR)
                fail(p, &p->tok, "expected the reason in quotes after 'known'");
            n->u.st.kind = p->tok.p + 1; /* the reason */
            n->u.st.klen = p->tok.len - 2;
            next(p);
        }
        break;
    default:
        /* 'fit' is a keyword only where a statement starts with it and a
         * name follows: elsewhere it stays a name (compare's c.rop.fit) */
        if (t.t == T_NAME && t.len == 3 && !memcmp(t.p, "fit", 3) &&
            peek(p)->t == T_NAME) {
            n = named_record(p, N_STMT, &t, "fit", "the fit's fields");
            break;
        }
        if (is_kind(&t) && peek(p)->t == T_NAME) {
            n = mknode(p, N_LET, &t);
            n->u.st.kind = t.p;
            n->u.st.klen = t.len;
            next(p);
            name_after(p, n, "the definition kind");
            expect(p, T_EQ, "after the name");
            after_op(p);
            n->u.st.v = expr(p);
            break;
        }
        if (p->repl) { /* the REPL shows a bare expression's value */
            n = mknode(p, N_SHOW, &t);
            n->u.st.v = expr(p);
            break;
        }
        if (t.t == T_NAME || t.t == T_NUM) {
            node *e = expr(p);
            (void)e;
            fail(p, &t, "a value on its own does nothing: use 'print' to show "
                 "it or 'let name = ...' to keep it");
        }
        {
            char got[64];
            describe(&t, got, sizeof got);
            fail(p, &t, "expected a statement (use, let, fn, run, tune, data, "
                 "compare, identify, explain, fit, for, print, assert or a definition such as 'strata name = ...'), found "
                 "%s", got);
        }
    }
    finish(p, n);
    if (p->tok.t != T_NL && p->tok.t != T_SEMI && p->tok.t != T_EOF &&
        p->tok.t != T_RC) {
        char got[64];
        describe(&p->tok, got, sizeof got);
        fail(p, &p->tok, "expected the end of the statement, found %s", got);
    }
    return n;
}

/* skip to the next statement boundary at this level */
static void sync(parser *p, int level)
{
    for (;;) {
        if (p->tok.t == T_EOF) return;
        if ((p->tok.t == T_NL || p->tok.t == T_SEMI) && p->lx.nopen <= level)
            return;
        if (p->tok.t == T_RC && p->lx.nopen < level) return;
        next(p);
    }
}

/* level: brackets open around these statements, fixed by the caller because
 * the first token may already have opened one more */
static node *stmts(parser *p, toktype end, const token *open, int level)
{
    node *b = mknode(p, N_BLOCK, &p->tok);
    vec v = {0};
    for (;;) {
        skip_nl(p);
        if (p->tok.t == end) break;
        if (p->tok.t == T_EOF) {
            if (open)
                perr(p, p->tok.line, p->tok.col,
                     "expected '}' to close '{' at %d:%d, found end of input",
                     open->line, open->col);
            break;
        }
        if (p->nerr > PS_MAXERR) break;
        int depth = p->depth;
        if (setjmp(p->jb) == 0) {
            push(p, &v, stmt(p));
        } else {
            p->depth = depth;
            p->no_brace_call = 0;
            sync(p, level);
        }
    }
    b->u.block.n = v.n;
    b->u.block.s = alloc(p, (size_t)(v.n ? v.n : 1) * sizeof(node *));
    for (int i = 0; i < v.n; i++) b->u.block.s[i] = v.v[i];
    return b;
}

/* block = "{" { sep } [ stmt { sep { sep } [ stmt ] } ] "}" */
static node *block(parser *p, const token *open)
{
    next(p);
    jmp_buf saved;
    memcpy(saved, p->jb, sizeof saved);
    node *b = stmts(p, T_RC, open, open->nest + 1);
    memcpy(p->jb, saved, sizeof saved);
    if (p->tok.t == T_RC) next(p);
    return b;
}

static node *parse_any(arena *a, const srcfile *f, ps_err_fn err, void *ctx,
                       int *nerr, int repl, int *incomplete, char *open)
{
    parser *p = ar_alloc(a, sizeof *p);
    if (!p) {
        err(ctx, f, 0, 0, "out of memory");
        *nerr = 1;
        return NULL;
    }
    p->a = a;
    p->f = f;
    p->err = err;
    p->ctx = ctx;
    p->repl = repl;
    lx_init(&p->lx, f);
    node *b = NULL;
    if (setjmp(p->jb) == 0) {
        p->tok = lex1(p);
        b = stmts(p, T_EOF, NULL, 0);
    }
    *nerr = p->nerr;
    if (incomplete) {
        /* only an error at the end of input can be cured by more lines */
        *incomplete = p->nerr > 0 && p->eof_error;
        *open = p->lx.nopen > 0 ? p->lx.open[p->lx.nopen - 1] : '.';
    }
    return b;
}

node *ps_parse(arena *a, const srcfile *f, ps_err_fn err, void *ctx,
               int *nerr)
{
    return parse_any(a, f, err, ctx, nerr, 0, NULL, NULL);
}

node *ps_parse_repl(arena *a, const srcfile *f, ps_err_fn err, void *ctx,
                    int *nerr, int *incomplete, char *open)
{
    return parse_any(a, f, err, ctx, nerr, 1, incomplete, open);
}
