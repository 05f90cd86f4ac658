/*
 * drl_fit.h - rock laws fitted to a log by depth, and the layers found.
 *
 * Per layer, by least squares in log space (ROP's errors are
 * multiplicative): ln R = ln a1 + a2 ln W + a3 ln N, and where Prot is
 * logged ln(Prot - c0 - c1 N) = ln a6 + a7 ln W on the samples where it
 * is positive; a8..a10 follow from a1..a3 (R/N = R / 5N).  The layers are
 * declared (a strata's tops) or discovered: change points in depth, the
 * optimal partition into K layers for every K up to max_layers (a dynamic
 * programme over candidate tops on a grid, each boundary then refined to
 * the sample), K chosen by BIC or by the error on held-out depth
 * stretches.  A segment's fit is O(1) from cumulative sums of the
 * regression's moments.
 *
 * Rules as drl_meas.h: no globals, no printing; memory is bounded by the
 * log's samples (about 200 bytes each) and a candidate grid of at most
 * DRL_FIT_GRID tops (8 bytes per pair of them).
 */
#ifndef DRL_FIT_H
#define DRL_FIT_H

#include "meas/drl_meas.h"

#define DRL_FIT_GRID 1200 /* candidate tops, at most */

typedef enum { DRL_FIT_DISCOVER, DRL_FIT_DECLARED } drl_fit_mode;
typedef enum { DRL_FIT_BIC, DRL_FIT_HOLDOUT } drl_fit_criterion;

typedef struct {
    drl_fit_mode mode;
    drl_fit_criterion criterion;
    double min_thickness;   /* ft: no layer thinner (10) */
    int max_layers;         /* 60, at most DRL_STRATA_MAX */
    double holdout;         /* share of the depth held out (0.2), 0 to 0.5 */
    double stretch;         /* a held-out stretch, ft; 0: from the log */
    /* a layer's a2, a3 are drawn toward the global law's by a ridge of
     * weight s2 / tau^2 (s2 the noise variance of ln R): where W or N
     * hardly vary in a layer, the global exponent stands */
    double tau;             /* 0.25; 0: no shrinkage */
    /* robust fit: a sample whose ln R residual is beyond trim robust
     * standard deviations (1.4826 MAD) of the first pass is left out of
     * the second; 0: no trimming (3.5) */
    double trim;
    const drl_strata *strata; /* DECLARED: the tops; any mode: the rocks
                                 whose a6, a7 stand where Prot is not
                                 logged (NULL: NaN) */
    double c0, c1;          /* Prot = Pdist + c0 + c1 N (psi, psi/rpm) */
    volatile sig_atomic_t *interrupt; /* set: DRL_ESTOP, "interrupted" */
    /* the work done of total (arbitrary units); NULL: none */
    void (*progress)(void *ctx, double done, double total);
    void *progress_ctx;
} drl_fit_opts;

/* a fitted law; lo, hi: its 95 % interval (t quantiles) */
typedef struct {
    double top, bottom;     /* ft; the last layer's bottom is the log's */
    size_t n;               /* samples fitted (after trimming) */
    size_t trimmed;         /* samples left out as outliers */
    double a[11], lo[11], hi[11]; /* a[1]..a[10]; NaN where not fitted */
    size_t n_pdist;         /* samples of the Pdist fit (0: a6, a7 from
                               opts->strata, or NaN) */
    int shrunk;             /* 1: a2, 2: a3 held mostly by the global law
                               (the ridge outweighs the layer's own data) */
    int declared_only;      /* DECLARED: no sample in the layer, the
                               declared rock kept */
    double rmse;            /* ln R in the layer, all its usable samples */
} drl_fit_layer;

typedef struct {
    int nlayers;
    drl_fit_layer layer[DRL_STRATA_MAX];
    drl_fit_layer global;   /* one law for the whole log */
    size_t n;               /* usable samples (drl_depth_usable) */
    size_t trimmed;
    size_t n_leverage;      /* usable samples whose ln W or ln N is beyond
                               2.5 x the log's 10-90 % spread from its
                               median: off bottom or a
                               dropout, in no fit and no figure */
    size_t n_holdout;       /* of them held out */
    size_t n_ambiguous;     /* held-out samples left out of the held-out
                               figures: about a top that the fit without
                               them placed among them, where no fit
                               without them can tell it */
    /* RMSE of ln R on all usable samples: one global law, the layers */
    double rmse_before, rmse_after;
    /* on the held-out stretches, both fitted without them */
    double holdout_before, holdout_after;
    /* the same on the samples fitted (the outliers left out) */
    double rmse_kept_before, rmse_kept_after;
    double holdout_kept_before, holdout_kept_after;
    double noise;           /* the ln R noise estimate (s) */
    /* the independent samples, from the log alone: n_read readings (rows
     * that differ from the one before), rho the lag-1 correlation of one
     * law's residual from reading to reading (its level per block of 32
     * readings), neff = n / q, q = (n / n_read) (1 + rho) / (1 - rho);
     * BIC counts neff samples, the intervals and the ridge weigh by it */
    double rho;
    size_t n_read;
    double neff;
    double stretch, buffer; /* ft: a held-out stretch, the buffer each side */
    double bic_before, bic_after;
    int grid;               /* candidate tops searched */
    int k_bic, k_holdout;   /* layers each criterion picks */
    drl_strata strata;      /* the fitted rocks by their tops */
} drl_fit_result;

void drl_fit_default(drl_fit_opts *o);
/* fits dl; r is filled on DRL_OK.  DRL_EINVAL for too few usable samples
 * or options out of range, DRL_ENOMEM, DRL_ESTOP when interrupted */
drl_status drl_fit(const drl_depthlog *dl, const drl_fit_opts *o,
                   drl_fit_result *r, drl_err *err);
/* the two-sided 95 % quantile of Student's t with df degrees of freedom */
double drl_fit_t975(double df);

#endif
