/* reader.c - measured logs: a streaming CSV reader that maps columns to the
 * model's signals and resamples them onto a uniform index as it reads,
 * and the cutting of a long log into holes */
#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "meas/drl_meas.h"

#define LINE_MAX_BYTES DRL_MEAS_LINE_MAX
#define MAX_CELLS 1024

void drl_meas_opts_default(drl_meas_opts *o)
{
    memset(o, 0, sizeof *o);
    o->sep = ',';
    o->index_scale = 1;
    snprintf(o->missing, sizeof o->missing, "NA");
    o->max_samples = 50000000; /* 35 h at 400 Hz; 200 MB a channel */
}

drl_status drl_meas_map(drl_meas_opts *o, const char *column, int signal,
                        double scale, double offset, drl_err *err)
{
    if (o->nch == DRL_MEAS_MAXCH)
        return drl_err_set(err, DRL_EINVAL, "data: at most %d channels",
                           DRL_MEAS_MAXCH);
    if (!column[0] || strlen(column) >= DRL_MEAS_NAME)
        return drl_err_set(err, DRL_EINVAL, "data: a column name of 1 to %d "
                           "characters, got '%s'", DRL_MEAS_NAME - 1, column);
    if (signal < 0 || signal >= DRL_MEAS_NSIG)
        return drl_err_set(err, DRL_EINVAL, "data: no model signal %d", signal);
    for (int i = 0; i < o->nch; i++)
        if (o->ch[i].signal == signal)
            return drl_err_set(err, DRL_EINVAL, "data: signal '%s' is mapped "
                               "twice", drl_meas_signal_name(signal));
    if (!isfinite(scale) || scale == 0 || !isfinite(offset))
        return drl_err_set(err, DRL_EINVAL, "data: '%s': the scale must be "
                           "finite and not zero, the offset finite", column);
    drl_meas_chan *c = &o->ch[o->nch++];
    snprintf(c->column, sizeof c->column, "%s", column);
    c->signal = signal;
    c->scale = scale;
    c->offset = offset;
    return DRL_OK;
}

void drl_meas_free(drl_meas *m)
{
    for (int i = 0; i < DRL_MEAS_MAXCH; i++) {
        free(m->v[i]);
        m->v[i] = NULL;
    }
    m->n = m->cap = 0;
}

const float *drl_meas_series(const drl_meas *m, int signal)
{
    for (int i = 0; i < m->nch; i++)
        if (m->signal[i] == signal) return m->v[i];
    return NULL;
}

/* ------------------------------------------------------- cells */

typedef struct {
    char *s;   /* the cell's text, unquoted, NUL-terminated in place */
    int col;   /* 1-based byte column where it starts */
} cell;

/* split line (NUL-terminated, no newline) in place; returns the count, or
 * -1 for an unclosed quote (col of the quote in *badcol) */
static int split(char *line, char sep, cell *out, int max, int *badcol)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n == max) return max + 1;
        char *start = p;
        out[n].col = (int)(p - line) + 1;
        if (*p == '"') { /* a quoted cell: "" is a quote */
            char *w = p;
            p++;
            for (;;) {
                if (!*p) {
                    *badcol = (int)(start - line) + 1;
                    return -1;
                }
                if (*p == '"' && p[1] == '"') {
                    *w++ = '"';
                    p += 2;
                } else if (*p == '"') {
                    p++;
                    break;
                } else {
                    *w++ = *p++;
                }
            }
            out[n].s = start;
            while (*p && *p != sep) p++; /* text after the quote is ignored */
            *w = 0;
        } else {
            while (*p && *p != sep) p++;
            out[n].s = start;
        }
        n++;
        if (!*p) return n;
        *p++ = 0;
    }
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t l = strlen(s);
    while (l && (s[l - 1] == ' ' || s[l - 1] == '\t')) s[--l] = 0;
    return s;
}

/* 0: a number in *x; 1: empty or the missing token; -1: not a number;
 * -2: NaN or infinite */
static int number(char *s, const char *missing, double *x)
{
    s = trim(s);
    if (!*s || (missing[0] && !strcmp(s, missing))) return 1;
    const char *q = s + (*s == '+' || *s == '-');
    if (tolower((unsigned char)*q) == 'n' || tolower((unsigned char)*q) == 'i')
        return strncasecmp(q, "nan", 3) && strncasecmp(q, "inf", 3) ? -1 : -2;
    for (const char *c = s; *c; c++)
        if (!(isdigit((unsigned char)*c) || *c == '.' || *c == 'e' ||
              *c == 'E' || *c == '+' || *c == '-'))
            return -1;
    char *end;
    errno = 0;
    *x = strtod(s, &end);
    if (*end || end == s) return -1;
    if (!isfinite(*x)) return -2;
    return 0;
}

/* ------------------------------------------------------- lines */

/* A line is read in bounded pieces: however long it runs (a device, a
 * sparse file of NULs, a file with no newline at all), it never costs
 * more than LINE_MAX_BYTES and a read-ahead chunk. */
#define CHUNK 65536

typedef struct {
    FILE *f;
    char *buf; /* CHUNK bytes read ahead */
    size_t pos, end;
    int eof;
} lines;

enum { LINE_END = -1, LINE_EIO = -2, LINE_LONG = -3 };

/* the next line into line (LINE_MAX_BYTES + 2 bytes), NUL-terminated, its
 * '\n' dropped (a '\r' before it kept): its length, or LINE_END,
 * LINE_EIO, or LINE_LONG past LINE_MAX_BYTES (the rest of it unread) */
static long next_line(lines *r, char *line)
{
    size_t n = 0;
    int any = 0;
    for (;;) {
        if (r->pos == r->end) {
            if (r->eof) break;
            r->pos = 0;
            r->end = fread(r->buf, 1, CHUNK, r->f);
            if (r->end == 0) {
                if (ferror(r->f)) return LINE_EIO;
                r->eof = 1;
                break;
            }
        }
        any = 1;
        char *s = r->buf + r->pos;
        size_t avail = r->end - r->pos;
        char *nl = memchr(s, '\n', avail);
        size_t take = nl ? (size_t)(nl - s) : avail;
        /* one byte over the limit is kept for a CR before the newline */
        if (n + take > LINE_MAX_BYTES + 1) return LINE_LONG;
        memcpy(line + n, s, take);
        n += take;
        r->pos += take + (nl != NULL);
        if (nl) break;
    }
    if (!any) return LINE_END;
    if (n > LINE_MAX_BYTES && line[n - 1] != '\r') return LINE_LONG;
    line[n] = 0;
    return (long)n;
}

/* ------------------------------------------------------- the reader */

typedef struct {
    drl_meas *m;
    const drl_meas_opts *o;
    size_t cap;
    /* per channel: the last valid raw sample and the next grid sample */
    double xl[DRL_MEAS_MAXCH], vl[DRL_MEAS_MAXCH];
    int have[DRL_MEAS_MAXCH];
    size_t next[DRL_MEAS_MAXCH];
    double gap;
    /* per channel moved a row later: 1, and the row before's value */
    int shift[DRL_MEAS_MAXCH];
    double pv[DRL_MEAS_MAXCH];
    int pok[DRL_MEAS_MAXCH];
} rs;

static drl_status grow(rs *r, size_t need, const char *name, drl_err *err)
{
    drl_meas *m = r->m;
    if (need <= m->cap) return DRL_OK;
    if (need > r->o->max_samples)
        return drl_err_set(err, DRL_ENOMEM, "%s: the log passes %zu samples a "
                           "channel (the limit): resample it with a longer step",
                           name, r->o->max_samples);
    size_t cap = m->cap ? 2 * m->cap : 65536;
    while (cap < need) cap *= 2;
    if (cap > r->o->max_samples) cap = r->o->max_samples;
    for (int c = 0; c < m->nch; c++) {
        float *nv = realloc(m->v[c], cap * sizeof *nv);
        if (!nv)
            return drl_err_set(err, DRL_ENOMEM, "%s: out of memory at %zu "
                               "samples", name, need);
        m->v[c] = nv;
    }
    m->cap = cap;
    return DRL_OK;
}

/* grid samples of channel c up to index x (inclusive), from its last valid
 * sample to (x, v); NaN across gaps longer than the bridge */
static drl_status fill(rs *r, int c, double x, double v, int valid,
                       const char *name, drl_err *err)
{
    drl_meas *m = r->m;
    for (;;) {
        size_t k = r->next[c];
        double g = m->x0 + (double)k * m->dx;
        if (g > x + 1e-3 * m->dx) break; /* time stamps carry rounding */
        drl_status st = grow(r, k + 1, name, err);
        if (st) return st;
        float out = NAN;
        if (valid && fabs(g - x) <= 1e-3 * m->dx) {
            out = (float)v;
        } else if (valid && r->have[c] && x - r->xl[c] <= r->gap + 1e-3 * m->dx) {
            double w = (g - r->xl[c]) / (x - r->xl[c]);
            out = (float)(r->vl[c] + w * (v - r->vl[c]));
        } else if (!valid) {
            break; /* wait: a later valid sample may bridge the gap */
        }
        m->v[c][k] = out;
        r->next[c] = k + 1;
        if (k + 1 > m->n) m->n = k + 1;
    }
    if (valid) {
        r->xl[c] = x;
        r->vl[c] = v;
        r->have[c] = 1;
    }
    return DRL_OK;
}

drl_status drl_meas_read_file(drl_meas *m, FILE *f, const char *name,
                              const drl_meas_opts *o, drl_err *err)
{
    memset(m, 0, sizeof *m);
    m->by_depth = o->by_depth;
    m->nch = o->nch;
    for (int c = 0; c < o->nch; c++) m->signal[c] = o->ch[c].signal;
    if (!o->index[0])
        return drl_err_set(err, DRL_EINVAL, "%s: no %s column named", name,
                           o->by_depth ? "depth" : "time");
    if (o->nch == 0)
        return drl_err_set(err, DRL_EINVAL, "%s: no channel mapped", name);
    if (!(o->index_scale > 0) || !isfinite(o->index_scale) ||
        !(o->step >= 0) || !isfinite(o->step) || !(o->max_gap >= 0))
        return drl_err_set(err, DRL_EINVAL, "%s: index scale, step and gap "
                           "must be positive", name);
    char *line = malloc(LINE_MAX_BYTES + 2);
    lines rd = {f, malloc(CHUNK), 0, 0, 0};
    cell *cells = malloc(MAX_CELLS * sizeof *cells);
    if (!line || !rd.buf || !cells) {
        free(line);
        free(rd.buf);
        free(cells);
        return drl_err_set(err, DRL_ENOMEM, "%s: out of memory", name);
    }
    rs r;
    memset(&r, 0, sizeof r);
    r.m = m;
    r.o = o;
    drl_status st = DRL_OK;
    int lineno = 0, ncols = 0, header_line = 0;
    int idx = -1, colof[DRL_MEAS_MAXCH];
    double xprev = NAN;
    int prev_line = 0;
    for (;;) {
        long got = next_line(&rd, line);
        if (got == LINE_END) break;
        if (got == LINE_EIO) {
            st = drl_err_set(err, DRL_EIO, "%s:%d: read error", name,
                             lineno + 1);
            break;
        }
        lineno++;
        if (got == LINE_LONG) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d: a line longer than %d "
                             "bytes", name, lineno, LINE_MAX_BYTES);
            break;
        }
        size_t len = (size_t)got;
        if (memchr(line, 0, len) != NULL) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a NUL byte: not a "
                             "text log", name, lineno,
                             (int)((char *)memchr(line, 0, len) - line) + 1);
            break;
        }
        {
            char *cr = memchr(line, '\r', len);
            if (cr && (size_t)(cr - line) + 1 < len) {
                st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a carriage return "
                                 "inside a line (lines that end in CR alone?)",
                                 name, lineno, (int)(cr - line) + 1);
                break;
            }
        }
        while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'))
            line[--len] = 0;
        char *text = line;
        if (lineno == 1 && !memcmp(text, "\xEF\xBB\xBF", 3)) text += 3;
        if (lineno <= o->skip) continue;
        if (!*trim(text) && !header_line) continue; /* blank lines before */
        int badcol = 0;
        int n = split(text, o->sep, cells, MAX_CELLS, &badcol);
        if (n < 0) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a quote that does "
                             "not close", name, lineno, badcol);
            break;
        }
        if (n > MAX_CELLS) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d: more than %d cells",
                             name, lineno, MAX_CELLS);
            break;
        }
        if (!header_line) {
            /* the header: names, not numbers */
            header_line = lineno;
            ncols = n;
            int numeric = 0;
            double dummy;
            for (int i = 0; i < n; i++)
                if (number(cells[i].s, "", &dummy) == 0) numeric++;
            if (numeric == n) {
                st = drl_err_set(err, DRL_EPARSE, "%s:%d: expected a header "
                                 "row of column names, found numbers (skip "
                                 "preamble lines with 'skip')", name, lineno);
                break;
            }
            for (int i = 0; i < n && !st; i++) {
                char *h = trim(cells[i].s);
                for (int j = 0; j < i; j++)
                    if (!strcmp(h, cells[j].s)) {
                        st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: column "
                                         "'%s' appears twice (also at column "
                                         "%d)", name, lineno, cells[i].col, h,
                                         cells[j].col);
                        break;
                    }
                cells[i].s = h;
                if (!strcmp(h, o->index)) idx = i;
            }
            if (st) break;
            static const char *const fcols[] = DRL_MEAS_FIELD_COLS;
            size_t nf = 0;
            for (size_t j = 0; j < sizeof fcols / sizeof *fcols; j++)
                for (int i = 0; i < n; i++)
                    if (!strcmp(cells[i].s, fcols[j])) {
                        nf++;
                        break;
                    }
            m->field_log = nf == sizeof fcols / sizeof *fcols;
            int after = o->commands == DRL_MEAS_CMD_AFTER ||
                        (o->commands == DRL_MEAS_CMD_AUTO && m->field_log);
            for (int c = 0; c < o->nch; c++) {
                int sg = o->ch[c].signal;
                r.shift[c] = after && (sg == 2 || sg == 4); /* feed_cmd, rpm_cmd */
                if (r.shift[c]) m->cmd_shift = 1;
            }
            if (idx < 0) {
                st = drl_err_set(err, DRL_EINVAL, "%s:%d: no column '%s' for "
                                 "the %s in the header", name, lineno,
                                 o->index, o->by_depth ? "depth" : "time");
                break;
            }
            for (int c = 0; c < o->nch && !st; c++) {
                colof[c] = -1;
                for (int i = 0; i < n; i++)
                    if (!strcmp(trim(cells[i].s), o->ch[c].column)) colof[c] = i;
                if (colof[c] < 0)
                    st = drl_err_set(err, DRL_EINVAL, "%s:%d: no column '%s' "
                                     "(mapped to %s) in the header", name,
                                     lineno, o->ch[c].column,
                                     drl_meas_signal_name(o->ch[c].signal));
            }
            if (st) break;
            continue;
        }
        if (!*trim(text) && n == 1) continue; /* a blank line */
        if (n != ncols) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d: expected %d cells, as "
                             "in the header, found %d", name, lineno, ncols, n);
            break;
        }
        double x;
        int k = number(cells[idx].s, "", &x);
        if (k) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: expected the %s in "
                             "column '%s', found '%s'", name, lineno,
                             cells[idx].col, o->by_depth ? "depth" : "time",
                             o->index, trim(cells[idx].s));
            break;
        }
        x *= o->index_scale;
        if (m->rows > 0 && !(x > xprev)) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: the %s %s (%g after "
                             "%g at line %d)", name, lineno, cells[idx].col,
                             o->by_depth ? "depth" : "time",
                             x == xprev ? "repeats" : "goes backwards", x,
                             xprev, prev_line);
            break;
        }
        if (m->rows == 0) {
            m->x0 = x;
        } else if (m->rows == 1) {
            /* the log's own step, to 4 figures: time stamps of absolute
             * (epoch) time carry rounding in their last digits */
            double raw = x - xprev;
            if (o->step > 0) m->dx = o->step;
            else {
                double e = pow(10, floor(log10(raw)) - 3);
                m->dx = round(raw / e) * e;
            }
            /* gaps are bridged up to 10 of the log's own rows */
            r.gap = o->max_gap > 0 ? o->max_gap : 10 * (raw > m->dx ? raw : m->dx);
            /* the first row waited for the step */
            for (int c = 0; c < o->nch && !st; c++)
                if (r.have[c]) {
                    r.have[c] = 0;
                    st = fill(&r, c, m->x0, r.vl[c], 1, name, err);
                }
            if (st) break;
        }
        for (int c = 0; c < o->nch; c++) {
            double v;
            cell *ce = &cells[colof[c]];
            k = number(ce->s, o->missing, &v);
            if (k < 0) {
                st = drl_err_set(err, DRL_EPARSE, k == -2
                                 ? "%s:%d:%d: column '%s' holds '%s'; a missing "
                                   "value is an empty cell or '%s'"
                                 : "%s:%d:%d: expected a number in column '%s', "
                                   "found '%s'%.0s", name, lineno, ce->col,
                                 o->ch[c].column, trim(ce->s), o->missing);
                break;
            }
            if (k == 1) m->missing++;
            if (k == 0 && fabs(o->ch[c].scale * v + o->ch[c].offset) > 3e38) {
                st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: %g in column '%s' "
                                 "is out of range", name, lineno, ce->col, v,
                                 o->ch[c].column);
                break;
            }
            double val = k == 0 ? o->ch[c].scale * v + o->ch[c].offset : NAN;
            int valid = k == 0;
            if (r.shift[c]) {
                /* the row's command acts from the next row; the first
                 * row's also from the log's start (what went before is
                 * not in the log) */
                double pv = r.pv[c];
                int pok = r.pok[c];
                r.pv[c] = val;
                r.pok[c] = valid;
                if (m->rows > 0) {
                    val = pv;
                    valid = pok;
                }
            }
            if (m->rows == 0) { /* the step is not known yet */
                r.vl[c] = val;
                r.have[c] = valid;
                continue;
            }
            st = fill(&r, c, x, val, valid, name, err);
            if (st) break;
        }
        if (st) break;
        xprev = x;
        prev_line = lineno;
        m->rows++;
    }
    if (!st && !header_line)
        st = drl_err_set(err, DRL_EPARSE, "%s: the log is empty (no header "
                         "row)", name);
    if (!st && m->rows < 2)
        st = drl_err_set(err, DRL_EPARSE, "%s: %zu data row%s; a log needs at "
                         "least 2", name, m->rows, m->rows == 1 ? "" : "s");
    if (!st) {
        /* the grid ends at the last row; what no valid sample reached is
         * missing */
        size_t last = (size_t)floor((xprev - m->x0) / m->dx + 1e-3);
        st = grow(&r, last + 1, name, err);
        for (int c = 0; c < o->nch && !st; c++)
            for (size_t k = r.next[c]; k <= last; k++) m->v[c][k] = NAN;
        if (!st) m->n = last + 1;
    }
    free(line);
    free(rd.buf);
    free(cells);
    if (st) drl_meas_free(m);
    return st;
}

drl_status drl_meas_read(drl_meas *m, const char *path,
                         const drl_meas_opts *o, drl_err *err)
{
    memset(m, 0, sizeof *m);
    /* only regular files, as drl_read_text: a FIFO or a device could block
     * or never end.  Opened without blocking (a FIFO with no writer would
     * hold open() itself), then asked what it is */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path,
                           strerror(errno));
    struct stat sb;
    if (fstat(fd, &sb) != 0) {
        int e = errno;
        close(fd);
        return drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path,
                           strerror(e));
    }
    if (!S_ISREG(sb.st_mode)) {
        close(fd);
        return drl_err_set(err, DRL_EIO, "cannot read '%s': not a regular "
                           "file (a log is a file, not a device, FIFO or "
                           "folder)", path);
    }
    int fl = fcntl(fd, F_GETFL);
    FILE *f = fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) < 0
                  ? NULL : fdopen(fd, "r");
    if (!f) {
        int e = errno;
        close(fd);
        return drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path,
                           strerror(e));
    }
    drl_status st = drl_meas_read_file(m, f, path, o, err);
    fclose(f);
    return st;
}

/* ------------------------------------------------------- holes */

drl_status drl_meas_holes(const drl_meas *m, double surface, double min_footage,
                          drl_hole *out, int max, int *n, drl_err *err)
{
    *n = 0;
    const float *d = drl_meas_series(m, 1 /* depth */);
    if (!d)
        return drl_err_set(err, DRL_EINVAL, "holes: the log has no depth "
                           "channel");
    if (!(surface >= 0) || !(min_footage > 0))
        return drl_err_set(err, DRL_EINVAL, "holes: surface must be zero or "
                           "more and the footage positive");
    /* a hole runs between two visits of the collar; its drilling stretch
     * ends at its deepest sample, and starts where the depth last left
     * the surface before it */
    int in = 0;
    size_t start = 0, deep = 0;
    for (size_t i = 0; i <= m->n; i++) {
        int end = i == m->n;
        double x = end ? 0 : d[i];
        if (!end && isnan(x)) continue;
        if (!in) {
            if (x > surface) {
                in = 1;
                start = i ? i - 1 : 0;
                deep = i;
            }
            continue;
        }
        if (x > d[deep]) deep = i;
        if (end || x <= surface) {
            in = 0;
            if (d[deep] - d[start] >= min_footage) {
                if (*n == max)
                    return drl_err_set(err, DRL_EINVAL, "holes: more than %d "
                                       "holes in the log", max);
                out[*n] = (drl_hole){start, deep, d[start], d[deep]};
                (*n)++;
            }
        }
    }
    return DRL_OK;
}
