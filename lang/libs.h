/* libs.h - the language's libraries: the table each one registers, and
 * the few functions one library lends another */
#ifndef DRL_LIBS_H
#define DRL_LIBS_H

#include "interp.h"
#include "loop/drl_loop.h"

/* every library, in the order its names are registered; NULL-terminated */
extern const ev_lib *const drl_libs[];

extern const ev_lib lp_lib; /* lib_plant.c: rocks, actuators, drills,
                               controllers, schedules, strata */
extern const ev_lib lq_lib; /* lib_query.c: queries of signals, math */
extern const ev_lib lm_lib; /* lib_metrics.c: closed-loop metrics per layer */
extern const ev_lib run_lib; /* stmt_run.c: the run statement */
extern const ev_lib tn_lib; /* stmt_tune.c: tune */
extern const ev_lib ms_lib; /* stmt_meas.c: data, compare, identify,
                               explain; column, effect, model */
extern const ev_lib fl_lib; /* stmt_field.c: drivers, guard, a run with a
                               driver */
extern const ev_lib pl_lib; /* stmt_plot.c: plot, report; runs, load_log */
extern const ev_lib lo_lib; /* lib_loop.c: margins */
extern const ev_lib ft_lib; /* stmt_fit.c: fit */

/* lib_plant.c: a drill value's runtime blocks */
void lp_drill_build(interp *in, const node *at, const void *drill,
                    drl_drill *dr);

/* stmt_run.c: the set-up that run, tune and a field run share: from,
 * limit, dt, log and until of a run-like record into cfg; an rpm value (a
 * speed into cfg->rpm_set, or the schedule returned) */
void run_cfg(interp *in, const node *at, const value *rec,
             const node *until, env_eval_fn ev, void *ctx, drl_simcfg *cfg,
             const char *what);
const drl_sched *run_rpm_arg(interp *in, const value *v, drl_simcfg *cfg,
                             const char *what);

/* stmt_meas.c: the model v holds, its drill's blocks built, into *md
 * (the strata borrowed); -1 when v is no model, -2 when it is explain's
 * result not computed (check mode) */
int ms_model_of(interp *in, const node *at, const value *v, drl_model *md);
/* stmt_meas.c: a measured-data statement's JSON object (kind "compare",
 * "explain", "fit", ...) added to the --json report, when that is the
 * kind asked for; obj's text is freed before an error unwinds */
void ms_report_add(interp *in, const node *st, const char *kind, sbuf *obj);
/* stmt_meas.c: a model replayed on a data log: the channel col,
 * malloc'ed (the caller frees it); *log is the data's log */
float *ms_simulate(interp *in, const node *st, const value *model,
                   const value *data, int col, const drl_meas **log);

/* stmt_meas.c: a model value's parts for a simulation (run, tune): its
 * drill's description (its time constants stretched by the model's
 * feed_tau and rot_tau), strata (every layer's penetration scaled by its
 * rock_factor), start depth, effects and actuator gains, the scaled ones
 * copies in the arena; ms_model_apply puts the parameters it sets (c0,
 * c1, droop) into a drill built from that description */
typedef struct {
    const void *model;          /* the model's own description */
    const void *drill;          /* its drill's (lib_plant.c) */
    const drl_strata *strata;
    double d0;                  /* ft */
    int nfx;
    drl_fx fx[DRL_MODEL_MAXFX];
    double feed_gain, rot_gain; /* 0: 1 */
} ms_simmodel;
void ms_model_parts(interp *in, const node *at, const value *model,
                    const char *what, ms_simmodel *out);
void ms_model_apply(const ms_simmodel *m, drl_drill *dr);

/* lib_loop.c: the run v as a closed-loop run with a drill model (else a
 * located error: a log, a field run, an open-loop run); the margins()
 * rows of run r at where (NULL: each layer's tail), placeholders when
 * the run was not simulated or placeholder is set */
runres *lo_loop_run(interp *in, const node *at, const value *v,
                    const char *what);
value lo_margins(interp *in, const node *at, runres *r, const value *where,
                 int placeholder);
/* the loop a margins() row was taken at, rebuilt from the row's own
 * fields (source, from, loop, w0, n0, mode), with its margins and a label
 * ("sec7_4 Sandy Shale R/N"); 0 for a placeholder row of check mode */
int lo_row_loop(interp *in, const node *at, const value *row,
                drl_loop *l, drl_margins *m, char *label, size_t n);

#endif
