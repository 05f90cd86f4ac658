/* plot_loop.h - the figures of linearised loops, for stmt_plot.c: each
 * takes a margins() row, a list of them, or a run (its loops in control),
 * and fills the figure; 1 when it is to be skipped (a row of a run that
 * --only left out), 0 otherwise (check mode: validated, nothing drawn) */
#ifndef DRL_PLOT_LOOP_H
#define DRL_PLOT_LOOP_H

#include "plot/drl_plot.h"
#include "libs.h"

int plo_bode(interp *in, const node *st, const value *v, drl_plot *p);
int plo_nyquist(interp *in, const node *st, const value *v, drl_plot *p);

#endif
