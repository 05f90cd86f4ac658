/* lang_int.h - internals of the .drl language shared by its files */
#ifndef DRL_LANG_INT_H
#define DRL_LANG_INT_H

#include <setjmp.h>
#include <stdint.h>

#include "drl_thesis.h"
#include "drl_tune.h"
#include "lang.h"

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
/* human dimension name for messages: "pressure", "length/time", ... */
const char *un_dimname(dim d, char *buf, size_t n);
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
    N_USE, N_LET, N_FNDEF, N_RUN, N_TUNE, N_MEAS, N_FOR, N_PRINT, N_ASSERT, N_BLOCK, N_SHOW,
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
        struct { int n; item *it; node *fn; } list; /* LIST, REC, CALL
                                                       (fn set for CALL) */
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

/* ------------------------------------------------ values */
typedef enum {
    V_NIL, V_NUM, V_BOOL, V_STR, V_SYM, V_LIST, V_REC, V_FN, V_BUILTIN,
    V_OBJ, V_RUN, V_SIGNAL, V_WINDOW, V_RANGE
} vkind;

typedef enum {
    O_ROCK, O_STRATA, O_TF, O_ACT, O_DRILL, O_PIV, O_PRESETS, O_CTL, O_SCHED,
    O_DATA, O_MODEL, O_EFFECT, O_DRIVER, O_GUARD, O_POINT
} okind;

typedef struct value value;
typedef struct env env;
typedef struct builtin builtin;
typedef struct runres runres;

struct value {
    vkind k;
    double x;          /* NUM (canonical units); WINDOW, RANGE lo */
    dim d;             /* NUM, WINDOW */
    double hi;         /* WINDOW, RANGE */
    int b;             /* BOOL; WINDOW by_depth; RANGE log scale */
    const char *s;     /* STR, SYM (not terminated: slen) */
    int slen;
    int n;             /* LIST, REC */
    value *items;
    const char **keys; /* REC: field names (NULL for table rows) */
    int *klens;
    value *tkeys;      /* REC: table-row keys, or NULL */
    okind ok;          /* OBJ */
    void *obj;
    const node *fn;    /* FN */
    const builtin *bi; /* BUILTIN */
    runres *run;       /* RUN, SIGNAL */
    int col;           /* SIGNAL: drl_row column */
    const node *at;    /* where the value was made (for messages) */
};

struct runres {
    runres *next;      /* every run of the interpreter, to free their logs */
    const node *at;    /* the run statement */
    const char *name;
    int nlen;
    drl_rec rec;
    int simulated;     /* 0 in check mode: queries give placeholders */
    int replaced;      /* REPL: a later run of the name took its place */
    double dt_log;
    int switches;
    double t_end, depth_end;
    const drl_strata *strata; /* its rock layers, when known */
    unsigned absent;   /* a log read back: the columns it did not have */
    const char *file;  /* ... and its file */
};

typedef struct interp interp;
struct builtin {
    const char *name;
    const char *sig;   /* "peak(signal, [window])" */
    const char *doc;   /* one line, for drl help */
    value (*fn)(interp *in, const node *call, int argc, const value *argv,
                const char *const *names, const int *nlens);
};
extern const builtin drl_builtins[];
extern const int drl_nbuiltins;

/* Actuators and drills are kept as their description (a few hundred
 * bytes); the runtime blocks, with their input rings, are built per run. */
typedef struct {
    drl_act_kind kind;
    drl_tf up, down;
    double deadband;
} actspec;

typedef struct {
    actspec feed, rot;
    drl_plantcfg cfg;
} drillspec;

/* a builtin's arguments, and the helpers every builtin reads them with
 * (builtin.c): each one asked for is marked used, so bi_done catches a
 * typo or an extra argument */
typedef struct {
    interp *in;
    const node *call;
    const char *fname;
    int argc;
    const value *argv;
    const char *const *names;
    const int *nlens;
    unsigned used;
} bi_args;
/* where argument i was written (the call when i < 0) */
const node *bi_where(const bi_args *a, int i);
/* the index of the argument named name, or at position pos; -1 */
int bi_find(bi_args *a, const char *name, int pos);
const value *bi_need(bi_args *a, const char *name, int pos);
double bi_num(bi_args *a, const char *name, int pos, dim d);
double bi_num_or(bi_args *a, const char *name, int pos, dim d, double dflt);
void *bi_obj(bi_args *a, const char *name, int pos, okind k);
void bi_done(bi_args *a, const char *known);
void *bi_mkobj(interp *in, const node *at, size_t n);
value bi_objv(okind k, void *p);

#define EV_MAXFILES 64
#define EV_MAXCALL 64
#define EV_MAXDEPTH 1000 /* nested evaluations: about 2 MB of C stack */
#define EV_MAXROWS 30000000 /* logged rows, all runs of a script (2.6 GB) */

struct interp {
    arena a;
    const drl_script_opts *o;
    env *global;
    /* loaded files, for 'use' (each once) and for cycles */
    const srcfile *files[EV_MAXFILES];
    int nfiles;
    const char *loading[EV_MAXFILES]; /* the use chain */
    int nloading;
    const node *callstack[EV_MAXCALL];
    int ncall;
    int edepth;        /* evaluations under way (see EV_MAXDEPTH) */
    int nan_arg;       /* a builtin got a number from an unsimulated run */
    size_t rows_total; /* log rows allocated by all runs */
    int repl;          /* a REPL session: redefinition is allowed */
    int dry;           /* check mode: no simulation, no output */
    int only_matched;  /* --only NAME met its run */
    int touched_unsim; /* a query read a run that was not simulated */
    drl_sim *scratch_sim;
    runres *runs;      /* their recorders are malloc'ed: freed with in */
    const char *fcanon[EV_MAXFILES]; /* canonical paths of files[] */
    int asserts_failed, asserts_run, runs_done, tunes_done;
    int meas_done[3]; /* compare, identify, explain */
    /* measured logs read or generated: their series are malloc'ed */
    struct measres *logs;
    /* compare, identify and explain reports for --json */
    sbuf *reports;
    int nreports;
    /* diagnostics */
    drl_diag *diags;
    int ndiag, capdiag;
    jmp_buf *jb;       /* where an evaluation error unwinds to */
    drl_script_status status;
    /* the JSON objects of the tunes so far (--json rewrites the file
     * after each one) */
    const char **tune_json; /* in the arena, grown by doubling */
    int ntune_json, captune_json;
    /* --set overrides: the parsed value of each, and whether a let took it */
    const node *set_expr[32];
    int set_used[32];
};

void ev_error(interp *in, const node *at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4), noreturn));
void ev_diag(interp *in, const srcfile *f, int line, int col, const char *msg);
value ev_num(double x, dim d);
value ev_nil(void);
const char *ev_kindname(const value *v, char *buf, size_t n);
/* format a value for print and messages */
void ev_show(const value *v, char *buf, size_t n);
/* argument helpers for builtins */
int ev_arg(int argc, const char *const *names, const int *nlens,
           const char *name, int pos);
double ev_want_num(interp *in, const node *at, const value *v, dim d,
                   const char *what);
void *ev_want_obj(interp *in, const node *at, const value *v, okind k,
                  const char *what);
int ev_sym_is(const value *v, const char *s);
int ev_equal(const value *a, const value *b, int *eq);
/* a record's field by name, or NULL */
const value *ev_field(const value *r, const char *name);
/* where a value was written, or dflt */
static inline const node *ev_at(const value *v, const node *dflt)
{
    return v->at ? v->at : dflt;
}
/* a line of the script's output (nothing in check mode), and a text of
 * several lines, one call each */
void ev_say(interp *in, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void ev_say_lines(interp *in, const char *text);
/* every field of rec is one of names[0..n); else an error with a
 * nearest-match suggestion, or with the parenthetical list */
void ev_check_fields(interp *in, const node *st, const value *rec,
                     const char *what, const char *const *names, int n,
                     const char *list);
/* the candidate nearest to s[0..len) when it is close (a typo), else NULL */
const char *ev_nearest(const char *s, int len, const char *const *cands,
                       int n);
typedef value (*env_eval_fn)(void *ctx, const node *n);
/* builds the core objects of a run record and simulates it (not in check
 * mode); 'until' is analysed, not evaluated: depth >= D, time >= T */
runres *ev_simulate(interp *in, const node *at, const char *name, int nlen,
                    const value *rec, const node *until, env_eval_fn ev,
                    void *ctx);
/* the set-up that run and tune share: from, limit, dt, log and until of a
 * run-like record into cfg; an rpm value (a speed into cfg->rpm_set, or
 * the schedule returned); a drill value's runtime blocks into dr */
void ev_run_cfg(interp *in, const node *at, const value *rec,
                const node *until, env_eval_fn ev, void *ctx, drl_simcfg *cfg,
                const char *what);
const drl_sched *ev_rpm_arg(interp *in, const value *v, drl_simcfg *cfg,
                            const char *what);
void ev_drill_build(interp *in, const node *at, const void *drill,
                    drl_drill *dr);

/* measured data (measure.c): the data, compare, identify and explain
 * statements, and the builtins column, effect and model */
#include "drl_meas.h"
typedef struct measres {
    struct measres *next;
    drl_meas m;
    char name[64];
} measres;
value ms_statement(interp *in, const node *st, const char *name,
                   const value *rec, env_eval_fn ev, void *ctx);
/* a model replayed on a data log: the channel col, malloc'ed (the caller
 * frees it); *log is the data's log */
float *ms_simulate(interp *in, const node *st, const value *model,
                   const value *data, int col, const drl_meas **log);
/* a path written in a script: relative to the script's folder */
const char *ms_script_path(interp *in, const node *st, const char *p);
value ms_b_column(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens);
value ms_b_effect(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens);
value ms_b_model(interp *in, const node *call, int argc, const value *argv,
                 const char *const *names, const int *nlens);
/* field runs (fieldlang.c): the driver and guard builtins, and a run
 * with a 'driver' */
value fl_b_point(interp *in, const node *call, int argc, const value *argv,
                 const char *const *names, const int *nlens);
value fl_b_modbus(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens);
value fl_b_sim(interp *in, const node *call, int argc, const value *argv,
               const char *const *names, const int *nlens);
value fl_b_replay(interp *in, const node *call, int argc, const value *argv,
                  const char *const *names, const int *nlens);
value fl_b_stdio(interp *in, const node *call, int argc, const value *argv,
                 const char *const *names, const int *nlens);
value fl_b_guard(interp *in, const node *call, int argc, const value *argv,
                 const char *const *names, const int *nlens);
runres *fl_field(interp *in, const node *at, const char *name, int nlen,
                 const value *rec, const node *until, env_eval_fn ev, void *ctx);
/* the plot and report statements (plotlang.c) */
value pl_statement(interp *in, const node *st, const char *name, const value *rec);
value pl_b_runs(interp *in, const node *call, int argc, const value *argv,
                const char *const *names, const int *nlens);
value pl_b_load_log(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens);
/* the tune statement (tuning.c): searches, reports, and returns the value
 * bound to its name */
value tn_tune(interp *in, const node *st, const char *name,
              const value *rec, const node *until, env_eval_fn ev, void *ctx);
/* a drl_row column's dimension, and the factor from the core's unit to the
 * canonical one */
dim ev_col_dim(int col);
double ev_col_scale(int col);
/* evaluate an expression in the global environment (rock laws fold their
 * free names to constants with it) */
value ev_eval_global(interp *in, const node *n);
interp *ev_new(const drl_script_opts *o);
drl_script_status ev_feed(interp *in, const char *name, const char *text,
                          int line0, int *incomplete, char *open);
drl_script_status ev_load_into(interp *in, const char *path);
const char *ev_global_name(interp *in, int i, int *len);
const node *ev_global_def(interp *in, const char *s, int len);
drl_script_status ev_run_top(interp *in, const srcfile *f);
/* text held in memory as a source, copied into the arena; NULL when out
 * of memory */
const srcfile *ev_text_source(interp *in, const char *name, const char *text,
                              int line0);
int ev_load_file(interp *in, const node *at, const char *path,
                 const srcfile **out);
