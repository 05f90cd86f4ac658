/* interp.h - what the evaluator offers the files that extend it: values,
 * the interpreter, and the tables through which builtins and statements
 * register (libs.c lists them); a statement or builtin module includes
 * this header and no other of the language's */
#ifndef DRL_INTERP_H
#define DRL_INTERP_H

#include <setjmp.h>

#include "thesis/drl_thesis.h"
#include "tune/drl_tune.h"
#include "meas/drl_meas.h"
#include "lang.h"
#include "syntax.h"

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
typedef struct ev_lib ev_lib;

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
    double depth_stop; /* its depth target (0: none) */
    const drl_strata *strata; /* its rock layers, when known */
    unsigned absent;   /* a log read back: the columns it did not have */
    const char *file;  /* ... and its file */
    const drl_ctlspec *ctl; /* its controller: its presets are the
                               figures' reference lines (NULL: open loop
                               or a log) */
    /* what a report says was run (a log read back has none of it:
     * drill NULL).  Names are as the script wrote them (len 0: the value
     * was not a plain name), not terminated. */
    const struct drillspec *drill;
    const char *drill_name, *ctl_name, *strata_name, *feed_name, *rpm_name;
    int drill_nlen, ctl_nlen, strata_nlen, feed_nlen, rpm_nlen;
    double rpm_set;    /* rpm; NaN: a schedule */
    double feed_set;   /* open loop: psi; NaN: a schedule or closed loop */
    double d0, t_max, dt; /* from (ft), time limit (s), plant step (s) */
    /* lib_loop.c: the drill's runtime blocks, built at its first
     * margins() (they are large: the actuators' histories) */
    drl_drill *loop_drill;
    /* a depth-indexed log read back (load_log): the log itself, drawn by
     * depth with its wob and torque (NULL: the rows only) */
    const drl_meas *log;
};

/* A statement's fields (or a record builtin's): the one list that both
 * the checker and drl help read.  A file writes it once as a macro
 * FIELDS(X) of X(name, takes, doc) entries (takes: what the field holds,
 * with its unit; doc: what it does and its default), and expands it with
 * EV_FDOC into the table and with EV_FTEXT into the help text. */
typedef struct {
    const char *name, *takes, *doc;
} ev_fdoc;
#define EV_FDOC(n, t, d) {n, t, d},
#define EV_FTEXT(n, t, d) "\n  " n ": " t " - " d

typedef struct interp interp;
struct builtin {
    const char *name;
    const char *sig;   /* "peak(signal, [window])" */
    const char *doc;   /* for drl help: a line, then (a record builtin)
                          one line a field, EV_FTEXT */
    value (*fn)(interp *in, const node *call, int argc, const value *argv,
                const char *const *names, const int *nlens);
};

/* Actuators and drills are kept as their description (a few hundred
 * bytes); the runtime blocks, with their input rings, are built per run. */
typedef struct {
    drl_act_kind kind;
    drl_tf up, down;
    double deadband;
} actspec;

typedef struct drillspec {
    actspec feed, rot;
    drl_plantcfg cfg;
    /* its actuators' names as the script gave them (len 0: not a plain
     * name), for a report */
    const char *feed_name, *rot_name;
    int feed_nlen, rot_nlen;
} drillspec;

/* a builtin's arguments, and the helpers every builtin reads them with
 * (args.c): each one asked for is marked used, so bi_done catches a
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
/* the same, for a builtin whose arguments are a field table */
void bi_done_fdocs(bi_args *a, const ev_fdoc *fields, int n);
void *bi_mkobj(interp *in, const node *at, size_t n);
value bi_objv(okind k, void *p);
/* a core call's status: an error at 'at', unless an argument was a
 * placeholder of a run not simulated (the real pass will validate it) */
void bi_core(interp *in, const node *at, const char *fname, drl_status st,
             const drl_err *e);
/* A bound far outside any rotary drill's working range (the thesis
 * drill, the P&H 120A, turns to about 150 rpm on about 3500 psi): a value
 * past one is a typo or a unit slip, refused where it is written instead
 * of simulated into nonsense.  lang/reference.md lists each with its
 * reason. */
typedef struct {
    double lo, hi;
    int open_lo;           /* lo itself is refused */
    const char *unit, *why;
} bi_bound;
/* the ones a run's fields and the builtins share (args.c) */
extern const bi_bound BI_RPM, BI_PSI, BI_DEPTH;
/* x, in the bound's unit, within b; else a located error at 'at' that
 * names what, the bound and its reason.  NaN (a placeholder of check
 * mode: a run not simulated) passes. */
double bi_within(interp *in, const node *at, const char *what, double x,
                 const bi_bound *b);
/* a builtin's first line: its arguments as 'a' (nan_arg then tracks
 * placeholders among them) */
#define BI_BEGIN(name_)                                                  \
    bi_args a = {in, call, name_, argc, argv, names, nlens, 0};         \
    in->nan_arg = 0

#define EV_MAXFILES 64
#define EV_MAXCALL 64
#define EV_MAXDEPTH 1000 /* nested evaluations: about 2 MB of C stack */
#define EV_MAXROWS 30000000 /* logged rows, all runs of a script (2.6 GB) */
#define EV_MAXLOOP LX_MAXNEST /* nested loops (each a '{') */
#define EV_MAXPASSES 1000000 /* loop passes, all loops of a script (of a
                                small body: 0.3 s; 1 s under ASan) */
#define EV_MAXDIAG 200 /* diagnostics kept: the first, a count, the last */

struct interp {
    arena a;
    const drl_script_opts *o;
    env *global;
    int nfixed;        /* its first entries: the builtins and choices */
    /* loaded files, for 'use' (each once) and for cycles */
    const srcfile *files[EV_MAXFILES];
    int nfiles;
    const char *loading[EV_MAXFILES]; /* the use chain */
    int nloading;
    const node *callstack[EV_MAXCALL];
    int ncall;
    env *callenv[EV_MAXCALL]; /* each call depth's scope, reused */
    env *loopenv[EV_MAXLOOP]; /* each loop depth's scope, reused */
    int nloop;         /* loops under way */
    char sfx[EV_MAXLOOP * 12]; /* their pass numbers: "_2_1" */
    long passes;       /* loop passes so far (EV_MAXPASSES) */
    int edepth;        /* evaluations under way (see EV_MAXDEPTH) */
    int nan_arg;       /* a builtin got a number from an unsimulated run */
    size_t rows_total; /* log rows allocated by all runs */
    int repl;          /* a REPL session: redefinition is allowed */
    int dry;           /* check mode: no simulation, no output */
    int only_matched;  /* --only NAME met its run */
    int touched_unsim; /* a query read a run that was not simulated */
    drl_sim *scratch_sim;
    runres *runs;      /* their recorders are malloc'ed: freed with in */
    /* a hash index of runs by name (eval.c: run_named), of the list up to
     * runs_indexed */
    struct { runres *r; int seq; } *runslot;
    unsigned nrunslot;
    runres *runs_indexed;
    int nruns_indexed;
    const char *fcanon[EV_MAXFILES]; /* canonical paths of files[] */
    int asserts_failed, asserts_run, runs_done, tunes_done;
    int meas_done[4]; /* compare, identify, explain, fit */
    /* measured logs read or generated: their series are malloc'ed */
    struct measres *logs;
    /* compare, identify and explain reports for --json */
    sbuf *reports;
    int nreports;
    const ev_lib *const *libs; /* its builtins and statements */
    /* diagnostics */
    drl_diag *diags;
    int ndiag, capdiag;
    int ndiag_seen;    /* counting those past EV_MAXDIAG */
    const srcfile *dline_f; /* the start of the line last shown */
    int dline;
    const char *dline_p;
    jmp_buf *jb;       /* where an evaluation error unwinds to */
    drl_script_status status;
    /* the JSON objects of the tunes so far (--json rewrites the file
     * after each one) */
    const char **tune_json; /* in the arena, grown by doubling */
    int ntune_json, captune_json;
    /* --set overrides: the parsed value of each, and whether a let or a
     * statement's field took it; the top-level lets and the statements
     * of the script, for the message when one took none */
    const node *set_expr[32];
    int set_used[32];
    const node *set_seen[64];
    int nset_seen;
    /* the asserts the run checked, in order (drl_script_assert) */
    struct ev_assert { const char *file; int line, held; } *arec;
    int narec, caparec;
};

void ev_error(interp *in, const node *at, const char *fmt, ...)
    __attribute__((format(printf, 3, 4), noreturn));
void ev_diag(interp *in, const srcfile *f, int line, int col, const char *msg);
/* out of memory at 'at': exit 70, with the limit when it was the arena's */
void ev_oom(interp *in, const node *at) __attribute__((noreturn));
value ev_num(double x, dim d);
value ev_nil(void);
value ev_str(const char *s, size_t n); /* s is not copied */
value ev_bool(int b);
/* a record with room for n fields, filled in order by ev_rec_put (a
 * value without a place takes at) */
value ev_rec_new(interp *in, const node *at, int n);
void ev_rec_put(value *r, const char *key, value v, const node *at);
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
/* every field written in the record node rn is one of fields[0..n);
 * else an error at the field, with a nearest-match suggestion and the
 * list ('what' names the statement in the message) */
void ev_check_fdocs(interp *in, const node *rn, const char *what,
                    const ev_fdoc *fields, int n);
/* the i-th choice word (hold, thesis, depth ...: a name no script may
 * take) and what it is; NULL past the end */
const char *ev_choice(int i, const char **what);
/* the candidate nearest to s[0..len) when it is close (a typo), else NULL */
const char *ev_nearest(const char *s, int len, const char *const *cands,
                       int n);
/* "; did you mean 'x'?" when a candidate is close to s[0..len), else "",
 * into buf (for a message: "no signal 'prto'%s (...)") */
const char *ev_suggest(char *buf, size_t n, const char *s, int len,
                       const char *const *cands, int nc);
/* the same among a run log's signals (drl_col_names) */
const char *ev_suggest_signal(char *buf, size_t n, const char *s, int len);
typedef value (*env_eval_fn)(void *ctx, const node *n);
/* a path a script names: relative to the folder of the script that
 * names it */
const char *ev_script_path(interp *in, const node *st, const char *p);
/* a file the script writes (what names it in messages): inside --out DIR,
 * or the script's folder without one; an absolute path or '..' is an
 * error at 'at' */
const char *ev_out_path(interp *in, const node *at, const char *p,
                        const char *what);
/* the line a run prints when it ends (and the REPL when it shows one) */
void ev_run_summary(interp *in, const runres *r);

/* ------------------------------------------------ libraries
 * Builtins and statements come in libraries (libs.c lists them, as Lua's
 * linit.c does): the evaluator is handed the list and names no module. */

/* what a statement 'keyword name { fields }' is handed */
typedef struct {
    const node *st;     /* the statement */
    const char *name;   /* its name; in loops "name_2_1" */
    int nlen;
    const value *rec;   /* its fields, evaluated */
    const node *until;  /* its 'until' (data: its 'where'), analysed, not
                           evaluated */
    env_eval_fn ev;     /* evaluates in the statement's scope */
    void *ctx;
} stmt_args;

typedef struct {
    const char *keyword; /* "tune", "explain", "run" ... */
    const char *needs;   /* taken only when the fields hold this one
                            (NULL: always); the first that fits wins */
    int until;           /* may carry an 'until' (1), or a 'where' (2:
                            data's row filter), analysed, not evaluated */
    value (*exec)(interp *in, const stmt_args *a);
    const char *sig;     /* "run NAME { field: value, ... }", one line */
    const char *doc;     /* a line, then one line a field (EV_FTEXT) */
    const ev_fdoc *fields; /* what the record may hold, checked before any
                              field is evaluated (a misspelt 'until' is an
                              unknown field, not a failed comparison) */
    int nfields;
} stmt_def;

/* the number of entries of a library's table */
#define EV_COUNT(tab) ((int)(sizeof(tab) / sizeof(tab)[0]))

struct ev_lib {
    const builtin *builtins;
    int nbuiltins;
    const stmt_def *stmts;
    int nstmts;
};

/* the measured logs a script read or generated (stmt_meas.c keeps them;
 * the interpreter frees their series) */
typedef struct measres {
    struct measres *next;
    drl_meas m;
    char name[64];
} measres;

/* evaluate an expression in the global environment (rock laws fold their
 * free names to constants with it) */
value ev_eval_global(interp *in, const node *n);
/* an interpreter with the libraries libs (NULL-terminated) */
interp *ev_new(const drl_script_opts *o, const ev_lib *const *libs);
drl_script_status ev_feed(interp *in, const char *name, const char *text,
                          int line0, int *incomplete, char *open);
drl_script_status ev_load_into(interp *in, const char *path);
const char *ev_global_name(interp *in, int i, int *len);
const node *ev_global_def(interp *in, const char *s, int len);
const value *ev_global_value(interp *in, const char *s, int len);
const char *ev_global_field(interp *in, const char *path, int i, int *len);
drl_script_status ev_run_top(interp *in, const srcfile *f);
/* evaluates the expression text in the global environment: 0 and *v,
 * or -1 with the message ("name:col: msg") in err; the interpreter's
 * status and diagnostics are as they were */
int ev_eval_text(interp *in, const char *name, const char *text, value *v,
                 char *err, size_t n);
/* text held in memory as a source, copied into the arena; NULL when out
 * of memory */
const srcfile *ev_text_source(interp *in, const char *name, const char *text,
                              int line0);
int ev_load_file(interp *in, const node *at, const char *path,
                 const srcfile **out);

#endif
