/* embed.c - run a .drl script from C through libdrl (man 3 drl) and print
 * each run's peak prot, read from the run's logged signal.
 *
 *   cc embed.c $(pkg-config --cflags --libs drl) -o embed
 *   ./embed [-s NAME=VALUE]... script.drl
 *   ./embed [-s NAME=VALUE]... -e 'script text'
 *
 * `use "thesis"` finds the stdlib in $DRL_STDLIB, else where pkg-config's
 * stdlibdir says (-DDRL_STDLIB_DIR=...), else only beside the script.
 * Exit: the script's status (0 ran, 1 an assert failed, 65 an error, ...).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lang.h"

static void print_line(void *ctx, const char *line)
{
    (void)ctx;
    printf("| %s\n", line);
}

int main(int argc, char **argv)
{
    const char *lib = getenv("DRL_STDLIB");
#ifdef DRL_STDLIB_DIR
    if (!lib) lib = DRL_STDLIB_DIR;
#endif
    drl_script *s = drl_script_new_std(lib);
    if (!s) return 70;
    drl_script_set_out(s, print_line, NULL);
    const char *text = NULL, *path = NULL;
    for (int i = 1; i < argc; i++) {
        char *eq;
        if (!strcmp(argv[i], "-s") && i + 1 < argc && (eq = strchr(argv[i + 1], '='))) {
            *eq = '\0';
            if (drl_script_set(s, argv[i + 1], eq + 1)) return 70;
            i++;
        } else if (!strcmp(argv[i], "-e") && i + 1 < argc) {
            text = argv[++i];
        } else {
            path = argv[i];
        }
    }
    if (!text && !path) {
        fprintf(stderr, "usage: embed [-s NAME=VALUE]... (script.drl | -e TEXT)\n");
        return 64;
    }
    drl_script_status st = text ? drl_script_run_text(s, "<text>", text)
                                : drl_script_run_file(s, path);
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        char buf[1024];
        drl_diag_format(drl_script_diag(s, i), buf, sizeof buf);
        fprintf(stderr, "%s\n", buf);
    }
    const char *unit = drl_signal_unit("prot");
    for (int i = 0; i < drl_script_nruns(s); i++) {
        const char *run = drl_script_run_name(s, i);
        long n = drl_script_run_signal(s, run, "prot", NULL, 0);
        double *prot = n > 0 ? malloc((size_t)n * sizeof *prot) : NULL;
        if (!prot) continue;
        drl_script_run_signal(s, run, "prot", prot, (size_t)n);
        double peak = prot[0], every;
        for (long k = 1; k < n; k++)
            if (prot[k] > peak) peak = prot[k];
        drl_script_run_extremes(s, run, "prot", NULL, &every);
        printf("run %s: %ld rows, peak prot %.0f %s (logged rows), %.0f %s (every step)\n",
               run, n, peak, unit, every, unit);
        free(prot);
    }
    drl_script_free(s);
    return (int)st;
}
