/* plc_model.c - the drill behind drl plc: the thesis plant as it always
 * was, or a model a script declares, so that the truth a field script
 * meets can differ from the model it was tuned on (a commissioning
 * rehearsal).  The script's declarations are evaluated as drl check
 * evaluates them: nothing is simulated, no field run starts (a rehearsal
 * script holds the field runs that will drive this very plant). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "lang.h"
#include "thesis/drl_thesis.h"
#include "plc_model.h"

#define PLANT_DT 0.0025

struct plc_plant {
    drl_drill dr;
    drl_strata bench;          /* the thesis plant's */
    const drl_strata *st;      /* bench, or the script's */
    drl_script *script;        /* owns the model's strata */
    drl_plantsig s;            /* the true signals */
    int fx_on;                 /* effects or actuator gains to step */
    drl_fxstate fxs;
    char what[256];
};

enum { C_DEPTH = 1, C_FEED = 3, C_RPM = 5, C_ROP = 6, C_PROT = 7, C_RN = 8,
       C_MSE = 10 };

static void say_diags(const drl_script *s)
{
    for (int i = 0; i < drl_script_ndiags(s); i++) {
        const drl_diag *d = drl_script_diag(s, i);
        if (!d->file) {
            fprintf(stderr, "drl: plc: %s\n", d->msg);
            continue;
        }
        char buf[1024];
        drl_diag_format(d, buf, sizeof buf);
        fputs(buf, stderr);
    }
}

static int open_model(plc_plant *p, const char *file, const char *name,
                      const char *stdlib_dir)
{
    if (access(file, R_OK)) {
        fprintf(stderr, "drl: plc: %s: %s\n", file, strerror(errno));
        return 66;
    }
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = stdlib_dir;
    o.check_only = 1;
    o.no_logs = 1;
    if (!(p->script = drl_script_new(&o))) return 70;
    drl_script_status st = drl_script_run_file(p->script, file);
    if (st != DRL_SCRIPT_OK) {
        say_diags(p->script);
        return st == DRL_SCRIPT_NOINPUT ? 66 : st == DRL_SCRIPT_ERROR ? 65 : 70;
    }
    drl_model *md = malloc(sizeof *md);
    char err[512];
    if (!md) return 70;
    if (drl_script_model(p->script, name, md, err, sizeof err)) {
        fprintf(stderr, "drl: plc: %s: %s\n", file, err);
        free(md);
        return 64;
    }
    p->dr = md->drill;
    p->st = md->strata;
    p->s.depth = md->d0;
    double kf = md->feed_gain > 0 ? md->feed_gain : 1;
    double kr = md->rot_gain > 0 ? md->rot_gain : 1;
    drl_err e;
    if (drl_fxstate_init(&p->fxs, md->fx, md->nfx, kf, kr, PLANT_DT, &e)) {
        fprintf(stderr, "drl: plc: %s: model %s: %s\n", file, name, e.msg);
        free(md);
        return 65;
    }
    p->fx_on = md->nfx > 0 || kf != 1 || kr != 1;
    snprintf(p->what, sizeof p->what, "model %s of %s, %d effect%s", name, file,
             md->nfx, md->nfx == 1 ? "" : "s");
    free(md);
    return 0;
}

plc_plant *plc_plant_open(const char *file, const char *model,
                          const char *stdlib_dir, int *rc)
{
    drl_err e;
    plc_plant *p = calloc(1, sizeof *p);
    if (!p) {
        fprintf(stderr, "drl: plc: out of memory\n");
        *rc = 70;
        return NULL;
    }
    if (file) {
        if ((*rc = open_model(p, file, model, stdlib_dir))) {
            plc_plant_close(p);
            return NULL;
        }
    } else {
        drl_thesis_bench(&p->bench);
        p->st = &p->bench;
        p->s.depth = 0.1;
        snprintf(p->what, sizeof p->what, "P&H 120A on the Table 10 bench");
        if (drl_thesis_ph120a(&p->dr, DRL_ACT_THESIS, 1, &e)) {
            fprintf(stderr, "drl: plc: %s\n", e.msg);
            plc_plant_close(p);
            *rc = 70;
            return NULL;
        }
    }
    if (drl_act_set_rate(&p->dr.feed, PLANT_DT, &e) ||
        drl_act_set_rate(&p->dr.rot, PLANT_DT, &e)) {
        fprintf(stderr, "drl: plc: %s\n", e.msg);
        plc_plant_close(p);
        *rc = 70;
        return NULL;
    }
    drl_act_reset(&p->dr.feed, 0);
    drl_act_reset(&p->dr.rot, 0);
    if (p->fx_on) drl_fxstate_reset(&p->fxs, 0, 0, p->s.depth);
    p->s.layer = drl_strata_find(p->st, p->s.depth, 0);
    *rc = 0;
    return p;
}

void plc_plant_step(plc_plant *p, double feed_set, double rpm_set, double dt,
                    drl_plantsig *seen)
{
    if (!p->fx_on) { /* the thesis plant's own steps */
        drl_plant_advance(&p->dr, p->st, feed_set, rpm_set, dt, &p->s);
        *seen = p->s;
        return;
    }
    drl_plant_advance_fx(&p->dr, p->st, &p->fxs, feed_set, rpm_set, dt, &p->s);
    double row[DRL_NCOLS];
    drl_fx_sense(&p->fxs, &p->s, row);
    *seen = p->s;
    seen->depth = row[C_DEPTH];
    seen->feed = row[C_FEED];
    seen->rpm = row[C_RPM];
    seen->rop = row[C_ROP];
    seen->prot = row[C_PROT];
    seen->rn = row[C_RN];
    seen->mse = row[C_MSE];
}

void plc_plant_start(const plc_plant *p, drl_plantsig *seen) { *seen = p->s; }

const char *plc_plant_what(const plc_plant *p) { return p->what; }

void plc_plant_close(plc_plant *p)
{
    if (!p) return;
    drl_script_free(p->script);
    free(p);
}
