/* thesis.c - the thesis' rocks, actuators, presets, gains and scenarios */
#include <math.h>
#include <string.h>

#include "thesis/drl_thesis.h"

/* Tables 6-8 and stratdata2.txt (A4, A5 are data only) */
static const drl_rock rocks[DRL_NROCKS] = {
    {"Bankston Fork Limestone",
     {0, 0.001178, 0.9, 1.085, 1.443, 0.6364, 5.046, 0.791, 0.000235, 0.9,
      0.085}, NULL, NULL, NULL},
    {"Sandy Shale",
     {0, 0.49012, 0.4889, 0.6191, 2.8638, 1.6986, 14.525, 0.664, 0.098,
      0.4889, -0.3809}, NULL, NULL, NULL},
    {"Anvil Rock Sandstone",
     {0, 0.029, 0.614, 1.028, 2.3376, 1.1594, 11.756, 0.707, 0.0058, 0.614,
      0.028}, NULL, NULL, NULL},
    {"Lawson Shale",
     {0, 0.335, 0.5053, 0.6796, 3.3326, 2.5254, 16.418, 0.645, 0.067, 0.5053,
      -0.3204}, NULL, NULL, NULL},
    {"Brereton Limestone",
     {0, 0.0004696, 1.08, 0.982, 0.9837, 0.4108, 6.098, 0.779, 0.00009392,
      1.08, -0.018}, NULL, NULL, NULL},
};
static const char *const rock_ids[DRL_NROCKS] = {
    "bankston_fork", "sandy_shale", "anvil_rock", "lawson_shale", "brereton"};

const drl_rock *drl_thesis_rock(int i)
{
    return (i >= 0 && i < DRL_NROCKS) ? &rocks[i] : NULL;
}

const char *drl_thesis_rock_id(int i)
{
    return (i >= 0 && i < DRL_NROCKS) ? rock_ids[i] : NULL;
}

const drl_rock *drl_thesis_rock_named(const char *name)
{
    for (int i = 0; i < DRL_NROCKS; i++)
        if (strcmp(name, rock_ids[i]) == 0) return &rocks[i];
    return NULL;
}

void drl_thesis_bench(drl_strata *s)
{
    drl_strata_clear(s);
    for (int i = 0; i < DRL_NROCKS; i++)
        drl_strata_add(s, (double)i, &rocks[i], NULL);
    drl_strata_add(s, 999.0, &rocks[DRL_ROCK_ANVIL_ROCK], NULL); /* sentinel */
}

const double drl_thesis_tails[5][2] = {
    {0.6, 1.0}, {1.6, 2.0}, {2.6, 3.0}, {3.6, 4.0}, {4.6, 5.0}};

/* Tables 4 and 5 (published), and for the two feed-while-drilling rows the
 * reconstructed two-mode constants (tau1, tau2, c): see drl_thesis_act_tf */
const drl_thesis_actrow drl_thesis_actrows[DRL_NACTROWS] = {
    {"rotary, increases, in air", 2.32, 4.13, 0.851, 0.15, 1.0 / 400, 0, 0, 0},
    {"rotary, decreases, in air", 3.41, 6.13, 0.843, 0.10, 1.0 / 400, 0, 0, 0},
    {"rotary, increases, drilling", 1.97, 3.45, 0.850, 0.18, 1.0 / 400, 0, 0,
     0},
    {"rotary, decreases, drilling", 3.66, 6.52, 0.888, 0.10, 1.0 / 400, 0, 0,
     0},
    {"feed, increases, in air", 2.93, 5.22, 1.04, 0.13, 1.0 / 400, 0, 0, 0},
    {"feed, decreases, in air", 2.1, 3.75, 1.08, 0.19, 1.0 / 400, 0, 0, 0},
    {"feed, increases, drilling", 2.09, 4.4, 0.648, 0.17, 1.0 / 50, 0.8658,
     4.2363, 0.0396},
    {"feed, decreases, drilling", 3.02, 5.67, 0.715, 0.11, 1.0 / 50, 1.3088,
     2.6894, 0.0615},
};

/* Reconstruction (Eq. 13-20 lost).  Where ts/tr is near ln 50/ln 9 = 1.78,
 * the ratio of a first-order lag, the row is a lag with delay: its 10-90 %
 * rise is tau ln 9 and its 2 % settling theta + tau ln 50, so the two
 * published times fix tau and theta (a negative theta becomes 0).  The two
 * feed-while-drilling rows settle far slower than their rise allows
 * (ts/tr 2.11 and 1.88): they are a sum of two first-order modes, a fast
 * one and a slow creep of a few per cent of the gain, fitted to tr, ts and
 * the -3 dB frequency (docs/reconstruction.md says why not a dead time). */
drl_status drl_thesis_act_tf(int row, drl_tf *tf, drl_err *err)
{
    if (row < 0 || row >= DRL_NACTROWS)
        return drl_err_set(err, DRL_EINVAL, "actuator row %d does not exist",
                           row);
    const drl_thesis_actrow *r = &drl_thesis_actrows[row];
    if (r->c > 0) {
        drl_tf f, s;
        drl_status st;
        if ((st = drl_tf_lag1(&f, r->gain * (1 - r->c), r->tau1, 0, r->sample,
                              err)) ||
            (st = drl_tf_lag1(&s, r->gain * r->c, r->tau2, 0, r->sample, err)))
            return st;
        return drl_tf_parallel(tf, &f, &s, err);
    }
    double tau = r->tr / log(9.0);
    double theta = r->ts - tau * log(50.0);
    if (theta < 0) theta = 0;
    return drl_tf_lag1(tf, r->gain, tau, theta, r->sample, err);
}

/* The constants the thesis text lost.  Each is a reconstruction, chosen
 * so the published outcomes hold; docs/reconstruction.md gives the reason
 * for each, the search that found them and how sensitive they are. */
void drl_recon_default(drl_recon *r)
{
    memset(r, 0, sizeof *r);
    r->ctl_ts = 0.02;       /* 50 Hz: the feed-while-drilling data rate */
    r->k_rn = 8.0;          /* one overall K for both loops: Table 11's */
    r->k_prot = 8.0;        /* untuned Prot gains need it to settle */
    r->ki_per_sample = 0;   /* Ki per second, as Simulink's K Ts/(z-1) */
    r->tau_rn = 0.05;       /* velocity-path filters: 2.5 periods */
    r->tau_prot = 0.05;
    r->umax = 4600;         /* feed command limit: first switch near */
                            /* 0.21 ft, W capped at 0.648 x 4600 psi */
    r->rn_imin = 1500;      /* Section 7.4.1, the thesis' own figure */
    r->rn_imax = 4600;      /* integrators span the output range */
    r->pr_imin = 0;
    r->pr_imax = 4600;
    r->rn_preload = 2500;   /* integral preload; >= 2500 settles 7.3's */
    r->pr_preload = 0;      /* Bankston Fork tail (see the doc) */
    r->vmax = 0;            /* no derivative limit needed */
    r->aw = DRL_AW_CLAMP;   /* "integral windup prevention" */
    r->hyd_feed_tau = 2.0;  /* D75K: "seconds to tens of seconds" */
    r->hyd_feed_delay = 0.2;
    r->hyd_rot_tau = 2.0;
    r->hyd_rot_delay = 0.25;
    r->hyd_droop = 0.003;   /* Eq. 22: ~10 % speed loss at 7.1's top load */
    r->act_deadband_feed = 250; /* switching_dynamics.m */
    r->feed_in_air = 0;
}

void drl_thesis_presets(drl_presets *p)
{
    p->rn_max = 0.6;
    p->rn_set = 0.5;
    p->pr_max = 3200;
    p->pr_set = 2800;
}

void drl_thesis_gains(const drl_recon *rc, int tuned, drl_pivcfg *rn,
                      drl_pivcfg *prot)
{
    drl_pivcfg_default(rn);
    drl_pivcfg_default(prot);
    /* Table 11 */
    if (tuned) {
        prot->kp = 0.5; prot->ki = 2.5; prot->kv = 0;
        rn->kp = 400; rn->ki = 5000; rn->kv = 100;
    } else {
        prot->kp = 0.05; prot->ki = 0.1; prot->kv = 0;
        rn->kp = 4000; rn->ki = 500; rn->kv = 50;
    }
    drl_pivcfg *l[2] = {rn, prot};
    for (int i = 0; i < 2; i++) {
        l[i]->ts = rc->ctl_ts;
        l[i]->ki_per_sample = rc->ki_per_sample;
        l[i]->umin = 0;
        l[i]->umax = rc->umax;
        l[i]->vmax = rc->vmax;
        l[i]->aw = rc->aw;
    }
    rn->k = rc->k_rn;
    rn->tau = rc->tau_rn;
    rn->imin = rc->rn_imin;
    rn->imax = rc->rn_imax;
    rn->preload = rc->rn_preload;
    prot->k = rc->k_prot;
    prot->tau = rc->tau_prot;
    prot->imin = rc->pr_imin;
    prot->imax = rc->pr_imax;
    prot->preload = rc->pr_preload;
}

drl_status drl_thesis_ph120a(drl_drill *d, drl_act_kind kind, int drilling,
                             drl_err *err)
{
    drl_tf fu, fd, ru, rd;
    int base = drilling ? 2 : 0;
    drl_status st;
    if ((st = drl_thesis_act_tf(DRL_ACT_FEED_UP_AIR + base, &fu, err)) ||
        (st = drl_thesis_act_tf(DRL_ACT_FEED_DOWN_AIR + base, &fd, err)) ||
        (st = drl_thesis_act_tf(DRL_ACT_ROT_UP_AIR + base, &ru, err)) ||
        (st = drl_thesis_act_tf(DRL_ACT_ROT_DOWN_AIR + base, &rd, err)))
        return st;
    memset(d, 0, sizeof *d);
    drl_plantcfg_default(&d->cfg);
    if (kind == DRL_ACT_SINGLE) kind = DRL_ACT_THESIS;
    /* switching_dynamics.m: 250 psi deadband on feed;
     * switching_dynamics3.m (rotary): none */
    if ((st = drl_act_init_switched(&d->feed, kind, &fu, &fd, 250.0, err)))
        return st;
    return drl_act_init_switched(&d->rot, kind, &ru, &rd, 0.0, err);
}

drl_status drl_thesis_d75k(drl_drill *d, const drl_recon *rc, drl_err *err)
{
    drl_tf f, r;
    drl_status st;
    if ((st = drl_tf_lag1(&f, 1.0, rc->hyd_feed_tau, rc->hyd_feed_delay,
                          1.0 / 400, err)) ||
        (st = drl_tf_lag1(&r, 1.0, rc->hyd_rot_tau, rc->hyd_rot_delay,
                          1.0 / 400, err)))
        return st;
    memset(d, 0, sizeof *d);
    drl_plantcfg_default(&d->cfg);
    d->cfg.droop = rc->hyd_droop;
    if ((st = drl_act_init_single(&d->feed, &f, err))) return st;
    return drl_act_init_single(&d->rot, &r, err);
}

drl_status drl_scenario_init(drl_scenario *sc, drl_section sec,
                             const drl_recon *rc, drl_err *err)
{
    drl_status st;
    memset(sc, 0, sizeof *sc);
    sc->sec = sec;
    drl_simcfg cfg;
    drl_simcfg_default(&cfg);
    cfg.decim = 4;
    if (sec == DRL_SEC71) {
        /* Table 9 */
        static const double t9[] = {0, 18, 63, 100, 145, 170};
        static const double w9[] = {0, 275, 550, 825, 1100, 0};
        drl_strata_clear(&sc->strata);
        drl_strata_add(&sc->strata, 0.0, &rocks[DRL_ROCK_ANVIL_ROCK], NULL);
        if ((st = drl_thesis_d75k(&sc->drill, rc, err))) return st;
        if ((st = drl_sched_init(&sc->feed, 0, t9, w9, 6, err))) return st;
        cfg.rpm_set = 60;
        cfg.d0 = 0;
        cfg.t_max = 220;
        return drl_sim_init(&sc->sim, &cfg, &sc->drill, &sc->strata, NULL,
                            &sc->feed, NULL, err);
    }
    drl_thesis_bench(&sc->strata);
    if (sec == DRL_SEC72) st = drl_thesis_d75k(&sc->drill, rc, err);
    else st = drl_thesis_ph120a(&sc->drill, DRL_ACT_THESIS, 1, err);
    if (st) return st;
    if (sec != DRL_SEC72 && rc->feed_in_air) {
        drl_tf fu, fd;
        if ((st = drl_thesis_act_tf(DRL_ACT_FEED_UP_AIR, &fu, err)) ||
            (st = drl_thesis_act_tf(DRL_ACT_FEED_DOWN_AIR, &fd, err)) ||
            (st = drl_act_init_switched(&sc->drill.feed, DRL_ACT_THESIS, &fu,
                                        &fd, 250.0, err)))
            return st;
    }
    sc->drill.feed.deadband =
        sc->drill.feed.kind == DRL_ACT_SINGLE ? 0 : rc->act_deadband_feed;
    drl_pivcfg rn, pr;
    drl_thesis_gains(rc, sec == DRL_SEC74, &rn, &pr);
    drl_presets p;
    drl_thesis_presets(&p);
    if ((st = drl_ctl_init(&sc->ctl, &rn, &pr, &p,
                           sec == DRL_SEC74 ? DRL_LOGIC_SEC74 : DRL_LOGIC_PLAIN,
                           0, err)))
        return st;
    cfg.rpm_set = 130;
    cfg.d0 = 0.1;
    cfg.depth_stop = 5.0;
    cfg.t_max = 900;
    return drl_sim_init(&sc->sim, &cfg, &sc->drill, &sc->strata, &sc->ctl,
                        NULL, NULL, err);
}

drl_status drl_scenario_run(drl_scenario *sc, drl_rec *rec, drl_sink_fn sink,
                            void *ctx, drl_err *err)
{
    drl_status st = drl_rec_init(rec, drl_sim_rows_needed(&sc->sim), err);
    if (st) return st;
    drl_sim_reset(&sc->sim);
    st = drl_sim_run(&sc->sim, rec, sink, ctx, err);
    if (st) return st;
    if (sc->sec != DRL_SEC71 && sc->sim.stopped_by != DRL_STOP_DEPTH)
        return drl_err_set(err, DRL_ESTOP,
                           "scenario did not reach 5 ft in %g s (depth %.3f ft)",
                           sc->sim.cfg.t_max, sc->sim.s.depth);
    return DRL_OK;
}
