/* plant.c - rotation pressure, bit-loading droop and Teale's MSE */
#include <math.h>

#include "drl.h"

void drl_plantcfg_default(drl_plantcfg *c)
{
    c->c0 = 325.0;   /* prot.m, Appendix B */
    c->c1 = 1.8443;  /* prot.m, Appendix B */
    c->droop = 0.0;  /* electric drill: no bit-loading droop (Section 6.4) */
    /* MSE scalings (reconstructed; no published outcome depends on them,
     * see docs/reconstruction.md): a 16 in bit; 150,000 lbf and
     * 25,000 ft-lbf, the P&H 120A's maxima, taken at 4000 psi. */
    c->bit_area = M_PI * 8.0 * 8.0;
    c->lbf_per_psi = 150000.0 / 4000.0;
    c->ftlbf_per_psi = 25000.0 / 4000.0;
}

double drl_mse(const drl_plantcfg *c, double w, double n, double prot,
               double rop)
{
    /* below 0.01 ft/hr the bit is not cutting and e grows without bound */
    if (!(rop >= DRL_MSE_ROP_MIN) || !(c->bit_area > 0)) return 0.0;
    double f = c->lbf_per_psi * (w > 0 ? w : 0);          /* lbf */
    double torque = c->ftlbf_per_psi * prot * 12.0;         /* in-lbf */
    double r = rop * 12.0 / 60.0;                            /* in/min */
    return f / c->bit_area + 2.0 * M_PI * n * torque / (c->bit_area * r);
}

/* log W and log N are cached: feed changes only at its own (50 Hz) rate
 * and rpm settles, so most steps reuse them and skip two logs */
void drl_plant_eval_c(const drl_plantcfg *c, const drl_rock *r, double w,
                      double n_act, drl_plantsig *s, drl_plantcache *pc)
{
    const double *a = r->a;
    if (r != pc->rock || w != pc->w || (r->pdist_law && n_act != pc->nact)) {
        pc->w = w;
        pc->nact = n_act;
        pc->rock = r;
        if (w > 0) {
            pc->lw = log(w);
            /* a law's Pdist sees the speed before droop: droop needs
             * Pdist first */
            pc->pdist = r->pdist_law ? drl_expr_eval(r->pdist_law, w, n_act)
                                     : a[6] * exp(a[7] * pc->lw);
        } else {
            pc->lw = 0;
            pc->pdist = 0; /* no thrust, no cutting: never NaN */
        }
        pc->n = NAN; /* force the rpm terms */
        /* Table 7 is Table 6 divided by 5 N (A9 = A2, A10 = A3 - 1): then
         * R/N follows from R with a division instead of an exp */
        pc->rn_from_rop = a[1] > 0 && fabs(a[9] - a[2]) < 1e-12 &&
                          fabs(a[10] - a[3] + 1.0) < 1e-12;
        pc->rn_k = a[1] > 0 ? a[8] / a[1] : 0.0;
    }
    double n = n_act;
    /* Pdist depends on W only, so the droop N = n_act - droop * Prot with
     * Prot = Pdist + c0 + c1 N is solved exactly, not lagged by a step */
    if (c->droop != 0.0 && n_act > 0) {
        n = (n_act - c->droop * (pc->pdist + c->c0)) / (1.0 + c->droop * c->c1);
        if (n < 0) n = 0;
    }
    if (n != pc->n) {
        pc->n = n;
        if (r->rop_law || r->rn_law) {
            drl_rockout o;
            drl_rock_eval(r, w, n, &o);
            pc->rop = o.rop;
            pc->rn = o.rn;
        } else if (w > 0 && n > 0) {
            double ln = log(n);
            pc->rop = a[1] * exp(a[2] * pc->lw + a[3] * ln);
            pc->rn = pc->rn_from_rop ? pc->rn_k * pc->rop / n
                                     : a[8] * exp(a[9] * pc->lw + a[10] * ln);
        } else {
            pc->rop = pc->rn = 0.0;
        }
    }
    s->feed = w;
    s->rpm = n;
    s->pdist = pc->pdist;
    s->prot = pc->pdist + c->c0 + c->c1 * n;
    s->rop = pc->rop;
    s->rn = pc->rn;
    s->mse = NAN; /* on demand: drl_mse(), when a row is recorded */
}

void drl_plantcache_reset(drl_plantcache *pc)
{
    pc->rock = NULL;
    pc->w = NAN;
    pc->n = NAN;
}

void drl_plant_eval(const drl_plantcfg *c, const drl_rock *r, double w,
                    double n_act, drl_plantsig *s)
{
    drl_plantcache pc;
    drl_plantcache_reset(&pc);
    drl_plant_eval_c(c, r, w, n_act, s, &pc);
    s->mse = drl_mse(c, w, s->rpm, s->prot, s->rop);
}

void drl_plant_advance(drl_drill *d, const drl_strata *st, double feed_cmd,
                       double rpm_cmd, double dt, drl_plantsig *s)
{
    double w = drl_act_step(&d->feed, feed_cmd);
    double n = drl_act_step(&d->rot, rpm_cmd);
    s->layer = drl_strata_find(st, s->depth, s->layer);
    drl_plant_eval(&d->cfg, &st->rock[s->layer], w, n, s);
    s->depth += s->rop * dt / 3600.0;
}
