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

/* a signal's name for messages, as drl_meas_signal_name (depth.c) gives
 * it: depth.c reads the series, so the reader does not call back there */
static const char *sig_name(int signal)
{
    if (signal == DRL_MEAS_WOB) return "wob";
    if (signal == DRL_MEAS_TORQUE) return "torque";
    return signal >= 0 && signal < DRL_NCOLS ? drl_col_names[signal] : "?";
}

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
                               "twice", sig_name(signal));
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

/* ------------------------------------------------------- where */

static int mapped(const drl_meas_opts *o, double sig)
{
    for (int c = 0; c < o->nch; c++)
        if (o->ch[c].signal == sig) return 1;
    return 0;
}

drl_status drl_meas_where_check(const drl_meas_where *w, const drl_meas_opts *o,
                                drl_err *err)
{
    if (w->n == 0) return DRL_OK;
    if (w->n < 0 || w->n > DRL_MEAS_WHERE_MAX)
        return drl_err_set(err, DRL_EINVAL, "where: 1 to %d operations",
                           DRL_MEAS_WHERE_MAX);
    int sp = 0;
    for (int i = 0; i < w->n; i++) {
        int op = w->op[i];
        if (op == DRL_MW_NUM || op == DRL_MW_SIG) {
            if (op == DRL_MW_SIG && !mapped(o, w->k[i])) {
                const char *sn = w->k[i] >= 0 && w->k[i] < DRL_MEAS_NSIG
                                     ? sig_name((int)w->k[i]) : NULL;
                return sn ? drl_err_set(err, DRL_EINVAL, "where: signal '%s' is "
                                        "not mapped", sn)
                          : drl_err_set(err, DRL_EINVAL, "where: no signal %g",
                                        w->k[i]);
            }
            if (++sp > DRL_MEAS_WHERE_DEPTH)
                return drl_err_set(err, DRL_EINVAL, "where: more than %d values "
                                   "at once", DRL_MEAS_WHERE_DEPTH);
        } else if (op == DRL_MW_NEG || op == DRL_MW_NOT) {
            if (sp < 1) break;
        } else if (op <= DRL_MW_OR) {
            if (sp < 2) {
                sp = -1;
                break;
            }
            sp--;
        } else {
            return drl_err_set(err, DRL_EINVAL, "where: bad operation %d", op);
        }
    }
    if (sp != 1)
        return drl_err_set(err, DRL_EINVAL, "where: the program does not leave "
                           "one value");
    return DRL_OK;
}

double drl_meas_where_eval(const drl_meas_where *w, const double *sig)
{
    double s[DRL_MEAS_WHERE_DEPTH + 1];
    int sp = 0;
    for (int i = 0; i < w->n; i++) {
        double a = sp >= 2 ? s[sp - 2] : 0, b = sp >= 1 ? s[sp - 1] : 0;
        switch ((drl_meas_wop)w->op[i]) {
        case DRL_MW_NUM: s[sp++] = w->k[i]; continue;
        case DRL_MW_SIG: s[sp++] = sig[(int)w->k[i]]; continue;
        case DRL_MW_NEG: s[sp - 1] = -b; continue;
        /* a missing value (NaN) makes a comparison unknown, and unknown
         * stays unknown through not, and and or unless the other side
         * decides (Kleene's logic): a row is kept only when surely true */
        case DRL_MW_NOT: s[sp - 1] = b == b ? !(b != 0) : NAN; continue;
        case DRL_MW_ADD: a = a + b; break;
        case DRL_MW_SUB: a = a - b; break;
        case DRL_MW_MUL: a = a * b; break;
        case DRL_MW_DIV: a = a / b; break;
        case DRL_MW_LT: a = a != a || b != b ? NAN : a < b; break;
        case DRL_MW_LE: a = a != a || b != b ? NAN : a <= b; break;
        case DRL_MW_GT: a = a != a || b != b ? NAN : a > b; break;
        case DRL_MW_GE: a = a != a || b != b ? NAN : a >= b; break;
        case DRL_MW_EQ: a = a != a || b != b ? NAN : a == b; break;
        case DRL_MW_NE: a = a != a || b != b ? NAN : a != b; break;
        case DRL_MW_AND: a = a == 0 || b == 0 ? 0 : a != a || b != b ? NAN : 1; break;
        case DRL_MW_OR: a = (a == a && a != 0) || (b == b && b != 0) ? 1
                            : a != a || b != b ? NAN : 0; break;
        }
        s[sp - 2] = a;
        sp--;
    }
    return sp ? s[0] : NAN;
}

/* ------------------------------------------------------- time stamps */

static int digits(const char **p, int n, int *v)
{
    *v = 0;
    for (int i = 0; i < n; i++) {
        if (!isdigit((unsigned char)**p)) return 0;
        *v = *v * 10 + (**p - '0');
        (*p)++;
    }
    return 1;
}

/* days from 1970-01-01 to a date of the proleptic Gregorian calendar */
static long long civil_days(int y, int m, int d)
{
    y -= m <= 2;
    long long era = (y >= 0 ? y : y - 399) / 400;
    long long yoe = y - era * 400;
    long long doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
    long long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return era * 146097 + doe - 719468;
}

/* An ISO 8601 date and time, YYYY-MM-DD then T or a space, hh:mm[:ss[.f]],
 * then Z, +hh:mm, -hhmm or nothing (UTC): 0 and *t in seconds since 1970
 * UTC; 1: not a date at all; -1: a date that is not right, *why says how */
static int iso_time(const char *s, double *t, const char **why)
{
    const char *p = s;
    int y, mo, d, h, mi, sec = 0;
    if (!digits(&p, 4, &y) || *p != '-') return 1;
    p++;
    if (!digits(&p, 2, &mo) || *p++ != '-' || !digits(&p, 2, &d)) {
        *why = "a date is YYYY-MM-DD";
        return -1;
    }
    if (*p != 'T' && *p != 't' && *p != ' ') {
        *why = "the date is followed by T or a space and the time, hh:mm:ss";
        return -1;
    }
    p++;
    if (!digits(&p, 2, &h) || *p++ != ':' || !digits(&p, 2, &mi)) {
        *why = "a time of day is hh:mm or hh:mm:ss";
        return -1;
    }
    double frac = 0;
    if (*p == ':') {
        p++;
        if (!digits(&p, 2, &sec)) {
            *why = "seconds are two digits, as 05";
            return -1;
        }
        if (*p == '.' || *p == ',') {
            const char *q = ++p;
            for (double f = 0.1; isdigit((unsigned char)*p); p++, f /= 10)
                frac += (*p - '0') * f;
            if (p == q) {
                *why = "a decimal point with no digits after it";
                return -1;
            }
        }
    }
    int off = 0;
    if (*p == 'Z' || *p == 'z') {
        p++;
    } else if (*p == '+' || *p == '-') {
        int sg = *p++ == '-' ? -1 : 1, oh, om = 0;
        if (!digits(&p, 2, &oh) || (*p == ':' && (p++, !digits(&p, 2, &om))) ||
            (isdigit((unsigned char)*p) && !digits(&p, 2, &om)) || oh > 23 ||
            om > 59) {
            *why = "an offset from UTC is +hh:mm, -hh:mm or +hhmm";
            return -1;
        }
        off = sg * (oh * 60 + om) * 60;
    }
    if (*p) {
        *why = "text after the time (a zone is Z or +hh:mm)";
        return -1;
    }
    static const int mdays[12] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    int leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    if (mo < 1 || mo > 12) *why = "no month 0 or past 12";
    else if (d < 1 || d > mdays[mo - 1] || (mo == 2 && d == 29 && !leap))
        *why = "no such day in that month";
    else if (h > 23 || mi > 59 || sec > 60)
        *why = "hours run to 23, minutes and seconds to 59";
    else {
        *t = (double)civil_days(y, mo, d) * 86400.0 + h * 3600.0 + mi * 60.0 +
             sec + frac - off;
        return 0;
    }
    return -1;
}

/* ------------------------------------------------------- the reader */

typedef struct {
    double x;
    double v[DRL_MEAS_MAXCH];
    unsigned char ok[DRL_MEAS_MAXCH];
    unsigned char drop;
} held;

typedef struct {
    drl_meas *m;
    const drl_meas_opts *o;
    const char *name;
    /* per channel: the last valid raw sample and the next grid sample */
    double xl[DRL_MEAS_MAXCH], vl[DRL_MEAS_MAXCH];
    int have[DRL_MEAS_MAXCH];
    size_t next[DRL_MEAS_MAXCH];
    double gap;
    /* per channel moved a row later: 1, and the row before's value */
    int shift[DRL_MEAS_MAXCH];
    double pv[DRL_MEAS_MAXCH];
    int pok[DRL_MEAS_MAXCH];
    /* the first rows, held until their median step is known */
    held *hold;
    int nheld, stepped;
    /* the last row on the grid; the steps' deviation from the row step */
    double xlast;
    int emitted;
    double jsum;
    size_t jn;
} rs;

static drl_status grow(rs *r, size_t need, drl_err *err)
{
    drl_meas *m = r->m;
    if (need <= m->cap) return DRL_OK;
    if (need > r->o->max_samples)
        return drl_err_set(err, DRL_ENOMEM, "%s: the log passes %zu samples a "
                           "channel (the limit): resample it with a longer step",
                           r->name, r->o->max_samples);
    size_t cap = m->cap ? 2 * m->cap : 65536;
    while (cap < need) cap *= 2;
    if (cap > r->o->max_samples) cap = r->o->max_samples;
    for (int c = 0; c < m->nch; c++) {
        float *nv = realloc(m->v[c], cap * sizeof *nv);
        if (!nv)
            return drl_err_set(err, DRL_ENOMEM, "%s: out of memory at %zu "
                               "samples", r->name, need);
        m->v[c] = nv;
    }
    m->cap = cap;
    return DRL_OK;
}

/* grid samples of channel c up to index x (inclusive), from its last valid
 * sample to (x, v); NaN across gaps longer than the bridge */
static drl_status fill(rs *r, int c, double x, double v, int valid, drl_err *err)
{
    drl_meas *m = r->m;
    for (;;) {
        size_t k = r->next[c];
        double g = m->x0 + (double)k * m->dx;
        if (g > x + 1e-3 * m->dx) break; /* time stamps carry rounding */
        drl_status st = grow(r, k + 1, err);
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

/* a dropped row at x: the grid up to it is missing, and no later sample
 * reaches back across it */
static drl_status barrier(rs *r, int c, double x, drl_err *err)
{
    drl_meas *m = r->m;
    for (;;) {
        size_t k = r->next[c];
        if (m->x0 + (double)k * m->dx > x + 1e-3 * m->dx) break;
        drl_status st = grow(r, k + 1, err);
        if (st) return st;
        m->v[c][k] = NAN;
        r->next[c] = k + 1;
        if (k + 1 > m->n) m->n = k + 1;
    }
    r->have[c] = 0;
    return DRL_OK;
}

/* a row onto the grid, the step known */
static drl_status emit(rs *r, const held *h, drl_err *err)
{
    drl_meas *m = r->m;
    if (r->emitted) {
        double d = h->x - r->xlast;
        if (d < 2 * m->row_step) {
            r->jsum += fabs(d - m->row_step);
            r->jn++;
        }
    }
    for (int c = 0; c < m->nch; c++) {
        double val = h->v[c];
        int valid = h->ok[c];
        if (r->shift[c]) {
            /* the row's command acts from the next row; the first row's
             * also from the log's start (what went before is not in the
             * log) */
            double pv = r->pv[c];
            int pok = r->pok[c];
            r->pv[c] = val;
            r->pok[c] = valid;
            if (r->emitted) {
                val = pv;
                valid = pok;
            }
        }
        drl_status st = h->drop ? barrier(r, c, h->x, err)
                                : fill(r, c, h->x, val, valid, err);
        if (st) return st;
    }
    r->xlast = h->x;
    r->emitted = 1;
    return DRL_OK;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* the held rows' median step sets the grid; then they go onto it */
static drl_status set_step(rs *r, drl_err *err)
{
    drl_meas *m = r->m;
    const drl_meas_opts *o = r->o;
    double steps[DRL_MEAS_STEP_ROWS];
    int ns = 0;
    for (int i = 1; i < r->nheld; i++) steps[ns++] = r->hold[i].x - r->hold[i - 1].x;
    qsort(steps, (size_t)ns, sizeof *steps, cmp_double);
    double med = ns % 2 ? steps[ns / 2] : 0.5 * (steps[ns / 2 - 1] + steps[ns / 2]);
    m->x0 = r->hold[0].x;
    m->row_step = med;
    if (o->step > 0) {
        m->dx = o->step;
    } else {
        /* to 4 figures: time stamps of absolute (epoch) time carry
         * rounding in their last digits.  Rounded in the log's own unit:
         * 0.05 m rounded in ft (0.1640 for 0.164042) drifts off the rows
         * by half a step in 2000 rows, and then every grid sample is a
         * blend of two rows, which averages their noise away */
        double raw = med / o->index_scale;
        double e = pow(10, floor(log10(raw)) - 3);
        m->dx = round(raw / e) * e * o->index_scale;
    }
    if (!(m->dx > 0) || !isfinite(m->dx) || !(m->dx * 1e-3 > 0))
        return drl_err_set(err, DRL_EPARSE, "%s: a step of %g %s is too small "
                           "to resample on", r->name, med,
                           o->by_depth ? "ft" : "s");
    /* gaps are bridged up to 10 of the log's own rows */
    r->gap = o->max_gap > 0 ? o->max_gap : 10 * (med > m->dx ? med : m->dx);
    r->stepped = 1;
    for (int i = 0; i < r->nheld; i++) {
        drl_status st = emit(r, &r->hold[i], err);
        if (st) return st;
    }
    return DRL_OK;
}

/* the next line of the log into *text (BOM, CR and LF taken off): 1, 0 at
 * its end, or -1 with err set */
static int read_line(lines *rd, char *line, const char *name, int *lineno,
                     char **text, drl_err *err)
{
    long got = next_line(rd, line);
    if (got == LINE_END) return 0;
    if (got == LINE_EIO) {
        drl_err_set(err, DRL_EIO, "%s:%d: read error", name, *lineno + 1);
        return -1;
    }
    ++*lineno;
    if (got == LINE_LONG) {
        drl_err_set(err, DRL_EPARSE, "%s:%d: a line longer than %d bytes", name,
                    *lineno, LINE_MAX_BYTES);
        return -1;
    }
    size_t len = (size_t)got;
    char *nul = memchr(line, 0, len);
    if (nul) {
        drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a NUL byte: not a text log",
                    name, *lineno, (int)(nul - line) + 1);
        return -1;
    }
    char *cr = memchr(line, '\r', len);
    if (cr && (size_t)(cr - line) + 1 < len) {
        drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a carriage return inside a "
                    "line (lines that end in CR alone?)", name, *lineno,
                    (int)(cr - line) + 1);
        return -1;
    }
    while (len && (line[len - 1] == '\n' || line[len - 1] == '\r')) line[--len] = 0;
    *text = line;
    if (*lineno == 1 && !memcmp(line, "\xEF\xBB\xBF", 3)) *text += 3;
    return 1;
}

/* a line's cells, split in place: their count, or -1 with err set */
static int cells_of(char *text, const drl_meas_opts *o, cell *cells,
                    const char *name, int lineno, drl_err *err)
{
    int badcol = 0;
    int n = split(text, o->sep, cells, MAX_CELLS, &badcol);
    if (n < 0)
        drl_err_set(err, DRL_EPARSE, "%s:%d:%d: a quote that does not close",
                    name, lineno, badcol);
    else if (n > MAX_CELLS)
        drl_err_set(err, DRL_EPARSE, "%s:%d: more than %d cells", name, lineno,
                    MAX_CELLS);
    return n < 0 || n > MAX_CELLS ? -1 : n;
}

/* the header: preamble and blank lines passed, its cells split and
 * trimmed; their count, or -1 with err set */
static int header(lines *rd, char *line, cell *cells, const char *name,
                  const drl_meas_opts *o, int *lineno, drl_err *err)
{
    for (;;) {
        char *text;
        int k = read_line(rd, line, name, lineno, &text, err);
        if (k < 0) return -1;
        if (k == 0) {
            drl_err_set(err, DRL_EPARSE, "%s: the log is empty (no header "
                        "row)", name);
            return -1;
        }
        if (*lineno <= o->skip || !*trim(text)) continue;
        int n = cells_of(text, o, cells, name, *lineno, err);
        if (n < 0) return -1;
        /* names, not numbers */
        int numeric = 0;
        double dummy;
        for (int i = 0; i < n; i++)
            if (number(cells[i].s, "", &dummy) == 0) numeric++;
        if (numeric == n) {
            drl_err_set(err, DRL_EPARSE, "%s:%d: expected a header row of "
                        "column names, found numbers (skip preamble lines "
                        "with 'skip')", name, *lineno);
            return -1;
        }
        for (int i = 0; i < n; i++) cells[i].s = trim(cells[i].s);
        return n;
    }
}

/* the column named s in the header: its index, -1 when none, or -2 (err
 * set) when it appears twice */
static int column_of(const cell *cells, int n, const char *s, const char *name,
                     int lineno, drl_err *err)
{
    int at = -1;
    for (int i = 0; i < n; i++) {
        if (strcmp(cells[i].s, s)) continue;
        if (at >= 0) {
            drl_err_set(err, DRL_EPARSE, "%s:%d:%d: column '%s' appears twice "
                        "(also at column %d)", name, lineno, cells[i].col, s,
                        cells[at].col);
            return -2;
        }
        at = i;
    }
    return at;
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
    if (drl_meas_where_check(&o->where, o, err)) {
        char msg[sizeof err->msg];
        snprintf(msg, sizeof msg, "%s", err->msg);
        return drl_err_set(err, DRL_EINVAL, "%s: %s", name, msg);
    }
    char *line = malloc(LINE_MAX_BYTES + 2);
    lines rd = {f, malloc(CHUNK), 0, 0, 0};
    cell *cells = malloc(MAX_CELLS * sizeof *cells);
    rs r;
    memset(&r, 0, sizeof r);
    r.hold = malloc(DRL_MEAS_STEP_ROWS * sizeof *r.hold);
    if (!line || !rd.buf || !cells || !r.hold) {
        free(line);
        free(rd.buf);
        free(cells);
        free(r.hold);
        return drl_err_set(err, DRL_ENOMEM, "%s: out of memory", name);
    }
    r.m = m;
    r.o = o;
    r.name = name;
    drl_status st = DRL_OK;
    int lineno = 0, idx = -1, colof[DRL_MEAS_MAXCH];
    int named = 0; /* header cells up to the last with a name */
    int ncols = header(&rd, line, cells, name, o, &lineno, err);
    if (ncols < 0) st = err->code;
    if (!st) {
        /* blank and unmapped cells are ignored; the index's and a mapped
         * column's name must say which column it is */
        idx = column_of(cells, ncols, o->index, name, lineno, err);
        if (idx == -2) st = err->code;
        else if (idx < 0)
            st = drl_err_set(err, DRL_EINVAL, "%s:%d: no column '%s' for the "
                             "%s in the header", name, lineno, o->index,
                             o->by_depth ? "depth" : "time");
    }
    for (int c = 0; c < o->nch && !st; c++) {
        colof[c] = column_of(cells, ncols, o->ch[c].column, name, lineno, err);
        if (colof[c] == -2) st = err->code;
        else if (colof[c] < 0)
            st = drl_err_set(err, DRL_EINVAL, "%s:%d: no column '%s' (mapped to "
                             "%s) in the header", name, lineno, o->ch[c].column,
                             sig_name(o->ch[c].signal));
    }
    if (!st) {
        for (int i = 0; i < ncols; i++)
            if (cells[i].s[0]) named = i + 1;
        m->ignored_columns = ncols;
        for (int i = 0; i < ncols; i++) {
            int used = i == idx;
            for (int c = 0; c < o->nch && !used; c++) used = colof[c] == i;
            m->ignored_columns -= used;
        }
        static const char *const fcols[] = DRL_MEAS_FIELD_COLS;
        size_t nf = 0;
        for (size_t j = 0; j < sizeof fcols / sizeof *fcols; j++)
            for (int i = 0; i < ncols; i++)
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
    }
    const char *what = o->by_depth ? "depth" : "time";
    double xprev = NAN;
    int prev_line = 0;
    char prevtext[48] = "";
    size_t accepted = 0;
    while (!st) {
        char *text;
        int k = read_line(&rd, line, name, &lineno, &text, err);
        if (k <= 0) {
            if (k < 0) st = err->code;
            break;
        }
        int n = cells_of(text, o, cells, name, lineno, err);
        if (n < 0) {
            st = err->code;
            break;
        }
        if (n == 1 && !*trim(cells[0].s)) continue; /* a blank line */
        /* blank header cells at the end may be missing from a row, and a
         * row may end in empty cells the header lacks (a spreadsheet's
         * trailing separators) */
        int ragged = n < named;
        for (int i = ncols; i < n && !ragged; i++) ragged = *trim(cells[i].s) != 0;
        if (ragged) {
            st = drl_err_set(err, DRL_EPARSE, "%s:%d: expected %d cells, as "
                             "in the header, found %d", name, lineno, ncols, n);
            break;
        }
        double x;
        k = number(cells[idx].s, "", &x);
        if (k == 0) {
            x *= o->index_scale;
        } else {
            const char *why = NULL;
            int iso = o->by_depth || k == -2 ? 1 : iso_time(trim(cells[idx].s), &x, &why);
            if (iso < 0) {
                st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: '%s' in column '%s' "
                                 "is not an ISO 8601 time: %s", name, lineno,
                                 cells[idx].col, trim(cells[idx].s), o->index, why);
                break;
            }
            if (iso > 0) {
                st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: expected the %s in "
                                 "column '%s', found '%s'", name, lineno,
                                 cells[idx].col, what, o->index, trim(cells[idx].s));
                break;
            }
        }
        if (accepted > 0 && !(x > xprev)) {
            if (o->by_depth && o->repeats == DRL_MEAS_REPEATS_DEEPEST) {
                /* no new footage: a pull-back, reaming, a re-entry */
                m->rows++;
                m->dropped_repeat++;
                continue;
            }
            /* the cells as written: a log in m or ISO time reads so */
            st = drl_err_set(err, DRL_EPARSE, "%s:%d:%d: the %s %s (%s after "
                             "%s at line %d)", name, lineno, cells[idx].col, what,
                             x == xprev ? "repeats" : "goes backwards",
                             trim(cells[idx].s), prevtext, prev_line);
            break;
        }
        held h;
        h.x = x;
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
            h.v[c] = k == 0 ? o->ch[c].scale * v + o->ch[c].offset : NAN;
            h.ok[c] = k == 0;
        }
        if (st) break;
        h.drop = 0;
        if (o->where.n) {
            double sig[DRL_MEAS_NSIG];
            for (int s = 0; s < DRL_MEAS_NSIG; s++) sig[s] = NAN;
            for (int c = 0; c < o->nch; c++) sig[o->ch[c].signal] = h.v[c];
            double y = drl_meas_where_eval(&o->where, sig);
            h.drop = !(y == y && y != 0);
            m->dropped_where += h.drop;
        }
        if (r.stepped) {
            st = emit(&r, &h, err);
        } else {
            r.hold[r.nheld++] = h;
            if (r.nheld == DRL_MEAS_STEP_ROWS) st = set_step(&r, err);
        }
        if (st) break;
        xprev = x;
        prev_line = lineno;
        snprintf(prevtext, sizeof prevtext, "%s", trim(cells[idx].s));
        accepted++;
        m->rows++;
    }
    if (!st && accepted < 2)
        st = m->dropped_repeat
             ? drl_err_set(err, DRL_EPARSE, "%s: %zu data row%s extend%s the "
                           "hole (%zu repeat or go back up the depth); a log "
                           "needs at least 2", name, accepted,
                           accepted == 1 ? "" : "s", accepted == 1 ? "s" : "",
                           m->dropped_repeat)
             : drl_err_set(err, DRL_EPARSE, "%s: %zu data row%s; a log needs at "
                           "least 2", name, m->rows, m->rows == 1 ? "" : "s");
    if (!st && m->dropped_where == accepted)
        st = drl_err_set(err, DRL_EPARSE, "%s: where: drops every row (%zu)", name,
                         accepted);
    if (!st && !r.stepped) st = set_step(&r, err);
    if (!st) {
        /* the grid ends at the last row; what no valid sample reached is
         * missing */
        size_t last = (size_t)floor((xprev - m->x0) / m->dx + 1e-3);
        st = grow(&r, last + 1, err);
        for (int c = 0; c < o->nch && !st; c++)
            for (size_t k = r.next[c]; k <= last; k++) m->v[c][k] = NAN;
        if (!st) m->n = last + 1;
        m->jitter = r.jn ? r.jsum / (double)r.jn : 0;
        /* below that, it is the decimal stamps' binary rounding */
        if (m->jitter < 1e-9 * m->row_step) m->jitter = 0;
    }
    free(line);
    free(rd.buf);
    free(cells);
    free(r.hold);
    if (st) drl_meas_free(m);
    return st;
}

/* only regular files, as drl_read_text: a FIFO or a device could block or
 * never end.  Opened without blocking (a FIFO with no writer would hold
 * open() itself), then asked what it is */
static FILE *open_log(const char *path, drl_err *err)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path, strerror(errno));
        return NULL;
    }
    struct stat sb;
    if (fstat(fd, &sb) != 0) {
        int e = errno;
        close(fd);
        drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path, strerror(e));
        return NULL;
    }
    if (!S_ISREG(sb.st_mode)) {
        close(fd);
        drl_err_set(err, DRL_EIO, "cannot read '%s': not a regular file (a log "
                    "is a file, not a device, FIFO or folder)", path);
        return NULL;
    }
    int fl = fcntl(fd, F_GETFL);
    FILE *f = fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) < 0
                  ? NULL : fdopen(fd, "r");
    if (!f) {
        int e = errno;
        close(fd);
        drl_err_set(err, DRL_EIO, "cannot read '%s': %s", path, strerror(e));
    }
    return f;
}

drl_status drl_meas_read(drl_meas *m, const char *path,
                         const drl_meas_opts *o, drl_err *err)
{
    memset(m, 0, sizeof *m);
    FILE *f = open_log(path, err);
    if (!f) return err->code;
    drl_status st = drl_meas_read_file(m, f, path, o, err);
    fclose(f);
    return st;
}

/* ------------------------------------------------------- the header */

void drl_meas_header_free(drl_meas_header *h)
{
    for (int i = 0; h->name && i < h->n; i++) free(h->name[i]);
    free(h->name);
    memset(h, 0, sizeof *h);
}

drl_status drl_meas_header_file(drl_meas_header *h, FILE *f, const char *name,
                                const drl_meas_opts *o, drl_err *err)
{
    memset(h, 0, sizeof *h);
    char *line = malloc(LINE_MAX_BYTES + 2);
    lines rd = {f, malloc(CHUNK), 0, 0, 0};
    cell *cells = malloc(MAX_CELLS * sizeof *cells);
    drl_status st = DRL_OK;
    int lineno = 0, n = -1;
    if (!line || !rd.buf || !cells)
        st = drl_err_set(err, DRL_ENOMEM, "%s: out of memory", name);
    else if ((n = header(&rd, line, cells, name, o, &lineno, err)) < 0)
        st = err->code;
    else if (!(h->name = calloc((size_t)n, sizeof *h->name)))
        st = drl_err_set(err, DRL_ENOMEM, "%s: out of memory", name);
    for (int i = 0; !st && i < n; i++) {
        if (!(h->name[i] = strdup(cells[i].s)))
            st = drl_err_set(err, DRL_ENOMEM, "%s: out of memory", name);
        h->n = i + 1;
    }
    h->line = lineno;
    free(line);
    free(rd.buf);
    free(cells);
    if (st) drl_meas_header_free(h);
    return st;
}

drl_status drl_meas_read_header(drl_meas_header *h, const char *path,
                                const drl_meas_opts *o, drl_err *err)
{
    memset(h, 0, sizeof *h);
    FILE *f = open_log(path, err);
    if (!f) return err->code;
    drl_status st = drl_meas_header_file(h, f, path, o, err);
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

/* ------------------------------------------------------- windows */

drl_status drl_meas_window(const drl_meas *m, int by_depth, double a, double b,
                           drl_meas *view, drl_err *err)
{
    const char *what = by_depth ? "depth" : "time";
    const char *u = by_depth ? "ft" : "s";
    if (!isfinite(a) || !isfinite(b) || !(b > a))
        return drl_err_set(err, DRL_EINVAL, "window: %s %g %s .. %g %s is "
                           "empty or reversed: the end must lie past the start",
                           what, a, u, b, u);
    if (m->n == 0)
        return drl_err_set(err, DRL_EINVAL, "window: the log is empty");
    size_t i0 = 0, i1 = 0; /* [i0, i1) */
    if (by_depth == m->by_depth) {
        /* the log's own index */
        double lo = m->x0, hi = m->x0 + (double)(m->n - 1) * m->dx;
        if (b < lo || a > hi)
            return drl_err_set(err, DRL_EINVAL, "window: %s %g %s .. %g %s "
                               "lies outside the log's %g %s .. %g %s", what, a,
                               u, b, u, lo, u, hi, u);
        double ka = ceil((a - m->x0) / m->dx - 1e-9);
        double kb = floor((b - m->x0) / m->dx + 1e-9);
        i0 = ka < 0 ? 0 : (size_t)ka;
        i1 = kb >= (double)(m->n - 1) ? m->n : (size_t)kb + 1;
    } else if (by_depth) {
        const float *d = drl_meas_series(m, 1 /* depth */);
        if (!d)
            return drl_err_set(err, DRL_EINVAL, "window: depth %g ft .. %g ft "
                               "on a log with no depth channel", a, b);
        double lo = INFINITY, hi = -INFINITY;
        for (size_t k = 0; k < m->n; k++)
            if (isfinite(d[k])) {
                if (d[k] < lo) lo = d[k];
                if (d[k] > hi) hi = d[k];
            }
        size_t k = 0;
        while (k < m->n && !(isfinite(d[k]) && d[k] >= a)) k++;
        i0 = k;
        /* to the last sample before the depth first passes b */
        while (k < m->n && !(isfinite(d[k]) && d[k] > b)) k++;
        i1 = k;
        if (i0 >= m->n || !(lo <= b))
            return drl_err_set(err, DRL_EINVAL, "window: depth %g ft .. %g ft "
                               "lies outside the log's %g ft .. %g ft", a, b,
                               lo, hi);
    } else {
        return drl_err_set(err, DRL_EINVAL, "window: a depth-indexed log has "
                           "no time; give its window by depth");
    }
    if (i1 <= i0)
        return drl_err_set(err, DRL_EINVAL, "window: %s %g %s .. %g %s holds "
                           "no sample of the log", what, a, u, b, u);
    *view = *m;
    view->n = i1 - i0;
    view->x0 = m->x0 + (double)i0 * m->dx;
    for (int c = 0; c < m->nch; c++) view->v[c] = m->v[c] + i0;
    view->cap = 0;
    return DRL_OK;
}
