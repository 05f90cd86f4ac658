/* sup.c - the R/N <-> Prot supervisor (switching_logic*.m) */
#include <math.h>

#include "drl.h"

drl_status drl_presets_check(const drl_presets *p, drl_err *err)
{
    if (!(p->rn_set > 0) || !isfinite(p->rn_set))
        return drl_err_set(err, DRL_EINVAL,
                           "presets: rn_set must be positive, got %g",
                           p->rn_set);
    if (!(p->rn_max > p->rn_set) || !isfinite(p->rn_max))
        return drl_err_set(err, DRL_EINVAL,
                           "presets: rn_max (%g) must exceed rn_set (%g); the "
                           "thesis keeps 0.1 in/rev of hysteresis",
                           p->rn_max, p->rn_set);
    if (!(p->pr_set > 0) || !isfinite(p->pr_set))
        return drl_err_set(err, DRL_EINVAL,
                           "presets: pr_set must be positive, got %g",
                           p->pr_set);
    if (!(p->pr_max > 0) || !isfinite(p->pr_max))
        return drl_err_set(err, DRL_EINVAL,
                           "presets: pr_max must be positive, got %g",
                           p->pr_max);
    return DRL_OK;
}

drl_status drl_sup_init(drl_sup *s, const drl_presets *p, drl_logic logic,
                        drl_err *err)
{
    drl_status st = drl_presets_check(p, err);
    if (st) return st;
    if (logic != DRL_LOGIC_PLAIN && logic != DRL_LOGIC_SEC74)
        return drl_err_set(err, DRL_EINVAL, "supervisor: unknown logic %d",
                           (int)logic);
    s->p = *p;
    s->logic = logic;
    s->bumpless = 0;
    drl_sup_reset(s);
    return DRL_OK;
}

void drl_sup_reset(drl_sup *s)
{
    s->mode = 0; /* L = 0: R/N control is the default */
    s->switches = 0;
}

int drl_sup_step(drl_sup *s, double rn, double prot)
{
    int m = s->mode;
    if (m == 0) {
        if (rn < s->p.rn_set && prot > s->p.pr_max) m = 1;
    } else {
        if (rn > s->p.rn_max) m = 0;
    }
    if (m != s->mode) s->switches++;
    s->mode = m;
    return m;
}

double drl_sup_rn_setpoint(const drl_sup *s)
{
    return (s->logic == DRL_LOGIC_SEC74 && s->mode == 1) ? 0.0 : s->p.rn_set;
}

drl_status drl_ctl_init(drl_ctl *c, const drl_pivcfg *rn,
                        const drl_pivcfg *prot, const drl_presets *p,
                        drl_logic logic, int bumpless, drl_err *err)
{
    drl_status st = drl_piv_init(&c->rn, rn, err);
    if (st) return st;
    st = drl_piv_init(&c->prot, prot, err);
    if (st) return st;
    if (fabs(rn->ts - prot->ts) > 1e-12 * rn->ts)
        return drl_err_set(err, DRL_EINVAL,
                           "controller: the R/N and Prot loops need one period "
                           "(%g s and %g s)", rn->ts, prot->ts);
    st = drl_sup_init(&c->sup, p, logic, err);
    if (st) return st;
    c->sup.bumpless = bumpless;
    c->ts = rn->ts;
    drl_ctl_reset(c);
    return DRL_OK;
}

void drl_ctl_reset(drl_ctl *c)
{
    drl_piv_reset(&c->rn);
    drl_piv_reset(&c->prot);
    drl_sup_reset(&c->sup);
    c->u = 0;
}

double drl_ctl_step(drl_ctl *c, double rn, double prot)
{
    int before = c->sup.mode;
    int m = drl_sup_step(&c->sup, rn, prot);
    double rn_r = drl_sup_rn_setpoint(&c->sup), pr_r = c->sup.p.pr_set;
    if (m != before && c->sup.bumpless) {
        drl_piv_track(m == 1 ? &c->prot : &c->rn, c->u);
    }
    /* both loops always run, as the two PIV blocks do in the diagram */
    double u_rn = drl_piv_step(&c->rn, rn_r, rn);
    double u_pr = drl_piv_step(&c->prot, pr_r, prot);
    c->u = m ? u_pr : u_rn;
    return c->u;
}
