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
#include "plc.h"
#include "repl.h"

#define DRL_VERSION "0.1.0"

/* sysexits-style codes, so scripts can tell failures apart */
enum { EX_OKAY = 0, EX_CLAIM = 1, EX_USAGE = 64, EX_DATAERR = 65,
       EX_NOINPUT = 66, EX_SOFTWARE = 70, EX_IOERR = 74 };

static const char *prog = "drl";
static const char *stdlib_dir(char *buf, size_t n);

static int usage(FILE *f, int code)
{
    fprintf(f,
            "usage: %s COMMAND [ARGS]\n"
            "\n"
            "commands:\n"
            "  repl [FILE]              the interactive prompt (also: drl with no\n"
            "                           command on a terminal; piped input runs\n"
            "                           without prompts)\n"
            "  run FILE [--out DIR] [--only NAME] [--set NAME=VALUE] [--data LOG]...\n"
            "                           run a .drl script: its runs, prints and\n"
            "                           asserts; CSV logs to DIR/<run>.csv; a run\n"
            "                           with a driver is a field run (Ctrl-C: the\n"
            "                           safe action, then exit 130)\n"
            "  tune FILE [--out DIR] [--json FILE] [--set NAME=VALUE]...\n"
            "                           run a script's tune statements (and the\n"
            "                           rest of it); a progress bar on a terminal;\n"
            "                           Ctrl-C keeps the best point; the tuned\n"
            "                           controllers to DIR/<tune>.drl, a report\n"
            "                           to the JSON FILE\n"
            "  compare|identify|explain FILE [--data LOG.csv] [--json FILE] [--out DIR]\n"
            "                           run a script's measured-data statements:\n"
            "                           the model against a log, actuator models\n"
            "                           from step tests, the effects the model\n"
            "                           lacks; --data replaces the data\n"
            "                           statements' file\n"
            "  plot FILE... [--y SIGNALS] [--x depth|time] [--strata S] [--format F]\n"
            "       [--name N] [--title T] [--out DIR]\n"
            "                           a figure of the runs of .csv logs or .drl\n"
            "                           scripts, through gnuplot (SVG or PNG)\n"
            "  report FILE... [--title T] [--name N] [--strata S] [--out DIR]\n"
            "                           one HTML page of those runs, figures inline\n"
            "  check FILE               parse and check a script, no simulation\n"
            "  help TOPIC               a builtin's signature and what it does\n"
            "  plc [--port N] [--bind ADDR] [--speed X] [--duration S] [--fault F]\n"
            "                           a virtual drill (P&H 120A) behind a Modbus\n"
            "                           TCP server on 127.0.0.1:1502; see drl(1)\n"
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
            "  help | --help            this text\n"
            "  version | --version\n"
            "\n"
            "exit status: 0 ok, 1 an assert or scorecard claim failed, 3 a field\n"
            "run stopped on an interlock or a fault, 64 usage, 65 bad input data\n"
            "or script error, 66 input not found, 70 simulation or internal error,\n"
            "74 i/o error, 130 a field run stopped by the operator\n",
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
}

static void print_diags(const drl_script *s)
{
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        char buf[1024];
        drl_diag_format(drl_script_diag(s, i), buf, sizeof buf);
        fputs(buf, stderr);
    }
}

/* a script made here (drl plot, drl report, the demo's figures), run
 * like a file: its output on stdout, its diagnostics on stderr */
static int run_text(const char *name, const char *text, const char *out_dir)
{
    drl_script_opts o;
    char lib[PATH_MAX + 64];
    bar_screen sc = {0, 0, 0};
    script_opts(&o, lib, sizeof lib, &sc);
    o.out_dir = out_dir;
    drl_script *s = drl_script_new(&o);
    if (!s) return EX_SOFTWARE;
    drl_script_status st = drl_script_run_text(s, name, text);
    fflush(stdout);
    print_diags(s);
    drl_script_free(s);
    return (int)st;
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

/* drl plot FILE... / drl report FILE...: each FILE a run's CSV log or a
 * script (its runs); the figure or the page of them all */
static int cmd_figures(int argc, char **argv, int report)
{
    const char *cmd = report ? "report" : "plot";
    const char *out = NULL, *name = report ? "drl_report" : "drl_plot", *title = NULL;
    const char *ys = "feed,prot,rn", *x = "depth", *fmt = "svg", *strata = NULL;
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
        else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "%s: %s: unknown option '%s'%s\n", prog, cmd, a,
                    more ? "" : " (or its value is missing)");
            free(files);
            return EX_USAGE;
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
    if (!bad && strcmp(x, "depth") && strcmp(x, "time")) {
        fprintf(stderr, "%s: plot: --x is depth or time, got '%s'\n", prog, x);
        bad = 1;
    }
    if (!bad && strcmp(fmt, "svg") && strcmp(fmt, "png") && strcmp(fmt, "both")) {
        fprintf(stderr, "%s: plot: --format is svg, png or both, got '%s'\n", prog, fmt);
        bad = 1;
    }
    if (!bad && out && access(out, W_OK) != 0) {
        fprintf(stderr, "%s: --out %s: %s\n", prog, out, strerror(errno));
        free(files);
        return EX_IOERR;
    }
    if (bad) {
        free(files);
        return EX_USAGE;
    }
    tbuf t = {0};
    tb_add(&t, "use \"thesis\"\n");
    for (int i = 0; i < nfiles; i++) {
        char abs[PATH_MAX];
        if (!realpath(files[i], abs)) {
            fprintf(stderr, "%s: %s: %s: %s\n", prog, cmd, files[i], strerror(errno));
            free(t.b);
            free(files);
            return EX_NOINPUT;
        }
        size_t l = strlen(abs);
        if (l > 4 && !strcmp(abs + l - 4, ".drl")) {
            tb_add(&t, "use ");
            tb_str(&t, abs);
            tb_add(&t, "\n");
        } else {
            tb_add(&t, "let log_%d_ = load_log(", i + 1);
            tb_str(&t, abs);
            if (strata) tb_add(&t, ", strata = %s", strata);
            tb_add(&t, ")\n");
        }
    }
    tb_add(&t, "%s %s { runs: runs()", cmd, name);
    if (title) {
        tb_add(&t, ", title: ");
        tb_str(&t, title);
    }
    if (!report) {
        tb_add(&t, ", x: %s, signals: [", x);
        char sig[256];
        snprintf(sig, sizeof sig, "%s", ys);
        int first = 1;
        for (char *p = strtok(sig, ","); p; p = strtok(NULL, ",")) {
            tb_add(&t, "%s", first ? "" : ", ");
            tb_str(&t, p);
            first = 0;
        }
        tb_add(&t, "], format: %s", !strcmp(fmt, "both") ? "[\"svg\", \"png\"]"
               : !strcmp(fmt, "png") ? "\"png\"" : "\"svg\"");
    }
    tb_add(&t, " }\n");
    free(files);
    if (t.bad) {
        free(t.b);
        return EX_SOFTWARE;
    }
    char label[32];
    snprintf(label, sizeof label, "<drl %s>", cmd);
    int rc = run_text(label, t.b, out);
    free(t.b);
    return rc;
}

static int cmd_demo(const char *figures)
{
    drl_scenario *sc;
    drl_rec rec;
    drl_err e;
    drl_status st = run_scenario(DRL_SEC74, &sc, &rec, &e);
    if (st) return fail(exit_for(st), "demo", &e);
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
    if ((st = drl_scorecard(&rc, c, &e))) return fail(exit_for(st), "scorecard", &e);
    int np = 0;
    for (int i = 0; i < DRL_NCLAIMS; i++) np += c[i].pass;
    printf("\nthesis scorecard: %d of %d claims hold (S1-S22, E72-E74; "
           "'drl scorecard' lists them,\ndocs/reconstruction.md says why the "
           "others cannot with one set of constants)\n", np, DRL_NCLAIMS);
    if (!figures) return EX_OKAY;
    /* the Section 7.4 figures (thesis Figures 72-76): tuned against
     * untuned, each signal against depth, the bench's layers shaded */
    if (mkdir(figures, 0777) && errno != EEXIST) {
        fprintf(stderr, "%s: demo: --figures %s: %s\n", prog, figures, strerror(errno));
        return EX_IOERR;
    }
    printf("\nthe Section 7.4 figures, tuned against untuned, in %s/:\n", figures);
    fflush(stdout);
    static const char text[] =
        "use \"thesis\"\n"
        "run tuned_7_4 { drill: ph120a, strata: bench, controller: tuned, rpm: 130 rpm,\n"
        "                from: 0.1 ft, until: depth >= 5 ft }\n"
        "run untuned_7_3 { drill: ph120a, strata: bench, controller: untuned,\n"
        "                  rpm: 130 rpm, from: 0.1 ft, until: depth >= 5 ft }\n"
        "plot sec74_feed { y: [tuned_7_4.feed, untuned_7_3.feed], x: depth,\n"
        "    title: \"Feed pressure, tuned against untuned (cf. thesis Fig. 72)\" }\n"
        "plot sec74_prot { y: [tuned_7_4.prot, untuned_7_3.prot], x: depth,\n"
        "    title: \"Rotation pressure, tuned against untuned (cf. Fig. 73)\" }\n"
        "plot sec74_rn { y: [tuned_7_4.rn, untuned_7_3.rn], x: depth,\n"
        "    title: \"Penetration per revolution, tuned against untuned (cf. Fig. 74)\" }\n"
        "plot sec74_rpm { y: [tuned_7_4.rpm, untuned_7_3.rpm], x: depth,\n"
        "    title: \"Rotary speed, tuned against untuned (cf. Fig. 75)\" }\n"
        "plot sec74_rop { y: [tuned_7_4.rop, untuned_7_3.rop], x: depth,\n"
        "    title: \"Penetration rate, tuned against untuned (cf. Fig. 76)\" }\n";
    return run_text("<drl demo>", text, figures);
}

static int cmd_scorecard(void)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_claim c[DRL_NCLAIMS];
    drl_err e;
    drl_status st = drl_scorecard(&rc, c, &e);
    if (st) return fail(exit_for(st), "scorecard", &e);
    int np = 0;
    for (int i = 0; i < DRL_NCLAIMS; i++) {
        printf("%-4s %s  %s\n     %s\n", c[i].id, c[i].pass ? "pass" : "FAIL",
               c[i].claim, c[i].got);
        np += c[i].pass;
    }
    printf("%d passed, %d failed\n", np, DRL_NCLAIMS - np);
    return np == DRL_NCLAIMS ? EX_OKAY : EX_CLAIM;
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
    printf("%-8s %-10s %-8s %-8s %-8s %-8s %-10s %-8s\n", "top ft", "A1", "A2",
           "A3", "A6", "A7", "A8", "A9 A10");
    for (int i = 0; i < s->n; i++) {
        const double *a = s->rock[i].a;
        printf("%-8g %-10g %-8g %-8g %-8g %-8g %-10g %g %g\n", s->top[i], a[1],
               a[2], a[3], a[6], a[7], a[8], a[9], a[10]);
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
    if (!st) st = drl_scenario_run(sc, &rec, f ? csv_every : NULL, &cc, &e);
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
    return EX_OKAY;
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

/* Ctrl-C during a tune stops the search and keeps its best point; a
 * second one before the first is handled ends the program */
static volatile sig_atomic_t stop_flag;
static void on_sigint(int sig)
{
    if (stop_flag) {
        signal(sig, SIG_DFL);
        raise(sig);
        return;
    }
    stop_flag = 1;
}

enum { MODE_RUN, MODE_CHECK, MODE_TUNE, MODE_COMPARE, MODE_IDENTIFY,
       MODE_EXPLAIN };

static int cmd_script(int argc, char **argv, int mode)
{
    static const char *const cmd[] = {"run", "check", "tune", "compare",
                                      "identify", "explain"};
    int meas = mode >= MODE_COMPARE;
    int check_only = mode == MODE_CHECK;
    drl_script_opts o;
    char lib[PATH_MAX + 64];
    bar_screen sc = {0, 0, 0};
    script_opts(&o, lib, sizeof lib, &sc);
    o.check_only = check_only;
    const char *file = NULL;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if ((mode == MODE_TUNE || meas) && !strcmp(a, "--json") && i + 1 < argc) {
            o.json_path = argv[++i];
        } else if (!check_only && !strcmp(a, "--data") && i + 1 < argc) {
            o.data_path = argv[++i];
        } else if (!check_only && !strcmp(a, "--out") && i + 1 < argc) {
            o.out_dir = argv[++i];
        } else if (!check_only && !strcmp(a, "--only") && i + 1 < argc) {
            o.only = argv[++i];
        } else if (!check_only && !strcmp(a, "--set") && i + 1 < argc) {
            char *eq = strchr(argv[++i], '=');
            if (!eq || eq == argv[i]) {
                fprintf(stderr, "%s: --set expects NAME=VALUE, got '%s'\n",
                        prog, argv[i]);
                return EX_USAGE;
            }
            if (o.nset == DRL_SET_MAX) {
                fprintf(stderr, "%s: at most %d --set options, got another: "
                        "'%s'\n", prog, DRL_SET_MAX, argv[i]);
                return EX_USAGE;
            }
            /* NAME ends where '=' was: argv's strings are the program's to
             * change (C11 5.1.2.2.1), so nothing is allocated and no early
             * return can leak */
            *eq = 0;
            o.set_name[o.nset] = argv[i];
            o.set_value[o.nset++] = eq + 1;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "%s: %s: unknown option '%s'%s\n", prog,
                    cmd[mode], a, i + 1 == argc && a[1] == '-' &&
                    strcmp(a, "--set") && strcmp(a, "--help")
                        ? " (or its value is missing)" : "");
            return EX_USAGE;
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
    if (o.out_dir && access(o.out_dir, W_OK) != 0) {
        fprintf(stderr, "%s: --out %s: %s\n", prog, o.out_dir, strerror(errno));
        return EX_IOERR;
    }
    o.json_kind = cmd[mode];
    struct sigaction sa, old_sa, old_term;
    if (mode == MODE_TUNE || mode == MODE_RUN) {
        if (mode == MODE_TUNE) {
            sc.tty = isatty(2);
            o.progress = bar_progress;
            o.progress_ctx = &sc;
        }
        stop_flag = 0;
        o.interrupt = &stop_flag;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_sigint;
        sigemptyset(&sa.sa_mask);
        sigaction(SIGINT, &sa, &old_sa);
        /* a field run's operator stop: the safe action, then the end */
        sigaction(SIGTERM, &sa, &old_term);
    }
    drl_script *s = drl_script_new(&o);
    if (!s) return EX_SOFTWARE;
    drl_script_status st = drl_script_run_file(s, file);
    if (mode == MODE_TUNE || mode == MODE_RUN) {
        sigaction(SIGINT, &old_sa, NULL);
        sigaction(SIGTERM, &old_term, NULL);
    }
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
    print_diags(s);
    if (st == DRL_SCRIPT_OK && check_only) printf("%s: ok\n", file);
    drl_script_free(s);
    return (int)st;
}

static int cmd_help(const char *topic)
{
    const char *sig, *doc;
    if (drl_lang_help(topic, &sig, &doc)) {
        printf("%s\n  %s\n", sig, doc);
        return EX_OKAY;
    }
    fprintf(stderr, "%s: help: no builtin '%s'; the builtins are:", prog, topic);
    for (int i = 0; drl_lang_builtin(i); i++)
        fprintf(stderr, "%s %s", i ? "," : "", drl_lang_builtin(i));
    fprintf(stderr, "\n");
    return EX_USAGE;
}

static int dispatch(int argc, char **argv);

/* output that sat in stdout's buffer can still fail (a full disk, a closed
 * pipe): that is an i/o error, not success */
int main(int argc, char **argv)
{
    int rc = dispatch(argc, argv);
    if (fflush(stdout) || ferror(stdout)) {
        fprintf(stderr, "%s: standard output: write error\n", prog);
        if (rc == EX_OKAY || rc == EX_CLAIM) rc = EX_IOERR;
    }
    return rc;
}

/* the prompt runs scripts as the script commands do, and a tune at the
 * prompt shows its progress bar on a terminal */
static int cmd_repl(const char *file, int interactive)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    char lib[4200];
    o.stdlib_dir = stdlib_dir(lib, sizeof lib);
    bar_screen sc = {0, interactive && isatty(2), 0};
    o.out = bar_line;
    o.out_ctx = &sc;
    if (sc.tty) {
        o.progress = bar_progress;
        o.progress_ctx = &sc;
    }
    return repl_main(file, interactive, &o);
}

static int dispatch(int argc, char **argv)
{
    /* no command: the REPL on a terminal; a piped script otherwise, read
     * the same way but with no prompts */
    if (argc < 2) return cmd_repl(NULL, isatty(0));
    const char *c = argv[1];
    if ((!strcmp(c, "help") || !strcmp(c, "--help")) && argc == 3)
        return cmd_help(argv[2]);
    if (!strcmp(c, "help") || !strcmp(c, "--help") || !strcmp(c, "-h"))
        return usage(stdout, EX_OKAY);
    if (!strcmp(c, "repl")) {
        if (argc > 3) {
            fprintf(stderr, "%s: repl: at most one FILE\n", prog);
            return EX_USAGE;
        }
        return cmd_repl(argc == 3 ? argv[2] : NULL, isatty(0));
    }
    if (!strcmp(c, "run")) return cmd_script(argc - 2, argv + 2, MODE_RUN);
    if (!strcmp(c, "check")) return cmd_script(argc - 2, argv + 2, MODE_CHECK);
    if (!strcmp(c, "tune")) return cmd_script(argc - 2, argv + 2, MODE_TUNE);
    if (!strcmp(c, "compare")) return cmd_script(argc - 2, argv + 2, MODE_COMPARE);
    if (!strcmp(c, "identify")) return cmd_script(argc - 2, argv + 2, MODE_IDENTIFY);
    if (!strcmp(c, "explain")) return cmd_script(argc - 2, argv + 2, MODE_EXPLAIN);
    if (!strcmp(c, "version") || !strcmp(c, "--version")) {
        printf("drl %s\n", DRL_VERSION);
        return EX_OKAY;
    }
    if (!strcmp(c, "plc")) {
        plc_opts po;
        memset(&po, 0, sizeof po);
        po.bind = "127.0.0.1";
        po.port = 1502;
        po.speed = 1.0;
        for (int i = 2; i < argc; i++) {
            const char *a = argv[i];
            char *end = NULL;
            if (!strcmp(a, "--port") && i + 1 < argc) {
                long p = strtol(argv[++i], &end, 10);
                if (*end || p < 1 || p > 65535) {
                    fprintf(stderr, "%s: plc: --port expects 1 to 65535, got '%s'\n",
                            prog, argv[i]);
                    return EX_USAGE;
                }
                po.port = (int)p;
            } else if (!strcmp(a, "--bind") && i + 1 < argc) {
                po.bind = argv[++i];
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
                fprintf(stderr, "%s: plc: unknown option '%s' (--port N, --bind ADDR, "
                        "--speed X, --duration S, --fault F)\n", prog, a);
                return EX_USAGE;
            }
        }
        return plc_main(&po);
    }
    if (!strcmp(c, "demo")) {
        if (argc == 4 && !strcmp(argv[2], "--figures")) return cmd_demo(argv[3]);
        if (argc != 2) {
            fprintf(stderr, "%s: demo: the one option is --figures DIR\n", prog);
            return EX_USAGE;
        }
        return cmd_demo(NULL);
    }
    if (!strcmp(c, "plot")) return cmd_figures(argc - 2, argv + 2, 0);
    if (!strcmp(c, "report")) return cmd_figures(argc - 2, argv + 2, 1);
    if (!strcmp(c, "scorecard")) return cmd_scorecard();
    if (!strcmp(c, "actuators")) return cmd_actuators();
    if (!strcmp(c, "scenario")) return cmd_scenario(argc - 2, argv + 2);
    if (!strcmp(c, "strata")) {
        if (argc != 3) {
            fprintf(stderr, "%s: strata: expected one FILE\n", prog);
            return EX_USAGE;
        }
        return cmd_strata(argv[2]);
    }
    fprintf(stderr, "%s: unknown command '%s' (try '%s help')\n", prog, c, prog);
    return EX_USAGE;
}
