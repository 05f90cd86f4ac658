/* drv_local.c - the drivers that need no bus: the in-process plant (sim), a
 * measured log played back (replay), and CSV lines on standard input and
 * output (stdio) */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "field/drl_field.h"

static void sens_clear(double *sens)
{
    for (int i = 0; i < DRL_NCOLS; i++) sens[i] = NAN;
}

/* ---------------------------------------------------------------- sim */

static drl_status sim_open(drl_drv *d, drl_err *err)
{
    (void)d;
    (void)err;
    return DRL_OK;
}

static drl_status sim_read(drl_drv *d, double t, double *sens, int *fresh,
                           drl_err *err)
{
    drl_drv_sim *s = d->self;
    (void)err;
    long k = lround((t - s->t) / s->dt);
    for (long i = 0; i < k; i++) {
        drl_plant_advance(&s->drill, s->strata, s->feed, s->rpm, s->dt, &s->s);
        s->t += s->dt;
    }
    sens_clear(sens);
    sens[1] = s->s.depth;
    sens[3] = s->s.feed;
    sens[5] = s->s.rpm;
    sens[6] = s->s.rop;
    sens[7] = s->s.prot;
    sens[8] = s->s.rn;
    *fresh = DRL_FRESH_LIVE; /* the plant was stepped */
    return DRL_OK;
}

static drl_status sim_write(drl_drv *d, double t, double feed, double rpm,
                            int in_control, drl_err *err)
{
    drl_drv_sim *s = d->self;
    (void)t;
    (void)in_control;
    (void)err;
    s->feed = feed;
    s->rpm = rpm;
    return DRL_OK;
}

static void nop_close(drl_drv *d) { (void)d; }

static const drl_drv_ops sim_ops = {"sim", sim_open, sim_read, sim_write, nop_close};

drl_status drl_drv_sim_init(drl_drv *d, drl_drv_sim *s, const drl_drill *dr,
                            const drl_strata *st, double d0, double dt,
                            drl_err *err)
{
    memset(s, 0, sizeof *s);
    memset(d, 0, sizeof *d);
    if (!(dt > 0) || !isfinite(dt))
        return drl_err_set(err, DRL_EINVAL, "sim driver: the plant step must be "
                           "positive");
    drl_status r = drl_strata_check(st, err);
    if (r) return r;
    s->drill = *dr;
    if ((r = drl_act_set_rate(&s->drill.feed, dt, err)) ||
        (r = drl_act_set_rate(&s->drill.rot, dt, err)))
        return r;
    drl_act_reset(&s->drill.feed, 0);
    drl_act_reset(&s->drill.rot, 0);
    s->strata = st;
    s->dt = dt;
    s->s.depth = d0;
    s->s.layer = drl_strata_find(st, d0, 0);
    drl_plant_eval(&s->drill.cfg, &st->rock[s->s.layer], 0, 0, &s->s);
    d->ops = &sim_ops;
    d->self = s;
    d->plant = &s->drill.cfg;
    return DRL_OK;
}

/* ------------------------------------------------------------- replay */

static drl_status replay_read(drl_drv *d, double t, double *sens, int *fresh,
                              drl_err *err)
{
    drl_drv_replay *r = d->self;
    const drl_meas *m = r->m;
    double x = (r->t0 + t - m->x0) / m->dx;
    if (x > (double)(m->n - 1) + 1e-9)
        return drl_err_set(err, DRL_ESTOP, "the log ends at %.3f s",
                           m->x0 + (double)(m->n - 1) * m->dx);
    if (x < 0) x = 0;
    size_t i = (size_t)x;
    if (i >= m->n - 1) i = m->n - 2;
    double f = x - (double)i;
    sens_clear(sens);
    for (int c = 0; c < m->nch; c++) {
        double a = m->v[c][i], b = m->v[c][i + 1];
        sens[m->signal[c]] = f <= 0 ? a : f >= 1 ? b : a + f * (b - a);
    }
    *fresh = 1;
    return DRL_OK;
}

static drl_status replay_write(drl_drv *d, double t, double feed, double rpm,
                               int in_control, drl_err *err)
{
    (void)d; (void)t; (void)feed; (void)rpm; (void)in_control; (void)err;
    return DRL_OK;
}

static const drl_drv_ops replay_ops = {"replay", sim_open, replay_read,
                                       replay_write, nop_close};

drl_status drl_drv_replay_init(drl_drv *d, drl_drv_replay *r,
                               const drl_meas *m, double t0, drl_err *err)
{
    memset(d, 0, sizeof *d);
    if (m->by_depth)
        return drl_err_set(err, DRL_EINVAL, "replay driver: the log is indexed "
                           "by depth; a replay needs a time index");
    if (m->n < 2)
        return drl_err_set(err, DRL_EINVAL, "replay driver: the log has fewer "
                           "than two samples");
    r->m = m;
    r->t0 = isfinite(t0) ? t0 : m->x0;
    int has[DRL_NCOLS] = {0};
    for (int c = 0; c < m->nch; c++) has[m->signal[c]] = 1;
    d->derive_rn = !has[8] && has[6] && has[5];
    d->ops = &replay_ops;
    d->self = r;
    return DRL_OK;
}

/* -------------------------------------------------------------- stdio */

/* one line into s->buf; 0, or DRL_ESTOP at the end, DRL_EPARSE when it is
 * longer than the buffer (the rest of it is read and dropped) */
static drl_status get_line(drl_drv_stdio *s, drl_err *err)
{
    if (!fgets(s->buf, sizeof s->buf, s->in)) {
        if (ferror(s->in))
            return drl_err_set(err, DRL_EIO, "%s: %s", s->in_name, strerror(errno));
        return drl_err_set(err, DRL_ESTOP, "%s: end of input after line %ld",
                           s->in_name, s->line);
    }
    s->line++;
    size_t n = strlen(s->buf);
    if (n == sizeof s->buf - 1 && s->buf[n - 1] != '\n') {
        int c;
        while ((c = fgetc(s->in)) != EOF && c != '\n') {}
        return drl_err_set(err, DRL_EPARSE, "%s:%ld: a line longer than %zu "
                           "bytes", s->in_name, s->line, sizeof s->buf - 2);
    }
    while (n && (s->buf[n - 1] == '\n' || s->buf[n - 1] == '\r')) s->buf[--n] = 0;
    return DRL_OK;
}

static drl_status stdio_open(drl_drv *d, drl_err *err)
{
    drl_drv_stdio *s = d->self;
    if (s->ncol) return DRL_OK;
    drl_status r = get_line(s, err);
    if (r == DRL_ESTOP)
        return drl_err_set(err, DRL_EPARSE, "%s: no header line (the names of "
                           "the sensor columns)", s->in_name);
    if (r) return r;
    char *p = s->buf;
    int known = 0;
    for (;;) {
        char *e = strchr(p, ',');
        size_t len = e ? (size_t)(e - p) : strlen(p);
        while (len && p[len - 1] == ' ') len--;
        while (len && *p == ' ') { p++; len--; }
        if (s->ncol == DRL_STDIO_MAXCOL)
            return drl_err_set(err, DRL_EPARSE, "%s:1: more than %d columns",
                               s->in_name, DRL_STDIO_MAXCOL);
        int c = -1;
        for (int i = 0; i < DRL_NCOLS; i++)
            if (strlen(drl_col_names[i]) == len && !memcmp(drl_col_names[i], p, len))
                c = i;
        if (c < 0)
            return drl_err_set(err, DRL_EPARSE, "%s:1:%d: unknown column '%.*s' "
                               "(a header names signals: depth, feed, rpm, rop, "
                               "prot, rn, ...)", s->in_name,
                               (int)(p - s->buf) + 1, (int)len, p);
        if (c != 0) known++;
        s->col[s->ncol++] = c;
        if (!e) break;
        p = e + 1;
    }
    if (!known)
        return drl_err_set(err, DRL_EPARSE, "%s:1: the header names no sensor",
                           s->in_name);
    int has[DRL_NCOLS] = {0};
    for (int i = 0; i < s->ncol; i++) has[s->col[i]] = 1;
    d->derive_rn = !has[8] && has[6] && has[5];
    return DRL_OK;
}

static drl_status stdio_read(drl_drv *d, double t, double *sens, int *fresh,
                             drl_err *err)
{
    drl_drv_stdio *s = d->self;
    (void)t;
    *fresh = 0;
    sens_clear(sens);
    drl_status r = get_line(s, err);
    if (r) return r;
    char *p = s->buf;
    for (int i = 0; i < s->ncol; i++) {
        char *e;
        int col = (int)(p - s->buf) + 1;
        while (*p == ' ') p++;
        double v;
        if (*p == ',' || *p == 0) {
            v = NAN; /* an empty cell: no reading */
            e = p;
        } else {
            errno = 0;
            v = strtod(p, &e);
            while (*e == ' ') e++;
            if (e == p || (*e != ',' && *e != 0)) {
                size_t len = strcspn(p, ",");
                return drl_err_set(err, DRL_EPARSE, "%s:%ld:%d: '%.*s' is not a "
                                   "number", s->in_name, s->line, col,
                                   (int)(len > 40 ? 40 : len), p);
            }
        }
        sens[s->col[i]] = v;
        if (i + 1 < s->ncol) {
            if (*e != ',')
                return drl_err_set(err, DRL_EPARSE, "%s:%ld:%d: %d fields, the "
                                   "header has %d", s->in_name, s->line,
                                   (int)(e - s->buf) + 1, i + 1, s->ncol);
            p = e + 1;
        } else if (*e != 0) {
            return drl_err_set(err, DRL_EPARSE, "%s:%ld:%d: more fields than the "
                               "header's %d", s->in_name, s->line,
                               (int)(e - s->buf) + 1, s->ncol);
        }
    }
    *fresh = 1;
    return DRL_OK;
}

static drl_status stdio_write(drl_drv *d, double t, double feed, double rpm,
                              int in_control, drl_err *err)
{
    drl_drv_stdio *s = d->self;
    if (!s->out) return DRL_OK;
    if (!s->header_out) {
        fputs("t,feed_cmd,rpm_cmd,safe\n", s->out);
        s->header_out = 1;
    }
    fprintf(s->out, "%.3f,%.3f,%.3f,%d\n", t, feed, rpm, !in_control);
    if (fflush(s->out))
        return drl_err_set(err, DRL_EIO, "stdio driver: cannot write the "
                           "commands: %s", strerror(errno));
    return DRL_OK;
}

static const drl_drv_ops stdio_ops = {"stdio", stdio_open, stdio_read,
                                      stdio_write, nop_close};

drl_status drl_drv_stdio_init(drl_drv *d, drl_drv_stdio *s, FILE *in,
                              const char *in_name, FILE *out, drl_err *err)
{
    memset(d, 0, sizeof *d);
    memset(s, 0, sizeof *s);
    if (!in)
        return drl_err_set(err, DRL_EINVAL, "stdio driver: no input");
    s->in = in;
    s->out = out;
    s->in_name = in_name ? in_name : "<stdin>";
    d->ops = &stdio_ops;
    d->self = s;
    return DRL_OK;
}
