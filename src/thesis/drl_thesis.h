/*
 * drl_thesis.h - the thesis' models, presets and published outcomes.
 *
 * Everything here is data from the thesis (rocks, tables, presets, gains)
 * or a reconstruction of a constant the thesis text lost.  Reconstructions
 * live in drl_recon, so a search or a user can vary them; the chosen values
 * and their reasons are in docs/reconstruction.md.
 */
#ifndef DRL_THESIS_H
#define DRL_THESIS_H

#include "drl.h"

enum {
    DRL_ROCK_BANKSTON_FORK,
    DRL_ROCK_SANDY_SHALE,
    DRL_ROCK_ANVIL_ROCK,
    DRL_ROCK_LAWSON_SHALE,
    DRL_ROCK_BRERETON,
    DRL_NROCKS
};
const drl_rock *drl_thesis_rock(int i);
/* by short name (bankston_fork, sandy_shale, ...); NULL when unknown */
const drl_rock *drl_thesis_rock_named(const char *name);
const char *drl_thesis_rock_id(int i);

/* Table 10: 1 ft layers from the collar, as stratdata2.txt (with its 999
 * sentinel row) */
void drl_thesis_bench(drl_strata *s);

/* Tables 4 and 5, the P&H 120A actuators */
enum {
    DRL_ACT_ROT_UP_AIR, DRL_ACT_ROT_DOWN_AIR,
    DRL_ACT_ROT_UP_DRILL, DRL_ACT_ROT_DOWN_DRILL,
    DRL_ACT_FEED_UP_AIR, DRL_ACT_FEED_DOWN_AIR,
    DRL_ACT_FEED_UP_DRILL, DRL_ACT_FEED_DOWN_DRILL,
    DRL_NACTROWS
};
typedef struct {
    const char *name;
    double tr, ts, gain, bw3db; /* published: s, s, -, Hz */
    double sample;              /* s: 400 Hz, or 50 Hz for feed drilling */
    double tau1, tau2, c;       /* two-mode rows (c > 0): reconstructed */
} drl_thesis_actrow;
extern const drl_thesis_actrow drl_thesis_actrows[DRL_NACTROWS];
/* the reconstructed model of a row: a lag with delay, or two modes */
drl_status drl_thesis_act_tf(int row, drl_tf *tf, drl_err *err);

/* The constants the thesis text lost. */
typedef struct {
    double ctl_ts;            /* controller period, s */
    double k_rn, k_prot;      /* overall gain K of each loop */
    int ki_per_sample;
    double tau_rn, tau_prot;  /* output filter constants, s */
    double umax;              /* feed command limit, psi */
    double rn_imin, rn_imax;  /* R/N integrator limits, psi */
    double pr_imin, pr_imax;  /* Prot integrator limits, psi */
    double rn_preload, pr_preload;
    double vmax;              /* derivative limit, psi */
    drl_aw aw;
    /* hydraulic D75K */
    double hyd_feed_tau, hyd_feed_delay;
    double hyd_rot_tau, hyd_rot_delay;
    double hyd_droop;         /* rpm per psi of Prot (Eq. 22, lost) */
    double act_deadband_feed; /* psi; the thesis' 250 */
    int feed_in_air;          /* P&H 120A feed: in-air models, not drilling */
} drl_recon;

void drl_recon_default(drl_recon *r);

void drl_thesis_presets(drl_presets *p);
/* Table 11 gains with the reconstructed K, period, limits and filter */
void drl_thesis_gains(const drl_recon *rc, int tuned, drl_pivcfg *rn,
                      drl_pivcfg *prot);

drl_status drl_thesis_ph120a(drl_drill *d, drl_act_kind kind, int drilling,
                             drl_err *err);
drl_status drl_thesis_d75k(drl_drill *d, const drl_recon *rc, drl_err *err);

/* A whole thesis scenario, ready to run (large: allocate it). */
typedef enum { DRL_SEC71, DRL_SEC72, DRL_SEC73, DRL_SEC74 } drl_section;
typedef struct {
    drl_section sec;
    drl_strata strata;
    drl_drill drill;
    drl_ctl ctl;
    drl_sched feed, rpm;
    drl_sim sim;
} drl_scenario;

drl_status drl_scenario_init(drl_scenario *sc, drl_section sec,
                             const drl_recon *rc, drl_err *err);
/* Runs and records the whole scenario into rec (allocated here; the
 * caller frees it, also on error); sink may be NULL.  A closed-loop
 * scenario that does not reach 5 ft returns DRL_ESTOP. */
drl_status drl_scenario_run(drl_scenario *sc, drl_rec *rec, drl_sink_fn sink,
                            void *ctx, drl_err *err);

/* ------------------------------------------------------ the scorecard */

typedef struct {
    const char *id;    /* "S1" .. "S22", "E72" .. "E74" */
    const char *claim; /* what the thesis says, in short */
    int pass;
    double margin;     /* > 0 inside the claim's bounds, in tolerances */
    char got[160];     /* the measured figures */
    /* a known failure: why the reconstruction cannot meet this claim
     * (docs/reconstruction.md); NULL for a claim that must hold.  The one
     * list of them: drl scorecard and the scorecard tests read it, and a
     * known failure that starts to pass is a failure too */
    const char *known;
} drl_claim;

/* S1-S22 from the issue, then E72-E74: equilibrium in every layer */
#define DRL_NCLAIMS 25
/* Runs the four scenarios with rc and evaluates every claim. */
drl_status drl_scorecard(const drl_recon *rc, drl_claim out[DRL_NCLAIMS],
                         drl_err *err);

/* The Section 7.4 claims (S17-S22, E74) for any controller on the
 * Section 7.4 set-up, with the untuned Section 7.3 run as S22's reference:
 * how a tuned controller reads against the thesis' outcomes. */
#define DRL_NCLAIMS74 7
drl_status drl_scorecard74(const drl_recon *rc, const drl_pivcfg *rn,
                           const drl_pivcfg *prot, const drl_presets *p,
                           drl_logic logic, int bumpless,
                           drl_claim out[DRL_NCLAIMS74], drl_err *err);

/* The bench tails (last 40 % of each 1 ft layer of Table 10). */
extern const double drl_thesis_tails[5][2];

#endif
