/*
 * drl_loop.h - the feed loops linearised at an operating point, and their
 * margins.
 *
 * At a steady operating point (the actuator's output w0 in psi, the rotary
 * speed n0 in rpm, in one rock) the plant is static: R/N and Prot are
 * functions of w and n (drl_plant_eval), so their local slopes dR/N/dw and
 * dProt/dw are the whole rock.  Each loop is then
 *
 *     u  ->  ZOH (hold samples)  ->  actuator model in force G(z)  ->  slope
 *        ->  measured y, sampled every controller period  ->  PIV  ->  u
 *
 * with the PIV of drl_piv_step: u = K (kp e + ki ts sum e) - kv d/dt yf,
 * yf the measurement through 1/(tau s + 1) discretised as drl_piv does.
 * Broken at the controller's output, the loop transfer is
 *
 *     L = [K (kp + ki ts / (1 - z^-1)) + kv (1 - z^-1) / ts F(z)] P(z)
 *
 * where P is the sampled plant: the actuator's fast-rate response times
 * the hold's mean (1/N) sum_{i<N} e^{-j w i Tp}, aliases left out (the
 * actuators are low-pass: at the controller's Nyquist frequency they are
 * 40 dB down and more).  S = 1/(1 + L), T = L/(1 + L).
 *
 * Rules, as in drl.h: no globals, no printing, no allocation.
 */
#ifndef DRL_LOOP_H
#define DRL_LOOP_H

#include "drl.h"

typedef enum { DRL_LOOP_RN, DRL_LOOP_PROT } drl_loop_kind;

/* One loop, linear. */
typedef struct {
    drl_pivcfg piv;  /* its controller (K, kp, ki, kv, tau, ts) */
    drl_tf act;      /* the actuator model in force at the operating point */
    double slope;    /* d(measured) / d(actuator output) there */
    int hold;        /* actuator samples per controller sample (>= 1) */
    double meas_delay; /* s: the controller reads the plant one actuator
                          sample after the actuator moved it */
    int uses_up;     /* act is the actuator's increase model (else decrease) */
} drl_loop;

/* The loop of kind k at the operating point (w0, n0: the feed pressure
 * and the rotary actuator's output, drl_loop_nact) of the drill d in
 * rock r, under the controller's loop piv: the actuator model the
 * actuator would pick at steady state (its deadband seen), the slope by a
 * central difference of drl_plant_eval.  Errors: w0 or n0 not positive,
 * a slope that is not finite or zero (no loop to close), a controller
 * period that is not a whole number of actuator samples. */
drl_status drl_loop_at(drl_loop *l, drl_loop_kind k, const drl_drill *d,
                       const drl_rock *r, double w0, double n0,
                       const drl_pivcfg *piv, drl_err *err);

/* the rotary actuator's output n_act that turns the bit at n (rpm, as
 * logged) with feed pressure w0 in rock r: n + droop Prot (the drill's
 * droop, Eq. 22); n itself on a drill without droop */
double drl_loop_nact(const drl_drill *d, const drl_rock *r, double w0, double n);

/* L(e^{j 2 pi f Tc}) at hz (0 < hz < the controller's Nyquist frequency) */
void drl_loop_freq(const drl_loop *l, double hz, double *re, double *im);

typedef struct {
    double gm_db;    /* gain margin, dB: the least over the phase crossovers
                        (INFINITY: the phase never reaches -180 degrees) */
    double f180;     /* where, Hz (NAN when none) */
    double pm_deg;   /* phase margin, degrees: the least over the gain
                        crossovers (INFINITY: |L| never reaches 1) */
    double fc;       /* the gain crossover with the least margin, Hz */
    double dm;       /* delay margin, s: the least pm / (2 pi f) over the
                        gain crossovers (INFINITY when none) */
    double ms;       /* the peak of |S| */
    double fms;      /* where, Hz */
    double bw;       /* closed-loop bandwidth: the lowest frequency where
                        |T| falls 3 dB below |T| at the lowest frequency
                        checked, Hz (NAN: it never does) */
    int stable;      /* the linear closed loop is stable: its response
                        to a kick at the controller's output dies away */
} drl_margins;

/* The margins, on a grid from 1e-4 Hz to the controller's Nyquist
 * frequency (refined by bisection at each crossing). */
drl_status drl_loop_margins(const drl_loop *l, drl_margins *m, drl_err *err);

#endif
