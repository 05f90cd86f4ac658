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

int drl_plot_hline_add(drl_plot *p, int panel, double y, drl_plot_ref kind,
                       const char *label)
{
    if (panel < 0 || panel >= p->npanel) return -1;
    drl_plot_panel *q = &p->panel[panel];
    if (q->nhline >= DRL_PLOT_MAXHLINE) return -1;
    q->hline[q->nhline].y = y;
    q->hline[q->nhline].kind = kind;
    snprintf(q->hline[q->nhline].label, sizeof q->hline[0].label, "%s",
             label ? label : "");
    return q->nhline++;
}

int drl_plot_mark_add(drl_plot *p, int panel, double x, double y, int colour,
                      int shape, const char *label)
{
    if (p->nmark >= DRL_PLOT_MAXMARK) return -1;
    p->mark[p->nmark].x = x;
    p->mark[p->nmark].y = y;
    p->mark[p->nmark].panel = panel;
    p->mark[p->nmark].colour = colour;
    p->mark[p->nmark].shape = shape;
    snprintf(p->mark[p->nmark].label, sizeof p->mark[0].label, "%s",
             label ? label : "");
    return p->nmark++;
}

void drl_plot_unwrap_deg(double *deg, size_t n)
{
    double turn = 0;
    for (size_t k = 1; k < n; k++) {
        double a = deg[k] + turn;
        if (a - deg[k - 1] > 180) turn -= 360, a -= 360;
        if (a - deg[k - 1] < -180) turn += 360, a += 360;
        deg[k] = a;
    }
}

const char *drl_plot_ext(drl_plot_format fmt)
{
    static const char *const ext[] = {"svg", "png", "pdf", "eps"};
    return fmt >= DRL_PLOT_SVG && fmt <= DRL_PLOT_EPS ? ext[fmt] : "svg";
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


/* the series' colours, and the rock layers' pale fills */
static const char *const colour[8] = {"#1f5fa8", "#c0392b", "#2e8b3a", "#8e44ad",
                                      "#d07a00", "#17808a", "#555555", "#b8860b"};
#define NFILL 8
static const char *const fill[NFILL] = {"#dbe9f6", "#f6e2c8", "#d6ecd2", "#eadcf0",
                                        "#f2efc4", "#e0e0e0", "#cfeceb", "#f4d6d6"};

static const char *series_colour(const drl_plot_series *s, int j)
{
    if (s->dashed) return "#7f7f7f";
    return colour[(s->colour > 0 ? s->colour - 1 : j) % 8];
}

static const char *mark_colour(int c) { return c > 0 ? colour[(c - 1) % 8] : "#303030"; }

/* Each rock one fill within the figure, and no two neighbours alike: the
 * rocks coloured in the order they first appear, each avoiding the fills
 * of every rock it touches anywhere in the column (the least used of the
 * rest, so the palette spreads).  Only a rock with eight or more distinct
 * neighbours can meet its like; the boundary lines still part them. */
static void band_fills(const drl_plot *p, int *fi)
{
    int rock[DRL_PLOT_MAXBAND], nrock = 0, cof[DRL_PLOT_MAXBAND];
    for (int b = 0; b < p->nband; b++) {
        int r = 0;
        while (r < nrock && strcmp(p->band[rock[r]].label, p->band[b].label)) r++;
        if (r == nrock) rock[nrock++] = b;
        cof[b] = r;
    }
    int rf[DRL_PLOT_MAXBAND], used[NFILL] = {0};
    for (int r = 0; r < nrock; r++) {
        int bad[NFILL] = {0};
        for (int b = 0; b < p->nband; b++) {
            if (cof[b] != r) continue;
            if (b > 0 && cof[b - 1] < r) bad[rf[cof[b - 1]]]++;
            if (b + 1 < p->nband && cof[b + 1] < r) bad[rf[cof[b + 1]]]++;
        }
        int best = 0;
        for (int c = 1; c < NFILL; c++)
            if (bad[c] < bad[best] || (bad[c] == bad[best] && used[c] < used[best]))
                best = c;
        rf[r] = best;
        used[best]++;
    }
    for (int b = 0; b < p->nband; b++) fi[b] = rf[cof[b]];
}

/* text widths, estimated (Sans at the figure's sizes, about 7 units a
 * character on the 100-per-inch grid), for the key's columns and the
 * layer names' room */
#define CHAR_W 7.5
/* a key row's height, and the band of rows above a panel */
#define KEY_ROW 19.0
static double key_band(int rows) { return rows * KEY_ROW + 6; }
static double text_w(const char *s)
{
    double n = 0;
    for (const unsigned char *c = (const unsigned char *)s; *c; c++)
        n += (*c & 0xc0) != 0x80; /* a character, not a byte */
    return n * CHAR_W;
}

/* a panel's key entries: its titled series, its reference lines, and the
 * marks' labels, each label once */
typedef struct {
    int n;
    double wmax;
} keysize;

/* a mark on panel k, inside the x range (gnuplot does not clip an
 * arrow, and a key entry for a mark not drawn would mislead) */
static int mark_on(const drl_plot *p, int m, int k, const double *xr)
{
    double x = p->mark[m].x;
    return (p->mark[m].panel == k || p->mark[m].panel == -1) && isfinite(x) &&
           x >= xr[0] && x <= xr[1];
}

/* the first mark on panel k with mark m's label (its one key entry) */
static int mark_first(const drl_plot *p, int m, int k, const double *xr)
{
    for (int i = 0; i < m; i++)
        if (mark_on(p, i, k, xr) && !strcmp(p->mark[i].label, p->mark[m].label) &&
            isnan(p->mark[i].y) == isnan(p->mark[m].y) &&
            (isnan(p->mark[m].y) ? p->mark[i].colour == p->mark[m].colour
                                 : p->mark[i].shape == p->mark[m].shape))
            return 0;
    return 1;
}

static keysize key_size(const drl_plot *p, int k, const double *xr)
{
    keysize z = {0, 0};
    const drl_plot_panel *q = &p->panel[k];
    for (int j = 0; j < q->nser; j++)
        if (q->ser[j].label[0]) {
            z.n++;
            if (text_w(q->ser[j].label) > z.wmax) z.wmax = text_w(q->ser[j].label);
        }
    for (int l = 0; l < q->nhline; l++)
        if (q->hline[l].label[0]) {
            z.n++;
            if (text_w(q->hline[l].label) > z.wmax) z.wmax = text_w(q->hline[l].label);
        }
    for (int m = 0; m < p->nmark; m++)
        if (mark_on(p, m, k, xr) && p->mark[m].label[0] && mark_first(p, m, k, xr)) {
            z.n++;
            if (text_w(p->mark[m].label) > z.wmax) z.wmax = text_w(p->mark[m].label);
        }
    /* gnuplot sizes the key's columns more generously than the text
     * itself: a character and a bit, the sample line and the gaps (found
     * by drawing keys of 1 to 6 entries at 60 to 300 dpi) */
    z.wmax = z.wmax * 8 / CHAR_W + 6 * 8;
    return z;
}

/* the y extent of a panel's data and reference lines */
static void y_extent(const drl_plot_panel *q, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int j = 0; j < q->nser; j++)
        for (size_t i = 0; i < q->ser[j].n; i++) {
            double y = q->ser[j].y[i * q->ser[j].stride];
            if (isfinite(y) && y < *lo) *lo = y;
            if (isfinite(y) && y > *hi) *hi = y;
        }
    for (int l = 0; l < q->nhline; l++) {
        double y = q->hline[l].y;
        if (!isfinite(y) || (q->logy && y <= 0)) continue;
        if (y < *lo) *lo = y;
        if (y > *hi) *hi = y;
    }
}

/* DRL_KEY_BEST: the inside corner (0 top right, 1 top left, 2 bottom
 * right, 3 bottom left) whose key box, a fifth larger than estimated,
 * holds no point of the panel; -1 when each holds one */
static int empty_corner(const drl_plot *p, int k, double xmin, double xmax,
                        double fw, double fh)
{
    const drl_plot_panel *q = &p->panel[k];
    double ylo, yhi;
    y_extent(q, &ylo, &yhi);
    if (q->logy) {
        ylo = log(ylo);
        yhi = log(yhi);
    }
    double x0 = p->logx ? log(xmin) : xmin, x1 = p->logx ? log(xmax) : xmax;
    if (!(yhi > ylo) || !(x1 > x0)) return -1;
    fw *= 1.2;
    fh *= 1.2;
    int hit[4] = {0, 0, 0, 0};
    for (int j = 0; j < q->nser; j++) {
        const drl_plot_series *s = &q->ser[j];
        for (size_t i = 0; i < s->n; i++) {
            double x = s->x[i * s->stride], y = s->y[i * s->stride];
            if (!isfinite(x) || !isfinite(y)) continue;
            if (p->logx) x = log(x);
            if (q->logy) y = log(y);
            double u = (x - x0) / (x1 - x0), v = (y - ylo) / (yhi - ylo);
            if (u < 0 || u > 1) continue;
            int right = u >= 1 - fw, left = u <= fw, top = v >= 1 - fh, bot = v <= fh;
            /* impulses fill down to zero: a bar covers the bottom too */
            if (s->impulses) bot = 1;
            hit[0] |= right && top;
            hit[1] |= left && top;
            hit[2] |= right && bot;
            hit[3] |= left && bot;
        }
    }
    for (int c = 0; c < 4; c++)
        if (!hit[c]) return c;
    return -1;
}

/* where each layer's name goes in the strip above the first panel: row
 * 0 or 1 (staggered when neighbours would touch), the text cut to fit
 * with an ellipsis, or -1 (no room even for three characters) */
typedef struct {
    int row;
    double x;          /* data x of its centre */
    char text[48];
} bandname;

static double to_px(const drl_plot *p, double x, double xmin, double xmax, double l,
                    double pw)
{
    if (p->logx) return l + (log(x) - log(xmin)) / (log(xmax) - log(xmin)) * pw;
    return l + (x - xmin) / (xmax - xmin) * pw;
}

static int band_names(const drl_plot *p, const double *lo, const double *hi, double xmin,
                      double xmax, double l, double pw, bandname *bn)
{
    double end[2] = {-INFINITY, -INFINITY};
    int rows = 0;
    for (int b = 0; b < p->nband; b++) {
        bn[b].row = -1;
        if (!(hi[b] > lo[b])) continue;
        double a = to_px(p, lo[b], xmin, xmax, l, pw), z = to_px(p, hi[b], xmin, xmax, l, pw);
        double c = 0.5 * (a + z);
        snprintf(bn[b].text, sizeof bn[b].text, "%s", p->band[b].label);
        bn[b].x = 0.5 * (lo[b] + hi[b]);
        double w = text_w(bn[b].text);
        for (int r = 0; r < 2 && bn[b].row < 0; r++)
            if (c - w / 2 >= end[r] + 2 * CHAR_W && c - w / 2 >= l - 2 * CHAR_W &&
                c + w / 2 <= l + pw + 2 * CHAR_W)
                bn[b].row = r;
        if (bn[b].row < 0) {
            /* cut to the band's own width on row 0 */
            int fit = (int)((z - a) / CHAR_W) - 1;
            if (fit < 3 || c - fit * CHAR_W / 2 < end[0] + 2 * CHAR_W) continue;
            int bytes = 0, chars = 0;
            const char *t = p->band[b].label;
            while (t[bytes] && chars < fit - 1) {
                bytes++;
                while ((t[bytes] & 0xc0) == 0x80) bytes++;
                chars++;
            }
            snprintf(bn[b].text, sizeof bn[b].text, "%.*s\xe2\x80\xa6", bytes, t);
            w = text_w(bn[b].text);
            bn[b].row = 0;
        }
        end[bn[b].row] = c + w / 2;
        if (bn[b].row + 1 > rows) rows = bn[b].row + 1;
    }
    return rows;
}

static double key_layout(const drl_plot *p, const keysize *ks, double PH, double PW,
                         double xmin, double xmax, int *kpos, int *krows, int *kcols)
{
    double keys = 0;
    for (int k = 0; k < p->npanel; k++) {
        kpos[k] = -1;
        krows[k] = kcols[k] = 0;
        if (ks[k].n == 0 || p->key == DRL_KEY_NONE || p->key == DRL_KEY_RIGHT) continue;
        if (p->key == DRL_KEY_BEST)
            kpos[k] = empty_corner(p, k, xmin, xmax, ks[k].wmax / PW,
                                   (ks[k].n * KEY_ROW + 10) / PH);
        if (kpos[k] >= 0) continue;
        kcols[k] = (int)(PW / ks[k].wmax);
        if (kcols[k] < 1) kcols[k] = 1;
        if (kcols[k] > ks[k].n) kcols[k] = ks[k].n;
        krows[k] = (ks[k].n + kcols[k] - 1) / kcols[k];
        keys += key_band(krows[k]);
    }
    return keys;
}

static const int pt_of[3] = {7, 5, 9}; /* circle, square, triangle */

/* the script's first lines: the comment, the terminal at the figure's
 * size, the output */
static void head(FILE *f, const drl_plot *p, drl_plot_format fmt, const char *out,
                 double W, double H)
{
    fprintf(f, "# drl figure: ");
    drl_plot_quote(f, p->title);
    fputs("\n# render: gnuplot THIS_FILE (the data is inline)\n", f);
    /* One look in every format: the SVG's 12-pixel Sans on its 900
     * pixels is the measure, so every text (",14" titles, ",10" layer
     * names) keeps its size against the figure.  The cairo terminals
     * draw a point as 4/3 of one and PNG's at 100 dpi as 5/6 of the
     * SVG's pixel; PDF and EPS are 100 units to the inch. */
    int dpi = p->dpi > 0 ? p->dpi : 100;
    switch (fmt) {
    case DRL_PLOT_PNG:
        fprintf(f, "set terminal pngcairo size %d,%d noenhanced font \"Sans,12\" "
                "fontscale %.4g linewidth %.4g background rgb \"white\"\n",
                (int)lround(W * dpi / 100), (int)lround(H * dpi / 100),
                dpi / 120.0, dpi / 100.0);
        break;
    case DRL_PLOT_PDF:
    case DRL_PLOT_EPS:
        fprintf(f, "set terminal %s size %.2fin,%.2fin noenhanced font \"Sans,12\" "
                "fontscale 0.54 background rgb \"white\"\n", fmt == DRL_PLOT_PDF
                ? "pdfcairo" : "epscairo", W / 100, H / 100);
        break;
    default:
        fprintf(f, "set terminal svg size %d,%d dynamic noenhanced font \"Sans,12\" "
                "background rgb \"white\"\n", (int)lround(W), (int)lround(H));
    }
    fputs("set encoding utf8\n", f);
    if (out) {
        fputs("set output ", f);
        drl_plot_quote(f, out);
        fputc('\n', f);
    }
}

/* every series' data block, in panel order ($d1, $d2, ...) */
static void blocks(FILE *f, const drl_plot *p, drl_plot_format fmt)
{
    /* a min/max pair for each of about 1000 columns on a screen, twice
     * that for print */
    size_t max = p->max_points ? p->max_points
               : fmt == DRL_PLOT_PDF || fmt == DRL_PLOT_EPS ? 4000 : 2000;
    if (max < 4) max = 4;
    int id = 0;
    for (int k = 0; k < p->npanel; k++)
        for (int j = 0; j < p->panel[k].nser; j++)
            datablock(f, &p->panel[k].ser[j], ++id, max);
}

/* A log by depth (p->tracks): the panels side by side, depth down the
 * page.  The layout on the 100-per-inch grid: across, the depth axis's
 * tics and name, the tracks with a gap between them, the layer names'
 * column; down, the title, the keys (one entry a row, above each
 * track), each track's scale and name, the plots. */
static drl_status tracks_script(const drl_plot *p, drl_plot_format fmt, const char *out,
                                FILE *f, double dmin, double dmax, drl_err *err)
{
    if (p->nmark)
        return drl_err_set(err, DRL_EINVAL, "plot: a figure by depth tracks takes "
                           "no marks");
    for (int k = 0; k < p->npanel; k++)
        if (p->panel[k].nhline)
            return drl_err_set(err, DRL_EINVAL, "plot: a figure by depth tracks "
                               "takes no reference lines");
    const int n = p->npanel;
    double W = p->width > 0 ? p->width : 900, L = 88, G = 40, R = 24;
    /* the layer names' column: as wide as the longest, at most 22
     * characters (longer ones are cut) */
    double namew = 0;
    for (int b = 0; b < p->nband; b++)
        if (text_w(p->band[b].label) > namew) namew = text_w(p->band[b].label);
    if (namew > 22 * CHAR_W) namew = 22 * CHAR_W;
    if (p->nband) R = 20 + namew;
    double TW = (W - L - R - G * (n - 1)) / n;
    if (TW < 40) TW = 40;
    const double TITLE = p->title[0] ? 44 : 14, HEAD = 48, BOT = 20;
    int krows = 0;
    for (int k = 0; p->key != DRL_KEY_NONE && k < n; k++) {
        int e = 0;
        for (int j = 0; j < p->panel[k].nser; j++) e += p->panel[k].ser[j].label[0] != 0;
        if (e > krows) krows = e;
    }
    double KEYS = krows ? key_band(krows) : 0;
    double H = p->height > 0 ? p->height : 1000;
    double PH = H - TITLE - KEYS - HEAD - BOT;
    if (PH < 100) {
        PH = 100;
        H = TITLE + KEYS + HEAD + BOT + PH;
    }
    head(f, p, fmt, out, W, H);
    blocks(f, p, fmt);
    double top = TITLE + KEYS + HEAD, bot = top + PH;
    /* depth grows down the page: the range reversed */
    fprintf(f, "set yrange [%.9g:%.9g]\n", dmax, dmin);
    fputs("set xrange [0:1]\nunset xtics\nset x2tics nomirror\n"
          "set grid x2tics ytics lc rgb \"#c8c8c8\"\n", f);
    if (n > 1) fputs("set multiplot\n", f);
    fputs("unset title\nset label 999 ", f);
    drl_plot_quote(f, p->title);
    fprintf(f, " at screen 0.5, screen %.5f center font \",14\" front\n", 1 - 26 / H);
    int fi[DRL_PLOT_MAXBAND];
    band_fills(p, fi);
    double blo[DRL_PLOT_MAXBAND], bhi[DRL_PLOT_MAXBAND];
    for (int b = 0; b < p->nband; b++) {
        blo[b] = p->band[b].lo > dmin ? p->band[b].lo : dmin;
        bhi[b] = p->band[b].hi < dmax ? p->band[b].hi : dmax;
    }
    int id = 0;
    for (int k = 0; k < n; k++) {
        const drl_plot_panel *q = &p->panel[k];
        double l = L + k * (TW + G);
        fputs("unset object\nunset arrow\n", f);
        if (k > 0) fputs("unset label\n", f);
        fprintf(f, "set lmargin at screen %.5f\nset rmargin at screen %.5f\n"
                "set tmargin at screen %.5f\nset bmargin at screen %.5f\n",
                l / W, (l + TW) / W, 1 - top / H, 1 - bot / H);
        fputs(q->logy ? "set logscale x2\nset format x2 '%g'\n"
                      : "unset logscale x2\nset format x2\n", f);
        double vlo, vhi;
        y_extent(q, &vlo, &vhi);
        if (vhi - vlo <= 1e-6 * (fabs(vhi) + 1) && !q->logy) {
            double mg = fabs(vhi) > 1 ? 0.05 * fabs(vhi) : 1;
            fprintf(f, "set x2range [%.9g:%.9g]\n", vlo - mg, vhi + mg);
        } else if (vhi <= vlo * 1.0000001 && q->logy) {
            fprintf(f, "set x2range [%.9g:%.9g]\n", vlo / 1.5, vhi * 1.5);
        } else {
            fputs("set autoscale x2\n", f);
        }
        /* a narrow track holds three or four numbers across */
        if (q->logy) {
            fputs("set x2tics autofreq\n", f);
        } else {
            double lo = vlo, hi = vhi;
            if (!(hi - lo > 1e-6 * (fabs(hi) + 1))) {
                double mg = fabs(hi) > 1 ? 0.05 * fabs(hi) : 1;
                lo -= mg;
                hi += mg;
            }
            double raw = (hi - lo) / 3, mag = pow(10, floor(log10(raw))), r = raw / mag;
            double step = (r < 1.5 ? 1 : r < 3 ? 2 : r < 7 ? 5 : 10) * mag;
            fprintf(f, "set x2tics %.9g\n", step);
        }
        fputs("set x2label ", f);
        drl_plot_quote(f, q->ylabel);
        fputc('\n', f);
        if (k == 0) {
            fputs("set format y\nset ylabel ", f);
            drl_plot_quote(f, p->xlabel);
            fputc('\n', f);
        } else {
            fputs("set format y ''\nunset ylabel\n", f);
        }
        int e = 0;
        for (int j = 0; j < q->nser; j++) e += q->ser[j].label[0] != 0;
        if (!krows || !e)
            fputs("unset key\n", f);
        else
            fprintf(f, "set key at screen %.5f, screen %.5f left top vertical Left "
                    "reverse samplen 2 maxrows %d width -1 nobox noopaque\n",
                    l / W, 1 - (TITLE + 2) / H, krows);
        /* the layers across the track, a line at each top */
        int no = 0, na = 0;
        for (int b = 0; b < p->nband; b++) {
            if (!(bhi[b] > blo[b])) continue;
            fprintf(f, "set object %d rect from graph 0, first %.9g to graph 1, first "
                    "%.9g behind fc rgb \"%s\" fs solid 1.0 noborder\n", ++no, blo[b],
                    bhi[b], fill[fi[b]]);
            if (blo[b] > dmin)
                fprintf(f, "set arrow %d from graph 0, first %.9g to graph 1, first "
                        "%.9g nohead lw 1 lc rgb \"#6c6c6c\" back\n", ++na, blo[b],
                        blo[b]);
        }
        /* the names beside the last track, each at its layer's middle;
         * one too close under the one above (or too thin) is left out */
        double last = -INFINITY;
        for (int b = 0; k == n - 1 && b < p->nband; b++) {
            if (!(bhi[b] > blo[b])) continue;
            double mid = 0.5 * (blo[b] + bhi[b]);
            double py = top + (mid - dmin) / (dmax - dmin) * PH;
            if (py < last + 14) continue;
            char t[48];
            int fit = (int)(namew / CHAR_W);
            if (text_w(p->band[b].label) > namew) {
                int bytes = 0, chars = 0;
                const char *s = p->band[b].label;
                while (s[bytes] && chars < fit - 1) {
                    bytes++;
                    while ((s[bytes] & 0xc0) == 0x80) bytes++;
                    chars++;
                }
                snprintf(t, sizeof t, "%.*s\xe2\x80\xa6", bytes, s);
            } else {
                snprintf(t, sizeof t, "%s", p->band[b].label);
            }
            fprintf(f, "set label %d ", 100 + b);
            drl_plot_quote(f, t);
            fprintf(f, " at screen %.5f, first %.9g left font \",11\" tc rgb "
                    "\"#1a1a1a\" front\n", (l + TW + 8) / W, mid);
            last = py;
        }
        fputs("plot ", f);
        for (int j = 0; j < q->nser; j++) {
            const drl_plot_series *s = &q->ser[j];
            char dt[16] = "";
            if (s->dashed) snprintf(dt, sizeof dt, " dt 2");
            else if (s->dash > 0) snprintf(dt, sizeof dt, " dt %d", s->dash + 1);
            fprintf(f, "%s$d%d using 2:1 axes x2y1 with lines lw 1.4 lc rgb \"%s\"%s ",
                    j ? ", \\\n     " : "", ++id, series_colour(s, j), dt);
            if (s->label[0]) {
                fputs("title ", f);
                drl_plot_quote(f, s->label);
            } else {
                fputs("notitle", f);
            }
        }
        fputc('\n', f);
    }
    if (n > 1) fputs("unset multiplot\n", f);
    fputs("set output\n", f);
    if (ferror(f))
        return drl_err_set(err, DRL_EIO, "plot: cannot write the gnuplot script");
    return DRL_OK;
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
    if (!(xmax > xmin)) xmax = xmin + (p->logx ? xmin : 1);
    const double xr[2] = {xmin, xmax};
    if (p->tracks) return tracks_script(p, fmt, out, f, xmin, xmax, err);

    /* the layout on a 100-per-inch grid, top down: the title, then per
     * panel its key (when above), the layer names (first panel), the
     * plot and its x tics; the bottom panel's tics carry the x label */
    double W = p->width > 0 ? p->width : 900, L = 88, R = 24;
    const double TITLE = p->title[0] ? 44 : 14, XT = 14, XLAST = 58;
    keysize ks[DRL_PLOT_MAXPANEL];
    int kpos[DRL_PLOT_MAXPANEL], krows[DRL_PLOT_MAXPANEL], kcols[DRL_PLOT_MAXPANEL];
    double kright = 0;
    for (int k = 0; k < p->npanel; k++) {
        ks[k] = key_size(p, k, xr);
        if (ks[k].wmax > kright) kright = ks[k].wmax;
    }
    if (p->key == DRL_KEY_RIGHT) R = 24 + kright;
    double PW = W - L - R;
    double fixed = TITLE + XLAST + (p->npanel - 1) * XT;
    /* the layer names' strip */
    double blo[DRL_PLOT_MAXBAND], bhi[DRL_PLOT_MAXBAND];
    for (int b = 0; b < p->nband; b++) {
        blo[b] = p->band[b].lo > xmin ? p->band[b].lo : xmin;
        bhi[b] = p->band[b].hi < xmax ? p->band[b].hi : xmax;
    }
    bandname bn[DRL_PLOT_MAXBAND];
    int srows = band_names(p, blo, bhi, xmin, xmax, L, PW, bn);
    double STRIP = srows ? 6 + 16 * srows : 0;
    fixed += STRIP;
    /* each panel's key: rows above it, or a corner inside it; with a
     * height given, the plots take what the rest leaves */
    double PH = 210;
    double keys = key_layout(p, ks, PH, PW, xmin, xmax, kpos, krows, kcols);
    if (p->height > 0) {
        for (int pass = 0; pass < 2; pass++) {
            PH = (p->height - fixed - keys) / p->npanel;
            if (PH < 60) PH = 60;
            keys = key_layout(p, ks, PH, PW, xmin, xmax, kpos, krows, kcols);
        }
    }
    double H = p->height > 0 ? p->height : fixed + keys + PH * p->npanel;

    head(f, p, fmt, out, W, H);
    blocks(f, p, fmt);
    int id = 0;
    for (int m = 0; m < p->nmark; m++)
        if (!isnan(p->mark[m].y)) {
            fprintf(f, "$m%d << EOD\n", m + 1);
            point(f, p->mark[m].x, p->mark[m].y);
            fputs("EOD\n", f);
        }
    fprintf(f, "set xrange [%.9g:%.9g]\n", xmin, xmax);
    if (p->logx) fputs("set logscale x\n", f);
    fputs("set grid xtics ytics mxtics lc rgb \"#c8c8c8\"\n", f);
    if (p->npanel > 1) fputs("set multiplot\n", f);
    /* the title over every panel, placed on the page as the margins are */
    fputs("unset title\nset label 999 ", f);
    drl_plot_quote(f, p->title);
    fprintf(f, " at screen 0.5, screen %.5f center font \",14\" front\n", 1 - 26 / H);
    int fi[DRL_PLOT_MAXBAND];
    band_fills(p, fi);
    double y = TITLE; /* from the top */
    id = 0;
    for (int k = 0; k < p->npanel; k++) {
        const drl_plot_panel *q = &p->panel[k];
        fputs("unset object\nunset arrow\n", f);
        if (k > 0) fputs("unset label\n", f);
        fputs(q->logy ? "set logscale y\n" : "unset logscale y\n", f);
        double keytop = y;
        if (krows[k]) y += key_band(krows[k]);
        if (k == 0 && srows) {
            for (int b = 0; b < p->nband; b++) {
                if (bn[b].row < 0) continue;
                fprintf(f, "set label %d ", 100 + b);
                drl_plot_quote(f, bn[b].text);
                fprintf(f, " at first %.9g, screen %.5f center font \",11\" tc rgb "
                        "\"#1a1a1a\" front\n", bn[b].x,
                        1 - (y + 14 + 16 * (srows - 1 - bn[b].row)) / H);
            }
            y += STRIP;
        }
        double top = y, bot = y + PH;
        y = bot + (k == p->npanel - 1 ? XLAST : XT);
        fprintf(f, "set lmargin at screen %.5f\nset rmargin at screen %.5f\n"
                "set tmargin at screen %.5f\nset bmargin at screen %.5f\n",
                L / W, 1 - R / W, 1 - top / H, 1 - bot / H);
        /* a flat signal gets a range around it, not gnuplot's guess */
        double ylo, yhi;
        y_extent(q, &ylo, &yhi);
        if (yhi - ylo <= 1e-6 * (fabs(yhi) + 1) && !q->logy) {
            double mg = fabs(yhi) > 1 ? 0.05 * fabs(yhi) : 1;
            fprintf(f, "set yrange [%.9g:%.9g]\n", ylo - mg, yhi + mg);
        } else {
            fputs("set autoscale y\n", f);
        }
        fputs("set ylabel ", f);
        drl_plot_quote(f, q->ylabel);
        fputc('\n', f);
        if (k == p->npanel - 1) {
            fputs(p->logx ? "set format x '%g'\nset xlabel " : "set format x\nset xlabel ", f);
            drl_plot_quote(f, p->xlabel);
            fputc('\n', f);
        } else {
            fputs("set format x ''\nunset xlabel\n", f);
        }
        /* the key */
        if (ks[k].n == 0 || p->key == DRL_KEY_NONE) {
            fputs("unset key\n", f);
        } else if (p->key == DRL_KEY_RIGHT) {
            fprintf(f, "set key at screen %.5f, screen %.5f left top vertical Left "
                    "reverse samplen 2.5 nobox noopaque\n", 1 - (R - 12) / W, 1 - top / H);
        } else if (kpos[k] >= 0) {
            static const char *const cn[4] = {"top right", "top left", "bottom right",
                                              "bottom left"};
            fprintf(f, "set key inside %s vertical Left reverse samplen 2.5 opaque "
                    "box lc rgb \"#a0a0a0\"\n", cn[kpos[k]]);
        } else {
            fprintf(f, "set key at screen %.5f, screen %.5f left top horizontal Left "
                    "reverse samplen 2.5 maxcols %d maxrows %d width -1 nobox noopaque\n",
                    L / W, 1 - (keytop + 2) / H, kcols[k], krows[k]);
        }
        /* the layers: fills behind, a boundary line at each change */
        int no = 0, na = 0;
        for (int b = 0; b < p->nband; b++) {
            if (!(bhi[b] > blo[b])) continue;
            fprintf(f, "set object %d rect from %.9g, graph 0 to %.9g, graph 1 "
                    "behind fc rgb \"%s\" fs solid 1.0 noborder\n", ++no, blo[b], bhi[b],
                    fill[fi[b]]);
            if (blo[b] > xmin)
                fprintf(f, "set arrow %d from %.9g, graph 0 to %.9g, graph 1 nohead "
                        "lw 0.8 lc rgb \"#8c8c8c\" back\n", ++na, blo[b], blo[b]);
        }
        for (int m = 0; m < p->nmark; m++)
            if (mark_on(p, m, k, xr) && isnan(p->mark[m].y))
                fprintf(f, "set arrow %d from %.9g, graph 0 to %.9g, graph 1 nohead "
                        "dt 3 lw 1.5 lc rgb \"%s\" front\n", ++na, p->mark[m].x,
                        p->mark[m].x, mark_colour(p->mark[m].colour));
        fputs("plot ", f);
        const char *sep = "";
        for (int j = 0; j < q->nser; j++) {
            const drl_plot_series *s = &q->ser[j];
            char dt[16] = "";
            if (s->dashed) snprintf(dt, sizeof dt, " dt 2");
            else if (s->dash > 0) snprintf(dt, sizeof dt, " dt %d", s->dash + 1);
            fprintf(f, "%s$d%d using 1:2 with %s lw %s lc rgb \"%s\"%s ", sep, ++id,
                    s->impulses ? "impulses" : "lines", s->impulses ? "2" : "1.6",
                    series_colour(s, j), dt);
            if (s->label[0]) {
                fputs("title ", f);
                drl_plot_quote(f, s->label);
            } else {
                fputs("notitle", f);
            }
            sep = ", \\\n     ";
        }
        /* reference lines: drawn as series across the x range, so the y
         * range takes them in and the key names them */
        for (int l = 0; l < q->nhline; l++) {
            double hy = q->hline[l].y;
            if (!isfinite(hy) || (q->logy && hy <= 0)) continue;
            /* neutral, so no reference line reads as a series */
            static const char *const rc[3] = {"#3c3c3c", "#000000", "#7f7f7f"};
            static const int rd[3] = {2, 4, 3};
            int kd = q->hline[l].kind >= 0 && q->hline[l].kind <= 2 ? q->hline[l].kind : 2;
            fprintf(f, "%s[%.9g:%.9g] %.9g with lines dt %d lw 1.4 lc rgb \"%s\" ",
                    sep, xmin, xmax, hy, rd[kd], rc[kd]);
            if (q->hline[l].label[0]) {
                fputs("title ", f);
                drl_plot_quote(f, q->hline[l].label);
            } else {
                fputs("notitle", f);
            }
            sep = ", \\\n     ";
        }
        for (int m = 0; m < p->nmark; m++) {
            if (!mark_on(p, m, k, xr)) continue;
            const char *mc = mark_colour(p->mark[m].colour);
            int sh = p->mark[m].shape >= 0 && p->mark[m].shape < 3 ? p->mark[m].shape : 0;
            if (!isnan(p->mark[m].y)) {
                fprintf(f, "%s$m%d using 1:2 with points pt %d ps 1.3 lc rgb \"%s\" "
                        "notitle", sep, m + 1, pt_of[sh], mc);
                sep = ", \\\n     ";
            }
            if (!p->mark[m].label[0] || !mark_first(p, m, k, xr)) continue;
            if (isnan(p->mark[m].y))
                fprintf(f, "%skeyentry with lines dt 3 lw 1.2 lc rgb \"%s\" title ",
                        sep, mc);
            else
                fprintf(f, "%skeyentry with points pt %d ps 1.3 lc rgb \"#303030\" "
                        "title ", sep, pt_of[sh]);
            drl_plot_quote(f, p->mark[m].label);
            sep = ", \\\n     ";
        }
        fputc('\n', f);
    }
    if (p->npanel > 1) fputs("unset multiplot\n", f);
    fputs("set output\n", f);
    if (ferror(f))
        return drl_err_set(err, DRL_EIO, "plot: cannot write the gnuplot script");
    return DRL_OK;
}
