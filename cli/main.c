/* main.c - the drl command line: the only place that prints or exits */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <limits.h>
#include <signal.h>
#include <stdarg.h>
#include <sys/stat.h>
#include <unistd.h>

#include "drl.h"
#include "thesis/drl_thesis.h"
#include "lang.h"
#include "bar.h"
#include "mpi.h"
#include "plc.h"
#include "repl.h"
#include "sweep.h"
#include "usage.h"

/* sysexits-style codes, so scripts can tell failures apart */
enum { EX_OKAY = 0, EX_CLAIM = 1, EX_USAGE = 64, EX_DATAERR = 65,
       EX_NOINPUT = 66, EX_SOFTWARE = 70, EX_IOERR = 74 };

static const char *prog = "drl";
static const char *stdlib_dir(char *buf, size_t n);

static int usage(FILE *f, int code)
{
    fprintf(f,
            "usage: %s COMMAND [ARGS]   (drl COMMAND --help: that command's usage)\n"
            "\n"
            "commands:\n"
            "  run FILE [--out DIR] [--only NAME] [--set NAME=VALUE]... [--data LOG]\n"
            "                           run a .drl script: its runs, prints and\n"
            "                           asserts; CSV logs to DIR/<run>.csv; a run\n"
            "                           with a driver is a field run (Ctrl-C: the\n"
            "                           safe action, then exit 130)\n"
            "  check FILE               parse and check a script, no simulation\n"
            "  tune FILE [--out DIR] [--json FILE] [--set NAME=VALUE]...\n"
            "                           run a script's tune statements (and the\n"
            "                           rest of it); a progress bar on a terminal;\n"
            "                           Ctrl-C keeps the best point (exit 130); the\n"
            "                           tuned controllers to DIR/<tune>.drl, a\n"
            "                           report to the JSON FILE\n"
            "  compare|identify|explain FILE [--data LOG.csv] [--json FILE] [--out DIR]\n"
            "                           run a script's measured-data statements:\n"
            "                           the model against a log, actuator models\n"
            "                           from step tests, the effects the model\n"
            "                           lacks; --data replaces the data\n"
            "                           statements' file (explain: several --data,\n"
            "                           a row a log in DIR/explain-batch.csv)\n"
            "  sweep FILE [--vary NAME=DIST]... [--cases N] [--outcome NAME=EXPR]...\n"
            "       [--jobs N] [--shard K/N] [--out DIR]\n"
            "                           the script once per case of varied lets:\n"
            "                           a row a case in DIR/sweep.csv, the spread\n"
            "                           of each outcome and assert on stdout\n"
            "  merge SHARD.csv... [--out DIR]\n"
            "                           sweep --shard files into the unsharded CSV\n"
            "  plot FILE... [--y SIGNALS] [--x depth|time] [--strata S] [--format F]\n"
            "       [--dpi N] [--key K] [--name N] [--title T] [--out DIR]\n"
            "                           a figure of the runs of .csv logs or .drl\n"
            "                           scripts, through gnuplot (SVG, PNG, PDF, EPS)\n"
            "  report FILE... [--title T] [--name N] [--strata S] [--out DIR]\n"
            "                           one HTML page of those runs, figures inline\n"
            "  plc [FILE --model NAME] [--proto P] [--port N] [--enip-port N]\n"
            "      [--bind ADDR] [--speed X] [--duration S] [--fault F]\n"
            "                           a virtual drill (P&H 120A, or a model FILE\n"
            "                           declares) behind a Modbus TCP server on\n"
            "                           127.0.0.1:1502, EtherNet/IP or both; see drl(1)\n"
            "  demo [--figures DIR]     run the Section 7.4 scenario; print each\n"
            "                           layer's tail beside the thesis; the 7.4\n"
            "                           figures (tuned against untuned) into DIR\n"
            "  scenario SEC [--csv FILE] [--every N]\n"
            "                           run a thesis scenario (7.1, 7.2, 7.3, 7.4);\n"
            "                           log every N-th 400 Hz step to FILE (- = stdout)\n"
            "  scorecard                check every published outcome (S1-S22)\n"
            "  actuators                the P&H 120A actuator models against\n"
            "                           Tables 4 and 5\n"
            "  strata FILE              read a stratdata-style table and list it\n"
            "  repl [FILE]              the interactive prompt (also: drl with no\n"
            "                           command on a terminal; piped input runs\n"
            "                           without prompts)\n"
            "  help [TOPIC]             this text, or a command's usage, a\n"
            "                           statement's fields, a builtin's doc\n"
            "  version | --version | -V\n"
            "\n"
            "--out DIR and --figures DIR make DIR if it is missing (as mkdir -p).\n"
            "\n"
            "exit status: 0 ok, 1 an assert or scorecard claim failed, 3 a field\n"
            "run stopped on an interlock or a fault, 64 usage, 65 bad input data\n"
            "or script error, 66 input not found, 70 simulation or internal error,\n"
            "74 i/o error, 130 interrupted (Ctrl-C or SIGTERM)\n",
            prog);
    return code;
}

static int fail(int code, const char *what, const drl_err *e)
{
    fprintf(stderr, "%s: %s%s%s\n", prog, what ? what : "", what ? ": " : "",
            e->msg);
    return code;
}

static int exit_for(drl_status st)
{
    switch (st) {
    case DRL_OK: return EX_OKAY;
    case DRL_EINVAL:
    case DRL_EPARSE: return EX_DATAERR;
    case DRL_EIO: return EX_IOERR;
    case DRL_ESTOP:
    default: return EX_SOFTWARE;
    }
}

static int parse_section(const char *s, drl_section *sec)
{
    static const char *const names[4] = {"7.1", "7.2", "7.3", "7.4"};
    for (int i = 0; i < 4; i++)
        if (strcmp(s, names[i]) == 0) { *sec = (drl_section)i; return 0; }
    return -1;
}

static const char *const sec_names[4] = {"7.1", "7.2", "7.3", "7.4"};

static int run_scenario(drl_section sec, drl_scenario **out, drl_rec *rec,
                        drl_err *e)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = malloc(sizeof *sc);
    if (!sc) {
        drl_err_set(e, DRL_ENOMEM, "out of memory");
        return DRL_ENOMEM;
    }
    drl_status st = drl_scenario_init(sc, sec, &rc, e);
    rec->rows = NULL;
    if (!st) st = drl_scenario_run(sc, rec, NULL, NULL, e);
    if (st) {
        free(sc);
        drl_rec_free(rec);
        return st;
    }
    *out = sc;
    return DRL_OK;
}

static void tail_table(const drl_rec *r, const drl_strata *s)
{
    /* what the thesis reports for each tail in Section 7.4 (Figs 72-76);
     * "-" where it gives no figure */
    static const char *const pub_prot[5] = {"2800", "-", "-", "-", "2800"};
    static const char *const pub_rn[5] = {"-", "0.50", "0.50", "0.50", "-"};
    static const char *const pub_mode[5] = {"1", "0", "0", "0", "1"};
    printf("%-24s %-8s %-10s %6s %6s %6s %7s %6s %6s %6s\n", "layer", "tail",
           "mode", "feed", "prot", "thesis", "rn", "thesis", "rpm", "rop");
    printf("%-24s %-8s %-10s %6s %6s %6s %7s %6s %6s %6s\n", "", "ft",
           "(thesis)", "psi", "psi", "psi", "in/rev", "in/rev", "rpm",
           "ft/hr");
    for (int i = 0; i < 5; i++) {
        drl_window w = {1, drl_thesis_tails[i][0], drl_thesis_tails[i][1]};
        int layer = drl_strata_find(s, 0.5 * (w.x0 + w.x1), 0);
        char mode[16];
        snprintf(mode, sizeof mode, "%.2f (%s)", drl_q_mean(r, 9, w),
                 pub_mode[i]);
        printf("%-24s %3.1f-%3.1f  %-10s %6.0f %6.0f %6s %7.3f %6s %6.1f "
               "%6.1f\n",
               s->rock[layer].name, w.x0, w.x1, mode, drl_q_mean(r, 3, w),
               drl_q_mean(r, 7, w), pub_prot[i], drl_q_mean(r, 8, w),
               pub_rn[i], drl_q_mean(r, 5, w), drl_q_mean(r, 6, w));
    }
}

/* what every script command starts from: the stdlib, gnuplot, and the
 * output through the progress bar's screen */
static void script_opts(drl_script_opts *o, char *lib, size_t n, bar_screen *sc)
{
    memset(o, 0, sizeof *o);
    o->stdlib_dir = stdlib_dir(lib, n);
    o->gnuplot = getenv("DRL_GNUPLOT");
    o->out = bar_line;
    o->out_ctx = sc;
    /* long work shows its progress on a terminal only */
    sc->tty = isatty(2);
    if (sc->tty) {
        o->work = bar_work;
        o->work_ctx = sc;
    }
}

/* Ctrl-C or SIGTERM stops the work under way (a tune keeps its best
 * point, a field run takes its safe action) and the command exits 130;
 * a second one before the first is handled ends the program */
static volatile sig_atomic_t stop_flag;
/* the language clears stop_flag once it has stopped what ran (a script
 * goes on after an interrupted tune); this one stays for the exit code */
static volatile sig_atomic_t was_stopped;
static void on_sigint(int sig)
{
    if (stop_flag) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    stop_flag = 1;
    was_stopped = 1;
}

typedef struct { struct sigaction intr, term; } saved_signals;

static void catch_signals(saved_signals *old)
{
    struct sigaction sa;
    stop_flag = 0;
    was_stopped = 0;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old->intr);
    sigaction(SIGTERM, &sa, &old->term);
}

static void release_signals(const saved_signals *old)
{
    sigaction(SIGINT, &old->intr, NULL);
    sigaction(SIGTERM, &old->term, NULL);
}

/* a diagnostic with a place keeps the compiler's form (file:line:col,
 * the line, a caret); one with none is the program's: "drl: CMD: msg".
 * So is one placed in a script the program wrote (gen, its label): the
 * user never saw that text, so it is not quoted */
static void print_diags(const drl_script *s, const char *cmd, const char *gen)
{
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        const drl_diag *d = drl_script_diag(s, i);
        if (!d->file || (gen && !strcmp(d->file, gen))) {
            const char *m = d->msg;
            size_t lc = strlen(cmd);
            if (!strncmp(m, "load_log: ", 10)) m += 10;
            else if (!strncmp(m, cmd, lc) && !strncmp(m + lc, ": ", 2)) m += lc + 2;
            fprintf(stderr, "%s: %s: %s\n", prog, cmd, m);
            continue;
        }
        char buf[1024];
        drl_diag_format(d, buf, sizeof buf);
        fputs(buf, stderr);
    }
}

/* Under mpirun every rank runs the script: a field run is refused (each
 * rank would command the drill), and a rank other than 0 writes into its
 * private folder, with --out or without (a file written "beside the
 * script", a data statement's write:, would be every rank's).  why and
 * priv hold the texts o points at.  0, or an exit code. */
static int rank_opts(const char *cmd, drl_script_opts *o, char *why, size_t nw,
                     char *priv, size_t np)
{
    if (cli_mpi_size() < 2) return EX_OKAY;
    snprintf(why, nw, "under %d MPI ranks: a drill takes one commander; run "
             "it without mpirun", cli_mpi_size());
    o->no_field = why;
    if (cli_mpi_rank() == 0) return EX_OKAY;
    if (!(o->out_dir = cli_mpi_private("out", priv, np))) {
        fprintf(stderr, "%s: %s: rank %d: no private folder for its outputs\n",
                prog, cmd, cli_mpi_rank());
        return EX_IOERR;
    }
    return cli_out_dir_ready(cmd, "--out", o->out_dir);
}

/* a script made here (drl plot, drl report, the demo's figures), run
 * like a file: its output on stdout, its diagnostics on stderr */
static int run_text(const char *cmd, const char *text, const char *out_dir)
{
    drl_script_opts o;
    char lib[PATH_MAX + 64], label[32];
    bar_screen sc = {0};
    script_opts(&o, lib, sizeof lib, &sc);
    o.out_dir = out_dir;
    /* a script drawn or reported may tune or explain: DRL_JOBS threads */
    drl_par par = {0};
    int jrc = cli_jobs_default(cmd, &par.jobs);
    if (jrc) return jrc;
    /* under mpirun as cmd_script: rank 0 writes where it was told */
    par.net = cli_mpi_net();
    char why[128], priv[PATH_MAX];
    if ((jrc = rank_opts(cmd, &o, why, sizeof why, priv, sizeof priv))) return jrc;
    o.par = &par;
    snprintf(label, sizeof label, "<drl %s>", cmd);
    saved_signals old;
    catch_signals(&old);
    o.interrupt = &stop_flag;
    drl_script *s = drl_script_new(&o);
    if (!s) {
        release_signals(&old);
        return EX_SOFTWARE;
    }
    drl_script_status st = drl_script_run_text(s, label, text);
    release_signals(&old);
    bar_clear(&sc);
    fflush(stdout);
    print_diags(s, cmd, label);
    drl_script_free(s);
    return was_stopped ? DRL_SCRIPT_STOPPED : (int)st;
}

/* a text that grows; NULL when out of memory */
typedef struct { char *b; size_t n, cap; int bad; } tbuf;
static void tb_add(tbuf *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void tb_add(tbuf *t, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (k < 0 || t->bad) { t->bad = 1; return; }
    if (t->n + (size_t)k + 1 > t->cap) {
        size_t cap = (t->cap + (size_t)k + 1) * 2;
        char *nb = realloc(t->b, cap);
        if (!nb) { t->bad = 1; return; }
        t->b = nb;
        t->cap = cap;
    }
    va_start(ap, fmt);
    vsnprintf(t->b + t->n, t->cap - t->n, fmt, ap);
    va_end(ap);
    t->n += (size_t)k;
}

/* a string for a .drl text: quotes and backslashes escaped */
/* a string literal of the language: its escapes for quotes, backslashes,
 * newlines and tabs; another control character (a string ends on its own
 * line) becomes a space */
static void tb_str(tbuf *t, const char *s)
{
    tb_add(t, "\"");
    for (; *s; s++) {
        if (*s == '\n') tb_add(t, "\\n");
        else if (*s == '\t') tb_add(t, "\\t");
        else if ((unsigned char)*s < 0x20) tb_add(t, " ");
        else tb_add(t, "%s%c", *s == '"' || *s == '\\' ? "\\" : "", *s);
    }
    tb_add(t, "\"");
}

/* ---- --strata S: which strata a log's layers come from */

/* a session to ask what a name is: its value's printed form, e.g.
 * "<a strata>" (the language's own answer, so no list is kept here) */
typedef struct { drl_script *s; char line[160]; } probe;

static void probe_line(void *ctx, const char *line)
{
    probe *p = ctx;
    snprintf(p->line, sizeof p->line, "%s", line);
}

static drl_script_status probe_feed(probe *p, const char *text)
{
    int inc = 0;
    char open = 0;
    p->line[0] = 0;
    drl_script_status st = drl_repl_feed(p->s, text, &inc, &open);
    return inc ? DRL_SCRIPT_ERROR : st;
}

static drl_script *probe_open(probe *p, const char *prelude, char *lib, size_t n)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = stdlib_dir(lib, n);
    o.out = probe_line;
    o.out_ctx = p;
    p->s = drl_repl_new(&o);
    if (p->s && probe_feed(p, prelude) != DRL_SCRIPT_OK) return NULL;
    return p->s;
}

static int is_ident(const char *w)
{
    if (!(isalpha((unsigned char)*w) || *w == '_')) return 0;
    for (; *w; w++)
        if (!(isalnum((unsigned char)*w) || *w == '_')) return 0;
    return 1;
}

/* what the name is in the session ("<a strata>"), or NULL if unknown */
static const char *probe_value(probe *p, const char *name)
{
    char text[96];
    if (!is_ident(name) || strlen(name) > 64) return NULL;
    snprintf(text, sizeof text, "%s\n", name);
    return probe_feed(p, text) == DRL_SCRIPT_OK && p->line[0] ? p->line : NULL;
}

/* the strata names of the session, into names (at most max); their count */
static int probe_strata(probe *p, char names[][64], int max)
{
    int n = 0;
    for (int i = 0; n < max; i++) {
        const char *nm = drl_repl_name(p->s, i);
        if (!nm) break;
        char copy[64];
        if (strlen(nm) >= sizeof copy) continue;
        snprintf(copy, sizeof copy, "%s", nm);
        const char *v = probe_value(p, copy);
        int dup = 0;
        for (int j = 0; j < n; j++) dup |= !strcmp(names[j], copy);
        if (v && !strcmp(v, "<a strata>") && !dup) snprintf(names[n++], 64, "%s", copy);
    }
    return n;
}

/* "no strata 'X'; did you mean 'Y'?" among names, or the list of them */
static void no_strata(const char *cmd, const char *opt, const char *name,
                      const char *where, char names[][64], int n)
{
    const char *cand[64] = {0};
    for (int i = 0; i < n && i < 64; i++) cand[i] = names[i];
    const char *near = cli_nearest(name, cand, n < 64 ? n : 64);
    fprintf(stderr, "%s: %s: --strata %s: no strata '%s'%s", prog, cmd, opt,
            name, where);
    if (near || n == 1) fprintf(stderr, "; did you mean '%s'?\n", near ? near : cand[0]);
    else {
        fprintf(stderr, " (%s:", n ? "the strata are" : "there are none");
        for (int i = 0; i < n; i++) fprintf(stderr, "%s %s", i ? "," : "", cand[i]);
        fprintf(stderr, ")\n");
    }
}

/* --strata S as an expression of the generated script (into ex), with a
 * `use` it needs first (into pre): S is a strata of the stdlib, a
 * stratdata table FILE, or a .drl FILE[:NAME] (NAME may go when FILE
 * defines one strata of its own).  0, or the exit code once said why. */
static int strata_expr(const char *cmd, const char *S, tbuf *pre, tbuf *ex)
{
    char lib[PATH_MAX + 64];
    enum { MAXN = 64 };
    static char names[MAXN][64], base[MAXN][64];
    probe p = {0};
    int rc = EX_OKAY;
    if (is_ident(S) && access(S, F_OK) != 0) {
        if (!probe_open(&p, "use \"thesis\"\n", lib, sizeof lib)) {
            drl_script_free(p.s);
            fprintf(stderr, "%s: %s: the stdlib cannot be read from %s\n", prog,
                    cmd, lib);
            return EX_NOINPUT;
        }
        const char *v = probe_value(&p, S);
        if (v && !strcmp(v, "<a strata>")) {
            tb_add(ex, "%s", S);
        } else if (v) {
            fprintf(stderr, "%s: %s: --strata %s: '%s' is %s in the stdlib, not a "
                    "strata\n", prog, cmd, S, S, v);
            rc = EX_USAGE;
        } else {
            no_strata(cmd, S, S, " in the stdlib or as a file", names,
                      probe_strata(&p, names, MAXN));
            rc = EX_USAGE;
        }
        drl_script_free(p.s);
        return rc;
    }
    char file[PATH_MAX], abs[PATH_MAX];
    const char *name = NULL;
    snprintf(file, sizeof file, "%s", S);
    if (access(file, F_OK) != 0) {
        char *colon = strrchr(file, ':');
        if (colon && colon != file) {
            *colon = 0;
            name = S + (colon - file) + 1;
            if (access(file, F_OK) != 0) {
                *colon = ':';
                name = NULL;
            }
        }
    }
    if (!realpath(file, abs)) {
        fprintf(stderr, "%s: %s: --strata %s: %s (not a strata of the stdlib "
                "either)\n", prog, cmd, file, strerror(errno));
        return EX_NOINPUT;
    }
    size_t l = strlen(abs);
    if (l > 4 && !strcmp(abs + l - 4, ".drl")) {
        tbuf use = {0};
        tb_add(&use, "use ");
        tb_str(&use, abs);
        tb_add(&use, "\n");
        if (use.bad) {
            free(use.b);
            return EX_SOFTWARE;
        }
        if (!probe_open(&p, use.b, lib, sizeof lib)) {
            if (p.s) print_diags(p.s, cmd, NULL);
            drl_script_free(p.s);
            free(use.b);
            return p.s ? EX_DATAERR : EX_SOFTWARE;
        }
        int n = probe_strata(&p, names, MAXN);
        if (name) {
            const char *v = probe_value(&p, name);
            if (!v || strcmp(v, "<a strata>")) {
                char where[PATH_MAX + 8];
                snprintf(where, sizeof where, " in %s", file);
                no_strata(cmd, S, name, where, names, n);
                rc = EX_USAGE;
            }
        } else {
            /* the file's own: those the stdlib does not define */
            probe q = {0};
            int nb = probe_open(&q, "use \"thesis\"\n", lib, sizeof lib)
                         ? probe_strata(&q, base, MAXN) : 0;
            drl_script_free(q.s);
            int k = 0;
            for (int i = 0; i < n; i++) {
                int std = 0;
                for (int j = 0; j < nb; j++) std |= !strcmp(names[i], base[j]);
                if (std) continue;
                if (k != i) memcpy(names[k], names[i], sizeof names[k]);
                k++;
            }
            if (k == 1) name = names[0];
            else if (k == 0) {
                fprintf(stderr, "%s: %s: --strata %s: the file defines no strata "
                        "of its own (FILE:NAME picks one it uses)\n", prog, cmd, S);
                rc = EX_DATAERR;
            } else {
                fprintf(stderr, "%s: %s: --strata %s: the file defines %d strata "
                        "(", prog, cmd, S, k);
                for (int i = 0; i < k; i++)
                    fprintf(stderr, "%s%s", i ? ", " : "", names[i]);
                fprintf(stderr, "): say which, as %s:NAME\n", S);
                rc = EX_USAGE;
            }
        }
        if (!rc) {
            tb_add(pre, "%s", use.b);
            tb_add(ex, "%s", name);
        }
        free(use.b);
        drl_script_free(p.s);
        return rc;
    }
    /* a stratdata table: read here, so that its errors name it */
    drl_err e;
    char *text = drl_read_text(abs, 64u << 20, NULL, &e);
    if (!text) {
        fprintf(stderr, "%s: %s: --strata %s: %s\n", prog, cmd, S, e.msg);
        return e.code == DRL_EIO ? EX_NOINPUT : EX_DATAERR;
    }
    drl_strata *st = malloc(sizeof *st);
    drl_status rs = st ? drl_strata_parse(st, text, file, &e)
                       : drl_err_set(&e, DRL_ENOMEM, "out of memory");
    free(text);
    free(st);
    if (rs) {
        fprintf(stderr, "%s: %s: --strata: %s\n", prog, cmd, e.msg);
        return exit_for(rs);
    }
    tb_add(ex, "stratdata(");
    tb_str(ex, abs);
    tb_add(ex, ")");
    return EX_OKAY;
}

/* drl plot FILE... / drl report FILE...: each FILE a run's CSV log or a
 * script (its runs); the figure or the page of them all */
static int cmd_figures(int argc, char **argv, int report)
{
    const char *cmd = report ? "report" : "plot";
    const cli_cmd *cc = cli_cmd_find(cmd);
    const char *out = NULL, *name = report ? "drl_report" : "drl_plot", *title = NULL;
    const char *ys = NULL, *x = "depth", *fmt = "svg", *strata = NULL;
    const char *dpi = NULL, *key = NULL;
    int nfiles = 0;
    char **files = calloc((size_t)argc + 1, sizeof *files);
    if (!files) return EX_SOFTWARE;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        if (!strcmp(a, "--out") && more) out = argv[++i];
        else if (!strcmp(a, "--name") && more) name = argv[++i];
        else if (!strcmp(a, "--title") && more) title = argv[++i];
        else if (!strcmp(a, "--strata") && more) strata = argv[++i];
        else if (!report && !strcmp(a, "--y") && more) ys = argv[++i];
        else if (!report && !strcmp(a, "--x") && more) x = argv[++i];
        else if (!report && !strcmp(a, "--format") && more) fmt = argv[++i];
        else if (!report && !strcmp(a, "--dpi") && more) dpi = argv[++i];
        else if (!report && !strcmp(a, "--key") && more) key = argv[++i];
        else if (a[0] == '-' && a[1]) {
            free(files);
            return cli_bad_option(cc, a);
        } else files[nfiles++] = argv[i];
    }
    int bad = !nfiles;
    if (bad) fprintf(stderr, "%s: %s: expected one or more FILEs (.csv logs or "
                     ".drl scripts)\n", prog, cmd);
    for (const char *c = name; !bad && *c; c++)
        if (!(isalnum((unsigned char)*c) || *c == '_')) {
            fprintf(stderr, "%s: %s: --name takes letters, digits and '_', got "
                    "'%s'\n", prog, cmd, name);
            bad = 1;
        }
    const char *hsig, *hdoc;
    if (!bad && drl_lang_help(name, &hsig, &hdoc)) {
        /* the name becomes the statement's: a word of the language would
         * only fail in the script drl writes */
        fprintf(stderr, "%s: %s: --name '%s' is a word of the language ('drl help "
                "%s'); pick another\n", prog, cmd, name, name);
        bad = 1;
    }
    if (!bad && strcmp(x, "depth") && strcmp(x, "time")) {
        fprintf(stderr, "%s: plot: --x is depth or time, got '%s'\n", prog, x);
        bad = 1;
    }
    /* svg, png, pdf, eps, or several with commas; both is svg,png */
    char fmts[64] = "";
    if (!bad) {
        char tmp[64];
        snprintf(tmp, sizeof tmp, "%s", !strcmp(fmt, "both") ? "svg,png" : fmt);
        for (char *f = strtok(tmp, ","); f && !bad; f = strtok(NULL, ",")) {
            if (strcmp(f, "svg") && strcmp(f, "png") && strcmp(f, "pdf") && strcmp(f, "eps")) {
                fprintf(stderr, "%s: plot: --format is svg, png, pdf, eps, several "
                        "with commas (svg,pdf) or both (svg,png), got '%s'\n", prog, fmt);
                bad = 1;
            }
            size_t l = strlen(fmts);
            snprintf(fmts + l, sizeof fmts - l, "%s\"%s\"", l ? ", " : "", f);
        }
        if (!bad && !fmts[0]) {
            fprintf(stderr, "%s: plot: --format is empty\n", prog);
            bad = 1;
        }
    }
    if (!bad && dpi) {
        char *end;
        long d = strtol(dpi, &end, 10);
        if (*end || d < 30 || d > 1200) {
            fprintf(stderr, "%s: plot: --dpi is a whole number from 30 to 1200, got "
                    "'%s'\n", prog, dpi);
            bad = 1;
        }
    }
    if (!bad && key && strcmp(key, "above") && strcmp(key, "right") &&
        strcmp(key, "best") && strcmp(key, "none")) {
        static const char *const keys[] = {"above", "right", "best", "none"};
        const char *near = cli_nearest(key, keys, 4);
        fprintf(stderr, "%s: plot: --key is above, right, best or none, got '%s'%s%s%s\n",
                prog, key, near ? "; did you mean '" : "", near ? near : "",
                near ? "'?" : "");
        bad = 1;
    }
    if (bad) {
        free(files);
        return EX_USAGE;
    }
    tbuf t = {0}, pre = {0}, sx = {0};
    int rc = EX_OKAY;
    for (int i = 0; i < nfiles && !rc; i++)
        if (access(files[i], R_OK) != 0) {
            fprintf(stderr, "%s: %s: %s: %s\n", prog, cmd, files[i], strerror(errno));
            rc = EX_NOINPUT;
        }
    if (!rc && strata) rc = strata_expr(cmd, strata, &pre, &sx);
    if (!rc && out) rc = cli_out_dir_ready(cmd, "--out", out);
    tb_add(&t, "use \"thesis\"\n%s", pre.b ? pre.b : "");
    for (int i = 0; i < nfiles && !rc; i++) {
        char abs[PATH_MAX];
        if (!realpath(files[i], abs)) {
            fprintf(stderr, "%s: %s: %s: %s\n", prog, cmd, files[i], strerror(errno));
            rc = EX_NOINPUT;
            break;
        }
        size_t l = strlen(abs);
        if (l > 4 && !strcmp(abs + l - 4, ".drl")) {
            tb_add(&t, "use ");
            tb_str(&t, abs);
            tb_add(&t, "\n");
        } else {
            tb_add(&t, "let log_%d_ = load_log(", i + 1);
            tb_str(&t, abs);
            if (strata) tb_add(&t, ", strata = %s", sx.b ? sx.b : "");
            tb_add(&t, ")\n");
        }
    }
    tb_add(&t, "%s %s { runs: runs()", cmd, name);
    if (title) {
        tb_add(&t, ", title: ");
        tb_str(&t, title);
    }
    if (!report) {
        /* without --y: feed, prot and rn; a depth log its MWD tracks */
        tb_add(&t, ", x: %s", x);
        if (ys) {
            tb_add(&t, ", signals: [");
            char sig[256];
            snprintf(sig, sizeof sig, "%s", ys);
            int first = 1;
            for (char *p = strtok(sig, ","); p; p = strtok(NULL, ",")) {
                tb_add(&t, "%s", first ? "" : ", ");
                tb_str(&t, p);
                first = 0;
            }
            tb_add(&t, "]");
        }
        tb_add(&t, ", format: [%s]", fmts);
        if (dpi) tb_add(&t, ", dpi: %s", dpi);
        if (key) tb_add(&t, ", key: \"%s\"", key);
    }
    tb_add(&t, " }\n");
    free(files);
    free(pre.b);
    free(sx.b);
    if (!rc && (t.bad || pre.bad || sx.bad)) rc = EX_SOFTWARE;
    if (!rc) rc = run_text(cmd, t.b, out);
    free(t.b);
    return rc;
}

static int cmd_demo(const char *figures)
{
    drl_scenario *sc;
    drl_rec rec;
    drl_err e;
    /* the core's runs take no interrupt; they are short, and a Ctrl-C
     * during them ends the demo with 130 before its figures */
    saved_signals old;
    catch_signals(&old);
    drl_status st = run_scenario(DRL_SEC74, &sc, &rec, &e);
    if (st) {
        release_signals(&old);
        return fail(exit_for(st), "demo", &e);
    }
    printf("Section 7.4: P&H 120A dynamics, tuned gains (Table 11), "
           "Section 7.4 logic\n"
           "N = 130 rpm, from 0.1 ft to 5 ft; presets RNmax 0.6, RNset 0.5 "
           "in/rev, PRmax 3200, PRset 2800 psi\n"
           "tail = last 40 %% of each 1 ft layer (Table 10), means; mode 0 = "
           "R/N control, 1 = Prot control\n\n");
    tail_table(&rec, &sc->strata);
    double first = drl_q_first_cross(&rec, 9, 1, 1, 0);
    double later = drl_q_first_cross(&rec, 9, 1, 1, 3.0);
    drl_window all = {0, 0, 1e9}, nr1 = {1, 0.9, 1.4};
    printf("\nswitches to Prot control at %.2f ft and %.2f ft "
           "(thesis: near 0.25 and 4 ft)\n", first, later);
    printf("peak prot %.0f psi (thesis: reaches but does not exceed 3200)\n",
           drl_q_max(&rec, 7, all));
    printf("peak feed %.0f psi (thesis: below 3000)\n",
           drl_q_max(&rec, 3, all));
    printf("peak rn near 1 ft %.3f in/rev (thesis: about 0.7, briefly)\n",
           drl_q_max(&rec, 8, nr1));
    printf("rpm settles at %.1f for the 130 rpm set-point (thesis: about "
           "105; d.c. gain 0.85)\n", drl_q_mean(&rec, 5, (drl_window){1, 2.6, 3.0}));
    printf("drilled 4.9 ft in %.1f s\n", rec.rows[rec.n - 1].t);
    drl_rec_free(&rec);
    free(sc);
    drl_recon rc;
    drl_recon_default(&rc);
    drl_claim c[DRL_NCLAIMS];
    st = drl_scorecard(&rc, c, &e);
    release_signals(&old);
    if (st) return fail(exit_for(st), "scorecard", &e);
    int np = 0;
    for (int i = 0; i < DRL_NCLAIMS; i++) np += c[i].pass;
    printf("\nthesis scorecard: %d of %d claims hold (S1-S22, E72-E74; "
           "'drl scorecard' lists them,\ndocs/reconstruction.md says why the "
           "others cannot with one set of constants)\n", np, DRL_NCLAIMS);
    if (was_stopped) return DRL_SCRIPT_STOPPED;
    if (!figures) return EX_OKAY;
    /* the Section 7.4 figures (thesis Figures 72-76): tuned against
     * untuned, each signal against depth, the bench's layers shaded */
    int orc = cli_out_dir_ready("demo", "--figures", figures);
    if (orc) return orc;
    printf("\nthe Section 7.4 figures, tuned against untuned, in %s/:\n", figures);
    fflush(stdout);
    static const char text[] =
        "use \"thesis\"\n"
        "let figfmt = [\"svg\", \"pdf\"]\n"
        "run tuned_7_4 { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,\n"
        "                from: 0.1 ft, until: depth >= 5 ft }\n"
        "run untuned_7_3 { drill: ph120a, strata: bench, controller: untuned,\n"
        "                  rpm: 130 rpm, from: 0.1 ft, until: depth >= 5 ft }\n"
        "plot sec74_feed { y: [tuned_7_4.feed, untuned_7_3.feed], x: depth, format: figfmt,\n"
        "    title: \"Feed pressure, tuned against untuned (cf. thesis Fig. 72)\" }\n"
        "plot sec74_prot { y: [tuned_7_4.prot, untuned_7_3.prot], x: depth, format: figfmt,\n"
        "    title: \"Rotation pressure, tuned against untuned (cf. thesis Fig. 73)\" }\n"
        "plot sec74_rn { y: [tuned_7_4.rn, untuned_7_3.rn], x: depth, format: figfmt,\n"
        "    title: \"Penetration per revolution, tuned against untuned (cf. thesis Fig. 74)\" }\n"
        "plot sec74_rpm { y: [tuned_7_4.rpm, untuned_7_3.rpm], x: depth, format: figfmt,\n"
        "    title: \"Rotary speed, tuned against untuned (cf. thesis Fig. 75)\" }\n"
        "plot sec74_rop { y: [tuned_7_4.rop, untuned_7_3.rop], x: depth, format: figfmt,\n"
        "    title: \"Penetration rate, tuned against untuned (cf. thesis Fig. 76)\" }\n"
        "plot sec74_switching { y: [tuned_7_4.rn, untuned_7_3.rn, tuned_7_4.prot,\n"
        "    untuned_7_3.prot], x: depth, format: figfmt,\n"
        "    labels: [\"tuned\", \"untuned\", \"tuned\", \"untuned\"],\n"
        "    title: \"R/N and Prot, tuned against untuned: presets and mode switches "
        "(cf. thesis Figs. 73-74)\" }\n";
    return run_text("demo", text, figures);
}

/* text, wrapped at 72 columns, each line after indent spaces */
static void wrap(const char *text, int indent)
{
    int col = indent;
    printf("%*s", indent, "");
    while (*text) {
        size_t w = strcspn(text, " ");
        if (col > indent && col + 1 + (int)w > 72) {
            printf("\n%*s", indent, "");
            col = indent;
        } else if (col > indent) {
            putchar(' ');
            col++;
        }
        printf("%.*s", (int)w, text);
        col += (int)w;
        text += w;
        while (*text == ' ') text++;
    }
    putchar('\n');
}

/* a known failure (drl_claim.known) is no failure of the build, but one
 * that starts to hold is: the list must be kept true */
static int cmd_scorecard(void)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_claim c[DRL_NCLAIMS];
    drl_err e;
    drl_status st = drl_scorecard(&rc, c, &e);
    if (st) return fail(exit_for(st), "scorecard", &e);
    int np = 0, nk = 0, nf = 0, nnow = 0;
    for (int i = 0; i < DRL_NCLAIMS; i++) {
        const char *mark = c[i].pass ? (c[i].known ? "PASS" : "pass")
                                     : (c[i].known ? "known" : "FAIL");
        printf("%-4s %-5s %s\n     %s\n", c[i].id, mark, c[i].claim, c[i].got);
        if (c[i].known && !c[i].pass) {
            printf("     known failure:\n");
            wrap(c[i].known, 7);
        }
        if (c[i].known && c[i].pass)
            printf("     a known failure now holds: take it off the list in "
                   "src/thesis/score.c\n");
        np += c[i].pass && !c[i].known;
        nk += c[i].known && !c[i].pass;
        nf += !c[i].pass && !c[i].known;
        nnow += c[i].pass && c[i].known;
    }
    printf("%d passed, %d failed, %d known %s", np, nf, nk,
           nk == 1 ? "failure" : "failures");
    if (nnow) printf(", %d known %s now %s", nnow, nnow == 1 ? "failure" : "failures",
                     nnow == 1 ? "holds" : "hold");
    printf("\n");
    return nf || nnow ? EX_CLAIM : EX_OKAY;
}

static int cmd_actuators(void)
{
    printf("%-30s %13s %13s %15s %13s\n", "P&H 120A model", "tr s (pub)",
           "ts s (pub)", "gain (pub)", "-3dB Hz (pub)");
    for (int i = 0; i < DRL_NACTROWS; i++) {
        const drl_thesis_actrow *r = &drl_thesis_actrows[i];
        drl_tf tf;
        drl_stepinfo si;
        drl_err e;
        drl_status st = drl_thesis_act_tf(i, &tf, &e);
        if (!st) st = drl_tf_stepinfo(&tf, &si, &e);
        if (st) return fail(exit_for(st), r->name, &e);
        printf("%-30s %5.2f (%4.2f) %5.2f (%4.2f) %6.3f (%5.3f) %5.3f (%4.2f)\n",
               r->name, si.rise, r->tr, si.settle, r->ts, si.dcgain, r->gain,
               si.bw3db, r->bw3db);
    }
    return EX_OKAY;
}


static int cmd_strata(const char *path)
{
    drl_err e;
    char *text = drl_read_text(path, 64u << 20, NULL, &e);
    if (!text) return fail(e.code == DRL_EIO ? EX_NOINPUT : EX_DATAERR, NULL, &e);
    drl_strata *s = malloc(sizeof *s);
    drl_status st = s ? drl_strata_parse(s, text, path, &e)
                      : drl_err_set(&e, DRL_ENOMEM, "out of memory");
    free(text);
    if (st) {
        free(s);
        return fail(exit_for(st), NULL, &e);
    }
    /* each column as wide as its widest value, so long ones line up */
    static const char *const head[9] = {"top ft", "A1", "A2", "A3", "A6", "A7",
                                        "A8", "A9", "A10"};
    static const int col[9] = {-1, 1, 2, 3, 6, 7, 8, 9, 10};
    int w[9];
    char cell[32];
    for (int j = 0; j < 9; j++) {
        w[j] = (int)strlen(head[j]);
        for (int i = 0; i < s->n; i++) {
            int k = snprintf(cell, sizeof cell, "%g",
                             col[j] < 0 ? s->top[i] : s->rock[i].a[col[j]]);
            if (k > w[j]) w[j] = k;
        }
    }
    for (int j = 0; j < 9; j++)
        printf("%-*s%s", j < 8 ? w[j] : 0, head[j], j < 8 ? "  " : "\n");
    for (int i = 0; i < s->n; i++)
        for (int j = 0; j < 9; j++) {
            snprintf(cell, sizeof cell, "%g",
                     col[j] < 0 ? s->top[i] : s->rock[i].a[col[j]]);
            printf("%-*s%s", j < 8 ? w[j] : 0, cell, j < 8 ? "  " : "\n");
        }
    free(s);
    return EX_OKAY;
}

/* the log takes every n-th row; the summary sees them all */
typedef struct { FILE *f; long every, k; } csv_ctx;

static int csv_every(void *p, const drl_row *row)
{
    csv_ctx *c = p;
    int rc = 0;
    if (c->k % c->every == 0) rc = drl_csv_row(c->f, row);
    c->k++;
    return rc;
}

static int cmd_scenario(int argc, char **argv)
{
    if (argc < 1) {
        fprintf(stderr, "%s: scenario: expected a section (7.1 to 7.4)\n", prog);
        return EX_USAGE;
    }
    drl_section sec;
    if (argv[0][0] == '-' && argv[0][1])
        return cli_bad_option(cli_cmd_find("scenario"), argv[0]);
    if (parse_section(argv[0], &sec)) {
        fprintf(stderr, "%s: scenario: unknown section '%s' (expected 7.1, "
                "7.2, 7.3 or 7.4)\n", prog, argv[0]);
        return EX_USAGE;
    }
    const char *csv = NULL;
    long every = 4;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc) csv = argv[++i];
        else if (strcmp(argv[i], "--every") == 0 && i + 1 < argc) {
            char *end;
            every = strtol(argv[++i], &end, 10);
            if (*end || every < 1 || every > 1000000) {
                fprintf(stderr, "%s: scenario: --every expects a whole number "
                        "1 to 1000000, got '%s'\n", prog, argv[i]);
                return EX_USAGE;
            }
        } else if (argv[i][0] == '-' && argv[i][1]) {
            return cli_bad_option(cli_cmd_find("scenario"), argv[i]);
        } else {
            fprintf(stderr, "%s: scenario: unexpected argument '%s'\n", prog,
                    argv[i]);
            return EX_USAGE;
        }
    }
    drl_recon rc;
    drl_recon_default(&rc);
    drl_err e;
    drl_scenario *sc = malloc(sizeof *sc);
    if (!sc) return EX_SOFTWARE;
    drl_status st = drl_scenario_init(sc, sec, &rc, &e);
    if (st) { free(sc); return fail(exit_for(st), "scenario", &e); }
    sc->sim.cfg.decim = 1;
    FILE *f = NULL;
    char priv[PATH_MAX];
    if (csv && cli_mpi_rank() > 0 && strcmp(csv, "-")) /* rank 0 writes */
        csv = cli_mpi_private("run.csv", priv, sizeof priv);
    if (csv) {
        f = strcmp(csv, "-") == 0 ? stdout : fopen(csv, "w");
        if (!f) {
            fprintf(stderr, "%s: %s: %s\n", prog, csv, strerror(errno));
            free(sc);
            return EX_IOERR;
        }
        if (drl_csv_header(f)) st = drl_err_set(&e, DRL_EIO, "%s: write error", csv);
    }
    drl_rec rec = {0};
    csv_ctx cc = {f, every, 0};
    /* the core's run takes no interrupt; it is short, and a Ctrl-C during
     * it ends the command with 130 once the log is whole */
    saved_signals old;
    catch_signals(&old);
    if (!st) st = drl_scenario_run(sc, &rec, f ? csv_every : NULL, &cc, &e);
    release_signals(&old);
    /* the log always ends with the row the run stopped on, also when the
     * run failed: what was computed is kept, valid CSV up to that row */
    if (f && rec.n > 0 && (cc.k - 1) % every != 0 &&
        drl_csv_row(f, &rec.rows[rec.n - 1]) && !st)
        st = drl_err_set(&e, DRL_EIO, "%s: write error", csv);
    if (f && f != stdout && fclose(f) && !st)
        st = drl_err_set(&e, DRL_EIO, "%s: write error", csv);
    if (st) {
        if (f && f != stdout && rec.n > 0)
            fprintf(stderr, "%s: %s holds the log up to t = %.4f s\n", prog,
                    csv, rec.rows[rec.n - 1].t);
        drl_rec_free(&rec);
        free(sc);
        return fail(exit_for(st), "scenario", &e);
    }
    FILE *o = (f == stdout) ? stderr : stdout;
    const drl_row *last = &rec.rows[rec.n - 1];
    fprintf(o, "section %s: %zu steps, stopped by %s at t = %.2f s, depth %.3f ft\n",
            sec_names[sec], (size_t)sc->sim.k,
            sc->sim.stopped_by == DRL_STOP_DEPTH ? "depth" : "time limit",
            last->t, last->depth);
    drl_window all = {0, 0, 1e9};
    fprintf(o, "peak feed %.0f psi, peak prot %.0f psi, peak rn %.3f in/rev, "
            "mode switches %d\n", drl_q_max(&rec, 3, all),
            drl_q_max(&rec, 7, all), drl_q_max(&rec, 8, all),
            sc->ctl.sup.switches);
    drl_rec_free(&rec);
    free(sc);
    return was_stopped ? DRL_SCRIPT_STOPPED : EX_OKAY;
}

/* where `use "thesis"` finds the stdlib: $DRL_STDLIB, else next to the
 * program (build/drl -> stdlib/, bin/drl -> share/drl/stdlib/) */
static const char *stdlib_dir(char *buf, size_t n)
{
    const char *env = getenv("DRL_STDLIB");
    if (env && *env) return env;
    char exe[PATH_MAX];
    ssize_t l = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (l <= 0) return "stdlib";
    exe[l] = 0;
    char *s = strrchr(exe, '/');
    if (s) *s = 0;
    /* build/drl, build/asan/drl -> stdlib/; bin/drl -> share/drl/stdlib */
    static const char *const tries[] = {"/../stdlib", "/../../stdlib",
                                        "/../share/drl/stdlib"};
    for (size_t i = 0; i < sizeof tries / sizeof tries[0]; i++) {
        snprintf(buf, n, "%s%s/thesis.drl", exe, tries[i]);
        if (access(buf, R_OK) == 0) {
            snprintf(buf, n, "%s%s", exe, tries[i]);
            return buf;
        }
    }
    return "stdlib";
}

enum { MODE_RUN, MODE_CHECK, MODE_TUNE, MODE_COMPARE, MODE_IDENTIFY,
       MODE_EXPLAIN, MODE_FIT };

static int cmd_script(int argc, char **argv, int mode)
{
    static const char *const cmd[] = {"run", "check", "tune", "compare",
                                      "identify", "explain", "fit"};
    const cli_cmd *cc = cli_cmd_find(cmd[mode]);
    int meas = mode >= MODE_COMPARE;
    int check_only = mode == MODE_CHECK;
    drl_script_opts o;
    char lib[PATH_MAX + 64];
    bar_screen sc = {0};
    script_opts(&o, lib, sizeof lib, &sc);
    o.check_only = check_only;
    const char *file = NULL;
    static const char *datas[4096];
    int ndata = 0;
    drl_par par = {0};
    if (!check_only) {
        int rc = cli_jobs_default(cmd[mode], &par.jobs);
        if (rc) return rc;
    }
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!check_only && !strcmp(a, "--jobs") && i + 1 < argc) {
            int rc = cli_jobs(cmd[mode], "--jobs", argv[++i], &par.jobs);
            if (rc) return rc;
        } else if ((mode == MODE_TUNE || meas) && !strcmp(a, "--json") && i + 1 < argc) {
            o.json_path = argv[++i];
        } else if (!check_only && !strcmp(a, "--data") && i + 1 < argc) {
            /* explain: several logs are a batch (cli/sweep.c) */
            if (mode == MODE_EXPLAIN) {
                if (ndata == 4096) {
                    fprintf(stderr, "%s: explain: at most 4096 --data logs a "
                            "batch, got another: '%s'\n", prog, argv[i + 1]);
                    return EX_USAGE;
                }
                datas[ndata++] = argv[i + 1];
            }
            o.data_path = argv[++i];
        } else if (!check_only && !strcmp(a, "--out") && i + 1 < argc) {
            o.out_dir = argv[++i];
        } else if (!check_only && !strcmp(a, "--only") && i + 1 < argc) {
            o.only = argv[++i];
        } else if (!check_only && !strcmp(a, "--set") && i + 1 < argc) {
            char *eq = strchr(argv[++i], '=');
            if (!eq || eq == argv[i]) {
                fprintf(stderr, "%s: %s: --set expects NAME=VALUE, got '%s'\n",
                        prog, cmd[mode], argv[i]);
                return EX_USAGE;
            }
            if (o.nset == DRL_SET_MAX) {
                fprintf(stderr, "%s: %s: at most %d --set options, got another: "
                        "'%s'\n", prog, cmd[mode], DRL_SET_MAX, argv[i]);
                return EX_USAGE;
            }
            /* NAME ends where '=' was: argv's strings are the program's to
             * change (C11 5.1.2.2.1), so nothing is allocated and no early
             * return can leak */
            *eq = 0;
            o.set_name[o.nset] = argv[i];
            o.set_value[o.nset++] = eq + 1;
        } else if (a[0] == '-' && a[1]) {
            return cli_bad_option(cc, a);
        } else if (!file) {
            file = a;
        } else {
            fprintf(stderr, "%s: %s: one FILE only, got '%s' too\n", prog,
                    cmd[mode], a);
            return EX_USAGE;
        }
    }
    if (!file) {
        fprintf(stderr, "%s: %s: expected a FILE\n", prog, cmd[mode]);
        return EX_USAGE;
    }
    if (ndata > 1) {
        /* each log of a batch writes its files from where it ran: under
         * mpirun every rank runs them all (no ranks' split), rank 0's
         * into DIR, the others' into their private folders */
        char why_b[128], priv_b[PATH_MAX];
        int rc = rank_opts(cmd[mode], &o, why_b, sizeof why_b, priv_b, sizeof priv_b);
        return rc ? rc : cli_explain_batch(file, datas, ndata, &o, &par);
    }
    /* the folders the outputs go to, made as mkdir -p would: --out and
     * the --json file's; not for a script that cannot be read (that
     * error comes from the loader, and leaves no empty folder behind) */
    if (access(file, R_OK) == 0 && o.out_dir) {
        int rc = cli_out_dir_ready(cmd[mode], "--out", o.out_dir);
        if (rc) return rc;
    }
    if (access(file, R_OK) == 0 && o.json_path && strchr(o.json_path, '/')) {
        char dir[PATH_MAX];
        snprintf(dir, sizeof dir, "%s", o.json_path);
        *strrchr(dir, '/') = 0;
        if (*dir) {
            int rc = cli_out_dir_ready(cmd[mode], "--json", dir);
            if (rc) return rc;
        }
    }
    /* under mpirun every rank runs the script; rank 0 alone writes where
     * it was told, the others into a private folder (the checks above
     * ran on every rank, so every rank took the same way) */
    par.net = cli_mpi_net();
    char why[128], priv_out[PATH_MAX], priv_json[PATH_MAX];
    int rrc = rank_opts(cmd[mode], &o, why, sizeof why, priv_out, sizeof priv_out);
    if (rrc) return rrc;
    if (par.net && par.net->rank > 0 && o.json_path)
        o.json_path = cli_mpi_private("report.json", priv_json, sizeof priv_json);
    o.json_kind = cmd[mode];
    if (mode == MODE_TUNE) {
        o.progress = bar_progress;
        o.progress_ctx = &sc;
    }
    saved_signals old;
    catch_signals(&old);
    o.interrupt = &stop_flag;
    par.stop = &stop_flag;
    o.par = &par;
    drl_script *s = drl_script_new(&o);
    if (!s) {
        release_signals(&old);
        return EX_SOFTWARE;
    }
    drl_script_status st = drl_script_run_file(s, file);
    release_signals(&old);
    bar_clear(&sc);
    fflush(stdout);
    if (mode == MODE_TUNE && st == DRL_SCRIPT_OK && !drl_script_ntunes(s)) {
        fprintf(stderr, "%s: tune: %s has no tune statement\n", prog, file);
        st = DRL_SCRIPT_ERROR;
    }
    if (meas && st == DRL_SCRIPT_OK && !drl_script_nmeas(s, cmd[mode])) {
        fprintf(stderr, "%s: %s: %s has no %s statement\n", prog, cmd[mode],
                file, cmd[mode]);
        st = DRL_SCRIPT_ERROR;
    }
    print_diags(s, cmd[mode], NULL);
    if (st == DRL_SCRIPT_OK && check_only) printf("%s: ok\n", file);
    drl_script_free(s);
    /* interrupted: whatever the script made of it (a tune keeps and
     * reports its best point), the command says so by its code */
    if (was_stopped)
        st = DRL_SCRIPT_STOPPED;
    return (int)st;
}

static void print_lang_help(const char *sig, const char *doc)
{
    printf("%s\n", sig);
    /* doc may run over several lines: each indented */
    while (doc && *doc) {
        size_t l = strcspn(doc, "\n");
        printf("  %.*s\n", (int)l, doc);
        doc += l;
        if (*doc) doc++;
    }
}

static void topic_list(FILE *f, const char *head, const char *const *w, int n)
{
    fprintf(f, "%s:", head);
    int col = (int)strlen(head) + 1;
    for (int i = 0; i < n; i++) {
        int l = (int)strlen(w[i]) + 2;
        if (col + l > 76) {
            fprintf(f, "\n ");
            col = 1;
        }
        fprintf(f, " %s%s", w[i], i + 1 < n ? "," : "");
        col += l;
    }
    fprintf(f, "\n");
}

/* the topics of drl help, grouped: the commands, then the language's own
 * groups as drl_lang_topic gives them; into all[] (at most 320) for the
 * nearest; printed on f unless NULL; their count */
static int help_topics(FILE *f, const char **all)
{
    const char *cmds[32], *words[320];
    int nc = 0, na = 0;
    for (int i = 0; cli_cmd_at(i) && nc < 32; i++) all[na++] = cmds[nc++] = cli_cmd_at(i)->name;
    if (f) topic_list(f, "commands", cmds, nc);
    const char *group = NULL, *g;
    int nw = 0;
    for (int i = 0;; i++) {
        const char *w = drl_lang_topic(i, &g);
        if (group && (!w || strcmp(g, group))) {
            if (f) topic_list(f, group, words, nw);
            nw = 0;
        }
        if (!w || na >= 320) break;
        group = g;
        all[na++] = words[nw++] = w;
    }
    return na;
}

static int cmd_help(const char *topic)
{
    const char *sig, *doc;
    const cli_cmd *c = cli_cmd_find(topic);
    int lang = drl_lang_help(topic, &sig, &doc);
    if (c) {
        fputs(c->usage, stdout);
        /* run, tune, plot...: a command and a statement both */
        if (lang) {
            printf("\nthe statement:\n");
            print_lang_help(sig, doc);
        }
        return EX_OKAY;
    }
    if (lang) {
        print_lang_help(sig, doc);
        return EX_OKAY;
    }
    const char *all[320];
    int na = help_topics(NULL, all);
    const char *near = cli_nearest(topic, all, na);
    fprintf(stderr, "%s: help: no topic '%s'", prog, topic);
    if (near) fprintf(stderr, "; did you mean '%s'?", near);
    fprintf(stderr, "\n");
    help_topics(stderr, all);
    return EX_USAGE;
}

static int dispatch(int argc, char **argv);

/* output that sat in stdout's buffer can still fail (a full disk, a closed
 * pipe): that is an i/o error, not success */
int main(int argc, char **argv)
{
    int rc = cli_mpi_init(&argc, &argv);
    if (!rc) rc = dispatch(argc, argv);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "%s: standard output: write error\n", prog);
        if (rc == EX_OKAY || rc == EX_CLAIM) rc = EX_IOERR;
    }
    /* under mpirun: the same code on every rank */
    return cli_mpi_finish(rc);
}

/* the prompt runs scripts as the script commands do, and a tune at the
 * prompt shows its progress bar on a terminal */
static int cmd_repl(const char *file, int interactive)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    char lib[4200];
    o.stdlib_dir = stdlib_dir(lib, sizeof lib);
    bar_screen sc = {0};
    sc.tty = interactive && isatty(2);
    o.out = bar_line;
    o.out_ctx = &sc;
    /* a tune or an explain at the prompt uses the CPUs as drl tune does;
     * not the ranks (under mpirun rank 0 alone reads the input, so each
     * prompt is a process of its own) */
    drl_par par = {0};
    int jrc = cli_jobs_default("repl", &par.jobs);
    if (jrc) return jrc;
    o.par = &par;
    if (sc.tty) {
        o.progress = bar_progress;
        o.progress_ctx = &sc;
        o.work = bar_work;
        o.work_ctx = &sc;
    }
    return repl_main(file, interactive, &o);
}

static int cmd_plc(int argc, char **argv)
{
    const cli_cmd *cc = cli_cmd_find("plc");
    plc_opts po;
    memset(&po, 0, sizeof po);
    po.bind = "127.0.0.1";
    po.port = 1502;
    po.speed = 1.0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        char *end = NULL;
        if ((!strcmp(a, "--port") || !strcmp(a, "--enip-port")) && i + 1 < argc) {
            long p = strtol(argv[++i], &end, 10);
            if (*end || p < 1 || p > 65535) {
                fprintf(stderr, "%s: plc: %s expects 1 to 65535, got '%s'\n",
                        prog, a, argv[i]);
                return EX_USAGE;
            }
            if (a[2] == 'p') po.port = (int)p;
            else po.enip_port = (int)p;
        } else if (!strcmp(a, "--proto") && i + 1 < argc) {
            const char *v = argv[++i];
            po.proto = !strcmp(v, "modbus") ? PLC_MODBUS : !strcmp(v, "enip") ? PLC_ENIP
                     : !strcmp(v, "both") ? PLC_MODBUS | PLC_ENIP : 0;
            if (!po.proto) {
                fprintf(stderr, "%s: plc: --proto expects modbus, enip or both, got '%s'\n",
                        prog, v);
                return EX_USAGE;
            }
        } else if (!strcmp(a, "--bind") && i + 1 < argc) {
            po.bind = argv[++i];
        } else if (!strcmp(a, "--model") && i + 1 < argc) {
            po.model = argv[++i];
        } else if (a[0] != '-' && !po.file) {
            po.file = a;
        } else if (a[0] != '-') {
            fprintf(stderr, "%s: plc: one FILE, got '%s' too\n", prog, a);
            return EX_USAGE;
        } else if (!strcmp(a, "--fault") && i + 1 < argc) {
            if (plc_parse_fault(&po, argv[++i])) {
                fprintf(stderr, "%s: plc: --fault expects KIND:SIGNAL@T (KIND "
                        "nan, range or freeze; SIGNAL depth, feed, rpm, prot, "
                        "rop, rn) or garbage@T, at most 8, got '%s'\n", prog,
                        argv[i]);
                return EX_USAGE;
            }
        } else if ((!strcmp(a, "--speed") || !strcmp(a, "--duration")) && i + 1 < argc) {
            double x = strtod(argv[++i], &end);
            if (*end || !(x > 0) || !isfinite(x)) {
                fprintf(stderr, "%s: plc: %s expects a positive number, got '%s'\n",
                        prog, a, argv[i]);
                return EX_USAGE;
            }
            if (a[2] == 's') po.speed = x;
            else po.duration = x;
        } else {
            return cli_bad_option(cc, a);
        }
    }
    if (!po.file != !po.model) {
        fprintf(stderr, po.file ? "%s: plc: FILE needs --model NAME: which of its "
                "models to serve\n" : "%s: plc: --model NAME needs the FILE.drl "
                "that declares it\n", prog);
        return EX_USAGE;
    }
    char lib[PATH_MAX + 64];
    po.stdlib = stdlib_dir(lib, sizeof lib);
    return plc_main(&po);
}

/* a command that takes no arguments, or FILE only */
static int no_args(const char *cmd, int argc, char **argv, int max)
{
    for (int i = 0; i < argc; i++)
        if (argv[i][0] == '-' && argv[i][1])
            return cli_bad_option(cli_cmd_find(cmd), argv[i]);
    if (argc > max) {
        fprintf(stderr, "%s: %s: unexpected argument '%s'\n", prog, cmd,
                argv[max]);
        return EX_USAGE;
    }
    return EX_OKAY;
}

static int dispatch(int argc, char **argv)
{
    /* no command: the REPL on a terminal; a piped script otherwise, read
     * the same way but with no prompts */
    if (argc < 2) return cmd_repl(NULL, isatty(0));
    const char *c = argv[1];
    if (!strcmp(c, "--help") || !strcmp(c, "-h")) c = "help";
    if (!strcmp(c, "--version") || !strcmp(c, "-V")) c = "version";
    const cli_cmd *cc = cli_cmd_find(c);
    if (!cc) {
        const char *names[32];
        int n = 0;
        for (int i = 0; cli_cmd_at(i) && n < 32; i++) names[n++] = cli_cmd_at(i)->name;
        const char *near = cli_nearest(c, names, n);
        if (c[0] == '-')
            fprintf(stderr, "%s: unknown option '%s'", prog, c);
        else
            fprintf(stderr, "%s: unknown command '%s'", prog, c);
        if (near) fprintf(stderr, "; did you mean '%s'?\n", near);
        else fprintf(stderr, " (try '%s help')\n", prog);
        return EX_USAGE;
    }
    int n = argc - 2;
    char **args = argv + 2;
    /* drl help --help is the help command's own usage; drl help TOPIC
     * otherwise reads its one word */
    if (!strcmp(c, "help")) {
        if (n == 0) {
            const char *all[320];
            usage(stdout, EX_OKAY);
            printf("\ntopics of drl help TOPIC:\n");
            help_topics(stdout, all);
            return EX_OKAY;
        }
        if (n == 1 && strcmp(args[0], "--help") && strcmp(args[0], "-h"))
            return cmd_help(args[0]);
        if (cli_wants_help(cc, n, args)) {
            fputs(cc->usage, stdout);
            return EX_OKAY;
        }
        fprintf(stderr, "%s: help: one TOPIC, got '%s' too\n", prog, args[1]);
        return EX_USAGE;
    }
    if (cli_wants_help(cc, n, args)) {
        fputs(cc->usage, stdout);
        return EX_OKAY;
    }
    int rc;
    if (!strcmp(c, "version")) {
        if ((rc = no_args(c, n, args, 0))) return rc;
        printf("drl %s\n", DRL_VERSION);
        return EX_OKAY;
    }
    if (!strcmp(c, "repl")) {
        if ((rc = no_args(c, n, args, 1))) return rc;
        return cmd_repl(n == 1 ? args[0] : NULL, isatty(0));
    }
    if (!strcmp(c, "run")) return cmd_script(n, args, MODE_RUN);
    if (!strcmp(c, "check")) return cmd_script(n, args, MODE_CHECK);
    if (!strcmp(c, "tune")) return cmd_script(n, args, MODE_TUNE);
    if (!strcmp(c, "compare")) return cmd_script(n, args, MODE_COMPARE);
    if (!strcmp(c, "identify")) return cmd_script(n, args, MODE_IDENTIFY);
    if (!strcmp(c, "explain")) return cmd_script(n, args, MODE_EXPLAIN);
    if (!strcmp(c, "fit")) return cmd_script(n, args, MODE_FIT);
    if (!strcmp(c, "plc")) {
        /* a drill behind one port: one process */
        if (cli_mpi_size() > 1) {
            fprintf(stderr, "%s: plc: one virtual drill, one process: run it "
                    "without mpirun (here %d ranks)\n", prog, cli_mpi_size());
            return EX_USAGE;
        }
        return cmd_plc(n, args);
    }
    if (!strcmp(c, "sweep")) {
        char lib[PATH_MAX + 64];
        return cli_sweep(n, args, stdlib_dir(lib, sizeof lib));
    }
    if (!strcmp(c, "merge")) return cli_merge(n, args);
    if (!strcmp(c, "demo")) {
        if (n == 2 && !strcmp(args[0], "--figures")) return cmd_demo(args[1]);
        for (int i = 0; i < n; i++)
            if (args[i][0] == '-' && args[i][1] && strcmp(args[i], "--figures"))
                return cli_bad_option(cc, args[i]);
        if (n != 0) {
            if (n == 1 && !strcmp(args[0], "--figures"))
                return cli_bad_option(cc, args[0]);
            fprintf(stderr, "%s: demo: the one option is --figures DIR\n", prog);
            return EX_USAGE;
        }
        return cmd_demo(NULL);
    }
    if (!strcmp(c, "plot")) return cmd_figures(n, args, 0);
    if (!strcmp(c, "report")) return cmd_figures(n, args, 1);
    if (!strcmp(c, "scorecard")) {
        if ((rc = no_args(c, n, args, 0))) return rc;
        return cmd_scorecard();
    }
    if (!strcmp(c, "actuators")) {
        if ((rc = no_args(c, n, args, 0))) return rc;
        return cmd_actuators();
    }
    if (!strcmp(c, "scenario")) return cmd_scenario(n, args);
    if ((rc = no_args(c, n, args, 1))) return rc;
    if (n != 1) {
        fprintf(stderr, "%s: strata: expected one FILE\n", prog);
        return EX_USAGE;
    }
    return cmd_strata(args[0]);
}
