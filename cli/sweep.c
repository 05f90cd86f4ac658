/* sweep.c - drl sweep: a script once per case, its top-level lets drawn
 * from distributions or walked over grids, the cases over threads (one
 * drl_script each) and over shards; drl merge: shards into the result the
 * unsharded run writes, byte for byte.
 *
 * A case's values come from (seed, case, vary) alone, never from the
 * threads or the shard that ran it, and every reduction runs over the full
 * array of cases in case order: the same numbers for any --jobs or
 * --shard split. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lang.h"
#include "mpi.h"
#include "par/drl_par.h"
#include "sha256.h"
#include "sweep.h"
#include "tune/drl_tune.h"
#include "usage.h"

enum { SW_USAGE = 64, SW_DATA = 65, SW_NOINPUT = 66, SW_SOFTWARE = 70,
       SW_IO = 74, SW_STOP = 130 };
#define SW_MAXVARY 16
#define SW_MAXOUT 16
#define SW_MAXAS 32     /* distinct asserts (file, line) a case reports */
#define SW_MAXCASES 100000
#define SW_MAXCHOICE 32

typedef enum { K_UNIFORM, K_NORMAL, K_LOGNORMAL, K_CHOICE, K_GRID } vkind;

typedef struct {
    char name[64];
    const char *text;   /* DIST as written */
    vkind k;
    double a, b;        /* uniform lo, hi; normal mean, sd; lognormal
                           median, factor; grid lo, hi (in unit) */
    int steps;          /* grid */
    char unit[32];
    int nchoice;
    char *choice[SW_MAXCHOICE]; /* source texts */
    char buf[512];      /* choice's texts live here */
} vary;

typedef struct {
    const char *file;
    char sha[65];
    const char *name;
    unsigned long long seed;
    int repeats;        /* --cases: draws per grid point */
    int ncases;         /* grid points x repeats */
    vary v[SW_MAXVARY];
    int nv;
    const char *oname[SW_MAXOUT], *oexpr[SW_MAXOUT];
    int nout;
    const char *sname[DRL_SET_MAX], *sval[DRL_SET_MAX];
    int nset;
    const char *stdlib;
} spec;

typedef struct {
    int status;                 /* drl_script_status; 0 and 1: it ran */
    char err[320];
    double out[SW_MAXOUT];
    char unit[SW_MAXOUT][24];
    int nas;
    char as[SW_MAXAS][48];      /* "assert@LINE", "assert@FILE:LINE" */
    signed char held[SW_MAXAS];
} sw_case;

/* Ctrl-C or SIGTERM: sw_stop stops the run under way in a case (the
 * language clears it once it has, as a script goes on after an
 * interrupted tune); sw_stopped stays, and stops the sweep */
static volatile sig_atomic_t sw_stop, sw_stopped;
static void on_stop(int sig)
{
    (void)sig;
    sw_stop = 1;
    sw_stopped = 1;
}

/* a bounded copy, cut when it must be */
static void scopy(char *dst, size_t n, const char *src)
{
    size_t l = strlen(src);
    if (l >= n) l = n - 1;
    memcpy(dst, src, l);
    dst[l] = 0;
}

static int ran(const sw_case *c) { return c->status == 0 || c->status == 1; }

/* ------------------------------------------------ parsing the options */

static int is_name(const char *s, size_t n)
{
    if (!n || !(isalpha((unsigned char)s[0]) || s[0] == '_')) return 0;
    for (size_t i = 1; i < n; i++)
        if (!(isalnum((unsigned char)s[i]) || s[i] == '_')) return 0;
    return 1;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    size_t l = strlen(s);
    while (l && isspace((unsigned char)s[l - 1])) s[--l] = 0;
    return s;
}

/* splits s (changed in place) at the commas outside brackets and quotes */
static int split_args(char *s, char **out, int max)
{
    int n = 0, depth = 0, q = 0;
    char *start = s;
    for (char *p = s;; p++) {
        if (!*p || (*p == ',' && !depth && !q)) {
            if (n == max) return -1;
            int end = !*p;
            *p = 0;
            out[n++] = trim(start);
            if (end) break;
            start = p + 1;
        } else if (*p == '"') q = !q;
        else if (!q && (*p == '(' || *p == '[' || *p == '{')) depth++;
        else if (!q && (*p == ')' || *p == ']' || *p == '}')) depth--;
    }
    return n;
}

/* a number with its unit, as drl source text ("80 rpm", "2 * 3 psi"):
 * the value in the unit the language shows, and that unit */
static int eval_num(const char *what, const char *text, double *x, char *unit,
                    size_t ul, char *err, size_t el)
{
    drl_script *s = drl_script_new_std(NULL);
    if (!s) {
        snprintf(err, el, "out of memory");
        return -1;
    }
    drl_script_run_text(s, what, "");
    int rc = drl_script_eval(s, what, text, x, unit, ul, err, el);
    drl_script_free(s);
    if (!rc && !strcmp(unit, "bool")) {
        snprintf(err, el, "%s: '%s' is true/false, not a number", what, text);
        rc = -1;
    }
    if (!rc && !isfinite(*x)) {
        snprintf(err, el, "%s: '%s' is not finite", what, text);
        rc = -1;
    }
    return rc;
}

#define VARY_GRAMMAR \
    "uniform(LO, HI), normal(MEAN, SD), lognormal(MEDIAN, FACTOR), " \
    "choice(A, B, ...) or a grid LO..HI:STEPS"

/* NAME=DIST into v; -1 with the message in err */
static int parse_vary(const char *arg, vary *v, char *err, size_t el)
{
    memset(v, 0, sizeof *v);
    const char *eq = strchr(arg, '=');
    /* NAME, or STATEMENT.FIELD as --set takes it */
    const char *dot = eq ? memchr(arg, '.', (size_t)(eq - arg)) : NULL;
    int nm_ok = eq && (dot ? is_name(arg, (size_t)(dot - arg)) &&
                                 is_name(dot + 1, (size_t)(eq - dot - 1))
                           : is_name(arg, (size_t)(eq - arg)));
    if (!nm_ok || eq - arg >= (int)sizeof v->name) {
        snprintf(err, el, "--vary %s: expected NAME=DIST, NAME a top-level "
                 "let (or STATEMENT.FIELD) and DIST one of " VARY_GRAMMAR, arg);
        return -1;
    }
    memcpy(v->name, arg, (size_t)(eq - arg));
    v->text = eq + 1;
    if (strlen(v->text) >= sizeof v->buf) {
        snprintf(err, el, "--vary %s: DIST is longer than %zu characters",
                 v->name, sizeof v->buf - 1);
        return -1;
    }
    snprintf(v->buf, sizeof v->buf, "%s", v->text);
    char *d = trim(v->buf);
    char what[96];
    snprintf(what, sizeof what, "--vary %s", v->name);
    static const char *const fns[] = {"uniform", "normal", "lognormal", "choice"};
    size_t fl = strcspn(d, "( \t");
    char *open = strchr(d, '(');
    for (int f = 0; f < 4; f++) {
        if (strlen(fns[f]) != fl || strncmp(d, fns[f], fl) || !open) continue;
        size_t l = strlen(d);
        if (d[l - 1] != ')') {
            snprintf(err, el, "%s: '%s' lacks its closing ')'", what, v->text);
            return -1;
        }
        d[l - 1] = 0;
        char *args[SW_MAXCHOICE + 1];
        int n = split_args(open + 1, args, SW_MAXCHOICE + 1);
        if (n == 1 && !*args[0]) n = 0;
        v->k = (vkind)f;
        if (f == K_CHOICE) {
            if (n < 1 || n > SW_MAXCHOICE) {
                snprintf(err, el, "%s: choice takes 1 to %d values, got %d",
                         what, SW_MAXCHOICE, n < 0 ? SW_MAXCHOICE + 1 : n);
                return -1;
            }
            for (int i = 0; i < n; i++) {
                if (!*args[i]) {
                    snprintf(err, el, "%s: choice's value %d is empty", what, i + 1);
                    return -1;
                }
                v->choice[i] = args[i];
            }
            v->nchoice = n;
            return 0;
        }
        static const char *const sig[] = {"uniform(LO, HI)", "normal(MEAN, SD)",
                                          "lognormal(MEDIAN, FACTOR)"};
        if (n != 2) {
            snprintf(err, el, "%s: %s takes 2 values, got %d", what, sig[f],
                     n < 0 ? SW_MAXCHOICE + 1 : n);
            return -1;
        }
        char ua[32], ub[32];
        if (eval_num(what, args[0], &v->a, ua, sizeof ua, err, el) ||
            eval_num(what, args[1], &v->b, ub, sizeof ub, err, el))
            return -1;
        snprintf(v->unit, sizeof v->unit, "%s", ua);
        if (f == K_LOGNORMAL) {
            if (*ub || v->b < 1) {
                snprintf(err, el, "%s: lognormal's FACTOR is a plain number >= 1 "
                         "(the spread: MEDIAN*FACTOR is one SD up), got '%s'",
                         what, args[1]);
                return -1;
            }
            if (v->a <= 0) {
                snprintf(err, el, "%s: lognormal's MEDIAN must be above 0, got '%s'",
                         what, args[0]);
                return -1;
            }
            return 0;
        }
        if (strcmp(ua, ub)) {
            snprintf(err, el, "%s: %s's two values differ in unit: '%s' is %s, "
                     "'%s' is %s", what, sig[f], args[0], *ua ? ua : "a plain number",
                     args[1], *ub ? ub : "a plain number");
            return -1;
        }
        if (f == K_UNIFORM && !(v->a < v->b)) {
            snprintf(err, el, "%s: uniform(LO, HI) needs LO < HI", what);
            return -1;
        }
        if (f == K_NORMAL && v->b < 0) {
            snprintf(err, el, "%s: normal's SD must not be negative", what);
            return -1;
        }
        return 0;
    }
    /* LO..HI:STEPS */
    char *colon = strrchr(d, ':'), *dots = strstr(d, "..");
    if (!colon || !dots || dots > colon) {
        snprintf(err, el, "%s: '%s' is not a distribution; expected "
                 VARY_GRAMMAR, what, v->text);
        return -1;
    }
    *colon = 0;
    *dots = 0;
    char *end;
    long steps = strtol(trim(colon + 1), &end, 10);
    if (end == colon + 1 || *trim(end) || steps < 2 || steps > SW_MAXCASES) {
        snprintf(err, el, "%s: a grid LO..HI:STEPS takes STEPS from 2 to %d, "
                 "got '%s'", what, SW_MAXCASES, trim(colon + 1));
        return -1;
    }
    v->k = K_GRID;
    v->steps = (int)steps;
    char ub[32];
    if (eval_num(what, trim(d), &v->a, v->unit, sizeof v->unit, err, el) ||
        eval_num(what, trim(dots + 2), &v->b, ub, sizeof ub, err, el))
        return -1;
    if (strcmp(v->unit, ub)) {
        snprintf(err, el, "%s: the grid's ends differ in unit (%s, %s)", what,
                 *v->unit ? v->unit : "a plain number", *ub ? ub : "a plain number");
        return -1;
    }
    return 0;
}

static int parse_count(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long n = strtol(s, &end, 10);
    if (errno || end == s || *end || n < lo || n > hi) return -1;
    *out = n;
    return 0;
}

/* the cases: the grid's points times --cases draws at each */
static int spec_cases(spec *sp, int repeats_given, char *err, size_t el)
{
    long g = 1;
    int random = 0;
    for (int j = 0; j < sp->nv; j++) {
        if (sp->v[j].k == K_GRID) g *= sp->v[j].steps;
        else random = 1;
        if (g > SW_MAXCASES) break;
    }
    if (!repeats_given) sp->repeats = random ? 100 : 1;
    if (g * sp->repeats > SW_MAXCASES) {
        snprintf(err, el, "--cases: %ld cases (grid points x --cases) is more "
                 "than %d", g * sp->repeats, SW_MAXCASES);
        return -1;
    }
    sp->ncases = (int)(g * sp->repeats);
    return 0;
}

/* ------------------------------------------------ a case's values */

static double normal01(unsigned long long *st)
{
    double u1 = 1.0 - drl_uniform(st), u2 = drl_uniform(st);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* vary j of case c (0-based): its source text for --set (src) and its
 * CSV cell (cell) */
static void case_value(const spec *sp, int c, int j, char *src, size_t sl,
                       char *cell, size_t cl)
{
    const vary *v = &sp->v[j];
    /* a stream of its own per (seed, case, vary), nothing else moves it:
     * its start a hash of the three (splitmix64's output, not its state,
     * which only steps by a constant: neighbouring cases' streams would
     * be one another's, shifted) */
    unsigned long long st = sp->seed;
    st = drl_splitmix64(&st) ^ (unsigned long long)c;
    st = drl_splitmix64(&st) ^ (unsigned long long)j;
    st = drl_splitmix64(&st);
    double x = 0;
    switch (v->k) {
    case K_UNIFORM: x = v->a + (v->b - v->a) * drl_uniform(&st); break;
    case K_NORMAL: x = v->a + v->b * normal01(&st); break;
    case K_LOGNORMAL: x = v->a * pow(v->b, normal01(&st)); break;
    case K_CHOICE: {
        int i = (int)(drl_uniform(&st) * v->nchoice);
        if (i >= v->nchoice) i = v->nchoice - 1;
        snprintf(src, sl, "%s", v->choice[i]);
        snprintf(cell, cl, "%s", v->choice[i]);
        return;
    }
    case K_GRID: {
        /* the first grid varies slowest */
        int g = c / sp->repeats, idx = 0;
        for (int k = sp->nv - 1; k >= 0; k--) {
            if (sp->v[k].k != K_GRID) continue;
            if (k == j) idx = g % sp->v[k].steps;
            g /= sp->v[k].steps;
        }
        x = v->a + (v->b - v->a) * idx / (v->steps - 1);
        break;
    }
    }
    snprintf(src, sl, "%.17g%s%s", x, *v->unit ? " " : "", v->unit);
    snprintf(cell, cl, "%.12g", x);
}

/* "k=1.5 psi, m=3" for messages */
static void case_label(const spec *sp, int c, char *buf, size_t n)
{
    size_t k = 0;
    buf[0] = 0;
    for (int j = 0; j < sp->nv && k < n; j++) {
        char src[128], cell[128];
        case_value(sp, c, j, src, sizeof src, cell, sizeof cell);
        const char *u = sp->v[j].k == K_CHOICE ? "" : sp->v[j].unit;
        k += (size_t)snprintf(buf + k, n - k, "%s%s=%s%s%s", j ? ", " : "",
                              sp->v[j].name, cell, *u ? " " : "", u);
    }
}

/* ------------------------------------------------ running a case */

typedef struct {
    const spec *sp;
    int lo;   /* the first case of this map */
} run_ctx;

static void one_line(char *s)
{
    for (; *s; s++)
        if (*s == '\n' || *s == '\r' || *s == '\t') *s = ' ';
}

static void first_error(const drl_script *s, char *buf, size_t n)
{
    snprintf(buf, n, "the script failed");
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        const drl_diag *d = drl_script_diag(s, i);
        if (!strncmp(d->msg, "assert", 6)) continue;
        char b[1024];
        drl_diag_format(d, b, sizeof b);
        b[strcspn(b, "\n")] = 0;
        scopy(buf, n, b);
        return;
    }
}

static const char *base_name(const char *p)
{
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

/* every case is the same script at once: none may command a drill */
static const char no_field_sweep[] = "in a sweep: every case would command "
    "the drill at once, and a drill takes one commander; run it alone";

static void set_case_opts(const spec *sp, int c, drl_script_opts *o,
                          char (*src)[160])
{
    memset(o, 0, sizeof *o);
    o->stdlib_dir = sp->stdlib;
    o->no_field = no_field_sweep;
    for (int i = 0; i < sp->nset; i++) {
        o->set_name[o->nset] = sp->sname[i];
        o->set_value[o->nset++] = sp->sval[i];
    }
    for (int j = 0; j < sp->nv; j++) {
        char cell[128];
        case_value(sp, c, j, src[j], 160, cell, sizeof cell);
        o->set_name[o->nset] = sp->v[j].name;
        o->set_value[o->nset++] = src[j];
    }
}

/* a case's scratch folder, $TMPDIR/drl-case-XXXXXX; NULL with errno */
static const char *case_scratch(char *buf, size_t n)
{
    const char *tmp = getenv("TMPDIR");
    if (!tmp || !*tmp) tmp = "/tmp";
    if (snprintf(buf, n, "%s/drl-case-XXXXXX", tmp) >= (int)n) {
        errno = ENAMETOOLONG;
        return NULL;
    }
    return mkdtemp(buf);
}

static drl_status run_case(void *ctx, int item, int worker, void *out,
                           drl_err *err)
{
    (void)worker;
    (void)err;
    const run_ctx *rc = ctx;
    const spec *sp = rc->sp;
    int c = rc->lo + item;
    sw_case *r = out;
    drl_script_opts o;
    char src[SW_MAXVARY][160];
    set_case_opts(sp, c, &o, src);
    o.interrupt = &sw_stop;
    /* no threads inside a case: the sweep already keeps every thread
     * busy with cases, a pool in each would only oversubscribe the CPUs,
     * and a case's numbers are the same either way */
    o.par = NULL;
    /* what a case writes itself (a data statement's write:, a figure)
     * goes to a scratch folder of its own, removed after it: beside the
     * script every case would write the same file at once */
    char scratch[PATH_MAX];
    if (!case_scratch(scratch, sizeof scratch))
        return drl_err_set(err, DRL_EIO, "case %d: no scratch folder: %s", c + 1,
                           strerror(errno));
    o.out_dir = scratch;
    o.no_logs = 1;
    drl_script *s = drl_script_new(&o);
    if (!s) {
        cli_rm_tree(scratch);
        return DRL_ENOMEM;
    }
    drl_script_status st = drl_script_run_file(s, sp->file);
    r->status = (int)st;
    if (st == DRL_SCRIPT_STOPPED || sw_stopped) {
        drl_script_free(s);
        cli_rm_tree(scratch);
        return DRL_ESTOP;
    }
    if (!ran(r)) {
        first_error(s, r->err, sizeof r->err);
    } else {
        for (int j = 0; j < sp->nout && ran(r); j++) {
            char what[96];
            snprintf(what, sizeof what, "--outcome %s", sp->oname[j]);
            if (drl_script_eval(s, what, sp->oexpr[j], &r->out[j], r->unit[j],
                                sizeof r->unit[j], r->err, sizeof r->err))
                r->status = SW_DATA;
        }
        /* one column an assert (file, line); in a loop, held when every
         * pass held */
        for (int i = 0; i < drl_script_nasserts(s) && ran(r); i++) {
            const char *f;
            int line, held;
            drl_script_assert(s, i, &f, &line, &held);
            char nm[48];
            if (!strcmp(f, sp->file)) snprintf(nm, sizeof nm, "assert@%d", line);
            else snprintf(nm, sizeof nm, "assert@%s:%d", base_name(f), line);
            int k = 0;
            while (k < r->nas && strcmp(r->as[k], nm)) k++;
            if (k == r->nas) {
                if (r->nas == SW_MAXAS) {
                    r->status = SW_DATA;
                    snprintf(r->err, sizeof r->err, "more than %d asserts: "
                             "a sweep reports at most that many", SW_MAXAS);
                    break;
                }
                scopy(r->as[r->nas], sizeof r->as[0], nm);
                r->held[r->nas++] = (signed char)held;
            } else if (!held)
                r->held[k] = 0;
        }
    }
    one_line(r->err);
    drl_script_free(s);
    cli_rm_tree(scratch);
    return DRL_OK;
}

/* on a terminal: how many cases are done (under the map's lock) */
static void tick(void *ctx, int done, int total)
{
    int step = total / 100 > 1 ? total / 100 : 1; /* a line a percent */
    if (done % step && done != total) return;
    fprintf(stderr, "\r%s: %d of %d done", (const char *)ctx, done, total);
    if (done == total) fputs("\r\033[K", stderr);
    fflush(stderr);
}

/* the items (a sweep's cases, a batch's logs) over par's threads and
 * ranks, Ctrl-C and SIGTERM stopping them (sw_stopped), a line of
 * progress on a terminal (what: "sweep: cases") */
static drl_status map_stoppable(const drl_par *par0, int n, size_t rec,
                                drl_par_fn fn, void *ctx, void *out,
                                const char *what, drl_err *e)
{
    struct sigaction sa, oi, ot;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigaction(SIGINT, &sa, &oi);
    sigaction(SIGTERM, &sa, &ot);
    drl_par par = *par0;
    par.stop = &sw_stopped;
    int tty = isatty(2);
    drl_status st = drl_par_map(&par, n, rec, fn, ctx, out, tty ? tick : NULL,
                                (void *)what, e);
    if (tty && st) fputs("\r\033[K", stderr);
    sigaction(SIGINT, &oi, NULL);
    sigaction(SIGTERM, &ot, NULL);
    return st;
}

/* ------------------------------------------------ CSV */

static void csv_cell(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* one CSV line into cells (quotes undone, in place); their count */
static int csv_split(char *line, char **cells, int max)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n == max) return -1;
        char *w = p;
        cells[n++] = w;
        if (*p == '"') {
            p++;
            for (;;) {
                if (!*p) return -1;
                if (*p == '"' && p[1] == '"') { *w++ = '"'; p += 2; continue; }
                if (*p == '"') { p++; break; }
                *w++ = *p++;
            }
            if (*p && *p != ',') return -1;
        } else {
            while (*p && *p != ',') *w++ = *p++;
        }
        int end = !*p;
        *w = 0;
        if (end) return n;
        p++;
    }
}

/* assert columns: the main script's by line, then other files' by name */
static int as_cmp(const void *a, const void *b)
{
    const char *x = *(const char *const *)a, *y = *(const char *const *)b;
    const char *cx = strchr(x, ':'), *cy = strchr(y, ':');
    if (!cx != !cy) return cx ? 1 : -1;
    size_t lx = cx ? (size_t)(cx - x) : 0, ly = cy ? (size_t)(cy - y) : 0;
    if (cx) {
        int d = strncmp(x, y, lx < ly ? lx : ly);
        if (d || lx != ly) return d ? d : (lx < ly ? -1 : 1);
    }
    long nx = atol(cx ? cx + 1 : x + 7), ny = atol(cy ? cy + 1 : y + 7);
    return nx < ny ? -1 : nx > ny;
}

static int as_columns(const sw_case *cs, int n, const char **cols, int max)
{
    int nc = 0;
    for (int c = 0; c < n; c++)
        for (int i = 0; i < cs[c].nas; i++) {
            int k = 0;
            while (k < nc && strcmp(cols[k], cs[c].as[i])) k++;
            if (k == nc && nc < max) cols[nc++] = cs[c].as[i];
        }
    qsort(cols, (size_t)nc, sizeof *cols, as_cmp);
    return nc;
}

static int as_held(const sw_case *c, const char *col)
{
    for (int i = 0; i < c->nas; i++)
        if (!strcmp(c->as[i], col)) return c->held[i];
    return -1;
}

static void num_cell(FILE *f, double x, const char *fmt)
{
    if (isfinite(x)) fprintf(f, fmt, x);
}

/* the spec as header lines: what a merge checks every shard against */
static void spec_write(FILE *f, const spec *sp)
{
    fprintf(f, "# name: %s\n# file: %s\n# sha256: %s\n# seed: %llu\n"
            "# cases: %d\n", sp->name, sp->file, sp->sha, sp->seed, sp->repeats);
    for (int j = 0; j < sp->nv; j++)
        fprintf(f, "# vary: %s=%s\n", sp->v[j].name, sp->v[j].text);
    for (int j = 0; j < sp->nout; j++)
        fprintf(f, "# outcome: %s=%s\n", sp->oname[j], sp->oexpr[j]);
    for (int j = 0; j < sp->nset; j++)
        fprintf(f, "# set: %s=%s\n", sp->sname[j], sp->sval[j]);
}

/* a shard: its cases as they came, units and all (merge reduces) */
static void shard_write(FILE *f, const spec *sp, int k, int nk, int lo,
                        const sw_case *cs, int n)
{
    fprintf(f, "# drl sweep shard %d of %d\n", k, nk);
    spec_write(f, sp);
    const char *cols[SW_MAXAS * 4];
    int nc = as_columns(cs, n, cols, SW_MAXAS * 4);
    fputs("case,status,error", f);
    for (int j = 0; j < sp->nout; j++)
        fprintf(f, ",%s,%s_unit", sp->oname[j], sp->oname[j]);
    for (int i = 0; i < nc; i++) fprintf(f, ",%s", cols[i]);
    fputc('\n', f);
    for (int c = 0; c < n; c++) {
        const sw_case *r = &cs[c];
        fprintf(f, "%d,%d,", lo + c + 1, r->status);
        csv_cell(f, r->err);
        for (int j = 0; j < sp->nout; j++) {
            fputc(',', f);
            if (ran(r)) num_cell(f, r->out[j], "%.17g");
            fputc(',', f);
            if (ran(r)) csv_cell(f, r->unit[j]);
        }
        for (int i = 0; i < nc; i++) {
            int h = as_held(r, cols[i]);
            fputc(',', f);
            if (h >= 0) fputc('0' + h, f);
        }
        fputc('\n', f);
    }
}

/* an outcome's unit is its first case's: a case that gives another is
 * an error (it would mix apples and feet in one column) */
static void reduce_units(const spec *sp, sw_case *cs, int n, char (*unit)[24])
{
    for (int j = 0; j < sp->nout; j++) {
        int first = -1;
        unit[j][0] = 0;
        for (int c = 0; c < n; c++) {
            if (!ran(&cs[c])) continue;
            if (first < 0) {
                first = c;
                snprintf(unit[j], sizeof unit[j], "%s", cs[c].unit[j]);
            } else if (strcmp(cs[c].unit[j], unit[j])) {
                cs[c].status = SW_DATA;
                char m[1024];
                snprintf(m, sizeof m, "--outcome %s is in '%s' here, in '%s' "
                         "in case %d", sp->oname[j], cs[c].unit[j], unit[j],
                         first + 1);
                scopy(cs[c].err, sizeof cs[c].err, m);
            }
        }
    }
}

static void result_write(FILE *f, const spec *sp, const sw_case *cs, int n)
{
    const char *cols[SW_MAXAS * 4];
    int nc = as_columns(cs, n, cols, SW_MAXAS * 4);
    fputs("case", f);
    for (int j = 0; j < sp->nv; j++) fprintf(f, ",%s", sp->v[j].name);
    for (int j = 0; j < sp->nout; j++) fprintf(f, ",%s", sp->oname[j]);
    for (int i = 0; i < nc; i++) fprintf(f, ",%s", cols[i]);
    fputs(",status,error\n", f);
    for (int c = 0; c < n; c++) {
        const sw_case *r = &cs[c];
        fprintf(f, "%d", c + 1);
        for (int j = 0; j < sp->nv; j++) {
            char src[160], cell[160];
            case_value(sp, c, j, src, sizeof src, cell, sizeof cell);
            fputc(',', f);
            csv_cell(f, cell);
        }
        for (int j = 0; j < sp->nout; j++) {
            fputc(',', f);
            if (ran(r)) num_cell(f, r->out[j], "%.12g");
        }
        for (int i = 0; i < nc; i++) {
            int h = ran(r) ? as_held(r, cols[i]) : -1;
            fputc(',', f);
            if (h >= 0) fputc('0' + h, f);
        }
        fputs(ran(r) ? ",ok," : ",error,", f);
        csv_cell(f, r->err);
        fputc('\n', f);
    }
}

static int dbl_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* the p-quantile of sorted x[0..n) (linear between order statistics,
 * as numpy's default) */
static double quantile(const double *x, int n, double p)
{
    double h = (n - 1) * p;
    int i = (int)floor(h);
    if (i >= n - 1) return x[n - 1];
    return x[i] + (h - i) * (x[i + 1] - x[i]);
}

static void summary(FILE *f, const spec *sp, const sw_case *cs, int n,
                    char (*unit)[24])
{
    int nran = 0;
    for (int c = 0; c < n; c++) nran += ran(&cs[c]);
    fprintf(f, "sweep %s: %d cases of %s (seed %llu): %d ran, %d failed\n",
            sp->name, n, sp->file, sp->seed, nran, n - nran);
    double *x = malloc((size_t)(n ? n : 1) * sizeof *x);
    if (!x) return;
    if (sp->nout)
        fprintf(f, "  %-16s %6s %11s %11s %11s %11s %11s %11s %11s  %s\n",
                "outcome", "n", "mean", "sd", "min", "p5", "median", "p95",
                "max", "unit");
    for (int j = 0; j < sp->nout; j++) {
        int m = 0;
        double sum = 0;
        for (int c = 0; c < n; c++)
            if (ran(&cs[c]) && isfinite(cs[c].out[j])) {
                x[m++] = cs[c].out[j];
                sum += cs[c].out[j];
            }
        fprintf(f, "  %-16s %6d", sp->oname[j], m);
        if (!m) {
            fprintf(f, "  (no case gave a number)\n");
            continue;
        }
        qsort(x, (size_t)m, sizeof *x, dbl_cmp);
        /* the mean and the spread over the sorted values: a fixed order */
        double mean = sum / m, ss = 0;
        for (int i = 0; i < m; i++) ss += (x[i] - mean) * (x[i] - mean);
        double sd = m > 1 ? sqrt(ss / (m - 1)) : 0;
        double v[7] = {mean, sd, x[0], quantile(x, m, 0.05), quantile(x, m, 0.5),
                       quantile(x, m, 0.95), x[m - 1]};
        for (int i = 0; i < 7; i++) fprintf(f, " %11.6g", v[i]);
        fprintf(f, "  %s\n", unit[j]);
    }
    free(x);
    const char *cols[SW_MAXAS * 4];
    int nc = as_columns(cs, n, cols, SW_MAXAS * 4);
    if (nc) fprintf(f, "  %-24s %s\n", "assert", "held in");
    for (int i = 0; i < nc; i++) {
        int h = 0, m = 0;
        for (int c = 0; c < n; c++) {
            int k = ran(&cs[c]) ? as_held(&cs[c], cols[i]) : -1;
            if (k >= 0) m++, h += k;
        }
        fprintf(f, "  %-24s %d of %d cases (%.1f%%)\n", cols[i], h, m,
                m ? 100.0 * h / m : 0.0);
    }
}

/* the failed cases on stderr, by number and values; the exit status:
 * the lowest failed case's (65 a script error), 0 when every case ran */
static int report_failures(const char *cmd, const spec *sp, const sw_case *cs,
                           int lo, int n)
{
    int rc = 0, nf = 0;
    for (int c = 0; c < n; c++) {
        if (ran(&cs[c])) continue;
        char lab[512];
        case_label(sp, lo + c, lab, sizeof lab);
        if (nf++ < 20)
            fprintf(stderr, "drl: %s: case %d (%s): %s\n", cmd, lo + c + 1,
                    *lab ? lab : "no varied values", cs[c].err);
        if (!rc) rc = cs[c].status > 1 && cs[c].status < 128 ? cs[c].status : SW_DATA;
    }
    if (nf > 20) fprintf(stderr, "drl: %s: %d more cases failed (see the CSV)\n",
                         cmd, nf - 20);
    if (nf) fprintf(stderr, "drl: %s: %d of %d cases failed\n", cmd, nf, n);
    return rc;
}

/* writes path through a temporary file and a rename: a command killed
 * half-way leaves no file a merge would take for a whole one */
static int write_atomic(const char *cmd, const char *path,
                        void (*fill)(FILE *, const void *), const void *ctx)
{
    char tmp[PATH_MAX + 32];
    const char *slash = strrchr(path, '/');
    int dl = slash ? (int)(slash - path + 1) : 0;
    snprintf(tmp, sizeof tmp, "%.*s.%s.tmp.%ld", dl, path, path + dl,
             (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "drl: %s: cannot write %s: %s\n", cmd, tmp, strerror(errno));
        return SW_IO;
    }
    fill(f, ctx);
    int bad = ferror(f);
    if (fclose(f) || bad || rename(tmp, path)) {
        fprintf(stderr, "drl: %s: cannot write %s: %s\n", cmd, path, strerror(errno));
        remove(tmp);
        return SW_IO;
    }
    return 0;
}

typedef struct {
    const spec *sp;
    const sw_case *cs;
    int n, k, nk, lo;
} fill_ctx;

static void fill_result(FILE *f, const void *ctx)
{
    const fill_ctx *c = ctx;
    result_write(f, c->sp, c->cs, c->n);
}

static void fill_shard(FILE *f, const void *ctx)
{
    const fill_ctx *c = ctx;
    shard_write(f, c->sp, c->k, c->nk, c->lo, c->cs, c->n);
}

/* the unsharded result: the CSV, the summary, the failures */
static int finish(const char *cmd, const spec *sp, sw_case *cs, const char *dir)
{
    char unit[SW_MAXOUT][24];
    reduce_units(sp, cs, sp->ncases, unit);
    char path[PATH_MAX];
    snprintf(path, sizeof path, "%s/%s.csv", dir, sp->name);
    fill_ctx fc = {sp, cs, sp->ncases, 0, 0, 0};
    int rc = write_atomic(cmd, path, fill_result, &fc);
    if (rc) return rc;
    summary(stdout, sp, cs, sp->ncases, unit);
    printf("wrote %s\n", path);
    fflush(stdout);
    return report_failures(cmd, sp, cs, 0, sp->ncases);
}

static int name_ok(const char *s)
{
    if (!*s || *s == '.') return 0;
    for (; *s; s++)
        if (!(isalnum((unsigned char)*s) || *s == '_' || *s == '-' || *s == '.'))
            return 0;
    return 1;
}

/* --outcome NAME=EXPR */
static int parse_outcome(spec *sp, char *arg, char *err, size_t el)
{
    char *eq = strchr(arg, '=');
    if (!eq || !is_name(arg, (size_t)(eq - arg)) || !*trim(eq + 1)) {
        snprintf(err, el, "--outcome %s: expected NAME=EXPR (cost=robust.cost, "
                 "peak=peak(sec7_4.prot)), NAME a column name of letters, "
                 "digits and '_'", arg);
        return -1;
    }
    *eq = 0;
    for (int j = 0; j < sp->nout; j++)
        if (!strcmp(sp->oname[j], arg)) {
            snprintf(err, el, "--outcome %s: given twice", arg);
            return -1;
        }
    sp->oname[sp->nout] = arg;
    sp->oexpr[sp->nout++] = trim(eq + 1);
    return 0;
}

static int usage_err(const char *cmd, const char *msg)
{
    fprintf(stderr, "drl: %s: %s\n", cmd, msg);
    return SW_USAGE;
}

/* the check before any case runs: the script as case 1 sets it, and the
 * outcomes parse: a mistake every case would make is said once */
static int precheck(const spec *sp)
{
    drl_script_opts o;
    char src[SW_MAXVARY][160];
    set_case_opts(sp, 0, &o, src);
    o.check_only = 1;
    drl_script *s = drl_script_new(&o);
    if (!s) return SW_SOFTWARE;
    drl_script_status st = drl_script_run_file(s, sp->file);
    if (st != DRL_SCRIPT_OK && st != DRL_SCRIPT_ASSERT) {
        for (int i = 0; i < drl_script_ndiags(s); i++) {
            char b[1024];
            const drl_diag *d = drl_script_diag(s, i);
            int isv = 0;
            for (int j = 0; j < sp->nv && !d->file; j++) {
                size_t l = strlen(sp->v[j].name);
                isv |= !strncmp(d->msg, "--set ", 6) &&
                       !strncmp(d->msg + 6, sp->v[j].name, l) && d->msg[6 + l] == ':';
            }
            if (!d->file) fprintf(stderr, "drl: sweep: %s%s\n", isv ? "--vary " : "",
                                  isv ? d->msg + 6 : d->msg);
            else {
                drl_diag_format(d, b, sizeof b);
                fputs(b, stderr);
            }
        }
        char lab[512];
        case_label(sp, 0, lab, sizeof lab);
        if (*lab) fprintf(stderr, "drl: sweep: (checked with case 1's values: %s)\n", lab);
        drl_script_free(s);
        return (int)st;
    }
    /* a name the checked script does not define is a mistake every case
     * would make */
    for (int j = 0; j < sp->nout; j++) {
        double x;
        char u[32], err[400], what[96];
        snprintf(what, sizeof what, "--outcome %s", sp->oname[j]);
        if (drl_script_eval(s, what, sp->oexpr[j], &x, u, sizeof u, err, sizeof err) &&
            strstr(err, "unknown name")) {
            fprintf(stderr, "drl: sweep: %s\n", err);
            drl_script_free(s);
            return SW_DATA;
        }
    }
    drl_script_free(s);
    /* the outcomes' syntax: an expression on its own */
    for (int j = 0; j < sp->nout; j++) {
        drl_script *t = drl_script_new_std(NULL);
        if (!t) return SW_SOFTWARE;
        drl_script_run_text(t, "--outcome", "");
        double x;
        char u[32], err[400], what[96];
        snprintf(what, sizeof what, "--outcome %s", sp->oname[j]);
        int rc = drl_script_eval(t, what, sp->oexpr[j], &x, u, sizeof u, err, sizeof err);
        drl_script_free(t);
        /* an unknown name is the script's to define: only a text that is
         * no expression fails here */
        if (rc && (strstr(err, "expected") || strstr(err, "one expression") ||
                   strstr(err, "unexpected"))) {
            fprintf(stderr, "drl: sweep: %s\n", err);
            return SW_USAGE;
        }
    }
    return 0;
}

int cli_sweep(int argc, char **argv, const char *stdlib)
{
    const char *cmd = "sweep";
    const cli_cmd *cc = cli_cmd_find(cmd);
    static spec sp; /* large (the varies' buffers): not on the stack */
    memset(&sp, 0, sizeof sp);
    sp.name = "sweep";
    sp.seed = 1;
    sp.stdlib = stdlib;
    const char *dir = ".";
    int shard_k = 0, shard_n = 0, repeats_given = 0;
    drl_par par = {0};
    int rc = cli_jobs_default(cmd, &par.jobs);
    if (rc) return rc;
    char err[600];
    for (int i = 0; i < argc; i++) {
        char *a = argv[i];
        int has = i + 1 < argc;
        long n;
        if (!strcmp(a, "--vary") && has) {
            if (sp.nv == SW_MAXVARY) return usage_err(cmd, "at most 16 --vary options");
            if (parse_vary(argv[++i], &sp.v[sp.nv], err, sizeof err))
                return usage_err(cmd, err);
            for (int j = 0; j < sp.nv; j++)
                if (!strcmp(sp.v[j].name, sp.v[sp.nv].name)) {
                    snprintf(err, sizeof err, "--vary %s: given twice", sp.v[j].name);
                    return usage_err(cmd, err);
                }
            sp.nv++;
        } else if (!strcmp(a, "--cases") && has) {
            if (parse_count(argv[++i], 1, SW_MAXCASES, &n)) {
                snprintf(err, sizeof err, "--cases expects a count from 1 to %d, "
                         "got '%s'", SW_MAXCASES, argv[i]);
                return usage_err(cmd, err);
            }
            sp.repeats = (int)n;
            repeats_given = 1;
        } else if (!strcmp(a, "--seed") && has) {
            char *end;
            const char *s = argv[++i];
            errno = 0;
            sp.seed = strtoull(s, &end, 10);
            if (errno || end == s || *end || *s == '-') {
                snprintf(err, sizeof err, "--seed expects a whole number from 0 "
                         "to 2^64-1, got '%s'", s);
                return usage_err(cmd, err);
            }
        } else if (!strcmp(a, "--outcome") && has) {
            if (sp.nout == SW_MAXOUT) return usage_err(cmd, "at most 16 --outcome options");
            if (parse_outcome(&sp, argv[++i], err, sizeof err)) return usage_err(cmd, err);
        } else if (!strcmp(a, "--set") && has) {
            char *eq = strchr(argv[++i], '=');
            if (!eq || eq == argv[i]) {
                snprintf(err, sizeof err, "--set expects NAME=VALUE, got '%s'", argv[i]);
                return usage_err(cmd, err);
            }
            if (sp.nset == DRL_SET_MAX) return usage_err(cmd, "too many --set options");
            *eq = 0;
            sp.sname[sp.nset] = argv[i];
            sp.sval[sp.nset++] = eq + 1;
        } else if (!strcmp(a, "--jobs") && has) {
            if ((rc = cli_jobs(cmd, "--jobs", argv[++i], &par.jobs))) return rc;
        } else if (!strcmp(a, "--shard") && has) {
            const char *s = argv[++i];
            int k, nn, used = 0;
            if (sscanf(s, "%d/%d%n", &k, &nn, &used) != 2 || s[used] ||
                !isdigit((unsigned char)s[0]) || nn < 1 || k < 1 || k > nn ||
                nn > SW_MAXCASES) {
                snprintf(err, sizeof err, "--shard expects K/N, 1 <= K <= N (the "
                         "K-th of N slices, 1-based), got '%s'", s);
                return usage_err(cmd, err);
            }
            shard_k = k;
            shard_n = nn;
        } else if (!strcmp(a, "--out") && has) {
            dir = argv[++i];
        } else if (!strcmp(a, "--name") && has) {
            sp.name = argv[++i];
            if (!name_ok(sp.name)) {
                snprintf(err, sizeof err, "--name expects letters, digits, '.', "
                         "'_' and '-' (a file name), got '%s'", sp.name);
                return usage_err(cmd, err);
            }
        } else if (a[0] == '-' && a[1]) {
            return cli_bad_option(cc, a);
        } else if (!sp.file) {
            sp.file = a;
        } else {
            snprintf(err, sizeof err, "one FILE only, got '%s' too", a);
            return usage_err(cmd, err);
        }
    }
    if (!sp.file) return usage_err(cmd, "expected a FILE.drl");
    if (sp.nset + sp.nv > DRL_SET_MAX)
        return usage_err(cmd, "at most 32 --set and --vary options in all");
    for (int j = 0; j < sp.nv; j++)
        for (int i = 0; i < sp.nset; i++)
            if (!strcmp(sp.v[j].name, sp.sname[i])) {
                snprintf(err, sizeof err, "--vary %s and --set %s: one name, "
                         "two values", sp.v[j].name, sp.sname[i]);
                return usage_err(cmd, err);
            }
    /* one name a column */
    for (int j = 0; j < sp.nout; j++) {
        int clash = !strcmp(sp.oname[j], "case") || !strcmp(sp.oname[j], "status") ||
                    !strcmp(sp.oname[j], "error");
        for (int k = 0; k < sp.nv; k++) clash |= !strcmp(sp.oname[j], sp.v[k].name);
        if (clash) {
            snprintf(err, sizeof err, "--outcome %s: the CSV has a column of that "
                     "name already (case, status, error and each --vary)", sp.oname[j]);
            return usage_err(cmd, err);
        }
    }
    if (spec_cases(&sp, repeats_given, err, sizeof err)) return usage_err(cmd, err);
    if (shard_n > sp.ncases) {
        snprintf(err, sizeof err, "--shard %d/%d: more shards than the %d cases",
                 shard_k, shard_n, sp.ncases);
        return usage_err(cmd, err);
    }
    if (drl_sha256_file(sp.file, sp.sha)) {
        fprintf(stderr, "drl: %s: cannot read %s: %s\n", cmd, sp.file, strerror(errno));
        return SW_NOINPUT;
    }
    if ((rc = precheck(&sp))) return rc;
    if ((rc = cli_out_dir_ready(cmd, "--out", dir))) return rc;

    int lo = 0, hi = sp.ncases;
    if (shard_n) drl_par_slice(sp.ncases, shard_k - 1, shard_n, &lo, &hi);
    sw_case *cs = calloc((size_t)(hi - lo ? hi - lo : 1), sizeof *cs);
    if (!cs) return SW_SOFTWARE;
    /* under mpirun the cases are dealt to the ranks (a case writes no
     * file of its own: its record carries all it made) */
    par.net = cli_mpi_net();
    run_ctx ctx = {&sp, lo};
    drl_err e = {0};
    drl_status st = map_stoppable(&par, hi - lo, sizeof *cs, run_case, &ctx, cs,
                                  "sweep: cases", &e);
    if (st == DRL_ESTOP || sw_stopped) {
        fprintf(stderr, "drl: %s: interrupted; nothing written\n", cmd);
        free(cs);
        return SW_STOP;
    }
    if (st) {
        fprintf(stderr, "drl: %s: %s\n", cmd, e.msg);
        free(cs);
        return st == DRL_ENOMEM ? SW_SOFTWARE : SW_IO;
    }
    /* with ranks every one holds every case: rank 0 alone writes */
    if (par.net && par.net->rank != 0) {
        free(cs);
        return 0;
    }
    if (shard_n) {
        char path[PATH_MAX];
        snprintf(path, sizeof path, "%s/%s.shard-%d-of-%d.csv", dir, sp.name,
                 shard_k, shard_n);
        fill_ctx fc = {&sp, cs, hi - lo, shard_k, shard_n, lo};
        rc = write_atomic(cmd, path, fill_shard, &fc);
        if (!rc) {
            printf("sweep %s: shard %d of %d: cases %d to %d of %d; wrote %s\n",
                   sp.name, shard_k, shard_n, lo + 1, hi, sp.ncases, path);
            fflush(stdout);
            rc = report_failures(cmd, &sp, cs, lo, hi - lo);
        }
    } else
        rc = finish(cmd, &sp, cs, dir);
    free(cs);
    return rc;
}

/* ------------------------------------------------ drl merge */

typedef struct {
    const char *path;
    int k, n;
    char *spec;   /* its header lines after the first */
} shard_file;

static char *read_all(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, n = 0;
    char *b = malloc(cap);
    for (;;) {
        if (!b) break;
        if (n + 1 >= cap) {
            char *nb = realloc(b, cap *= 2);
            if (!nb) { free(b); b = NULL; break; }
            b = nb;
        }
        size_t r = fread(b + n, 1, cap - n - 1, f);
        if (!r) break;
        n += r;
    }
    int bad = ferror(f);
    fclose(f);
    if (!b || bad) { free(b); return NULL; }
    b[n] = 0;
    *len = n;
    return b;
}

static int spec_line(spec *sp, char *line, char *err, size_t el)
{
    char *v = strchr(line, ':');
    if (strncmp(line, "# ", 2) || !v) return -1;
    *v = 0;
    const char *key = line + 2;
    char *val = v + 2;
    if (!strcmp(key, "name")) sp->name = val;
    else if (!strcmp(key, "file")) sp->file = val;
    else if (!strcmp(key, "sha256")) snprintf(sp->sha, sizeof sp->sha, "%s", val);
    else if (!strcmp(key, "seed")) sp->seed = strtoull(val, NULL, 10);
    else if (!strcmp(key, "cases")) sp->repeats = atoi(val);
    else if (!strcmp(key, "vary")) {
        if (sp->nv == SW_MAXVARY || parse_vary(val, &sp->v[sp->nv], err, el)) return -1;
        sp->nv++;
    } else if (!strcmp(key, "outcome")) {
        if (sp->nout == SW_MAXOUT || parse_outcome(sp, val, err, el)) return -1;
    } else if (!strcmp(key, "set")) {
        char *eq = strchr(val, '=');
        if (!eq || sp->nset == DRL_SET_MAX) return -1;
        *eq = 0;
        sp->sname[sp->nset] = val;
        sp->sval[sp->nset++] = eq + 1;
    } else
        return -1;
    return 0;
}

static int merge_err(const char *path, const char *msg)
{
    fprintf(stderr, "drl: merge: %s: %s\n", path, msg);
    return SW_DATA;
}

int cli_merge(int argc, char **argv)
{
    const char *cmd = "merge";
    const cli_cmd *cc = cli_cmd_find(cmd);
    const char *dir = ".", *name = NULL;
    enum { MAXF = 4096 };
    static shard_file fs[MAXF];
    static char *texts[MAXF + 1];
    size_t spec_len0 = 0;
    int nf = 0, rc = 0;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--out") && i + 1 < argc) dir = argv[++i];
        else if (!strcmp(a, "--name") && i + 1 < argc) {
            name = argv[++i];
            if (!name_ok(name))
                return usage_err(cmd, "--name expects letters, digits, '.', '_' "
                                 "and '-' (a file name)");
        } else if (a[0] == '-' && a[1]) return cli_bad_option(cc, a);
        else if (nf == MAXF) return usage_err(cmd, "at most 4096 shard files");
        else fs[nf++].path = a;
    }
    if (!nf) return usage_err(cmd, "expected the shard files (NAME.shard-K-of-N.csv)");
    static spec sp;
    memset(&sp, 0, sizeof sp);
    char err[600];
    sw_case *cs = NULL;
    int *have = NULL;
    for (int i = 0; i < nf && !rc; i++) {
        size_t len;
        char *t = texts[i] = read_all(fs[i].path, &len);
        if (!t) {
            fprintf(stderr, "drl: merge: cannot read %s: %s\n", fs[i].path,
                    strerror(errno));
            rc = SW_NOINPUT;
            break;
        }
        int used = 0;
        if (sscanf(t, "# drl sweep shard %d of %d\n%n", &fs[i].k, &fs[i].n, &used) != 2 ||
            !used || fs[i].k < 1 || fs[i].k > fs[i].n) {
            rc = merge_err(fs[i].path, "not a shard of drl sweep --shard (its "
                           "first line is not '# drl sweep shard K of N')");
            break;
        }
        char *p = t + used, *body = p;
        while (!strncmp(body, "# ", 2)) body += strcspn(body, "\n") + (body[strcspn(body, "\n")] != 0);
        size_t sl = (size_t)(body - p);
        if (i == 0) {
            spec_len0 = sl;
            /* the spec, parsed from a copy (parsing cuts the lines) */
            char *cp = malloc(sl + 1);
            if (!cp) { rc = SW_SOFTWARE; break; }
            memcpy(cp, p, sl);
            cp[sl] = 0;
            texts[nf] = cp; /* freed with the texts */
            for (char *ln = cp; *ln;) {
                char *e = ln + strcspn(ln, "\n");
                int end = !*e;
                *e = 0;
                err[0] = 0;
                if (spec_line(&sp, ln, err, sizeof err)) {
                    snprintf(err + strlen(err), sizeof err - strlen(err),
                             "%sa bad header line", *err ? ": " : "");
                    rc = merge_err(fs[0].path, err);
                    break;
                }
                if (end) break;
                ln = e + 1;
            }
            if (rc) break;
            if (!sp.file || !sp.repeats || spec_cases(&sp, 1, err, sizeof err)) {
                rc = merge_err(fs[0].path, "its header lacks the sweep's spec");
                break;
            }
            cs = calloc((size_t)sp.ncases, sizeof *cs);
            have = calloc((size_t)sp.ncases, sizeof *have);
            if (!cs || !have) { rc = SW_SOFTWARE; break; }
        } else {
            if (fs[i].n != fs[0].n || sl != spec_len0 || memcmp(p, fs[0].spec, sl)) {
                snprintf(err, sizeof err, "belongs to another sweep than %s (its "
                         "spec or shard count differs: %d shards, not %d)",
                         fs[0].path, fs[i].n, fs[0].n);
                rc = merge_err(fs[i].path, err);
                break;
            }
            for (int j = 0; j < i; j++)
                if (fs[j].k == fs[i].k) {
                    snprintf(err, sizeof err, "shard %d of %d given twice: %s too",
                             fs[i].k, fs[i].n, fs[j].path);
                    rc = merge_err(fs[i].path, err);
                }
            if (rc) break;
        }
        fs[i].spec = p;
        if (fs[i].n > sp.ncases) { rc = merge_err(fs[i].path, "more shards than cases"); break; }
        /* the rows */
        char *ln = body;
        char *hdr = ln;
        ln += strcspn(ln, "\n");
        if (*ln) *ln++ = 0;
        char *hc[4 + 2 * SW_MAXOUT + SW_MAXAS * 4];
        int nh = csv_split(hdr, hc, (int)(sizeof hc / sizeof hc[0]));
        if (nh < 3 + 2 * sp.nout || strcmp(hc[0], "case")) {
            rc = merge_err(fs[i].path, "its column header is not a shard's");
            break;
        }
        int lo, hi;
        drl_par_slice(sp.ncases, fs[i].k - 1, fs[i].n, &lo, &hi);
        int line = 0;
        while (*ln && !rc) {
            char *row = ln;
            ln += strcspn(ln, "\n");
            if (*ln) *ln++ = 0;
            line++;
            char *cell[4 + 2 * SW_MAXOUT + SW_MAXAS * 4];
            int nc = csv_split(row, cell, (int)(sizeof cell / sizeof cell[0]));
            long c;
            if (nc != nh || parse_count(cell[0], lo + 1, hi, &c)) {
                snprintf(err, sizeof err, "row %d: not a case of shard %d (cases "
                         "%d to %d) or not %d cells", line, fs[i].k, lo + 1, hi, nh);
                rc = merge_err(fs[i].path, err);
                break;
            }
            if (have[c - 1]++) {
                snprintf(err, sizeof err, "case %ld twice", c);
                rc = merge_err(fs[i].path, err);
                break;
            }
            sw_case *r = &cs[c - 1];
            r->status = atoi(cell[1]);
            scopy(r->err, sizeof r->err, cell[2]);
            for (int j = 0; j < sp.nout; j++) {
                r->out[j] = *cell[3 + 2 * j] ? strtod(cell[3 + 2 * j], NULL) : NAN;
                scopy(r->unit[j], sizeof r->unit[j], cell[4 + 2 * j]);
            }
            for (int k = 3 + 2 * sp.nout; k < nh; k++) {
                if (!*cell[k] || r->nas == SW_MAXAS) continue;
                scopy(r->as[r->nas], sizeof r->as[0], hc[k]);
                r->held[r->nas++] = (signed char)(*cell[k] == '1');
            }
        }
        if (rc) break;
        int miss = 0;
        for (int c = lo; c < hi; c++) miss += !have[c];
        if (miss) {
            int first = lo;
            while (have[first]) first++;
            snprintf(err, sizeof err, "%d of its cases %d to %d missing (case %d "
                     "the first): a partial shard", miss, lo + 1, hi, first + 1);
            rc = merge_err(fs[i].path, err);
        }
    }
    if (!rc) {
        char miss[400] = "";
        size_t ml = 0;
        int nmiss = 0;
        for (int k = 1; k <= fs[0].n; k++) {
            int found = 0;
            for (int i = 0; i < nf; i++) found |= fs[i].k == k;
            if (!found && ml + 16 < sizeof miss)
                ml += (size_t)snprintf(miss + ml, sizeof miss - ml, "%s%d",
                                       nmiss ? ", " : "", k);
            nmiss += !found;
        }
        if (nmiss) {
            fprintf(stderr, "drl: merge: shard%s %s of %d missing: nothing "
                    "written\n", nmiss > 1 ? "s" : "", miss, fs[0].n);
            rc = SW_DATA;
        }
    }
    if (!rc && name) sp.name = name;
    if (!rc) rc = cli_out_dir_ready(cmd, "--out", dir);
    if (!rc) rc = finish(cmd, &sp, cs, dir);
    free(cs);
    free(have);
    for (int i = 0; i <= nf; i++) free(texts[i]), texts[i] = NULL;
    return rc;
}

/* ------------------------------------------------ drl explain, many logs */

#define XB_MAXCOL 32

typedef struct {
    int status;
    char err[320];
    int found;
    char effects[400];
    int ncol;
    char col[XB_MAXCOL][64];     /* "rop" or "why.rop" */
    double before[XB_MAXCOL], after[XB_MAXCOL];
    char unit[XB_MAXCOL][24];
} xb_log;

typedef struct {
    const char *file;
    const char *const *logs;
    const char *const *dirs;
    const drl_script_opts *base;
} xb_ctx;

static int xb_ok(const xb_log *r) { return r->status == 0 || r->status == 1; }

static void xb_line(void *ctx, const char *line)
{
    if (ctx) fprintf(ctx, "%s\n", line);
}

/* the explain results a run left: the top-level records with found and
 * channels (an explain statement's), each into r */
static void xb_collect(drl_script *s, xb_log *r)
{
    const char *names[64];
    int ne = 0;
    for (int i = 0; ne < 64; i++) {
        const char *n = drl_repl_name(s, i);
        if (!n) break;
        int hf = 0, hc = 0;
        for (int k = 0;; k++) {
            const char *f = drl_repl_field(s, n, k);
            if (!f) break;
            hf |= !strcmp(f, "found");
            hc |= !strcmp(f, "channels");
        }
        if (hf && hc) names[ne++] = n;
    }
    size_t el = 0;
    for (int e = 0; e < ne; e++) {
        char expr[200], err[400], u[32], buf[400];
        double x;
        snprintf(expr, sizeof expr, "len(%s.found)", names[e]);
        if (!drl_script_eval(s, "explain", expr, &x, u, sizeof u, err, sizeof err))
            r->found += (int)x;
        snprintf(expr, sizeof expr, "%s.found", names[e]);
        if (!drl_script_show(s, "explain", expr, buf, sizeof buf, err, sizeof err) &&
            el + strlen(buf) + 4 < sizeof r->effects)
            el += (size_t)snprintf(r->effects + el, sizeof r->effects - el, "%s%s",
                                   el ? " " : "", buf);
        char path[128];
        snprintf(path, sizeof path, "%s.channels", names[e]);
        for (int k = 0; r->ncol < XB_MAXCOL; k++) {
            const char *ch = drl_repl_field(s, path, k);
            if (!ch) break;
            int c = r->ncol;
            if (ne > 1) snprintf(r->col[c], sizeof r->col[c], "%.30s.%.30s", names[e], ch);
            else snprintf(r->col[c], sizeof r->col[c], "%.60s", ch);
            snprintf(expr, sizeof expr, "%s.%s.rmse_before", path, ch);
            if (drl_script_eval(s, "explain", expr, &r->before[c], r->unit[c],
                                sizeof r->unit[c], err, sizeof err))
                r->before[c] = NAN;
            snprintf(expr, sizeof expr, "%s.%s.rmse_after", path, ch);
            if (drl_script_eval(s, "explain", expr, &r->after[c], u, sizeof u, err,
                                sizeof err))
                r->after[c] = NAN;
            r->ncol++;
        }
    }
}

static drl_status xb_run(void *vctx, int item, int worker, void *out, drl_err *err)
{
    (void)worker;
    (void)err;
    const xb_ctx *x = vctx;
    xb_log *r = out;
    drl_script_opts o = *x->base;
    char json[PATH_MAX + 16], txt[PATH_MAX + 16];
    snprintf(json, sizeof json, "%s/explain.json", x->dirs[item]);
    snprintf(txt, sizeof txt, "%s/explain.txt", x->dirs[item]);
    FILE *f = fopen(txt, "w");
    o.out = xb_line;
    o.out_ctx = f;
    o.work = NULL;
    o.progress = NULL;
    o.data_path = x->logs[item];
    o.out_dir = x->dirs[item];
    o.no_field = "in an explain over several logs: every log's script would "
                 "command the drill at once; run it alone";
    o.json_path = json;
    o.json_kind = "explain";
    o.interrupt = &sw_stop;
    /* one log a thread: the batch keeps the CPUs busy, a pool inside each
     * explain would only oversubscribe them (the fits are the same) */
    o.par = NULL;
    drl_script *s = drl_script_new(&o);
    if (!s) {
        if (f) fclose(f);
        return DRL_ENOMEM;
    }
    drl_script_status st = drl_script_run_file(s, x->file);
    r->status = (int)st;
    if (st == DRL_SCRIPT_STOPPED || sw_stopped) {
        drl_script_free(s);
        if (f) fclose(f);
        return DRL_ESTOP;
    }
    if (!xb_ok(r)) first_error(s, r->err, sizeof r->err);
    else if (!drl_script_nmeas(s, "explain")) {
        r->status = SW_DATA;
        snprintf(r->err, sizeof r->err, "%s has no explain statement", x->file);
    } else
        xb_collect(s, r);
    one_line(r->err);
    drl_script_free(s);
    if (f && fclose(f) && xb_ok(r)) {
        r->status = SW_IO;
        snprintf(r->err, sizeof r->err, "cannot write %.280s", txt);
    }
    return DRL_OK;
}

static void xb_write(FILE *f, const char *const *logs, const xb_log *ls, int n)
{
    const char *cols[XB_MAXCOL * 4];
    int nc = 0;
    for (int i = 0; i < n; i++)
        for (int c = 0; c < ls[i].ncol && nc < XB_MAXCOL * 4; c++) {
            int k = 0;
            while (k < nc && strcmp(cols[k], ls[i].col[c])) k++;
            if (k == nc) cols[nc++] = ls[i].col[c];
        }
    fputs("log,found,effects", f);
    for (int k = 0; k < nc; k++)
        fprintf(f, ",%s_rmse_before,%s_rmse_after", cols[k], cols[k]);
    fputs(",status,error\n", f);
    for (int i = 0; i < n; i++) {
        const xb_log *r = &ls[i];
        int ok = xb_ok(r);
        csv_cell(f, logs[i]);
        if (ok) fprintf(f, ",%d,", r->found);
        else fputs(",,", f);
        csv_cell(f, ok ? r->effects : "");
        for (int k = 0; k < nc; k++) {
            int c = 0;
            while (c < r->ncol && strcmp(r->col[c], cols[k])) c++;
            fputc(',', f);
            if (ok && c < r->ncol) num_cell(f, r->before[c], "%.12g");
            fputc(',', f);
            if (ok && c < r->ncol) num_cell(f, r->after[c], "%.12g");
        }
        fputs(ok ? ",ok," : ",error,", f);
        csv_cell(f, r->err);
        fputc('\n', f);
    }
}

typedef struct {
    const char *const *logs;
    const xb_log *ls;
    int n;
} xb_fill;

static void xb_fill_csv(FILE *f, const void *ctx)
{
    const xb_fill *x = ctx;
    xb_write(f, x->logs, x->ls, x->n);
}

int cli_explain_batch(const char *file, const char *const *logs, int nlogs,
                      const drl_script_opts *base, const drl_par *par0)
{
    const char *cmd = "explain";
    const char *dir = base->out_dir ? base->out_dir : ".";
    if (base->json_path) {
        fprintf(stderr, "drl: explain: --json with several --data: each log's "
                "report goes to DIR/<log>/explain.json\n");
        return SW_USAGE;
    }
    if (base->only) {
        fprintf(stderr, "drl: explain: --only with several --data is not "
                "supported\n");
        return SW_USAGE;
    }
    int rc = cli_out_dir_ready(cmd, "--out", dir);
    if (rc) return rc;
    char (*dirs)[PATH_MAX] = calloc((size_t)nlogs, sizeof *dirs);
    const char **dp = calloc((size_t)nlogs, sizeof *dp);
    xb_log *ls = calloc((size_t)nlogs, sizeof *ls);
    if (!dirs || !dp || !ls) {
        free(dirs), free(dp), free(ls);
        return SW_SOFTWARE;
    }
    /* DIR/<log's name without folder and extension>/: two logs of one name
     * would write over each other */
    for (int i = 0; i < nlogs && !rc; i++) {
        const char *b = base_name(logs[i]);
        size_t l = strcspn(b, ".");
        if (!l) l = strlen(b);
        snprintf(dirs[i], PATH_MAX, "%s/%.*s", dir, (int)l, b);
        dp[i] = dirs[i];
        for (int j = 0; j < i; j++)
            if (!strcmp(dirs[i], dirs[j])) {
                fprintf(stderr, "drl: explain: --data %s and --data %s: both "
                        "would write %s/\n", logs[j], logs[i], dirs[i]);
                rc = SW_USAGE;
            }
        if (!rc) rc = cli_out_dir_ready(cmd, "--out", dirs[i]);
    }
    if (!rc) {
        xb_ctx ctx = {file, logs, dp, base};
        drl_err e = {0};
        drl_status st = map_stoppable(par0, nlogs, sizeof *ls, xb_run, &ctx, ls,
                                      "explain: logs", &e);
        if (st == DRL_ESTOP || sw_stopped) {
            fprintf(stderr, "drl: explain: interrupted; no explain-batch.csv\n");
            rc = SW_STOP;
        } else if (st) {
            fprintf(stderr, "drl: explain: %s\n", e.msg);
            rc = SW_SOFTWARE;
        }
    }
    if (!rc && !(par0->net && par0->net->rank != 0)) { /* rank 0 writes */
        char path[PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/explain-batch.csv", dir);
        xb_fill fc = {logs, ls, nlogs};
        rc = write_atomic(cmd, path, xb_fill_csv, &fc);
        int nok = 0;
        for (int i = 0; i < nlogs; i++) nok += xb_ok(&ls[i]);
        if (!rc) {
            printf("explain %s: %d logs: %d ran, %d failed\n", file, nlogs, nok,
                   nlogs - nok);
            for (int i = 0; i < nlogs; i++) {
                const xb_log *r = &ls[i];
                if (!xb_ok(r)) {
                    printf("  %s: failed\n", logs[i]);
                    continue;
                }
                printf("  %s: %d effect%s %s\n", logs[i], r->found,
                       r->found == 1 ? "" : "s", r->effects);
                for (int c = 0; c < r->ncol; c++)
                    printf("    %-10s rmse %.5g -> %.5g%s%s\n", r->col[c], r->before[c],
                           r->after[c], *r->unit[c] ? " " : "", r->unit[c]);
            }
            printf("wrote %s (each log's report in %s/<log>/)\n", path, dir);
            fflush(stdout);
            for (int i = 0; i < nlogs; i++)
                if (!xb_ok(&ls[i])) {
                    fprintf(stderr, "drl: explain: --data %s: %s\n", logs[i], ls[i].err);
                    if (!rc) rc = ls[i].status > 1 && ls[i].status < 128 ? ls[i].status : SW_DATA;
                }
        }
    }
    free(dirs);
    free(dp);
    free(ls);
    return rc;
}
