/*
 * drl_tune.h - optimisation (NLopt behind one small layer) and the
 * controller tuner built on it.
 *
 * Rules, as in drl.h: no globals of our own, no printing, no exit();
 * errors come back as drl_status with a message.  One exception is
 * NLopt's random seed, which NLopt keeps process-wide: drl_opt_run sets
 * it (nlopt_srand) before every search so that a seed repeats a search
 * exactly.
 *
 * Ownership: a drl_tuner owns its simulators (drl_tuner_free releases
 * them); drills are copied, stratigraphies and schedules are borrowed and
 * must outlive the tuner.
 */
#ifndef DRL_TUNE_H
#define DRL_TUNE_H

#include <signal.h>

#include "thesis/drl_thesis.h"
#include "loop/drl_loop.h"
#include "par/drl_par.h"

/* ----------------------------------------------------------- optimiser */

#define DRL_OPT_MAXN 16
/* what a diverged or unusable evaluation costs: large, finite, and graded
 * by how far the run got, so a search is never handed NaN or Inf */
#define DRL_OPT_BAD 1e6

typedef struct {
    long evals, max_evals; /* evaluations so far, and the budget */
    double best;           /* lowest cost so far */
    double elapsed;        /* s */
    int phase;             /* 0: the only or local pass, 1: the global pass */
} drl_opt_progress;

/* The cost at x (user units, already clamped into the bounds).  When the
 * search has constraints, con[0..ncon-1] receives their values (<= 0 is
 * feasible).  Setting *abort stops the search (an interrupt): that
 * evaluation's value is ignored. */
typedef double (*drl_opt_cost)(void *ctx, const double *x, double *con,
                               int *abort);

typedef struct {
    int n;
    double lo[DRL_OPT_MAXN], hi[DRL_OPT_MAXN], x0[DRL_OPT_MAXN];
    int logscale[DRL_OPT_MAXN]; /* search ln x: for gains spanning decades */
    char algorithm[32];  /* NLopt name without NLOPT_: "LN_SBPLX" */
    char global[32];     /* "" or a global pass first, e.g. "GN_DIRECT_L" */
    char local[32];      /* sub-optimiser of AUGLAG/MLSL ("" = LN_SBPLX) */
    long max_evals;      /* the local (or only) pass; > 0 */
    long global_evals;   /* the global pass */
    double max_time;     /* s for the whole search; 0 = no limit */
    double xtol_rel, ftol_rel; /* 0 = not used */
    double step;         /* first step, as a fraction of each range */
    unsigned long seed;
    int ncon;            /* inequality constraints handed to NLopt */
    volatile sig_atomic_t *interrupt; /* non-zero: stop, keep the best */
    /* the ranks the cost is computed over (NULL: this process alone):
     * with ranks, whether the interrupt or the time limit ends the search
     * is rank 0's decision after each evaluation (drl_par_agree), so all
     * stop at the same one */
    const drl_par *par;
    void (*progress)(void *ctx, const drl_opt_progress *p);
    void *progress_ctx;
} drl_opt_cfg;

typedef struct {
    double x[DRL_OPT_MAXN];
    double f;            /* the best cost found (feasible first) */
    double f0;           /* the cost at x0 */
    int feasible;        /* constraints: the best point meets them all */
    long evals;
    double seconds;
    int interrupted;
    int result;          /* NLopt's result code of the last pass */
    char stop[80];       /* why the search stopped, in words */
} drl_opt_result;

/* Defaults: LN_SBPLX, 200 evaluations, step 0.1, seed 1. */
void drl_opt_default(drl_opt_cfg *c);
/* Is name an algorithm drl can use?  Unknown names, and those needing
 * gradients (LD_, GD_), are refused with the reason. */
drl_status drl_opt_algorithm_check(const char *name, int global, int ncon,
                                   drl_err *err);
drl_status drl_opt_check(const drl_opt_cfg *c, drl_err *err);
/* the algorithm takes NLopt constraints itself (else AUGLAG wraps it) */
int drl_opt_takes_constraints(const char *name);
/* the algorithm runs a sub-optimiser (AUGLAG, MLSL): 'local' */
int drl_opt_uses_local(const char *name);
/* Minimises f from x0.  Every point tried is clamped into the bounds; the
 * best point is tracked here, not taken from NLopt, so an interrupt still
 * returns it (an interrupt during the very first evaluation returns x0
 * with f NaN and evals 0).  NLopt's own failures are errors. */
drl_status drl_opt_run(const drl_opt_cfg *c, drl_opt_cost f, void *ctx,
                       drl_opt_result *r, drl_err *err);

/* ----------------------------------------------------------- tuner */

/* A closed-loop controller as the tuner varies it. */
typedef struct {
    drl_pivcfg rn, prot;
    drl_presets p;
    drl_logic logic;
    int bumpless;
} drl_ctlspec;

/* Tunable parameters: "rn_kp", "prot_tau", "rn_set", ... */
int drl_tune_param(const char *name, size_t len); /* id, or -1 */
const char *drl_tune_param_name(int id);
int drl_tune_nparams(void);
/* the parameter's unit in the core ("", "psi", "s", "in/rev") */
const char *drl_tune_param_unit(int id);
double drl_tune_get(const drl_ctlspec *c, int id);
void drl_tune_set(drl_ctlspec *c, int id, double v);
/* "rn_kp, rn_ki, ..." for messages */
const char *drl_tune_param_list(void);

/* The cost's building blocks.  Errors are those of the active loop,
 * relative to the start controller's set-points. */
typedef enum {
    DRL_TERM_IAE,      /* integral |e| dt, s */
    DRL_TERM_ISE,      /* integral e^2 dt, s */
    DRL_TERM_ITAE,     /* integral t |e| dt, s^2 */
    DRL_TERM_RN_PEAK,  /* sum over layers of (peak rn - rn_set)+ / rn_set */
    DRL_TERM_PROT_OVER,/* integral (prot - pr_max)+ / pr_max dt, s */
    DRL_TERM_TIME,     /* time to the target depth, s */
    DRL_TERM_EFFORT,   /* actuator travel: sum |d feed_cmd| over the logged
                          rows / the start's feed command limit (full
                          strokes) */
    DRL_NTERMS
} drl_term;
const char *drl_term_name(int t);
int drl_term_find(const char *name, size_t len); /* -1 when unknown */

/* hard limits: prot, rn, feed */
enum { DRL_LIM_PROT, DRL_LIM_RN, DRL_LIM_FEED, DRL_NLIMS };
const char *drl_limit_name(int l);

typedef struct {
    double w[DRL_NTERMS];     /* weights; 0 leaves a term out */
    double limit[DRL_NLIMS];  /* <= 0: none (psi, in/rev, psi) */
    int nlopt_constraints;    /* 1: limits go to NLopt; 0: penalties */
    double penalty;           /* cost per unit of relative violation */
    int worst;                /* combine scenarios by the worst, not mean */
    /* the terms count only rows inside the window (time or depth): to
     * leave out a start-up that no gain can change */
    int window, window_depth;
    double win_lo, win_hi;
    /* the loop in control at each layer's tail, linearised (drl_loop_at):
     * bounds on its margins, 0 for none (|S| peak; degrees; dB), kept as
     * the limits are (penalties, or NLopt constraints) */
    double ms_max, pm_min, gm_min;
    int margins;              /* compute them (any bound sets it; a report
                                 may ask without bounds) */
} drl_costcfg;

/* margin bounds: Ms (max), PM (min), GM (min) */
enum { DRL_MC_MS, DRL_MC_PM, DRL_MC_GM, DRL_NMC };
const char *drl_mc_name(int k); /* "ms", "pm", "gm" */

/* The tail of a layer: its last DRL_TAIL of time, where its operating
 * point (the mean feed w0 and rotary speed n0) and the loop in control
 * (the mode held longest) are taken */
#define DRL_TAIL 0.4
typedef struct {
    int layer;       /* index in the strata */
    int mode;        /* 0 R/N, 1 Prot */
    double w0, n0;   /* psi, rpm */
    int ok;          /* linearised (else no loop to close there: the bit
                        not cutting, a zero slope) */
    drl_margins m;
} drl_layer_margins;

void drl_costcfg_default(drl_costcfg *c);

/* One evaluation's figures. */
typedef struct {
    double term[DRL_NTERMS];
    double peak[DRL_NLIMS];   /* peak prot, rn, feed */
    double viol[DRL_NLIMS];   /* relative violation of each limit, >= 0 */
    double total;             /* weighted terms + penalties (if any) */
    int diverged, incomplete; /* NaN in the run; depth not reached */
    /* margins (cost.margins): the worst over the layers (and scenarios),
     * NaN when none was linearised; the relative violation of each bound
     * (>= 0; an unstable loop counts 10); each layer (one scenario's) */
    double mc[DRL_NMC];
    double mviol[DRL_NMC];
    int nlay;
    drl_layer_margins lay[DRL_STRATA_MAX];
} drl_costval;

typedef struct {
    int id;           /* drl_tune_param */
    double lo, hi;
    int logscale;
} drl_tune_var;

#define DRL_TUNE_MAXSC 256
typedef struct {
    drl_ctlspec start;
    int nvar;
    drl_tune_var var[DRL_OPT_MAXN];
    drl_costcfg cost;
    double rn_ref, pr_ref; /* the start's set-points: the error's targets */
    double u_ref;          /* the start's feed command limit: effort's unit */
    int nsc;
    drl_sim *sim;          /* nsc simulators, allocated once */
    drl_ctl **sctl;        /* each simulator's own controller (copies of
                              ctl at every evaluation), so scenarios can
                              run side by side; each in cache lines of
                              its own, as two threads write them */
    drl_costval *vals;     /* each scenario's figures, when the caller
                              asks for none */
    drl_fxstate **sfx;     /* each scenario's effects (NULL: none), owned */
    drl_ctl ctl;           /* the controller under evaluation */
    volatile sig_atomic_t *interrupt;
    long evals;
    /* threads (and ranks) the scenarios of an evaluation spread over;
     * NULL: one after another.  The combined cost is reduced in scenario
     * order, so it is the same for any number of them. */
    const drl_par *par;
} drl_tuner;

drl_status drl_tuner_init(drl_tuner *t, const drl_ctlspec *start,
                          const drl_costcfg *cost, drl_err *err);
/* vary one parameter within [lo, hi] (core units) */
drl_status drl_tuner_vary(drl_tuner *t, int id, double lo, double hi,
                          int logscale, drl_err *err);
/* a scenario: the run's set-up (cfg, drill copied; strata and rpm
 * schedule borrowed).  cfg->depth_stop > 0 is the target depth. */
drl_status drl_tuner_scenario(drl_tuner *t, const drl_simcfg *cfg,
                              const drl_drill *drill, const drl_strata *strata,
                              const drl_sched *rpm, drl_err *err);
/* the last scenario's truth has these effects (copied) and factors on
 * its actuators' outputs (0 = 1): its simulator runs them in the loop
 * (drl_sim_effects), with a state of its own */
drl_status drl_tuner_effects(drl_tuner *t, const drl_fx *fx, int nfx,
                             double feed_gain, double rot_gain, drl_err *err);
void drl_tuner_free(drl_tuner *t);
/* The combined cost of a controller over every scenario; per (nsc
 * entries, may be NULL) gets each scenario's figures.  Never NaN. */
drl_status drl_tuner_eval(drl_tuner *t, const drl_ctlspec *c,
                          drl_costval *comb, drl_costval *per, drl_err *err);

typedef struct {
    drl_ctlspec best;
    drl_costval before, after;
    drl_opt_result opt;
    long sims;        /* simulations the search ran */
} drl_tune_result;

/* Searches from t->start with the search settings in oc (its n, bounds,
 * x0 and ncon are filled here from the tuner). */
drl_status drl_tuner_run(drl_tuner *t, const drl_opt_cfg *oc,
                         drl_tune_result *r, drl_err *err);

/* ------------------------------------------- generated stratigraphies */

/* splitmix64: the next of a seeded stream, and a uniform draw in [0, 1)
 * (generated stratigraphies and logs: the same seed, the same draws) */
unsigned long long drl_splitmix64(unsigned long long *state);
double drl_uniform(unsigned long long *state);

/* nlayers layers of rocks picked at random from rocks[0..nrocks-1] (no
 * two neighbours alike when there is a choice), each tmin..tmax ft thick,
 * from 0 ft.  *state is a splitmix64 state: the same seed, the same
 * strata. */
drl_status drl_strata_random(drl_strata *s, const drl_rock *rocks,
                             int nrocks, int nlayers, double tmin, double tmax,
                             unsigned long long *state, drl_err *err);

#endif
