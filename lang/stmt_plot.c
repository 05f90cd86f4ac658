/* stmt_plot.c - the plot and report statements: figures of runs (signals
 * against time or depth, runs overlaid, rock layers shaded), of models
 * (step responses with rise and settling marked, Bode magnitude with the
 * -3 dB point), of a model against a log (with the residual, and its
 * correlations within their 99 % bands), of a tune's convergence, of a
 * linearised loop (Bode and Nyquist, plot_loop.c), of a log by depth
 * (tracks, depth down the page, plot_depth.c); and an
 * HTML page of runs with their figures inline.  gnuplot draws them
 * through a pipe; without it the scripts are written and the run says so. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "plot/drl_plot.h"
#include "libs.h"
#include "plot_depth.h"
#include "plot_loop.h"
#include "report.h"

/* a figure rendered: where it went */
typedef struct {
    char path[1024];     /* the image, or the script when not rendered */
    int rendered;
    int nseries, nbands;
} figure;

static const char *out_dir(interp *in) { return in->o->out_dir ? in->o->out_dir : "."; }

/* a file written whole from memory (buf is freed), or a located error
 * naming it: a write error is never lost */
static void save(interp *in, const node *st, const char *what, const char *path,
                 char *buf, size_t len)
{
    int e = 0;
    errno = 0;
    FILE *f = fopen(path, "wb");
    if (!f) {
        e = errno;
    } else {
        if (fwrite(buf, 1, len, f) != len) e = errno ? errno : EIO;
        errno = 0;
        if (fclose(f) && !e) e = errno ? errno : EIO;
    }
    free(buf);
    if (e) {
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "%s: cannot write '%s': %s", what, path, strerror(e));
    }
}

/* a figure's gnuplot script, in memory */
static char *script_of(interp *in, const node *st, const char *name, const drl_plot *p,
                       drl_plot_format fmt, const char *out, size_t *len)
{
    char *buf = NULL;
    FILE *mf = open_memstream(&buf, len);
    if (!mf) ev_oom(in, st);
    drl_err e;
    drl_status r = drl_plot_script(p, fmt, out, mf, &e);
    if (fclose(mf) && !r) r = drl_err_set(&e, DRL_ENOMEM, "out of memory");
    if (r) {
        free(buf);
        ev_error(in, st, "plot %s: %s", name, e.msg);
    }
    return buf;
}

/* the figure drawn by gnuplot, its image kept in memory and then written
 * here (gnuplot itself ignores a full disk); without gnuplot, the script
 * for whoever has one; fills fg and says what happened */
static void render(interp *in, const node *st, const char *name, const drl_plot *p,
                   drl_plot_format fmt, figure *fg, int quiet)
{
    const char *ext = drl_plot_ext(fmt);
    char img[1024], what[300];
    snprintf(img, sizeof img, "%s/%s.%s", out_dir(in), name, ext);
    snprintf(what, sizeof what, "plot %s", name);
    size_t len = 0;
    char *buf = script_of(in, st, name, p, fmt, NULL, &len);
    memset(fg, 0, sizeof *fg);
    for (int k = 0; k < p->npanel; k++) fg->nseries += p->panel[k].nser;
    fg->nbands = p->nband;
    char msg[600];
    const char *gp = in->o->gnuplot ? in->o->gnuplot : "gnuplot";
    char *ibuf = NULL;
    size_t ilen = 0;
    FILE *im = open_memstream(&ibuf, &ilen);
    if (!im) {
        free(buf);
        ev_oom(in, st);
    }
    int g = drl_gnuplot(gp, buf, len, im, msg, sizeof msg);
    free(buf);
    if (fclose(im) && g == 0) {
        g = -1;
        snprintf(msg, sizeof msg, "out of memory");
    }
    if (g == 0 && ilen == 0) {
        g = -1;
        snprintf(msg, sizeof msg, "gnuplot drew nothing");
    }
    if (g < 0) {
        free(ibuf);
        in->status = DRL_SCRIPT_IO;
        ev_error(in, st, "plot %s: %s", name, msg);
    }
    if (g == 0) {
        save(in, st, what, img, ibuf, ilen);
        snprintf(fg->path, sizeof fg->path, "%s", img);
        fg->rendered = 1;
        if (!quiet)
            ev_say(in, "plot %s: %s (%d series, %d panel%s%s)", name, img,
                   fg->nseries, p->npanel, p->npanel == 1 ? "" : "s",
                   p->nband ? ", rock layers shaded" : "");
        return;
    }
    free(ibuf);
    /* no gnuplot: the script, with its data, writing the image itself */
    buf = script_of(in, st, name, p, fmt, img, &len);
    snprintf(fg->path, sizeof fg->path, "%s/%s.%s.gp", out_dir(in), name, ext);
    save(in, st, what, fg->path, buf, len);
    if (!quiet)
        ev_say(in, "plot %s: gnuplot not found (%s): wrote %s; render it with "
               "'gnuplot %s' (writes %s)", name, gp, fg->path, fg->path, img);
}

/* ------------------------------------------------------ run signals */

/* the rows of a run inside a window: [*i0, *i1) */
static void window_rows(const runres *r, const value *w, size_t *i0, size_t *i1)
{
    *i0 = 0;
    *i1 = r->rec.n;
    if (!w) return;
    int col = w->b ? 1 : 0; /* canonical ft and s are the core's units */
    size_t a = r->rec.n, b = 0;
    for (size_t i = 0; i < r->rec.n; i++) {
        double x = drl_row_get(&r->rec.rows[i], col);
        if (x >= w->x && x <= w->hi) {
            if (i < a) a = i;
            b = i + 1;
        }
    }
    if (a < b) {
        *i0 = a;
        *i1 = b;
    } else {
        *i0 = *i1 = 0;
    }
}

static int col_of_x(interp *in, const value *x)
{
    if (!x || ev_sym_is(x, "time")) return 0;
    if (ev_sym_is(x, "depth")) return 1;
    ev_error(in, x->at, "plot: 'x' is time or depth");
}

/* a logged signal by its name in quotes: its drl_row column */
static int signal_named(interp *in, const value *v, const node *st, const char *what)
{
    char b[32] = "";
    if (v->k == V_STR) snprintf(b, sizeof b, "%.*s", v->slen, v->s);
    int c = drl_col_index(b);
    char sg[48];
    if (c < 1)
        ev_error(in, ev_at(v, st), "%s: no signal '%s'%s (depth, feed_cmd, feed, "
                 "rpm_cmd, rpm, rop, prot, rn, mode, mse)", what, b,
                 ev_suggest_signal(sg, sizeof sg, b, (int)strlen(b)));
    return c;
}

/* runs: [...] with signals: ["feed", ...]: every signal of every run */
static value cross(interp *in, const node *st, const value *rv, const value *sv)
{
    if (rv->k != V_LIST || rv->n < 1)
        ev_error(in, ev_at(rv, st), "plot: 'runs' is a list of runs");
    /* without signals: feed, prot and rn, as drl plot draws (a depth
     * log: its MWD tracks, depth_logs_plot) */
    value dflt = ev_nil();
    if (!sv) {
        static const char *const d3[3] = {"feed", "prot", "rn"};
        dflt.k = V_LIST;
        dflt.items = ar_alloc(&in->a, 3 * sizeof(value));
        if (!dflt.items) ev_oom(in, st);
        for (int i = 0; i < 3; i++) {
            value s = ev_nil();
            s.k = V_STR;
            s.s = d3[i];
            s.slen = (int)strlen(d3[i]);
            s.at = rv->at;
            dflt.items[dflt.n++] = s;
        }
        sv = &dflt;
    }
    if (sv->k != V_LIST || sv->n < 1)
        ev_error(in, ev_at(sv, st), "plot: 'runs' goes with 'signals', a "
                 "list of signal names such as [\"feed\", \"prot\"]");
    value l = ev_nil();
    l.k = V_LIST;
    l.items = ar_alloc(&in->a, (size_t)(rv->n * sv->n) * sizeof(value));
    if (!l.items) ev_oom(in, st);
    for (int j = 0; j < sv->n; j++) {
        /* wob and torque: a depth log's (known once it is read) */
        const value *nv = &sv->items[j];
        int c = nv->k == V_STR && nv->slen == 3 && !memcmp(nv->s, "wob", 3) ? DRL_MEAS_WOB
                : nv->k == V_STR && nv->slen == 6 && !memcmp(nv->s, "torque", 6)
                ? DRL_MEAS_TORQUE : signal_named(in, nv, st, "plot");
        for (int i = 0; i < rv->n; i++) {
            if (rv->items[i].k != V_RUN)
                ev_error(in, ev_at(&rv->items[i], st), "plot: 'runs' holds runs");
            value s = ev_nil();
            s.k = V_SIGNAL;
            s.run = rv->items[i].run;
            s.col = c;
            s.at = sv->items[j].at;
            l.items[l.n++] = s;
        }
    }
    l.at = rv->at;
    return l;
}

/* a run that --only left out: its figures are skipped, as its asserts */
static int left_out(interp *in, const runres *r, const char *what, const char *name)
{
    if (r->simulated || !in->o->only) return 0;
    ev_say(in, "%s %s skipped: it draws run %.*s, which --only left out", what,
           name, r->nlen, r->name);
    return 1;
}

static int bool_field(interp *in, const node *st, const value *rec, const char *f,
                      int dflt)
{
    const value *v = ev_field(rec, f);
    if (!v) return dflt;
    if (v->k != V_BOOL) ev_error(in, ev_at(v, st), "plot: '%s' is true or false", f);
    return v->b;
}

/* a run's presets as the panel's reference lines: RNset and RNmax on
 * the R/N panel, PRset and PRmax on the Prot one; a value another run
 * drew already is not drawn twice, and runs that differ are named */
static void ref_lines(drl_plot *p, int k, const runres *r, int col, int nruns)
{
    if (!r->ctl || (col != 7 && col != 8)) return;
    const drl_presets *ps = &r->ctl->p;
    double v[2] = {col == 8 ? ps->rn_set : ps->pr_set, col == 8 ? ps->rn_max : ps->pr_max};
    static const char *const nm[2][2] = {{"PRset", "PRmax"}, {"RNset", "RNmax"}};
    for (int i = 0; i < 2; i++) {
        drl_plot_panel *q = &p->panel[k];
        int seen = 0;
        for (int l = 0; l < q->nhline; l++) seen |= q->hline[l].y == v[i];
        if (seen || !isfinite(v[i])) continue;
        char lab[48];
        int other = 0; /* does an earlier line of the same name differ? */
        for (int l = 0; l < q->nhline; l++)
            other |= !strncmp(q->hline[l].label, nm[col == 8][i], 5);
        snprintf(lab, sizeof lab, "%s %.4g %s%s%.*s", nm[col == 8][i], v[i],
                 drl_col_units[col], other && nruns > 1 ? ", " : "",
                 other && nruns > 1 ? r->nlen : 0, r->name);
        drl_plot_hline_add(p, k, v[i], i ? DRL_REF_LIMIT : DRL_REF_SET, lab);
    }
}

/* each run's mode switches in the rows drawn, as dotted lines in the
 * run's colour on every panel (the first 24 a run: more would hide the
 * curves) */
/* each run's mode switches in the rows drawn ([i0, i1) of the run), as
 * dotted lines in the run's colour on every panel (the first 24 a run:
 * more would hide the curves) */
typedef struct { size_t i0, i1; int colour, seen; } runspan;

static void switch_marks(drl_plot *p, const runres *const *runs, const runspan *sp,
                         int nruns, int xc)
{
    for (int ri = 0; ri < nruns; ri++) {
        const runres *r = runs[ri];
        if (!sp[ri].seen || !r->simulated || (r->absent & (1u << 9))) continue;
        const drl_row *rows = r->rec.rows;
        int total = 0;
        for (size_t i = sp[ri].i0 + 1; i < sp[ri].i1; i++)
            total += rows[i].mode != rows[i - 1].mode;
        if (!total) continue;
        char lab[64];
        if (total > 24)
            snprintf(lab, sizeof lab, "%.*s%smode switch (the first 24 of %d)",
                     nruns > 1 ? r->nlen : 0, r->name, nruns > 1 ? " " : "", total);
        else
            snprintf(lab, sizeof lab, "%.*s%smode switch", nruns > 1 ? r->nlen : 0,
                     r->name, nruns > 1 ? " " : "");
        int drawn = 0;
        for (size_t i = sp[ri].i0 + 1; i < sp[ri].i1 && drawn < 24; i++)
            if (rows[i].mode != rows[i - 1].mode) {
                double x = 0.5 * (drl_row_get(&rows[i], xc) + drl_row_get(&rows[i - 1], xc));
                if (drl_plot_mark_add(p, -1, x, NAN, sp[ri].colour, 0, lab) < 0) return;
                drawn++;
            }
    }
}

/* a signal on an axis it shares: its symbol, as the thesis writes it */
static const char *const col_short[DRL_NCOLS] = {
    "time", "depth", "feed command", "feed", "rpm command", "rpm", "ROP", "Prot",
    "R/N", "mode", "MSE"};

/* a figure of depth logs read back (load_log of a log with no time):
 * tracks by depth, never a time axis; 1 when one was drawn (or checked) */
static int depth_logs_plot(interp *in, const node *st, const char *name,
                           const value *rec, drl_plot *p)
{
    const value *yv = ev_field(rec, "y"), *rv = ev_field(rec, "runs");
    const runres *runs[16];
    int nruns = 0, ndepth = 0;
    const value *l = yv ? yv : rv;
    if (!l) return 0;
    int n = l->k == V_LIST ? l->n : 1;
    for (int i = 0; i < n; i++) {
        const value *v = l->k == V_LIST ? &l->items[i] : l;
        if ((v->k != V_RUN && v->k != V_SIGNAL) || !v->run) return 0;
        int seen = 0;
        for (int k = 0; k < nruns; k++) seen |= runs[k] == v->run;
        if (seen) continue;
        if (nruns == 16) return 0;
        runs[nruns++] = v->run;
        ndepth += pd_is_depth_log(v->run);
    }
    if (!ndepth) return 0;
    if (ndepth < nruns)
        ev_error(in, ev_at(l, st), "plot %s: a depth log (no time) is drawn by depth "
                 "on tracks of its own: plot it apart from runs in time", name);
    const value *xv = ev_field(rec, "x");
    if (xv && !ev_sym_is(xv, "depth"))
        ev_error(in, ev_at(xv, st), "plot %s: a depth log has no time: it is drawn "
                 "by depth", name);
    static const char *const no[] = {"labels", "limits", "switches"};
    for (int i = 0; i < 3; i++)
        if (ev_field(rec, no[i]))
            ev_error(in, ev_at(ev_field(rec, no[i]), st), "plot %s: '%s' applies to "
                     "runs in time, not to a depth log", name, no[i]);
    pd_opts o = {ev_field(rec, "window"), NULL, bool_field(in, st, rec, "layers", 1),
                 ev_field(rec, "signals")};
    const value *sv = ev_field(rec, "strata");
    if (sv) o.strata = ev_want_obj(in, ev_at(sv, st), sv, O_STRATA, "plot: 'strata'");
    /* y: [log.rop, log.rpm]: those signals as the tracks */
    value names = ev_nil();
    if (yv) {
        names.k = V_LIST;
        names.items = ar_alloc(&in->a, (size_t)n * sizeof(value));
        if (!names.items) ev_oom(in, st);
        for (int i = 0; i < n; i++) {
            const value *v = yv->k == V_LIST ? &yv->items[i] : yv;
            value s = ev_nil();
            s.k = V_STR;
            s.s = drl_col_names[v->col];
            s.slen = (int)strlen(s.s);
            s.at = v->at;
            names.items[names.n++] = s;
        }
        o.signals = &names;
    }
    if (in->dry) return 1;
    pd_runs(in, st, name, runs, nruns, &o, p);
    return 1;
}

static int signals_plot(interp *in, const node *st, const char *name,
                        const value *rec, drl_plot *p)
{
    if (depth_logs_plot(in, st, name, rec, p)) return 0;
    const value *yv = ev_field(rec, "y");
    value yx;
    if (!yv) {
        yx = cross(in, st, ev_field(rec, "runs"), ev_field(rec, "signals"));
        yv = &yx;
    }
    value one;
    const value *list;
    int n;
    if (yv->k == V_LIST) {
        list = yv->items;
        n = yv->n;
    } else {
        one = *yv;
        list = &one;
        n = 1;
    }
    if (n < 1) ev_error(in, ev_at(yv, st), "plot %s: 'y' is an empty list", name);
    const value *xv = ev_field(rec, "x");
    int xc = col_of_x(in, xv);
    const value *wv = ev_field(rec, "window");
    if (wv && wv->k != V_WINDOW)
        ev_error(in, ev_at(wv, st), "plot: 'window' is depth a .. b or time a .. b");
    /* one panel per unit; a series per signal */
    dim pd[DRL_PLOT_MAXPANEL];
    int pcols[DRL_PLOT_MAXPANEL][16], npc[DRL_PLOT_MAXPANEL] = {0};
    runspan span[16];
    memset(span, 0, sizeof span);
    int nruns = 0, nsig = 0;
    const runres *runs[16];
    int cols[16];
    for (int i = 0; i < n; i++) {
        const value *s = &list[i];
        if (s->k != V_SIGNAL) {
            char b[64];
            ev_error(in, ev_at(s, st), "plot: 'y' takes signals such as "
                     "run.feed, found %s", ev_kindname(s, b, sizeof b));
        }
        int seen = 0;
        for (int k = 0; k < nruns; k++) seen |= runs[k] == s->run;
        if (!seen && nruns < 16) runs[nruns++] = s->run;
        seen = 0;
        for (int k = 0; k < nsig; k++) seen |= cols[k] == s->col;
        if (!seen && nsig < 16) cols[nsig++] = s->col;
    }
    const value *labv = ev_field(rec, "labels");
    if (labv) {
        int okl = labv->k == V_LIST && labv->n == n;
        for (int i = 0; okl && i < n; i++) okl = labv->items[i].k == V_STR;
        if (!okl)
            ev_error(in, ev_at(labv, st), "plot %s: 'labels' is a list of %d "
                     "string%s, one for each series of 'y' in order", name, n,
                     n == 1 ? "" : "s");
    }
    int limits = bool_field(in, st, rec, "limits", 1);
    int switches = bool_field(in, st, rec, "switches", 1);
    if (in->dry) return 0;
    for (int i = 0; i < n; i++)
        if (left_out(in, list[i].run, "plot", name)) return 1;
    for (int i = 0; i < n; i++) {
        const value *s = &list[i];
        const runres *r = s->run;
        if (s->col >= DRL_NCOLS)
            ev_error(in, ev_at(s, st), "plot %s: run %.*s has no '%s': it is a signal "
                     "of a depth log read back", name, r->nlen, r->name,
                     drl_meas_signal_name(s->col));
        if (r->absent & (1u << s->col))
            ev_error(in, ev_at(s, st), "plot %s: the log %s has no column '%s'",
                     name, r->file, drl_col_names[s->col]);
        if (!r->simulated || r->rec.n == 0)
            ev_error(in, ev_at(s, st), "plot %s: run %.*s has no rows to plot%s",
                     name, r->nlen, r->name, r->simulated ? "" : " (it was not run)");
        dim d = un_col_dim(s->col);
        int k = 0;
        while (k < p->npanel && !dim_eq(pd[k], d)) k++;
        if (k == p->npanel) {
            if (k == DRL_PLOT_MAXPANEL)
                ev_error(in, ev_at(s, st), "plot %s: at most %d units (panels)",
                         name, DRL_PLOT_MAXPANEL);
            pd[k] = d;
            char yl[64];
            snprintf(yl, sizeof yl, "%s (%s)", drl_col_words[s->col],
                     drl_col_units[s->col][0] ? drl_col_units[s->col] : "-");
            drl_plot_panel_add(p, yl);
        } else if (!strstr(p->panel[k].ylabel, col_short[s->col])) {
            /* signals of one unit share a panel: named short, or the axis
             * outgrows it */
            char yl[300] = "";
            for (int c = 0; c < npc[k]; c++)
                snprintf(yl + strlen(yl), sizeof yl - strlen(yl), "%s%s", c ? ", " : "",
                         col_short[pcols[k][c]]);
            snprintf(p->panel[k].ylabel, sizeof p->panel[k].ylabel, "%.80s, %s (%s)", yl,
                     col_short[s->col], drl_col_units[s->col]);
        }
        size_t i0, i1;
        window_rows(r, wv, &i0, &i1);
        if (i1 <= i0)
            ev_error(in, ev_at(wv, st), "plot %s: run %.*s has no rows in the window",
                     name, r->nlen, r->name);
        char lab[80];
        if (labv)
            snprintf(lab, sizeof lab, "%.*s", labv->items[i].slen, labv->items[i].s);
        else if (nruns > 1 && nsig > 1)
            snprintf(lab, sizeof lab, "%.*s %s", r->nlen, r->name, drl_col_names[s->col]);
        else if (nruns > 1)
            snprintf(lab, sizeof lab, "%.*s", r->nlen, r->name);
        else
            snprintf(lab, sizeof lab, "%s", drl_col_names[s->col]);
        const drl_row *rows = r->rec.rows + i0;
        if (drl_plot_series_add(p, k, lab, (const double *)((const char *)rows +
                                drl_col_offset[xc]), (const double *)((const char *)rows +
                                drl_col_offset[s->col]), i1 - i0, DRL_ROW_STRIDE) < 0)
            ev_error(in, ev_at(s, st), "plot %s: at most %d series a panel", name,
                     DRL_PLOT_MAXSER);
        /* one colour a run on every panel (a signal's when one run) */
        int ri = 0, ci = 0;
        while (ri < nruns && runs[ri] != r) ri++;
        while (ci < nsig && cols[ci] != s->col) ci++;
        drl_plot_series *ns = &p->panel[k].ser[p->panel[k].nser - 1];
        ns->colour = 1 + (nruns > 1 ? ri : ci);
        /* runs keep their colour; a panel's second signal its own dashes */
        int place = 0;
        while (place < npc[k] && pcols[k][place] != s->col) place++;
        if (place == npc[k] && npc[k] < 16) pcols[k][npc[k]++] = s->col;
        if (nruns > 1) ns->dash = place;
        if (ri < nruns && ri < 16 && !span[ri].seen) {
            span[ri] = (runspan){i0, i1, ns->colour, 1};
        }
        if (limits) ref_lines(p, k, r, s->col, nruns);
    }
    snprintf(p->xlabel, sizeof p->xlabel, xc ? "depth (ft)" : "time (s)");
    if (switches) switch_marks(p, runs, span, nruns, xc);
    if (wv && (wv->b != 0) == (xc == 1)) {
        p->xlo = wv->x;
        p->xhi = wv->hi;
    }
    /* the rock layers of the first run with a stratigraphy, on depth */
    const value *lv = ev_field(rec, "layers");
    int layers = !lv || (lv->k == V_BOOL && lv->b);
    if (lv && lv->k != V_BOOL)
        ev_error(in, ev_at(lv, st), "plot: 'layers' is true or false");
    const value *sv = ev_field(rec, "strata");
    const drl_strata *sa = sv ? ev_want_obj(in, ev_at(sv, st), sv, O_STRATA,
                                            "plot: 'strata'") : NULL;
    for (int k = 0; !sa && k < nruns; k++) sa = runs[k]->strata;
    if (xc == 1 && layers && sa) {
        /* the layers the drawn depths cross, cut to them */
        double dmin = INFINITY, dmax = -INFINITY;
        for (int k = 0; k < p->npanel; k++)
            for (int j = 0; j < p->panel[k].nser; j++) {
                const drl_plot_series *s = &p->panel[k].ser[j];
                for (size_t i = 0; i < s->n; i++) {
                    double x = s->x[i * s->stride];
                    if (x > dmax) dmax = x;
                    if (x < dmin) dmin = x;
                }
            }
        if (isfinite(p->xlo)) dmin = p->xlo;
        if (isfinite(p->xhi)) dmax = p->xhi;
        for (int i = 0; i < sa->n && p->nband < DRL_PLOT_MAXBAND; i++) {
            double lo = sa->top[i], hi = i + 1 < sa->n ? sa->top[i + 1] : dmax;
            if (lo < dmin) lo = dmin;
            if (hi > dmax) hi = dmax;
            if (!(hi > lo)) continue;
            p->band[p->nband].lo = lo;
            p->band[p->nband].hi = hi;
            snprintf(p->band[p->nband].label, sizeof p->band[0].label, "%s",
                     sa->rock[i].name);
            p->nband++;
        }
    }
    return 0;
}

/* ------------------------------------------------- models: step, bode */

typedef struct { const drl_tf *tf; char label[64]; } tfitem;

static int tfs_of(interp *in, const node *st, const value *v, tfitem *out, int max)
{
    int n = 0;
    int cnt = v->k == V_LIST ? v->n : 1;
    for (int i = 0; i < cnt; i++) {
        const value *x = v->k == V_LIST ? &v->items[i] : v;
        const char *nm = x->at && x->at->k == N_NAME ? x->at->u.str.s : NULL;
        int nl = nm ? x->at->u.str.len : 0;
        if (x->k == V_OBJ && x->ok == O_TF && n < max) {
            out[n].tf = x->obj;
            snprintf(out[n].label, sizeof out[n].label, "%.*s", nl ? nl : 2, nl ? nm : "tf");
            n++;
        } else if (x->k == V_OBJ && x->ok == O_ACT && n + 2 <= max) {
            const actspec *a = x->obj;
            out[n].tf = &a->up;
            snprintf(out[n].label, sizeof out[n].label, "%.*s increase", nl ? nl : 8,
                     nl ? nm : "actuator");
            n++;
            if (a->kind != DRL_ACT_SINGLE) {
                out[n].tf = &a->down;
                snprintf(out[n].label, sizeof out[n].label, "%.*s decrease",
                         nl ? nl : 8, nl ? nm : "actuator");
                n++;
            }
        } else {
            char b[64];
            ev_error(in, ev_at(x, st), "plot: expected a transfer function or an "
                     "actuator, found %s", ev_kindname(x, b, sizeof b));
        }
    }
    return n;
}

/* an array for a figure: in the arena, so an error on the way loses
 * nothing */
static double *fig_array(interp *in, const node *st, size_t n)
{
    double *a = ar_alloc(&in->a, (n ? n : 1) * sizeof *a);
    if (!a) ev_oom(in, st);
    return a;
}

/* The responses as they are, not normalised, so each model's d.c. gain
 * shows; its gain, rise and settling time in its key entry, and the
 * two instants as points on its own curve, never text over the data. */
static void step_plot(interp *in, const node *st, const value *v, drl_plot *p)
{
    tfitem t[8];
    int n = tfs_of(in, st, v, t, 8);
    drl_plot_panel_add(p, "response to a unit step");
    double tend = 0;
    drl_stepinfo si[8];
    for (int i = 0; i < n; i++) {
        drl_err e;
        if (drl_tf_stepinfo(t[i].tf, &si[i], &e))
            ev_error(in, ev_at(v, st), "plot: %s: %s", t[i].label, e.msg);
        double te = 1.5 * si[i].settle;
        if (!(te > 0) || !isfinite(te)) te = 2000 * t[i].tf->ts;
        if (te > tend) tend = te;
    }
    for (int i = 0; i < n; i++) {
        const drl_tf *tf = t[i].tf;
        size_t m = (size_t)ceil(tend / tf->ts) + 1;
        if (m > 400000) m = 400000;
        double *x = fig_array(in, st, m), *y = fig_array(in, st, m);
        drl_lti s;
        drl_err e;
        if (drl_lti_init(&s, tf, &e)) ev_error(in, ev_at(v, st), "plot: %s", e.msg);
        drl_lti_reset(&s, 0);
        double g = drl_tf_dcgain(tf);
        for (size_t k = 0; k < m; k++) {
            x[k] = (double)k * tf->ts;
            y[k] = drl_lti_step(&s, 1.0);
        }
        char lab[80];
        snprintf(lab, sizeof lab, "%s: gain %.3g, rise %.3g s, settles %.3g s",
                 t[i].label, g, si[i].rise, si[i].settle);
        int j = drl_plot_series_add(p, 0, lab, x, y, m, 1);
        p->panel[0].ser[j].colour = i + 1;
        /* the rise ends at 90 % of the gain; settled within 2 % of it */
        double t90 = NAN, y90 = NAN, ys = NAN;
        for (size_t k = 0; k < m; k++)
            if ((g >= 0 ? y[k] >= 0.9 * g : y[k] <= 0.9 * g)) {
                t90 = x[k];
                y90 = y[k];
                break;
            }
        if (isfinite(si[i].settle)) {
            size_t k = (size_t)llround(si[i].settle / tf->ts);
            ys = k < m ? y[k] : g;
        }
        if (isfinite(t90))
            drl_plot_mark_add(p, 0, t90, y90, i + 1, 0, "end of the rise (90 %)");
        if (isfinite(ys))
            drl_plot_mark_add(p, 0, si[i].settle, ys, i + 1, 1, "settled within 2 %");
    }
    snprintf(p->xlabel, sizeof p->xlabel, "time (s)");
}

/* magnitude and phase, each model's -3 dB point on its own curve and as
 * a line in its colour through both panels */
static void bode_plot(interp *in, const node *st, const value *v, drl_plot *p)
{
    tfitem t[8];
    int n = tfs_of(in, st, v, t, 8);
    drl_plot_panel_add(p, "magnitude (dB)");
    drl_plot_panel_add(p, "phase (degrees)");
    p->logx = 1;
    const int m = 400;
    /* three decades below the models' -3 dB points and two above (up to
     * the Nyquist frequency): past that a delay's phase only winds on */
    double blo = INFINITY, bhi = 0, nyq = INFINITY;
    for (int i = 0; i < n; i++) {
        drl_stepinfo si;
        drl_err e;
        if (!drl_tf_stepinfo(t[i].tf, &si, &e) && isfinite(si.bw3db) && si.bw3db > 0) {
            if (si.bw3db < blo) blo = si.bw3db;
            if (si.bw3db > bhi) bhi = si.bw3db;
        }
        if (0.5 / t[i].tf->ts < nyq) nyq = 0.5 / t[i].tf->ts;
    }
    for (int i = 0; i < n; i++) {
        const drl_tf *tf = t[i].tf;
        double fhi = 0.5 / tf->ts, flo = fhi * 1e-5;
        if (bhi > 0) {
            fhi = fmin(100 * bhi, nyq);
            flo = blo / 1000;
        }
        double *x = fig_array(in, st, m), *y = fig_array(in, st, m),
               *ph = fig_array(in, st, m);
        for (int k = 0; k < m; k++) {
            x[k] = flo * pow(fhi / flo, (double)k / (m - 1)) * 0.999;
            y[k] = 20 * log10(drl_tf_mag(tf, x[k]));
            ph[k] = drl_tf_phase(tf, x[k]) * 180 / M_PI;
        }
        drl_plot_unwrap_deg(ph, (size_t)m);
        drl_stepinfo si;
        drl_err e;
        int has3 = !drl_tf_stepinfo(tf, &si, &e) && isfinite(si.bw3db);
        char lab[80];
        if (has3)
            snprintf(lab, sizeof lab, "%s (-3 dB at %.3g Hz)", t[i].label, si.bw3db);
        else
            snprintf(lab, sizeof lab, "%s", t[i].label);
        int j = drl_plot_series_add(p, 0, lab, x, y, (size_t)m, 1);
        p->panel[0].ser[j].colour = i + 1;
        j = drl_plot_series_add(p, 1, "", x, ph, (size_t)m, 1);
        p->panel[1].ser[j].colour = i + 1;
        if (has3) {
            drl_plot_mark_add(p, 0, si.bw3db, 20 * log10(drl_tf_mag(tf, si.bw3db)),
                              i + 1, 0, "-3 dB point");
            drl_plot_mark_add(p, -1, si.bw3db, NAN, i + 1, 0, "");
        }
    }
    snprintf(p->xlabel, sizeof p->xlabel, "frequency (Hz)");
}

/* ------------------------------------------- a model against a log */

static int channel_of(interp *in, const value *rec, const node *st, const char *what)
{
    const value *c = ev_field(rec, "channel");
    if (!c || c->k != V_STR)
        ev_error(in, c ? ev_at(c, st) : st, "plot: '%s' needs channel: \"prot\" "
                 "(a signal in quotes)", what);
    char b[32];
    snprintf(b, sizeof b, "%.*s", c->slen, c->s);
    int col = drl_col_index(b);
    if (col < 1 || col == 9 || col == 10)
        ev_error(in, ev_at(c, st), "plot: no channel '%s' (depth, feed_cmd, feed, "
                 "rpm_cmd, rpm, rop, prot, rn)", b);
    return col;
}

static void compare_plot(interp *in, const node *st, const value *cv, drl_plot *p,
                         int correlation, const value *xv)
{
    const char *what = correlation ? "correlation" : "compare";
    if (cv->k != V_REC)
        ev_error(in, ev_at(cv, st), "plot: '%s' is { model, data, channel }", what);
    int col = channel_of(in, cv, st, what);
    int xc = xv ? col_of_x(in, xv) : -1;
    if (in->dry) return;
    const drl_meas *m;
    float *sim = ms_simulate(in, st, ev_field(cv, "model"), ev_field(cv, "data"),
                             col, &m);
    const float *meas = drl_meas_series(m, col);
    size_t n = m->n;
    double *t = fig_array(in, st, n), *y = fig_array(in, st, n),
           *ys = fig_array(in, st, n), *res = fig_array(in, st, n);
    double mean = 0;
    size_t nf = 0;
    for (size_t i = 0; i < n; i++) {
        t[i] = m->x0 + (double)i * m->dx;
        y[i] = meas[i];
        ys[i] = sim[i];
        res[i] = y[i] - ys[i];
        if (isfinite(res[i])) { mean += res[i]; nf++; }
    }
    free(sim);
    const char *u = drl_col_units[col];
    char yl[128];
    snprintf(yl, sizeof yl, "%s (%s)", drl_col_words[col], u);
    if (!correlation) {
        /* against the log's own index, or the other one when the log has
         * it as a column (a time log's depth); never silently the wrong */
        const double *xs = t;
        if (xc >= 0 && xc != m->by_depth) {
            const float *dcol = xc == 1 ? drl_meas_series(m, 1) : NULL;
            if (!dcol)
                ev_error(in, ev_at(xv, st), "plot: compare: the log %s; it cannot be "
                         "drawn against %s", m->by_depth ? "is indexed by depth and "
                         "has no time" : "is indexed by time and has no depth column",
                         xc ? "depth" : "time");
            double *d = fig_array(in, st, n);
            for (size_t i = 0; i < n; i++) d[i] = dcol[i];
            xs = d;
        }
        int xdepth = xc >= 0 ? xc == 1 : m->by_depth;
        drl_plot_panel_add(p, yl);
        int j = drl_plot_series_add(p, 0, "measured", xs, y, n, 1);
        p->panel[0].ser[j].colour = 1;
        j = drl_plot_series_add(p, 0, "simulated", xs, ys, n, 1);
        p->panel[0].ser[j].colour = 2;
        snprintf(yl, sizeof yl, "residual (%s)", u);
        drl_plot_panel_add(p, yl);
        j = drl_plot_series_add(p, 1, "measured - simulated", xs, res, n, 1);
        p->panel[1].ser[j].colour = 3;
        snprintf(p->xlabel, sizeof p->xlabel, xdepth ? "depth (ft)" : "time (s)");
        return;
    }
    /* the residual's autocorrelation, and its cross-correlation with the
     * log's inputs, over lags up to 5 s (150 of them, evenly spread), with
     * the 99 % band of white noise */
    if (nf < 20) ev_error(in, st, "plot: too few samples for correlations");
    mean /= (double)nf;
    for (size_t i = 0; i < n; i++) res[i] = isfinite(res[i]) ? res[i] - mean : 0;
    size_t K = (size_t)floor(5.0 / m->dx);
    if (K > n / 4) K = n / 4;
    size_t ls = K / 150 ? K / 150 : 1, nl = K / ls;
    K = nl * ls;
    double var = 0;
    for (size_t i = 0; i < n; i++) var += res[i] * res[i];
    double band = 2.5758 / sqrt((double)n);
    double *lag = fig_array(in, st, 2 * nl + 1), *ac = fig_array(in, st, nl + 1);
    for (size_t q = 0; q <= nl; q++) {
        size_t k = q * ls;
        double s = 0;
        for (size_t i = k; i < n; i++) s += res[i] * res[i - k];
        ac[q] = var > 0 ? s / var : 0;
    }
    for (size_t q = 0; q <= 2 * nl; q++)
        lag[q] = ((double)q - (double)nl) * (double)ls * m->dx;
    /* the band as two dashed series, so the legend names it */
    double *bx = fig_array(in, st, 2), *bu = fig_array(in, st, 2),
           *bd = fig_array(in, st, 2);
    bx[0] = -(double)K * m->dx;
    bx[1] = (double)K * m->dx;
    bu[0] = bu[1] = band;
    bd[0] = bd[1] = -band;
    drl_plot_panel_add(p, "residual autocorrelation");
    int s0 = drl_plot_series_add(p, 0, "acf", lag + nl, ac, nl + 1, 1);
    p->panel[0].ser[s0].impulses = 1;
    s0 = drl_plot_series_add(p, 0, "99 % band", bx, bu, 2, 1);
    p->panel[0].ser[s0].dashed = 1;
    s0 = drl_plot_series_add(p, 0, "", bx, bd, 2, 1);
    p->panel[0].ser[s0].dashed = 1;
    static const int inputs[4] = {2, 4, 3, 5}; /* feed_cmd, rpm_cmd, feed, rpm */
    for (int j = 0; j < 4 && p->npanel < 3; j++) {
        const float *u_ = drl_meas_series(m, inputs[j]);
        if (!u_ || inputs[j] == col) continue;
        double um = 0, uv = 0;
        for (size_t i = 0; i < n; i++) um += u_[i];
        um /= (double)n;
        for (size_t i = 0; i < n; i++) uv += (u_[i] - um) * (u_[i] - um);
        double *cc = fig_array(in, st, 2 * nl + 1);
        for (size_t q = 0; q <= 2 * nl; q++) {
            long L = ((long)q - (long)nl) * (long)ls;
            double s = 0;
            for (size_t i = 0; i < n; i++) {
                long jx = (long)i - L;
                if (jx < 0 || jx >= (long)n) continue;
                s += res[i] * (u_[jx] - um);
            }
            cc[q] = var > 0 && uv > 0 ? s / sqrt(var * uv) : 0;
        }
        char pl_[64];
        snprintf(pl_, sizeof pl_, "x-corr. with %s", drl_col_names[inputs[j]]);
        int k = drl_plot_panel_add(p, pl_);
        int sj = drl_plot_series_add(p, k, drl_col_names[inputs[j]], lag, cc, 2 * nl + 1, 1);
        p->panel[k].ser[sj].impulses = 1;
        sj = drl_plot_series_add(p, k, "99 % band", bx, bu, 2, 1);
        p->panel[k].ser[sj].dashed = 1;
        sj = drl_plot_series_add(p, k, "", bx, bd, 2, 1);
        p->panel[k].ser[sj].dashed = 1;
    }
    p->xlo = -(double)K * m->dx;
    p->xhi = (double)K * m->dx;
    snprintf(p->xlabel, sizeof p->xlabel, "lag (s)");
}

static void convergence_plot(interp *in, const node *st, const value *tv, drl_plot *p)
{
    const value *c = tv->k == V_REC ? ev_field(tv, "convergence") : NULL;
    if (!c || c->k != V_LIST)
        ev_error(in, ev_at(tv, st), "plot: 'convergence' takes a tune's result");
    if (in->dry) return;
    if (c->n < 1) ev_error(in, ev_at(tv, st), "plot: the tune has no convergence "
                           "history");
    double *x = fig_array(in, st, (size_t)c->n + 1), *y = fig_array(in, st, (size_t)c->n + 1);
    int n = 0;
    for (int i = 0; i < c->n; i++) {
        x[n] = c->items[i].items[0].x;
        y[n] = c->items[i].items[1].x;
        n++;
    }
    /* the best so far is a staircase: hold each value to the next */
    const value *ev = ev_field(tv, "evals");
    if (ev && ev->k == V_NUM && ev->x > x[n - 1]) {
        x[n] = ev->x;
        y[n] = y[n - 1];
        n++;
    }
    drl_plot_panel_add(p, "best cost");
    p->panel[0].logy = 1;
    int j = drl_plot_series_add(p, 0, "tuned (best so far)", x, y, (size_t)n, 1);
    p->panel[0].ser[j].colour = 1;
    const value *rc = ev_field(tv, "reference_cost");
    if (rc && rc->k == V_NUM && rc->x > 0 && isfinite(rc->x)) {
        drl_plot_hline_add(p, 0, rc->x, DRL_REF_GUIDE, "reference's cost");
    }
    snprintf(p->xlabel, sizeof p->xlabel, "evaluation");
}

/* ------------------------------------------------------- statements */

/* the formats asked for, as a mask of 1 << drl_plot_format */
static int formats_of(interp *in, const node *st, const value *v)
{
    if (!v) return 1 << DRL_PLOT_SVG;
    int n = v->k == V_LIST ? v->n : 1, mask = 0;
    if (n < 1) ev_error(in, ev_at(v, st), "plot: 'format' is an empty list");
    for (int i = 0; i < n; i++) {
        const value *x = v->k == V_LIST ? &v->items[i] : v;
        int f = -1;
        for (int k = DRL_PLOT_SVG; x->k == V_STR && k <= DRL_PLOT_EPS; k++)
            if ((size_t)x->slen == strlen(drl_plot_ext(k)) &&
                !memcmp(x->s, drl_plot_ext(k), (size_t)x->slen))
                f = k;
        if (f < 0)
            ev_error(in, ev_at(x, st), "plot: 'format' is \"svg\", \"png\", \"pdf\" "
                     "or \"eps\", or a list of them");
        mask |= 1 << f;
    }
    return mask;
}

static value fig_value(interp *in, const node *st, const figure *fg, const char *title)
{
    value r = ev_nil();
    r.k = V_REC;
    r.items = ar_alloc(&in->a, 4 * sizeof(value));
    r.keys = ar_alloc(&in->a, 4 * sizeof(char *));
    r.klens = ar_alloc(&in->a, 4 * sizeof(int));
    char *path = ar_strndup(&in->a, fg->path, strlen(fg->path));
    char *t = ar_strndup(&in->a, title, strlen(title));
    if (!r.items || !r.keys || !r.klens || !path || !t) ev_oom(in, st);
    static const char *const k[4] = {"file", "title", "series", "layers"};
    value v[4] = {ev_nil(), ev_nil(), ev_num(fg->nseries, DIM_NONE),
                  ev_num(fg->nbands, DIM_NONE)};
    v[0].k = v[1].k = V_STR;
    v[0].s = path;
    v[0].slen = (int)strlen(path);
    v[1].s = t;
    v[1].slen = (int)strlen(t);
    for (int i = 0; i < 4; i++) {
        r.items[i] = v[i];
        r.items[i].at = st;
        r.keys[i] = k[i];
        r.klens[i] = (int)strlen(k[i]);
    }
    r.n = 4;
    return r;
}

static value plot_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    static const char *const kinds[] = {"y", "step", "bode", "compare",
                                        "correlation", "convergence", "runs",
                                        "loop", "nyquist", "data"};
    int kind = -1;
    for (int i = 0; i < EV_COUNT(kinds); i++)
        if (ev_field(rec, kinds[i])) {
            if (kind >= 0)
                ev_error(in, ev_at(ev_field(rec, kinds[i]), st), "plot %s: give one "
                         "of y, runs, step, bode, compare, correlation, convergence, "
                         "loop, nyquist, data", name);
            kind = i;
        }
    if (kind < 0)
        ev_error(in, st, "plot %s: what to draw: y (signals), step, bode, compare, "
                 "correlation, convergence, loop, nyquist or data (a log by depth)",
                 name);
    if (kind == 6) kind = 0;
    drl_plot *p = ar_alloc(&in->a, sizeof *p);
    if (!p) ev_oom(in, st);
    drl_plot_init(p);
    const value *tv = ev_field(rec, "title");
    if (tv && tv->k != V_STR) ev_error(in, ev_at(tv, st), "plot: 'title' is a string");
    snprintf(p->title, sizeof p->title, "%.*s", tv ? tv->slen : (int)strlen(name),
             tv ? tv->s : name);
    const value *sz = ev_field(rec, "size");
    if (sz) {
        if (sz->k != V_LIST || sz->n != 2 || sz->items[0].k != V_NUM ||
            sz->items[1].k != V_NUM || !(sz->items[0].x >= 100) ||
            !(sz->items[1].x >= 100) || sz->items[0].x > 10000 || sz->items[1].x > 10000)
            ev_error(in, ev_at(sz, st), "plot: 'size' is [width, height] in pixels, "
                     "100 to 10000");
        p->width = (int)sz->items[0].x;
        p->height = (int)sz->items[1].x;
    }
    int fm = formats_of(in, st, ev_field(rec, "format"));
    const value *dv = ev_field(rec, "dpi");
    if (dv) {
        if (dv->k != V_NUM || !dim_eq(dv->d, DIM_NONE) || !(dv->x >= 30) ||
            dv->x > 1200 || dv->x != floor(dv->x))
            ev_error(in, ev_at(dv, st), "plot: 'dpi' is a whole number from 30 to 1200");
        if (!(fm & (1 << DRL_PLOT_PNG)))
            ev_error(in, ev_at(dv, st), "plot: 'dpi' sets a PNG's resolution, and "
                     "no \"png\" is in 'format' (SVG, PDF and EPS are vector)");
        p->dpi = (int)dv->x;
    }
    const value *kyv = ev_field(rec, "key");
    if (kyv) {
        static const char *const kn[4] = {"above", "right", "best", "none"};
        int k = -1;
        for (int i = 0; kyv->k == V_STR && i < 4; i++)
            if ((size_t)kyv->slen == strlen(kn[i]) && !memcmp(kyv->s, kn[i], (size_t)kyv->slen))
                k = i;
        if (k < 0)
            ev_error(in, ev_at(kyv, st), "plot: 'key' is \"above\" (the default), "
                     "\"right\", \"best\" (an inside corner with no data) or \"none\"");
        p->key = (drl_plot_key)k;
    }
    /* what only a plot of signals honours: asked of another, an error,
     * never a figure that silently ignores it */
    static const char *const sig_only[] = {"window", "layers", "strata", "labels",
                                           "limits", "switches"};
    for (int i = 0; kind != 0 && i < 6; i++) {
        const value *o = ev_field(rec, sig_only[i]);
        /* a log by depth has its window, layers and strata */
        if (o && kind == 9 && i < 3) continue;
        if (o)
            ev_error(in, ev_at(o, st), "plot %s: '%s' applies to a plot of signals "
                     "(y, or runs with signals), not to a %s plot", name, sig_only[i],
                     kinds[kind]);
    }
    const value *mo = ev_field(rec, "model");
    if (mo && kind != 9)
        ev_error(in, ev_at(mo, st), "plot %s: 'model' applies to a plot of a data "
                 "log (data: LOG), not to a %s plot (compare takes its own)", name,
                 kinds[kind]);
    const value *so = ev_field(rec, "signals");
    if (so && kind != 0 && kind != 9)
        ev_error(in, ev_at(so, st), "plot %s: 'signals' applies to runs and to a "
                 "data log, not to a %s plot", name, kinds[kind]);
    if (kind == 9 && kyv && p->key != DRL_KEY_ABOVE && p->key != DRL_KEY_NONE)
        ev_error(in, ev_at(kyv, st), "plot %s: a log by depth has its key above "
                 "each track: 'key' is \"above\" or \"none\"", name);
    const value *xo = ev_field(rec, "x");
    if (xo && kind != 0 && kind != 3) {
        static const char *const fixed[] = {"", "time", "frequency", "", "lag",
                                            "evaluation", "", "frequency",
                                            "Re L", "depth, down the page"};
        ev_error(in, ev_at(xo, st), "plot %s: a %s plot is drawn against %s; 'x' "
                 "(time or depth) applies to plots of signals and to compare", name,
                 kinds[kind], fixed[kind]);
    }
    const value *kv = ev_field(rec, kinds[kind]);
    switch (kind) {
    case 0:
        if (signals_plot(in, st, name, rec, p)) return ev_nil();
        break;
    case 1: step_plot(in, st, kv, p); break;
    case 2: bode_plot(in, st, kv, p); break;
    case 3: compare_plot(in, st, kv, p, 0, ev_field(rec, "x")); break;
    case 4: compare_plot(in, st, kv, p, 1, NULL); break;
    case 5: convergence_plot(in, st, kv, p); break;
    case 9: {
        pd_opts o = {ev_field(rec, "window"), NULL, bool_field(in, st, rec, "layers", 1),
                     so};
        const value *sv = ev_field(rec, "strata");
        if (sv)
            o.strata = ev_want_obj(in, ev_at(sv, st), sv, O_STRATA, "plot: 'strata'");
        pd_data(in, st, name, kv, mo, &o, p);
        break;
    }
    default:
        if ((kind == 7 ? plo_bode : plo_nyquist)(in, st, kv, p)) {
            ev_say(in, "plot %s skipped: it draws a run that --only left out", name);
            return ev_nil();
        }
        break;
    }
    figure fg, more;
    memset(&fg, 0, sizeof fg);
    int first = 1;
    for (int f = DRL_PLOT_SVG; !in->dry && f <= DRL_PLOT_EPS; f++)
        if (fm & (1 << f)) {
            render(in, st, name, p, (drl_plot_format)f, first ? &fg : &more, 0);
            first = 0;
        }
    return fig_value(in, st, &fg, p->title);
}

/* ------------------------------------------------------------ report */

#define REPORT_POINTS 1600

static value report_stmt(interp *in, const node *st, const char *name, const value *rec)
{
    const value *rv = ev_field(rec, "runs");
    if (!rv || rv->k != V_LIST || rv->n < 1)
        ev_error(in, rv ? ev_at(rv, st) : st, "report %s: 'runs' is a list of runs",
                 name);
    for (int i = 0; i < rv->n; i++)
        if (rv->items[i].k != V_RUN)
            ev_error(in, ev_at(&rv->items[i], st), "report: 'runs' holds runs");
    const value *tv = ev_field(rec, "title");
    if (tv && tv->k != V_STR) ev_error(in, ev_at(tv, st), "report: 'title' is a string");
    const value *pv = ev_field(rec, "plots");
    if (pv && pv->k != V_LIST)
        ev_error(in, ev_at(pv, st), "report: 'plots' is a list of plots");
    static const int dflt[] = {3, 7, 8, 5, 6}; /* feed, prot, rn, rpm, rop */
    int sig[11], nsig = 5;
    memcpy(sig, dflt, sizeof dflt);
    const value *sv = ev_field(rec, "signals");
    if (sv) {
        if (sv->k != V_LIST || sv->n < 1 || sv->n > 11)
            ev_error(in, ev_at(sv, st), "report: 'signals' is a list of signal names");
        nsig = 0;
        for (int i = 0; i < sv->n; i++)
            sig[nsig++] = signal_named(in, &sv->items[i], st, "report");
    }
    if (in->dry) return ev_nil();
    for (int i = 0; i < rv->n; i++)
        if (left_out(in, rv->items[i].run, "report", name)) return ev_nil();
    char when[40]; /* a bad SOURCE_DATE_EPOCH stops it before any figure */
    int from_env = rp_written(in, st, when);
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.html", out_dir(in), name);
    /* the figures first: each signal against depth, every run overlaid;
     * the depth logs among them (no time) on tracks by depth, together */
    figure figs[12];
    int nfig = 0, rendered = 0, ntime = 0, ndepth = 0;
    const runres *dlogs[8];
    for (int i = 0; i < rv->n; i++) {
        if (!pd_is_depth_log(rv->items[i].run)) ntime++;
        else if (ndepth < 8) dlogs[ndepth++] = rv->items[i].run;
        else ev_error(in, ev_at(&rv->items[i], st), "report %s: at most 8 depth logs",
                      name);
    }
    if (ndepth) {
        drl_plot *p = ar_alloc(&in->a, sizeof *p);
        if (!p) ev_oom(in, st);
        drl_plot_init(p);
        p->max_points = REPORT_POINTS;
        snprintf(p->title, sizeof p->title, "%s by depth", ndepth == 1 ? "the log" : "the logs");
        pd_opts o = {NULL, NULL, 1, NULL};
        char fname[200];
        snprintf(fname, sizeof fname, "%s_by_depth", name);
        pd_runs(in, st, fname, dlogs, ndepth, &o, p);
        render(in, st, fname, p, DRL_PLOT_SVG, &figs[nfig], 1);
        rendered += figs[nfig].rendered;
        nfig++;
    }
    for (int k = 0; ntime && k < nsig; k++) {
        drl_plot *p = ar_alloc(&in->a, sizeof *p);
        if (!p) ev_oom(in, st);
        drl_plot_init(p);
        /* a min and a max for each pixel column of the plotting area (a
         * little under the figure's width): as much as the page can
         * show, at a third of the default's points */
        p->max_points = REPORT_POINTS;
        value ys = ev_nil();
        ys.k = V_LIST;
        ys.items = ar_alloc(&in->a, (size_t)rv->n * sizeof(value));
        if (!ys.items) ev_oom(in, st);
        for (int i = 0; i < rv->n; i++) {
            value s = ev_nil();
            s.k = V_SIGNAL;
            s.run = rv->items[i].run;
            s.col = sig[k];
            s.at = rv->items[i].at;
            ys.items[ys.n++] = s;
        }
        for (int i = 0; i < ys.n; i++)
            if (pd_is_depth_log(ys.items[i].run)) ys.items[i--] = ys.items[--ys.n];
        ys.at = st;
        /* against depth unless the runs stay put (a test in the air) */
        int moves = 0;
        for (int i = 0; i < rv->n; i++) {
            const runres *r = rv->items[i].run;
            if (r->rec.n && r->rec.rows[r->rec.n - 1].depth > r->rec.rows[0].depth + 1e-6)
                moves = 1;
        }
        value x = ev_nil();
        x.k = V_SYM;
        x.s = moves ? "depth" : "time";
        x.slen = (int)strlen(x.s);
        value items[2] = {ys, x};
        const char *keys[2] = {"y", "x"};
        int kl[2] = {1, 1};
        value r2 = ev_nil();
        r2.k = V_REC;
        r2.items = items;
        r2.keys = keys;
        r2.klens = kl;
        r2.n = 2;
        snprintf(p->title, sizeof p->title, "%s against %s", drl_col_names[sig[k]], x.s);
        char fname[200];
        snprintf(fname, sizeof fname, "%s_%s", name, drl_col_names[sig[k]]);
        (void)signals_plot(in, st, fname, &r2, p);
        render(in, st, fname, p, DRL_PLOT_SVG, &figs[nfig], 1);
        rendered += figs[nfig].rendered;
        nfig++;
    }
    /* what can fail comes before the page is opened: an error unwinds */
    const runres **rs = ar_alloc(&in->a, (size_t)rv->n * sizeof *rs);
    if (!rs) ev_oom(in, st);
    for (int i = 0; i < rv->n; i++) rs[i] = rv->items[i].run;
    /* the page in memory, then written at once with its errors checked */
    char *page = NULL;
    size_t plen = 0;
    FILE *h = open_memstream(&page, &plen);
    if (!h) ev_oom(in, st);
    const char *title = tv ? tv->s : name;
    int tl = tv ? tv->slen : (int)strlen(name);
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>", h);
    rp_html_text(h, title, (size_t)tl);
    fputs("</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;"
          "color:#222}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid "
          "#bbb;padding:3px 8px;text-align:right}th{background:#eee}td:first-child,"
          "th:first-child{text-align:left}figure{margin:1.5em 0}svg{max-width:100%;"
          "height:auto}</style>\n</head><body>\n<h1>", h);
    rp_html_text(h, title, (size_t)tl);
    fputs("</h1>\n", h);
    rp_provenance(h, in, when, from_env, rs, rv->n);
    fputs("<h2>Runs</h2>\n<table><tr><th>run</th><th>depth (ft)</th><th>time (s)"
          "</th><th>mode switches</th><th>peak feed (psi)</th><th>peak prot (psi)</th>"
          "<th>peak rn (in/rev)</th><th>peak rop (ft/hr)</th></tr>\n", h);
    for (int i = 0; i < rv->n; i++) {
        const runres *r = rv->items[i].run;
        fputs("<tr><td>", h);
        rp_html_text(h, r->name, (size_t)r->nlen);
        /* what a log does not have is a dash, not "nan"; a depth log's
         * rows are all within its depths, having no time */
        int bd = pd_is_depth_log(r);
        drl_window aw = {bd, -INFINITY, INFINITY};
        double q[7] = {r->depth_end, bd ? NAN : r->t_end, r->switches,
                       drl_q_max(&r->rec, 3, aw), drl_q_max(&r->rec, 7, aw),
                       drl_q_max(&r->rec, 8, aw), drl_q_max(&r->rec, 6, aw)};
        static const char *const qf[7] = {"%.3f", "%.2f", "%.0f", "%.0f", "%.0f",
                                          "%.3f", "%.1f"};
        fputs("</td>", h);
        for (int c = 0; c < 7; c++) {
            fputs("<td>", h);
            if (isfinite(q[c])) fprintf(h, qf[c], q[c]);
            else fputs("&ndash;", h);
            fputs("</td>", h);
        }
        fputs("</tr>\n", h);
    }
    fputs("</table>\n", h);
    /* the layers: each run's mean over the last 40 % of every layer */
    for (int i = 0; i < rv->n; i++) {
        const runres *r = rv->items[i].run;
        const drl_strata *sa = r->strata;
        if (!sa || !r->rec.n) continue;
        fputs("<h3>", h);
        rp_html_text(h, r->name, (size_t)r->nlen);
        fputs(": the tail of each layer (its last 40 %)</h3>\n<table><tr><th>layer</th>"
              "<th>from (ft)</th><th>feed (psi)</th><th>rpm</th><th>prot (psi)</th>"
              "<th>rn (in/rev)</th><th>rop (ft/hr)</th></tr>\n", h);
        double dend = r->rec.rows[r->rec.n - 1].depth;
        for (int l = 0; l < sa->n; l++) {
            double lo = sa->top[l], hi = l + 1 < sa->n ? sa->top[l + 1] : dend;
            if (!(hi > lo) || lo >= dend) continue;
            if (hi > dend) hi = dend;
            drl_window w = {1, lo + 0.6 * (hi - lo), hi};
            fputs("<tr><td>", h);
            rp_html_text(h, sa->rock[l].name, sizeof sa->rock[l].name);
            fprintf(h, "</td><td>%.2f</td><td>%.0f</td><td>%.1f</td><td>%.0f</td><td>%.3f"
                    "</td><td>%.1f</td></tr>\n", lo, drl_q_mean(&r->rec, 3, w),
                    drl_q_mean(&r->rec, 5, w), drl_q_mean(&r->rec, 7, w),
                    drl_q_mean(&r->rec, 8, w), drl_q_mean(&r->rec, 6, w));
        }
        fputs("</table>\n", h);
    }
    fputs("<h2>Settings</h2>\n", h);
    for (int i = 0; i < rv->n; i++) rp_settings(h, rs[i]);
    fputs("<h2>Figures</h2>\n", h);
    if (!rendered) {
        fputs("<p>gnuplot was not found: the figures' scripts are beside this page "
              "(<code>", h);
        rp_html_text(h, name, strlen(name));
        fputs("_*.svg.gp</code>); <code>gnuplot FILE</code> draws each.</p>\n", h);
    }
    int embedded = 0;
    for (int k = 0; k < nfig; k++) {
        if (!figs[k].rendered) continue;
        fputs("<figure>\n", h);
        if (rp_embed(h, figs[k].path) == 0) embedded++;
        fputs("</figure>\n", h);
    }
    for (int i = 0; pv && i < pv->n; i++) {
        const value *pf = ev_field(&pv->items[i], "file");
        if (!pf || pf->k != V_STR) continue;
        char fp[1024];
        snprintf(fp, sizeof fp, "%.*s", pf->slen, pf->s);
        size_t fl = strlen(fp);
        if (fl > 3 && !strcmp(fp + fl - 3, ".gp")) continue;
        fputs("<figure>\n", h);
        if (rp_embed(h, fp) == 0) embedded++;
        const value *pt = ev_field(&pv->items[i], "title");
        if (pt && pt->k == V_STR) {
            fputs("<figcaption>", h);
            rp_html_text(h, pt->s, (size_t)pt->slen);
            fputs("</figcaption>\n", h);
        }
        fputs("</figure>\n", h);
    }
    fputs("<p><small>made by drl</small></p>\n</body></html>\n", h);
    if (ferror(h) | fclose(h)) {
        free(page);
        ev_oom(in, st);
    }
    char what[300];
    snprintf(what, sizeof what, "report %s", name);
    save(in, st, what, path, page, plen);
    ev_say(in, "report %s: %s (%d run%s, %d figure%s inline)", name, path, rv->n,
           rv->n == 1 ? "" : "s", embedded, embedded == 1 ? "" : "s");
    figure fg;
    memset(&fg, 0, sizeof fg);
    snprintf(fg.path, sizeof fg.path, "%s", path);
    fg.rendered = 1;
    fg.nseries = embedded;
    return fig_value(in, st, &fg, title);
}

/* ------------------------------------------------------- builtins */

static value b_runs(interp *in, const node *call, int argc, const value *argv,
                    const char *const *names, const int *nlens)
{
    bi_args a = {in, call, "runs", argc, argv, names, nlens, 0};
    bi_done(&a, "no arguments");
    int n = 0;
    for (runres *r = in->runs; r; r = r->next) n += !r->replaced;
    value l = ev_nil();
    l.k = V_LIST;
    l.items = ar_alloc(&in->a, (size_t)(n + 1) * sizeof(value));
    if (!l.items) ev_oom(in, call);
    l.n = n;
    int i = n;
    for (runres *r = in->runs; r; r = r->next) {
        if (r->replaced) continue;
        value v = ev_nil();
        v.k = V_RUN;
        v.run = r;
        v.at = call;
        l.items[--i] = v;
    }
    return l;
}

static value b_load_log(interp *in, const node *call, int argc,
                        const value *argv, const char *const *names,
                        const int *nlens)
{
    bi_args a = {in, call, "load_log", argc, argv, names, nlens, 0};
    int fi = bi_find(&a, "file", 0);
    if (fi < 0 || argv[fi].k != V_STR)
        ev_error(in, bi_where(&a, fi), "load_log: the first argument is the log's "
                 "file in quotes");
    int si = bi_find(&a, "strata", 1);
    const drl_strata *sa = si >= 0 ? ev_want_obj(in, bi_where(&a, si), &argv[si],
                                                 O_STRATA, "load_log: 'strata'") : NULL;
    bi_done(&a, "file, strata");
    char rel[1024];
    snprintf(rel, sizeof rel, "%.*s", argv[fi].slen, argv[fi].s);
    const char *path = ev_script_path(in, call, rel);
    runres *rr = ar_alloc(&in->a, sizeof *rr);
    if (!rr) ev_oom(in, call);
    /* named after the file: sec7_4.csv is run sec7_4 */
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t bl = strcspn(b, ".");
    char *nm = ar_strndup(&in->a, b, bl);
    rr->name = nm;
    rr->nlen = (int)bl;
    rr->at = call;
    rr->file = ar_strndup(&in->a, path, strlen(path));
    rr->strata = sa;
    rr->next = in->runs;
    in->runs = rr;
    value v = ev_nil();
    v.k = V_RUN;
    v.run = rr;
    if (in->dry) return v;
    /* which of the Core's columns the header has, read as data reads it
     * (BOM, CRLF, quotes); with depth but no t, the log is by depth */
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    drl_meas_header h;
    drl_err e;
    if (drl_meas_read_header(&h, path, &o, &e)) {
        in->status = e.code == DRL_EIO ? DRL_SCRIPT_NOINPUT : DRL_SCRIPT_ERROR;
        ev_error(in, bi_where(&a, fi), "load_log: %s", e.msg);
    }
    unsigned have = 0;
    for (int i = 0; i < h.n; i++) {
        int c = drl_col_index(h.name[i]);
        if (c >= 0) have |= 1u << c;
    }
    int by_depth = !(have & 1) && (have & 2);
    if (!(have & 3)) {
        int line = h.line;
        drl_meas_header_free(&h);
        ev_error(in, bi_where(&a, fi), "load_log: %s:%d: no 't' or 'depth' "
                 "column (a run's log has t, depth, feed, ... in its header)",
                 path, line);
    }
    snprintf(o.index, sizeof o.index, "%s", by_depth ? "depth" : "t");
    o.by_depth = by_depth;
    /* a depth log keeps its wob and torque too (beside the rows, in
     * rr->log) */
    have = 0;
    for (int i = 0; i < h.n; i++) {
        int c = drl_meas_signal_find(h.name[i]);
        if (c >= DRL_NCOLS && !by_depth) c = -1;
        if (c > 0 && !(have & (1u << c)) && !(by_depth && c == 1) &&
            drl_meas_map(&o, h.name[i], c, 1, 0, &e)) {
            drl_meas_header_free(&h);
            ev_error(in, call, "load_log: %s", e.msg);
        }
        if (c >= 0) have |= 1u << c;
    }
    drl_meas_header_free(&h);
    if (o.nch == 0)
        ev_error(in, bi_where(&a, fi), "load_log: %s: no column but the %s "
                 "(a run's log has t, depth, feed, ... in its header)", path,
                 by_depth ? "depth" : "time");
    measres *l = ar_alloc(&in->a, sizeof *l);
    if (!l) ev_oom(in, call);
    l->next = in->logs;
    in->logs = l;
    if (drl_meas_read(&l->m, path, &o, &e)) {
        in->status = e.code == DRL_EIO ? DRL_SCRIPT_NOINPUT : DRL_SCRIPT_ERROR;
        ev_error(in, bi_where(&a, fi), "load_log: %s", e.msg);
    }
    const drl_meas *m = &l->m;
    if (drl_rec_init(&rr->rec, m->n, &e)) ev_error(in, call, "load_log: %s", e.msg);
    for (size_t i = 0; i < m->n; i++) {
        drl_row *row = &rr->rec.rows[i];
        double *d = (double *)row;
        for (int c = 0; c < DRL_NCOLS; c++) d[c] = NAN;
        /* a run by depth: depth on the grid, no time (absent's bit 0) */
        if (by_depth) row->depth = m->x0 + (double)i * m->dx;
        else row->t = m->x0 + (double)i * m->dx;
        for (int k = 0; k < m->nch; k++)
            if (m->signal[k] < DRL_NCOLS)
                *(double *)((char *)row + drl_col_offset[m->signal[k]]) = m->v[k][i];
    }
    if (by_depth) rr->log = m;
    rr->rec.n = m->n;
    rr->absent = ~have & ((1u << DRL_NCOLS) - 1);
    rr->simulated = 1;
    rr->dt_log = m->dx;
    rr->t_end = rr->rec.rows[m->n - 1].t; /* NaN by depth */
    rr->depth_end = (have & 2) ? rr->rec.rows[m->n - 1].depth : NAN;
    if (have & (1u << 9)) {
        for (size_t i = 1; i < m->n; i++)
            rr->switches += rr->rec.rows[i].mode != rr->rec.rows[i - 1].mode;
    }
    return v;
}

static value s_plot(interp *in, const stmt_args *a)
{
    return plot_stmt(in, a->st, a->name, a->rec);
}

static value s_report(interp *in, const stmt_args *a)
{
    return report_stmt(in, a->st, a->name, a->rec);
}

static const builtin pl_builtins[] = {
    {"runs", "runs()", "the script's runs so far, oldest first (for a report)",
     b_runs},
    {"load_log", "load_log(\"file.csv\", strata)",
     "a run's CSV log read back as a run (its columns by the header's names), "
     "to plot or report", b_load_log},
};

/* the statements' fields: checked before any is evaluated, shown by
 * drl help */
#define PLOT_FIELDS(X)                                                       \
    X("y", "a signal or a list", "signals (run.feed) against x; runs overlaid") \
    X("runs", "a list of runs", "with signals: every signal of every run") \
    X("signals", "a list of strings", "the signals named, as [\"feed\", " \
      "\"prot\"]; default feed, prot, rn (a depth log: its MWD tracks)")      \
    X("step", "a tf or an actuator", "its unit step response with its gain; "  \
      "rise and settling marked")                                            \
    X("bode", "a tf or an actuator", "its magnitude (dB) and phase, each "    \
      "model's -3 dB point marked")                                          \
    X("compare", "a record", "{ model, data, channel }: measured against "  \
      "simulated, the residual below")                                       \
    X("correlation", "a record", "{ model, data, channel }: the residual's " \
      "correlations, 99 % band")                                             \
    X("convergence", "a tune", "its best cost against the evaluation")     \
    X("loop", "a margins() row, a list or a run", "Bode magnitude and "     \
      "phase of the open loop L, the crossovers and margins marked (a run: " \
      "its loops in control)")                                               \
    X("nyquist", "a margins() row, a list or a run", "L in the complex "    \
      "plane, the -1 point, the unit circle and the 1/Ms circle")            \
    X("data", "a data log", "the log by depth, as MWD logs are drawn: "    \
      "tracks of ROP (log scale), W or WOB, N, Prot or torque")              \
    X("model", "a model", "with data: its rock laws' ROP and Prot at each " \
      "depth, on the log's W and N")                                         \
    X("x", "time or depth", "the x axis of signals or compare; default time " \
      "(compare: the log's index)")                                          \
    X("window", "a window", "depth a .. b or time a .. b: the rows drawn")  \
    X("layers", "true or false", "against depth, the rock layers shaded; "  \
      "default true")                                                        \
    X("strata", "a strata", "the layers to shade when the run has none (a log)") \
    X("labels", "a list of strings", "the key's name for each series of y, " \
      "in order; default the run or signal names")                           \
    X("limits", "true or false", "the runs' presets as reference lines "    \
      "(RNset, RNmax, PRset, PRmax); default true")                          \
    X("switches", "true or false", "each run's mode switches as dotted lines; " \
      "default true")                                                        \
    X("key", "a string", "\"above\" the panels (default), \"right\", \"best\" " \
      "(an inside corner with no data) or \"none\"")                          \
    X("title", "a string", "the figure's title; default its name")          \
    X("format", "a string or a list", "\"svg\" (default), \"png\", \"pdf\", " \
      "\"eps\", or a list of them")                                           \
    X("size", "a list", "[width, height] at 100 per inch: SVG pixels, PDF "  \
      "and EPS inches/100")                                                  \
    X("dpi", "a number", "a PNG's resolution; default 100 (size in pixels)")
#define REPORT_FIELDS(X)                                                     \
    X("runs", "a list of runs", "the runs reported (runs(): all so far)")   \
    X("title", "a string", "the report's title")                           \
    X("plots", "a list of plots", "figures to include")                    \
    X("signals", "a list of strings", "the signals drawn per run")
static const ev_fdoc plot_fd[] = {PLOT_FIELDS(EV_FDOC)};
static const ev_fdoc report_fd[] = {REPORT_FIELDS(EV_FDOC)};

static const stmt_def pl_stmts[] = {
    {"plot", NULL, 0, s_plot,
     "plot NAME { y or runs and signals or step, bode, compare, correlation, "
     "convergence, loop, nyquist, data; x, window, ... }",
     "draws a figure through gnuplot into --out DIR as NAME.svg, .png, .pdf "
     "or .eps"
     PLOT_FIELDS(EV_FTEXT), plot_fd, EV_COUNT(plot_fd)},
    {"report", NULL, 0, s_report, "report NAME { runs, title, plots, signals }",
     "writes an HTML report of runs and figures into --out DIR"
     REPORT_FIELDS(EV_FTEXT), report_fd, EV_COUNT(report_fd)},
};

const ev_lib pl_lib = {pl_builtins, EV_COUNT(pl_builtins),
                       pl_stmts, EV_COUNT(pl_stmts)};
