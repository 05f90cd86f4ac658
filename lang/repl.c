/* repl.c - the interactive prompt over a REPL session: line editing,
 * continuation, the : commands (the caller hands it its options) */
#include <errno.h>
#include <signal.h>
#include <sys/wait.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "plot/drl_plot.h"
#include "repl.h"

/* Ctrl-C: stops the run under way (the library polls this) or drops the
 * line being typed.  A signal handler can only reach a file-scope flag. */
static volatile sig_atomic_t interrupted;

static void on_sigint(int sig)
{
    (void)sig;
    interrupted = 1;
}

/* ------------------------------------------------ line input, one layer */

/* plain input: the prompt, then one line (a Ctrl-C drops it) */
static char *plain_read(const char *prompt)
{
    fputs(prompt, stdout);
    fflush(stdout);
    size_t cap = 256, n = 0;
    char *buf = malloc(cap);
    if (!buf) return NULL;
    for (;;) {
        int c = getchar();
        if (c == EOF) {
            if (ferror(stdin) && errno == EINTR && interrupted) {
                clearerr(stdin);
                free(buf);
                return strdup(""); /* an interrupted line: start again */
            }
            if (n == 0) {
                free(buf);
                return NULL;
            }
            break;
        }
        if (c == '\n') break;
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) {
                free(buf);
                return NULL;
            }
            buf = nb;
        }
        buf[n++] = (char)c;
    }
    buf[n] = 0;
    return buf;
}



#ifdef DRL_EDITLINE
#ifdef DRL_GNU_READLINE /* opt-in (GPL): make READLINE=1 */
#include <readline/history.h>
#include <readline/readline.h>
#else
#include <editline/readline.h>
#endif

static drl_script *completing; /* the session completion draws names from */

static const char *const commands[] = {":help", ":load", ":reload", ":runs",
                                       ":show", ":plot", ":save", ":quit",
                                       NULL};

/* after "a.b.": the fields of what a.b holds, as "a.b.field" */
static char *complete_field(const char *text, const char *dot, int *i)
{
    char path[256];
    size_t pl = (size_t)(dot - text), len = strlen(dot + 1);
    if (pl >= sizeof path) return NULL;
    memcpy(path, text, pl);
    path[pl] = 0;
    for (const char *f; completing && (f = drl_repl_field(completing, path, *i)); ) {
        ++*i;
        if (strncmp(f, dot + 1, len)) continue;
        char *m = malloc(pl + strlen(f) + 2);
        if (m) sprintf(m, "%s.%s", path, f);
        return m;
    }
    return NULL;
}

static char *complete_name(const char *text, int state)
{
    static int i, phase;
    size_t len = strlen(text);
    if (!state) i = phase = 0;
    const char *dot = strrchr(text, '.');
    if (dot) return complete_field(text, dot, &i);
    if (phase == 0) {
        while (commands[i])
            if (!strncmp(commands[i++], text, len)) return strdup(commands[i - 1]);
        phase = 1;
        i = 0;
    }
    for (const char *n; completing && (n = drl_repl_name(completing, i)); ) {
        i++;
        if (!strncmp(n, text, len)) return strdup(n);
    }
    return NULL;
}

static char **complete(const char *text, int start, int end)
{
    (void)start;
    (void)end;
    rl_attempted_completion_over = 1;
    return rl_completion_matches(text, complete_name);
}

static void line_init(drl_script *s, int interactive, char *hist, size_t n)
{
    completing = s;
    rl_attempted_completion_function = complete;
    hist[0] = 0;
    const char *home = getenv("HOME");
    if (interactive && home && *home) {
        snprintf(hist, n, "%s/.drl_history", home);
        read_history(hist);
    }
}

static char *line_read(const char *prompt)
{
    char *l = readline(prompt);
    /* libedit's readline gives NULL on Ctrl-C as well as on Ctrl-D */
    if (!l && interrupted) return strdup("");
    return l;
}

/* a whole input, however many lines it took, is one history entry: the
 * up arrow brings back the statement, not its last line */
static void line_remember(const char *input)
{
    size_t n = strlen(input);
    while (n > 0 && input[n - 1] == '\n') n--;
    if (n == 0) return;
    char *h = strndup(input, n);
    if (h) add_history(h);
    free(h);
}

static void line_done(const char *hist)
{
    if (hist[0]) write_history(hist);
}
#else
static void line_init(drl_script *s, int interactive, char *hist, size_t n)
{
    (void)s;
    (void)interactive;
    (void)n;
    hist[0] = 0;
}

static char *line_read(const char *prompt) { return plain_read(prompt); }

static void line_remember(const char *input) { (void)input; }

static void line_done(const char *hist) { (void)hist; }
#endif

/* ------------------------------------------------ the session */

static void print_line(void *ctx, const char *line)
{
    (void)ctx;
    printf("%s\n", line);
}

static void show_diags(drl_script *s)
{
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        char buf[1024];
        drl_diag_format(drl_script_diag(s, i), buf, sizeof buf);
        fputs(buf, stderr);
    }
    fflush(stderr);
}

static void help(const char *topic)
{
    const char *sig, *doc;
    if (topic && *topic) {
        if (drl_lang_help(topic, &sig, &doc)) printf("%s\n  %s\n", sig, doc);
        else printf("no builtin '%s' (:help lists them)\n", topic);
        return;
    }
    printf("Type statements or expressions; an expression prints its value.\n"
           "A line left open (a bracket, a trailing operator) continues.\n"
           "A run's signal (r.prot) prints its rows, min, mean and max;\n"
           "TAB completes names, and after 'r.' a run's signals.\n"
           "  :help [builtin]   this, or a builtin's signature and doc\n"
           "  :load FILE        run a file into the session\n"
           "  :reload           run the loaded files again\n"
           "  :runs             the finished runs\n"
           "  :show NAME        a definition as it was written\n"
           "  :plot SIGNAL [vs depth|time] [RUN...]   a terminal plot\n"
           "  :save FILE        the session's inputs as a script\n"
           "  :quit             leave (or Ctrl-D)\n"
           "builtins:");
    for (int i = 0; drl_lang_builtin(i); i++) printf(" %s", drl_lang_builtin(i));
    printf("\n");
}

typedef struct {
    char **v;
    int n, cap;
} strlist;

/* an assertion failure is the mildest failure: any error outranks it */
static void note(int *worst, drl_script_status st)
{
    if (st != DRL_SCRIPT_OK && ((int)st > *worst || *worst == DRL_SCRIPT_ASSERT))
        *worst = (int)st;
}

static void push(strlist *l, const char *s)
{
    if (l->n == l->cap) {
        int cap = l->cap ? 2 * l->cap : 16;
        char **nv = realloc(l->v, (size_t)cap * sizeof *nv);
        if (!nv) return;
        l->v = nv;
        l->cap = cap;
    }
    char *c = strdup(s);
    if (c) l->v[l->n++] = c;
}

static void clear(strlist *l)
{
    for (int i = 0; i < l->n; i++) free(l->v[i]);
    free(l->v);
    l->v = NULL;
    l->n = l->cap = 0;
}

/* :plot SIGNAL [vs depth|time] [RUN...]: gnuplot's dumb terminal, data
 * inline through a pipe; without gnuplot, the data and the script are
 * written to files and the message says how to render them */
static void plot(drl_script *s, char *args)
{
    char *sig = strtok(args, " \t");
    if (!sig) {
        printf("usage: :plot SIGNAL [vs depth|time] [RUN...]\n");
        return;
    }
    int vs_depth = 1;
    char *tok = strtok(NULL, " \t");
    if (tok && !strcmp(tok, "vs")) {
        char *vs = strtok(NULL, " \t");
        if (!vs || (strcmp(vs, "depth") && strcmp(vs, "time"))) {
            printf(":plot: 'vs' takes depth or time\n");
            return;
        }
        vs_depth = !strcmp(vs, "depth");
        tok = strtok(NULL, " \t");
    }
    const char *runs[16];
    int nr = 0;
    for (; tok; tok = strtok(NULL, " \t")) {
        if (nr == 16) {
            printf(":plot: at most 16 runs in one plot\n");
            return;
        }
        runs[nr++] = tok;
    }
    if (nr == 0) runs[nr++] = NULL; /* the newest run */
    const drl_row *rows[16];
    size_t n[16];
    const char *name[16];
    int col = -1, xcol = 1;
    for (int i = 0; i < nr; i++) {
        name[i] = drl_repl_series(s, runs[i], sig, vs_depth, &rows[i], &n[i],
                                  &col, &xcol);
        if (col < 0) {
            printf(":plot: no signal '%s' (t, depth, feed_cmd, feed, rpm_cmd, "
                   "rpm, rop, prot, rn, mode, mse)\n", sig);
            return;
        }
        if (!name[i]) {
            printf(":plot: no finished run %s%s%s\n", runs[i] ? "'" : "",
                   runs[i] ? runs[i] : "yet", runs[i] ? "'" : "");
            return;
        }
    }
    FILE *g = NULL;
    int have = system("command -v gnuplot >/dev/null 2>&1") == 0;
    char data[64] = "";
    /* a gnuplot that dies early must not take the session with it */
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);
    if (have) g = popen("gnuplot", "w");
    if (!g) {
        snprintf(data, sizeof data, "drl-plot-%d.gp", (int)getpid());
        g = fopen(data, "w");
        if (!g) {
            printf(":plot: cannot write %s: %s\n", data, strerror(errno));
            sigaction(SIGPIPE, &old, NULL);
            return;
        }
    }
    /* every text through the core's quoting: a run named after a log's
     * file may hold a backquote, which gnuplot would run */
    char lab[64];
    fputs("set terminal dumb 100 28\nset xlabel ", g);
    snprintf(lab, sizeof lab, "%s (%s)", drl_col_names[xcol], drl_col_units[xcol]);
    drl_plot_quote(g, lab);
    fputs("\nset ylabel ", g);
    snprintf(lab, sizeof lab, "%s (%s)", drl_col_names[col], drl_col_units[col]);
    drl_plot_quote(g, lab);
    fputs("\nplot", g);
    for (int i = 0; i < nr; i++) {
        fprintf(g, "%s '-' with lines title ", i ? "," : "");
        drl_plot_quote(g, name[i]);
    }
    fprintf(g, "\n");
    for (int i = 0; i < nr; i++) {
        /* at most ~2000 points: a terminal plot has 100 columns */
        size_t step = n[i] > 2000 ? n[i] / 2000 : 1;
        for (size_t k = 0; k < n[i]; k += step)
            fprintf(g, "%g %g\n", drl_row_get(&rows[i][k], xcol),
                    drl_row_get(&rows[i][k], col));
        fprintf(g, "e\n");
    }
    int bad = fflush(g) != 0 || ferror(g);
    if (data[0]) {
        if (fclose(g)) bad = 1;
        if (bad)
            printf(":plot: cannot write %s: %s\n", data, strerror(errno));
        else
            printf("gnuplot is not installed: wrote the plot to %s; render it "
                   "with 'gnuplot %s' (apt-get install gnuplot-nox)\n", data,
                   data);
    } else {
        int rc = pclose(g);
        if (bad || rc != 0)
            printf(":plot: gnuplot failed (exit status %d)\n",
                   rc > 0 && WIFEXITED(rc) ? WEXITSTATUS(rc) : rc);
    }
    sigaction(SIGPIPE, &old, NULL);
    fflush(stdout);
}

int repl_main(const char *file, int interactive, const drl_script_opts *opts)
{
    drl_script_opts o = *opts;
    o.interrupt = &interrupted;
    drl_script *s = drl_repl_new(&o);
    if (!s) return 70;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL); /* no SA_RESTART: reads return EINTR */
    char hist[4200];
    line_init(s, interactive, hist, sizeof hist);
    strlist loaded = {0}, inputs = {0};
    int worst = 0; /* piped input ends with its worst status, as a script */
    if (file) {
        push(&loaded, file);
        drl_script_status st = drl_repl_load(s, file);
        show_diags(s);
        note(&worst, st);
        if (st == DRL_SCRIPT_NOINPUT) {
            drl_script_free(s);
            clear(&loaded);
            return 66;
        }
    }
    if (interactive)
        printf("drl 0.1.0: the drill is yours (:help, Ctrl-D to leave)\n");
    size_t cap = 1024, len = 0;
    char *buf = malloc(cap);
    char open = 0;
    while (buf) {
        char prompt[16];
        if (!interactive) prompt[0] = 0;
        else if (len == 0) snprintf(prompt, sizeof prompt, "drl> ");
        else snprintf(prompt, sizeof prompt, "..%c  ", open);
        interrupted = 0;
        char *line = interactive ? line_read(prompt) : plain_read(prompt);
        if (!line) break; /* Ctrl-D */
        if (interrupted && !*line) { /* Ctrl-C at the prompt */
            free(line);
            int dropped = 0;
            for (size_t i = 0; i < len; i++) dropped += buf[i] == '\n';
            drl_repl_skip_lines(s, dropped);
            len = 0;
            if (interactive) printf("\n");
            continue;
        }
        if (len == 0 && line[0] == ':') {
            if (interactive) line_remember(line);
            drl_repl_skip_lines(s, 1);
            char *cmd = line + 1, *arg = strpbrk(cmd, " \t");
            if (arg) *arg++ = 0;
            while (arg && (*arg == ' ' || *arg == '\t')) arg++;
            if (!strcmp(cmd, "quit") || !strcmp(cmd, "q")) {
                free(line);
                break;
            } else if (!strcmp(cmd, "help")) {
                help(arg);
            } else if (!strcmp(cmd, "runs")) {
                drl_repl_runs(s, print_line, NULL);
            } else if (!strcmp(cmd, "load") && arg && *arg) {
                drl_script_status st = drl_repl_load(s, arg);
                show_diags(s);
                if (st != DRL_SCRIPT_NOINPUT) push(&loaded, arg);
                note(&worst, st);
            } else if (!strcmp(cmd, "reload")) {
                for (int i = 0; i < loaded.n; i++) {
                    note(&worst, drl_repl_load(s, loaded.v[i]));
                    show_diags(s);
                }
                if (!loaded.n) printf("nothing loaded yet (:load FILE)\n");
            } else if (!strcmp(cmd, "show") && arg && *arg) {
                char out[2048];
                if (drl_repl_show(s, arg, out, sizeof out)) printf("%s\n", out);
                else printf("'%s' is not defined\n", arg);
            } else if (!strcmp(cmd, "save") && arg && *arg) {
                FILE *f = fopen(arg, "w");
                int bad = !f;
                for (int i = 0; f && i < inputs.n; i++)
                    if (fputs(inputs.v[i], f) < 0) bad = 1;
                if (f && fclose(f)) bad = 1;
                if (bad) printf(":save: cannot write '%s': %s\n", arg, strerror(errno));
                else printf("saved %d input%s to %s\n", inputs.n,
                            inputs.n == 1 ? "" : "s", arg);
            } else if (!strcmp(cmd, "load") || !strcmp(cmd, "show") ||
                       !strcmp(cmd, "save")) {
                printf(":%s needs %s (:help)\n", cmd,
                       strcmp(cmd, "show") ? "a file name" : "a name");
            } else if (!strcmp(cmd, "plot")) {
                plot(s, arg ? arg : (char *)"");
            } else {
                printf("unknown command ':%s' (:help lists them)\n", cmd);
            }
            fflush(stdout);
            free(line);
            continue;
        }
        size_t ll = strlen(line);
        if (len + ll + 2 > cap) {
            while (len + ll + 2 > cap) cap *= 2;
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(line);
                break;
            }
            buf = nb;
        }
        memcpy(buf + len, line, ll);
        len += ll;
        buf[len++] = '\n';
        buf[len] = 0;
        free(line);
        int incomplete = 0;
        drl_script_status st = drl_repl_feed(s, buf, &incomplete, &open);
        if (incomplete) continue;
        if (interactive) line_remember(buf);
        fflush(stdout);
        show_diags(s);
        if (st == DRL_SCRIPT_OK) push(&inputs, buf);
        note(&worst, st);
        len = 0;
    }
    if (len > 0) { /* input ended inside an open construct */
        fprintf(stderr, "<stdin>: error: the input ends inside an open '%c'\n",
                open);
        worst = DRL_SCRIPT_ERROR;
    }
    if (interactive) printf("\n");
    free(buf);
    line_done(hist);
    clear(&loaded);
    clear(&inputs);
    drl_script_free(s);
    return interactive ? 0 : worst;
}
