/* script.c - the public face of the language layer (lang.h) */
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

struct drl_script {
    drl_script_opts o;
    interp *check, *exec; /* the checking pass, then the running pass */
    const interp *last;
    int line;             /* REPL: the next input's first line number */
    /* drl_script_new_std and drl_script_set: the strings the options
     * point at, owned here */
    char *own_stdlib;
    char *own_set[2 * DRL_SET_MAX];
    int nown;
};

drl_script *drl_script_new(const drl_script_opts *opts)
{
    drl_script *s = calloc(1, sizeof *s);
    if (s) s->o = *opts;
    return s;
}

static void drop(interp *in)
{
    if (in) {
        for (runres *r = in->runs; r; r = r->next) drl_rec_free(&r->rec);
        for (measres *l = in->logs; l; l = l->next) drl_meas_free(&l->m);
        if (in->reports) sb_free(in->reports);
        arena a = in->a; /* the interpreter lives in its own arena */
        ar_free(&a);
    }
}

void drl_script_free(drl_script *s)
{
    if (!s) return;
    drop(s->check);
    drop(s->exec);
    free(s->own_stdlib);
    for (int i = 0; i < s->nown; i++) free(s->own_set[i]);
    free(s);
}

static drl_script_status go(drl_script *s, const char *path, const char *name,
                            const char *text)
{
    drop(s->check);
    drop(s->exec);
    s->check = s->exec = NULL;
    /* pass 1: everything but simulation, so a unit error at the end of a
     * script is reported before minutes of simulation */
    drl_script_status st = DRL_SCRIPT_INTERNAL;
    for (int pass = 0; pass < 2; pass++) {
        interp *in = ev_new(&s->o, drl_libs);
        if (!in) return DRL_SCRIPT_INTERNAL;
        in->dry = pass == 0;
        if (pass == 0) s->check = in;
        else s->exec = in;
        s->last = in;
        const srcfile *f = NULL;
        if (text) {
            f = ev_text_source(in, name, text, 0);
            if (!f) return DRL_SCRIPT_INTERNAL;
        } else {
            jmp_buf jb;
            in->jb = &jb;
            if (setjmp(jb) == 0) ev_load_file(in, NULL, path, &f);
            in->jb = NULL;
            if (!f) return in->status ? in->status : DRL_SCRIPT_NOINPUT;
        }
        st = ev_run_top(in, f);
        if (st != DRL_SCRIPT_OK || s->o.check_only) return st;
    }
    return st;
}

drl_script_status drl_script_run_file(drl_script *s, const char *path)
{
    return go(s, path, path, NULL);
}

drl_script_status drl_script_run_text(drl_script *s, const char *name,
                                      const char *text)
{
    return go(s, NULL, name, text);
}

int drl_script_ntunes(const drl_script *s)
{
    return s->exec ? s->exec->tunes_done : 0;
}

int drl_script_nmeas(const drl_script *s, const char *kind)
{
    if (!s->exec) return 0;
    int k = !strcmp(kind, "compare") ? 0 : !strcmp(kind, "identify") ? 1
            : !strcmp(kind, "fit") ? 3 : 2;
    return s->exec->meas_done[k];
}

int drl_script_ndiags(const drl_script *s)
{
    return s->last ? s->last->ndiag : 0;
}

const drl_diag *drl_script_diag(const drl_script *s, int i)
{
    return (s->last && i >= 0 && i < s->last->ndiag) ? &s->last->diags[i] : NULL;
}

size_t drl_diag_format(const drl_diag *d, char *buf, size_t n)
{
    int is_assert = strncmp(d->msg, "assert failed", 13) == 0;
    const char *kind = is_assert ? "" : "error: ";
    int k;
    if (d->file && d->line > 0)
        k = snprintf(buf, n, "%s:%d:%d: %s%s\n", d->file, d->line, d->col, kind,
                     d->msg);
    else if (d->file)
        k = snprintf(buf, n, "%s: %s%s\n", d->file, kind, d->msg);
    else
        k = snprintf(buf, n, "%s%s\n", kind, d->msg);
    if (k < 0 || (size_t)k >= n) return n ? n - 1 : 0;
    if (d->src_line) {
        /* the source line, then a caret under the column (tabs kept) */
        int len = d->src_len > 200 ? 200 : d->src_len;
        int w = snprintf(buf + k, n - (size_t)k, "  %.*s\n  ", len, d->src_line);
        if (w < 0 || (size_t)(k + w) >= n) return (size_t)k;
        k += w;
        for (int i = 1; i < d->col && i <= len && (size_t)k + 2 < n; i++)
            buf[k++] = d->src_line[i - 1] == '\t' ? '\t' : ' ';
        if ((size_t)k + 2 < n) {
            buf[k++] = '^';
            buf[k++] = '\n';
        }
        buf[k] = 0;
    }
    return (size_t)k;
}

/* the i-th builtin over every library, in registration order */
static const builtin *nth_builtin(int i)
{
    for (int l = 0; drl_libs[l] && i >= 0; l++) {
        if (i < drl_libs[l]->nbuiltins) return &drl_libs[l]->builtins[i];
        i -= drl_libs[l]->nbuiltins;
    }
    return NULL;
}

/* the i-th statement a library registered */
static const stmt_def *nth_stmt(int i)
{
    for (int l = 0; drl_libs[l] && i >= 0; l++) {
        if (i < drl_libs[l]->nstmts) return &drl_libs[l]->stmts[i];
        i -= drl_libs[l]->nstmts;
    }
    return NULL;
}

/* ------------------------------------------------ drl help
 * Topics come from where the language defines them: the libraries'
 * statements (with their field tables) and builtins, the choice words of
 * eval.c, and below the statements and words the parser itself knows. */

typedef struct { const char *name, *sig, *doc; } topic;

static const topic core_stmts[] = {
    {"let", "let NAME = value",
     "binds a value to a name; a top-level let can be set from the command "
     "line with --set NAME=VALUE"},
    {"use", "use \"name\" or use \"path/file.drl\"",
     "loads a script once: a bare name from the script's folder, then the "
     "stdlib (thesis, rocks, ...)"},
    {"fn", "fn NAME(param, ...) = expression",
     "a function of its parameters and the top-level names (no recursion)"},
    {"for", "for NAME in list { statements }",
     "runs its body once per value; a run inside is named NAME_1, NAME_2, "
     "...; at most 1 000 000 passes in all"},
    {"print", "print value, ...", "shows values separated by spaces"},
    {"assert", "assert condition [else known \"reason\"]",
     "checks the script (exit 1 when it fails, naming the measured value "
     "and the bound); 'else known' marks a known failure that must keep "
     "failing"},
};

/* definition kinds: 'KIND NAME = value' checks the value's kind */
static const topic kinds[] = {
    {"rock", "rock NAME = rock(...)", "defines a rock (see rock())"},
    {"strata", "strata NAME = value",
     "defines a stratigraphy: layers(...), table { top: rock, ... }, "
     "stratdata(\"file\") or one of random_strata(...)"},
    {"tf", "tf NAME = value",
     "defines a transfer function: lag1, lag2, two_modes or ztf"},
    {"actuator", "actuator NAME = value",
     "defines an actuator: single(tf) or switched { up, down, deadband }"},
    {"drill", "drill NAME = drill { ... }", "defines a drill (see drill)"},
    {"piv", "piv NAME = piv(...)", "defines a PIV loop (see piv())"},
    {"presets", "presets NAME = presets { ... }",
     "defines switching presets (see presets)"},
    {"controller", "controller NAME = value",
     "defines a controller: rn_prot { ... } or a piv loop"},
    {"schedule", "schedule NAME = steps { ... }",
     "defines a schedule of feed or rpm (see steps)"},
    {"model", "model NAME = model { ... }",
     "defines a model to replay on a log (see model)"},
    {"driver", "driver NAME = value",
     "defines a field run's driver: modbus { }, sim { }, replay { } or "
     "stdio { }"},
    {"guard", "guard NAME = guard { ... }", "defines interlocks (see guard)"},
};

static const topic words[] = {
    {"when", "when condition [for time]: action",
     "a field run's supervisory rule, inside its record; the action is "
     "stop, trip or a warning string"},
    {"trip", "trip", "a field run rule's action: the safe action until the "
     "condition clears and the data is good"},
    {"in", "for NAME in list", "the list a for loop walks"},
    {"else", "assert condition else known \"reason\"",
     "marks an assert as a known failure"},
    {"known", "assert condition else known \"reason\"",
     "marks an assert as a known failure"},
    {"and", "a and b", "both true (an assert names the part that failed)"},
    {"or", "a or b", "either true; until: depth >= D or time >= T"},
    {"not", "not a", "the opposite of a condition"},
    {"true", "true", "the true value"},
    {"false", "false", "the false value"},
};

/* the groups, in the order drl help lists them */
enum { G_STMT, G_KIND, G_RECORD, G_BUILTIN, G_CHOICE, G_WORD, G_N };
static const char *const group_name[G_N] = {
    "statements", "definitions", "records", "builtins", "choices", "words"};

static int is_record_builtin(const builtin *b)
{
    return strchr(b->sig, '{') != NULL;
}

static int is_builtin_name(const char *name)
{
    for (int i = 0; nth_builtin(i); i++)
        if (!strcmp(nth_builtin(i)->name, name)) return 1;
    return 0;
}

/* the name under which drl help shows a library's statement: a field
 * run is a run with a 'driver' */
static const char *stmt_topic(const stmt_def *d)
{
    return d->needs && !strcmp(d->keyword, "run") ? "field-run" : d->keyword;
}

/* the i-th topic of group g, with its signature and doc; NULL past the
 * group's end */
static const char *group_topic(int g, int i, const char **sig,
                               const char **doc)
{
    const char *dummy;
    if (!sig) sig = &dummy;
    if (!doc) doc = &dummy;
    switch (g) {
    case G_STMT:
        if (i < EV_COUNT(core_stmts)) {
            *sig = core_stmts[i].sig;
            *doc = core_stmts[i].doc;
            return core_stmts[i].name;
        }
        i -= EV_COUNT(core_stmts);
        {
            const stmt_def *d = nth_stmt(i);
            if (!d) return NULL;
            *sig = d->sig;
            *doc = d->doc;
            return stmt_topic(d);
        }
    case G_KIND:
        /* those that are builtins too show as the builtin */
        for (int k = 0; k < EV_COUNT(kinds); k++) {
            if (is_builtin_name(kinds[k].name)) continue;
            if (i-- == 0) {
                *sig = kinds[k].sig;
                *doc = kinds[k].doc;
                return kinds[k].name;
            }
        }
        return NULL;
    case G_RECORD:
    case G_BUILTIN:
        for (int k = 0; nth_builtin(k); k++) {
            const builtin *b = nth_builtin(k);
            if (is_record_builtin(b) != (g == G_RECORD)) continue;
            if (i-- == 0) {
                *sig = b->sig;
                *doc = b->doc;
                return b->name;
            }
        }
        return NULL;
    case G_CHOICE: {
        const char *w = ev_choice(i, doc);
        if (w) *sig = w;
        return w;
    }
    case G_WORD:
        if (i >= EV_COUNT(words)) return NULL;
        *sig = words[i].sig;
        *doc = words[i].doc;
        return words[i].name;
    }
    return NULL;
}

const char *drl_lang_topic(int i, const char **group)
{
    for (int g = 0; g < G_N && i >= 0; g++)
        for (int k = 0;; k++) {
            const char *t = group_topic(g, k, NULL, NULL);
            if (!t) break;
            if (i-- == 0) {
                if (group) *group = group_name[g];
                return t;
            }
        }
    return NULL;
}

const char *drl_lang_builtin(int i)
{
    return drl_lang_topic(i, NULL);
}

int drl_lang_help(const char *name, const char **sig, const char **doc)
{
    const char *s, *d;
    for (int g = 0; g < G_N; g++)
        for (int k = 0;; k++) {
            const char *t = group_topic(g, k, &s, &d);
            if (!t) break;
            if (!strcmp(t, name)) {
                *sig = s;
                *doc = d;
                return 1;
            }
        }
    return 0;
}

drl_script *drl_repl_new(const drl_script_opts *opts)
{
    drl_script *s = drl_script_new(opts);
    if (!s) return NULL;
    s->exec = ev_new(&s->o, drl_libs);
    if (!s->exec) {
        free(s);
        return NULL;
    }
    s->exec->repl = 1;
    s->exec->dry = opts->check_only; /* a session that checks, not runs */
    s->last = s->exec;
    s->line = 1;
    return s;
}

drl_script_status drl_repl_feed(drl_script *s, const char *text,
                                int *incomplete, char *open)
{
    drl_script_status st = ev_feed(s->exec, "<stdin>", text, s->line,
                                   incomplete, open);
    if (!*incomplete)
        for (const char *p = text; *p; p++)
            if (*p == '\n') s->line++;
    return st;
}

void drl_repl_skip_lines(drl_script *s, int n)
{
    if (n > 0) s->line += n;
}

drl_script_status drl_repl_load(drl_script *s, const char *path)
{
    return ev_load_into(s->exec, path);
}

void drl_repl_runs(drl_script *s, drl_out_fn out, void *ctx)
{
    int n = 0;
    for (runres *r = s->exec->runs; r; r = r->next) {
        if (r->replaced || !r->simulated) continue;
        char line[300];
        drl_window all = {0, -INFINITY, INFINITY};
        snprintf(line, sizeof line,
                 "%.*s: %.3f ft at %.2f s, %d mode switch%s, peak prot %.0f "
                 "psi, peak rn %.3f in/rev", r->nlen, r->name, r->depth_end,
                 r->t_end, r->switches, r->switches == 1 ? "" : "es", drl_q_max(&r->rec, 7, all),
                 drl_q_max(&r->rec, 8, all));
        out(ctx, line);
        n++;
    }
    if (!n) out(ctx, "no runs yet");
}

const char *drl_repl_name(drl_script *s, int i)
{
    int len;
    const char *n = ev_global_name(s->exec, i, &len);
    if (!n) return NULL;
    /* names point into the source: hand out a terminated copy */
    char *c = ar_strndup(&s->exec->a, n, (size_t)len);
    return c ? c : "";
}

const char *drl_repl_field(drl_script *s, const char *path, int i)
{
    int len;
    const char *n = ev_global_field(s->exec, path, i, &len);
    if (!n) return NULL;
    char *c = ar_strndup(&s->exec->a, n, (size_t)len);
    return c ? c : "";
}

int drl_repl_show(drl_script *s, const char *name, char *buf, size_t n)
{
    const node *d = ev_global_def(s->exec, name, (int)strlen(name));
    if (!d) {
        int len;
        for (int i = 0; ev_global_name(s->exec, i, &len); i++) {
            const char *nm = ev_global_name(s->exec, i, &len);
            if ((size_t)len == strlen(name) && !memcmp(nm, name, (size_t)len)) {
                const char *sig, *doc;
                if (drl_lang_help(name, &sig, &doc))
                    snprintf(buf, n, "%s is a builtin: %s - %s", name, sig, doc);
                else
                    snprintf(buf, n, "%s is a predefined name (a choice "
                             "value, see the language reference)", name);
                return 1;
            }
        }
        return 0;
    }
    snprintf(buf, n, "%.*s    # %s:%d", d->srclen, d->src, d->f->name, d->line);
    return 1;
}

const char *drl_repl_series(drl_script *s, const char *run, const char *signal,
                            int vs_depth, const drl_row **rows, size_t *n,
                            int *col, int *xcol)
{
    *col = drl_col_index(signal);
    *xcol = vs_depth ? 1 : 0;
    if (*col < 0) return NULL;
    for (runres *r = s->exec->runs; r; r = r->next) {
        if (r->replaced || !r->simulated) continue;
        if (run && ((size_t)r->nlen != strlen(run) ||
                    memcmp(r->name, run, (size_t)r->nlen)))
            continue;
        *rows = r->rec.rows;
        *n = r->rec.n;
        return ar_strndup(&s->exec->a, r->name, (size_t)r->nlen);
    }
    return NULL;
}

/* ---------------------------------------------------------- embedding */

drl_script *drl_script_new_std(const char *stdlib_dir)
{
    drl_script_opts o = {0};
    drl_script *s = drl_script_new(&o);
    if (!s || !stdlib_dir) return s;
    if (!(s->own_stdlib = strdup(stdlib_dir))) {
        drl_script_free(s);
        return NULL;
    }
    s->o.stdlib_dir = s->own_stdlib;
    return s;
}

int drl_script_set(drl_script *s, const char *name, const char *val)
{
    if (s->o.nset >= DRL_SET_MAX || s->nown + 2 > 2 * DRL_SET_MAX) return -1;
    char *n = strdup(name), *v = strdup(val);
    if (!n || !v) {
        free(n);
        free(v);
        return -1;
    }
    s->own_set[s->nown++] = n;
    s->own_set[s->nown++] = v;
    s->o.set_name[s->o.nset] = n;
    s->o.set_value[s->o.nset++] = v;
    return 0;
}

void drl_script_set_out(drl_script *s, drl_out_fn out, void *ctx)
{
    s->o.out = out;
    s->o.out_ctx = ctx;
}

/* the simulated runs, newest first as the interpreter keeps them */
static const runres *nth_run(const drl_script *s, int i)
{
    int n = drl_script_nruns(s);
    if (i < 0 || i >= n) return NULL;
    int k = n - 1 - i; /* the i-th to run is the k-th from the newest */
    for (const runres *r = s->exec->runs; r; r = r->next) {
        if (r->replaced || !r->simulated) continue;
        if (k-- == 0) return r;
    }
    return NULL;
}

int drl_script_nruns(const drl_script *s)
{
    int n = 0;
    if (s->exec)
        for (const runres *r = s->exec->runs; r; r = r->next)
            if (!r->replaced && r->simulated) n++;
    return n;
}

const char *drl_script_run_name(const drl_script *s, int i)
{
    const runres *r = nth_run(s, i);
    if (!r) return NULL;
    return ar_strndup(&s->exec->a, r->name, (size_t)r->nlen);
}

/* the newest simulated run of the name */
static const runres *find_run(const drl_script *s, const char *run)
{
    if (!s->exec || !run) return NULL;
    for (const runres *r = s->exec->runs; r; r = r->next)
        if (!r->replaced && r->simulated && (size_t)r->nlen == strlen(run) &&
            !memcmp(r->name, run, (size_t)r->nlen))
            return r;
    return NULL;
}

long drl_script_run_signal(const drl_script *s, const char *run,
                           const char *signal, double *out, size_t n)
{
    const runres *r = find_run(s, run);
    if (!r) return -1;
    int col = drl_col_index(signal);
    if (col < 0) return -2;
    size_t off = drl_col_offset[col];
    for (size_t i = 0; out && i < n && i < r->rec.n; i++)
        out[i] = drl_row_col(&r->rec.rows[i], off);
    return (long)r->rec.n;
}

int drl_script_run_extremes(const drl_script *s, const char *run,
                            const char *signal, double *lo, double *hi)
{
    const runres *r = find_run(s, run);
    if (!r) return -1;
    int col = drl_col_index(signal);
    if (col < 0) return -2;
    drl_window all = {0, -INFINITY, INFINITY};
    if (lo) *lo = drl_q_min(&r->rec, col, all);
    if (hi) *hi = drl_q_max(&r->rec, col, all);
    return 0;
}

const char *drl_signal_name(int i)
{
    return i >= 0 && i < DRL_NCOLS ? drl_col_names[i] : NULL;
}

const char *drl_signal_unit(const char *signal)
{
    int col = drl_col_index(signal);
    return col < 0 ? NULL : drl_col_units[col];
}

/* ------------------------------------------------ after a run: outcomes */

/* expr's value in the last run's top-level environment: 0, or -1 with
 * the message in err */
static int eval_after(drl_script *s, const char *name, const char *expr,
                      value *v, char *err, size_t elen)
{
    interp *in = s->exec ? s->exec : (interp *)s->last;
    if (!in) {
        snprintf(err, elen, "%s: nothing ran", name);
        return -1;
    }
    return ev_eval_text(in, name, expr, v, err, elen);
}

int drl_script_eval(drl_script *s, const char *name, const char *expr,
                    double *x, char *unit, size_t ulen, char *err, size_t elen)
{
    if (ulen) *unit = 0;
    value v;
    if (eval_after(s, name, expr, &v, err, elen)) return -1;
    if (v.k == V_BOOL) {
        *x = v.b;
        snprintf(unit, ulen, "bool");
        return 0;
    }
    if (v.k != V_NUM) {
        char b[64];
        snprintf(err, elen, "%s: a number or true/false expected, found %s",
                 name, ev_kindname(&v, b, sizeof b));
        return -1;
    }
    double f;
    char tmp[64];
    const char *u = un_show(v.d, &f, tmp, sizeof tmp);
    *x = v.x * f;
    snprintf(unit, ulen, "%s", u);
    return 0;
}

int drl_script_show(drl_script *s, const char *name, const char *expr,
                    char *buf, size_t n, char *err, size_t elen)
{
    if (n) *buf = 0;
    value v;
    if (eval_after(s, name, expr, &v, err, elen)) return -1;
    ev_show(&v, buf, n);
    return 0;
}

int drl_script_nasserts(const drl_script *s)
{
    return s->exec ? s->exec->narec : 0;
}

int drl_script_assert(const drl_script *s, int i, const char **file,
                      int *line, int *held)
{
    if (!s->exec || i < 0 || i >= s->exec->narec) return -1;
    const struct ev_assert *a = &s->exec->arec[i];
    *file = a->file;
    *line = a->line;
    *held = a->held;
    return 0;
}

/* ------------------------------------------------ a declared model */

/* err gets more text, as far as it holds */
static void err_add(char *err, size_t elen, size_t *k, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void err_add(char *err, size_t elen, size_t *k, const char *fmt, ...)
{
    if (*k >= elen) return;
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(err + *k, elen - *k, fmt, ap);
    va_end(ap);
    if (w > 0) *k += (size_t)w;
}

int drl_script_model(drl_script *s, const char *name, drl_model *md,
                     char *err, size_t elen)
{
    interp *in = s->exec ? s->exec : (interp *)s->last;
    size_t k = 0;
    if (elen) *err = 0;
    if (!in) {
        err_add(err, elen, &k, "model %s: nothing ran", name);
        return -1;
    }
    const value *v = ev_global_value(in, name, (int)strlen(name));
    if (v) {
        /* building the drill may fail (a message, then a jump back) */
        jmp_buf jb, *old = in->jb;
        int nd = in->ndiag;
        drl_script_status st = in->status;
        volatile int rc = -3;
        in->jb = &jb;
        if (setjmp(jb) == 0) rc = ms_model_of(in, v->at, v, md);
        in->jb = old;
        if (rc == -3)
            err_add(err, elen, &k, "model %s: %s", name,
                    in->ndiag > nd ? in->diags[in->ndiag - 1].msg : "cannot be built");
        in->ndiag = nd;
        in->status = st;
        if (rc == 0) return 0;
        if (rc == -3) return -1;
        if (rc == -2) {
            err_add(err, elen, &k, "'%s' is explain's result, which is not "
                    "computed here: declare the model (model %s = model "
                    "{ ... })", name, name);
            return -1;
        }
    }
    /* not a model: the nearest of those the script declares, or them all */
    enum { MAXM = 64 };
    const char *cand[MAXM];
    int nc = 0, len;
    for (int i = 0; nc < MAXM && ev_global_name(in, i, &len); i++) {
        const char *nm = ev_global_name(in, i, &len);
        const value *w = ev_global_value(in, nm, len);
        if (!w || w->k != V_OBJ || w->ok != O_MODEL) continue;
        char *c = ar_strndup(&in->a, nm, (size_t)len);
        int dup = 0;
        for (int j = 0; c && j < nc; j++) dup |= !strcmp(cand[j], c);
        if (c && !dup) cand[nc++] = c;
    }
    char b[64];
    if (v) err_add(err, elen, &k, "'%s' is %s, not a model", name, ev_kindname(v, b, sizeof b));
    else err_add(err, elen, &k, "no model '%s'", name);
    const char *near = drl_lang_nearest(name, cand, nc);
    if (near || nc == 1) {
        err_add(err, elen, &k, "; did you mean '%s'?", near ? near : cand[0]);
        return -1;
    }
    err_add(err, elen, &k, " (the script declares%s", nc ? "" : " none");
    for (int i = 0; i < nc; i++) err_add(err, elen, &k, "%s %s", i ? "," : ":", cand[i]);
    err_add(err, elen, &k, ")");
    return -1;
}
