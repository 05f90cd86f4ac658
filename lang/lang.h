/*
 * lang.h - the .drl scenario language: parse, check and run a script.
 *
 * Ownership: a drl_script owns everything it parsed and evaluated (one
 * arena); drl_script_free releases it all.  Nothing here prints: messages
 * collect in the script's diagnostics and the caller formats them
 * (drl_diag_format gives "file:line:col: error: msg", the source line and
 * a caret).
 */
#ifndef DRL_LANG_H
#define DRL_LANG_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

#include "drl.h"
#include "meas/drl_meas.h"
#include "par/drl_par.h"
#include "tune/drl_tune.h"

typedef enum {
    DRL_SCRIPT_OK = 0,
    DRL_SCRIPT_ASSERT = 1,  /* ran, and an assert failed */
    DRL_SCRIPT_INTERLOCK = 3, /* a field run stopped on an interlock or a
                                 fault (the safe action ran) */
    DRL_SCRIPT_STOPPED = 130, /* a field run stopped by the operator */
    DRL_SCRIPT_ERROR = 65,  /* syntax, name, type or unit error */
    DRL_SCRIPT_NOINPUT = 66,/* a file (script or use) cannot be read */
    DRL_SCRIPT_INTERNAL = 70,
    DRL_SCRIPT_IO = 74
} drl_script_status;

typedef struct {
    const char *file; /* as given to the loader */
    int line, col;    /* 1-based; 0 when not tied to a place */
    char msg[256];
    const char *src_line; /* start of the source line (not terminated) */
    int src_len;
} drl_diag;

typedef struct drl_script drl_script;

/* at most this many --set overrides (drl_script_opts.set_name) */
#define DRL_SET_MAX 32

/* Output of a script (print, run summaries, assert results), one line a
 * call; the program decides where it goes. */
typedef void (*drl_out_fn)(void *ctx, const char *line);

/* how far a long piece of work has come: done of total in unit (total 0:
 * not known, as for a run that ends on a depth it may never reach) */
typedef struct {
    const char *kind;  /* "run", "compare", "identify", "explain", "data"
                          (a generated log) */
    const char *name;  /* the statement's name */
    double done, total;
    const char *unit;  /* what done and total count: "s", "ft", "fits",
                          "samples" (a replay of a log: compare, data) */
} drl_work;

typedef struct {
    const char *stdlib_dir;  /* where `use "name"` looks after the script's
                                folder */
    const char *out_dir;     /* NULL: no CSV logs */
    const char *only;        /* run only the run of this name (NULL: all) */
    int check_only;          /* parse and check, no simulation */
    drl_out_fn out;
    void *out_ctx;
    /* set non-zero (from a signal handler) to stop the run under way */
    volatile sig_atomic_t *interrupt;
    /* tune: a JSON report of every tune into this file (NULL: none); the
     * .drl snippets go to out_dir */
    const char *json_path;
    /* which statements report into json_path: "tune", "compare",
     * "identify" or "explain" (NULL: tune) */
    const char *json_kind;
    /* data statements read this file instead of their own (NULL: theirs) */
    const char *data_path;
    /* tune: called after each evaluation (a progress bar), NULL: none */
    void (*progress)(void *ctx, const char *tune, const drl_opt_progress *p);
    void *progress_ctx;
    /* long work besides tune's search (a run, compare, identify,
     * explain): called now and then, at most every few thousand steps;
     * the program decides whether and when to draw it.  NULL: none */
    void (*work)(void *ctx, const drl_work *w);
    void *work_ctx;
    /* the gnuplot to pipe figures into (NULL: "gnuplot" on the PATH) */
    const char *gnuplot;
    /* field runs are refused, this saying why ("in a sweep: ...", "under
     * 2 MPI ranks: ..."): many copies of one script run at once, and a
     * drill takes one commander.  NULL: allowed */
    const char *no_field;
    /* runs write no CSV log into out_dir, which holds only what the
     * script writes itself (a sweep's cases: a scratch folder each) */
    int no_logs;
    /* the threads (and ranks) a tune's scenarios and an explain's
     * candidates spread over (NULL: one after another); the results are
     * the same for any number */
    const drl_par *par;
    /* --set NAME=VALUE overrides of top-level lets, as source text */
    int nset;
    const char *set_name[DRL_SET_MAX];
    const char *set_value[DRL_SET_MAX];
} drl_script_opts;

drl_script *drl_script_new(const drl_script_opts *opts);
void drl_script_free(drl_script *s);
/* Loads and runs a file (path) or a text (text != NULL, path used as its
 * name). */
drl_script_status drl_script_run_file(drl_script *s, const char *path);
drl_script_status drl_script_run_text(drl_script *s, const char *name,
                                      const char *text);
int drl_script_ndiags(const drl_script *s);
/* tune statements that ran (searched) */
int drl_script_ntunes(const drl_script *s);
/* compare, identify or explain statements (kind) that ran */
int drl_script_nmeas(const drl_script *s, const char *kind);
const drl_diag *drl_script_diag(const drl_script *s, int i);
/* A REPL session: one interpreter across inputs; definitions persist and
 * a later one replaces an earlier (with a note through opts->out).
 * drl_repl_feed takes one complete or partial input: *incomplete says the
 * parser wants more (*open: '(', '[', '{', or '.' after an operator), and
 * nothing ran; the caller appends the next line and feeds it all again.
 * Bare expressions print their value. */
/* (opts->check_only makes a session that checks its inputs without
 * simulating: what the fuzzer drives) */
drl_script *drl_repl_new(const drl_script_opts *opts);
drl_script_status drl_repl_feed(drl_script *s, const char *text,
                                int *incomplete, char *open);
drl_script_status drl_repl_load(drl_script *s, const char *path);
/* n lines of input the session did not feed (commands, dropped lines):
 * later diagnostics keep the line numbers the user sees */
void drl_repl_skip_lines(drl_script *s, int n);
/* one line per finished run, newest first */
void drl_repl_runs(drl_script *s, drl_out_fn out, void *ctx);
/* a run's logged signal against depth (vs_depth) or time, as borrowed
 * arrays of *n rows (stride: drl_row); run NULL is the newest run.
 * Returns the run's name, or NULL when run or signal is unknown. */
const char *drl_repl_series(drl_script *s, const char *run, const char *signal,
                            int vs_depth, const drl_row **rows, size_t *n,
                            int *col, int *xcol);

/* the i-th name defined at top level (builtins included; NULL past the
 * end), for completion */
const char *drl_repl_name(drl_script *s, int i);
/* the i-th field of what a dotted path of top-level names holds ("r": a
 * run's signals; "t.claims": a record's fields); NULL past the end */
const char *drl_repl_field(drl_script *s, const char *path, int i);
/* a name's definition as it was written, into buf; 0 when unknown */
int drl_repl_show(drl_script *s, const char *name, char *buf, size_t n);

/* The language's own docs, for `drl help` and the REPL's :help.  A topic
 * is every name the language gives a meaning: each statement (let, use,
 * fn, for, print, assert, run, field-run (a run with a 'driver'), tune,
 * data, compare, identify, explain, plot, report), each definition kind
 * (strata, tf, ...), each record builtin (guard, modbus, drill, ...),
 * each other builtin (peak, rock, ...), each choice word (hold, ramp,
 * depth, thesis, ...: reserved, no script may bind them) and the other
 * words (when, trip, in, and, ...).
 *
 * drl_lang_topic: the i-th topic (NULL past the end) and its group
 * ("statements", "definitions", "records", "builtins", "choices",
 * "words"; group may be NULL), in the order to list them: a group's
 * topics come together.  drl_lang_builtin(i) is the same list without
 * groups (every topic, not only builtins).
 *
 * drl_lang_help: a topic's signature (one line) and its doc: a line, and
 * for a statement or a record one more line a field ("  name: what it
 * takes (unit) - what it does; default"), each line after the first
 * beginning with two spaces.  0 when name is no topic. */
const char *drl_lang_topic(int i, const char **group);
const char *drl_lang_builtin(int i);
int drl_lang_help(const char *name, const char **sig, const char **doc);

/* the did-you-mean of every message: the candidate nearest to word when
 * it is one slip away (an edit for up to 4 letters, two beyond, a swap of
 * neighbours counting one, and fewer edits than letters), else NULL;
 * NULL candidates are passed over */
const char *drl_lang_nearest(const char *word, const char *const *cands, int n);

/* "file:line:col: error: msg\n  source\n  ^" into buf */
size_t drl_diag_format(const drl_diag *d, char *buf, size_t n);

/* ---- embedding (drl(3)): running a script from another program.
 *
 * Thread safety: a drl_script is one interpreter and shares nothing with
 * another (the library has no writable globals): use one per thread, or
 * guard one with a lock.  The strings and arrays these return are the
 * script's until its next run or drl_script_free. */

/* a script with default options (no output, no logs) that looks for
 * `use "name"` in stdlib_dir (copied; NULL: the script's folder only) */
drl_script *drl_script_new_std(const char *stdlib_dir);
/* a --set override, NAME=VALUE as source text ("n", "90 rpm"), for the
 * next run (both copied); -1 past DRL_SET_MAX or out of memory */
int drl_script_set(drl_script *s, const char *name, const char *value);
/* where print, run summaries and assert results go (NULL: nowhere) */
void drl_script_set_out(drl_script *s, drl_out_fn out, void *ctx);
/* the runs the last run_file/run_text simulated, in the order they ran;
 * drl_script_run_name is NULL past the end */
int drl_script_nruns(const drl_script *s);
const char *drl_script_run_name(const drl_script *s, int i);
/* a run's logged signal (drl_signal_name) in its unit (drl_signal_unit):
 * copies up to n rows into out (out NULL: none) and returns the run's
 * row count; -1: no simulated run of that name, -2: no such signal.
 * A name run twice gives the newer run. */
long drl_script_run_signal(const drl_script *s, const char *run,
                           const char *signal, double *out, size_t n);
/* a signal's least and greatest value over every plant step of the run
 * (trough() and peak(), as the run's summary line gives them, which the
 * logged rows may miss between two rows); 0, or -1 / -2 as above */
int drl_script_run_extremes(const drl_script *s, const char *run,
                            const char *signal, double *lo, double *hi);
/* the i-th logged signal ("t", "depth", ..., NULL past the end) and a
 * signal's unit ("s", "ft", "psi", ...; "" for mode; NULL: unknown) */
const char *drl_signal_name(int i);
const char *drl_signal_unit(const char *signal);

/* ---- after a run: its outcomes (drl sweep).
 *
 * drl_script_eval evaluates expr, an expression as source text ("cost",
 * "robust.cost", "peak(sec7_4.prot)"), in the top-level environment of the
 * last run (what ran before an error stopped it included): a number into
 * *x in the unit the language shows it in, that unit's name into unit
 * ("psi", "in/rev"; "" for a plain number), or true/false as 1/0 with
 * unit "bool"; 0.  -1 with a message beginning with name in err (a syntax
 * error, an unknown name, another kind of value); the script is as it
 * was, so several expressions may follow one run.
 *
 * drl_script_show: the same for any value, as print shows it, into buf.
 *
 * drl_script_assert: the i-th assert the last run checked (in the order
 * they ran; one in a loop once per pass; an assert --only skipped is not
 * checked): the file as the loader named it, its line, and *held 1 when
 * its condition was true (for an 'else known' assert too: 0 is the known
 * failure); -1 past drl_script_nasserts.  At most 100000 are kept. */
int drl_script_eval(drl_script *s, const char *name, const char *expr,
                    double *x, char *unit, size_t ulen, char *err, size_t elen);
int drl_script_show(drl_script *s, const char *name, const char *expr,
                    char *buf, size_t n, char *err, size_t elen);
int drl_script_nasserts(const drl_script *s);
int drl_script_assert(const drl_script *s, int i, const char **file,
                      int *line, int *held);

/* drl_script_model: the model a top-level NAME of the last run holds (a
 * `model NAME = model { ... }`), into *md: its drill's blocks built, its
 * from, effects and set; its strata borrowed, the script's until its next
 * run or drl_script_free (drl plc FILE --model NAME serves it).  0; -1
 * with the reason in err: no model of that name (with the nearest the
 * script declares, or the list of them), another kind of value, or, after
 * a check-only run, explain's model, which only a run computes. */
int drl_script_model(drl_script *s, const char *name, drl_model *md,
                     char *err, size_t elen);

#endif
