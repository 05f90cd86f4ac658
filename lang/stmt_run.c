/* stmt_run.c - the run statement: a run record's core objects built and
 * simulated, its log kept; and the set-up run, tune and field runs share */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"

/* the run log's sink: the core appends the row (and its envelope) to the
 * record; here the script's row budget, Ctrl-C and progress are seen */
typedef struct {
    interp *in;
    runres *rr;
    int over;
    int interrupted;
    /* progress: every WORK_STEPS plant steps or so, when asked for */
    long since, every;
    drl_work w;
    double d0;
} logctx;

#define WORK_STEPS 4096

static void work_at(logctx *c, const drl_row *row)
{
    c->w.done = c->w.unit[0] == 'f' ? row->depth - c->d0 : row->t;
    c->in->o->work(c->in->o->work_ctx, &c->w);
}

static int log_row(void *ctx, const drl_row *row)
{
    logctx *c = ctx;
    if (c->in->o->interrupt && *c->in->o->interrupt) {
        c->interrupted = 1;
        return 1;
    }
    if (c->in->rows_total >= EV_MAXROWS) {
        c->over = 1;
        return 1;
    }
    c->in->rows_total++;
    if (c->in->o->work && ++c->since >= c->every) {
        c->since = 0;
        work_at(c, row);
    }
    return 0;
}

/* A run's bounds (bi_bound, args.c: 1e12 rpm once simulated to a Prot of
 * 3.9e10 psi); the speed, pressure and depth ones are shared with the
 * builtins */
/* a depth to stop at: zero or less was once ignored, now refused */
static const bi_bound B_TARGET = {0, 10000, 1, "ft", "deeper than any rotary "
                                  "hole"};
/* a hole takes minutes to hours, a field run a shift: 1e6 s is 11.6 days */
static const bi_bound B_TIME = {0, 1e6, 1, "s", "11.6 days of drilling"};
/* below 10 us is far finer than any actuator's milliseconds; above 1 s
 * the discretised lags of a few seconds lose their shape */
static const bi_bound B_DT = {1e-5, 1, 0, "s", "a finer step is wasted, a "
                              "coarser one loses the lags"};
/* at about 60 ns a step, 4e8 steps (1e6 s at the default 2.5 ms) is a
 * minute or so of computing: a finer step needs a shorter run */
#define RUN_STEPS_MAX 4e8
/* Ctrl-C is seen at each logged row (log_row): at most 1e6 steps apart,
 * a few tenths of a second */
#define LOG_STEPS_MAX 1e6

/* until: depth >= D | time >= T | both joined by 'or' */
static void stop_of(interp *in, const node *n, double *depth, double *tmax,
                    env_eval_fn ev, void *ctx)
{
    if (n->k == N_BIN && n->u.op.op == T_OR) {
        stop_of(in, n->u.op.a, depth, tmax, ev, ctx);
        stop_of(in, n->u.op.b, depth, tmax, ev, ctx);
        return;
    }
    if (n->k == N_BIN && (n->u.op.op == T_GE || n->u.op.op == T_GT) &&
        n->u.op.a->k == N_NAME) {
        const node *l = n->u.op.a;
        value v = ev(ctx, n->u.op.b);
        if (l->u.str.len == 5 && !memcmp(l->u.str.s, "depth", 5)) {
            *depth = bi_within(in, n->u.op.b, "until: depth",
                            ev_want_num(in, n->u.op.b, &v, DIM_FT,
                                        "until: depth"), &B_TARGET);
            return;
        }
        if (l->u.str.len == 4 && !memcmp(l->u.str.s, "time", 4)) {
            *tmax = bi_within(in, n->u.op.b, "until: time",
                           ev_want_num(in, n->u.op.b, &v, DIM_S, "until: time"),
                           &B_TIME);
            return;
        }
    }
    ev_error(in, n, "until: expected 'depth >= D', 'time >= T', or both "
             "joined by 'or'");
}

const drl_sched *run_rpm_arg(interp *in, const value *v, drl_simcfg *cfg,
                            const char *what)
{
    if (v->k == V_OBJ && v->ok == O_SCHED) {
        if (!dim_eq(v->d, DIM_RPM))
            ev_error(in, v->at, "%s: 'rpm' schedule steps psi, not rpm", what);
        return v->obj;
    }
    char w[64];
    snprintf(w, sizeof w, "%s: 'rpm'", what);
    cfg->rpm_set = bi_within(in, v->at, w,
                          ev_want_num(in, v->at, v, DIM_RPM, w) * 60.0, &BI_RPM);
    return NULL;
}

void run_cfg(interp *in, const node *at, const value *rec,
                const node *until, env_eval_fn ev, void *ctx, drl_simcfg *cfg,
                const char *what)
{
    const value *v;
    char w[64];
    const node *limit_at = at, *log_at = at;
    if ((v = ev_field(rec, "from"))) {
        snprintf(w, sizeof w, "%s: 'from'", what);
        cfg->d0 = bi_within(in, ev_at(v, at), w,
                         ev_want_num(in, ev_at(v, at), v, DIM_FT, w), &BI_DEPTH);
    }
    if ((v = ev_field(rec, "limit"))) {
        snprintf(w, sizeof w, "%s: 'limit'", what);
        limit_at = ev_at(v, at);
        cfg->t_max = bi_within(in, limit_at, w,
                            ev_want_num(in, limit_at, v, DIM_S, w), &B_TIME);
    }
    if ((v = ev_field(rec, "dt"))) {
        snprintf(w, sizeof w, "%s: 'dt'", what);
        cfg->dt = bi_within(in, ev_at(v, at), w,
                         ev_want_num(in, ev_at(v, at), v, DIM_S, w), &B_DT);
    }
    double log = 0.01;
    if ((v = ev_field(rec, "log"))) {
        snprintf(w, sizeof w, "%s: 'log'", what);
        log_at = ev_at(v, at);
        log = ev_want_num(in, log_at, v, DIM_S, w);
    }
    if ((v = ev_field(rec, "sensor_noise"))) {
        /* { rn: 0.01 in/rev, prot: 20 psi, seed: 1 }: what the controller
         * reads is off by white noise of these standard deviations */
        snprintf(w, sizeof w, "%s: 'sensor_noise'", what);
        if (v->k != V_REC || v->tkeys)
            ev_error(in, ev_at(v, at), "%s is a record, as in { rn: 0.01 in/rev, "
                     "prot: 20 psi, seed: 1 }", w);
        for (int i = 0; i < v->n; i++) {
            const value *x = &v->items[i];
            const char *k = v->keys[i];
            int kl = v->klens[i];
            const node *xa = ev_at(x, at);
            if (kl == 2 && !memcmp(k, "rn", 2)) {
                cfg->noise_rn = ev_want_num(in, xa, x, DIM_INREV, w);
                if (!(cfg->noise_rn >= 0 && cfg->noise_rn <= 1))
                    ev_error(in, xa, "%s: 'rn' is a standard deviation from 0 to "
                             "1 in/rev", w);
            } else if (kl == 4 && !memcmp(k, "prot", 4)) {
                cfg->noise_prot = ev_want_num(in, xa, x, DIM_PSI, w);
                if (!(cfg->noise_prot >= 0 && cfg->noise_prot <= 5000))
                    ev_error(in, xa, "%s: 'prot' is a standard deviation from 0 "
                             "to 5000 psi", w);
            } else if (kl == 4 && !memcmp(k, "seed", 4)) {
                double sd = ev_want_num(in, xa, x, DIM_NONE, w);
                if (!(sd >= 0 && sd <= 4294967295.0 && sd == floor(sd)))
                    ev_error(in, xa, "%s: 'seed' is a whole number from 0", w);
                cfg->noise_seed = (unsigned)sd;
            } else {
                ev_error(in, xa, "%s takes rn, prot and seed; found '%.*s'", w, kl, k);
            }
        }
    }
    if (until) {
        double dstop = 0, tm = 0;
        stop_of(in, until, &dstop, &tm, ev, ctx);
        if (dstop > 0) cfg->depth_stop = dstop;
        if (tm > 0) {
            cfg->t_max = tm;
            limit_at = until;
        }
    }
    if (cfg->t_max / cfg->dt > RUN_STEPS_MAX)
        ev_error(in, limit_at, "%s: %g s in steps of %g s is %.3g plant steps: "
                 "at most %.0e (a minute or so of computing); shorten the run "
                 "or lengthen 'dt'", what, cfg->t_max, cfg->dt,
                 cfg->t_max / cfg->dt, RUN_STEPS_MAX);
    double r = log / cfg->dt;
    if (!(r >= 0.5) || !isfinite(r))
        ev_error(in, log_at, "%s: 'log' (%g s) is shorter than the plant step "
                 "(%g s)", what, log, cfg->dt);
    if (r > LOG_STEPS_MAX)
        ev_error(in, log_at, "%s: 'log' (%g s) is %.3g plant steps of %g s: at "
                 "most %.0e, so that Ctrl-C is seen between logged rows", what,
                 log, r, cfg->dt, LOG_STEPS_MAX);
    cfg->decim = (int)lround(r);
}

/* The model goes on in the last rock below a stack's declared bottom
 * (layers of a thickness); say so once, where the bit crossed it */
static void below_bottom(interp *in, const runres *rr)
{
    const drl_strata *st = rr->strata;
    /* a run that stops on a depth at or above the bottom passes it by a
     * plant step's travel at most: that is no drilling below */
    if (!st || !(st->bottom > 0) || !rr->rec.n ||
        !(rr->depth_end > st->bottom) ||
        (rr->depth_stop > 0 && rr->depth_stop <= st->bottom))
        return;
    int last = st->n - 1;
    ev_say(in, "warning: run %.*s: drilled below the last layer (%s, %g ft "
           "to %g ft), on to %.3f ft; the rock below %g ft is taken to be "
           "the same", rr->nlen, rr->name, st->rock[last].name,
           st->top[last], st->bottom, rr->depth_end, st->bottom);
}

/* the name a value was given by, when it was written as a plain name */
static void named_as(const value *v, const char **s, int *len)
{
    if (v->at && v->at->k == N_NAME) {
        *s = v->at->u.str.s;
        *len = v->at->u.str.len;
    }
}

/* builds the core objects of a run record and simulates it (not in check
 * mode); 'until' is analysed, not evaluated: depth >= D, time >= T */
static runres *simulate(interp *in, const node *at, const char *name,
                        int nlen, const value *rec, const node *until,
                        env_eval_fn ev, void *ctx)
{
    runres *rr = ar_alloc(&in->a, sizeof *rr);
    /* check mode validates every run on one scratch simulator */
    drl_sim *sim = in->dry && in->scratch_sim ? in->scratch_sim
                                              : ar_alloc(&in->a, sizeof *sim);
    if (in->dry) in->scratch_sim = sim;
    drl_ctl *ctl = ar_alloc(&in->a, sizeof *ctl);
    drl_sched *feed1 = ar_alloc(&in->a, sizeof *feed1);
    drl_sched *rpm1 = ar_alloc(&in->a, sizeof *rpm1);
    if (!rr || !sim || !ctl || !feed1 || !rpm1)
        ev_oom(in, at);
    rr->name = name;
    rr->nlen = nlen;
    rr->at = at;
    in->nan_arg = 0;
    rr->next = in->runs;
    in->runs = rr;
    const value *v;
    /* a model gives the drill, and the strata and start depth unless
     * the run gives its own, and the effects its truth has */
    ms_simmodel *mm = NULL;
    const void *ds;
    const drl_strata *st;
    if ((v = ev_field(rec, "model"))) {
        const value *dv = ev_field(rec, "drill");
        if (dv)
            ev_error(in, ev_at(dv, at), "run %.*s: give 'model' or 'drill', not "
                     "both (a model has its drill)", nlen, name);
        mm = ar_alloc(&in->a, sizeof *mm);
        if (!mm) ev_oom(in, at);
        ms_model_parts(in, ev_at(v, at), v, "run: 'model'", mm);
        ds = mm->drill;
        named_as(v, &rr->drill_name, &rr->drill_nlen);
    } else {
        if (!(v = ev_field(rec, "drill")))
            ev_error(in, at, "run %.*s: needs 'drill' (or a 'model')", nlen, name);
        ds = ev_want_obj(in, v->at, v, O_DRILL, "run: 'drill'");
        named_as(v, &rr->drill_name, &rr->drill_nlen);
    }
    rr->drill = ds;
    if ((v = ev_field(rec, "strata"))) {
        st = ev_want_obj(in, v->at, v, O_STRATA, "run: 'strata'");
        named_as(v, &rr->strata_name, &rr->strata_nlen);
    } else if (mm) {
        st = mm->strata;
    } else {
        ev_error(in, at, "run %.*s: needs 'strata'", nlen, name);
    }
    rr->rpm_set = rr->feed_set = NAN;
    drl_simcfg cfg;
    drl_simcfg_default(&cfg);
    cfg.t_max = 3600;
    if (mm) cfg.d0 = mm->d0; /* 'from' may say otherwise */
    const value *cv = ev_field(rec, "controller");
    const value *fv = ev_field(rec, "feed");
    drl_ctl *pctl = NULL;
    const drl_sched *fs = NULL, *rs = NULL;
    if (cv && fv)
        ev_error(in, fv->at, "run: give 'controller' or 'feed', not both");
    if (cv) {
        drl_ctlspec *cs = ev_want_obj(in, cv->at, cv, O_CTL, "run: 'controller'");
        drl_err e;
        bi_core(in, cv->at, "run", drl_ctl_init(ctl, &cs->rn, &cs->prot, &cs->p,
                                             cs->logic, cs->bumpless, &e), &e);
        pctl = ctl;
        rr->ctl = cs;
        named_as(cv, &rr->ctl_name, &rr->ctl_nlen);
    } else if (fv) {
        if (fv->k == V_OBJ && fv->ok == O_SCHED) {
            if (!dim_eq(fv->d, DIM_PSI))
                ev_error(in, fv->at, "run: 'feed' schedule steps rpm, not psi");
            fs = fv->obj;
        } else {
            double x = 0, w = bi_within(in, fv->at, "run: 'feed'",
                                     ev_want_num(in, fv->at, fv, DIM_PSI,
                                                 "run: 'feed'"), &BI_PSI);
            rr->feed_set = w;
            drl_err e;
            bi_core(in, fv->at, "run", drl_sched_init(feed1, 0, &x, &w, 1, &e), &e);
            fs = feed1;
        }
    } else {
        ev_error(in, at, "run %.*s: needs 'controller' (closed loop) or 'feed' "
                 "(open loop)", nlen, name);
    }
    if (fv) named_as(fv, &rr->feed_name, &rr->feed_nlen);
    if ((v = ev_field(rec, "rpm"))) {
        rs = run_rpm_arg(in, v, &cfg, "run");
        named_as(v, &rr->rpm_name, &rr->rpm_nlen);
    } else {
        ev_error(in, at, "run %.*s: needs 'rpm'", nlen, name);
    }
    run_cfg(in, at, rec, until, ev, ctx, &cfg, "run");
    if (!rs) rr->rpm_set = cfg.rpm_set;
    rr->d0 = cfg.d0;
    rr->t_max = cfg.t_max;
    rr->dt = cfg.dt;
    rr->dt_log = cfg.decim * cfg.dt;
    rr->depth_stop = cfg.depth_stop;
    rr->strata = st;
    drl_err e;
    /* the runtime drill, built into the simulator's own copy */
    lp_drill_build(in, at, ds, &sim->drill);
    if (mm) ms_model_apply(mm, &sim->drill);
    bi_core(in, at, "run", drl_sim_init(sim, &cfg, &sim->drill, st, pctl, fs, rs,
                                     &e), &e);
    /* the model's effects in the loop: a state of their own for this run
     * (large: the sensors' delay lines), freed once it has run */
    drl_fxstate *fx = NULL;
    if (mm && (mm->nfx || mm->feed_gain || mm->rot_gain)) {
        fx = malloc(sizeof *fx);
        if (!fx) ev_oom(in, at);
        drl_status fs2 = drl_fxstate_init(fx, mm->fx, mm->nfx, mm->feed_gain,
                                          mm->rot_gain, cfg.dt, &e);
        if (!fs2) fs2 = drl_sim_effects(sim, fx, &e);
        if (fs2) {
            free(fx);
            ev_error(in, ev_at(ev_field(rec, "model"), at), "run %.*s: the "
                     "model's effects: %s", nlen, name, e.msg);
        }
        if (in->dry) { /* checked; the scratch simulator keeps none */
            drl_sim_effects(sim, NULL, &e);
            free(fx);
            fx = NULL;
        }
    }
    int picked = !in->o->only || (strlen(in->o->only) == (size_t)nlen &&
                                  !memcmp(in->o->only, name, (size_t)nlen));
    if (in->o->only && picked) in->only_matched = 1;
    if (in->nan_arg && !in->dry) { /* its set-up reads a run not simulated */
        if (fx) {
            sim->fx = NULL;
            free(fx);
        }
        if (in->o->out) {
            char line[200];
            snprintf(line, sizeof line, "run %.*s: not simulated: its set-up "
                     "reads a run that --only left out", nlen, name);
            in->o->out(in->o->out_ctx, line);
        }
        return rr;
    }
    /* check mode builds and validates everything but does not simulate;
     * --only NAME simulates that run alone */
    if (in->dry || !picked) {
        if (fx) {
            sim->fx = NULL;
            free(fx);
        }
        return rr;
    }
    /* the log is held for the queries: bound it before the run */
    /* the log grows with the rows the run really makes (a run that stops
     * early holds no more than it logged), within one budget for the
     * whole script */
    logctx lc = {in, rr, 0, 0, 0, 0, {0}, cfg.d0};
    /* the record grows with the rows the run really makes (a run that
     * stops early holds no more than it logged) and spills to a
     * temporary file past DRL_REC_MEM_MAX, within one row budget for the
     * whole script */
    drl_rec_init_grow(&rr->rec, 0, NULL);
    /* progress counts plant steps through the logged rows */
    lc.every = WORK_STEPS / cfg.decim > 1 ? WORK_STEPS / cfg.decim : 1;
    lc.w.kind = "run";
    lc.w.name = name; /* names are terminated where they were declared */
    if (cfg.depth_stop > 0) {
        lc.w.unit = "ft";
        lc.w.total = cfg.depth_stop - cfg.d0;
    } else {
        lc.w.unit = "s";
        lc.w.total = cfg.t_max;
    }
    /* a run that can only end on its time limit logs a known number of
     * rows: refuse it before simulating, not when the budget runs out */
    if (cfg.depth_stop <= 0 &&
        drl_sim_rows_needed(sim) > EV_MAXROWS - in->rows_total)
        lc.over = 1;
    drl_status stt = lc.over ? DRL_OK
                             : drl_sim_run(sim, &rr->rec, log_row, &lc, &e);
    if (fx) {
        sim->fx = NULL;
        free(fx);
    }
    drl_err e2;
    drl_status fst = drl_rec_finish(&rr->rec, &e2);
    if (lc.over)
        ev_error(in, at, "run %.*s: the script's logs would pass %d million "
                 "rows (one every %g s); raise 'log' or lower 'limit'", nlen,
                 name, EV_MAXROWS / 1000000, rr->dt_log);
    if (lc.interrupted) {
        *in->o->interrupt = 0;
        in->status = DRL_SCRIPT_STOPPED;
        ev_error(in, at, "run %.*s: interrupted at t = %.2f s", nlen, name,
                 fst == DRL_OK && rr->rec.n ? rr->rec.rows[rr->rec.n - 1].t
                                            : sim->t);
    }
    if (fst) {
        in->status = DRL_SCRIPT_IO;
        ev_error(in, at, "run %.*s: %s", nlen, name, e2.msg);
    }
    if (stt == DRL_ENOMEM || stt == DRL_EIO) {
        in->status = stt == DRL_EIO ? DRL_SCRIPT_IO : DRL_SCRIPT_INTERNAL;
        ev_error(in, at, "run %.*s: %s", nlen, name, e.msg);
    }
    if (in->o->work && rr->rec.n) work_at(&lc, &rr->rec.rows[rr->rec.n - 1]);
    rr->simulated = 1;
    rr->switches = pctl ? pctl->sup.switches : 0;
    if (rr->rec.n) {
        rr->t_end = rr->rec.rows[rr->rec.n - 1].t;
        rr->depth_end = rr->rec.rows[rr->rec.n - 1].depth;
    }
    if (in->o->out_dir && !in->o->no_logs && rr->rec.n) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%.*s.csv", in->o->out_dir, nlen, name);
        FILE *f = fopen(path, "w");
        int bad = !f || drl_csv_header(f);
        for (size_t i = 0; !bad && i < rr->rec.n; i++)
            bad = drl_csv_row(f, &rr->rec.rows[i]);
        if (f && fclose(f)) bad = 1;
        if (bad) {
            in->status = DRL_SCRIPT_IO;
            ev_error(in, at, "run %.*s: cannot write '%s'", nlen, name, path);
        }
    }
    if (stt) {
        in->status = DRL_SCRIPT_INTERNAL;
        ev_error(in, at, "run %.*s: %s", nlen, name, e.msg);
    }
    return rr;
}

static value s_run(interp *in, const stmt_args *a)
{
    const node *rn = a->st->u.st.v;
    for (int i = 0; i < rn->u.list.n; i++)
        if (rn->u.list.it[i].v->k == N_WHEN)
            ev_error(in, rn->u.list.it[i].v, "run %s: 'when' rules belong to "
                     "field runs: add a 'driver'", a->name);
    value v = ev_nil();
    v.k = V_RUN;
    v.run = simulate(in, a->st, a->name, a->nlen, a->rec, a->until, a->ev,
                     a->ctx);
    if (!in->dry && v.run->simulated) {
        in->runs_done++;
        ev_run_summary(in, v.run);
        below_bottom(in, v.run);
    }
    return v;
}

/* a run's fields: the checker's list and drl help's text */
#define RUN_FIELDS(X)                                                        \
    X("drill", "a drill", "the drill (feed and rotary actuators)")          \
    X("model", "a model", "instead of 'drill': its drill, strata, start "   \
      "depth and effects (the truth the controller meets)")                  \
    X("strata", "a strata", "the rock layers it drills (with a model: its own)") \
    X("controller", "a controller", "closed loop (rn_prot or piv)")         \
    X("feed", "a schedule or a pressure (psi)",                              \
      "open loop instead of a controller")                                   \
    X("rpm", "a speed (rpm) or a schedule", "the rotary speed")             \
    X("from", "a depth (ft)", "start depth; default 0 ft")                  \
    X("until", "a condition", "depth >= D, time >= T, or both joined by or") \
    X("limit", "a time (s)", "time limit; default 3600 s")                  \
    X("dt", "a time (s)", "plant step; default 2.5 ms")                     \
    X("log", "a time (s)", "logging interval; default 10 ms")                \
    X("sensor_noise", "a record", "{ rn: in/rev, prot: psi, seed }: white noise " \
      "on what the controller reads; default none")
static const ev_fdoc run_fields_doc[] = {RUN_FIELDS(EV_FDOC)};

static const stmt_def run_stmts[] = {
    {"run", NULL, 1, s_run,
     "run NAME { drill (or model), strata, controller or feed, rpm, from, "
     "until, limit, dt, log }",
     "simulates a drill through its strata and names the result (its "
     "signals: NAME.feed, NAME.rn, ...); with a 'driver' it is a field run "
     "(drl help field-run)" RUN_FIELDS(EV_FTEXT),
     run_fields_doc, EV_COUNT(run_fields_doc)},
};

const ev_lib run_lib = {NULL, 0, run_stmts, EV_COUNT(run_stmts)};
