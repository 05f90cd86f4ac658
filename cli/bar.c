/* bar.c - script output and the progress line of long work */
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include "bar.h"

/* nothing for work shorter than this (s), and no more than ten draws a
 * second: a bar that flickers past is noise */
#define BAR_DELAY 1.0
#define BAR_EVERY 0.1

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

/* "42 s", "3 min 07 s", "2 h 05 min" */
static void fmt_dur(char *b, size_t n, double s)
{
    if (!(s >= 0)) s = 0;
    if (s < 1) snprintf(b, n, "<1 s");
    else if (s < 60) snprintf(b, n, "%.0f s", s);
    else if (s < 3600) snprintf(b, n, "%d min %02d s", (int)(s / 60), (int)s % 60);
    else snprintf(b, n, "%d h %02d min", (int)(s / 3600), (int)(s / 60) % 60);
}

/* 48588 ft, 12.5 s, 0.25 ft: as many decimals as a count of its size
 * wants (no exponents on a progress line); a whole count (fits, samples)
 * without any */
static void fmt_num(char *b, size_t n, double x)
{
    double a = x < 0 ? -x : x;
    snprintf(b, n, a >= 1000 || (a < 1e15 && x == (double)(long long)x) ? "%.0f"
             : a >= 10 ? "%.1f" : "%.2f", x);
}

/* "head [####....] tail" on one line of the terminal: the bar takes the
 * room the text leaves (none: no bar), and the line is cut to the width
 * (a wrapped line would not be cleared by the next \r).  frac < 0: no
 * bar at all. */
static void draw(bar_screen *sc, const char *head, double frac, const char *tail)
{
    struct winsize ws;
    int cols = 80;
    if (ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) cols = ws.ws_col;
    int room = cols - 1 - (int)strlen(head) - (int)strlen(tail) - 3;
    char bar[32] = "";
    if (frac >= 0 && room >= 6) {
        int w = room < 24 ? room : 24;
        int k = (int)(w * (frac > 1 ? 1 : frac));
        bar[0] = ' ';
        bar[1] = '[';
        for (int i = 0; i < w; i++) bar[2 + i] = i < k ? '#' : '.';
        bar[2 + w] = ']';
        bar[3 + w] = 0;
    }
    char line[640];
    snprintf(line, sizeof line, "%s%s %s", head, bar, tail);
    fflush(stdout); /* lines already printed come first */
    fprintf(stderr, "\r\033[K%.*s", cols - 1 > 0 ? cols - 1 : 0, line);
    fflush(stderr);
    sc->bar = 1;
}

void bar_progress(void *ctx, const char *tune, const drl_opt_progress *p)
{
    bar_screen *sc = ctx;
    if (!sc || !sc->tty || p->elapsed < BAR_DELAY) return;
    double t = mono();
    if (sc->bar && t - sc->last < BAR_EVERY && p->evals < p->max_evals) return;
    sc->last = t;
    char head[128], tail[256], eta[40] = "";
    if (p->evals > 0 && p->max_evals > p->evals) {
        char d[24];
        fmt_dur(d, sizeof d, p->elapsed * (double)(p->max_evals - p->evals) /
                (double)p->evals);
        snprintf(eta, sizeof eta, ", ETA %s", d);
    }
    snprintf(head, sizeof head, "tune %s%s", tune, p->phase ? " (global)" : "");
    snprintf(tail, sizeof tail, "%ld/%ld best %.6g, %.1f s%s (Ctrl-C: stop, "
             "keep the best)", p->evals, p->max_evals, p->best, p->elapsed, eta);
    draw(sc, head, p->max_evals > 0 ? (double)p->evals / (double)p->max_evals : 0,
         tail);
}

void bar_work(void *ctx, const drl_work *w)
{
    bar_screen *sc = ctx;
    if (!sc || !sc->tty || !w) return;
    double t = mono();
    char job[sizeof sc->job];
    snprintf(job, sizeof job, "%s %s", w->kind ? w->kind : "",
             w->name ? w->name : "");
    /* new work (another statement, or the same one again): its own clock */
    if (strcmp(job, sc->job) || w->done < sc->done) {
        bar_clear(sc);
        snprintf(sc->job, sizeof sc->job, "%s", job);
        sc->start = t;
        sc->last = 0;
    }
    sc->done = w->done;
    double el = t - sc->start;
    if (el < BAR_DELAY || (sc->bar && t - sc->last < BAR_EVERY)) return;
    sc->last = t;
    const char *unit = w->unit ? w->unit : "";
    char tail[160];
    if (w->total > 0) {
        char eta[40] = "", d[24];
        if (w->done > 0 && w->done < w->total) {
            fmt_dur(d, sizeof d, el * (w->total - w->done) / w->done);
            snprintf(eta, sizeof eta, ", ETA %s", d);
        }
        char dn[32], tn[32];
        fmt_num(dn, sizeof dn, w->done);
        fmt_num(tn, sizeof tn, w->total);
        snprintf(tail, sizeof tail, "%s/%s %s, %.1f s%s", dn, tn, unit, el, eta);
        draw(sc, job, w->done / w->total, tail);
    } else {
        static const char spin[] = "|/-\\";
        char dn[32];
        fmt_num(dn, sizeof dn, w->done);
        snprintf(tail, sizeof tail, "%c %s %s, %.1f s", spin[sc->spin++ & 3], dn,
                 unit, el);
        draw(sc, job, -1, tail);
    }
}
