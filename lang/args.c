/* args.c - how builtins read their arguments and report the core's
 * errors: each argument asked for is marked used, so bi_done catches a typo
 * or an extra one */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interp.h"

const node *bi_where(const bi_args *a, int i)
{
    return (i >= 0 && a->argv[i].at) ? a->argv[i].at : a->call;
}

int bi_find(bi_args *a, const char *name, int pos)
{
    int i = ev_arg(a->argc, a->names, a->nlens, name, pos);
    if (i >= 0) a->used |= 1u << i;
    return i;
}

const value *bi_need(bi_args *a, const char *name, int pos)
{
    int i = bi_find(a, name, pos);
    if (i < 0)
        ev_error(a->in, a->call, "%s: missing '%s'", a->fname, name);
    return &a->argv[i];
}

double bi_num(bi_args *a, const char *name, int pos, dim d)
{
    int i = bi_find(a, name, pos);
    if (i < 0) ev_error(a->in, a->call, "%s: missing '%s'", a->fname, name);
    char what[80];
    snprintf(what, sizeof what, "%s: '%s'", a->fname, name);
    return ev_want_num(a->in, bi_where(a, i), &a->argv[i], d, what);
}

double bi_num_or(bi_args *a, const char *name, int pos, dim d, double dflt)
{
    int i = bi_find(a, name, pos);
    if (i < 0) return dflt;
    char what[80];
    snprintf(what, sizeof what, "%s: '%s'", a->fname, name);
    return ev_want_num(a->in, bi_where(a, i), &a->argv[i], d, what);
}

void *bi_obj(bi_args *a, const char *name, int pos, okind k)
{
    int i = bi_find(a, name, pos);
    if (i < 0) ev_error(a->in, a->call, "%s: missing '%s'", a->fname, name);
    char what[80];
    snprintf(what, sizeof what, "%s: '%s'", a->fname, name);
    return ev_want_obj(a->in, bi_where(a, i), &a->argv[i], k, what);
}

/* every argument must have been asked for: a typo gets caught */
static void unknown_arg(bi_args *a, int i, const char *const *cands, int n,
                        const char *known) __attribute__((noreturn));
static int list_words(const char *known, char *buf, size_t n,
                      const char **w, int max);

void bi_done(bi_args *a, const char *known)
{
    for (int i = 0; i < a->argc; i++) {
        if (a->used & (1u << i)) continue;
        char buf[600];
        const char *w[64];
        int n = list_words(known, buf, sizeof buf, w, 64);
        unknown_arg(a, i, w, n, known);
    }
}

void *bi_mkobj(interp *in, const node *at, size_t n)
{
    void *p = ar_alloc(&in->a, n);
    if (!p) ev_oom(in, at);
    return p;
}

value bi_objv(okind k, void *p)
{
    value v = ev_nil();
    v.k = V_OBJ;
    v.ok = k;
    v.obj = p;
    return v;
}

void bi_core(interp *in, const node *at, const char *fname, drl_status st,
             const drl_err *e)
{
    /* a placeholder (a query of a run not simulated: check mode, --only)
     * cannot be validated; the real pass will */
    if (st && in->nan_arg) {
        if (!in->dry) in->touched_unsim = 1;
        return;
    }
    if (st) ev_error(in, at, "%s: %s", fname, e->msg);
}

/* the fastest rotary drills turn a few hundred rpm */
const bi_bound BI_RPM = {0, 1000, 0, "rpm", "no rotary drill turns faster"};
/* drill hydraulics run to about 5000 psi */
const bi_bound BI_PSI = {0, 20000, 0, "psi", "four times any drill's "
                         "hydraulics"};
/* a blasthole is tens of feet; the deepest rotary holes a few thousand */
const bi_bound BI_DEPTH = {0, 10000, 0, "ft", "deeper than any rotary hole"};

double bi_within(interp *in, const node *at, const char *what, double x,
                 const bi_bound *b)
{
    /* 1e-9 of slack: 1000 rpm comes back from rev/s as 1000.0000000000001 */
    double lo = b->lo - 1e-9 * fabs(b->lo), hi = b->hi + 1e-9 * fabs(b->hi);
    if (isnan(x) || ((b->open_lo ? x > b->lo : x >= lo) && x <= hi)) return x;
    const char *sp = b->unit[0] ? " " : "";
    ev_error(in, at, "%s is %g%s%s: it must be %s %g %s %g%s%s (%s)", what, x,
             sp, b->unit, b->open_lo ? "more than" : "from", b->lo,
             b->open_lo ? "and at most" : "to", b->hi, sp, b->unit, b->why);
}

/* the words of a "a, b and c" list, for a suggestion */
static int list_words(const char *known, char *buf, size_t n,
                      const char **w, int max)
{
    snprintf(buf, n, "%s", known);
    int k = 0;
    char *sp = NULL;
    for (char *t = strtok_r(buf, " ,", &sp); t && k < max;
         t = strtok_r(NULL, " ,", &sp))
        if (strcmp(t, "and") && strcmp(t, "or")) w[k++] = t;
    return k;
}

static void unknown_arg(bi_args *a, int i, const char *const *cands, int n,
                        const char *known)
{
    if (a->names[i]) {
        const char *near = ev_nearest(a->names[i], a->nlens[i], cands, n);
        if (near)
            ev_error(a->in, bi_where(a, i), "%s: unknown parameter '%.*s'; did "
                     "you mean '%s'? (it takes %s)", a->fname, a->nlens[i],
                     a->names[i], near, known);
        ev_error(a->in, bi_where(a, i), "%s: unknown parameter '%.*s' (it "
                 "takes %s)", a->fname, a->nlens[i], a->names[i], known);
    }
    ev_error(a->in, bi_where(a, i), "%s: too many arguments (it takes %s)",
             a->fname, known);
}

void bi_done_fdocs(bi_args *a, const ev_fdoc *fields, int n)
{
    char known[600];
    const char *cands[64];
    size_t u = 0;
    known[0] = 0;
    for (int k = 0; k < n && k < 64; k++) {
        cands[k] = fields[k].name;
        if (u + strlen(fields[k].name) + 8 < sizeof known)
            u += (size_t)snprintf(known + u, sizeof known - u, "%s%s",
                                  k ? ", " : "", fields[k].name);
    }
    for (int i = 0; i < a->argc; i++)
        if (!(a->used & (1u << i))) unknown_arg(a, i, cands, n < 64 ? n : 64, known);
}
