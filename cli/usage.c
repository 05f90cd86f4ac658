/* usage.c - the commands' usage texts and options, did-you-mean, mkdir -p
 * and rm -r */
#define _GNU_SOURCE /* nftw */
#include <errno.h>
#include <ftw.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lang.h"
#include "usage.h"

#define EXITS_SCRIPT \
    "exit status: 0 ok, 1 an assert failed, 64 usage, 65 a script error or\n" \
    "bad data, 66 a file cannot be read, 70 an internal or simulation error,\n" \
    "74 an i/o error (--out cannot be made or written), 130 interrupted\n" \
    "(Ctrl-C or SIGTERM)\n"

static const char *const run_opts[] = {"--out DIR", "--only NAME",
    "--set NAME=VALUE", "--data LOG", "--jobs N", "--help", "-h", NULL};
static const char *const tune_opts[] = {"--out DIR", "--json FILE",
    "--only NAME", "--set NAME=VALUE", "--data LOG", "--jobs N", "--help",
    "-h", NULL};
static const char *const meas_opts[] = {"--data LOG", "--json FILE",
    "--out DIR", "--only NAME", "--set NAME=VALUE", "--jobs N", "--help",
    "-h", NULL};
static const char *const plot_opts[] = {"--y SIGNALS", "--x AXIS",
    "--strata S", "--format F", "--dpi N", "--key K", "--name N", "--title T",
    "--out DIR", "--help", "-h", NULL};
static const char *const report_opts[] = {"--title T", "--name N",
    "--strata S", "--out DIR", "--help", "-h", NULL};
static const char *const plc_opts_[] = {"--model NAME", "--proto P", "--port N",
    "--enip-port N", "--bind ADDR",
    "--speed X", "--duration S", "--fault F", "--help", "-h", NULL};
static const char *const demo_opts[] = {"--figures DIR", "--help", "-h", NULL};
static const char *const scenario_opts[] = {"--csv FILE", "--every N",
    "--help", "-h", NULL};
static const char *const help_opts[] = {"--help", "-h", NULL};
static const char *const sweep_opts[] = {"--vary NAME=DIST", "--cases N",
    "--seed S", "--outcome NAME=EXPR", "--set NAME=VALUE", "--jobs N",
    "--shard K/N", "--out DIR", "--name N", "--help", "-h", NULL};
static const char *const merge_opts[] = {"--out DIR", "--name N", "--help",
    "-h", NULL};

#define MEAS_USAGE(CMD, WHAT) \
    "usage: drl " CMD " FILE [--data LOG.csv] [--json FILE] [--out DIR]\n" \
    "       [--only NAME] [--set NAME=VALUE]... [--jobs N]\n" \
    WHAT \
    "\n" \
    "  --data LOG.csv     the data statements read this log instead of theirs\n" \
    "  --json FILE        a JSON report of every " CMD " statement\n" \
    "  --out DIR          the .drl and CSV outputs into DIR (made if missing)\n" \
    "  --only NAME        run only the run of this name\n" \
    "  --set NAME=VALUE   replace a top-level let, or STMT.FIELD=VALUE a\n" \
    "                     statement's field (repeatable)\n" \
    "  --jobs N           threads for tune's scenarios and explain's fits\n" \
    "                     (default $DRL_JOBS, else every CPU; the same\n" \
    "                     results for any N)\n" \
    "  -h, --help         this text\n" \
    "\n" EXITS_SCRIPT

static const cli_cmd cmds[] = {
    {"run",
     "usage: drl run FILE [--out DIR] [--only NAME] [--set NAME=VALUE]...\n"
     "       [--data LOG] [--jobs N]\n"
     "run a .drl script: its runs, prints and asserts; a run with a driver is\n"
     "a field run (Ctrl-C or SIGTERM: the safe action, then exit 130)\n"
     "\n"
     "  --out DIR          each run's CSV log as DIR/<run>.csv (DIR made if missing)\n"
     "  --only NAME        run only the run of this name\n"
     "  --set NAME=VALUE   replace a top-level let, or STMT.FIELD=VALUE a\n"
     "                     statement's field (repeatable)\n"
     "  --data LOG         data statements read this log instead of theirs\n"
     "  --jobs N           threads for tune's scenarios and explain's fits\n"
     "                     (default $DRL_JOBS, else every CPU; the same\n"
     "                     results for any N)\n"
     "  -h, --help         this text\n"
     "\n" EXITS_SCRIPT
     "3 a field run stopped on an interlock, a rule or a lost drill\n",
     run_opts},
    {"check",
     "usage: drl check FILE\n"
     "parse and check a script (names, types, units), simulate nothing;\n"
     "prints 'FILE: ok'\n"
     "\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 usage, 65 a script error, 66 FILE cannot be read\n",
     help_opts},
    {"tune",
     "usage: drl tune FILE [--out DIR] [--json FILE] [--set NAME=VALUE]...\n"
     "       [--only NAME] [--data LOG] [--jobs N]\n"
     "run a script's tune statements (and the rest of it); on a terminal a\n"
     "progress bar with an ETA; Ctrl-C stops the search, keeps and reports\n"
     "the best point, then exits 130\n"
     "\n"
     "  --out DIR          each tuned controller as DIR/<tune>.drl (made if missing)\n"
     "  --json FILE        a JSON report of every tune\n"
     "  --set NAME=VALUE   replace a top-level let, e.g. --set evals=1000,\n"
     "                     or STMT.FIELD=VALUE a statement's field\n"
     "  --only NAME        run only the run of this name\n"
     "  --data LOG         data statements read this log instead of theirs\n"
     "  --jobs N           threads for tune's scenarios and explain's fits\n"
     "                     (default $DRL_JOBS, else every CPU; the same\n"
     "                     results for any N)\n"
     "  -h, --help         this text\n"
     "\n" EXITS_SCRIPT,
     tune_opts},
    {"compare", MEAS_USAGE("compare",
     "replay the model on a drill log's inputs: per channel the RMSE, fit %,\n"
     "bias, largest error, noise floor and the residual's whiteness; a\n"
     "depth-indexed log by depth: the rock laws at each depth on its W and N,\n"
     "ROP as ln ROP\n"),
     meas_opts},
    {"identify", MEAS_USAGE("identify",
     "fit actuator models to a log's step tests, increases and decreases apart\n"),
     meas_opts},
    {"explain", MEAS_USAGE("explain",
     "find what a model lacks against a log: the effects it lacks, or its own\n"
     "parameters off (refits: drive gains and time scales, c0, c1, the rock);\n"
     "two that fit alike are named as not identifiable; the model with what\n"
     "was found to DIR/<explain>.drl.  With several --data LOG: the script once per log\n"
     "over --jobs, each log's outputs into DIR/<log>/ and a row a log (effects\n"
     "found, each channel's RMSE before and after) into DIR/explain-batch.csv;\n"
     "a log that fails is named, the others still run.  By depth: gain and\n"
     "wear on rop, rock bands, offset and gain on prot\n"),
     meas_opts},
    {"fit", MEAS_USAGE("fit",
     "fit rock laws to a log by depth: on a strata's declared layers, or on\n"
     "layers it finds (change points by BIC or held-out error, a minimum\n"
     "thickness); each layer's a1..a3, a6, a7 with 95 % intervals, the ln-ROP\n"
     "RMSE of one law against the layers (and on held-out stretches), and\n"
     "the strata as DIR/<fit>.drl, ready to 'use'\n"),
     meas_opts},
    {"sweep",
     "usage: drl sweep FILE [--vary NAME=DIST]... [--cases N] [--seed S]\n"
     "       [--outcome NAME=EXPR]... [--set NAME=VALUE]... [--jobs N]\n"
     "       [--shard K/N] [--out DIR] [--name N]\n"
     "run a script once per case, its top-level lets varied; per case its\n"
     "outcomes and whether each assert held into DIR/NAME.csv, the spread\n"
     "on stdout (n, mean, sd, min, p5, median, p95, max)\n"
     "\n"
     "  --vary NAME=DIST   a top-level let per case (repeatable); DIST, its\n"
     "                     values as drl text with units: uniform(LO, HI),\n"
     "                     normal(MEAN, SD), lognormal(MEDIAN, FACTOR),\n"
     "                     choice(A, B, ...), or a grid LO..HI:STEPS\n"
     "  --cases N          draws (per grid point with a grid; default 100,\n"
     "                     1 when every --vary is a grid)\n"
     "  --seed S           the draws' seed (default 1); a case's values\n"
     "                     depend on S and its number only\n"
     "  --outcome NAME=EXPR  a column: EXPR evaluated after the case ran\n"
     "                     (cost=robust.cost, peak=peak(sec7_4.prot))\n"
     "  --set NAME=VALUE   a fixed override, as for drl run\n"
     "  --jobs N           cases at once, one interpreter each (default\n"
     "                     $DRL_JOBS, else every CPU; the same CSV for any N)\n"
     "  --shard K/N        only the K-th of N slices of the cases, into\n"
     "                     DIR/NAME.shard-K-of-N.csv for drl merge\n"
     "  --out DIR          where the CSV goes (default .; made if missing)\n"
     "  --name N           the CSV's name (default sweep)\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 every case ran (a failed assert is a result), 64 usage,\n"
     "65 the script fails its check, or a case failed (each named on stderr\n"
     "with its values; every case still ran and is in the CSV), 66 FILE\n"
     "cannot be read, 74 DIR cannot be written, 130 interrupted (nothing\n"
     "written)\n",
     sweep_opts},
    {"merge",
     "usage: drl merge SHARD.csv... [--out DIR] [--name N]\n"
     "the shards of one drl sweep --shard K/N into DIR/NAME.csv and its\n"
     "summary, exactly as the unsharded sweep writes them\n"
     "\n"
     "  --out DIR          where the CSV goes (default .; made if missing)\n"
     "  --name N           the CSV's name (default: the sweep's --name)\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 usage, 65 a shard missing, given twice, partial\n"
     "or of another sweep (nothing written), or a case failed, 66 a file\n"
     "cannot be read, 74 DIR cannot be written\n",
     merge_opts},
    {"plot",
     "usage: drl plot FILE... [--y SIGNALS] [--x depth|time] [--strata S]\n"
     "       [--format F] [--dpi N] [--key K] [--name N] [--title T] [--out DIR]\n"
     "a figure of the runs of .csv logs or .drl scripts, through gnuplot; a log\n"
     "indexed by depth (no t column) is drawn by depth, down the page\n"
     "\n"
     "  --y SIGNALS        comma-separated signals (default feed,prot,rn; a depth\n"
     "                     log: its rop, feed or wob, rpm, prot or torque)\n"
     "  --x depth|time     the x axis (default depth)\n"
     "  --strata S         a log's layers: stdlib name, table FILE or FILE.drl[:NAME]\n"
     "  --format F         svg (default), png, pdf, eps, several with commas\n"
     "                     (svg,pdf), or both (svg,png)\n"
     "  --dpi N            a PNG's resolution (default 100: 900 pixels wide)\n"
     "  --key K            the legend: above (default), right, best, none\n"
     "  --name N           the figure's file name (default drl_plot)\n"
     "  --title T          the figure's title\n"
     "  --out DIR          where the figure goes (made if missing)\n"
     "  -h, --help         this text\n"
     "\n" EXITS_SCRIPT,
     plot_opts},
    {"report",
     "usage: drl report FILE... [--title T] [--name N] [--strata S] [--out DIR]\n"
     "one self-contained HTML page of the runs of .csv logs or .drl scripts\n"
     "\n"
     "  --title T          the page's title\n"
     "  --name N           the page's file name (default drl_report)\n"
     "  --strata S         a log's layers: stdlib name, table FILE or FILE.drl[:NAME]\n"
     "  --out DIR          where the page goes (made if missing)\n"
     "  -h, --help         this text\n"
     "\n" EXITS_SCRIPT,
     report_opts},
    {"plc",
     "usage: drl plc [FILE.drl --model NAME] [--proto P] [--port N] [--enip-port N]\n"
     "       [--bind ADDR] [--speed X] [--duration S] [--fault F]...\n"
     "a virtual drill behind a Modbus TCP server, an EtherNet/IP one or both;\n"
     "see drl(1) for the register map, docs/enip.md for the tags and files.\n"
     "Without FILE the P&H 120A on the Table 10 bench; with it the model NAME\n"
     "the script declares (its drill, strata, from, set and effects: the\n"
     "sensors read what its sensor effects make of the truth), the script's\n"
     "declarations evaluated as drl check does (nothing simulated, no field run)\n"
     "\n"
     "  --model NAME       the model of FILE to serve\n"
     "  --proto P          modbus (default), enip or both\n"
     "  --port N           the Modbus TCP port (default 1502)\n"
     "  --enip-port N      the EtherNet/IP port (default 44818)\n"
     "  --bind ADDR        the address (default 127.0.0.1)\n"
     "  --speed X          simulated seconds per real second (default 1)\n"
     "  --duration S       stop after S simulated seconds\n"
     "  --fault F          KIND:SIGNAL@T (nan|range|freeze; see drl(1)) or garbage@T\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 stopped (SIGINT, SIGTERM or --duration), 64 usage (no such\n"
     "model too), 65 a script error, 66 FILE not found, 74 the port cannot be\n"
     "bound\n",
     plc_opts_},
    {"demo",
     "usage: drl demo [--figures DIR]\n"
     "run the Section 7.4 scenario: each layer's tail beside the thesis, then\n"
     "the scorecard total\n"
     "\n"
     "  --figures DIR      the 7.4 figures into DIR (made if missing)\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 usage, 70 a simulation error, 74 an i/o error,\n"
     "130 interrupted\n",
     demo_opts},
    {"scenario",
     "usage: drl scenario SEC [--csv FILE] [--every N]\n"
     "run a thesis scenario, SEC 7.1, 7.2, 7.3 or 7.4, and summarise it\n"
     "\n"
     "  --csv FILE         every N-th 400 Hz step and the last to FILE (- = stdout)\n"
     "  --every N          1 to 1000000 (default 4)\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 usage, 70 a simulation error, 74 an i/o error,\n"
     "130 interrupted\n",
     scenario_opts},
    {"scorecard",
     "usage: drl scorecard\n"
     "check every published outcome (S1-S22) and the equilibrium checks\n"
     "(E72-E74); a known failure (docs/reconstruction.md) shows as 'known'\n"
     "with its reason\n"
     "\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 every claim holds but the known failures, 1 another\n"
     "claim fails or a known failure starts to hold, 70 a simulation error\n",
     help_opts},
    {"actuators",
     "usage: drl actuators\n"
     "the P&H 120A actuator models' step response against Tables 4 and 5\n"
     "\n"
     "  -h, --help         this text\n",
     help_opts},
    {"strata",
     "usage: drl strata FILE\n"
     "read a stratdata-style table (rows of depth and A1..A10) and list it\n"
     "\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 usage, 65 a bad table (file:line:col), 66 FILE\n"
     "cannot be read\n",
     help_opts},
    {"repl",
     "usage: drl repl [FILE]\n"
     "the interactive prompt (also: drl with no command on a terminal);\n"
     "FILE is run into the session first; piped input runs without prompts\n"
     "and exits with the worst status it met\n"
     "\n"
     "  -h, --help         this text\n",
     help_opts},
    {"help",
     "usage: drl help [TOPIC]\n"
     "TOPIC: a command (its usage), a statement or record kind (its fields),\n"
     "or a builtin (its signature and doc); no TOPIC: every command\n"
     "\n"
     "  -h, --help         this text\n"
     "\n"
     "exit status: 0 ok, 64 no such topic\n",
     help_opts},
    {"version",
     "usage: drl version (also: drl --version, drl -V)\n"
     "the program's version\n"
     "\n"
     "  -h, --help         this text\n",
     help_opts},
};
enum { NCMDS = sizeof cmds / sizeof cmds[0] };

const cli_cmd *cli_cmd_at(int i)
{
    return i >= 0 && i < NCMDS ? &cmds[i] : NULL;
}

const cli_cmd *cli_cmd_find(const char *name)
{
    for (int i = 0; i < NCMDS; i++)
        if (!strcmp(cmds[i].name, name)) return &cmds[i];
    return NULL;
}

int cli_jobs(const char *cmd, const char *what, const char *arg, int *jobs)
{
    char *end;
    errno = 0;
    long n = strtol(arg, &end, 10);
    if (end == arg || *end || errno || n < 1 || n > DRL_PAR_MAX) {
        fprintf(stderr, "drl: %s: %s expects a count of threads from 1 to %d, "
                "got '%s'\n", cmd, what, DRL_PAR_MAX, arg);
        return 64;
    }
    *jobs = (int)n;
    return 0;
}

int cli_jobs_default(const char *cmd, int *jobs)
{
    const char *e = getenv("DRL_JOBS");
    if (e && *e) return cli_jobs(cmd, "DRL_JOBS", e, jobs);
    *jobs = drl_par_cpus();
    return 0;
}

/* "--out DIR" is the entry of "--out" */
static int opt_is(const char *entry, const char *opt)
{
    size_t l = strcspn(entry, " ");
    return strlen(opt) == l && !strncmp(entry, opt, l);
}

const char *cli_opt_find(const cli_cmd *c, const char *opt)
{
    for (int i = 0; c->opts[i]; i++)
        if (opt_is(c->opts[i], opt)) return c->opts[i];
    return NULL;
}

int cli_wants_help(const cli_cmd *c, int argc, char **argv)
{
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) return 1;
        const char *e = cli_opt_find(c, argv[i]);
        if (e && strchr(e, ' ')) i++; /* its value, whatever it reads */
    }
    return 0;
}

int cli_bad_option(const cli_cmd *c, const char *opt)
{
    const char *e = cli_opt_find(c, opt);
    if (e && strchr(e, ' ')) {
        fprintf(stderr, "drl: %s: %s expects a value (%s %s)\n", c->name, opt,
                opt, strchr(e, ' ') + 1);
        return 64;
    }
    const char *names[32];
    char buf[32][24];
    int n = 0;
    for (int i = 0; c->opts[i] && n < 32; i++) {
        size_t l = strcspn(c->opts[i], " ");
        if (l >= sizeof buf[0]) l = sizeof buf[0] - 1;
        memcpy(buf[n], c->opts[i], l);
        buf[n][l] = 0;
        names[n] = buf[n];
        n++;
    }
    const char *near = cli_nearest(opt, names, n);
    fprintf(stderr, "drl: %s: unknown option '%s'", c->name, opt);
    if (near) fprintf(stderr, "; did you mean '%s'?", near);
    else fprintf(stderr, " ('drl %s --help' lists them)", c->name);
    fputc('\n', stderr);
    return 64;
}

const char *cli_nearest(const char *w, const char *const *cands, int n)
{
    if (w[0] != '-') return drl_lang_nearest(w, cands, n);
    /* an option's dashes are no part of a slip: '--outt' is 'outt' one
     * edit from 'out' */
    const char *bare[64] = {0};
    if (n > 64) n = 64;
    for (int i = 0; i < n; i++)
        bare[i] = cands[i] ? cands[i] + strspn(cands[i], "-") : NULL;
    const char *near = drl_lang_nearest(w + strspn(w, "-"), bare, n);
    for (int i = 0; near && i < n; i++)
        if (bare[i] == near) return cands[i];
    return NULL;
}

int cli_mkdir_p(const char *dir, char *buf, size_t n, const char **where)
{
    *where = dir;
    if (snprintf(buf, n, "%s", dir) >= (int)n) {
        errno = ENAMETOOLONG;
        return -1;
    }
    *where = buf;
    size_t l = strlen(buf);
    for (size_t i = 1; i <= l; i++) {
        if (buf[i] != '/' && buf[i] != 0) continue;
        char c = buf[i];
        buf[i] = 0;
        struct stat st;
        if (mkdir(buf, 0777) != 0) {
            int e = errno;
            if (stat(buf, &st) != 0) {
                errno = e;
                return -1;
            }
            if (!S_ISDIR(st.st_mode)) {
                errno = ENOTDIR;
                return -1;
            }
        }
        buf[i] = c;
        if (!c) break;
        while (buf[i + 1] == '/') i++;
    }
    return 0;
}

int cli_out_dir_ready(const char *cmd, const char *opt, const char *dir)
{
    char buf[PATH_MAX];
    const char *where;
    if (cli_mkdir_p(dir, buf, sizeof buf, &where) != 0) {
        if (errno == ENOTDIR && strcmp(where, dir))
            fprintf(stderr, "drl: %s: %s %s: cannot make it: '%s' is not a "
                    "folder\n", cmd, opt, dir, where);
        else if (errno == ENOTDIR)
            fprintf(stderr, "drl: %s: %s %s: it is a file, not a folder\n", cmd,
                    opt, dir);
        else
            fprintf(stderr, "drl: %s: %s %s: cannot make '%s': %s\n", cmd, opt,
                    dir, where, strerror(errno));
        return 74;
    }
    if (access(dir, W_OK | X_OK) != 0) {
        fprintf(stderr, "drl: %s: %s %s: cannot write in it: %s\n", cmd, opt,
                dir, strerror(errno));
        return 74;
    }
    return 0;
}

static int rm_one(const char *p, const struct stat *sb, int flag, struct FTW *f)
{
    (void)sb;
    (void)flag;
    (void)f;
    remove(p);
    return 0;
}

void cli_rm_tree(const char *dir)
{
    nftw(dir, rm_one, 16, FTW_DEPTH | FTW_PHYS);
}
