/*
 * drl_meas.h - measured drill logs: CSV in, mapped to the model's
 * signals, resampled onto a uniform index, and cut into holes.
 *
 * Rules, as in drl.h: no globals, no printing, no exit(); errors return as
 * drl_status with a message that names the place: "file:line:col: ..." for
 * a cell, "file:line: ..." for a row, "file: ..." for the whole log.
 *
 * Ownership: drl_meas_read allocates the series; drl_meas_free releases
 * them.  Memory is bounded by the resampled series (4 bytes a sample and
 * channel) and opts->max_samples; the file itself streams through one
 * line at a time, so a long log with many unused columns costs nothing
 * more, and a line is read no further than DRL_MEAS_LINE_MAX bytes (a
 * longer one is an error at its line number).
 */
#ifndef DRL_MEAS_H
#define DRL_MEAS_H

#include <signal.h>
#include <stdio.h>

#include "drl.h"
#include "par/drl_par.h"

#define DRL_MEAS_MAXCH 16
#define DRL_MEAS_NAME 64
#define DRL_MEAS_LINE_MAX 65536 /* bytes in a line, before its LF or CRLF */

/* A log's signals: the model's own (drl_row columns, below DRL_NCOLS) and
 * two that real logs carry where the model has pressures: weight on bit
 * (lbf) and rotary torque (ft*lbf).  The drill's declared constants
 * (drl_plantcfg's lbf_per_psi, ftlbf_per_psi) carry them to feed pressure
 * and Prot (drl_depth_inputs), so a log in WOB and torque and a model in
 * psi meet through constants the report names. */
enum { DRL_MEAS_WOB = DRL_NCOLS, DRL_MEAS_TORQUE, DRL_MEAS_NSIG };
/* "wob", "torque", else drl_col_names[signal]; NULL out of range */
const char *drl_meas_signal_name(int signal);
/* "lbf", "ft*lbf", else drl_col_units[signal] */
const char *drl_meas_signal_unit(int signal);
/* the signal of a name (a drl_row column or wob/torque), or -1 */
int drl_meas_signal_find(const char *name);

typedef struct {
    char column[DRL_MEAS_NAME]; /* the header's name for it */
    int signal;                 /* a drl_row column, or DRL_MEAS_WOB/TORQUE */
    double scale, offset;       /* signal = scale * cell + offset */
} drl_meas_chan;

/* When a row's commands act, against the row's readings.  drl's
 * simulator (and a generated log) records a row's readings one plant
 * sample after its commands went out: they already respond to them, as
 * drl_replay assumes.  A field loop reads first and writes the command it
 * computes from those readings after: its readings respond to the
 * commands up to the row before, and replayed as they are, the model
 * would lead the log by a period. */
typedef enum {
    DRL_MEAS_CMD_BEFORE,  /* commands before the readings: kept as read */
    DRL_MEAS_CMD_AFTER,   /* written after the readings: the command
                             channels (feed_cmd, rpm_cmd) are moved one
                             row later, the first row's held from the
                             log's start */
    DRL_MEAS_CMD_AUTO     /* AFTER for a drl field log (DRL_MEAS_FIELD_LOG),
                             else BEFORE */
} drl_meas_cmd;

/* the test of a drl field log: a header with all three of the field
 * loop's own columns, which no simulated or generated log carries */
#define DRL_MEAS_FIELD_COLS {"ctl_feed", "written", "late_ms"}

typedef struct drl_meas_opts drl_meas_opts;

/* What a depth log does with a row whose depth does not pass the deepest
 * so far: the bit pulled back, reamed or re-entered the hole */
typedef enum {
    DRL_MEAS_REPEATS_DEEPEST, /* dropped: only new footage is kept (the
                                 default); counted in dropped_repeat */
    DRL_MEAS_REPEATS_ERROR    /* an error at the row (a time index always) */
} drl_meas_repeats;

/* A row filter: a small stack program over the row's mapped signals,
 * evaluated on each row's scaled values (in the core's units, NaN for a
 * missing cell); a comparison that reads a missing value is unknown
 * (NaN), and a row is kept only when the result is surely true (not 0,
 * not NaN: unknown stays unknown through not, and, or unless the other
 * side decides).
 * The language compiles 'where:' to it. */
typedef enum {
    DRL_MW_NUM, DRL_MW_SIG, DRL_MW_NEG, DRL_MW_NOT, DRL_MW_ADD, DRL_MW_SUB,
    DRL_MW_MUL, DRL_MW_DIV, DRL_MW_LT, DRL_MW_LE, DRL_MW_GT, DRL_MW_GE,
    DRL_MW_EQ, DRL_MW_NE, DRL_MW_AND, DRL_MW_OR
} drl_meas_wop;
#define DRL_MEAS_WHERE_MAX 64
#define DRL_MEAS_WHERE_DEPTH 16  /* values on its stack at most */
typedef struct {
    int n;                      /* 0: every row is kept */
    unsigned char op[DRL_MEAS_WHERE_MAX];
    double k[DRL_MEAS_WHERE_MAX]; /* NUM: the number; SIG: the signal */
} drl_meas_where;
/* the program is well formed (one value left, stack bounded) and reads
 * only signals o maps */
drl_status drl_meas_where_check(const drl_meas_where *w, const drl_meas_opts *o,
                                drl_err *err);
/* sig[DRL_MEAS_NSIG]: the row's signals */
double drl_meas_where_eval(const drl_meas_where *w, const double *sig);

/* rows whose steps give the grid step (their median): the reader holds
 * this many before it writes its first sample */
#define DRL_MEAS_STEP_ROWS 256

struct drl_meas_opts {
    int skip;                   /* preamble lines before the header */
    char sep;                   /* ',' (default), ';' or '\t' */
    char index[DRL_MEAS_NAME];  /* the time (or depth) column */
    int by_depth;               /* the index is depth (ft), not time (s) */
    double index_scale;         /* index unit -> s or ft (1; 0.001 for ms) */
    int nch;
    drl_meas_chan ch[DRL_MEAS_MAXCH];
    char missing[16];           /* this text in a cell is a missing value
                                   (an empty cell always is); "NA" */
    double step;                /* resample to this step (s or ft); 0: the
                                   median step of the log's first rows */
    double max_gap;             /* longest run of missing values bridged by
                                   interpolation (s or ft); 0: 10 steps */
    size_t max_samples;         /* refuse longer logs (bounded memory) */
    drl_meas_cmd commands;      /* DRL_MEAS_CMD_BEFORE (default): as read */
    drl_meas_repeats repeats;   /* a depth index's repeated or backward rows */
    drl_meas_where where;       /* rows kept (n 0: all) */
};

typedef struct {
    size_t n;                   /* samples on the uniform index */
    double x0, dx;              /* index of sample i: x0 + i dx */
    int by_depth;
    int nch;
    int signal[DRL_MEAS_MAXCH];
    float *v[DRL_MEAS_MAXCH];   /* NaN where missing */
    size_t rows;                /* data rows read */
    size_t missing;             /* cells read as missing */
    int field_log;              /* the header is a drl field log's */
    int cmd_shift;              /* rows the command channels were moved
                                   later (0 or 1): see drl_meas_cmd */
    size_t dropped_repeat;      /* depth rows that added no footage */
    size_t dropped_where;       /* rows the where filter dropped: their
                                   samples are missing, never bridged */
    int ignored_columns;        /* header cells neither index nor mapped */
    double row_step;            /* the log's own step: the median of its
                                   first rows' (s or ft) */
    double jitter;              /* mean |step - row_step| of its rows
                                   (steps past 2 row_steps are gaps) */
    size_t cap;
} drl_meas;

void drl_meas_opts_default(drl_meas_opts *o);
/* add a channel: column -> signal, with scale and offset */
drl_status drl_meas_map(drl_meas_opts *o, const char *column, int signal,
                        double scale, double offset, drl_err *err);
/* name labels the messages (the path, usually) */
drl_status drl_meas_read_file(drl_meas *m, FILE *f, const char *name,
                              const drl_meas_opts *o, drl_err *err);
/* a regular file only: a device, a FIFO or a folder is DRL_EIO, found
 * without blocking on it */
drl_status drl_meas_read(drl_meas *m, const char *path,
                         const drl_meas_opts *o, drl_err *err);
void drl_meas_free(drl_meas *m);

/* A log's header, read by the rules of drl_meas_read (BOM, CRLF, o->skip,
 * o->sep, quotes; blank lines before it): the names trimmed and unquoted,
 * "" for a blank cell.  What reads a log by its header's names (load_log)
 * sees what data sees. */
typedef struct {
    int n;
    char **name;
    int line;                   /* its line number */
} drl_meas_header;
drl_status drl_meas_header_file(drl_meas_header *h, FILE *f, const char *name,
                                const drl_meas_opts *o, drl_err *err);
/* a regular file only, as drl_meas_read */
drl_status drl_meas_read_header(drl_meas_header *h, const char *path,
                                const drl_meas_opts *o, drl_err *err);
void drl_meas_header_free(drl_meas_header *h);
/* the series of a signal, or NULL */
const float *drl_meas_series(const drl_meas *m, int signal);

/* A hole: a stretch of new footage, from where the bit starts to cut to
 * where it reaches the hole's deepest point (a cleaning pass after it,
 * retract and return, adds no footage and is left out).  Holes are told
 * apart by the bit returning to the collar (depth near zero). */
typedef struct {
    size_t i0, i1;              /* samples [i0, i1] */
    double d0, d1;              /* depth at both ends, ft */
} drl_hole;

/* surface: depth at or below which the bit is out of the hole (ft);
 * min_footage: shorter stretches are not holes (ft) */
drl_status drl_meas_holes(const drl_meas *m, double surface, double min_footage,
                          drl_hole *out, int max, int *n, drl_err *err);

/* ------------------------------------------------------ by depth */

/* The drilling process sample by sample, as a depth-domain analysis
 * (compare, explain, fit) sees it: the rock laws R = a1 W^a2 N^a3 and
 * Prot = a6 W^a7 + c0 + c1 N hold at each depth with no dynamics, so a
 * log indexed by depth (an MWD log) or by time with a depth channel
 * serves alike.  W is the log's feed pressure, else its weight on bit
 * over the drill's lbf_per_psi; Prot the log's, else its torque over
 * ftlbf_per_psi. */
typedef struct {
    size_t n;
    float *depth;             /* ft */
    float *w;                 /* W, psi */
    float *rpm;               /* N, rpm */
    float *rop;               /* R, ft/hr */
    float *prot;              /* Prot, psi; NULL when the log has neither
                                 prot nor torque */
    float *rn;                /* R/N, in/rev; NULL when the log has none */
    int w_from_wob, prot_from_torque;
    double lbf_per_psi, ftlbf_per_psi; /* the constants used */
    size_t usable;            /* samples drl_depth_usable takes */
} drl_depthlog;

/* the arrays are allocated (drl_depth_free); errors name what the log
 * lacks: a depth, a rop, a feed or wob, a rpm channel, or a constant */
drl_status drl_depth_inputs(drl_depthlog *dl, const drl_meas *m,
                            const drl_plantcfg *cfg, drl_err *err);
void drl_depth_free(drl_depthlog *dl);
/* an empty log of n samples to fill (a generator's, a test's): depth, w,
 * rpm and rop, prot when asked, rn when asked; DRL_ENOMEM frees them */
drl_status drl_depth_alloc(drl_depthlog *dl, size_t n, int with_prot,
                           int with_rn, drl_err *err);
/* depth, W, N and R finite, W, N, R above zero: a sample the rock laws
 * (and their logarithms) can be judged on */
static inline int drl_depth_usable(const drl_depthlog *dl, size_t i)
{
    return dl->depth[i] == dl->depth[i] && dl->w[i] > 0 && dl->rpm[i] > 0 &&
           dl->rop[i] > 0 && dl->w[i] < 1e30f && dl->rpm[i] < 1e30f &&
           dl->rop[i] < 1e30f;
}

/* ------------------------------------------------------ effects */

/* the effects (drl_fx, DRL_FX_*) are the plant's: drl.h */

typedef enum {
    DRL_REPLAY_COMMANDS,  /* inputs feed_cmd, rpm_cmd: the actuators run */
    DRL_REPLAY_ACTUATORS  /* inputs feed, rpm as measured: the rock only */
} drl_replay_mode;

#define DRL_MODEL_MAXFX 16
/* The model's own parameters: the actuators' d.c. gains (factors on
 * their outputs), the rotation pressure's c0 (psi) and c1 (psi per rpm),
 * the bit-loading droop (rpm per psi), the actuators' time scales
 * (factors on every time constant of both their models, up and down:
 * drl_tf_timescale; their delays kept) and a factor on every layer's
 * penetration (R and R/N: the rock a little harder or softer than
 * declared).  These are explain's refits: candidates beside the effects
 * ("the model is off: feed tau 0.9 s -> 1.0 s"), which an effect must
 * beat.  A model's free list, when given, names the refits explain may
 * try; by default it tries those drl_free_is_refit names. */
enum { DRL_FREE_FEED_GAIN, DRL_FREE_ROT_GAIN, DRL_FREE_C0, DRL_FREE_C1,
       DRL_FREE_DROOP, DRL_FREE_FEED_TAU, DRL_FREE_ROT_TAU, DRL_FREE_ROCK,
       DRL_NFREE };
/* "feed_gain", "rot_gain", "c0", "c1", "droop", "feed_tau", "rot_tau",
 * "rock_factor" */
const char *drl_free_name(int id);
int drl_free_find(const char *name); /* -1 when unknown */
/* the refits explain tries when the model names none: all but droop
 * (the droop effect is the same parameter) */
static inline int drl_free_is_refit(int id)
{
    return id >= 0 && id < DRL_NFREE && id != DRL_FREE_DROOP;
}

/* Where a replay starts the actuators (and the backlash, slew and lag
 * states after them) */
typedef enum {
    DRL_INIT_AUTO,    /* for an actuator whose output the log has: at the
                         log's first output (as LOGGED), with the input
                         it had before the log estimated from the first
                         stretch (between at rest there and the first
                         command held long); else STEADY.  The default */
    DRL_INIT_STEADY,  /* at the steady state of the first command */
    DRL_INIT_LOGGED   /* at rest at the log's first outputs (the mean of
                         its first 3 finite samples, read back through the
                         sensor effects): a log from rest under a command
                         starts where it is */
} drl_meas_init;

/* a drive's start as replay estimated it, with what it was estimated
 * from (drl_model.start_memo) */
typedef struct {
    drl_tf up, down;
    int kind, div;
    const float *u, *y;
    size_t n;
    long sub;
    double k, b, y0, u0, u_in;
    int steady;
} drl_start_memo;

/* a model to replay: the drill (copied: its blocks keep state), the
 * stratigraphy (borrowed) and the effects added to it */
typedef struct {
    drl_drill drill;
    const drl_strata *strata;
    drl_replay_mode mode;
    double d0;                 /* start depth when the log has none, ft */
    double feed_gain, rot_gain;/* factors on the actuators' outputs; 0 = 1 */
    double feed_tau, rot_tau;  /* factors on the actuators' time constants
                                  (drl_tf_timescale of the drill's models,
                                  which stay as declared); 0 = 1 */
    double rock_factor;        /* factor on every layer's R and R/N; 0 = 1 */
    drl_meas_init initial;     /* DRL_INIT_AUTO (0) */
    /* replay's memo of each drive's estimated start (DRL_INIT_AUTO): the
     * estimate is a function of the drive's models and the log alone, and
     * explain replays one log hundreds of times with the drives as they
     * were.  Its whole key is checked, so it needs no initialising */
    drl_start_memo start_memo[2];
    int nfree;                 /* the refits explain may try (none: those
                                  drl_free_is_refit names); by depth, c0
                                  and c1 fitted first */
    int free_id[DRL_NFREE];
    int nfx;
    drl_fx fx[DRL_MODEL_MAXFX];
    /* called every 4096 samples of a replay with the samples done of the
     * log's; a non-zero return stops the replay (DRL_ESTOP, "interrupted").
     * NULL: none */
    int (*progress)(void *ctx, size_t done, size_t total);
    void *progress_ctx;
} drl_model;
double drl_model_get(const drl_model *md, int id);
void drl_model_set(drl_model *md, int id, double v);
/* the slowest time constant (s) of an actuator's declared model (a = 0
 * feed, 1 rotary; down = 0 its increase model, 1 its decrease model),
 * from its slowest real pole; NaN when it has none.  With the model's
 * time factor: what "feed tau 0.9 s -> 1.0 s" reports */
double drl_model_tau(const drl_model *md, int a, int down);

/* A stretch of a log: samples whose time (by_depth 0) or depth (1) lies
 * in [a, b].  A depth window on a time log takes the samples from the
 * first at or past a to the last before the depth passes b.  The view
 * borrows m's series (never freed itself); its x0, n and series start at
 * the window.  Errors: a window that is empty, reversed, outside the log
 * ("window: time 50 s .. 60 s lies outside the log's 0 s .. 48 s"), or
 * by depth on a log with no depth channel. */
drl_status drl_meas_window(const drl_meas *m, int by_depth, double a, double b,
                           drl_meas *view, drl_err *err);

/* Runs the model on the log's inputs (a time-indexed log whose step is a
 * whole number of 2.5 ms plant steps).  out[col], when not NULL, receives
 * the model's value of that signal at every sample (m->n floats).  The
 * depth comes from the log when it has a depth channel.  Allocates
 * nothing. */
drl_status drl_replay(drl_model *md, const drl_meas *m, float *const out[DRL_NCOLS],
                      drl_err *err);

/* ------------------------------------------------------ comparison */

#define DRL_WHITE_LAGS 25
typedef struct {
    size_t n;                  /* samples compared (both finite) */
    double rmse, fit, bias, maxerr; /* fit: MATLAB compare's NRMSE %% */
    double noise;              /* the log's noise floor (std), estimated */
    /* resid: autocorrelation at lags 1..25, cross-correlation with each
     * input at -25..25, and the 99 %% band +-2.58/sqrt(n) */
    double acf[DRL_WHITE_LAGS + 1];
    double band;
    int nout_acf;              /* lags outside the band */
    int acf_out[DRL_WHITE_LAGS];
    int ninputs;
    int input[2];              /* drl_row columns */
    double ccf[2][2 * DRL_WHITE_LAGS + 1];
    int nout_ccf[2];
    int ccf_out[2][2 * DRL_WHITE_LAGS + 1];
} drl_fitstat;

/* the model's series y_model against the log's channel col */
drl_status drl_compare(const drl_meas *m, int col, const float *y_model,
                       const int *inputs, int ninputs,
                       const float *const *input_series, drl_fitstat *st,
                       drl_err *err);
/* the noise floor of a series: the trimmed spread of its second
 * differences (white noise of std s gives second differences of std
 * s sqrt 6) over its readings (a held sample, repeated until the logger
 * reads again, is one reading: drl_sampling), and never below a
 * quantised log's LSB / sqrt 12 */
double drl_noise_floor(const float *y, size_t n);

/* How a channel was sampled, from the series alone: a slow logger's held
 * samples (runs of equal values), a coarse converter's quantisation step,
 * and the noise's own correlation from sample to sample.  n samples of
 * it carry about n * neff_ratio independent errors: what BIC counts. */
typedef struct {
    double rows_per_reading; /* samples a reading: the logger's hold (a run
                                k holds long, k readings that happened to
                                be equal, counts k); 1 when every sample
                                is a new reading */
    int held;                /* 1: the runs are the logger's holds (at
                                least 1.5 samples a reading) */
    double lsb;              /* the step the values lie on; 0 when they
                                lie on none (not quantised) */
    double rho;              /* lag-1 correlation of the noise between
                                readings (from the variances of
                                differences over one and two readings: 1 +
                                rho their ratio), 0 .. 0.95; 0 on a held
                                channel, whose reads are taken as
                                independent */
    double noise;            /* drl_noise_floor's */
    double neff_ratio;       /* (1 - rho) / (1 + rho) / rows_per_reading */
} drl_sampling;
void drl_sampling_of(const float *y, size_t n, drl_sampling *s);

/* A periodic line in a residual (y - yh, where both are finite), on its
 * periodogram (no taper, a linear trend removed), each ordinate against
 * the mean of its W neighbours on both sides alike (up to 32 a side, the
 * 2 nearest left out; a one-sided neighbourhood at the lowest
 * frequencies of a red residual made every low bin a line).  Against
 * that mean an ordinate of a smooth spectrum is F(2, 2W), whose tail
 * (1 + x/W)^-W is exact whatever the local level; Fisher's g on a
 * periodogram divided by a noisy running median is not (the division's
 * noise alone multiplies the false alarms).  p is the smallest of these
 * over the m frequencies tested, family-wise by Sidak, 1 - (1 - p)^m.
 * Only frequencies with at least 5 cycles in the log and below half the
 * readings' rate (a held log's) are tested; found when p is below alpha
 * (0.01). */
typedef struct {
    int found;
    double freq;             /* Hz (per ft by depth), of the largest */
    double g;                /* its share of the whitened power (Fisher's g) */
    double p;                /* its family-wise false-alarm p-value */
    double ratio;            /* its power over the local median */
    double cycles;           /* of it in the log */
    int tested;              /* frequencies tested */
} drl_line;
void drl_line_test(const float *y, const float *yh, size_t n, double dx,
                   double alpha, drl_line *out);
/* qsort's comparison of doubles */
int drl_cmp_double(const void *a, const void *b);

/* ------------------------------------------------------ identify */

typedef struct {
    int order;            /* 1, 2 (two modes), 0: chosen by BIC */
    int with_delay;       /* fit a transport delay (1) */
    double ts;            /* the model's sample time (0: the log's step) */
    double slew_share;    /* a step spending more than this share of its
                             move near its peak rate is slew-limited: 0.3 */
    double min_hold;      /* steps held shorter than this are left out, s */
} drl_ident_opts;

typedef struct {
    int order;            /* 1: K e^-theta s / (tau s + 1); 2: two modes */
    double p[5];          /* K, delay, tau1, tau2, share of the slow mode */
    int steps;            /* steps fitted together */
    double rmse;
    drl_tf tf;            /* at opts->ts, zero-order hold */
    drl_stepinfo si;      /* tr, ts, gain, -3 dB, as Tables 4 and 5 */
} drl_ident_fit;

typedef struct {
    drl_ident_fit up, down;
    int have_up, have_down;
    int dropped_short, dropped_slew;
} drl_ident_result;

void drl_ident_default(drl_ident_opts *o);
/* a step test: command u, actuator output y, n samples dx apart */
drl_status drl_identify(const float *u, const float *y, size_t n, double dx,
                        const drl_ident_opts *o, drl_ident_result *r,
                        drl_err *err);

/* ------------------------------------------------------ explain */

typedef struct {
    int max_effects;       /* added greedily while they pay: 3 */
    double min_dbic;       /* an effect must lower BIC by this: 10 */
    double min_share;      /* ... and explain this share of the error above
                              the noise floor: 0.2 */
    double floor_ratio;    /* at or below ratio x noise: explained (1.1) */
    int evals;             /* NLopt evaluations a candidate: 120 */
    size_t fit_samples;    /* a longer log is searched on 4 windows of this
                              many samples in all (100000); the before and
                              after figures use the whole log */
    volatile sig_atomic_t *interrupt; /* set: drl_explain ends with
                                         DRL_ESTOP, "interrupted" */
    /* after each candidate fit: fits done, and the most still planned
     * (each round fits every candidate; a round that finds nothing that
     * pays is the last).  NULL: none */
    void (*progress)(void *ctx, int done, int planned);
    void *progress_ctx;
    /* the threads (and ranks) a round's candidates are fitted on (NULL:
     * one after another); the round's best is picked in candidate order,
     * so the result is the same for any number */
    const drl_par *par;
    int refits;            /* 1 (default): the actuators' gains and time
                              scales compete as candidates (drl_free_is_refit) */
    double alpha;          /* a periodic line's false-alarm rate: 0.01 */
    double ambiguity;      /* two candidates within this delta BIC (on the
                              effective count) fit equally: 10 */
} drl_explain_opts;

#define DRL_EXPLAIN_MAXCH 6
typedef struct {
    int channel;
    double rmse_before, rmse_after, fit_before, fit_after, noise;
    int ln;                /* the figures are of ln y (the depth domain's
                              rop and rn: their errors are multiplicative) */
    drl_sampling sampling; /* how the log sampled it (time domain) */
} drl_explain_chan;

#define DRL_EXPLAIN_OUTLIERS 5
typedef struct {
    int channel;
    int periodic;          /* 1: a spectral line (drl_line_test); 0: other */
    double freq;           /* Hz, for periodic */
    double p;              /* its false-alarm p-value */
    double excess;         /* rmse above the noise floor */
    int outliers;          /* residuals past 5 robust sigmas (spikes) */
    double outlier_x[DRL_EXPLAIN_OUTLIERS]; /* the first ones' times (s) */
    char signature[160];
} drl_unexplained;

/* What explain found: an effect the model lacks, or one of the declared
 * model's own parameters refitted (the model is off) */
typedef struct {
    int refit;             /* 0: fx; 1: param refitted */
    drl_fx fx;             /* the effect (refit 0) */
    int param;             /* refit: DRL_FREE_* (drl_free_is_refit) */
    double declared, fitted; /* refit: the factor as declared (1) and fitted */
} drl_finding;

/* a fitted parameter: finding f's parameter j (its p[j], or its factor
 * for a refit, j 0), or free parameter j (f -1) */
#define DRL_EXPLAIN_MAXPAR 24
typedef struct {
    int f, j;
    double value, lo, hi;  /* 95 %% interval (NaN when none) */
} drl_explain_par;

typedef struct {
    int nch;
    drl_explain_chan ch[DRL_EXPLAIN_MAXCH];
    int nfx;
    drl_fx fx[DRL_MODEL_MAXFX];
    double dbic[DRL_MODEL_MAXFX];
    int nun;
    drl_unexplained un[DRL_EXPLAIN_MAXCH];
    int nfree;             /* by depth, the free c0 and c1 fitted first;
                              0 in time, where refits are findings */
    int free_id[DRL_NFREE];
    double free_before[DRL_NFREE], free_after[DRL_NFREE];
    int candidates;        /* candidates fitted */
    long replays;          /* model runs */
    /* 95 %% intervals on each effect's parameters (r->fx[i].p[j]); NaN
     * where none.  By depth only the last (a factor, a gain, an offset, a
     * rate) has one. */
    double lo[DRL_MODEL_MAXFX][DRL_FX_MAXP], hi[DRL_MODEL_MAXFX][DRL_FX_MAXP];
    /* every finding in the order found: the effects (also in fx[], in the
     * same order) and the refits; find_fx[i]: its index in fx[], -1 for a
     * refit */
    int nfind;
    drl_finding find[DRL_MODEL_MAXFX];
    int find_fx[DRL_MODEL_MAXFX];
    double find_dbic[DRL_MODEL_MAXFX];
    /* not identifiable from this log: alt[i] (when has_alt[i]) fit as
     * well as find[i], within opts->ambiguity; find[i] is the one kept
     * (a refit before an effect, then fewer parameters) */
    int has_alt[DRL_MODEL_MAXFX];
    drl_finding alt[DRL_MODEL_MAXFX];
    double alt_dbic[DRL_MODEL_MAXFX]; /* alt's delta BIC against find's */
    /* the fitted parameters (findings' and free ones), their 95 %%
     * intervals from the cost's curvature on the effective count, and
     * their correlations */
    int npar;
    drl_explain_par par[DRL_EXPLAIN_MAXPAR];
    double corr[DRL_EXPLAIN_MAXPAR][DRL_EXPLAIN_MAXPAR];
} drl_explain_result;

void drl_explain_default(drl_explain_opts *o);
/* Finds the effects md lacks to explain the log m; md->fx gets them. */
drl_status drl_explain(drl_model *md, const drl_meas *m,
                       const drl_explain_opts *o, drl_explain_result *r,
                       drl_err *err);
/* explain's test of a candidate, in either domain: its cost j0 -> j1 on
 * nfit fitting samples (squared errors over the noise variance, so nfit
 * is the floor) and h0 -> h1 on nho held-out ones, with np parameters.
 * It pays when it lowers BIC by o->min_dbic, explains share x
 * o->min_share of the error above the floor, and a quarter of that on the
 * held-out samples.  *dbic gets its delta BIC on the effective count:
 * the costs and nfit times neff_ratio (drl_sampling's), so that a log
 * sampled ten times finer does not weigh ten times more. */
int drl_explain_pays(const drl_explain_opts *o, int np, double j0, double j1,
                     double nfit, double h0, double h1, double nho,
                     double share, double neff_ratio, double *dbic);

/* a channel's rmse and fit %% of yh against y (where both are finite),
 * into its figures before or after */
void drl_explain_chan_stats(drl_explain_chan *ch, const float *y,
                            const float *yh, size_t n, int after);

/* ------------------------------------------------ by depth: the model */

/* The model by depth: at each sample the rock of the layer at its depth
 * (drl_strata_find) on the log's W and N, R = a1 W^a2 N^a3, Prot = a6
 * W^a7 + c0 + c1 N (the model's drill cfg) and its R/N law.  Of the
 * model's effects, those that mean something without time act: a gain or
 * offset on a sensor (on feed and rpm: the log's W and N read through
 * it), wear (from the log's first depth) and rock bands (every one: their
 * factors multiply, where a time replay keeps the last).  The others
 * (delay, slew_limit, deadband, asymmetric_lag, droop: dynamics, or the
 * rpm the log already gives) are counted in *ignored (may be NULL).  rop,
 * prot, rn (dl->n floats each; any may be NULL) get NaN where the sample
 * is not usable (drl_depth_usable). */
drl_status drl_depth_eval(const drl_model *md, const drl_depthlog *dl,
                          float *rop, float *prot, float *rn, int *ignored,
                          drl_err *err);

/* compare by depth: rop (and rn) in log space, drl_compare's figures of
 * ln y against ln y-hat with ln W and ln N as the inputs; prot in psi
 * against W and N.  The noise floor is the series' or the residual's,
 * whichever is lower (W and N varying sample to sample show in the
 * series' second differences, not in a residual the laws explain). */
typedef struct {
    int nch;
    int channel[3];            /* C_ROP, then C_RN, C_PROT as logged */
    int ln[3];                 /* figures of ln y */
    drl_fitstat st[3];
    int ignored;               /* the model's effects left out */
} drl_depth_cmp;
drl_status drl_depth_compare(const drl_model *md, const drl_depthlog *dl,
                             drl_depth_cmp *r, drl_err *err);

/* explain by depth: greedy as drl_explain, on ln R (and ln R/N) and Prot
 * in units of their noise floors, over a vocabulary that needs no
 * dynamics: gain and wear on rop, rock bands on rop (several; each from
 * the change points of the ln residual), offset and gain on prot.  Each
 * candidate's level is fitted in closed form on the fitting samples; the
 * held-out ones are 4 samples in every 20, so that a band of 20 samples
 * or more is judged on samples its fit did not see.  Free c0 and c1 are
 * fitted first, by least squares on Prot; the other free parameters have
 * no meaning by depth (an error).  md->fx gets the effects found. */
drl_status drl_depth_explain(drl_model *md, const drl_depthlog *dl,
                             const drl_explain_opts *o, drl_explain_result *r,
                             drl_err *err);

#endif
