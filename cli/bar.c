/* bar.c - script output and the tuner's progress bar */
#include <stdio.h>
#include <time.h>

#include "bar.h"

void bar_clear(bar_screen *sc)
{
    if (!sc || !sc->bar) return;
    fputs("\r\033[K", stderr);
    fflush(stderr);
    sc->bar = 0;
}

void bar_line(void *ctx, const char *line)
{
    bar_clear(ctx);
    printf("%s\n", line);
}

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void bar_progress(void *ctx, const char *tune, const drl_opt_progress *p)
{
    bar_screen *sc = ctx;
    if (!sc || !sc->tty) return;
    double t = mono();
    if (sc->bar && t - sc->last < 0.1 && p->evals < p->max_evals) return;
    sc->last = t;
    enum { W = 24 };
    int k = p->max_evals > 0 ? (int)(W * p->evals / p->max_evals) : 0;
    if (k > W) k = W;
    char bar[W + 1];
    for (int i = 0; i < W; i++) bar[i] = i < k ? '#' : '.';
    bar[W] = 0;
    fflush(stdout); /* lines already printed come first */
    fprintf(stderr, "\r\033[Ktune %s%s [%s] %ld/%ld  best %.6g  %.1f s  "
            "(Ctrl-C: stop, keep the best)", tune, p->phase ? " (global)" : "",
            bar, p->evals, p->max_evals, p->best, p->elapsed);
    fflush(stderr);
    sc->bar = 1;
}
