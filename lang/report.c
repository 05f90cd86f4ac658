/* report.c - what a report page holds besides the drawing of its figures:
 * where it came from (the provenance: when, which drl, which script by
 * its SHA-256, what each run was), each run's settings as it ran, and
 * its SVG figures inline, made compact (the page stays self-contained
 * and small) */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "report.h"
#include "sha256.h"

void rp_html_text(FILE *f, const char *s, size_t n)
{
    for (size_t i = 0; i < n && s[i]; i++) {
        switch (s[i]) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default: fputc(s[i], f);
        }
    }
}

/* a name as the script wrote it, or what stands for none */
static void name_or(FILE *h, const char *s, int n, const char *none)
{
    if (n > 0) rp_html_text(h, s, (size_t)n);
    else fputs(none, h);
}

static const char *logic_name(drl_logic l)
{
    return l == DRL_LOGIC_SEC74 ? "section_7_4" : "plain";
}

/* ------------------------------------------------------ provenance */

/* the time the page says it was written: SOURCE_DATE_EPOCH when set
 * (reproducible-builds.org: a page made twice from the same script is
 * the same byte for byte), else now */
static time_t written_at(interp *in, const node *st, int *from_env)
{
    const char *e = getenv("SOURCE_DATE_EPOCH");
    *from_env = e != NULL;
    if (!e) return time(NULL);
    char *end;
    errno = 0;
    long long v = strtoll(e, &end, 10);
    if (!*e || *end || errno || v < 0 || v > 253402300799LL) /* 9999-12-31 */
        ev_error(in, st, "report: SOURCE_DATE_EPOCH is '%.40s', not a whole number "
                 "of seconds since 1970-01-01 (up to the year 9999)", e);
    return (time_t)v;
}

static void range_cell(FILE *h, const runres *r)
{
    if (r->drill) {
        fprintf(h, "%.6g ft", r->d0);
        fputs("</td><td>", h);
        if (r->depth_stop > 0) fprintf(h, "depth &ge; %.6g ft, time limit %.6g s",
                                       r->depth_stop, r->t_max);
        else fprintf(h, "time &ge; %.6g s", r->t_max);
        return;
    }
    /* a log (or a field run): the range it holds */
    if (r->rec.n && isfinite(r->rec.rows[0].depth))
        fprintf(h, "%.6g ft", r->rec.rows[0].depth);
    else fputs("&ndash;", h);
    fputs("</td><td>", h);
    if (r->rec.n && isfinite(r->depth_end)) fprintf(h, "%.6g ft at ", r->depth_end);
    fprintf(h, "%.6g s (its last row)", r->t_end);
}

int rp_written(interp *in, const node *st, char when[40])
{
    int from_env;
    time_t t = written_at(in, st, &from_env);
    struct tm tm;
    snprintf(when, 40, "?");
    if (gmtime_r(&t, &tm)) strftime(when, 40, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return from_env;
}

void rp_provenance(FILE *h, interp *in, const char *when, int from_env,
                   const runres *const *runs, int n)
{
    fputs("<h2>Provenance</h2>\n<table class=\"provenance\">\n<tr><th>written</th>"
          "<td id=\"written\">", h);
    fputs(when, h);
    fprintf(h, "</td></tr>\n<tr><th>by</th><td>drl <span id=\"drl-version\">%s"
            "</span></td></tr>\n", DRL_VERSION);
    if (from_env) fputs("<tr><th>time from</th><td>SOURCE_DATE_EPOCH</td></tr>\n", h);
    const srcfile *f = in->nfiles ? in->files[0] : NULL;
    if (f) {
        char hex[65];
        drl_sha256_hex(f->text, f->len, hex);
        fputs("<tr><th>script</th><td id=\"script\">", h);
        rp_html_text(h, f->name, strlen(f->name));
        fputs("</td></tr>\n<tr><th>its SHA-256</th><td id=\"script-sha256\"><code>", h);
        fputs(hex, h);
        fputs("</code></td></tr>\n", h);
    }
    /* what else it read, each by its hash: the files it used (the
     * standard library's too, whose constants the runs rest on), and
     * the logs read back; a script from drl report is its FILEs */
    for (int i = 1; i < in->nfiles; i++) {
        char hex[65];
        drl_sha256_hex(in->files[i]->text, in->files[i]->len, hex);
        fputs("<tr class=\"source\"><th>uses</th><td>", h);
        rp_html_text(h, in->files[i]->name, strlen(in->files[i]->name));
        fprintf(h, " <code>%s</code></td></tr>\n", hex);
    }
    for (int i = 0; i < n; i++) {
        if (!runs[i]->file) continue;
        char hex[65];
        fputs("<tr class=\"log\"><th>reads</th><td>", h);
        rp_html_text(h, runs[i]->file, strlen(runs[i]->file));
        if (drl_sha256_file(runs[i]->file, hex) == 0) fprintf(h, " <code>%s</code>", hex);
        else fputs(" (it cannot be read again to hash it)", h);
        fputs("</td></tr>\n", h);
    }
    fputs("</table>\n<table class=\"runs-provenance\"><tr><th>run</th><th>drill</th>"
          "<th>controller</th><th>rpm set-point</th><th>strata</th><th>from</th>"
          "<th>until</th></tr>\n", h);
    for (int i = 0; i < n; i++) {
        const runres *r = runs[i];
        fputs("<tr><th scope=\"row\">", h);
        rp_html_text(h, r->name, (size_t)r->nlen);
        fputs("</th><td>", h);
        if (r->file) {
            fputs("(a log read back: ", h);
            rp_html_text(h, r->file, strlen(r->file));
            fputs(")</td><td>&ndash;</td><td>&ndash;</td><td>", h);
            name_or(h, NULL, 0, r->strata ? "(given to load_log)" : "&ndash;");
        } else if (!r->drill) {
            fputs("(a field run)</td><td>", h);
            name_or(h, r->ctl_name, r->ctl_nlen, "&ndash;");
            fputs("</td><td>&ndash;</td><td>&ndash;", h);
        } else {
            name_or(h, r->drill_name, r->drill_nlen, "(unnamed)");
            fputs("</td><td>", h);
            if (r->ctl) {
                name_or(h, r->ctl_name, r->ctl_nlen, "(unnamed)");
            } else {
                fputs("open loop: feed ", h);
                if (isfinite(r->feed_set)) fprintf(h, "%.6g psi", r->feed_set);
                else name_or(h, r->feed_name, r->feed_nlen, "scheduled");
            }
            fputs("</td><td>", h);
            if (isfinite(r->rpm_set)) {
                fprintf(h, "%.6g rpm", r->rpm_set);
            } else {
                fputs("scheduled", h);
                if (r->rpm_nlen) {
                    fputs(" (", h);
                    rp_html_text(h, r->rpm_name, (size_t)r->rpm_nlen);
                    fputs(")", h);
                }
            }
            fputs("</td><td>", h);
            name_or(h, r->strata_name, r->strata_nlen, "(unnamed)");
        }
        fputs("</td><td>", h);
        range_cell(h, r);
        fputs("</td></tr>\n", h);
    }
    fputs("</table>\n", h);
}

/* -------------------------------------------------------- settings */

static const char *aw_name(drl_aw a)
{
    switch (a) {
    case DRL_AW_NONE: return "none";
    case DRL_AW_CLAMP: return "clamp";
    case DRL_AW_BACKCALC: return "backcalc";
    case DRL_AW_CONDITIONAL: return "conditional";
    }
    return "?";
}

static void gains_row(FILE *h, const char *loop, const drl_pivcfg *c)
{
    fprintf(h, "<tr><td>%s</td><td>%.6g</td><td>%.6g</td><td>%.6g%s</td><td>%.6g</td>"
            "<td>%.6g</td><td>%.6g</td><td>%.6g &ndash; %.6g</td><td>%.6g &ndash; %.6g"
            "</td><td>%.6g</td><td>%s</td></tr>\n", loop, c->k, c->kp, c->ki,
            c->ki_per_sample ? " (a sample)" : "", c->kv, c->tau, c->ts, c->umin,
            c->umax, c->imin, c->imax, c->preload, aw_name(c->aw));
}

static const char *act_kind(drl_act_kind k)
{
    return k == DRL_ACT_SINGLE ? "single" : k == DRL_ACT_THESIS ? "switched (thesis)"
                                                                : "switched (bumpless)";
}

static void act_row(FILE *h, const char *which, const char *nm, int nl,
                    const actspec *a, const char *unit)
{
    fprintf(h, "<tr><th>%s actuator</th><td>", which);
    name_or(h, nm, nl, "(unnamed)");
    fprintf(h, ", %s", act_kind(a->kind));
    if (a->kind != DRL_ACT_SINGLE && a->deadband > 0)
        fprintf(h, ", deadband %.6g %s", a->deadband, unit);
    fputs("</td></tr>\n", h);
}

void rp_settings(FILE *h, const runres *r)
{
    fputs("<h3>", h);
    rp_html_text(h, r->name, (size_t)r->nlen);
    fputs("</h3>\n<table class=\"settings\" id=\"settings-", h);
    rp_html_text(h, r->name, (size_t)r->nlen);
    fputs("\">\n", h);
    if (r->file || !r->drill) {
        /* nothing is invented: a log holds its signals, not its set-up */
        fputs("<tr><td class=\"none\">no settings: ", h);
        if (r->file) {
            fputs("a log read back (", h);
            rp_html_text(h, r->file, strlen(r->file));
            fputs(") does not record them", h);
        } else {
            fputs("a field run's are not recorded in a report", h);
        }
        fputs("</td></tr>\n", h);
        if (r->dt_log > 0) fprintf(h, "<tr><td>its rows are %.6g s apart</td></tr>\n",
                                   r->dt_log);
        fputs("</table>\n", h);
        return;
    }
    const drl_ctlspec *c = r->ctl;
    fputs("<tr><th>controller</th><td>", h);
    if (c) {
        name_or(h, r->ctl_name, r->ctl_nlen, "(unnamed)");
        fprintf(h, ", logic %s, bumpless %s</td></tr>\n", logic_name(c->logic),
                c->bumpless ? "yes" : "no");
        fprintf(h, "<tr><th>presets</th><td>RNmax %.6g in/rev, RNset %.6g in/rev, "
                "PRmax %.6g psi, PRset %.6g psi</td></tr>\n", c->p.rn_max, c->p.rn_set,
                c->p.pr_max, c->p.pr_set);
    } else {
        fputs("none (open loop): feed ", h);
        if (isfinite(r->feed_set)) fprintf(h, "%.6g psi", r->feed_set);
        else name_or(h, r->feed_name, r->feed_nlen, "scheduled");
        fputs("</td></tr>\n", h);
    }
    fputs("<tr><th>rpm set-point</th><td>", h);
    if (isfinite(r->rpm_set)) fprintf(h, "%.6g rpm", r->rpm_set);
    else name_or(h, r->rpm_name, r->rpm_nlen, "scheduled");
    fputs("</td></tr>\n<tr><th>drill</th><td>", h);
    name_or(h, r->drill_name, r->drill_nlen, "(unnamed)");
    fputs("</td></tr>\n", h);
    act_row(h, "feed", r->drill->feed_name, r->drill->feed_nlen, &r->drill->feed, "psi");
    act_row(h, "rotary", r->drill->rot_name, r->drill->rot_nlen, &r->drill->rot, "rpm");
    if (r->drill->cfg.droop > 0)
        fprintf(h, "<tr><th>droop</th><td>%.6g rpm/psi</td></tr>\n", r->drill->cfg.droop);
    fprintf(h, "<tr><th>steps</th><td>plant %.6g s, log %.6g s</td></tr>\n", r->dt,
            r->dt_log);
    fprintf(h, "<tr><th>drilled</th><td>%.3f ft to %.3f ft in %.2f s</td></tr>\n",
            r->d0, r->rec.n ? r->depth_end : r->d0, r->t_end);
    fputs("</table>\n", h);
    if (!c) return;
    fputs("<table class=\"gains\" id=\"gains-", h);
    rp_html_text(h, r->name, (size_t)r->nlen);
    fputs("\"><tr><th>loop</th><th>K</th><th>Kp</th><th>Ki</th><th>Kv</th>"
          "<th>tau (s)</th><th>ts (s)</th><th>output (psi)</th><th>integrator (psi)"
          "</th><th>preload (psi)</th><th>anti-windup</th></tr>\n", h);
    gains_row(h, "R/N", &c->rn);
    gains_row(h, "Prot", &c->prot);
    fputs("</table>\n", h);
}

/* ------------------------------------------------------------- SVG */

static void tenths(FILE *f, long v)
{
    long a = v < 0 ? -v : v;
    if (v < 0) fputc('-', f);
    if (a % 10 == 0) fprintf(f, "%ld", a / 10);
    else if (a < 10) fprintf(f, ".%ld", a % 10);
    else fprintf(f, "%ld.%ld", a / 10, a % 10);
}

/* two numbers written one after the other: a separator unless the
 * second's sign parts them */
static void pair(FILE *f, long x, long y, int first)
{
    if (!first && x >= 0) fputc(' ', f);
    tenths(f, x);
    if (y >= 0) fputc(',', f);
    tenths(f, y);
}

/* path data of absolute moves and lines only, rewritten: a move
 * absolute, the lines after it relative, to 0.1 unit; 0 done, -1 the
 * data holds anything else (what was written is then dropped) */
static int path_compact(FILE *f, const char *d)
{
    {
        const char *p = d;
        long cx = 0, cy = 0;
        char cmd = 0, out = 0;
        int npts = 0;
        for (;;) {
            while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') p++;
            if (!*p) break;
            if (*p == 'M' || *p == 'L') {
                cmd = *p++;
                continue;
            }
            if (!cmd) return -1;
            char *e;
            double x = strtod(p, &e);
            if (e == p) return -1;
            p = e;
            while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') p++;
            double y = strtod(p, &e);
            if (e == p || !isfinite(x) || !isfinite(y) || fabs(x) > 1e8 || fabs(y) > 1e8)
                return -1;
            p = e;
            long ix = lround(x * 10), iy = lround(y * 10);
            if (cmd == 'M') {
                fputc('M', f);
                pair(f, ix, iy, 1);
                out = 'M';
            } else {
                int first = out != 'l';
                if (first) fputc('l', f);
                pair(f, ix - cx, iy - cy, first);
                out = 'l';
            }
            if (cmd == 'M') cmd = 'L'; /* later pairs of a move are lines */
            cx = ix;
            cy = iy;
            npts++;
        }
        if (!npts) return -1;
    }
    return 0;
}

static int starts(const char *p, const char *end, const char *s)
{
    size_t n = strlen(s);
    return (size_t)(end - p) >= n && !memcmp(p, s, n);
}

static const char *find(const char *p, const char *end, const char *s)
{
    size_t n = strlen(s);
    for (; (size_t)(end - p) >= n; p++)
        if (!memcmp(p, s, n)) return p;
    return NULL;
}

void rp_svg_compact(FILE *f, const char *svg, size_t n)
{
    const char *p = svg, *end = svg + n;
    /* definitions go when nothing outside them refers to one (gnuplot's
     * point symbols on a figure of lines); the ids of several SVGs of
     * one page would clash anyway */
    const char *d0 = find(p, end, "<defs>"), *d1 = d0 ? find(d0, end, "</defs>") : NULL;
    int drop_defs = 0;
    if (d1) {
        d1 += 7;
        drop_defs = 1;
        static const char *const ref[] = {"url(#", "href=", "<script"};
        for (int k = 0; k < 3; k++)
            drop_defs &= !find(p, d0, ref[k]) && !find(d1, end, ref[k]);
    }
    while (p < end) {
        if (p == d0 && drop_defs) {
            p = d1;
            while (p < end && (*p == '\n' || *p == '\r')) p++;
            continue;
        }
        if (starts(p, end, "<title>Gnuplot</title>")) {
            p += 22;
            continue;
        }
        if (starts(p, end, "<desc>Produced by GNUPLOT")) {
            const char *q = find(p, end, "</desc>");
            if (q) {
                p = q + 7;
                continue;
            }
        }
        if (starts(p, end, "<g ")) {
            /* an empty group, no id: nothing drawn */
            const char *q = memchr(p, '>', (size_t)(end - p));
            if (q && q[-1] != '/') {
                const char *r = q + 1;
                while (r < end && (*r == ' ' || *r == '\t' || *r == '\n' || *r == '\r')) r++;
                int id = 0;
                for (const char *s = p; s + 4 <= q; s++) id |= !memcmp(s, " id=", 4);
                if (!id && starts(r, end, "</g>")) {
                    p = r + 4;
                    while (p < end && (*p == '\n' || *p == '\r')) p++;
                    continue;
                }
            }
        }
        if ((starts(p, end, " d='") || starts(p, end, " d=\""))) {
            char qc = p[3];
            const char *q = memchr(p + 4, qc, (size_t)(end - p - 4));
            if (q) {
                size_t dl = (size_t)(q - p - 4);
                char *d = malloc(dl + 1);
                if (d) {
                    memcpy(d, p + 4, dl);
                    d[dl] = 0;
                    /* written aside: kept only when the data was all
                     * moves and lines */
                    char *tmp = NULL;
                    size_t tl = 0;
                    FILE *m = open_memstream(&tmp, &tl);
                    int ok = m && path_compact(m, d) == 0;
                    if (m && fclose(m)) ok = 0;
                    if (ok) {
                        fprintf(f, " d=%c", qc);
                        fwrite(tmp, 1, tl, f);
                        fputc(qc, f);
                    }
                    free(tmp);
                    free(d);
                    if (ok) {
                        p = q + 1;
                        continue;
                    }
                }
            }
        }
        fputc(*p++, f);
    }
}

/* a figure file inline, only a regular file, and only what it held when
 * opened (a device such as /dev/zero would never end) */
int rp_embed(FILE *f, const char *path)
{
    FILE *g = fopen(path, "rb");
    if (!g) return -1;
    struct stat sb;
    if (fstat(fileno(g), &sb) || !S_ISREG(sb.st_mode) || sb.st_size <= 0 ||
        sb.st_size > (64 << 20)) {
        fclose(g);
        return -1;
    }
    size_t n = (size_t)sb.st_size;
    unsigned char *buf = malloc(n + 1);
    if (!buf || fread(buf, 1, n, g) != n) {
        free(buf);
        fclose(g);
        return -1;
    }
    fclose(g);
    buf[n] = 0;
    size_t pl = strlen(path);
    int png = pl > 4 && !strcmp(path + pl - 4, ".png"), done = png;
    if (png) {
        static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        fputs("<img alt=\"figure\" src=\"data:image/png;base64,", f);
        for (size_t i = 0; i < n; i += 3) {
            unsigned v = (unsigned)buf[i] << 16 | (i + 1 < n ? (unsigned)buf[i + 1] << 8 : 0) |
                         (i + 2 < n ? buf[i + 2] : 0);
            fputc(b64[v >> 18 & 63], f);
            fputc(b64[v >> 12 & 63], f);
            fputc(i + 1 < n ? b64[v >> 6 & 63] : '=', f);
            fputc(i + 2 < n ? b64[v & 63] : '=', f);
        }
        fputs("\">\n", f);
    } else {
        for (size_t i = 0; i + 4 <= n; i++)
            if (!memcmp(buf + i, "<svg", 4)) {
                rp_svg_compact(f, (const char *)buf + i, n - i);
                done = 1;
                break;
            }
    }
    free(buf);
    return done ? 0 : -1;
}
