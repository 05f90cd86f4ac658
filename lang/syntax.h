/* syntax.h - the language's own ground: memory (arena, text buffers),
 * sources, units, tokens, the syntax tree, and the lexer and parser */
#ifndef DRL_SYNTAX_H
#define DRL_SYNTAX_H

#include <stddef.h>
#include <stdint.h>

/* ------------------------------------------------ arena: one funnel */
typedef struct ar_block ar_block;
typedef struct {
    ar_block *head;
    size_t used, limit; /* bytes handed out, and the cap (bounded memory) */
} arena;
void *ar_alloc(arena *a, size_t n); /* zeroed; NULL past the limit */
char *ar_strndup(arena *a, const char *s, size_t n);
void ar_free(arena *a);

/* text built in memory (json.c): a growing buffer; numbers that read back
 * exactly; JSON strings (bytes that are not UTF-8 become U+FFFD) and
 * numbers (null for NaN and Inf) */
typedef struct {
    char *b;
    size_t n, cap;
    int bad;   /* out of memory: the text is incomplete */
} sbuf;
void sb_add(sbuf *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void sb_free(sbuf *s);
void sb_num(sbuf *s, double x);
void js_str(sbuf *s, const char *t);
void js_num(sbuf *s, double x);
/* ', "key": x' */
void js_field(sbuf *s, const char *key, double x);
int sb_write(const sbuf *s, const char *path); /* 0, or -1 */

/* ------------------------------------------------ source files */
typedef struct {
    const char *name; /* path or label, for messages */
    const char *text; /* NUL-terminated, owned by the arena */
    size_t len;
    int line0;        /* line number of its first line (REPL chunks); 0 = 1 */
} srcfile;

/* ------------------------------------------------ units */
enum { D_L, D_T, D_P, D_R, D_F, D_I, D_V, D_N }; /* ft s psi rev lbf A V */
typedef struct { int8_t e[D_N]; } dim;
/* canonical units: ft, s, psi, rev, lbf, A, V (and their products) */
int un_lookup(const char *name, size_t len, double *scale, dim *d);
int dim_eq(dim a, dim b);
int dim_none(dim a);
dim dim_mul(dim a, dim b);
dim dim_div(dim a, dim b);
dim dim_pow(dim a, int k);
/* a name for the dimension and the factor from canonical to it, for
 * printing: pressure in psi, rev/time in rpm, length/time in ft/hr... */
const char *un_show(dim d, double *factor, char *buf, size_t n);
/* the language's one edit distance (for did-you-mean): insertions,
 * deletions, substitutions and swaps of neighbours, when it is at most k,
 * else k + 1 (a suggestion is only ever 1 or 2 edits away) */
int sx_edit_distance(const char *a, int la, const char *b, int lb, int k);
/* the candidate nearest to s[0..len) when it is close (a typo: 1 edit for
 * up to 4 letters, 2 beyond, and fewer edits than letters), else NULL */
const char *sx_nearest(const char *s, int len, const char *const *cands,
                       int n);
/* the unit name nearest to s[0..len), or NULL */
const char *un_nearest(const char *s, int len);
/* human dimension name for messages: "pressure", "length/time", ... */
const char *un_dimname(dim d, char *buf, size_t n);
/* a run log's column (drl_row): its dimension, and the factor from the
 * core's unit to the canonical one */
dim un_col_dim(int col);
double un_col_scale(int col);
extern const dim DIM_NONE, DIM_PSI, DIM_RPM, DIM_FT, DIM_S, DIM_FTHR,
    DIM_INREV, DIM_RPMPSI, DIM_HZ;

/* ------------------------------------------------ tokens */
typedef enum {
    T_EOF, T_NL, T_NUM, T_STR, T_NAME,
    T_LP, T_RP, T_LB, T_RB, T_LC, T_RC, T_COMMA, T_COLON, T_SEMI, T_DOT,
    T_DOTDOT, T_EQ, T_PLUS, T_MINUS, T_STAR, T_SLASH, T_CARET,
    T_LT, T_LE, T_GT, T_GE, T_EQEQ, T_NE,
    /* keywords */
    T_USE, T_LET, T_FN, T_FOR, T_IN, T_RUN, T_PRINT, T_ASSERT, T_AND, T_OR,
    T_NOT, T_TRUE, T_FALSE, T_ELSE, T_TUNE, T_DATA, T_COMPARE, T_IDENTIFY,
    T_EXPLAIN, T_WHEN, T_PLOT, T_REPORT,
    T_BAD
} toktype;

typedef struct {
    toktype t;
    const char *p; /* start in the source */
    int len;
    int line, col;
    double num;    /* T_NUM: value in canonical units */
    dim d;         /* T_NUM: its dimension */
    int has_unit;
    int nest;      /* brackets open before this token */
} token;

#define LX_MAXNEST 200
typedef struct {
    const srcfile *f;
    const char *p;
    int line, col;
    /* open brackets, innermost last: a newline separates statements only
     * at top level or directly inside '{' */
    char open[LX_MAXNEST];
    int open_line[LX_MAXNEST], open_col[LX_MAXNEST];
    int nopen;
    char err[160];
} lexer;

void lx_init(lexer *lx, const srcfile *f);
/* next token; T_BAD with lx->err set on a lexical error */
token lx_next(lexer *lx);
const char *tok_name(toktype t);

/* ------------------------------------------------ syntax tree */
typedef enum {
    N_NUM, N_STR, N_BOOL, N_NAME, N_LIST, N_REC, N_CALL, N_FIELD, N_INDEX,
    N_UNARY, N_BIN, N_WINDOW,
    /* statements */
    N_USE, N_LET, N_FNDEF, N_RUN, N_STMT, N_FOR, N_PRINT, N_ASSERT, N_BLOCK, N_SHOW,
    N_WHEN /* a field run's rule: when cond [for hold]: act */
} nkind;

typedef struct node node;
typedef struct {
    const char *name; /* NULL for positional args / list items */
    int nlen;
    node *key;        /* record field keyed by a quantity (table rows) */
    node *v;
} item;

struct node {
    nkind k;
    const srcfile *f;
    int line, col;
    const char *src; /* the expression's own text, for assert messages */
    int srclen;
    int depth;       /* height of the tree below: evaluation recurses on it */
    union {
        struct { double x; dim d; int has_unit; } num;
        struct { const char *s; int len; } str;     /* N_STR, N_NAME */
        int b;
        struct { int n; item *it; node *fn; /* LIST, REC, CALL (fn set
                                                 for CALL) */
                 int dup; } list; /* REC: 1 + the index of the first field
                                     named as an earlier one, 0: none
                                     (the parser finds it once) */
        struct { node *a; const char *name; int nlen; } field;
        struct { node *a, *b; } index;
        struct { toktype op; node *a, *b; } op;     /* UNARY, BIN */
        struct { int by_depth; node *lo, *hi; } win;
        struct {
            const char *name; int nlen;   /* LET/FNDEF/RUN/TUNE/FOR */
            const char *kind; int klen;   /* LET: the definition kind or 0 */
            node *v;                      /* value, body, record, list */
            int nparam;
            const char **param; int *plen;
            node *body;                   /* FOR */
        } st;
        struct { int n; node **s; } block; /* N_BLOCK, N_PRINT (exprs) */
        struct { node *cond, *hold, *act; } when;
    } u;
};

/* parse a whole file; errors go through the callback, recovering at
 * statement boundaries; returns the block (possibly partial) */
typedef void (*ps_err_fn)(void *ctx, const srcfile *f, int line, int col,
                          const char *msg);
node *ps_parse(arena *a, const srcfile *f, ps_err_fn err, void *ctx,
               int *nerr);
/* The REPL's form: a bare expression is a statement that shows its value
 * (N_SHOW); *incomplete is set when the text ends inside an open bracket,
 * after an operator or a keyword that needs more, and *open then names
 * what is open ('(', '[', '{' or '.' for a dangling operator). */
node *ps_parse_repl(arena *a, const srcfile *f, ps_err_fn err, void *ctx,
                    int *nerr, int *incomplete, char *open);

#endif
