/* bar.h - what the program shows while a script runs: its lines on
 * standard output and, for tune, a progress bar on standard error when
 * that is a terminal (the program's side, not the library's) */
#ifndef DRL_BAR_H
#define DRL_BAR_H

#include "lang.h"

typedef struct {
    int bar;     /* a bar is drawn on stderr */
    int tty;     /* stderr is a terminal: draw bars */
    double last; /* when it was last drawn */
} bar_screen;

/* a drl_out_fn: clears a bar, then prints the line */
void bar_line(void *screen, const char *line);
/* drl_script_opts.progress: redraws at most ten times a second */
void bar_progress(void *screen, const char *tune, const drl_opt_progress *p);
void bar_clear(bar_screen *sc);

#endif
