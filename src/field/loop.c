/* loop.c - a field run: the controller against a driver in real time,
 * behind the interlocks.  Each period: read, check, control, guard,
 * write, log.  Nothing here allocates; the logs are flushed each period
 * (whole lines only: a process killed at any point leaves valid CSV) and
 * synced to disk each second. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "field/drl_field.h"

drl_status drl_cond_check(const drl_cond *c, drl_err *err)
{
    int sp = 0;
    if (c->n < 1 || c->n > DRL_RULE_MAX)
        return drl_err_set(err, DRL_EINVAL, "rule: 1 to %d operations",
                           DRL_RULE_MAX);
    for (int i = 0; i < c->n; i++) {
        int op = c->op[i];
        if (op == DRL_RC_CONST || op == DRL_RC_SIG) {
            if (op == DRL_RC_SIG && !(c->k[i] >= 0 && c->k[i] < DRL_NCOLS))
                return drl_err_set(err, DRL_EINVAL, "rule: no signal %g", c->k[i]);
            sp++;
        } else if (op == DRL_RC_NEG || op == DRL_RC_ABS || op == DRL_RC_NOT) {
            if (sp < 1) break;
        } else if (op <= DRL_RC_NOT) {
            if (sp < 2) { sp = -1; break; }
            sp--;
        } else {
            return drl_err_set(err, DRL_EINVAL, "rule: bad operation %d", op);
        }
        if (sp > 16) return drl_err_set(err, DRL_EINVAL, "rule: too deep");
    }
    if (sp != 1)
        return drl_err_set(err, DRL_EINVAL, "rule: the program leaves %d values",
                           sp);
    return DRL_OK;
}

double drl_cond_eval(const drl_cond *c, const double *sig)
{
    double s[17];
    int sp = 0;
    for (int i = 0; i < c->n; i++) {
        double a = sp >= 2 ? s[sp - 2] : 0, b = sp >= 1 ? s[sp - 1] : 0;
        switch ((drl_rc_op)c->op[i]) {
        case DRL_RC_CONST: s[sp++] = c->k[i]; continue;
        case DRL_RC_SIG: s[sp++] = sig[(int)c->k[i]]; continue;
        case DRL_RC_NEG: s[sp - 1] = -b; continue;
        case DRL_RC_ABS: s[sp - 1] = fabs(b); continue;
        case DRL_RC_NOT: s[sp - 1] = !(b != 0); continue;
        case DRL_RC_ADD: a = a + b; break;
        case DRL_RC_SUB: a = a - b; break;
        case DRL_RC_MUL: a = a * b; break;
        case DRL_RC_DIV: a = a / b; break;
        case DRL_RC_MIN: a = fmin(a, b); break;
        case DRL_RC_MAX: a = fmax(a, b); break;
        case DRL_RC_LT: a = a < b; break;
        case DRL_RC_LE: a = a <= b; break;
        case DRL_RC_GT: a = a > b; break;
        case DRL_RC_GE: a = a >= b; break;
        case DRL_RC_EQ: a = a == b; break;
        case DRL_RC_NE: a = a != b; break;
        case DRL_RC_AND: a = (a != 0) && (b != 0); break;
        case DRL_RC_OR: a = (a != 0) || (b != 0); break;
        }
        s[sp - 2] = a;
        sp--;
    }
    return s[0];
}

void drl_field_cfg_default(drl_field_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->t_max = 3600;
    c->rearm_after = 1.0;
    c->backoff_min = 0.1;
    c->backoff_max = 2.0;
    c->give_up = 30.0;
    c->speed = 1.0;
    c->finish = 10.0;
}

static void sleep_until(double when)
{
    struct timespec ts;
    ts.tv_sec = (time_t)floor(when);
    ts.tv_nsec = (long)((when - floor(when)) * 1e9);
    if (ts.tv_nsec >= 1000000000L) { ts.tv_sec++; ts.tv_nsec -= 1000000000L; }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
        /* a signal: the loop looks at the stop flag itself */
        break;
    }
}

typedef struct {
    const drl_field_cfg *c;
    drl_field_result *r;
    int io_bad;
} run_st;

/* one event: the event log (a CSV line, the detail quoted) and the echo */
static void event(run_st *s, double t, const char *kind, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void event(run_st *s, double t, const char *kind, const char *fmt, ...)
{
    char d[256], q[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d, sizeof d, fmt, ap);
    va_end(ap);
    size_t k = 0;
    q[k++] = '"';
    for (const char *p = d; *p && k < sizeof q - 3; p++) {
        if (*p == '"') q[k++] = '"';
        q[k++] = *p == '\n' ? ' ' : *p;
    }
    q[k++] = '"';
    q[k] = 0;
    s->r->events++;
    if (s->c->events && fprintf(s->c->events, "%.3f,%s,%s\n", t, kind, q) < 0)
        s->io_bad = 1;
    if (s->c->on_event) s->c->on_event(s->c->event_ctx, t, kind, d);
}

/* a fault that repeats every period (a refused write, a bad reading):
 * each new message at once, the same again at most once a second,
 * saying how many went unlogged in between */
typedef struct {
    char msg[256];
    double t;
    long n;         /* repeats not logged since */
} repeat_st;

static void fault_limited(run_st *s, repeat_st *r, double t, const char *what,
                          const char *msg)
{
    int same = !strcmp(msg, r->msg);
    if (same && t - r->t < 1.0) {
        r->n++;
        return;
    }
    if (r->n)
        event(s, t, "fault", "%s%s (%s %ld time%s more, not logged)", what, msg,
              same ? "it came" : "the one before came", r->n, r->n == 1 ? "" : "s");
    else
        event(s, t, "fault", "%s%s", what, msg);
    snprintf(r->msg, sizeof r->msg, "%s", msg);
    r->t = t;
    r->n = 0;
}

static void sync_logs(run_st *s)
{
    FILE *f[2] = {s->c->log, s->c->events};
    for (int i = 0; i < 2; i++)
        if (f[i] && (fflush(f[i]) || fdatasync(fileno(f[i])))) {
            /* a pipe or a terminal cannot be synced; that is not a loss */
            if (errno != EINVAL && errno != EROFS) s->io_bad = 1;
        }
}

/* the connection, and the back-off between attempts to restore it */
typedef struct {
    int connected;
    double t_lost, t_retry, backoff;
    char why[256];          /* the last failure, for the give-up message */
} link_st;

static void link_lost(run_st *s, link_st *l, drl_drv *d, double t, const char *why)
{
    l->connected = 0;
    s->r->lost++;
    l->t_lost = t;
    /* a link lost again before a good read backs off further */
    l->t_retry = t + l->backoff;
    l->backoff = fmin(2 * l->backoff, s->c->backoff_max);
    event(s, t, "fault", "connection lost: %s", why);
    snprintf(l->why, sizeof l->why, "%s", why);
    d->ops->close(d);
}

static const char *trip_text(const drl_guard *g, char *buf, size_t n)
{
    const char *w = drl_guard_event_name(g->why);
    if (g->why_signal >= 0)
        snprintf(buf, n, "%s: %s", w, drl_col_names[g->why_signal]);
    else
        snprintf(buf, n, "%s", w);
    return buf;
}

drl_status drl_field_run(const drl_field_cfg *c, drl_drv *d, drl_ctl *ctl,
                         drl_guard *g, drl_field_result *r, drl_err *err)
{
    memset(r, 0, sizeof *r);
    run_st S = {c, r, 0};
    if (!ctl || !(ctl->ts > 0))
        return drl_err_set(err, DRL_EINVAL, "field run: needs a controller");
    if (!(c->speed > 0) || !isfinite(c->speed))
        return drl_err_set(err, DRL_EINVAL, "field run: speed must be positive");
    for (int i = 0; i < c->nrules; i++) {
        drl_status st = drl_cond_check(&c->rules[i].cond, err);
        if (st) return st;
    }
    const double period = ctl->ts;
    drl_ctl_reset(ctl);
    /* every signal the controller and the rules read must be a number,
     * listed in the guard or not: rn and prot; rop and rpm when rn is
     * derived from them; depth for a depth schedule or goal; the rules'
     * (the loop's own: time, the commands, the mode, the mse, aside) */
    unsigned need = 1u << 7 | 1u << 8;
    if (d->derive_rn) need |= 1u << 5 | 1u << 6;
    if ((c->rpm_sched && c->rpm_sched->by_depth) || c->depth_stop > 0)
        need |= 1u << 1;
    for (int i = 0; i < c->nrules; i++)
        for (int j = 0; j < c->rules[i].cond.n; j++)
            if (c->rules[i].cond.op[j] == DRL_RC_SIG) {
                int col = (int)c->rules[i].cond.k[j];
                if (col != 0 && col != 2 && col != 4 && col != 9 && col != 10)
                    need |= 1u << col;
            }
    g->c.finite |= need;
    if (c->log &&
        fputs("t,depth,feed_cmd,feed,rpm_cmd,rpm,rop,prot,rn,mode,mse,"
              "ctl_feed,safe,fresh,written,late_ms\n", c->log) < 0)
        return drl_err_set(err, DRL_EIO, "field run: cannot write the run log");
    if (c->events && fputs("t,event,detail\n", c->events) < 0)
        return drl_err_set(err, DRL_EIO, "field run: cannot write the event log");

    drl_err e;
    link_st L = {0, 0, 0, c->backoff_min, "no answer"};
    double t_ok = 0;
    drl_status st = d->ops->open(d, &e);
    if (st == DRL_OK) {
        L.connected = 1;
        event(&S, 0, "connect", "%s driver ready", d->ops->name);
    } else if (st == DRL_EIO) {
        event(&S, 0, "fault", "%s", e.msg);
        snprintf(L.why, sizeof L.why, "%s", e.msg);
        r->lost++;
        L.t_retry = L.backoff;
        L.backoff = fmin(2 * L.backoff, c->backoff_max);
    } else {
        return drl_err_set(err, st, "%s", e.msg);
    }
    double sens[DRL_NCOLS], last[DRL_NCOLS], sig[DRL_NCOLS];
    for (int i = 0; i < DRL_NCOLS; i++) sens[i] = last[i] = NAN;
    double since[DRL_FIELD_MAXRULES];
    int fired[DRL_FIELD_MAXRULES], rule_safe = -1;
    for (int i = 0; i < DRL_FIELD_MAXRULES; i++) { since[i] = -1; fired[i] = 0; }
    int rh = 0, was_clamp = 0, was_slew = 0, have_data = 0;
    /* the last read and write faults, for their limit */
    repeat_st rbad = {"", 0, 0}, wbad = {"", 0, 0};
    int ending = 0;                /* 1: the safe action to the end */
    double t_end_start = 0, t_good = -1;
    /* when the readings last changed, and the last fresh data: a source
     * that answers but whose data never moves is not alive */
    double t_moved = -1, t_fresh = 0;
    drl_field_end end = DRL_END_GOAL;
    char why[320] = "";
    double t0 = drl_mono(), t_sync = t0, feed = 0, rpm = 0;
    long k = 0;
    double t = 0;
    for (;; k++) {
        double late = 0;
        t = (double)k * period;
        if (d->realtime) {
            double target = t0 + t / c->speed;
            double now = drl_mono();
            if (now < target) {
                sleep_until(target);
                now = drl_mono();
            } else if (now - target >= period / c->speed) {
                /* a period overran (a slow answer, a stall): no burst of
                 * catch-up periods on old data; go on from the period
                 * the clock is in, and say how many were lost */
                long kn = (long)floor((now - t0) * c->speed / period);
                if (kn > k) {
                    event(&S, t, "overrun", "%ld control period%s missed",
                          kn - k, kn - k == 1 ? "" : "s");
                    r->missed += kn - k;
                    k = kn;
                    t = (double)k * period;
                    target = t0 + t / c->speed;
                }
            }
            late = now - target;
            if (c->late && r->nlate < c->late_cap) c->late[r->nlate++] = late;
        }
        r->periods++;
        if (!ending && c->stop && *c->stop) {
            ending = 1;
            end = DRL_END_OPERATOR;
            snprintf(why, sizeof why, "operator stop");
            event(&S, t, "stop", "operator stop: the safe action, then the end");
        }
        /* the connection: back-off between attempts */
        if (!L.connected && t + 1e-9 >= L.t_retry) {
            st = d->ops->open(d, &e);
            if (st == DRL_OK) {
                L.connected = 1;
                r->reconnects++;
                event(&S, t, "reconnect", "%s driver back after %.2f s; control "
                      "resumes only on fresh data", d->ops->name, t - L.t_lost);
            } else {
                snprintf(L.why, sizeof L.why, "%s", e.msg);
                L.t_retry = t + L.backoff;
                L.backoff = fmin(2 * L.backoff, c->backoff_max);
            }
        }
        /* no connection: counted from the last answer, so a link that
         * connects and then fails at every read gives up too (a wait of
         * exactly give_up is still within it: t is k periods, and
         * k * 0.02 - j * 0.02 can come out a hair over) */
        if (t - t_ok > c->give_up + 1e-9 && !L.connected) {
            end = DRL_END_FAULT;
            snprintf(why, sizeof why, "no connection for %.1f s: %s", t - t_ok,
                     L.why);
            break;
        }
        /* a drill that answers but gives no fresh data (exceptions, a
         * frozen heartbeat, not ready, a link that drops after every
         * answer) is lost too: the safe action, then the end */
        if (t - t_fresh > c->give_up + 1e-9 && !ending) {
            ending = 1;
            end = DRL_END_FAULT;
            snprintf(why, sizeof why, "no fresh data for %.1f s%s%s", t - t_fresh,
                     rbad.msg[0] ? ": " : "", rbad.msg);
            event(&S, t, "fault", "%s: the safe action, then the end", why);
        }
        int fresh = 0;
        if (L.connected) {
            /* in control, a read may not outlast the watchdog: the trip
             * comes when the data is too old, not a time-out later; once
             * tripped, it takes its whole time-out to bring the data back.
             * A read cut short so keeps the link (its reply is owed, taken
             * in by the next request): a reply late for the watchdog is
             * not a lost PLC */
            d->io_deadline = d->realtime && have_data && !g->safe
                ? t0 + (g->t_fresh + g->c.watchdog) / c->speed : 0;
            d->io_cut = 0;
            st = d->ops->read(d, t, sens, &fresh, &e);
            if (st == DRL_ESTOP) {
                end = DRL_END_SOURCE;
                snprintf(why, sizeof why, "%s", e.msg);
                break;
            }
            if (st == DRL_EIO) {
                link_lost(&S, &L, d, t, e.msg);
                fresh = 0;
            } else if (st) {
                /* each new complaint, and a repeated one once a second */
                fault_limited(&S, &rbad, t, d->io_cut ? "the watchdog expired "
                              "before the reply: " : "bad reading: ", e.msg);
                fresh = 0;
            } else {
                rbad.msg[0] = 0;
                rbad.n = 0;
                t_ok = t;
                L.backoff = c->backoff_min;
            }
        }
        if (fresh) {
            /* rn from rop and rpm when the drill gives no rn (a NaN
             * from a drill that does is a fault, not a gap to fill) */
            if (d->derive_rn && isfinite(sens[6]) && isfinite(sens[5]))
                sens[8] = sens[5] > 0 ? sens[6] * 12.0 / 60.0 / sens[5] : 0;
            if (have_data && memcmp(last + 1, sens + 1, sizeof last - sizeof last[0]))
                t_moved = t;
            memcpy(last, sens, sizeof last);
            have_data = 1;
            t_fresh = t;
        }
        /* a stale period is judged on the last good data: its age trips
         * the watchdog, not the NaN of a reading that never came */
        const double *use = last;
        double rpm_cmd = c->rpm_sched
            ? drl_sched_at(c->rpm_sched, c->rpm_sched->by_depth ? last[1] : t, &rh)
            : c->rpm_set;
        /* the rules, on the live signals */
        memcpy(sig, use, sizeof sig);
        sig[0] = t;
        sig[2] = feed;
        sig[4] = rpm;
        sig[9] = ctl->sup.mode;
        int rule_on = 0;
        for (int i = 0; i < c->nrules && have_data; i++) {
            const drl_rule *ru = &c->rules[i];
            double v = drl_cond_eval(&ru->cond, sig);
            if (!(v != 0)) {
                since[i] = -1;
                fired[i] = 0;
                continue;
            }
            if (since[i] < 0) since[i] = t;
            if (t - since[i] + 1e-9 < ru->hold) continue;
            if (ru->act == DRL_RULE_SAFE) rule_on = 1;
            if (fired[i]) continue;
            fired[i] = 1;
            r->rules_fired++;
            const char *what = ru->act == DRL_RULE_WARN ? "warn"
                               : ru->act == DRL_RULE_SAFE ? "interlock" : "stop";
            event(&S, t, what, "rule: %s", ru->text);
            if (ru->act != DRL_RULE_WARN && !g->safe) {
                drl_guard_trip(g, t, 0);
                r->trips++;
                rule_safe = i;
            }
            if (ru->act == DRL_RULE_STOP && !ending) {
                ending = 1;
                end = DRL_END_INTERLOCK;
                snprintf(why, sizeof why, "rule: %s", ru->text);
            }
        }
        if (rule_safe >= 0 && !rule_on && !fired[rule_safe]) rule_safe = -1;
        if (ending && !g->safe) drl_guard_trip(g, t, 0);
        if (ending && t_end_start == 0) t_end_start = t > 0 ? t : 1e-9;
        /* back to control after a trip: fresh, good data for a while,
         * and alive: a heartbeat that moves, or readings that moved since
         * the trip and lately (unchanged data that still reads is a PLC
         * stuck on its last values, not a drill) */
        int live = fresh == DRL_FRESH_LIVE ||
                   (fresh && t_moved > g->t_trip && t - t_moved <= g->c.watchdog);
        if (g->safe && !ending && rule_safe < 0 && r->trips && have_data) {
            if (drl_guard_good(g, t, use, live)) {
                if (t_good < 0) t_good = t;
                if (t - t_good + 1e-9 >= c->rearm_after &&
                    drl_guard_rearm(g, t, use, live)) {
                    drl_ctl_reset(ctl);
                    event(&S, t, "rearm", "data good for %.2f s: control resumes",
                          t - t_good);
                    t_good = -1;
                }
            } else {
                t_good = -1;
            }
        }
        int was_safe = g->safe;
        double ctl_feed = NAN;
        int ev = 0;
        if (!have_data) {
            /* nothing to control on yet: the drill stays at rest, and no
             * data within the watchdog period is a fault like any other */
            feed = rpm = 0;
            if (t > g->c.watchdog && !ending && !r->trips) {
                r->trips++;
                drl_guard_trip(g, t, DRL_EV_WATCHDOG);
                event(&S, t, "interlock", "watchdog: no sensor data since the "
                      "start; the safe action");
                if (c->stop_on_trip) {
                    ending = 1;
                    end = DRL_END_INTERLOCK;
                    snprintf(why, sizeof why, "interlock: no sensor data");
                    t_end_start = t > 0 ? t : 1e-9;
                }
            }
        } else {
            if (!g->safe) ctl_feed = drl_ctl_step(ctl, use[8], use[7]);
            ev = drl_guard_step(g, t, use, fresh, ctl_feed, rpm_cmd, &feed, &rpm);
        }
        if ((ev & DRL_EV_SAFE) && !was_safe) {
            char b[96];
            r->trips++;
            int sgn = g->why_signal;
            if (sgn >= 0)
                event(&S, t, "interlock", "%s = %g; the safe action", trip_text(g, b, sizeof b),
                      use[sgn]);
            else
                event(&S, t, "interlock", "%s; the safe action", trip_text(g, b, sizeof b));
            if (c->stop_on_trip && !ending) {
                ending = 1;
                end = DRL_END_INTERLOCK;
                snprintf(why, sizeof why, "interlock: %s", b);
                t_end_start = t > 0 ? t : 1e-9;
            }
        }
        int cl = (ev & DRL_EV_CLAMP) != 0, sl = (ev & DRL_EV_SLEW) != 0;
        if (cl && !was_clamp) event(&S, t, "limit", "command clamped to its hard limits");
        if (sl && !was_slew && !g->safe) event(&S, t, "limit", "command slew-limited");
        was_clamp = cl;
        was_slew = sl;
        int written = 0;
        if (L.connected) {
            /* a reply still owed to a cut read: waited for until the
             * watchdog's expiry in control, for its own time-out once the
             * safe action is in force (its command must go out) */
            d->io_deadline = d->realtime && have_data && !g->safe
                ? t0 + (g->t_fresh + g->c.watchdog) / c->speed : 0;
            d->io_cut = 0;
            st = d->ops->write(d, t, feed, rpm, !g->safe, &e);
            if (st == DRL_EIO) {
                link_lost(&S, &L, d, t, e.msg);
            } else if (st) {
                /* a PLC that refuses every write: once a second */
                fault_limited(&S, &wbad, t, d->io_cut ? "write: the watchdog "
                              "expired before the reply: " : "write: ", e.msg);
            } else {
                written = 1;
                wbad.msg[0] = 0;
                wbad.n = 0;
            }
        }
        /* the log */
        drl_row row;
        row.t = t;
        row.depth = use[1];
        row.feed_cmd = feed;
        row.feed = use[3];
        row.rpm_cmd = rpm;
        row.rpm = use[5];
        row.rop = use[6];
        row.prot = use[7];
        row.rn = use[8];
        row.mode = ctl->sup.mode;
        row.mse = d->plant ? drl_mse(d->plant, use[3], use[5], use[7], use[6]) : NAN;
        if (c->log) {
            char line[400];
            snprintf(line, sizeof line,
                     "%.4f,%.6f,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%.5f,%d,%.7g,%.3f,"
                     "%d,%d,%d,%.3f\n", row.t, row.depth, row.feed_cmd, row.feed,
                     row.rpm_cmd, row.rpm, row.rop, row.prot, row.rn, (int)row.mode,
                     row.mse, ctl_feed, g->safe, fresh != 0, written, late * 1e3);
            if (fputs(line, c->log) < 0) S.io_bad = 1;
        }
        if (c->log && fflush(c->log)) S.io_bad = 1;
        if (c->events && fflush(c->events)) S.io_bad = 1;
        if (c->sink && c->sink(c->sink_ctx, &row)) S.io_bad = 1;
        if (S.io_bad) {
            /* the logs are the record of a field run: no log, no run */
            end = DRL_END_FAULT;
            snprintf(why, sizeof why, "the logs cannot be written");
            break;
        }
        double now = drl_mono();
        if (now - t_sync >= 1.0) {
            sync_logs(&S);
            t_sync = now;
        }
        r->t_end = t;
        if (isfinite(use[1])) r->depth_end = use[1];
        if (ending) {
            /* the end: the safe action until it is done, or finish s */
            double goal = g->c.safe == DRL_SAFE_RETRACT ? g->c.retract_feed
                          : g->c.safe == DRL_SAFE_RAMP ? 0 : feed;
            if (fabs(feed - goal) < 1e-9 || t - t_end_start >= c->finish ||
                !L.connected)
                break;
            continue;
        }
        int goal_depth = c->depth_stop > 0 && isfinite(use[1]) && use[1] >= c->depth_stop;
        if (goal_depth || t + 1e-9 >= c->t_max) {
            snprintf(why, sizeof why, goal_depth ? "depth %.3f ft reached"
                     : "time %.2f s reached", goal_depth ? use[1] : t);
            event(&S, t, "end", "%s: the safe action to finish", why);
            ending = 1;
            end = DRL_END_GOAL;
            t_end_start = t > 0 ? t : 1e-9;
            drl_guard_trip(g, t, 0);
        }
    }
    r->end = end;
    snprintf(r->why, sizeof r->why, "%s", why);
    r->switches = ctl->sup.switches;
    event(&S, t, "done", "%s", why);
    sync_logs(&S);
    if (L.connected) d->ops->close(d);
    if (S.io_bad)
        return drl_err_set(err, DRL_EIO, "field run: the logs cannot be written "
                           "(%s)", strerror(errno));
    return DRL_OK;
}
