/* stmt_tune.c - the tune statement: reads its record, builds the tuner and
 * its scenarios, searches, reports (text, a .drl snippet, JSON) and binds
 * the result to the statement's name. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libs.h"


/* ------------------------------------------------ units of parameters */

/* the language's dimension of a core unit, and the factor from the
 * language's canonical value to the core's */
static dim unit_dim(const char *u, double *to_core)
{
    *to_core = 1;
    if (!strcmp(u, "psi")) return DIM_PSI;
    if (!strcmp(u, "s")) return DIM_S;
    if (!strcmp(u, "in/rev")) {
        *to_core = 12.0;
        return DIM_INREV;
    }
    return DIM_NONE;
}

static double to_core(interp *in, const node *at, double x, dim d,
                      const char *unit, const char *what)
{
    double f;
    dim want = unit_dim(unit, &f);
    value v = ev_num(x, d);
    return ev_want_num(in, at, &v, want, what) * f;
}

static double whole(interp *in, const value *v, double lo, const char *what)
{
    double x = ev_want_num(in, v->at, v, DIM_NONE, what);
    if (!(x >= lo) || x != floor(x) || x > 1e9)
        ev_error(in, v->at, "%s: expected a whole number from %g, found %g",
                 what, lo, x);
    return x;
}

/* a value or a list of values, as a list */
static void as_list(const value *v, const value **items, int *n)
{
    if (v->k == V_LIST) {
        *items = v->items;
        *n = v->n;
    } else {
        *items = v;
        *n = 1;
    }
}


static void js_cost(sbuf *s, const drl_costval *v, const drl_costcfg *c)
{
    sb_add(s, "{\"total\": ");
    js_num(s, v->total);
    for (int i = 0; i < DRL_NTERMS; i++) {
        sb_add(s, ", \"%s\": ", drl_term_name(i));
        js_num(s, v->term[i]);
        sb_add(s, ", \"%s_weighted\": ", drl_term_name(i));
        js_num(s, v->term[i] * c->w[i]);
    }
    sb_add(s, ", \"diverged\": %s, \"incomplete\": %s}",
           v->diverged ? "true" : "false", v->incomplete ? "true" : "false");
}

/* ----------------------------------------------------- the snippet */

static void snip_piv(sbuf *s, const char *name, const char *loop,
                     const drl_pivcfg *c)
{
    static const char *const aw[] = {"none", "clamp", "backcalc",
                                     "conditional"};
    const struct { const char *k; double x; const char *u; } f[] = {
        {"kp", c->kp, ""}, {"ki", c->ki, ""}, {"kv", c->kv, ""},
        {"k", c->k, ""}, {"tau", c->tau, " s"}, {"ts", c->ts, " s"},
        {"umin", c->umin, " psi"}, {"umax", c->umax, " psi"},
        {"imin", c->imin, " psi"}, {"imax", c->imax, " psi"},
        {"preload", c->preload, " psi"}, {"vmax", c->vmax, " psi"},
        {"tt", c->tt, " s"}, {"band", c->cond_band, ""}};
    sb_add(s, "piv %s_%s = piv(", name, loop);
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++) {
        if (!isfinite(f[i].x)) continue; /* band: none */
        sb_add(s, "%s%s = ", i == 0 ? "" : i % 4 == 0 ? ",\n    " : ", ", f[i].k);
        sb_num(s, f[i].x);
        sb_add(s, "%s", f[i].u);
    }
    sb_add(s, ", antiwindup = %s, ki_per_sample = %s)\n", aw[c->aw],
           c->ki_per_sample ? "true" : "false");
}

static void snippet(sbuf *s, const char *name, const char *from,
                    const drl_ctlspec *c, const char *head)
{
    sb_add(s, "# %s: %s\n", name, head);
    sb_add(s, "# tuned by drl from %s; load it with use \"./%s.drl\"\n", from,
           name);
    snip_piv(s, name, "rn", &c->rn);
    snip_piv(s, name, "prot", &c->prot);
    sb_add(s, "presets %s_presets = presets { rn_max: ", name);
    sb_num(s, c->p.rn_max);
    sb_add(s, " in/rev, rn_set: ");
    sb_num(s, c->p.rn_set);
    sb_add(s, " in/rev,\n    pr_max: ");
    sb_num(s, c->p.pr_max);
    sb_add(s, " psi, pr_set: ");
    sb_num(s, c->p.pr_set);
    sb_add(s, " psi }\n");
    sb_add(s, "controller %s = rn_prot { rn: %s_rn, prot: %s_prot, presets: "
           "%s_presets,\n    logic: %s, bumpless: %s }\n", name, name, name,
           name, c->logic == DRL_LOGIC_SEC74 ? "section_7_4" : "plain",
           c->bumpless ? "true" : "false");
}

/* ------------------------------------------------------ the report */

typedef struct {
    const char *name;
    double lo, hi, start, tuned;
    int log, clamped;
    const char *unit;
} varinfo;

static const char *claim_word(int pass) { return pass ? "pass" : "FAIL"; }

/* "lower" or "upper" when the tuned value ends on (within 0.1 % of the
 * range, on the search's own scale) a bound: the optimum may lie outside */
static const char *at_bound(const varinfo *v)
{
    double lo = v->log ? log(v->lo) : v->lo, hi = v->log ? log(v->hi) : v->hi;
    double x = v->log ? log(v->tuned) : v->tuned, tol = 1e-3 * (hi - lo);
    if (!isfinite(x)) return NULL;
    if (x <= lo + tol) return "lower";
    if (x >= hi - tol) return "upper";
    return NULL;
}

/* ------------------------------------------- scenarios and violations */

/* the values a scenario set is built from, to name its scenarios */
typedef struct {
    const char *set;           /* "training", "held_out" */
    const value *drills, *strata, *rpms;
    int nd, ns, nr;
    const node *drill_at, *strata_at, *rpm_at;
    const double *gains;       /* each actuator variant's feed gain factor */
    const double *taus;        /* ... and its time constant factor */
    int ng;                    /* the variants: feed_gain x feed_tau */
    int show_g, show_t;        /* name the factor that varies */
    int models;                /* drills are models; strata NULL: their own */
} scset;

/* one value of a list field: its name where it was written by name, else
 * list[i] of a named list, else the value itself (130 rpm), else kind #i */
static void item_name(const value *items, int n, int i, const node *field_at,
                      const char *kind, char *buf, size_t len)
{
    const value *v = &items[i];
    if (v->at && v->at->k == N_NAME)
        snprintf(buf, len, "%.*s", v->at->u.str.len, v->at->u.str.s);
    else if (n > 1 && field_at && field_at->k == N_NAME)
        snprintf(buf, len, "%.*s[%d]", field_at->u.str.len, field_at->u.str.s, i);
    else if (n == 1 && field_at && field_at->k == N_NAME)
        snprintf(buf, len, "%.*s", field_at->u.str.len, field_at->u.str.s);
    else if (v->k == V_NUM)
        ev_show(v, buf, len);
    else
        snprintf(buf, len, "%s %d", kind, i + 1);
}

/* "held_out 3 (ph120a, held[2], 130 rpm)": scenario k of the set, counted
 * from 1, with the drill (and its feed gain factor, when there are
 * several), strata and rpm it runs (add_scenarios' order) */
static void sc_name(const scset *c, int k, char *buf, size_t len)
{
    int per_d = c->ng * c->ns * c->nr;
    int d = k / per_d, g = k / (c->ns * c->nr) % c->ng, s = k / c->nr % c->ns,
        r = k % c->nr;
    char dn[64], sn[64] = "its strata", rn[64], gn[40] = "";
    item_name(c->drills, c->nd, d, c->drill_at, c->models ? "model" : "drill",
              dn, sizeof dn);
    if (c->strata)
        item_name(c->strata, c->ns, s, c->strata_at, "strata", sn, sizeof sn);
    item_name(c->rpms, c->nr, r, c->rpm_at, "rpm", rn, sizeof rn);
    if (c->show_g && c->show_t)
        snprintf(gn, sizeof gn, " feed x%g, tau x%g", c->gains[g], c->taus[g]);
    else if (c->show_g)
        snprintf(gn, sizeof gn, " feed x%g", c->gains[g]);
    else if (c->show_t)
        snprintf(gn, sizeof gn, " feed tau x%g", c->taus[g]);
    snprintf(buf, len, "%s %d (%s%s, %s, %s)", c->set, k + 1, dn, gn, sn, rn);
}

static const char *const lim_unit[DRL_NLIMS] = {"psi", "in/rev", "psi"};

/* every limit the tuned controller breaks, scenario by scenario: in the
 * text (the first few per limit and set) and in the JSON (all) */
static void violations(interp *in, sbuf *js, const drl_costcfg *cc,
                       const scset *sets, const drl_costval *const *per,
                       const int *nsc, int nsets)
{
    enum { SHOWN = 8 };
    int first = 1;
    if (js) sb_add(js, "[");
    for (int l = 0; l < DRL_NLIMS; l++) {
        if (!(cc->limit[l] > 0)) continue;
        for (int k = 0; k < nsets; k++) {
            int n = 0;
            for (int i = 0; i < nsc[k]; i++) {
                double peak = per[k][i].peak[l];
                if (!(peak > cc->limit[l])) continue;
                char nm[240];
                sc_name(&sets[k], i, nm, sizeof nm);
                if (!js && n < SHOWN)
                    ev_say(in, "  limit %s <= %g %s violated in scenario %s: "
                           "%.4g %s (by %.3g %s)", drl_limit_name(l),
                           cc->limit[l], lim_unit[l], nm, peak, lim_unit[l],
                           peak - cc->limit[l], lim_unit[l]);
                n++;
                if (!js) continue;
                sb_add(js, "%s{\"set\": \"%s\", \"scenario\": ",
                       first ? "" : ",\n   ", sets[k].set);
                first = 0;
                js_str(js, nm);
                sb_add(js, ", \"index\": %d, \"signal\": \"%s\", \"limit\": ",
                       i + 1, drl_limit_name(l));
                js_num(js, cc->limit[l]);
                js_field(js, "value", peak);
                js_field(js, "by", peak - cc->limit[l]);
                sb_add(js, ", \"unit\": \"%s\"}", lim_unit[l]);
            }
            if (!js && n > SHOWN)
                ev_say(in, "  limit %s: and %d more %s scenarios violate it "
                       "(the JSON report lists them all)", drl_limit_name(l),
                       n - SHOWN, sets[k].set);
        }
    }
    if (js) sb_add(js, "]");
}

/* ------------------------------------------------------- margins */

static const char *const mc_label[DRL_NMC] = {"Ms", "PM deg", "GM dB"};

static double mc_bound(const drl_costcfg *c, int k)
{
    return k == DRL_MC_MS ? c->ms_max : k == DRL_MC_PM ? c->pm_min : c->gm_min;
}

/* the bounded margins, start -> tuned, worst over layers and scenarios */
static void margins_text(interp *in, const drl_costcfg *cc, const drl_costval *m0,
                         const drl_costval *m1, int ref)
{
    for (int k = 0; k < DRL_NMC; k++) {
        double b = mc_bound(cc, k);
        if (!(b > 0)) continue;
        ev_say(in, "  %-10s %12.4g%s %12.4g   (%s %g in every layer, %s)%s",
               mc_label[k], m0->mc[k], ref ? "            -" : "", m1->mc[k],
               k == DRL_MC_MS ? "at most" : "at least", b,
               cc->nlopt_constraints ? "NLopt constraint" : "penalty",
               m1->mviol[k] > 0 ? "  VIOLATED" : "");
    }
}

/* "margins": the bounds, the worst start and tuned, and every layer of
 * every training scenario under the tuned controller */
static void margins_json(sbuf *s, const drl_costcfg *cc, const drl_costval *m0,
                         const drl_costval *m1, const scset *set,
                         const drl_costval *per, int nsc, const drl_tuner *t)
{
    sb_add(s, "{\"by\": \"%s\"", cc->nlopt_constraints ? "nlopt" : "penalty");
    for (int k = 0; k < DRL_NMC; k++) {
        double b = mc_bound(cc, k);
        sb_add(s, ", \"%s\": {\"bound\": ", drl_mc_name(k));
        js_num(s, b > 0 ? b : NAN);
        js_field(s, "start", m0->mc[k]);
        js_field(s, "tuned", m1->mc[k]);
        sb_add(s, ", \"met\": %s}", !(b > 0) ? "null"
                                  : m1->mviol[k] > 0 ? "false" : "true");
    }
    sb_add(s, ",\n  \"layers\": [");
    int first = 1;
    for (int i = 0; per && i < nsc; i++) {
        char nm[240];
        sc_name(set, i, nm, sizeof nm);
        const drl_strata *st = t->sim[i].strata;
        for (int j = 0; j < per[i].nlay; j++) {
            const drl_layer_margins *l = &per[i].lay[j];
            sb_add(s, "%s{\"scenario\": ", first ? "" : ",\n   ");
            first = 0;
            js_str(s, nm);
            sb_add(s, ", \"index\": %d, \"layer\": %d, \"rock\": ", i + 1,
                   l->layer + 1);
            js_str(s, st->rock[l->layer].name);
            sb_add(s, ", \"mode\": \"%s\", \"linearised\": %s",
                   l->mode ? "prot" : "rn", l->ok ? "true" : "false");
            js_field(s, "w0", l->w0);
            js_field(s, "n0", l->n0);
            double nan = NAN;
            js_field(s, "ms", l->ok ? l->m.ms : nan);
            js_field(s, "pm", l->ok ? l->m.pm_deg : nan);
            js_field(s, "gm", l->ok ? l->m.gm_db : nan);
            js_field(s, "dm", l->ok ? l->m.dm : nan);
            js_field(s, "fc", l->ok ? l->m.fc : nan);
            sb_add(s, ", \"stable\": %s}", !l->ok ? "null"
                                          : l->m.stable ? "true" : "false");
        }
    }
    sb_add(s, "]}");
}

static double pct(double before, double after)
{
    return before != 0 ? 100.0 * (after - before) / fabs(before) : 0;
}

static void write_json(interp *in, const node *st)
{
    const char *path = in->o->json_path;
    if (!path) return;
    FILE *f = fopen(path, "w");
    int bad = !f || fputs("{\"tunes\": [\n", f) < 0;
    for (int i = 0; !bad && i < in->ntune_json; i++)
        bad = fputs(in->tune_json[i], f) < 0 ||
              fputs(i + 1 < in->ntune_json ? ",\n" : "\n", f) < 0;
    if (!bad) bad = fputs("]}\n", f) < 0;
    if (f && fclose(f)) bad = 1;
    if (bad) {
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "tune: cannot write the JSON report '%s'", path);
    }
}

/* ------------------------------------------------- the statement */

/* the search's convergence: each new best, with its evaluation and time */
typedef struct {
    interp *in;
    const char *name;
    double (*pt)[3];  /* evaluation, best cost, s */
    int n, cap;
} progctx;

static void on_progress(void *ctx, const drl_opt_progress *p)
{
    progctx *c = ctx;
    if (c->n == 0 || p->best < c->pt[c->n - 1][1]) {
        if (c->n == c->cap) {
            int cap = c->cap ? 2 * c->cap : 64;
            void *np = realloc(c->pt, (size_t)cap * sizeof *c->pt);
            if (np) {
                c->pt = np;
                c->cap = cap;
            }
        }
        if (c->n < c->cap) {
            c->pt[c->n][0] = (double)p->evals;
            c->pt[c->n][1] = p->best;
            c->pt[c->n][2] = p->elapsed;
            c->n++;
        }
    }
    if (c->in->o->progress)
        c->in->o->progress(c->in->o->progress_ctx, c->name, p);
}

/* every resource the statement holds, freed before any error unwinds */
typedef struct {
    drl_tuner *t, *ho;
    drl_drill *dr;  /* in the arena: a failed build unwinds with nothing
                       to free */
    sbuf js, snip;
    progctx pc;
    drl_costval *per_t, *per_h; /* the tuned controller, scenario by scenario */
} owned;

static void release(owned *o)
{
    if (o->t) drl_tuner_free(o->t);
    if (o->ho) drl_tuner_free(o->ho);
    free(o->t);
    free(o->ho);
    free(o->pc.pt);
    free(o->per_t);
    free(o->per_h);
    free(o->js.b);
    free(o->snip.b);
    memset(o, 0, sizeof *o);
}

static void fail(interp *in, owned *o, const node *at, drl_status st,
                 const drl_err *e)
{
    release(o);
    if (st == DRL_ENOMEM) in->status = DRL_SCRIPT_INTERNAL;
    ev_error(in, at, "tune: %s", e->msg);
}

/* every drill, strata and rpm value of the set has the right kind (before
 * anything is allocated: these errors unwind) */
static void check_set(interp *in, const node *at, int models,
                      const value *drills, int nd, const value *strata, int ns,
                      const value *rpms, int nr)
{
    for (int d = 0; d < nd; d++)
        ev_want_obj(in, ev_at(&drills[d], at), &drills[d],
                    models ? O_MODEL : O_DRILL,
                    models ? "tune: 'model'" : "tune: 'drill'");
    for (int s = 0; s < ns; s++)
        ev_want_obj(in, ev_at(&strata[s], at), &strata[s], O_STRATA,
                    "tune: 'strata'");
    for (int r = 0; r < nr; r++) {
        drl_simcfg cfg;
        drl_simcfg_default(&cfg);
        run_rpm_arg(in, &rpms[r], &cfg, "tune");
    }
}

/* the scenarios: every drill x every feed gain x every strata x every rpm.
 * With models (drills are models): each model's drill, its effects in the
 * loop, its strata when strata is NULL (ns 1) and its start depth unless
 * the tune gives 'from' (own_from 0) */
static void add_scenarios(interp *in, owned *o, drl_tuner *t, const node *at,
                          int models, int own_from,
                          const value *drills, int nd, const double *gains,
                          const double *taus, int ng, const value *strata, int ns,
                          const value *rpms, int nr, const drl_simcfg *base)
{
    drl_err e;
    for (int dg = 0; dg < nd * ng; dg++) {
        int d = dg / ng;
        ms_simmodel mm;
        if (models)
            ms_model_parts(in, ev_at(&drills[d], at), &drills[d], "tune: 'model'",
                           &mm);
        /* the feed actuator's models with their time constants stretched
         * and their gain scaled: the description is copied, so the drill
         * itself stays as written */
        drillspec ds = *(const drillspec *)(models ? mm.drill : drills[d].obj);
        if (taus[dg % ng] != 1) {
            drl_status ts = drl_tf_timescale(&ds.feed.up, &ds.feed.up, taus[dg % ng], &e);
            if (!ts) ts = drl_tf_timescale(&ds.feed.down, &ds.feed.down, taus[dg % ng], &e);
            if (ts) fail(in, o, ev_at(&drills[d], at), ts, &e);
        }
        for (int i = 0; i < ds.feed.up.nb; i++) ds.feed.up.b[i] *= gains[dg % ng];
        for (int i = 0; i < ds.feed.down.nb; i++)
            ds.feed.down.b[i] *= gains[dg % ng];
        lp_drill_build(in, ev_at(&drills[d], at), &ds, o->dr);
        if (models) ms_model_apply(&mm, o->dr);
        for (int s = 0; s < ns; s++)
            for (int r = 0; r < nr; r++) {
                drl_simcfg cfg = *base;
                if (models && !own_from) cfg.d0 = mm.d0;
                const drl_sched *rs = run_rpm_arg(in, &rpms[r], &cfg, "tune");
                const drl_strata *sst = strata ? strata[s].obj : mm.strata;
                const node *sat = ev_at(strata ? &strata[s] : &drills[d], at);
                drl_status st = drl_tuner_scenario(t, &cfg, o->dr, sst, rs, &e);
                if (st) fail(in, o, sat, st, &e);
                if (models && (mm.nfx || mm.feed_gain || mm.rot_gain) &&
                    (st = drl_tuner_effects(t, mm.fx, mm.nfx, mm.feed_gain,
                                            mm.rot_gain, &e)))
                    fail(in, o, ev_at(&drills[d], at), st, &e);
            }
    }
}

/* feed_gain, feed_tau: 1 to 16 factors on the feed actuator, each above
 * lo (or at lo, when lo > 0) and at most 10; 1 when the field is absent */
static int factors(interp *in, const node *st, const value *v, const char *name,
                   const char *field, const char *what, double lo, double *out)
{
    out[0] = 1;
    if (!v) return 1;
    const value *it;
    int n;
    as_list(v, &it, &n);
    if (n < 1 || n > 16)
        ev_error(in, ev_at(v, st), "tune %s: '%s' is 1 to 16 factors, as in "
                 "[0.8, 1, 1.25]; found %d", name, field, n);
    char w[40];
    snprintf(w, sizeof w, "tune: '%s'", field);
    for (int i = 0; i < n; i++) {
        out[i] = ev_want_num(in, ev_at(&it[i], st), &it[i], DIM_NONE, w);
        if (!((lo > 0 ? out[i] >= lo : out[i] > 0) && out[i] <= 10))
            ev_error(in, ev_at(&it[i], st), "%s: a factor on the feed actuator's "
                     "%s; found %g", w, what, out[i]);
    }
    return n;
}

static value tune_stmt(interp *in, const node *st, const char *tname,
                        const value *rec, const node *until, env_eval_fn ev,
                        void *ctx)
{
    const char *name = tname;
    const value *v;
    /* the start */
    if (!(v = ev_field(rec, "controller")))
        ev_error(in, st, "tune %s: needs 'controller', the starting point "
                 "(its other parameters stay as they are)", name);
    const drl_ctlspec *start = ev_want_obj(in, ev_at(v, st), v, O_CTL,
                                           "tune: 'controller'");
    const node *ctl_at = ev_at(v, st);
    /* the name as it is (the JSON's), and as the text quotes it */
    char from_raw[160], from_name[164];
    if (ctl_at->k == N_NAME)
        snprintf(from_raw, sizeof from_raw, "%.*s",
                 ctl_at->u.str.len < 150 ? ctl_at->u.str.len : 150,
                 ctl_at->u.str.s);
    else
        snprintf(from_raw, sizeof from_raw, "the controller at %s:%d",
                 ctl_at->f->name, ctl_at->line);
    snprintf(from_name, sizeof from_name, ctl_at->k == N_NAME ? "'%s'" : "%s",
             from_raw);

    /* the cost */
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    if ((v = ev_field(rec, "cost"))) {
        if (v->k != V_REC || v->tkeys)
            ev_error(in, ev_at(v, st), "tune: 'cost' is a record of weights, "
                     "as in '{ iae: 1, rn_peak: 0.5 }'");
        memset(cc.w, 0, sizeof cc.w);
        for (int i = 0; i < v->n; i++) {
            const value *w = &v->items[i];
            int term = drl_term_find(v->keys[i], (size_t)v->klens[i]);
            if (term < 0)
                ev_error(in, ev_at(w, st), "tune: no cost term '%.*s' (the "
                         "terms are iae, ise, itae, rn_peak, prot_over, "
                         "time and effort)", v->klens[i], v->keys[i]);
            double x = ev_want_num(in, ev_at(w, st), w, DIM_NONE, "tune: a cost weight");
            if (!(x >= 0) || !isfinite(x))
                ev_error(in, ev_at(w, st), "tune: a cost weight must be zero "
                         "or positive, found %g", x);
            cc.w[term] = x;
        }
    }
    /* hard limits: prot <= pr_max + 100 psi (S18 with the thesis' presets),
     * rn <= 2 rn_set, feed <= the controller's command limit */
    cc.limit[DRL_LIM_PROT] = start->p.pr_max + 100;
    cc.limit[DRL_LIM_RN] = 2 * start->p.rn_set;
    cc.limit[DRL_LIM_FEED] = start->rn.umax > start->prot.umax ? start->rn.umax
                                                                : start->prot.umax;
    if ((v = ev_field(rec, "limits"))) {
        if (v->k != V_REC || v->tkeys)
            ev_error(in, ev_at(v, st), "tune: 'limits' is a record, as in "
                     "'{ prot: 3300 psi, rn: 1 in/rev, feed: 3000 psi }'");
        for (int i = 0; i < v->n; i++) {
            const value *w = &v->items[i];
            int l = -1;
            for (int k = 0; k < DRL_NLIMS; k++)
                if ((int)strlen(drl_limit_name(k)) == v->klens[i] &&
                    !memcmp(drl_limit_name(k), v->keys[i], (size_t)v->klens[i]))
                    l = k;
            if (l < 0)
                ev_error(in, ev_at(w, st), "tune: no limit '%.*s' (the limits "
                         "are prot, rn and feed)", v->klens[i], v->keys[i]);
            if (ev_sym_is(w, "none")) {
                cc.limit[l] = 0;
                continue;
            }
            char what[40];
            snprintf(what, sizeof what, "tune: limit '%s'", drl_limit_name(l));
            double x = to_core(in, ev_at(w, st), w->k == V_NUM ? w->x : NAN,
                               w->k == V_NUM ? w->d : DIM_NONE,
                               l == DRL_LIM_RN ? "in/rev" : "psi", what);
            if (w->k != V_NUM || !(x > 0) || !isfinite(x))
                ev_error(in, ev_at(w, st), "%s: expected a positive quantity "
                         "or none", what);
            cc.limit[l] = x;
        }
    }
    /* constraints: how the limits are kept (a word), or bounds on the
     * margins of the loop in control at each layer's tail, with 'by' for
     * how both are kept */
    if ((v = ev_field(rec, "constraints"))) {
        const value *by = v;
        if (v->k == V_REC && !v->tkeys) {
            by = NULL;
            for (int i = 0; i < v->n; i++) {
                const value *w = &v->items[i];
                const char *k = v->keys[i];
                int kl = v->klens[i];
                if (kl == 2 && !memcmp(k, "by", 2)) {
                    by = w;
                    continue;
                }
                int mc = -1;
                for (int j = 0; j < DRL_NMC; j++)
                    if (kl == 2 && !memcmp(k, drl_mc_name(j), 2)) mc = j;
                if (mc < 0)
                    ev_error(in, ev_at(w, st), "tune: no constraint '%.*s' (ms: "
                             "the peak of |S| at most; pm: the phase margin at "
                             "least, degrees; gm: the gain margin at least, dB; "
                             "by: penalty or nlopt)", kl, k);
                static const char *const what[DRL_NMC] = {
                    "tune: constraint 'ms'", "tune: constraint 'pm' (degrees)",
                    "tune: constraint 'gm' (dB)"};
                double x = ev_want_num(in, ev_at(w, st), w, DIM_NONE, what[mc]);
                if (!(x > 0) || !isfinite(x) || (mc == DRL_MC_MS && !(x > 1)) ||
                    (mc == DRL_MC_PM && !(x < 90)))
                    ev_error(in, ev_at(w, st), "%s: expected %s, found %g",
                             what[mc], mc == DRL_MC_MS ? "a number above 1 (|S| "
                             "peaks at 1 or more in every loop), as 1.6"
                             : mc == DRL_MC_PM ? "degrees between 0 and 90, as 45"
                                               : "a positive number of dB, as 6",
                             x);
                *(mc == DRL_MC_MS ? &cc.ms_max : mc == DRL_MC_PM ? &cc.pm_min
                                                                 : &cc.gm_min) = x;
            }
        }
        if (by && ev_sym_is(by, "nlopt")) cc.nlopt_constraints = 1;
        else if (by && !ev_sym_is(by, "penalty"))
            ev_error(in, ev_at(by, st), "tune: 'constraints' is penalty (a "
                     "cost added per unit of violation), nlopt (NLopt's "
                     "own constraint handling), or a record of margin bounds "
                     "such as '{ ms: 1.6, pm: 45, gm: 6, by: penalty }'");
    }
    if ((v = ev_field(rec, "penalty"))) {
        cc.penalty = ev_want_num(in, ev_at(v, st), v, DIM_NONE, "tune: 'penalty'");
        if (!(cc.penalty >= 0) || !isfinite(cc.penalty))
            ev_error(in, ev_at(v, st), "tune: 'penalty' must be zero or positive");
    }
    if ((v = ev_field(rec, "window"))) {
        if (v->k != V_WINDOW)
            ev_error(in, ev_at(v, st), "tune: 'window' is a window such as "
                     "'time 2 s .. 600 s' or 'depth 0.5 ft .. 5 ft'");
        cc.window = 1;
        cc.window_depth = v->b;
        cc.win_lo = v->x;
        cc.win_hi = v->hi;
    }
    if ((v = ev_field(rec, "combine"))) {
        if (ev_sym_is(v, "worst")) cc.worst = 1;
        else if (!(v->k == V_BUILTIN && !strcmp(v->bi->name, "mean")))
            ev_error(in, ev_at(v, st), "tune: 'combine' is mean or worst");
    }
    int any = 0;
    for (int i = 0; i < DRL_NTERMS; i++) any |= cc.w[i] > 0;
    if (!any)
        ev_error(in, ev_field(rec, "cost") ? ev_at(ev_field(rec, "cost"), st) : st,
                 "tune: the cost has no term with a positive weight");

    /* the search */
    drl_opt_cfg oc;
    drl_opt_default(&oc);
    oc.max_evals = 500;
    oc.global_evals = 500;
    drl_err e;
    static const char *const algs[3] = {"algorithm", "global", "local"};
    char *dst[3] = {oc.algorithm, oc.global, oc.local};
    for (int k = 0; k < 3; k++) {
        if (!(v = ev_field(rec, algs[k]))) continue;
        if (v->k != V_STR)
            ev_error(in, ev_at(v, st), "tune: '%s' is an NLopt algorithm's "
                     "name in quotes, as in \"LN_SBPLX\"", algs[k]);
        if (v->slen >= 31)
            ev_error(in, ev_at(v, st), "tune: unknown NLopt algorithm '%.*s'",
                     v->slen, v->s);
        char nm[32];
        snprintf(nm, sizeof nm, "%.*s", v->slen, v->s);
        int ncon = 0;
        for (int l = 0; l < DRL_NLIMS && cc.nlopt_constraints && k == 0; l++)
            ncon += cc.limit[l] > 0;
        if (cc.nlopt_constraints && k == 0)
            ncon += (cc.ms_max > 0) + (cc.pm_min > 0) + (cc.gm_min > 0);
        if (drl_opt_algorithm_check(nm, k == 1, ncon, &e))
            ev_error(in, ev_at(v, st), "tune: %s", e.msg);
        if (k == 2 && strncmp(nm + (strncmp(nm, "NLOPT_", 6) ? 0 : 6), "LN", 2))
            ev_error(in, ev_at(v, st), "tune: 'local' is an LN_ algorithm");
        memcpy(dst[k], nm, sizeof nm);
    }
    if (oc.local[0] && !drl_opt_uses_local(oc.algorithm) &&
        !(oc.global[0] && drl_opt_uses_local(oc.global)))
        ev_error(in, ev_at(ev_field(rec, "local"), st), "tune: 'local' is the "
                 "sub-optimiser of AUGLAG or MLSL, and neither runs here");
    if ((v = ev_field(rec, "evals"))) oc.max_evals = (long)whole(in, v, 1, "tune: 'evals'");
    if ((v = ev_field(rec, "global_evals")))
        oc.global_evals = (long)whole(in, v, 1, "tune: 'global_evals'");
    if ((v = ev_field(rec, "seed"))) oc.seed = (unsigned long)whole(in, v, 0, "tune: 'seed'");
    if ((v = ev_field(rec, "time"))) {
        oc.max_time = ev_want_num(in, ev_at(v, st), v, DIM_S, "tune: 'time'");
        if (!(oc.max_time > 0) || !isfinite(oc.max_time))
            ev_error(in, ev_at(v, st), "tune: 'time' must be positive");
    }
    static const char *const tols[3] = {"xtol", "ftol", "step"};
    double *tv[3] = {&oc.xtol_rel, &oc.ftol_rel, &oc.step};
    for (int k = 0; k < 3; k++) {
        if (!(v = ev_field(rec, tols[k]))) continue;
        char what[32];
        snprintf(what, sizeof what, "tune: '%s'", tols[k]);
        double x = ev_want_num(in, ev_at(v, st), v, DIM_NONE, what);
        if (k < 2 ? !(x >= 0 && x < 1) : !(x > 0 && x <= 1))
            ev_error(in, ev_at(v, st), "%s: expected a fraction %s, found %g",
                     what, k < 2 ? "from 0 up to 1" : "in (0, 1]", x);
        *tv[k] = x;
    }
    if (cc.nlopt_constraints && oc.global[0]) {
        const char *g = oc.global + (strncmp(oc.global, "NLOPT_", 6) ? 0 : 6);
        if (strcmp(g, "GN_ISRES") && strcmp(g, "GN_ORIG_DIRECT") &&
            strcmp(g, "GN_ORIG_DIRECT_L"))
            ev_error(in, ev_at(ev_field(rec, "global"), st),
                     "tune: with constraints: nlopt the global pass needs an "
                     "algorithm that takes constraints (GN_ISRES, "
                     "GN_ORIG_DIRECT, GN_ORIG_DIRECT_L)");
    }
    int scorecard = 1;
    if ((v = ev_field(rec, "scorecard"))) {
        if (v->k != V_BOOL)
            ev_error(in, ev_at(v, st), "tune: 'scorecard' is true or false");
        scorecard = v->b;
    }

    const drl_ctlspec *ref = NULL;
    const node *ref_at = st;
    /* as from_raw and from_name */
    char ref_raw[120] = "controller", ref_name[124] = "controller";
    if ((v = ev_field(rec, "reference"))) {
        ref = ev_want_obj(in, ev_at(v, st), v, O_CTL, "tune: 'reference'");
        ref_at = ev_at(v, st);
        if (ref_at->k == N_NAME) {
            snprintf(ref_raw, sizeof ref_raw, "%.*s",
                     ref_at->u.str.len < 100 ? ref_at->u.str.len : 100,
                     ref_at->u.str.s);
            snprintf(ref_name, sizeof ref_name, "'%s'", ref_raw);
        }
        if (fabs(ref->rn.ts - start->rn.ts) > 1e-12)
            ev_error(in, ref_at, "tune: the reference runs at another "
                     "controller period (%g s) than the start (%g s)",
                     ref->rn.ts, start->rn.ts);
    }

    /* what is varied */
    if (!(v = ev_field(rec, "vary")))
        ev_error(in, st, "tune %s: needs 'vary', the parameters to tune and "
                 "their bounds, as in 'vary: { rn_kp: logscale(100 .. 20000) }'",
                 name);
    const value *vary = v;
    if (vary->k != V_REC || vary->tkeys)
        ev_error(in, ev_at(vary, st), "tune: 'vary' is a record of parameter "
                 "ranges, as in '{ rn_kp: logscale(100 .. 20000), rn_kv: 0 .. "
                 "500 }'");
    if (vary->n == 0)
        ev_error(in, ev_at(vary, st), "tune: 'vary' names no parameter");
    if (vary->n > DRL_OPT_MAXN)
        ev_error(in, ev_at(vary, st), "tune: at most %d parameters at once",
                 DRL_OPT_MAXN);
    varinfo vi[DRL_OPT_MAXN];
    for (int i = 0; i < vary->n; i++) {
        const value *r = &vary->items[i];
        const node *rat = ev_at(r, st);
        int id = drl_tune_param(vary->keys[i], (size_t)vary->klens[i]);
        if (id < 0) {
            const char *names[64];
            int nn = drl_tune_nparams();
            for (int k = 0; k < nn && k < 64; k++) names[k] = drl_tune_param_name(k);
            const char *near = ev_nearest(vary->keys[i], vary->klens[i], names,
                                          nn < 64 ? nn : 64);
            if (near)
                ev_error(in, rat, "tune: '%.*s' is not a tunable parameter; "
                         "did you mean '%s'?", vary->klens[i], vary->keys[i],
                         near);
            ev_error(in, rat, "tune: '%.*s' is not a tunable parameter of a "
                     "controller (%s)", vary->klens[i], vary->keys[i],
                     drl_tune_param_list());
        }
        if (r->k != V_RANGE)
            ev_error(in, rat, "tune: '%s' needs a range, as in 'lo .. hi' or "
                     "'logscale(lo .. hi)'", drl_tune_param_name(id));
        const char *unit = drl_tune_param_unit(id);
        char what[48];
        snprintf(what, sizeof what, "tune: '%s'", drl_tune_param_name(id));
        double lo = to_core(in, rat, r->x, r->d, unit, what);
        double hi = to_core(in, rat, r->hi, r->d, unit, what);
        if (!(lo < hi))
            ev_error(in, rat, "tune: '%s': the range %g .. %g %s; give the "
                     "lower bound first", drl_tune_param_name(id), lo, hi,
                     lo == hi ? "is empty" : "runs backwards");
        if (r->b && !(lo > 0))
            ev_error(in, rat, "tune: '%s': a log scale needs a positive lower "
                     "bound, found %g", drl_tune_param_name(id), lo);
        double x0 = drl_tune_get(start, id);
        vi[i] = (varinfo){drl_tune_param_name(id), lo, hi, x0, x0, r->b,
                          !(x0 >= lo && x0 <= hi), unit};
    }

    /* the scenarios */
    drl_simcfg base;
    drl_simcfg_default(&base);
    base.t_max = 3600;
    run_cfg(in, st, rec, until, ev, ctx, &base, "tune");
    const value *drills, *strata = NULL, *rpms, *held = NULL;
    int nd, ns = 1, nr, nh = 0;
    /* a model (or a list) instead of drills: each its drill and effects,
     * its strata and start depth unless the tune gives them */
    const value *mv = ev_field(rec, "model");
    int models = mv != NULL;
    if (mv && (v = ev_field(rec, "drill")))
        ev_error(in, ev_at(v, st), "tune %s: give 'model' or 'drill', not both "
                 "(a model has its drill)", name);
    if (!(v = mv ? mv : ev_field(rec, "drill")))
        ev_error(in, st, "tune %s: needs 'drill' (or a 'model')", name);
    as_list(v, &drills, &nd);
    const node *drill_at = ev_at(v, st);
    const node *strata_at = st;
    if ((v = ev_field(rec, "strata"))) {
        as_list(v, &strata, &ns);
        strata_at = ev_at(v, st);
    } else if (!models) {
        ev_error(in, st, "tune %s: needs 'strata'", name);
    }
    if (!(v = ev_field(rec, "rpm"))) ev_error(in, st, "tune %s: needs 'rpm'", name);
    as_list(v, &rpms, &nr);
    const node *rpm_at = ev_at(v, st);
    if (nd == 0 || ns == 0 || nr == 0)
        ev_error(in, nd == 0 ? drill_at : ns == 0 ? strata_at : rpm_at,
                 "tune %s: the scenario set is empty (every drill x every "
                 "strata x every rpm: give at least one of each)", name);
    /* robustness: the feed actuator's gain and its time constants off by
     * each factor */
    double gains[16] = {1}, taus[16] = {1};
    int ng = factors(in, st, ev_field(rec, "feed_gain"), name, "feed_gain",
                     "gain, above 0 and at most 10", 0, gains);
    int nt = factors(in, st, ev_field(rec, "feed_tau"), name, "feed_tau",
                     "time constants, from 0.1 to 10", 0.1, taus);
    if (ng * nt > 16)
        ev_error(in, st, "tune %s: %d feed gains x %d time constants is %d "
                 "actuator variants; at most 16", name, ng, nt, ng * nt);
    double vg[16], vt[16];
    int nv = ng * nt, ng_given = ng;
    for (int i = 0; i < nv; i++) {
        vg[i] = gains[i / nt];
        vt[i] = taus[i % nt];
    }
    ng = nv;
    if ((double)nd * ng * ns * nr > DRL_TUNE_MAXSC)
        ev_error(in, st, "tune %s: %d scenarios; at most %d", name,
                 nd * ng * ns * nr, DRL_TUNE_MAXSC);
    const node *held_at = NULL;
    if ((v = ev_field(rec, "held_out"))) {
        as_list(v, &held, &nh);
        held_at = ev_at(v, st);
        if (nh == 0)
            ev_error(in, held_at, "tune %s: 'held_out' is an empty list of "
                     "strata", name);
        if ((double)nd * ng * nh * nr > DRL_TUNE_MAXSC)
            ev_error(in, held_at, "tune %s: too many held-out scenarios", name);
    }

    check_set(in, st, models, drills, nd, strata, strata ? ns : 0, rpms, nr);
    if (held) check_set(in, held_at, models, drills, 0, held, nh, rpms, 0);
    /* the models' names, for the report */
    char model_names[200] = "";
    for (int d = 0; models && d < nd; d++) {
        char nm[64];
        item_name(drills, nd, d, drill_at, "model", nm, sizeof nm);
        size_t l = strlen(model_names);
        snprintf(model_names + l, sizeof model_names - l, "%s'%s'",
                 d ? ", " : "", nm);
    }
    int own_from = ev_field(rec, "from") != NULL;
    /* ... and what the truth has that a drill would not */
    char model_fx[300] = "";
    if (models && nd == 1) {
        ms_simmodel mm;
        ms_model_parts(in, ev_at(&drills[0], st), &drills[0], "tune: 'model'", &mm);
        size_t l = 0;
        for (int i = 0; i < mm.nfx && l < sizeof model_fx; i++)
            l += (size_t)snprintf(model_fx + l, sizeof model_fx - l, "%s%s on %s",
                                  i ? ", " : "", drl_fx_name(mm.fx[i].kind),
                                  drl_col_names[mm.fx[i].channel]);
        if (!mm.nfx) snprintf(model_fx, sizeof model_fx, "no effects");
    }
    owned o;
    memset(&o, 0, sizeof o);
    o.dr = ar_alloc(&in->a, sizeof *o.dr);
    if (!o.dr) ev_oom(in, st);
    o.t = calloc(1, sizeof *o.t);
    if (!o.t || !o.dr) {
        drl_err_set(&e, DRL_ENOMEM, "out of memory");
        fail(in, &o, st, DRL_ENOMEM, &e);
    }
    drl_status stt = drl_tuner_init(o.t, start, &cc, &e);
    if (stt) fail(in, &o, st, stt, &e);
    o.t->par = in->o->par;
    for (int i = 0; i < vary->n; i++) {
        int id = drl_tune_param(vary->keys[i], (size_t)vary->klens[i]);
        stt = drl_tuner_vary(o.t, id, vi[i].lo, vi[i].hi, vi[i].log, &e);
        if (stt) fail(in, &o, ev_at(&vary->items[i], st), stt, &e);
    }
    add_scenarios(in, &o, o.t, drill_at, models, own_from, drills, nd, vg, vt,
                  nv, strata, ns, rpms, nr, &base);
    if (held) {
        o.ho = calloc(1, sizeof *o.ho);
        if (!o.ho) {
            drl_err_set(&e, DRL_ENOMEM, "out of memory");
            fail(in, &o, st, DRL_ENOMEM, &e);
        }
        if ((stt = drl_tuner_init(o.ho, start, &cc, &e))) fail(in, &o, st, stt, &e);
        o.ho->par = in->o->par;
        add_scenarios(in, &o, o.ho, held_at, models, own_from, drills, nd, vg,
                      vt, nv, held, nh, rpms, nr, &base);
    }
    /* the settings, checked as the search will see them */
    {
        drl_opt_cfg chk = oc;
        chk.n = o.t->nvar;
        for (int l = 0; l < DRL_NLIMS && cc.nlopt_constraints; l++)
            chk.ncon += cc.limit[l] > 0;
        if (cc.nlopt_constraints)
            chk.ncon += (cc.ms_max > 0) + (cc.pm_min > 0) + (cc.gm_min > 0);
        for (int i = 0; i < chk.n; i++) {
            chk.lo[i] = vi[i].lo;
            chk.hi[i] = vi[i].hi;
            chk.logscale[i] = vi[i].log;
            chk.x0[i] = vi[i].lo;
        }
        if ((stt = drl_opt_check(&chk, &e))) fail(in, &o, st, stt, &e);
    }

    /* the value: the result (the start, unsearched, in check mode) */
    drl_ctlspec *best = ar_alloc(&in->a, sizeof *best);
    if (!best) {
        drl_err_set(&e, DRL_ENOMEM, "out of memory");
        fail(in, &o, st, DRL_ENOMEM, &e);
    }
    *best = *start;
    drl_tune_result res;
    memset(&res, 0, sizeof res);
    res.before.total = res.after.total = NAN;
    /* held out: start, tuned; the reference on both sets */
    drl_costval hb, ha, rf, rh;
    memset(&hb, 0, sizeof hb);
    hb.total = NAN;
    for (int k = 0; k < DRL_NMC; k++) hb.mc[k] = NAN;
    ha = rf = rh = hb;
    /* the margins of the start and of the result (the worst over layers
     * and scenarios) */
    drl_costval m0 = hb, m1 = hb;
    if (!in->dry) {
        oc.interrupt = in->o->interrupt;
        o.pc.in = in;
        o.pc.name = name;
        oc.progress = on_progress;
        oc.progress_ctx = &o.pc;
        if ((stt = drl_tuner_run(o.t, &oc, &res, &e))) fail(in, &o, st, stt, &e);
        *best = res.best;
        /* the Ctrl-C was for the search: the script goes on */
        if (in->o->interrupt) *in->o->interrupt = 0;
        if (ref && (stt = drl_tuner_eval(o.t, ref, &rf, NULL, &e)))
            fail(in, &o, ref_at, stt, &e);
        /* the tuned controller once more, scenario by scenario: which
         * limits it breaks where */
        o.per_t = calloc((size_t)o.t->nsc, sizeof *o.per_t);
        if (o.ho) o.per_h = calloc((size_t)o.ho->nsc, sizeof *o.per_h);
        if (!o.per_t || (o.ho && !o.per_h)) {
            drl_err_set(&e, DRL_ENOMEM, "out of memory");
            fail(in, &o, st, DRL_ENOMEM, &e);
        }
        /* ... and their margins at each layer's tail (the search computes
         * them only when they are bounded; they change no cost here) */
        o.t->cost.margins = 1;
        if ((stt = drl_tuner_eval(o.t, start, &m0, NULL, &e)) ||
            (stt = drl_tuner_eval(o.t, best, &m1, o.per_t, &e)))
            fail(in, &o, st, stt, &e);
        if (o.ho) {
            if ((stt = drl_tuner_eval(o.ho, start, &hb, NULL, &e)) ||
                (stt = drl_tuner_eval(o.ho, best, &ha, o.per_h, &e)) ||
                (ref && (stt = drl_tuner_eval(o.ho, ref, &rh, NULL, &e))))
                fail(in, &o, held_at, stt, &e);
        }
        for (int i = 0; i < o.t->nvar; i++)
            vi[i].tuned = drl_tune_get(best, o.t->var[i].id);
        in->tunes_done++;
    }
    int nsc = o.t->nsc, nho = o.ho ? o.ho->nsc : 0;
    const scset sets[2] = {
        {"training", drills, strata, rpms, nd, ns, nr, drill_at, strata_at, rpm_at,
         vg, vt, nv, ng_given > 1, nt > 1, models},
        {"held_out", drills, held, rpms, nd, nh, nr, drill_at, held_at, rpm_at,
         vg, vt, nv, ng_given > 1, nt > 1, models}};
    const drl_costval *per[2] = {o.per_t, o.per_h};
    const int nper[2] = {nsc, nho};

    /* the report */
    drl_claim c0[DRL_NCLAIMS74], c1[DRL_NCLAIMS74], c2[DRL_NCLAIMS74];
    int have_sc = 0;
    if (!in->dry && scorecard) {
        drl_recon rc;
        drl_recon_default(&rc);
        const drl_ctlspec *who[3] = {start, best, ref};
        drl_claim *into[3] = {c0, c1, c2};
        for (int k = 0; k < 3; k++)
            if (who[k] && (stt = drl_scorecard74(&rc, &who[k]->rn, &who[k]->prot,
                                                 &who[k]->p, who[k]->logic,
                                                 who[k]->bumpless, into[k], &e)))
                fail(in, &o, st, stt, &e);
        have_sc = 1;
    }
    char head[200];
    snprintf(head, sizeof head, "cost %.6g -> %.6g (%+.1f %%) over %d "
             "scenario%s, %s", res.before.total, res.after.total,
             pct(res.before.total, res.after.total), nsc, nsc == 1 ? "" : "s",
             cc.worst ? "worst case" : "mean");
    char alg_desc[80];
    snprintf(alg_desc, sizeof alg_desc, "%s%s%s",
             cc.nlopt_constraints && !drl_opt_takes_constraints(oc.algorithm)
                 ? "AUGLAG around " : "", oc.algorithm, "");
    if (!in->dry) {
        ev_say(in, "tune %s: %s%s%s, %ld evaluations (%ld simulations) in %.2f s: %s",
            name, oc.global[0] ? oc.global : "", oc.global[0] ? " then " : "",
            alg_desc, res.opt.evals, res.sims, res.opt.seconds,
            res.opt.stop);
        ev_say(in, "  %s", head);
        if (models)
            ev_say(in, "  on model%s %s%s%s%s", nd > 1 ? "s" : "", model_names,
                   *model_fx ? " (" : "", model_fx, *model_fx ? ")" : "");
        if (ref)
            ev_say(in, "  reference %s: cost %.6g; the tuned cost is %.1f %% %s",
                ref_name, rf.total, fabs(pct(rf.total, res.after.total)),
                res.after.total <= rf.total ? "lower" : "higher");
        char rh_col[24] = "";
        if (ref) snprintf(rh_col, sizeof rh_col, " %12s", "reference");
        ev_say(in, "  %-10s %12s%s %12s", "", "start", rh_col, "tuned");
        for (int i = 0; i < DRL_NTERMS; i++) {
            if (!(cc.w[i] > 0)) continue;
            if (ref) snprintf(rh_col, sizeof rh_col, " %12.6g", rf.term[i]);
            ev_say(in, "  %-10s %12.6g%s %12.6g   (weight %g)", drl_term_name(i),
                res.before.term[i], rh_col, res.after.term[i], cc.w[i]);
        }
        static const char *const lu[DRL_NLIMS] = {"psi", "in/rev", "psi"};
        for (int l = 0; l < DRL_NLIMS; l++) {
            if (!(cc.limit[l] > 0)) continue;
            if (ref) snprintf(rh_col, sizeof rh_col, " %12.4g", rf.peak[l]);
            ev_say(in, "  peak %-5s %12.4g%s %12.4g   (limit %g %s, %s)%s",
                drl_limit_name(l), res.before.peak[l], rh_col, res.after.peak[l],
                cc.limit[l], lu[l], cc.nlopt_constraints ? "NLopt constraint"
                                                        : "penalty",
                res.after.viol[l] > 0 ? "  VIOLATED" : "");
        }
        violations(in, NULL, &cc, sets, per, nper, 2);
        margins_text(in, &cc, &m0, &m1, ref != NULL);
        for (int i = 0; i < o.t->nvar; i++) {
            if (ref)
                snprintf(rh_col, sizeof rh_col, " %12.6g",
                         drl_tune_get(ref, o.t->var[i].id));
            ev_say(in, "  %-10s %12.6g%s %12.6g   [%g .. %g%s%s%s]%s", vi[i].name,
                vi[i].start, rh_col, vi[i].tuned, vi[i].lo, vi[i].hi,
                *vi[i].unit ? " " : "", vi[i].unit,
                vi[i].log ? ", log" : "",
                vi[i].clamped ? "  (start outside: began at the bound)" : "");
        }
        for (int i = 0; i < o.t->nvar; i++) {
            const char *b = at_bound(&vi[i]);
            if (!b) continue;
            const char *u = vi[i].unit, *sp = *u ? " " : "";
            ev_say(in, "  %s = %.6g%s%s (at its %s bound %g%s%s: widen the "
                   "range?)", vi[i].name, vi[i].tuned, sp, u, b,
                   *b == 'u' ? vi[i].hi : vi[i].lo, sp, u);
        }
        if (o.ho) {
            if (ref) snprintf(rh_col, sizeof rh_col, " %12.6g", rh.total);
            ev_say(in, "  %-10s %12.6g%s %12.6g   (held out: %d scenario%s, "
                "%+.1f %%)", "cost", hb.total, rh_col, ha.total, nho,
                nho == 1 ? "" : "s", pct(hb.total, ha.total));
        }
        if (have_sc) {
            ev_say(in, "  Section 7.4 scorecard on the 7.4 set-up, start%s -> "
                "tuned:", ref ? " / reference" : "");
            for (int i = 0; i < DRL_NCLAIMS74; i++) {
                if (ref) snprintf(rh_col, sizeof rh_col, " / %s",
                                  claim_word(c2[i].pass));
                ev_say(in, "    %-4s %s%s -> %s  %s", c1[i].id,
                    claim_word(c0[i].pass), ref ? rh_col : "",
                    claim_word(c1[i].pass), c1[i].got);
            }
        }
    }
    /* the snippet */
    char from_on[400];
    snprintf(from_on, sizeof from_on, "%s%s%s%s", from_name,
             models ? " on model" : "", models && nd > 1 ? "s " : models ? " " : "",
             models ? model_names : "");
    snippet(&o.snip, name, from_on, best, head);
    ev_say_lines(in, o.snip.b); /* as it is written: ready to paste */
    if (!in->dry && in->o->out_dir) {
        char path[4096];
        if (snprintf(path, sizeof path, "%s/%s.drl", in->o->out_dir, name) >=
            (int)sizeof path) {
            release(&o);
            in->status = DRL_SCRIPT_IO;
            ev_error(in, st, "tune %s: the path of its .drl file is too long",
                     name);
        }
        FILE *f = fopen(path, "w");
        int bad = !f || o.snip.bad || fputs(o.snip.b, f) < 0;
        if (f && fclose(f)) bad = 1;
        if (bad) {
            release(&o);
            in->status = DRL_SCRIPT_IO;
            ev_error(in, st, "tune %s: cannot write '%s'", name, path);
        }
        ev_say(in, "tune %s: wrote %s", name, path);
    }
    /* the convergence, for plots: [[evaluation, best cost], ...] */
    value conv = ev_nil();
    conv.k = V_LIST;
    conv.items = ar_alloc(&in->a, (size_t)(o.pc.n + 1) * sizeof(value));
    if (!conv.items) {
        release(&o);
        ev_oom(in, st);
    }
    for (int i = 0; i < o.pc.n; i++) {
        value pr = ev_nil();
        pr.k = V_LIST;
        pr.items = ar_alloc(&in->a, 2 * sizeof(value));
        if (!pr.items) {
            release(&o);
            ev_oom(in, st);
        }
        pr.items[0] = ev_num(o.pc.pt[i][0], DIM_NONE);
        pr.items[1] = ev_num(o.pc.pt[i][1], DIM_NONE);
        pr.n = 2;
        conv.items[conv.n++] = pr;
    }
    /* JSON */
    if (!in->dry && in->o->json_path &&
        (!in->o->json_kind || !strcmp(in->o->json_kind, "tune"))) {
        sbuf *s = &o.js;
        sb_add(s, "{\"name\": ");
        js_str(s, name);
        sb_add(s, ", \"file\": ");
        js_str(s, st->f->name);
        sb_add(s, ", \"line\": %d, \"from\": ", st->line);
        js_str(s, from_raw);
        sb_add(s, ", \"models\": ");
        if (models) {
            sb_add(s, "[");
            for (int d = 0; d < nd; d++) {
                char nm[64];
                item_name(drills, nd, d, drill_at, "model", nm, sizeof nm);
                sb_add(s, "%s", d ? ", " : "");
                js_str(s, nm);
            }
            sb_add(s, "]");
        } else {
            sb_add(s, "null");
        }
        sb_add(s, ",\n \"algorithm\": ");
        js_str(s, oc.algorithm);
        sb_add(s, ", \"global\": ");
        if (oc.global[0]) js_str(s, oc.global);
        else sb_add(s, "null");
        sb_add(s, ", \"seed\": %lu, \"evaluations\": %ld, \"simulations\": %ld, "
               "\"seconds\": ", oc.seed, res.opt.evals, res.sims);
        js_num(s, res.opt.seconds);
        sb_add(s, ", \"stop\": ");
        js_str(s, res.opt.stop);
        sb_add(s, ", \"interrupted\": %s,\n \"scenarios\": %d, \"combine\": \"%s\","
               " \"constraints\": \"%s\",\n \"params\": {",
               res.opt.interrupted ? "true" : "false", nsc,
               cc.worst ? "worst" : "mean",
               cc.nlopt_constraints ? "nlopt" : "penalty");
        for (int i = 0; i < o.t->nvar; i++) {
            sb_add(s, "%s", i ? ", " : "");
            js_str(s, vi[i].name);
            sb_add(s, ": {\"unit\": ");
            js_str(s, vi[i].unit);
            sb_add(s, ", \"start\": ");
            js_num(s, vi[i].start);
            js_field(s, "tuned", vi[i].tuned);
            js_field(s, "lo", vi[i].lo);
            js_field(s, "hi", vi[i].hi);
            const char *b = at_bound(&vi[i]);
            sb_add(s, ", \"log\": %s, \"start_outside\": %s, \"at_bound\": ",
                   vi[i].log ? "true" : "false", vi[i].clamped ? "true" : "false");
            if (b) js_str(s, b);
            else sb_add(s, "null");
            sb_add(s, "}");
        }
        sb_add(s, "},\n \"cost\": {\"before\": ");
        js_cost(s, &res.before, &cc);
        sb_add(s, ",\n  \"after\": ");
        js_cost(s, &res.after, &cc);
        js_field(s, "change_percent", pct(res.before.total, res.after.total));
        sb_add(s, "},\n \"reference\": ");
        if (ref) {
            sb_add(s, "{\"name\": ");
            js_str(s, ref_raw);
            sb_add(s, ", \"cost\": ");
            js_cost(s, &rf, &cc);
            js_field(s, "tuned_change_percent", pct(rf.total, res.after.total));
            js_field(s, "held_out_cost", rh.total);
            sb_add(s, "}");
        } else {
            sb_add(s, "null");
        }
        sb_add(s, ",\n \"limits\": {");
        static const char *const lu[DRL_NLIMS] = {"psi", "in/rev", "psi"};
        int first = 1;
        for (int l = 0; l < DRL_NLIMS; l++) {
            if (!(cc.limit[l] > 0)) continue;
            sb_add(s, "%s\"%s\": {\"limit\": ", first ? "" : ", ", drl_limit_name(l));
            first = 0;
            js_num(s, cc.limit[l]);
            sb_add(s, ", \"unit\": \"%s\", \"peak_before\": ", lu[l]);
            js_num(s, res.before.peak[l]);
            js_field(s, "peak_after", res.after.peak[l]);
            js_field(s, "peak_held_out", o.ho ? ha.peak[l] : NAN);
            sb_add(s, ", \"met\": %s}", isnan(res.after.viol[l]) ? "null"
                                       : res.after.viol[l] > 0 ? "false" : "true");
        }
        sb_add(s, "},\n \"violations\": ");
        violations(in, s, &cc, sets, per, nper, 2);
        sb_add(s, ",\n \"margins\": ");
        margins_json(s, &cc, &m0, &m1, &sets[0], o.per_t, nsc, o.t);
        sb_add(s, ",\n \"held_out\": ");
        if (o.ho) {
            sb_add(s, "{\"scenarios\": %d, \"before\": ", nho);
            js_cost(s, &hb, &cc);
            sb_add(s, ", \"after\": ");
            js_cost(s, &ha, &cc);
            js_field(s, "change_percent", pct(hb.total, ha.total));
            sb_add(s, "}");
        } else {
            sb_add(s, "null");
        }
        sb_add(s, ",\n \"scorecard\": [");
        for (int i = 0; have_sc && i < DRL_NCLAIMS74; i++) {
            sb_add(s, "%s{\"id\": \"%s\", \"claim\": ", i ? ",\n   " : "", c1[i].id);
            js_str(s, c1[i].claim);
            sb_add(s, ", \"pass_start\": %s, \"pass\": %s, \"pass_reference\": %s, "
                   "\"got\": ", c0[i].pass ? "true" : "false",
                   c1[i].pass ? "true" : "false",
                   ref ? (c2[i].pass ? "true" : "false") : "null");
            js_str(s, c1[i].got);
            sb_add(s, "}");
        }
        sb_add(s, "],\n \"convergence\": [");
        for (int i = 0; i < o.pc.n; i++) {
            sb_add(s, "%s[%.0f, ", i ? (i % 4 ? ", " : ",\n   ") : "", o.pc.pt[i][0]);
            js_num(s, o.pc.pt[i][1]);
            sb_add(s, ", ");
            js_num(s, o.pc.pt[i][2]);
            sb_add(s, "]");
        }
        sb_add(s, "],\n \"snippet\": ");
        js_str(s, o.snip.bad ? "" : o.snip.b);
        sb_add(s, "}");
        char *j = s->bad ? NULL : ar_strndup(&in->a, s->b, s->n);
        if (j && in->ntune_json == in->captune_json) {
            int cap = in->captune_json ? 2 * in->captune_json : 8;
            const char **nl = ar_alloc(&in->a, (size_t)cap * sizeof *nl);
            if (nl && in->ntune_json)
                memcpy(nl, in->tune_json, (size_t)in->ntune_json * sizeof *nl);
            in->tune_json = nl;
            in->captune_json = nl ? cap : 0;
            if (!nl) j = NULL;
        }
        if (!j) {
            release(&o);
            in->status = DRL_SCRIPT_INTERNAL;
            ev_error(in, st, "tune %s: out of memory for the JSON report", name);
        }
        in->tune_json[in->ntune_json++] = j;
        release(&o);
        write_json(in, st);
    }
    if (res.opt.interrupted)
        ev_say(in, "tune %s: interrupted after %ld evaluations; the best point "
            "so far is kept", name, res.opt.evals);
    if (res.after.total > res.before.total)
        ev_say(in, "tune %s: the result costs more than the start, which lies "
            "outside the bounds", name);
    release(&o);
    /* a Ctrl-C during the figures after the search is spent too */
    if (!in->dry && in->o->interrupt) *in->o->interrupt = 0;

    /* the value: a record of the result */
    static const char *const fn[] = {"controller", "cost", "start_cost",
                                     "reference_cost", "held_out_cost",
                                     "held_out_start_cost",
                                     "held_out_reference_cost", "evals",
                                     "claims", "convergence", "ms", "pm",
                                     "gm"};
    enum { NF = EV_COUNT(fn) };
    int nf = NF + vary->n;
    value r = ev_nil();
    r.k = V_REC;
    r.items = ar_alloc(&in->a, (size_t)nf * sizeof(value));
    r.keys = ar_alloc(&in->a, (size_t)nf * sizeof(char *));
    r.klens = ar_alloc(&in->a, (size_t)nf * sizeof(int));
    /* claims: { S17: true, ... } of the tuned controller on the 7.4 set-up */
    value cl = ev_nil();
    cl.k = V_REC;
    /* check mode: placeholders, so the script's uses of them check */
    int ncl = have_sc || (in->dry && scorecard) ? DRL_NCLAIMS74 : 0;
    static const char *const ids[DRL_NCLAIMS74] = {"S17", "S18", "S19", "S20",
                                                   "S21", "S22", "E74"};
    cl.items = ar_alloc(&in->a, (size_t)(ncl + 1) * sizeof(value));
    cl.keys = ar_alloc(&in->a, (size_t)(ncl + 1) * sizeof(char *));
    cl.klens = ar_alloc(&in->a, (size_t)(ncl + 1) * sizeof(int));
    if (!r.items || !r.keys || !r.klens || !cl.items || !cl.keys || !cl.klens)
        ev_oom(in, st);
    for (int i = 0; i < ncl; i++) {
        value b = ev_nil();
        b.k = V_BOOL;
        b.b = have_sc ? c1[i].pass : 1;
        b.at = st;
        cl.items[cl.n] = b;
        cl.keys[cl.n] = ids[i];
        cl.klens[cl.n] = (int)strlen(ids[i]);
        cl.n++;
    }
    value cv = ev_nil();
    cv.k = V_OBJ;
    cv.ok = O_CTL;
    cv.obj = best;
    double ne = in->dry ? NAN : (double)res.opt.evals;
    value fv[NF] = {cv, ev_num(res.after.total, DIM_NONE),
                    ev_num(res.before.total, DIM_NONE),
                    ev_num(rf.total, DIM_NONE), ev_num(ha.total, DIM_NONE),
                    ev_num(hb.total, DIM_NONE), ev_num(rh.total, DIM_NONE),
                    ev_num(ne, DIM_NONE), cl, conv,
                    ev_num(m1.mc[DRL_MC_MS], DIM_NONE),
                    ev_num(m1.mc[DRL_MC_PM], DIM_NONE),
                    ev_num(m1.mc[DRL_MC_GM], DIM_NONE)};
    for (int i = 0; i < NF; i++) {
        r.items[r.n] = fv[i];
        r.items[r.n].at = st;
        r.keys[r.n] = fn[i];
        r.klens[r.n] = (int)strlen(fn[i]);
        r.n++;
    }
    for (int i = 0; i < vary->n; i++) {
        double f;
        dim d = unit_dim(vi[i].unit, &f);
        r.items[r.n] = ev_num(in->dry ? NAN : vi[i].tuned / f, d);
        r.items[r.n].at = st;
        r.keys[r.n] = vi[i].name;
        r.klens[r.n] = (int)strlen(vi[i].name);
        r.n++;
    }
    return r;
}

static value s_tune(interp *in, const stmt_args *a)
{
    return tune_stmt(in, a->st, a->name, a->rec, a->until, a->ev, a->ctx);
}

/* tune's fields: the dispatcher checks a tune's names against these
 * before anything is evaluated, and drl help lists them */
#define TUNE_FIELDS(X)                                                       \
    X("controller", "an rn_prot controller", "the starting point")          \
    X("vary", "a record of ranges", "{ rn_kp: lo .. hi, prot_ki: "           \
      "logscale(lo .. hi) }: the parameters searched")                       \
    X("cost", "a record of weights", "cost blocks iae, ise, itae, rn_peak, " \
      "prot_over, time, effort (feed command travel); default { iae: 1 }")   \
    X("limits", "a record", "hard limits { prot, rn, feed }, each a "        \
      "quantity or none")                                                    \
    X("constraints", "penalty, nlopt or a record", "how the limits are "     \
      "kept (default penalty); or margin bounds at every layer's tail "       \
      "{ ms: 1.6, pm: 45, gm: 6, by: penalty or nlopt }")                     \
    X("penalty", "a number", "the cost of a limit's relative violation; "    \
      "default 1000")                                                        \
    X("window", "a window", "time a .. b or depth a .. b: where the cost "   \
      "counts; default the whole run")                                       \
    X("drill", "a drill or a list", "scenarios: every drill x strata x rpm") \
    X("model", "a model or a list", "instead of 'drill': each model's drill, " \
      "strata and start depth (unless given) and its effects in the loop")    \
    X("strata", "a strata or a list", "the scenarios' rock (with models: "   \
      "their own)")                                                          \
    X("rpm", "a speed (rpm), a schedule or a list", "the scenarios' speed") \
    X("feed_gain", "a number or a list", "robustness: the feed actuator's "  \
      "gain times each factor, as [0.8, 1, 1.2]; default 1")                 \
    X("feed_tau", "a number or a list", "robustness: the feed actuator's "   \
      "time constants times each factor, as [0.8, 1, 1.25]; default 1")      \
    X("from", "a depth (ft)", "as in run; default 0 ft")                    \
    X("until", "a condition", "as in run")                                  \
    X("limit", "a time (s)", "as in run; default 3600 s")                   \
    X("dt", "a time (s)", "as in run; default 2.5 ms")                      \
    X("log", "a time (s)", "as in run; default 10 ms")                      \
    X("sensor_noise", "a record", "robustness: every scenario with this white " \
      "noise on what the controller reads, as in run")                       \
    X("combine", "mean or worst", "how scenario costs combine; default mean") \
    X("held_out", "a list of strata", "other strata judged before and after") \
    X("reference", "a controller", "another controller judged on the cost") \
    X("algorithm", "a string", "an NLopt algorithm; default \"LN_SBPLX\"")  \
    X("global", "a string", "a global pass (GN_...) first; default none")   \
    X("global_evals", "a number", "the global pass's evaluations; default 500") \
    X("local", "a string", "AUGLAG's and MLSL's sub-optimiser; default "     \
      "\"LN_SBPLX\"")                                                        \
    X("evals", "a number", "evaluations of the local pass; default 500")    \
    X("time", "a time (s)", "a limit on the whole search; default none")    \
    X("xtol", "a number", "relative tolerance on the parameters; default none") \
    X("ftol", "a number", "relative tolerance on the cost; default none")   \
    X("step", "a number", "the first step, a fraction of each range; "       \
      "default 0.1")                                                         \
    X("seed", "a number", "the same seed repeats a search; default 1")      \
    X("scorecard", "true or false", "judge the Section 7.4 claims; default true")
static const ev_fdoc tune_fields_doc[] = {TUNE_FIELDS(EV_FDOC)};

static const stmt_def tn_stmts[] = {
    {"tune", NULL, 1, s_tune,
     "tune NAME { controller, vary, cost, drill (or model), strata, rpm, ..., "
     "evals }",
     "searches controller parameters that lower a cost (NLopt); NAME is the "
     "result: NAME.controller, NAME.cost, ..." TUNE_FIELDS(EV_FTEXT),
     tune_fields_doc, EV_COUNT(tune_fields_doc)},
};

const ev_lib tn_lib = {NULL, 0, tn_stmts, EV_COUNT(tn_stmts)};
