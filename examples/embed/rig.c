/* rig.c - step a drill and its controller yourself, as a hardware-in-the-
 * loop rig does (man 3 drl): the core's Section 7.4 scenario, its plant
 * stepped with drl_plant_advance and its controller sampled with
 * drl_ctl_step every period, beside the library's own drl_scenario_run.
 * On a rig, drl_plant_advance is the real drill: read rn and prot from it,
 * write the feed command to it.
 *
 *   cc rig.c $(pkg-config --cflags --libs drl) -lm -o rig && ./rig
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "drl.h"
#include "thesis/drl_thesis.h"

int main(void)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_err err;
    drl_scenario *mine = malloc(sizeof *mine), *lib = malloc(sizeof *lib);
    if (!mine || !lib) return 70;
    if (drl_scenario_init(mine, DRL_SEC74, &rc, &err) ||
        drl_scenario_init(lib, DRL_SEC74, &rc, &err)) {
        fprintf(stderr, "rig: %s\n", err.msg);
        return 70;
    }
    /* the rig: the scenario's drill, strata and controller, our loop */
    drl_sim *sim = &mine->sim;
    drl_plantsig s = sim->s;
    double dt = sim->cfg.dt, u = 0, peak = -INFINITY;
    long k = 0, kmax = (long)ceil(sim->cfg.t_max / dt - 1e-9);
    for (;; k++) {
        if (k % sim->ctl_div == 0) /* sample, then hold the command */
            u = drl_ctl_step(sim->ctl, s.rn, s.prot);
        double at = s.depth; /* the depth this step drills at */
        drl_plant_advance(&sim->drill, sim->strata, u, sim->cfg.rpm_set, dt, &s);
        if (s.prot > peak) peak = s.prot;
        if (at >= sim->cfg.depth_stop || k >= kmax) break;
    }
    printf("rig: %.3f ft at %.2f s, %d controller periods, peak prot %.0f psi\n",
           s.depth, (double)k * dt, (int)(k / sim->ctl_div) + 1, peak);
    /* the library's loop, for comparison */
    drl_rec rec;
    if (drl_scenario_run(lib, &rec, NULL, NULL, &err)) {
        fprintf(stderr, "rig: %s\n", err.msg);
        return 70;
    }
    drl_window all = {0, -INFINITY, INFINITY};
    printf("drl_scenario_run: %.3f ft at %.2f s, peak prot %.0f psi\n",
           rec.rows[rec.n - 1].depth, rec.rows[rec.n - 1].t,
           drl_q_max(&rec, drl_col_index("prot"), all));
    drl_rec_free(&rec);
    free(mine);
    free(lib);
    return 0;
}
