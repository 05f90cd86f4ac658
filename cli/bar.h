/* bar.h - what the program shows while a script runs: its lines on
 * standard output and, for long work (a tune's search, a run, compare,
 * identify, explain), a progress line on standard error when that is a
 * terminal (the program's side, not the library's) */
#ifndef DRL_BAR_H
#define DRL_BAR_H

#include "lang.h"

typedef struct {
    int bar;       /* a bar is drawn on stderr */
    int tty;       /* stderr is a terminal: draw bars */
    double last;   /* when it was last drawn */
    double start;  /* when the work under way began */
    double done;   /* how far it was at the last call */
    int spin;      /* the spinner's phase, for work of no known total */
    char job[96];  /* which work that is: kind and name */
} bar_screen;

/* a drl_out_fn: clears a bar, then prints the line */
void bar_line(void *screen, const char *line);
/* drl_script_opts.progress: the tune's bar with an ETA, once the search
 * has taken a second; redrawn at most ten times a second */
void bar_progress(void *screen, const char *tune, const drl_opt_progress *p);
/* drl_script_opts.work: the same for a run, compare, identify or explain
 * (a bar and an ETA when the total is known, else a counter) */
void bar_work(void *screen, const drl_work *w);
void bar_clear(bar_screen *sc);

#endif
