/* stmt_fit.c - the fit statement: rock laws fitted to a log by depth (on
 * declared layers, or on layers it finds), written as .drl a run can use */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "libs.h"
#include "meas/drl_fit.h"

static const char *const crit_names[] = {"bic", "holdout"};
static const char *const mode_names[] = {"discover", "declared"};

static const drl_meas *fit_data(interp *in, const value *v, const node *st)
{
    const value *lv = v->k == V_REC ? ev_field(v, "log") : NULL;
    if (!lv) {
        char b[64];
        ev_error(in, ev_at(v, st), "fit: 'data' is a data log (a data "
                 "statement's name), found %s", ev_kindname(v, b, sizeof b));
    }
    return &((measres *)ev_want_obj(in, ev_at(v, st), lv, O_DATA, "fit: 'data'"))->m;
}

static int choice(interp *in, const node *st, const value *v, const char *what,
                  const char *const *names, int n)
{
    if (v->k == V_STR)
        for (int i = 0; i < n; i++)
            if ((int)strlen(names[i]) == v->slen && !memcmp(names[i], v->s, (size_t)v->slen))
                return i;
    char sg[64] = "";
    if (v->k == V_STR) ev_suggest(sg, sizeof sg, v->s, v->slen, names, n);
    ev_error(in, ev_at(v, st), "fit: '%s' is \"%s\" or \"%s\"%s", what, names[0],
             names[1], sg);
}

static double num_in(interp *in, const node *st, const value *v, dim d,
                     const char *what, double lo, double hi)
{
    double x = ev_want_num(in, ev_at(v, st), v, d, what);
    if (!(x >= lo && x <= hi))
        ev_error(in, ev_at(v, st), "%s: %g is out of range (%g to %g)", what, x, lo, hi);
    return x;
}

static void fit_work(interp *in, const char *name, double done, double total)
{
    if (in->dry || !in->o->work) return;
    drl_work w = {"fit", name, done, total, "passes"};
    in->o->work(in->o->work_ctx, &w);
}

typedef struct {
    interp *in;
    const char *name;
} fitctx;

static void fit_progress(void *p, double done, double total)
{
    fitctx *c = p;
    fit_work(c->in, c->name, done, total);
}


static const char *const an[11] = {"", "a1", "a2", "a3", "a4", "a5", "a6",
                                   "a7", "a8", "a9", "a10"};

static value coef_rec(interp *in, const node *st, const double *a)
{
    value r = ev_rec_new(in, st, 10);
    for (int q = 1; q <= 10; q++) ev_rec_put(&r, an[q], ev_num(a[q], DIM_NONE), st);
    return r;
}

static value str_value(interp *in, const node *st, const char *s)
{
    char *c = ar_strndup(&in->a, s, strlen(s));
    if (!c) ev_oom(in, st);
    return ev_str(c, strlen(c));
}

static const char *shrunk_text(int sh)
{
    static const char *const t[8] = {"", "a2", "a3", "a2 a3", "a7", "a2 a7",
                                     "a3 a7", "a2 a3 a7"};
    return t[sh & 7];
}

static value layer_value(interp *in, const node *st, const drl_fit_layer *L)
{
    value r = ev_rec_new(in, st, 10);
    ev_rec_put(&r, "top", ev_num(L->top, DIM_FT), st);
    ev_rec_put(&r, "bottom", ev_num(L->bottom, DIM_FT), st);
    ev_rec_put(&r, "n", ev_num((double)L->n, DIM_NONE), st);
    ev_rec_put(&r, "trimmed", ev_num((double)L->trimmed, DIM_NONE), st);
    ev_rec_put(&r, "rmse", ev_num(L->rmse, DIM_NONE), st);
    ev_rec_put(&r, "a", coef_rec(in, st, L->a), st);
    ev_rec_put(&r, "lo", coef_rec(in, st, L->lo), st);
    ev_rec_put(&r, "hi", coef_rec(in, st, L->hi), st);
    ev_rec_put(&r, "shrunk", str_value(in, st, shrunk_text(L->shrunk)), st);
    ev_rec_put(&r, "declared_only", ev_bool(L->declared_only), st);
    return r;
}

static void layer_json(sbuf *js, const drl_fit_layer *L)
{
    sb_add(js, "{\"top\": ");
    js_num(js, L->top);
    js_field(js, "bottom", L->bottom);
    sb_add(js, ", \"n\": %zu, \"trimmed\": %zu, \"n_pdist\": %zu", L->n, L->trimmed,
           L->n_pdist);
    js_field(js, "rmse", L->rmse);
    const char *k[3] = {"a", "lo", "hi"};
    const double *v[3] = {L->a, L->lo, L->hi};
    for (int j = 0; j < 3; j++) {
        sb_add(js, ", \"%s\": {", k[j]);
        for (int q = 1; q <= 10; q++) {
            sb_add(js, "%s\"%s\": ", q > 1 ? ", " : "", an[q]);
            js_num(js, v[j][q]);
        }
        sb_add(js, "}");
    }
    sb_add(js, ", \"shrunk\": \"%s\", \"declared_only\": %s}", shrunk_text(L->shrunk),
           L->declared_only ? "true" : "false");
}

/* a value of 6 digits, as the .drl holds it */
static void num6(sbuf *s, double x)
{
    sb_add(s, "%.6g", x);
}

static value fit_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    const value *v, *dv = ev_field(rec, "data");
    if (!dv) ev_error(in, st, "fit %s: needs 'data' (a log by depth)", name);
    const value *mv = ev_field(rec, "model"), *drv = ev_field(rec, "drill");
    if (!mv == !drv)
        ev_error(in, st, "fit %s: give 'model' or 'drill' (the drill's constants "
                 "carry W, Prot from the log's wob, torque), one of them", name);
    const drl_meas *m = fit_data(in, dv, st);
    drl_drill *dr = ar_alloc(&in->a, sizeof *dr);
    if (!dr) ev_oom(in, st);
    const drl_strata *given = NULL, *prior = NULL;
    if (mv) {
        ms_simmodel parts;
        ms_model_parts(in, st, mv, "fit: 'model'", &parts);
        lp_drill_build(in, ev_at(mv, st), parts.drill, dr);
        ms_model_apply(&parts, dr);
        prior = parts.strata;
    } else {
        const void *d = ev_want_obj(in, ev_at(drv, st), drv, O_DRILL, "fit: 'drill'");
        lp_drill_build(in, ev_at(drv, st), d, dr);
    }
    if ((v = ev_field(rec, "strata"))) {
        given = ev_want_obj(in, ev_at(v, st), v, O_STRATA, "fit: 'strata'");
        prior = given;
    }
    drl_fit_opts o;
    drl_fit_default(&o);
    o.c0 = dr->cfg.c0;
    o.c1 = dr->cfg.c1;
    o.mode = given ? DRL_FIT_DECLARED : DRL_FIT_DISCOVER;
    if ((v = ev_field(rec, "layers")))
        o.mode = (drl_fit_mode)choice(in, st, v, "layers", mode_names, 2);
    if (o.mode == DRL_FIT_DECLARED && !given)
        ev_error(in, ev_at(ev_field(rec, "layers"), st), "fit %s: declared layers "
                 "need 'strata' (their tops)", name);
    if ((v = ev_field(rec, "criterion")))
        o.criterion = (drl_fit_criterion)choice(in, st, v, "criterion", crit_names, 2);
    if ((v = ev_field(rec, "min_thickness")))
        o.min_thickness = num_in(in, st, v, DIM_FT, "fit: 'min_thickness'", 1e-3, 1e5);
    if ((v = ev_field(rec, "max_layers"))) {
        o.max_layers = (int)num_in(in, st, v, DIM_NONE, "fit: 'max_layers'", 1, DRL_STRATA_MAX);
        if (o.max_layers != ev_want_num(in, ev_at(v, st), v, DIM_NONE, "fit: 'max_layers'"))
            ev_error(in, ev_at(v, st), "fit: 'max_layers' is a whole number");
    }
    if ((v = ev_field(rec, "holdout")))
        o.holdout = num_in(in, st, v, DIM_NONE, "fit: 'holdout'", 0, 0.5);
    if ((v = ev_field(rec, "stretch")))
        o.stretch = num_in(in, st, v, DIM_FT, "fit: 'stretch'", 1e-3, 1e5);
    if ((v = ev_field(rec, "trim")))
        o.trim = num_in(in, st, v, DIM_NONE, "fit: 'trim'", 0, 100);
    if ((v = ev_field(rec, "shrink")))
        o.tau = num_in(in, st, v, DIM_NONE, "fit: 'shrink'", 0, 100);
    if (o.criterion == DRL_FIT_HOLDOUT && !(o.holdout > 0))
        ev_error(in, ev_at(ev_field(rec, "criterion"), st), "fit %s: the held-out "
                 "criterion needs 'holdout' above 0", name);
    o.strata = prior;
    drl_strata *fs = ar_alloc(&in->a, sizeof *fs);
    if (!fs) ev_oom(in, st);
    value r = ev_rec_new(in, st, 9);
    if (in->dry) {
        /* check mode reads no log: the strata given, else a stand-in of
         * one layer, for the statements after to check against */
        if (prior) *fs = *prior;
        else {
            drl_strata_clear(fs);
            drl_rock rk = {"fitted", {0, 0.02, 0.9, 0.8, 0, 0, 14, 0.66, 0.004, 0.9, -0.2},
                           NULL, NULL, NULL};
            fs->top[0] = 0;
            fs->rock[0] = rk;
            fs->n = 1;
        }
        value sv = bi_objv(O_STRATA, fs);
        sv.at = st;
        ev_rec_put(&r, "strata", sv, st);
        /* as many placeholder layers as there may be */
        drl_fit_layer g;
        memset(&g, 0, sizeof g);
        g.top = g.bottom = g.rmse = NAN;
        for (int q = 0; q <= 10; q++) g.a[q] = g.lo[q] = g.hi[q] = NAN;
        value pl = ev_nil();
        pl.k = V_LIST;
        int np = o.mode == DRL_FIT_DECLARED ? given->n : o.max_layers;
        pl.items = ar_alloc(&in->a, (size_t)np * sizeof(value));
        if (!pl.items) ev_oom(in, st);
        for (int j = 0; j < np; j++) pl.items[pl.n++] = layer_value(in, st, &g);
        ev_rec_put(&r, "layers", pl, st);
        static const char *const k[] = {"rmse_before", "rmse_after", "holdout_before",
                                        "holdout_after", "seconds"};
        for (int i = 0; i < 5; i++) ev_rec_put(&r, k[i], ev_num(NAN, i == 4 ? DIM_S : DIM_NONE), st);
        ev_rec_put(&r, "global", layer_value(in, st, &g), st);
        return r;
    }
    drl_depthlog dl;
    drl_err e;
    if (drl_depth_inputs(&dl, m, &dr->cfg, &e)) {
        in->status = DRL_SCRIPT_ERROR;
        ev_error(in, st, "fit %s: %s", name, e.msg);
    }
    drl_fit_result *res = malloc(sizeof *res);
    if (!res) {
        drl_depth_free(&dl);
        ev_oom(in, st);
    }
    fitctx fc = {in, name};
    o.interrupt = in->o->interrupt;
    o.progress = fit_progress;
    o.progress_ctx = &fc;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    drl_status stt = drl_fit(&dl, &o, res, &e);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    int w_wob = dl.w_from_wob, p_tq = dl.prot_from_torque, has_prot = dl.prot != NULL;
    double lbf = dl.lbf_per_psi, ftlbf = dl.ftlbf_per_psi;
    size_t nall = dl.n;
    drl_depth_free(&dl);
    if (stt) {
        free(res);
        if (stt == DRL_ESTOP && in->o->interrupt && *in->o->interrupt) {
            *in->o->interrupt = 0;
            in->status = DRL_SCRIPT_STOPPED;
            ev_error(in, st, "fit %s: interrupted", name);
        }
        in->status = stt == DRL_ENOMEM ? DRL_SCRIPT_INTERNAL : DRL_SCRIPT_ERROR;
        ev_error(in, st, "fit %s: %s", name, e.msg);
    }
    /* a6, a7 where neither Prot nor a strata gives them */
    for (int j = 0; j < res->nlayers; j++)
        if (!(res->layer[j].a[6] == res->layer[j].a[6])) {
            free(res);
            if (has_prot)
                ev_error(in, st, "fit %s: layer %d: the log's Prot%s is nowhere above "
                         "c0 + c1 N (%g psi + %g psi/rpm x N), so a6, a7 cannot be "
                         "fitted: give 'strata' (with layers: \"discover\") whose "
                         "rocks hold them, or a drill whose c0, c1 fit the log", name,
                         j + 1, p_tq ? " (torque over torque_per_psi)" : "", o.c0,
                         o.c1);
            ev_error(in, st, "fit %s: the log has no prot or torque to fit a6, a7, "
                     "and no strata holds them: give 'strata' or a model", name);
        }
    *fs = res->strata;
    for (int j = 0; j < fs->n; j++)
        snprintf(fs->rock[j].name, sizeof fs->rock[j].name, "%.28s %d", name, (unsigned char)(j + 1));
    for (int j = 0; j < fs->n; j++)
        if (drl_rock_check(&fs->rock[j], &e) || drl_rock_consistent(&fs->rock[j], &e)) {
            free(res);
            in->status = DRL_SCRIPT_INTERNAL;
            ev_error(in, st, "fit %s: layer %d: %s", name, j + 1, e.msg);
        }
    /* the bounds 'rock' holds a law to (W 100-5000 psi, N 10-300 rpm):
     * a law fitted on a narrower range may leave them, and its .drl would
     * not load */
    for (int j = 0; j < fs->n; j++) {
        static const double gw[3] = {100, 1000, 5000}, gn[3] = {10, 100, 300};
        for (int a = 0; a < 9; a++) {
            drl_rockout ro;
            drl_rock_eval(&fs->rock[j], gw[a / 3], gn[a % 3], &ro);
            if (ro.rop <= 10000 && ro.pdist <= 20000 && ro.rn <= 20) continue;
            ev_say(in, "fit %s: warning: layer %d's laws at %g psi and %g rpm give rop "
                "%.0f ft/hr, pdist %.0f psi, rn %.3g in/rev, beyond what a rock may "
                "(10000 ft/hr, 20000 psi, 20 in/rev): its .drl will not load", name,
                j + 1, gw[a / 3], gn[a % 3], ro.rop, ro.pdist, ro.rn);
            break;
        }
    }
    const char *crit = crit_names[o.criterion];
    double cut = 100 * (1 - res->rmse_after / res->rmse_before);
    char how[160];
    if (o.mode == DRL_FIT_DECLARED)
        snprintf(how, sizeof how, "declared");
    else
        snprintf(how, sizeof how, "found by %s (min thickness %g ft; K by bic %d, "
                 "by held-out error %d)", o.criterion == DRL_FIT_BIC ? "bic"
                 : "held-out error", o.min_thickness, res->k_bic, res->k_holdout);
    ev_say(in, "fit %s: %zu usable samples of %zu, %d layer%s %s, %zu outlier%s "
        "left out", name, res->n + res->trimmed, nall, res->nlayers,
        res->nlayers == 1 ? "" : "s", how, res->trimmed, res->trimmed == 1 ? "" : "s");
    ev_say(in, "  fitted in %.3f s", secs);
    if (w_wob) ev_say(in, "  W = wob / %g lbf/psi", lbf);
    if (p_tq) ev_say(in, "  Prot = torque / %g ft*lbf/psi", ftlbf);
    if (!has_prot) ev_say(in, "  no prot or torque: a6, a7 from the strata");
    ev_say(in, "  ln ROP rmse: one law %.4f, layers %.4f (%+.1f %%); held out %.4f -> %.4f",
        res->rmse_before, res->rmse_after, -cut, res->holdout_before, res->holdout_after);
    ev_say(in, "  %-4s %9s %9s %6s %11s %7s %7s %10s %6s %7s  %s", "", "top ft", "bottom ft",
        "n", "a1", "a2", "a3", "a6", "a7", "rmse", "a2, a3 +-95 %");
    sbuf js = {0};
    sb_add(&js, "{\"name\": ");
    js_str(&js, name);
    sb_add(&js, ", \"samples\": %zu, \"usable\": %zu, \"fitted\": %zu, \"trimmed\": %zu, "
           "\"held_out\": %zu, \"mode\": \"%s\", \"criterion\": \"%s\"", nall,
           res->n + res->trimmed, res->n, res->trimmed, res->n_holdout,
           mode_names[o.mode], crit);
    js_field(&js, "min_thickness", o.min_thickness);
    sb_add(&js, ", \"k_bic\": %d, \"k_holdout\": %d, \"grid\": %d", res->k_bic,
           res->k_holdout, res->grid);
    js_field(&js, "rmse_before", res->rmse_before);
    js_field(&js, "rmse_after", res->rmse_after);
    js_field(&js, "holdout_before", res->holdout_before);
    js_field(&js, "holdout_after", res->holdout_after);
    js_field(&js, "rmse_kept_before", res->rmse_kept_before);
    js_field(&js, "rmse_kept_after", res->rmse_kept_after);
    js_field(&js, "holdout_kept_before", res->holdout_kept_before);
    js_field(&js, "holdout_kept_after", res->holdout_kept_after);
    js_field(&js, "noise", res->noise);
    js_field(&js, "rho", res->rho);
    sb_add(&js, ", \"readings\": %zu, \"leverage\": %zu", res->n_read, res->n_leverage);
    js_field(&js, "neff", res->neff);
    js_field(&js, "stretch", res->stretch);
    js_field(&js, "buffer", res->buffer);
    sb_add(&js, ", \"held_out_ambiguous\": %zu", res->n_ambiguous);
    js_field(&js, "seconds", secs);
    sb_add(&js, ", \"w_from_wob\": %s, \"prot_from_torque\": %s", w_wob ? "true" : "false",
           p_tq ? "true" : "false");
    sb_add(&js, ",\n \"global\": ");
    layer_json(&js, &res->global);
    sb_add(&js, ",\n \"layers\": [");
    value layers = ev_nil();
    layers.k = V_LIST;
    layers.items = ar_alloc(&in->a, (size_t)(res->nlayers + 1) * sizeof(value));
    if (!layers.items) {
        free(res);
        sb_free(&js);
        ev_oom(in, st);
    }
    for (int j = 0; j < res->nlayers; j++) {
        const drl_fit_layer *L = &res->layer[j];
        char note[64] = "";
        if (L->declared_only) snprintf(note, sizeof note, "  no samples: declared rock");
        else if (L->shrunk & 3)
            snprintf(note, sizeof note, "  %s held near the global law", shrunk_text(L->shrunk & 3));
        ev_say(in, "  %-4d %9.1f %9.1f %6zu %11.4g %7.3f %7.3f %10.4g %6.3f %7.4f  "
            "+-%.3f +-%.3f%s", j + 1, L->top, L->bottom, L->n, L->a[1], L->a[2], L->a[3],
            L->a[6], L->a[7], L->rmse, (L->hi[2] - L->lo[2]) / 2,
            (L->hi[3] - L->lo[3]) / 2, note);
        sb_add(&js, "%s\n  ", j ? "," : "");
        layer_json(&js, L);
        layers.items[layers.n++] = layer_value(in, st, L);
    }
    /* the strata as .drl: a rock a layer, then the table of tops */
    sbuf snip = {0};
    sb_add(&snip, "# %s: rock laws fitted by drl fit to %s (%zu samples, %d layers %s)\n",
           name, st->f->name, res->n, res->nlayers,
           o.mode == DRL_FIT_DECLARED ? "declared" : crit);
    sb_add(&snip, "# ln ROP rmse: one law %.4g, layers %.4g; held out %.4g -> %.4g\n",
           res->rmse_before, res->rmse_after, res->holdout_before, res->holdout_after);
    for (int j = 0; j < fs->n; j++) {
        const drl_rock *rk = &fs->rock[j];
        sb_add(&snip, "rock %s_%d = rock { name: \"%s\"", name, j + 1, rk->name);
        for (int q = 1; q <= 10; q++) {
            if ((q == 4 || q == 5) && rk->a[q] == 0) continue;
            double x = rk->a[q];
            /* a8..a10 from a1..a3 as printed, so they agree to the digit */
            char b1[32];
            snprintf(b1, sizeof b1, "%.6g", rk->a[1]);
            if (q == 8) x = strtod(b1, NULL) / 5;
            sb_add(&snip, ",%s%s: ", q == 6 || q == 8 ? "\n    " : " ", an[q]);
            num6(&snip, x);
        }
        sb_add(&snip, " }\n");
    }
    sb_add(&snip, "strata %s = table {", name);
    for (int j = 0; j < fs->n; j++) {
        sb_add(&snip, "%s\n    ", j ? "," : "");
        num6(&snip, fs->top[j]);
        sb_add(&snip, " ft: %s_%d", name, j + 1);
    }
    sb_add(&snip, " }\n");
    sb_add(&js, "],\n \"strata\": ");
    js_str(&js, snip.b ? snip.b : "");
    sb_add(&js, "}");
    value sv = bi_objv(O_STRATA, fs);
    sv.at = st;
    ev_rec_put(&r, "strata", sv, st);
    ev_rec_put(&r, "layers", layers, st);
    ev_rec_put(&r, "rmse_before", ev_num(res->rmse_before, DIM_NONE), st);
    ev_rec_put(&r, "rmse_after", ev_num(res->rmse_after, DIM_NONE), st);
    ev_rec_put(&r, "holdout_before", ev_num(res->holdout_before, DIM_NONE), st);
    ev_rec_put(&r, "holdout_after", ev_num(res->holdout_after, DIM_NONE), st);
    ev_rec_put(&r, "seconds", ev_num(secs, DIM_S), st);
    ev_rec_put(&r, "global", layer_value(in, st, &res->global), st);
    free(res);
    if (in->o->out_dir) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.drl", in->o->out_dir, name);
        if (sb_write(&snip, path)) {
            sb_free(&snip);
            sb_free(&js);
            in->status = DRL_SCRIPT_IO;
            ev_error(in, st, "fit %s: cannot write '%s'", name, path);
        }
        ev_say(in, "fit %s: wrote %s", name, path);
    }
    sb_free(&snip);
    ms_report_add(in, st, "fit", &js);
    sb_free(&js);
    return r;
}

static value s_fit(interp *in, const stmt_args *a)
{
    value r = fit_stmt(in, a->st, a->name, a->rec);
    if (!in->dry) in->meas_done[3]++;
    return r;
}

#define FIT_FIELDS(X)                                                        \
    X("data", "a data log", "the log, by depth (or by time with a depth "   \
      "channel)")                                                            \
    X("model", "a model", "its drill's constants (c0, c1, bit_load, "       \
      "torque_per_psi); its strata's a6, a7 where Prot is not logged")      \
    X("drill", "a drill", "the drill, in place of a model")               \
    X("strata", "a strata", "declared layers: their tops are fitted")      \
    X("layers", "a string", "\"discover\" (default without strata) or "    \
      "\"declared\" (default with one)")                                    \
    X("criterion", "a string", "\"bic\" (default) or \"holdout\": how "   \
      "many layers")                                                         \
    X("min_thickness", "a depth (ft)", "no layer thinner; default 10 ft")  \
    X("max_layers", "a number", "at most this many; default 60")           \
    X("holdout", "a number", "the share of the depth held out; default 0.2") \
    X("stretch", "a depth (ft)", "a held-out stretch; default from the log") \
    X("trim", "a number", "outliers beyond this many robust sd left out; "  \
      "default 3.5, 0: none")                                                \
    X("shrink", "a number", "tau: a layer's a2, a3 drawn toward the global " \
      "law's with prior sd tau; default 0.25, 0: none")
static const ev_fdoc fit_fd[] = {FIT_FIELDS(EV_FDOC)};

static const stmt_def fit_stmts[] = {
    {"fit", NULL, 0, s_fit,
     "fit NAME { data, model or drill, strata, layers, criterion, min_thickness, ... }",
     "fits rock laws to a log by depth, on declared layers or on layers it finds"
     FIT_FIELDS(EV_FTEXT), fit_fd, EV_COUNT(fit_fd)},
};

const ev_lib ft_lib = {NULL, 0, fit_stmts, EV_COUNT(fit_stmts)};
