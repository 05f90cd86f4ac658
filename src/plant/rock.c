/* rock.c - the rock power laws and stratigraphy by depth */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

static const char *const coef_name[11] = {"", "A1", "A2", "A3", "A4", "A5",
                                          "A6", "A7", "A8", "A9", "A10"};

drl_status drl_rock_check(const drl_rock *r, drl_err *err)
{
    const char *nm = r->name[0] ? r->name : "rock";
    for (int i = 1; i <= 10; i++) {
        if (isnan(r->a[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "%s: coefficient %s is missing", nm,
                               coef_name[i]);
        if (!isfinite(r->a[i]))
            return drl_err_set(err, DRL_EINVAL,
                               "%s: coefficient %s must be finite", nm,
                               coef_name[i]);
    }
    const drl_expr *laws[3] = {r->rop_law, r->pdist_law, r->rn_law};
    static const char *const lawname[3] = {"rop", "pdist", "rn"};
    for (int j = 0; j < 3; j++)
        if (laws[j]) {
            drl_err e2;
            if (drl_expr_check(laws[j], &e2))
                return drl_err_set(err, DRL_EINVAL, "%s: %s %s", nm,
                                   lawname[j], e2.msg);
        }
    static const int scale[3] = {1, 6, 8};
    for (int j = 0; j < 3; j++)
        if (r->a[scale[j]] < 0)
            return drl_err_set(err, DRL_EINVAL,
                               "%s: coefficient %s must not be negative, got %g",
                               nm, coef_name[scale[j]], r->a[scale[j]]);
    return DRL_OK;
}

drl_status drl_rock_consistent(const drl_rock *r, drl_err *err)
{
    static const double w[3] = {1000, 2000, 3000}, n[3] = {60, 100, 140};
    const char *nm = r->name[0] ? r->name : "rock";
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            drl_rockout o;
            drl_rock_eval(r, w[i], n[j], &o);
            double want = o.rop / (5.0 * n[j]);
            double big = fmax(fabs(want), fabs(o.rn));
            if (fabs(o.rn - want) <= DRL_ROCK_RN_TOL * big) continue;
            if (r->rop_law || r->rn_law)
                return drl_err_set(err, DRL_EINVAL,
                    "%s: its R/N law disagrees with its ROP law: R/N %.4g "
                    "in/rev, R/(5N) %.4g at %g psi, %g rpm", nm, o.rn, want,
                    w[i], n[j]);
            return drl_err_set(err, DRL_EINVAL,
                "%s: a8..a10 disagree with a1..a3: R/N %.4g in/rev, R/(5N) "
                "%.4g at %g psi, %g rpm; want a8 = a1/5 = %.4g, a9 = a2 = %g, "
                "a10 = a3 - 1 = %g", nm, o.rn, want, w[i], n[j], r->a[1] / 5,
                r->a[2], r->a[3] - 1);
        }
    return DRL_OK;
}

drl_status drl_expr_check(const drl_expr *e, drl_err *err)
{
    if (e->n < 1 || e->n > DRL_EXPR_MAX)
        return drl_err_set(err, DRL_EINVAL, "law: 1 to %d instructions, got %d",
                           DRL_EXPR_MAX, e->n);
    int sp = 0;
    for (int i = 0; i < e->n; i++) {
        switch ((drl_opcode)e->op[i]) {
        case DRL_OP_CONST:
            if (!isfinite(e->k[i]))
                return drl_err_set(err, DRL_EINVAL, "law: a constant is not finite");
            /* fall through */
        case DRL_OP_W:
        case DRL_OP_N: sp++; break;
        case DRL_OP_NEG:
        case DRL_OP_LN:
        case DRL_OP_ABS:
            if (sp < 1) goto under;
            break;
        case DRL_OP_ADD: case DRL_OP_SUB: case DRL_OP_MUL: case DRL_OP_DIV:
        case DRL_OP_POW: case DRL_OP_MIN: case DRL_OP_MAX:
            if (sp < 2) goto under;
            sp--;
            break;
        default:
            return drl_err_set(err, DRL_EINVAL, "law: unknown instruction %d",
                               e->op[i]);
        }
        if (sp > DRL_EXPR_STACK)
            return drl_err_set(err, DRL_EINVAL, "law: needs more than %d stack "
                               "slots", DRL_EXPR_STACK);
    }
    if (sp != 1)
        return drl_err_set(err, DRL_EINVAL, "law: leaves %d values, not one", sp);
    return DRL_OK;
under:
    return drl_err_set(err, DRL_EINVAL, "law: an operation lacks operands");
}

double drl_expr_eval(const drl_expr *e, double w, double n)
{
    double s[DRL_EXPR_STACK + 1];
    int sp = 0;
    for (int i = 0; i < e->n; i++) {
        switch ((drl_opcode)e->op[i]) {
        case DRL_OP_CONST: s[sp++] = e->k[i]; break;
        case DRL_OP_W: s[sp++] = w; break;
        case DRL_OP_N: s[sp++] = n; break;
        case DRL_OP_NEG: s[sp - 1] = -s[sp - 1]; break;
        case DRL_OP_LN: s[sp - 1] = log(s[sp - 1]); break;
        case DRL_OP_ABS: s[sp - 1] = fabs(s[sp - 1]); break;
        case DRL_OP_ADD: sp--; s[sp - 1] += s[sp]; break;
        case DRL_OP_SUB: sp--; s[sp - 1] -= s[sp]; break;
        case DRL_OP_MUL: sp--; s[sp - 1] *= s[sp]; break;
        case DRL_OP_DIV: sp--; s[sp - 1] /= s[sp]; break;
        case DRL_OP_POW: sp--; s[sp - 1] = pow(s[sp - 1], s[sp]); break;
        case DRL_OP_MIN: sp--; s[sp - 1] = fmin(s[sp - 1], s[sp]); break;
        case DRL_OP_MAX: sp--; s[sp - 1] = fmax(s[sp - 1], s[sp]); break;
        }
    }
    return s[0];
}

void drl_rock_eval(const drl_rock *r, double w, double n, drl_rockout *o)
{
    if (r->rop_law || r->pdist_law || r->rn_law) {
        /* same guard as the power laws: no thrust or no rotation, no cut */
        drl_rockout p;
        drl_rock base = *r;
        base.rop_law = base.pdist_law = base.rn_law = NULL;
        drl_rock_eval(&base, w, n, &p);
        int cut = w > 0 && n > 0;
        o->pdist = !(w > 0) ? 0.0
                   : r->pdist_law ? drl_expr_eval(r->pdist_law, w, n) : p.pdist;
        o->rop = !cut ? 0.0 : r->rop_law ? drl_expr_eval(r->rop_law, w, n) : p.rop;
        o->rn = !cut ? 0.0 : r->rn_law ? drl_expr_eval(r->rn_law, w, n) : p.rn;
        return;
    }
    if (!(w > 0)) { /* also catches NaN: no thrust, no cutting */
        o->rop = o->pdist = o->rn = 0.0;
        return;
    }
    const double *a = r->a;
    double lw = log(w);
    o->pdist = a[6] * exp(a[7] * lw);
    if (!(n > 0)) {
        o->rop = o->rn = 0.0;
        return;
    }
    double ln = log(n);
    o->rop = a[1] * exp(a[2] * lw + a[3] * ln);
    o->rn = a[8] * exp(a[9] * lw + a[10] * ln);
}

void drl_strata_clear(drl_strata *s)
{
    s->n = 0;
    s->bottom = 0;
}

drl_status drl_strata_add(drl_strata *s, double top, const drl_rock *r,
                          drl_err *err)
{
    if (s->n >= DRL_STRATA_MAX)
        return drl_err_set(err, DRL_EINVAL,
                           "stratigraphy: more than %d layers", DRL_STRATA_MAX);
    if (!isfinite(top))
        return drl_err_set(err, DRL_EINVAL,
                           "stratigraphy: layer %d: depth must be finite",
                           s->n + 1);
    if (s->n > 0 && !(top > s->top[s->n - 1]))
        return drl_err_set(err, DRL_EINVAL,
                           "stratigraphy: layer %d: top %g ft is not below "
                           "the previous layer's top %g ft (layers go in "
                           "increasing depth)", s->n + 1, top,
                           s->top[s->n - 1]);
    drl_status st = drl_rock_check(r, err);
    if (st) return st;
    s->top[s->n] = top;
    s->rock[s->n] = *r;
    s->n++;
    return DRL_OK;
}

drl_status drl_strata_check(const drl_strata *s, drl_err *err)
{
    if (s->n < 1)
        return drl_err_set(err, DRL_EINVAL, "stratigraphy: no layers");
    for (int i = 0; i < s->n; i++) {
        if (i > 0 && !(s->top[i] > s->top[i - 1]))
            return drl_err_set(err, DRL_EINVAL,
                               "stratigraphy: layer %d is out of depth order",
                               i + 1);
        drl_status st = drl_rock_check(&s->rock[i], err);
        if (st) return st;
    }
    return DRL_OK;
}

int drl_strata_find(const drl_strata *s, double d, int i)
{
    if (i < 0 || i >= s->n) i = 0;
    while (i + 1 < s->n && d >= s->top[i + 1]) i++;
    while (i > 0 && d < s->top[i]) i--;
    return i;
}

drl_status drl_strata_parse(drl_strata *s, const char *text, const char *name,
                            drl_err *err)
{
    drl_strata_clear(s);
    int line = 1;
    const char *p = text;
    if (strncmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3; /* a UTF-8 BOM */
    while (*p) {
        const char *eol = strchr(p, '\n');
        size_t len = eol ? (size_t)(eol - p) : strlen(p);
        double v[11];
        int cols[11];
        int nv = 0;
        const char *q = p, *end = p + len;
        while (q < end) {
            while (q < end && isspace((unsigned char)*q)) q++;
            if (q >= end || *q == '#') break;
            int col = (int)(q - p) + 1;
            size_t tl = 0;
            while (q + tl < end && !isspace((unsigned char)q[tl]) &&
                   q[tl] != '#')
                tl++;
            /* strtod reads in place, so a long number is still one number;
             * it must end exactly where the token ends */
            /* plain decimals only: strtod alone would take 0x10 and inf */
            int plain = 1;
            for (size_t i = 0; i < tl; i++)
                if (!strchr("0123456789+-.eE", q[i])) plain = 0;
            char *ep;
            errno = 0;
            double x = strtod(q, &ep);
            /* a CSV row: the columns are blanks apart; a comma is not taken
             * as one, since '0,5' may as well be a decimal comma */
            const char *comma = memchr(q, ',', tl);
            if (comma)
                return drl_err_set(err, DRL_EPARSE, "%s:%d:%d: expected "
                                   "whitespace between columns; got ','",
                                   name, line, (int)(comma - p) + 1);
            if (!plain || ep != q + tl || (errno == ERANGE && fabs(x) > 1.0) ||
                !isfinite(x)) {
                /* the token is quoted only when it looks like a mistyped
                 * number (short, with a digit, of number-like characters):
                 * a script from elsewhere must not read out the first
                 * word of any file it names */
                int quote = tl <= 12, digit = 0;
                for (size_t i = 0; i < tl && quote; i++) {
                    digit |= isdigit((unsigned char)q[i]) != 0;
                    quote = isalnum((unsigned char)q[i]) || strchr(".,+-", q[i]);
                }
                if (quote && digit)
                    return drl_err_set(err, DRL_EPARSE, "%s:%d:%d: expected a "
                                       "number, found '%.*s'", name, line, col,
                                       (int)tl, q);
                return drl_err_set(err, DRL_EPARSE, "%s:%d:%d: expected a "
                                   "number (a depth or a coefficient)", name,
                                   line, col);
            }
            if (nv == 11)
                return drl_err_set(err, DRL_EPARSE,
                                   "%s:%d:%d: too many numbers: a row is "
                                   "depth and A1..A10 (11 numbers)",
                                   name, line, col);
            cols[nv] = col;
            v[nv++] = x;
            q += tl;
        }
        if (nv > 0 && nv < 11)
            return drl_err_set(err, DRL_EPARSE,
                               "%s:%d: expected 11 numbers (depth, A1..A10), "
                               "found %d", name, line, nv);
        if (nv == 11) {
            drl_rock r;
            memset(&r, 0, sizeof r);
            snprintf(r.name, sizeof r.name, "layer %d", s->n + 1);
            for (int i = 1; i <= 10; i++) r.a[i] = v[i];
            /* point at the coefficient at fault, or at the depth */
            int at = cols[0];
            for (int i = 1; i <= 10; i++) {
                drl_rock one;
                memset(&one, 0, sizeof one);
                one.a[i] = r.a[i];
                if (drl_rock_check(&one, NULL)) { at = cols[i]; break; }
            }
            drl_err e2;
            if (drl_strata_add(s, v[0], &r, &e2))
                return drl_err_set(err, DRL_EPARSE, "%s:%d:%d: %s", name, line,
                                   at, e2.msg);
        }
        line++;
        if (!eol) break;
        p = eol + 1;
    }
    if (s->n == 0)
        return drl_err_set(err, DRL_EPARSE, "%s: no layers in the table", name);
    return DRL_OK;
}
