/* depth.c - a log seen as the drilling process at each depth: the inputs
 * the rock laws take (W, N) and the outputs they give (R, Prot), in the
 * thesis' units, from whichever signals the log carries */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"

const char *drl_meas_signal_name(int signal)
{
    if (signal == DRL_MEAS_WOB) return "wob";
    if (signal == DRL_MEAS_TORQUE) return "torque";
    return signal >= 0 && signal < DRL_NCOLS ? drl_col_names[signal] : NULL;
}

const char *drl_meas_signal_unit(int signal)
{
    if (signal == DRL_MEAS_WOB) return "lbf";
    if (signal == DRL_MEAS_TORQUE) return "ft*lbf";
    return signal >= 0 && signal < DRL_NCOLS ? drl_col_units[signal] : NULL;
}

int drl_meas_signal_find(const char *name)
{
    for (int s = 0; s < DRL_MEAS_NSIG; s++)
        if (!strcmp(drl_meas_signal_name(s), name)) return s;
    return -1;
}

void drl_depth_free(drl_depthlog *dl)
{
    free(dl->depth);
    free(dl->w);
    free(dl->rpm);
    free(dl->rop);
    free(dl->prot);
    free(dl->rn);
    memset(dl, 0, sizeof *dl);
}

/* drl_meas_series's lookup, here: the reader names its signals by the
 * functions above, and a call back into it would make a loop of files */
static const float *series(const drl_meas *m, int signal)
{
    for (int c = 0; c < m->nch; c++)
        if (m->signal[c] == signal) return m->v[c];
    return NULL;
}

drl_status drl_depth_alloc(drl_depthlog *dl, size_t n, int with_prot,
                           int with_rn, drl_err *err)
{
    memset(dl, 0, sizeof *dl);
    dl->n = n;
    dl->depth = malloc(n * sizeof *dl->depth);
    dl->w = malloc(n * sizeof *dl->w);
    dl->rpm = malloc(n * sizeof *dl->rpm);
    dl->rop = malloc(n * sizeof *dl->rop);
    if (with_prot) dl->prot = malloc(n * sizeof *dl->prot);
    if (with_rn) dl->rn = malloc(n * sizeof *dl->rn);
    if (!dl->depth || !dl->w || !dl->rpm || !dl->rop ||
        (with_prot && !dl->prot) || (with_rn && !dl->rn)) {
        drl_depth_free(dl);
        return drl_err_set(err, DRL_ENOMEM, "out of memory for %zu samples", n);
    }
    return DRL_OK;
}

drl_status drl_depth_inputs(drl_depthlog *dl, const drl_meas *m,
                            const drl_plantcfg *cfg, drl_err *err)
{
    memset(dl, 0, sizeof *dl);
    const float *d = series(m, 1), *feed = series(m, 3),
                *wob = series(m, DRL_MEAS_WOB),
                *rpm = series(m, 5), *rop = series(m, 6),
                *prot = series(m, 7),
                *tq = series(m, DRL_MEAS_TORQUE),
                *rn = series(m, 8);
    if (!m->by_depth && !d)
        return drl_err_set(err, DRL_EINVAL, "a depth-domain analysis needs "
                           "the depth: index the log by depth or map a "
                           "'depth' channel");
    if (!rop)
        return drl_err_set(err, DRL_EINVAL, "the log has no 'rop' channel: "
                           "the rock laws are judged on the penetration rate");
    if (!feed && !wob)
        return drl_err_set(err, DRL_EINVAL, "the log has neither 'feed' nor "
                           "'wob': the rock laws need the bit's load W");
    if (!rpm)
        return drl_err_set(err, DRL_EINVAL, "the log has no 'rpm' channel");
    /* a log with both keeps the model's own signal: no constant between */
    if (!feed && !(cfg->lbf_per_psi > 0 && isfinite(cfg->lbf_per_psi)))
        return drl_err_set(err, DRL_EINVAL, "the log gives weight on bit: "
                           "the drill needs 'bit_load' (lbf per psi of feed "
                           "pressure) above zero");
    if (!prot && tq && !(cfg->ftlbf_per_psi > 0 && isfinite(cfg->ftlbf_per_psi)))
        return drl_err_set(err, DRL_EINVAL, "the log gives torque: the drill "
                           "needs 'torque_per_psi' (ft*lbf per psi of Prot) "
                           "above zero");
    size_t n = m->n;
    drl_status st = drl_depth_alloc(dl, n, prot || tq, rn != NULL, err);
    if (st) return st;
    dl->w_from_wob = !feed;
    dl->prot_from_torque = !prot && tq;
    dl->lbf_per_psi = cfg->lbf_per_psi;
    dl->ftlbf_per_psi = cfg->ftlbf_per_psi;
    for (size_t i = 0; i < n; i++) {
        dl->depth[i] = m->by_depth ? (float)(m->x0 + (double)i * m->dx) : d[i];
        dl->w[i] = feed ? feed[i] : (float)(wob[i] / cfg->lbf_per_psi);
        dl->rpm[i] = rpm[i];
        dl->rop[i] = rop[i];
        if (dl->prot)
            dl->prot[i] = prot ? prot[i] : (float)(tq[i] / cfg->ftlbf_per_psi);
        if (dl->rn) dl->rn[i] = rn[i];
        dl->usable += (size_t)drl_depth_usable(dl, i);
    }
    return DRL_OK;
}
