/* figure.c - a figure as one gnuplot script with its data inline */
#include <math.h>
#include <string.h>

#include "plot/drl_plot.h"

void drl_plot_init(drl_plot *p)
{
    memset(p, 0, sizeof *p);
    p->xlo = p->xhi = NAN;
}

int drl_plot_panel_add(drl_plot *p, const char *ylabel)
{
    if (p->npanel >= DRL_PLOT_MAXPANEL) return -1;
    drl_plot_panel *q = &p->panel[p->npanel];
    memset(q, 0, sizeof *q);
    snprintf(q->ylabel, sizeof q->ylabel, "%s", ylabel ? ylabel : "");
    return p->npanel++;
}

int drl_plot_series_add(drl_plot *p, int panel, const char *label,
                        const double *x, const double *y, size_t n,
                        size_t stride)
{
    if (panel < 0 || panel >= p->npanel) return -1;
    drl_plot_panel *q = &p->panel[panel];
    if (q->nser >= DRL_PLOT_MAXSER) return -1;
    drl_plot_series *s = &q->ser[q->nser];
    memset(s, 0, sizeof *s);
    snprintf(s->label, sizeof s->label, "%s", label ? label : "");
    s->x = x;
    s->y = y;
    s->n = n;
    s->stride = stride ? stride : 1;
    return q->nser++;
}

/* the length of the UTF-8 character at s that XML takes (0: none) */
static int utf8_len(const unsigned char *s)
{
    unsigned char c = s[0];
    if (c < 0x80) return 1;
    int n = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3
            : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    for (int i = 1; i < n; i++)
        if ((s[i] & 0xc0) != 0x80) return 0;
    /* no overlong forms, surrogates, code points past U+10FFFF, nor the
     * non-characters U+FFFE and U+FFFF */
    if ((c == 0xe0 && s[1] < 0xa0) || (c == 0xed && s[1] > 0x9f) ||
        (c == 0xf0 && s[1] < 0x90) || (c == 0xf4 && s[1] > 0x8f) ||
        (c == 0xef && s[1] == 0xbf && s[2] >= 0xbe))
        return 0;
    return n;
}

/* The one way text reaches gnuplot.  Single quotes, because gnuplot runs
 * a backquoted command inside double quotes and expands '\' escapes
 * there; in single quotes it takes everything literally but a doubled
 * quote.  A backquote is still never written (a look-alike instead), so
 * no later quoting slip can run a command; control characters would end
 * the line or the SVG, and so would bytes that are not UTF-8. */
size_t drl_plot_quote(FILE *f, const char *s)
{
    size_t changed = 0;
    if (f) fputc('\'', f);
    for (const unsigned char *c = (const unsigned char *)s; *c;) {
        int n = utf8_len(c);
        const char *rep = NULL;
        if (*c == '`') rep = "\xe2\x80\x98"; /* U+2018 */
        else if (*c < 0x20 || *c == 0x7f) rep = " ";
        else if (!n) rep = "?";
        if (rep) {
            changed++;
            if (f) fputs(rep, f);
            c++;
            continue;
        }
        if (f) {
            if (*c == '\'') fputc('\'', f);
            fwrite(c, 1, (size_t)n, f);
        }
        c += n;
    }
    if (f) fputc('\'', f);
    return changed;
}

static void point(FILE *f, double x, double y)
{
    if (isfinite(y)) fprintf(f, "%.9g %.9g\n", x, y);
    else fprintf(f, "%.9g NaN\n", x);
}

/* the data block of a series, thinned to about max points by buckets
 * that keep their smallest and largest value, in x order */
static void datablock(FILE *f, const drl_plot_series *s, int id, size_t max)
{
    fprintf(f, "$d%d << EOD\n", id);
    size_t n = s->n, st = s->stride;
    if (n <= max) {
        for (size_t i = 0; i < n; i++)
            if (isfinite(s->x[i * st])) point(f, s->x[i * st], s->y[i * st]);
    } else {
        size_t b = (n + max / 2 - 1) / (max / 2);
        for (size_t i0 = 0; i0 < n; i0 += b) {
            size_t i1 = i0 + b < n ? i0 + b : n, lo = i0, hi = i0;
            for (size_t i = i0; i < i1; i++) {
                double y = s->y[i * st];
                if (!isfinite(y)) continue;
                if (!isfinite(s->y[lo * st]) || y < s->y[lo * st]) lo = i;
                if (!isfinite(s->y[hi * st]) || y > s->y[hi * st]) hi = i;
            }
            size_t a = lo < hi ? lo : hi, c = lo < hi ? hi : lo;
            if (isfinite(s->x[a * st])) point(f, s->x[a * st], s->y[a * st]);
            if (c != a && isfinite(s->x[c * st])) point(f, s->x[c * st], s->y[c * st]);
        }
    }
    fputs("EOD\n", f);
}

/* pale fills for the bands, the same one for the same label */
static const char *band_fill(const char *label)
{
    static const char *const fill[] = {"#dbe9f6", "#f6e6d0", "#dcefdc",
                                       "#efdcef", "#f3f1cf", "#e2e2e2"};
    unsigned h = 5381;
    for (const char *c = label; *c; c++) h = h * 33u + (unsigned char)*c;
    return fill[h % 6];
}

drl_status drl_plot_script(const drl_plot *p, drl_plot_format fmt,
                           const char *out, FILE *f, drl_err *err)
{
    if (out && drl_plot_quote(NULL, out))
        return drl_err_set(err, DRL_EINVAL, "plot: the path '%s' has a character "
                           "a gnuplot script cannot hold as it is (a backquote, "
                           "a control character or a byte that is not UTF-8)", out);
    if (p->npanel < 1)
        return drl_err_set(err, DRL_EINVAL, "plot: nothing to draw");
    double xmin = INFINITY, xmax = -INFINITY;
    for (int k = 0; k < p->npanel; k++) {
        const drl_plot_panel *q = &p->panel[k];
        if (q->nser < 1)
            return drl_err_set(err, DRL_EINVAL, "plot: the panel '%s' has no "
                               "series", q->ylabel);
        for (int j = 0; j < q->nser; j++) {
            const drl_plot_series *s = &q->ser[j];
            int any = 0;
            for (size_t i = 0; i < s->n; i++) {
                double x = s->x[i * s->stride], y = s->y[i * s->stride];
                if (!isfinite(x) || !isfinite(y)) continue;
                if ((p->logx && x <= 0) || (q->logy && y <= 0))
                    return drl_err_set(err, DRL_EINVAL, "plot: '%s' has values "
                                       "at or below zero on a log axis", s->label);
                any = 1;
                if (x < xmin) xmin = x;
                if (x > xmax) xmax = x;
            }
            if (!any)
                return drl_err_set(err, DRL_EINVAL, "plot: '%s' has no finite "
                                   "point to draw", s->label);
        }
    }
    if (isfinite(p->xlo)) xmin = p->xlo;
    if (isfinite(p->xhi)) xmax = p->xhi;
    if (!(xmax > xmin)) xmax = xmin + 1;
    int w = p->width > 0 ? p->width : 900;
    int h = p->height > 0 ? p->height : 120 + 260 * p->npanel;
    fprintf(f, "# drl figure: ");
    drl_plot_quote(f, p->title);
    fputs("\n# render: gnuplot THIS_FILE (the data is inline)\n", f);
    if (fmt == DRL_PLOT_SVG)
        fprintf(f, "set terminal svg size %d,%d dynamic noenhanced font "
                "\"Sans,12\" background rgb \"white\"\n", w, h);
    else
        fprintf(f, "set terminal pngcairo size %d,%d noenhanced font "
                "\"Sans,10\" background rgb \"white\"\n", w, h);
    fputs("set encoding utf8\n", f);
    if (out) {
        fputs("set output ", f);
        drl_plot_quote(f, out);
        fputc('\n', f);
    }
    size_t max = p->max_points ? p->max_points : 4000;
    if (max < 4) max = 4;
    int id = 0;
    for (int k = 0; k < p->npanel; k++)
        for (int j = 0; j < p->panel[k].nser; j++)
            datablock(f, &p->panel[k].ser[j], ++id, max);
    fprintf(f, "set xrange [%.9g:%.9g]\n", xmin, xmax);
    if (p->logx) fputs("set logscale x\n", f);
    static const char *const key[3] = {"top right", "bottom right", "bottom left"};
    fprintf(f, "set grid xtics ytics mxtics lc rgb \"#c8c8c8\"\n"
            "set key %s opaque box lc rgb \"#a0a0a0\"\n"
            "set lmargin 12\nset rmargin 4\n", key[p->key >= 0 && p->key < 3 ? p->key : 0]);
    if (p->npanel > 1) {
        fprintf(f, "set multiplot layout %d,1 title ", p->npanel);
        drl_plot_quote(f, p->title);
        fputs(" font \",14\"\n", f);
    } else {
        fputs("set title ", f);
        drl_plot_quote(f, p->title);
        fputs(" font \",14\"\n", f);
    }
    static const char *const colour[] = {"#1f5fa8", "#c0392b", "#2e8b3a",
                                         "#8e44ad", "#d07a00", "#17808a",
                                         "#555555", "#b8860b"};
    id = 0;
    for (int k = 0; k < p->npanel; k++) {
        const drl_plot_panel *q = &p->panel[k];
        fputs("unset object\nunset label\nunset arrow\n", f);
        fputs(q->logy ? "set logscale y\n" : "unset logscale y\n", f);
        /* a flat signal gets a range around it, not gnuplot's guess */
        double ylo = INFINITY, yhi = -INFINITY;
        for (int j = 0; j < q->nser; j++)
            for (size_t i = 0; i < q->ser[j].n; i++) {
                double y = q->ser[j].y[i * q->ser[j].stride];
                if (isfinite(y) && y < ylo) ylo = y;
                if (isfinite(y) && y > yhi) yhi = y;
            }
        if (yhi - ylo <= 1e-6 * (fabs(yhi) + 1) && !q->logy) {
            double m = fabs(yhi) > 1 ? 0.05 * fabs(yhi) : 1;
            fprintf(f, "set yrange [%.9g:%.9g]\n", ylo - m, yhi + m);
        } else {
            fputs("set autoscale y\n", f);
        }
        fputs("set ylabel ", f);
        drl_plot_quote(f, q->ylabel);
        fputc('\n', f);
        if (k == p->npanel - 1) {
            fputs("set xlabel ", f);
            drl_plot_quote(f, p->xlabel);
            fputc('\n', f);
        } else {
            fputs("unset xlabel\n", f);
        }
        for (int b = 0; b < p->nband; b++) {
            double lo = p->band[b].lo > xmin ? p->band[b].lo : xmin;
            double hi = p->band[b].hi < xmax ? p->band[b].hi : xmax;
            if (!(hi > lo)) continue;
            fprintf(f, "set object %d rect from %.9g, graph 0 to %.9g, graph 1 "
                    "behind fc rgb \"%s\" fs solid 1.0 noborder\n", b + 1, lo, hi,
                    band_fill(p->band[b].label));
            if (k == 0) {
                fprintf(f, "set label %d ", b + 1);
                drl_plot_quote(f, p->band[b].label);
                fprintf(f, " at %.9g, graph 0.04 center font \",9\" tc rgb "
                        "\"#404040\" front\n", 0.5 * (lo + hi));
            }
        }
        int na = 0;
        for (int m = 0; m < p->nmark; m++) {
            if (p->mark[m].panel != k) continue;
            fprintf(f, "set arrow %d from %.9g, graph 0 to %.9g, graph 1 nohead "
                    "dt 2 lw 1.2 lc rgb \"#303030\" front\n", ++na, p->mark[m].x,
                    p->mark[m].x);
            fprintf(f, "set label %d ", p->nband + 1 + m);
            drl_plot_quote(f, p->mark[m].label);
            fprintf(f, " at %.9g, graph %.2f left offset 0.6,0 font \",10\" front\n",
                    p->mark[m].x, 0.92 - 0.08 * (m % 4));
        }
        for (int l = 0; l < q->nhline; l++) {
            fprintf(f, "set arrow %d from graph 0, first %.9g to graph 1, first "
                    "%.9g nohead dt 3 lw 1.2 lc rgb \"#7f7f7f\" front\n", ++na,
                    q->hline[l].y, q->hline[l].y);
            if (q->hline[l].label[0]) {
                fprintf(f, "set label %d ", p->nband + p->nmark + 1 + l);
                drl_plot_quote(f, q->hline[l].label);
                fprintf(f, " at graph 0.01, first %.9g left offset 0,0.5 font "
                        "\",9\" tc rgb \"#606060\" front\n", q->hline[l].y);
            }
        }
        fputs("plot ", f);
        for (int j = 0; j < q->nser; j++) {
            const drl_plot_series *s = &q->ser[j];
            /* dashed series are guides (bands, limits): grey */
            const char *c = s->dashed ? "#7f7f7f" : colour[j % 8];
            fprintf(f, "%s$d%d using 1:2 with %s lw %s lc rgb \"%s\"%s title ",
                    j ? ", \\\n     " : "", ++id, s->impulses ? "impulses" : "lines",
                    s->impulses ? "2" : "1.6", c, s->dashed ? " dt 2" : "");
            drl_plot_quote(f, s->label);
        }
        fputc('\n', f);
    }
    if (p->npanel > 1) fputs("unset multiplot\n", f);
    fputs("set output\n", f);
    if (ferror(f))
        return drl_err_set(err, DRL_EIO, "plot: cannot write the gnuplot script");
    return DRL_OK;
}
