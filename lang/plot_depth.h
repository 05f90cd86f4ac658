/* plot_depth.h - logs drawn by depth, for stmt_plot.c: a track per
 * quantity side by side, depth down the page (drl_plot's tracks), the
 * layer tops across, and a model's rock laws beside a data log */
#ifndef DRL_PLOT_DEPTH_H
#define DRL_PLOT_DEPTH_H

#include "plot/drl_plot.h"
#include "libs.h"

/* a run that is a depth-indexed log read back (load_log): it has no time */
int pd_is_depth_log(const runres *r);

typedef struct {
    const value *window;        /* depth a .. b (checked), or NULL */
    const drl_strata *strata;   /* the layer tops, or NULL */
    int layers;                 /* draw them */
    const value *signals;       /* a list of signal names (wob, torque too):
                                   the tracks; NULL: the MWD ones the logs
                                   have (rop, feed, wob, rpm, prot, torque) */
} pd_opts;

/* plot { data: LOG, model: M }: the log's tracks and the model's ROP
 * and Prot (or torque) at each depth beside; in check mode only the
 * fields are checked */
void pd_data(interp *in, const node *st, const char *name, const value *data,
             const value *model, const pd_opts *o, drl_plot *p);
/* depth logs read back, overlaid in one colour each */
void pd_runs(interp *in, const node *st, const char *name, const runres *const *runs,
             int nruns, const pd_opts *o, drl_plot *p);

#endif
