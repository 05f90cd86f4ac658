/*
 * drl.h - the drl core: drilling-plant blocks, the PIV feed controller and
 * the fixed-step simulator.
 *
 * Rules of the API:
 *  - No globals, no printing, no exit().  Every fallible call returns a
 *    drl_status (DRL_OK = 0, negative on failure) and, when the caller passes
 *    a drl_err, a message naming the offending parameter.
 *  - Blocks are plain structs owned by the caller: *_init validates and sets
 *    parameters, *_reset returns the state to rest, *_step advances one
 *    sample.  Steps never allocate and never fail; the simulator checks its
 *    states for NaN/Inf and reports which block diverged and when.
 *  - Units at the interfaces are the thesis' own: psi, rpm, ft, ft/hr,
 *    in/rev, s.
 */
#ifndef DRL_H
#define DRL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/* drl's version: the library's (the Makefile's SO_VERSION says the same),
 * the command line's --version and a report's provenance */
#define DRL_VERSION "0.1.0"

/* ---------------------------------------------------------------- errors */

typedef enum {
    DRL_OK = 0,
    DRL_EINVAL = -1,   /* a parameter is out of its domain */
    DRL_EDIVERGE = -2, /* a state became NaN or infinite */
    DRL_ENOMEM = -3,
    DRL_EIO = -4,
    DRL_EPARSE = -5, /* a text table could not be read */
    DRL_ESTOP = -6   /* a run ended before reaching its goal */
} drl_status;

typedef struct {
    drl_status code;
    char msg[256];
} drl_err;

/* Fills err (when not NULL) and returns code. */
drl_status drl_err_set(drl_err *err, drl_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
const char *drl_status_name(drl_status s);

/* ------------------------------------------------ discrete transfer function */

#define DRL_TF_MAXORD 8     /* highest order of numerator or denominator */
#define DRL_DELAY_MAX 4000  /* longest transport delay, in samples */
#define DRL_HIST_N 4096     /* input ring: a power of two > delay + order */

/* H(z) = z^-delay * (b0 + b1 z^-1 + ...) / (1 + a1 z^-1 + ...), sample time ts.
 * The description is immutable once built; state lives in drl_lti. */
typedef struct {
    int nb, na;                      /* coefficient counts; a[0] == 1 */
    double b[DRL_TF_MAXORD + 1];
    double a[DRL_TF_MAXORD + 1];
    int delay;                       /* whole samples of input delay */
    double ts;                       /* sample time, s */
} drl_tf;

/* num/den in descending powers of z^-1; den[0] must be non-zero and is
 * normalised to 1. */
drl_status drl_tf_init(drl_tf *tf, const double *num, int nnum,
                       const double *den, int nden, int delay, double ts,
                       drl_err *err);
/* K e^{-theta s}/(tau s + 1), zero-order hold; a fractional part of theta is
 * kept exactly (modified z-transform), the whole part becomes tf->delay. */
drl_status drl_tf_lag1(drl_tf *tf, double k, double tau, double theta,
                       double ts, drl_err *err);
/* K e^{-theta s} wn^2/(s^2 + 2 zeta wn s + wn^2), zero-order hold;
 * theta is rounded to whole samples. */
drl_status drl_tf_lag2(drl_tf *tf, double k, double wn, double zeta,
                       double theta, double ts, drl_err *err);
/* out = f + g (both with one sample time and delay) */
drl_status drl_tf_parallel(drl_tf *out, const drl_tf *f, const drl_tf *g,
                           drl_err *err);
double drl_tf_dcgain(const drl_tf *tf);
/* the model with its time constants f times as long (its roots moved as
 * z -> z^(1/f)), its d.c. gain and its delay kept: an actuator slower
 * (f > 1) or faster than the one identified */
drl_status drl_tf_timescale(drl_tf *out, const drl_tf *in, double f, drl_err *err);
double drl_tf_mag(const drl_tf *tf, double hz); /* |H(e^{j 2 pi f ts})| */
/* H(e^{j 2 pi f ts}), its delay included */
void drl_tf_freq(const drl_tf *tf, double hz, double *re, double *im);
/* arg H(e^{j 2 pi f ts}) in radians, its delay included, in (-pi, pi] */
double drl_tf_phase(const drl_tf *tf, double hz);
int drl_tf_stable(const drl_tf *tf);            /* all poles inside |z|<1 */

/* Direct-form-I history with its own input ring: exact delay, and the
 * output history can be shared by several coefficient sets (bumpless). */
typedef struct {
    double u[DRL_HIST_N];
    double y[DRL_TF_MAXORD + 1];
    unsigned head;
} drl_hist;

/* fill the history as if u0 and y0 had always been applied/observed */
void drl_hist_fill(drl_hist *h, double u0, double y0);
/* push u, compute y with tf's coefficients, keep ny past outputs */
double drl_hist_step(drl_hist *h, const drl_tf *tf, double u, int ny);

typedef struct {
    drl_tf tf;
    drl_hist h;
    double out;
} drl_lti;

drl_status drl_lti_init(drl_lti *s, const drl_tf *tf, drl_err *err);
/* at rest (all zero) or at the steady state of a constant input u0 */
void drl_lti_reset(drl_lti *s, double u0);
double drl_lti_step(drl_lti *s, double u);

/* Step-response measures, MATLAB stepinfo style. */
typedef struct {
    double rise;      /* 10-90 % rise time, s */
    double settle;    /* 2 % settling time from the step, s */
    double overshoot; /* % of the final value */
    double peak;      /* peak output */
    double dcgain;
    double bw3db;     /* frequency where |H| falls to |dcgain|/sqrt 2, Hz */
} drl_stepinfo;

drl_status drl_tf_stepinfo(const drl_tf *tf, drl_stepinfo *si, drl_err *err);
/* The same measures on a sampled response y[0..n-1] (y[0] at the step) of a
 * unit step from y0 to the final value yf; bw3db is not set. */
drl_status drl_stepinfo_signal(const double *y, size_t n, double dt, double y0,
                               double yf, drl_stepinfo *si, drl_err *err);

/* ------------------------------------------------------ simple blocks */

typedef struct { double lo, hi; } drl_sat;
drl_status drl_sat_init(drl_sat *s, double lo, double hi, drl_err *err);
static inline double drl_sat_step(const drl_sat *s, double x)
{
    return x < s->lo ? s->lo : (x > s->hi ? s->hi : x);
}

typedef struct { double up, down, dt, y; int primed; } drl_slew;
/* up, down: largest rise and fall rates, units per second (> 0) */
drl_status drl_slew_init(drl_slew *s, double up, double down, double dt,
                         drl_err *err);
void drl_slew_reset(drl_slew *s, double y0);
double drl_slew_step(drl_slew *s, double x);

typedef enum { DRL_DB_ZERO, DRL_DB_SHIFT } drl_db_kind;
typedef struct { double width; drl_db_kind kind; } drl_deadband;
/* ZERO: |x| < width gives 0, else x (the thesis' alpha block);
 * SHIFT: the output is continuous, x - sign(x) width outside the band. */
drl_status drl_deadband_init(drl_deadband *d, double width, drl_db_kind kind,
                             drl_err *err);
double drl_deadband_step(const drl_deadband *d, double x);

typedef struct { double buf[DRL_DELAY_MAX + 1]; int n; int pos; } drl_delay;
drl_status drl_delay_init(drl_delay *d, int samples, drl_err *err);
void drl_delay_reset(drl_delay *d, double x0);
double drl_delay_step(drl_delay *d, double x);

/* ------------------------------------------------ switched actuator */

typedef enum {
    DRL_ACT_SINGLE,   /* one model */
    DRL_ACT_THESIS,   /* two models run in parallel; sign(alpha) picks the
                         output, so the output jumps when the pick flips */
    DRL_ACT_BUMPLESS  /* one shared output history; only the coefficients
                         change, so the output is continuous */
} drl_act_kind;

typedef struct {
    drl_act_kind kind;
    drl_tf up, down;       /* "increase" and "decrease" models */
    double deadband;       /* |alpha| < deadband counts as alpha = 0 */
    int zero_picks_up;     /* model chosen when alpha == 0 (thesis: 1) */
    /* state */
    drl_lti m_up, m_down;  /* THESIS uses both; SINGLE and BUMPLESS m_up */
    double y;
    int using_up;
    int div, phase;        /* the model runs every div plant steps (ZOH) */
} drl_act;

drl_status drl_act_init_single(drl_act *a, const drl_tf *m, drl_err *err);
drl_status drl_act_init_switched(drl_act *a, drl_act_kind kind,
                                 const drl_tf *up, const drl_tf *down,
                                 double deadband, drl_err *err);
/* Set the plant step; the models' sample time must be a whole multiple. */
drl_status drl_act_set_rate(drl_act *a, double plant_dt, drl_err *err);
void drl_act_reset(drl_act *a, double u0);
/* the output's history at y0 and the input's at u_in (which picks a
 * switched actuator's model): at rest when y0 is u_in's steady state,
 * else on its way toward it.  A log that starts away from the first
 * command's steady state (from rest, or part way up a rise) starts the
 * model where the log is; u_in, what the drive was given before the log,
 * the caller estimates */
void drl_act_reset_to(drl_act *a, double u_in, double y0);
double drl_act_step(drl_act *a, double u);

/* ------------------------------------------------------------- rock */

/* Power laws of Aboujaoude (1991), Tables 6-8:
 *   R     = A1 W^A2 N^A3     (ft/hr)
 *   Pdist = A6 W^A7          (psi)
 *   R/N   = A8 W^A9 N^A10    (in/rev)
 * A4 and A5 are carried as data (stratdata2.txt) and not used. */
/* A compiled law y(W, N): a small stack program, evaluated per step with
 * no tree walk and no allocation.  W in psi, N in rpm. */
typedef enum {
    DRL_OP_CONST, DRL_OP_W, DRL_OP_N, DRL_OP_ADD, DRL_OP_SUB, DRL_OP_MUL,
    DRL_OP_DIV, DRL_OP_POW, DRL_OP_NEG, DRL_OP_LN, DRL_OP_ABS, DRL_OP_MIN,
    DRL_OP_MAX
} drl_opcode;
#define DRL_EXPR_MAX 64   /* instructions */
#define DRL_EXPR_STACK 16
typedef struct {
    int n;
    unsigned char op[DRL_EXPR_MAX];
    double k[DRL_EXPR_MAX]; /* CONST operands */
} drl_expr;

/* checks the program's stack use; rejects what could underflow/overflow */
drl_status drl_expr_check(const drl_expr *e, drl_err *err);
double drl_expr_eval(const drl_expr *e, double w, double n);

typedef struct {
    char name[40];
    double a[11]; /* a[1]..a[10] = A1..A10; a[0] unused */
    /* optional laws replacing the power laws (not owned; NULL: power law) */
    const drl_expr *rop_law, *pdist_law, *rn_law;
} drl_rock;

typedef struct { double rop, pdist, rn; } drl_rockout;

drl_status drl_rock_check(const drl_rock *r, drl_err *err);
/* R/N is R / (5 N) (ft/hr over rpm in in/rev): the R/N law (a8..a10, or
 * rn_law) must agree with the ROP law (a1..a3, or rop_law) within
 * DRL_ROCK_RN_TOL of each other at every point of a working grid (W 1000,
 * 2000, 3000 psi; N 60, 100, 140 rpm).  For power laws that means a8 =
 * a1/5, a9 = a2, a10 = a3 - 1, which Tables 6-8 meet to their printed
 * digits.  Else DRL_EINVAL naming the point and both values. */
#define DRL_ROCK_RN_TOL 0.02
drl_status drl_rock_consistent(const drl_rock *r, drl_err *err);
/* W <= 0 or N <= 0 gives R = R/N = 0 (and Pdist = 0 for W <= 0). */
void drl_rock_eval(const drl_rock *r, double w, double n, drl_rockout *o);

#define DRL_STRATA_MAX 64
/* Layer i spans [top[i], top[i+1]); the last extends downward.  Above the
 * first top the first layer applies.  A stratdata-style sentinel row
 * (depth 999) is simply a last layer.  bottom, when above 0, is where the
 * declared stack ends (layers of a thickness): the simulator goes on in
 * the last rock below it, and the caller may warn. */
typedef struct {
    int n;
    double top[DRL_STRATA_MAX];
    drl_rock rock[DRL_STRATA_MAX];
    double bottom; /* 0: none (drl_strata_clear) */
} drl_strata;

void drl_strata_clear(drl_strata *s);
drl_status drl_strata_add(drl_strata *s, double top, const drl_rock *r,
                          drl_err *err);
drl_status drl_strata_check(const drl_strata *s, drl_err *err);
/* index of the layer at depth d, starting the search from hint */
int drl_strata_find(const drl_strata *s, double d, int hint);
/* stratdata2.txt: rows of 11 numbers (depth, A1..A10); '#' comments.
 * Errors carry name:line:col. */
drl_status drl_strata_parse(drl_strata *s, const char *text, const char *name,
                            drl_err *err);

/* ----------------------------------------------------------- plant */

typedef struct {
    double c0, c1;        /* Prot = Pdist + c0 + c1 N   (325, 1.8443) */
    double droop;         /* bit loading, rpm per psi of Prot; 0 = none */
    double bit_area;      /* in^2, for Teale's MSE */
    double lbf_per_psi;   /* feed pressure to bit load */
    double ftlbf_per_psi; /* rotation pressure to torque */
} drl_plantcfg;

/* The drill: actuators, bit loading and the rock interaction. */
typedef struct {
    drl_act feed, rot;
    drl_plantcfg cfg;
} drl_drill;

typedef struct {
    double feed_cmd, rpm_cmd; /* inputs */
    double feed, rpm;         /* actuator outputs (rpm after droop) */
    double rop, prot, rn, pdist, mse;
    double depth;
    int layer;
} drl_plantsig;

/* What the last evaluation computed, to skip logs when W or N repeat.
 * Reset it before first use and whenever a rock's coefficients change in
 * place (the cache keys on the rock's address, W and N). */
typedef struct {
    const drl_rock *rock;
    double w, lw, pdist, n, rop, rn, nact;
    int rn_from_rop;
    double rn_k;
} drl_plantcache;

void drl_plantcfg_default(drl_plantcfg *c);
void drl_plantcache_reset(drl_plantcache *pc);
/* Prot, R/N, R and MSE from feed W and rotary-actuator output n_act. */
void drl_plant_eval(const drl_plantcfg *c, const drl_rock *r, double w,
                    double n_act, drl_plantsig *s);
/* the simulator's form: leaves s->mse NaN (computed only for logged rows) */
void drl_plant_eval_c(const drl_plantcfg *c, const drl_rock *r, double w,
                      double n_act, drl_plantsig *s, drl_plantcache *pc);
/* One plant step of dt: the actuators take their commands, the layer at
 * the bit is found (s->layer), the plant is evaluated and the bit moves
 * down.  What a driver or a virtual PLC steps; the simulator interleaves
 * its checks and logging between these and keeps its own loop. */
void drl_plant_advance(drl_drill *d, const drl_strata *st, double feed_cmd,
                       double rpm_cmd, double dt, drl_plantsig *s);
/* the plant with effects it lacks (below, after the simulator) */
typedef struct drl_fxstate drl_fxstate;
/* Teale (1965) specific energy, psi; 0 while R < DRL_MSE_ROP_MIN, where
 * the bit is not cutting and the formula has no meaning. */
#define DRL_MSE_ROP_MIN 0.01 /* ft/hr */
double drl_mse(const drl_plantcfg *c, double w, double n, double prot,
               double rop);

/* --------------------------------------------------------------- PIV */

typedef enum {
    DRL_AW_NONE,        /* integrate always (limits still apply) */
    DRL_AW_CLAMP,       /* stop integrating while saturated and the error
                           drives further into saturation */
    DRL_AW_BACKCALC,    /* feed (u_sat - u) / Tt back into the integrator */
    DRL_AW_CONDITIONAL  /* integrate only while |e| <= cond_band */
} drl_aw;

typedef struct {
    double k;             /* overall gain K: scales kp and ki, not kv */
    double kp, ki, kv;    /* u = K (kp e + ki int e) - kv d/dt yf  (Eq. 21) */
    int ki_per_sample;    /* 1: ki acts per controller sample, not per s */
    double tau;           /* 1/(tau s + 1) on y before the velocity term
                             (Figure 49), s; 0 = none.  No effect if kv = 0 */
    double umin, umax;    /* output saturation */
    double imin, imax;    /* integrator limits, output units */
    double preload;       /* integrator value at reset, output units */
    double vmax;          /* |Kv dy/dt| limit (derivative limiting); 0=none */
    drl_aw aw;
    double tt;            /* back-calculation tracking time, s */
    double cond_band;     /* conditional integration band, error units */
    double ts;            /* controller period, s */
} drl_pivcfg;

typedef struct {
    drl_pivcfg c;
    double i;      /* integrator, output units */
    double yf;     /* filtered output */
    double a;      /* filter pole */
    double u, u_unsat;
    int primed;
    int tracking;  /* drl_piv_track was called */
    double track_u;
} drl_piv;

void drl_pivcfg_default(drl_pivcfg *c);
drl_status drl_piv_init(drl_piv *p, const drl_pivcfg *c, drl_err *err);
void drl_piv_reset(drl_piv *p);
/* one controller sample: set-point r, measured output y; returns u */
double drl_piv_step(drl_piv *p, double r, double y);
/* bumpless transfer: the next drl_piv_step sets the integrator so that its
 * output equals u_now (within the integrator limits) and integrates from
 * there on */
void drl_piv_track(drl_piv *p, double u_now);

/* ------------------------------------------------------- supervisor */

typedef enum {
    DRL_LOGIC_PLAIN,   /* Sections 7.2 / 7.3 */
    DRL_LOGIC_SEC74    /* Section 7.4: R/N set-point 0 while in Prot mode */
} drl_logic;

typedef struct {
    double rn_max, rn_set, pr_max, pr_set; /* in/rev, in/rev, psi, psi */
} drl_presets;

typedef struct {
    drl_presets p;
    drl_logic logic;
    int bumpless;      /* track the incoming loop's integrator at a switch */
    int mode;          /* 0 = R/N control, 1 = Prot control */
    int switches;
} drl_sup;

drl_status drl_presets_check(const drl_presets *p, drl_err *err);
drl_status drl_sup_init(drl_sup *s, const drl_presets *p, drl_logic logic,
                        drl_err *err);
void drl_sup_reset(drl_sup *s);
/* update the mode from the measured rn and prot; returns the mode */
int drl_sup_step(drl_sup *s, double rn, double prot);
double drl_sup_rn_setpoint(const drl_sup *s);

/* The closed-loop feed controller: two PIV loops and the supervisor. */
typedef struct {
    drl_piv rn, prot;
    drl_sup sup;
    double ts;     /* controller period (both loops share it) */
    double u;      /* held feed command */
} drl_ctl;

drl_status drl_ctl_init(drl_ctl *c, const drl_pivcfg *rn,
                        const drl_pivcfg *prot, const drl_presets *p,
                        drl_logic logic, int bumpless, drl_err *err);
void drl_ctl_reset(drl_ctl *c);
double drl_ctl_step(drl_ctl *c, double rn, double prot);

/* -------------------------------------------------------- schedules */

#define DRL_SCHED_MAX 256
/* piecewise-constant: value v[i] from x[i] (time s or depth ft) on */
typedef struct {
    int n;
    int by_depth;
    double x[DRL_SCHED_MAX], v[DRL_SCHED_MAX];
} drl_sched;

drl_status drl_sched_init(drl_sched *s, int by_depth, const double *x,
                          const double *v, int n, drl_err *err);
double drl_sched_at(const drl_sched *s, double x, int *hint);

/* -------------------------------------------------------- simulator */

/* One recorded row; also the CSV columns, in this order and these units. */
typedef struct {
    double t, depth, feed_cmd, feed, rpm_cmd, rpm, rop, prot, rn, mode, mse;
} drl_row;
#define DRL_NCOLS 11
extern const char *const drl_col_names[DRL_NCOLS];
extern const char *const drl_col_units[DRL_NCOLS];
extern const char *const drl_col_words[DRL_NCOLS]; /* "rotation pressure Prot" */
double drl_row_get(const drl_row *r, int col);
/* byte offset of each column in drl_row, for loops over many rows */
extern const size_t drl_col_offset[DRL_NCOLS];
static inline double drl_row_col(const drl_row *r, size_t off)
{
    return *(const double *)(const void *)((const char *)r + off);
}
int drl_col_index(const char *name); /* -1 when unknown */

/* Each logged row covers the plant steps since the row before it; its
 * envelope holds, per signal from feed_cmd on, the least and greatest
 * value over those steps (as an oscilloscope decimates), so peaks and
 * troughs do not depend on the logging interval.  float: 7 digits, far
 * beyond the model's, rounded outward (lo down, hi up) so that an
 * envelope never hides an extreme; 72 bytes a row instead of 144. */
#define DRL_ENV_COL0 2 /* t and depth only grow: their rows are their extremes */
#define DRL_NENV (DRL_NCOLS - DRL_ENV_COL0)
typedef struct {
    float lo[DRL_NENV], hi[DRL_NENV];
} drl_env;

/* A run's record: its logged rows, their envelopes, and the whole run's
 * extremes at the full rate.
 *
 * Fixed (drl_rec_init): cap rows in memory, no envelopes; a full record
 * stops the run with DRL_ENOMEM.  Growing (drl_rec_init_grow): rows and
 * envelopes grow in chunks (outside the step: at most log2 of the run's
 * rows reallocations) up to mem_max bytes; past that the whole record
 * moves to two unlinked temporary files in tmpdir and only a chunk stays
 * in memory, so a 10 h run at 10 ms (3.6 M rows, 576 MB) keeps a few MB
 * resident.  drl_rec_finish then maps the files read-only: rows and env
 * point at all n rows again, whichever way they were kept, and the pages
 * are the kernel's clean page cache, not the process's memory. */
typedef struct {
    size_t n, cap;
    drl_row *rows;
    drl_env *env;                     /* NULL: none (a row is its own) */
    double lo[DRL_NCOLS], hi[DRL_NCOLS]; /* every plant step of the run */
    int has_ext;                      /* lo/hi hold the run's extremes */
    /* growing records */
    size_t mem_max;                   /* bytes in memory; 0: fixed */
    const char *tmpdir;               /* NULL: $TMPDIR, else /tmp */
    FILE *frows, *fenv;               /* the spill files, once spilled */
    size_t nfile;                     /* rows written to them */
    size_t maplen_rows, maplen_env;   /* mapped by drl_rec_finish */
} drl_rec;

/* the memory a growing record keeps before it spills, by default */
#define DRL_REC_MEM_MAX (32u << 20)

drl_status drl_rec_init(drl_rec *r, size_t cap, drl_err *err);
/* an empty growing record (allocates nothing yet); mem_max 0: default */
void drl_rec_init_grow(drl_rec *r, size_t mem_max, const char *tmpdir);
/* append a row with the extremes since the previous row (lo, hi: DRL_NENV
 * values each, or NULL: the row's own); DRL_ENOMEM when a fixed record is
 * full or memory runs out, DRL_EIO when a spill file cannot be written */
drl_status drl_rec_push(drl_rec *r, const drl_row *row, const double *lo,
                        const double *hi, drl_err *err);
/* after the run: every row readable through rows (and env); DRL_EIO when
 * the spill files cannot be flushed or mapped */
drl_status drl_rec_finish(drl_rec *r, drl_err *err);
int drl_rec_spilled(const drl_rec *r);
/* rows [i0, i1) of a finished record are not needed for now: a mapped
 * record gives their pages back (they are read again on demand) */
void drl_rec_release(const drl_rec *r, size_t i0, size_t i1);
void drl_rec_free(drl_rec *r);

/* A row sink, called for each recorded row (CSV streaming, progress...).
 * Returning non-zero stops the run with DRL_EIO. */
typedef int (*drl_sink_fn)(void *ctx, const drl_row *row);

typedef struct {
    double dt;          /* plant step, s (default 1/400) */
    double t_max;       /* time limit, s */
    double depth_stop;  /* stop when depth >= this (ft); <= 0: none */
    double d0;          /* start depth, ft */
    int decim;          /* record every decim-th plant step */
    double rpm_set;     /* closed loop: the operator's rpm set-point */
    /* a frequency sweep's probe: inject_amp sin(2 pi inject_hz (t - t0))
     * psi added to the feed command at the actuator, from inject_t0 on
     * (the logged feed_cmd stays the controller's); amp 0: none */
    double inject_amp, inject_hz, inject_t0;
    /* sensor noise: white, Gaussian, of these standard deviations (in/rev,
     * psi) on the R/N and Prot the controller reads; the log keeps the
     * plant's own.  The same seed gives the same noise. 0: none */
    double noise_rn, noise_prot;
    unsigned noise_seed;
} drl_simcfg;

typedef enum { DRL_STOP_DEPTH, DRL_STOP_TIME } drl_stop;

/* longest run, in plant steps (80 years at 400 Hz) */
#define DRL_STEPS_MAX 1e12

typedef struct {
    drl_simcfg cfg;
    drl_drill drill;
    const drl_strata *strata;
    drl_ctl *ctl;                 /* closed loop when not NULL */
    const drl_sched *feed_sched;  /* open loop feed_cmd (when ctl NULL) */
    const drl_sched *rpm_sched;   /* rpm_cmd schedule (else cfg.rpm_set) */
    int ctl_div;                  /* plant steps per controller sample */
    /* run state */
    double t;
    long k;
    drl_plantsig s;
    drl_plantcache pc;
    int mode;
    drl_stop stopped_by;
    uint64_t rng;                 /* the sensor noise's, from noise_seed */
    /* extremes since the last logged row, at the plant rate (with a
     * record) */
    double env_lo[DRL_NENV], env_hi[DRL_NENV];
    /* effects in the loop (drl_sim_effects; borrowed), NULL: none */
    drl_fxstate *fx;
    drl_plantcfg fxcfg;           /* the plant's configuration with them */
    double sensed[DRL_NCOLS];     /* what the sensors read, step by step */
} drl_sim;

void drl_simcfg_default(drl_simcfg *c);
/* The drill is copied; strata, ctl and schedules are borrowed. */
drl_status drl_sim_init(drl_sim *sim, const drl_simcfg *cfg,
                        const drl_drill *drill, const drl_strata *strata,
                        drl_ctl *ctl, const drl_sched *feed_sched,
                        const drl_sched *rpm_sched, drl_err *err);
void drl_sim_reset(drl_sim *sim);
/* Effects in the loop, after drl_sim_init (which leaves none): the
 * controller reads the sensed rn and prot (gain, offset, delay), the
 * plant runs the command, actuator and rock effects; the log keeps the
 * plant's true signals, as with sensor noise.  fx (borrowed, one per
 * simulator) must be initialised at the simulator's dt; NULL: none
 * again.  Resets the run. */
drl_status drl_sim_effects(drl_sim *sim, drl_fxstate *fx, drl_err *err);
/* rows the recorder needs for the whole run */
size_t drl_sim_rows_needed(const drl_sim *sim);
/* Runs to a stop condition.  rec and sink may be NULL.  A full fixed
 * recorder stops the run with DRL_ENOMEM (size it with
 * drl_sim_rows_needed); a growing one is left for drl_rec_finish.  With a
 * record, every plant step goes into the envelopes and the extremes. */
drl_status drl_sim_run(drl_sim *sim, drl_rec *rec, drl_sink_fn sink,
                       void *ctx, drl_err *err);

/* ---------------------------------------------------------- effects */

/* Blocks a model may lack, each with its parameters:
 *   gain       p0: factor on a sensor channel (measured = g model)
 *   offset     p0: bias on a sensor channel (measured = model + b)
 *   delay      p0: transport delay of a sensor channel, s
 *   slew_limit p0, p1: largest rise and fall rates of an actuator
 *              output (feed psi/s or rpm/s)
 *   deadband   p0: backlash width on an actuator's command (psi or rpm)
 *   asymmetric_lag p0, p1: extra lag on an actuator output for rises and
 *              falls, s
 *   droop      p0: rotary speed lost per psi of Prot, rpm/psi
 *   wear       p0: penetration decays as exp(-p0 footage), per ft
 *   rock_band  p0, p1, p2: from p0 to p1 ft the penetration (rop, rn)
 *              is p2 times the declared rock's
 *   command_delay p0: transport delay of an actuator's command (on
 *              feed_cmd or rpm_cmd), s: the drive acts late, so every
 *              channel downstream of it is late, where a sensor delay
 *              shifts one reading */
typedef enum {
    DRL_FX_GAIN, DRL_FX_OFFSET, DRL_FX_DELAY, DRL_FX_SLEW, DRL_FX_DEADBAND,
    DRL_FX_ASYM_LAG, DRL_FX_DROOP, DRL_FX_WEAR, DRL_FX_ROCK_BAND,
    DRL_FX_CMD_DELAY, DRL_NFX
} drl_fx_kind;
#define DRL_FX_MAXP 3

typedef struct {
    drl_fx_kind kind;
    int channel;               /* the drl_row column it acts on */
    double p[DRL_FX_MAXP];
} drl_fx;

const char *drl_fx_name(int kind);
int drl_fx_find(const char *name);        /* -1 when unknown */
int drl_fx_nparams(int kind);
const char *drl_fx_param(int kind, int i); /* "g", "up", ... */
/* the channels an effect can act on */
int drl_fx_applies(int kind, int channel);

/* The effects compiled for stepping, all but the sensors' delay lines:
 * what a caller needs that shifts whole recorded series itself
 * (drl_replay).  Of two effects of a kind on one channel the last
 * counts.  Index 0 is the feed, 1 the rotary. */
typedef struct {
    double dt;                       /* plant step, s */
    double k[2];                     /* d.c. gains on the actuator outputs */
    double db[2], bl[2];             /* command backlash: width, state */
    int slew[2], asym[2], primed[2];
    double up[2], down[2];           /* slew: largest move a step */
    double a_up[2], a_down[2];       /* asymmetric lag: filter gains a step */
    double y_slew[2], y_asym[2];
    int droop_set;
    double droop;                    /* rpm per psi, as drl_plantcfg's */
    double wear, band_top, band_bottom, band_f, d_first;
    double g[DRL_NCOLS], b[DRL_NCOLS]; /* sensors: reading = g v + b */
    double delay[DRL_NCOLS];         /* sensors' delays, s */
    double cdelay[2];                /* commands' delays, s */
    int on_actuators;                /* any effect on commands or outputs */
    int on_sensors;                  /* any gain, offset or delay */
} drl_fxcore;

/* feed_gain, rot_gain: factors on the actuators' outputs (0 = 1);
 * DRL_EINVAL for an effect on a channel it does not act on, a parameter
 * not finite, or a negative delay, rate, width, lag, droop or wear */
drl_status drl_fxcore_init(drl_fxcore *c, const drl_fx *fx, int nfx,
                           double feed_gain, double rot_gain, double plant_dt,
                           drl_err *err);
/* at rest on these commands and at this depth (where wear starts); the
 * slew and lag states take the actuators' first outputs */
void drl_fxcore_reset(drl_fxcore *c, double feed_cmd, double rpm_cmd,
                      double depth);
/* the commands through the backlash, in place */
void drl_fx_command(drl_fxcore *c, double *feed_cmd, double *rpm_cmd);
/* one plant step of the actuators on (backlashed) commands: their
 * outputs with gain, slew limit and asymmetric lag, into *w and *n */
void drl_fx_actuators(drl_fxcore *c, drl_drill *d, double feed_cmd,
                      double rpm_cmd, double *w, double *n);
/* the plant's configuration with the droop effect in it */
void drl_fx_plantcfg(const drl_fxcore *c, drl_plantcfg *pc);
/* the penetration's factor at this depth: wear and rock band */
double drl_fx_penetration(const drl_fxcore *c, double depth);
/* a delay of tau as whole plant steps and a fraction, as both engines
 * step it; a delay meant as whole steps stays whole despite rounding */
void drl_fx_delay_split(double tau, double plant_dt, long *whole, double *frac);
/* a sensor's reading of v on drl_row column col, its delay aside */
static inline double drl_fx_reading(const drl_fxcore *c, int col, double v)
{
    return c->g[col] * v + c->b[col];
}

/* The per-step engine: the effects with the sensors' delay lines, fixed
 * size, nothing allocated.  A delay line holds DRL_FX_DELAY_STEPS plant
 * steps (10 s at 400 Hz); a longer delay is refused at init.  A delay of
 * D plant steps reads D steps back, interpolated linearly between two
 * steps when D is not whole; before the first reading the line holds the
 * first.  Lines are float, as a recorded log or a PLC's REAL. */
#define DRL_FX_RING 4096          /* a power of two */
#define DRL_FX_DELAY_STEPS 4000   /* at most DRL_FX_RING - 2 */
#define DRL_FX_NLINES 5           /* feed, rpm, rop, prot, rn */
struct drl_fxstate {
    drl_fxcore c;
    drl_plantcache pc;
    int nlines, primed;
    int line_col[DRL_FX_NLINES];
    long line_whole[DRL_FX_NLINES];  /* delay: whole steps and fraction */
    double line_frac[DRL_FX_NLINES];
    unsigned head;
    float line[DRL_FX_NLINES][DRL_FX_RING];
    /* the commands' delay lines (command_delay), stepped every plant
     * step before the backlash */
    int cprimed;
    long cline_whole[2];
    double cline_frac[2];
    unsigned chead;
    float cline[2][DRL_FX_RING];
};

drl_status drl_fxstate_init(drl_fxstate *s, const drl_fx *fx, int nfx,
                            double feed_gain, double rot_gain, double plant_dt,
                            drl_err *err);
/* at rest on these commands and at this depth; the delay lines empty.
 * The drill's actuators are the caller's to reset. */
void drl_fxstate_reset(drl_fxstate *s, double feed_cmd, double rpm_cmd,
                       double depth);
/* One plant step with the effects: as drl_plant_advance (dt must be the
 * init's plant_dt); s gets the true signals, the commands as given. */
void drl_plant_advance_fx(drl_drill *d, const drl_strata *st, drl_fxstate *fx,
                          double feed_cmd, double rpm_cmd, double dt,
                          drl_plantsig *s);
/* What the sensors read at this step: gain, offset and delay on the true
 * signals, into row[] by drl_row column (t and mode are not touched).
 * Call it once every plant step: each call moves the delay lines on. */
void drl_fx_sense(drl_fxstate *fx, const drl_plantsig *s, double *row);

/* A whole regular text file, NUL-terminated, at most max bytes (the
 * caller frees).  DRL_EIO: cannot be read or not a regular file;
 * DRL_EPARSE: it holds a NUL byte; DRL_ENOMEM. */
char *drl_read_text(const char *path, size_t max, size_t *len, drl_err *err);

/* CSV: header "t,depth,..." then one line per row. */
int drl_csv_header(FILE *f);
int drl_csv_row(FILE *f, const drl_row *r);
int drl_csv_sink(void *file, const drl_row *row); /* a drl_sink_fn */

/* ------------------------------------------------- signal queries */

/* over rows whose x (time or depth column) lies in [x0, x1].
 * max and min take each row's envelope: exact at the plant rate over
 * (t of the row before the first in the window, t of the last in it],
 * that is, to within one logging interval at the window's start; a window
 * holding every row gives the run's own extremes (rec lo/hi).  mean is
 * the sample mean of the logged rows, time_above counts each logged row
 * for the interval to the next, first_cross looks at logged rows. */
typedef struct {
    int xcol;
    double x0, x1;
} drl_window;

double drl_q_mean(const drl_rec *r, int col, drl_window w);
double drl_q_max(const drl_rec *r, int col, drl_window w);
double drl_q_min(const drl_rec *r, int col, drl_window w);
/* seconds spent with col > level in the window */
double drl_q_time_above(const drl_rec *r, int col, double level, drl_window w);
/* first value of xcol where col crosses from below to >= level after x0;
 * NAN when it never does */
double drl_q_first_cross(const drl_rec *r, int col, double level, int xcol,
                         double x0);

#endif
