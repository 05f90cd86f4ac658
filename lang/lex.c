/* lex.c - the .drl lexer: quantities carry their unit from the start */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "syntax.h"

static const struct { const char *s; toktype t; } keywords[] = {
    {"use", T_USE}, {"let", T_LET}, {"fn", T_FN}, {"for", T_FOR},
    {"in", T_IN}, {"run", T_RUN}, {"print", T_PRINT}, {"assert", T_ASSERT},
    {"and", T_AND}, {"or", T_OR}, {"not", T_NOT}, {"true", T_TRUE},
    {"false", T_FALSE}, {"else", T_ELSE}, {"tune", T_TUNE},
    {"data", T_DATA}, {"compare", T_COMPARE}, {"identify", T_IDENTIFY},
    {"explain", T_EXPLAIN}, {"when", T_WHEN}, {"plot", T_PLOT},
    {"report", T_REPORT},
};

const char *tok_name(toktype t)
{
    static const char *const n[] = {
        "end of input", "newline", "number", "string", "name", "'('", "')'",
        "'['", "']'", "'{'", "'}'", "','", "':'", "';'", "'.'", "'..'", "'='",
        "'+'", "'-'", "'*'", "'/'", "'^'", "'<'", "'<='", "'>'", "'>='",
        "'=='", "'!='", "'use'", "'let'", "'fn'", "'for'", "'in'", "'run'",
        "'print'", "'assert'", "'and'", "'or'", "'not'", "'true'", "'false'",
        "'else'", "'tune'", "'data'", "'compare'", "'identify'",
        "'explain'", "'when'", "'plot'", "'report'", "bad token"};
    return (t >= 0 && (size_t)t < sizeof n / sizeof n[0]) ? n[t] : "?";
}

void lx_init(lexer *lx, const srcfile *f)
{
    memset(lx, 0, sizeof *lx);
    lx->f = f;
    lx->p = f->text;
    lx->line = f->line0 > 0 ? f->line0 : 1;
    lx->col = 1;
}

static void adv(lexer *lx, int n)
{
    for (int i = 0; i < n && *lx->p; i++) {
        if (*lx->p == '\n') {
            lx->line++;
            lx->col = 1;
        } else {
            lx->col++;
        }
        lx->p++;
    }
}

static token mk(lexer *lx, toktype t, const char *p, int len, int line,
                int col)
{
    (void)lx;
    token k;
    memset(&k, 0, sizeof k);
    k.nest = lx->nopen;
    k.t = t;
    k.p = p;
    k.len = len;
    k.line = line;
    k.col = col;
    return k;
}

/* a lexical error; skip past the bad text (n bytes) so lexing goes on */
static token bad(lexer *lx, const char *p, int n, int line, int col,
                 const char *fmt, const char *arg)
{
    snprintf(lx->err, sizeof lx->err, fmt, arg);
    adv(lx, n);
    return mk(lx, T_BAD, p, 1, line, col);
}

static int is_name0(int c) { return isalpha(c) || c == '_'; }
static int is_name(int c) { return isalnum(c) || c == '_'; }

/* unit := atom {('*'|'/') atom}, atom := unitname ['^' ['-'] digit],
 * written without spaces: "in/rev", "rpm/psi", "ft*lbf", "kN·m" */
static int lex_unit(lexer *lx, const char *q, double *scale, dim *d,
                    const char **end)
{
    double sc = 1.0;
    dim acc = DIM_NONE;
    int sign = 1, any = 0;
    for (;;) {
        const char *b = q;
        while (is_name(*q)) q++;
        double s1;
        dim d1;
        if (q == b || !un_lookup(b, (size_t)(q - b), &s1, &d1)) {
            if (!any) return 0; /* not a unit: leave it to the parser */
            const char *near = un_nearest(b, (int)(q - b));
            snprintf(lx->err, sizeof lx->err, "unknown unit '%.*s'%s%s%s",
                     (int)(q - b), b, near ? "; did you mean '" : "",
                     near ? near : "", near ? "'?" : "");
            *end = b;
            return -1;
        }
        int pw = 1;
        if (*q == '^') {
            const char *r = q + 1;
            int neg = 0;
            if (*r == '-') { neg = 1; r++; }
            if (!isdigit((unsigned char)*r)) {
                snprintf(lx->err, sizeof lx->err,
                         "expected a digit after '^' in a unit");
                *end = r;
                return -1;
            }
            pw = (*r - '0') * (neg ? -1 : 1);
            q = r + 1;
        }
        sc *= pow(s1, sign * pw);
        acc = dim_mul(acc, dim_pow(d1, sign * pw));
        any = 1;
        if ((*q == '/' || *q == '*') && is_name0((unsigned char)q[1])) {
            sign = *q == '/' ? -1 : 1;
            q++;
            continue;
        }
        /* the middle dot (UTF-8 C2 B7) as units are printed: "kN·m" */
        if ((unsigned char)q[0] == 0xC2 && (unsigned char)q[1] == 0xB7 &&
            is_name0((unsigned char)q[2])) {
            sign = 1;
            q += 2;
            continue;
        }
        break;
    }
    *scale = sc;
    *d = acc;
    *end = q;
    return 1;
}

token lx_next(lexer *lx)
{
again:
    while (*lx->p == ' ' || *lx->p == '\t' || *lx->p == '\r') adv(lx, 1);
    if (*lx->p == '#') {
        while (*lx->p && *lx->p != '\n') adv(lx, 1);
    }
    const char *p = lx->p;
    int line = lx->line, col = lx->col;
    char c = *p;
    if (!c) return mk(lx, T_EOF, p, 0, line, col);
    if (c == '\n') {
        adv(lx, 1);
        if (lx->nopen > 0 && lx->open[lx->nopen - 1] != '{') goto again;
        return mk(lx, T_NL, p, 1, line, col);
    }
    if (isdigit((unsigned char)c)) {
        const char *q = p;
        while (isdigit((unsigned char)*q)) q++;
        if (*q == '.' && isdigit((unsigned char)q[1])) {
            q++;
            while (isdigit((unsigned char)*q)) q++;
        } else if (*q == '.' && q[1] != '.' && !is_name0((unsigned char)q[1])) {
            q++; /* "5." */
        }
        if ((*q == 'e' || *q == 'E') &&
            (isdigit((unsigned char)q[1]) ||
             ((q[1] == '+' || q[1] == '-') && isdigit((unsigned char)q[2])))) {
            q += 2;
            while (isdigit((unsigned char)*q)) q++;
        }
        char buf[64];
        size_t n = (size_t)(q - p);
        if (n >= sizeof buf)
            return bad(lx, p, (int)n, line, col, "number too long%s", "");
        memcpy(buf, p, n);
        buf[n] = 0;
        errno = 0;
        double x = strtod(buf, NULL);
        if (!isfinite(x) || (errno == ERANGE && fabs(x) > 1))
            return bad(lx, p, (int)n, line, col,
                       "number '%s' is out of range", buf);
        token t = mk(lx, T_NUM, p, (int)n, line, col);
        t.num = x;
        t.d = DIM_NONE;
        /* an attached unit: "130 rpm", "0.5 in/rev", "90rpm" (blanks
         * between the number and its unit, none inside the unit) */
        const char *u = q;
        while (*u == ' ' || *u == '\t') u++;
        if (is_name0((unsigned char)*u)) {
            double sc;
            dim d;
            const char *end;
            int r = lex_unit(lx, u, &sc, &d, &end);
            if (r < 0) {
                int ucol = col + (int)(end - p);
                const char *skip = end;
                while (is_name(*skip) || *skip == '^' || *skip == '-') skip++;
                adv(lx, (int)(skip - p));
                return mk(lx, T_BAD, end, 1, line, ucol);
            }
            if (r > 0) {
                t.num = x * sc;
                t.d = d;
                t.has_unit = 1;
                if (!isfinite(t.num)) {
                    char q2[96];
                    snprintf(q2, sizeof q2, "%.*s", (int)(end - p) > 90 ? 90
                             : (int)(end - p), p);
                    return bad(lx, p, (int)(end - p), line, col,
                               "'%s' is out of range", q2);
                }
                q = end;
            }
        }
        t.len = (int)(q - p);
        adv(lx, t.len);
        return t;
    }
    if (is_name0((unsigned char)c)) {
        const char *q = p;
        while (is_name(*q)) q++;
        int n = (int)(q - p);
        adv(lx, n);
        for (size_t i = 0; i < sizeof keywords / sizeof keywords[0]; i++)
            if ((int)strlen(keywords[i].s) == n &&
                memcmp(keywords[i].s, p, (size_t)n) == 0)
                return mk(lx, keywords[i].t, p, n, line, col);
        return mk(lx, T_NAME, p, n, line, col);
    }
    if (c == '"') {
        const char *q = p + 1;
        while (*q && *q != '"' && *q != '\n') {
            if (*q == '\\' && q[1] && q[1] != '\n') q++;
            q++;
        }
        if (*q != '"')
            return bad(lx, p, (int)(q - p), line, col,
                       "unterminated string (a string ends on its own line)%s",
                       "");
        int n = (int)(q + 1 - p);
        adv(lx, n);
        return mk(lx, T_STR, p, n, line, col);
    }
    toktype t = T_BAD;
    int n = 1;
    switch (c) {
    case '(': t = T_LP; break;
    case ')': t = T_RP; break;
    case '[': t = T_LB; break;
    case ']': t = T_RB; break;
    case '{': t = T_LC; break;
    case '}': t = T_RC; break;
    case ',': t = T_COMMA; break;
    case ':': t = T_COLON; break;
    case ';': t = T_SEMI; break;
    case '+': t = T_PLUS; break;
    case '-': t = T_MINUS; break;
    case '*': t = T_STAR; break;
    case '/': t = T_SLASH; break;
    case '^': t = T_CARET; break;
    case '.': t = p[1] == '.' ? (n = 2, T_DOTDOT) : T_DOT; break;
    case '=': t = p[1] == '=' ? (n = 2, T_EQEQ) : T_EQ; break;
    case '<': t = p[1] == '=' ? (n = 2, T_LE) : T_LT; break;
    case '>': t = p[1] == '=' ? (n = 2, T_GE) : T_GT; break;
    case '!':
        if (p[1] == '=') { t = T_NE; n = 2; }
        break;
    default: break;
    }
    if (t == T_BAD) {
        char ch[16];
        if (isprint((unsigned char)c)) snprintf(ch, sizeof ch, "'%c'", c);
        else snprintf(ch, sizeof ch, "byte 0x%02X", (unsigned char)c);
        snprintf(lx->err, sizeof lx->err, "unexpected character %s", ch);
        adv(lx, 1);
        return mk(lx, T_BAD, p, 1, line, col);
    }
    token tk = mk(lx, t, p, n, line, col); /* its nest: before it opens */
    if (t == T_LP || t == T_LB || t == T_LC) {
        if (lx->nopen >= LX_MAXNEST) {
            snprintf(lx->err, sizeof lx->err,
                     "brackets nested deeper than %d", LX_MAXNEST);
            adv(lx, 1);
            return mk(lx, T_BAD, p, 1, line, col);
        }
        lx->open_line[lx->nopen] = line;
        lx->open_col[lx->nopen] = col;
        lx->open[lx->nopen++] = c;
    } else if ((t == T_RP || t == T_RB || t == T_RC) && lx->nopen > 0) {
        /* a closer must match the innermost opener; otherwise it is the
         * error, and the opener stays open */
        char want = lx->open[lx->nopen - 1] == '(' ? ')'
                    : lx->open[lx->nopen - 1] == '[' ? ']' : '}';
        if (c != want) {
            snprintf(lx->err, sizeof lx->err,
                     "'%c' does not close '%c' at %d:%d (expected '%c')", c,
                     lx->open[lx->nopen - 1], lx->open_line[lx->nopen - 1],
                     lx->open_col[lx->nopen - 1], want);
            adv(lx, 1);
            return mk(lx, T_BAD, p, 1, line, col);
        }
        lx->nopen--;
    }
    adv(lx, n);
    return tk;
}
