/* pool.c - drl_par_map: items over threads, and over ranks through the
 * program's transport.  Each item's record is its error and its result,
 * side by side, so one gather carries both and every rank picks the same
 * first failure. */
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT */
#include <limits.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "par/drl_par.h"

/* the record's error part, padded so the result after it stays aligned
 * for any type */
#define HDR ((sizeof(drl_err) + 15) / 16 * 16)

void drl_par_slice(int n, int rank, int size, int *lo, int *hi)
{
    if (size < 1) size = 1;
    int q = n / size, r = n % size;
    *lo = rank * q + (rank < r ? rank : r);
    *hi = *lo + q + (rank < r);
}

int drl_par_cpus(void)
{
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) {
        int c = CPU_COUNT(&set);
        if (c >= 1) return c;
    }
    long c = sysconf(_SC_NPROCESSORS_ONLN);
    return c >= 1 && c < INT_MAX ? (int)c : 1;
}

static void my_slice(const drl_par *p, int n, int *lo, int *hi)
{
    if (p && p->net) drl_par_slice(n, p->net->rank, p->net->size, lo, hi);
    else {
        *lo = 0;
        *hi = n;
    }
}

/* Items are dealt to the ranks round robin, their records laid out by
 * rank (drl_par_slice's blocks, which the transport gathers): the record
 * (slot) of item i, the item of this rank's slot s, the rank of item i.
 * Without ranks, slot and item are one. */
static int slot_of(const drl_par_net *net, int n, int i)
{
    if (!net || net->size < 2) return i;
    int lo, hi;
    drl_par_slice(n, i % net->size, net->size, &lo, &hi);
    return lo + i / net->size;
}

static int item_of(const drl_par_net *net, int n, int s)
{
    if (!net || net->size < 2) return s;
    int lo, hi;
    drl_par_slice(n, net->rank, net->size, &lo, &hi);
    return net->rank + (s - lo) * net->size;
}

int drl_par_workers(const drl_par *p, int n)
{
    int lo, hi;
    my_slice(p, n, &lo, &hi);
    int w = p && p->jobs > 1 ? p->jobs : 1;
    if (w > DRL_PAR_MAX) w = DRL_PAR_MAX;
    if (w > hi - lo) w = hi - lo;
    return w < 1 ? 1 : w;
}

drl_status drl_par_agree(const drl_par *p, int *v, drl_err *err)
{
    const drl_par_net *net = p ? p->net : NULL;
    char msg[200] = "";
    if (net && net->bcast_int(net->ctx, v, msg, sizeof msg))
        return drl_err_set(err, DRL_EIO, "par: %s", msg);
    return DRL_OK;
}

typedef struct {
    const drl_par *p;
    drl_par_fn fn;
    void *ctx;
    /* with ranks: n records (error, then result); alone: the results go
     * straight to out and only the lowest failure is kept */
    char *buf, *out;
    size_t stride, rec;
    const drl_par_net *net;
    int n, next, hi, halt, done, total; /* next, hi: slots */
    int failed_at;
    drl_err fail;
    drl_par_tick tick;
    void *tick_ctx;
    pthread_mutex_t mu;
} job;

typedef struct {
    job *j;
    int worker;
} seat;

static drl_err *rec_err(const job *j, int i)
{
    return (drl_err *)(void *)(j->buf + (size_t)i * j->stride);
}

static void *work(void *arg)
{
    seat *s = arg;
    job *j = s->j;
    for (;;) {
        pthread_mutex_lock(&j->mu);
        int slot = j->next;
        int stop = j->p && j->p->stop && *j->p->stop;
        if (slot >= j->hi || j->halt || stop) {
            pthread_mutex_unlock(&j->mu);
            break;
        }
        j->next++;
        pthread_mutex_unlock(&j->mu);
        int i = item_of(j->net, j->n, slot);
        drl_err local, *e = j->buf ? rec_err(j, slot) : &local;
        void *o = j->buf ? (char *)e + HDR : j->out + (size_t)i * j->rec;
        e->code = DRL_OK;
        e->msg[0] = 0;
        memset(o, 0, j->rec);
        drl_status st = j->fn(j->ctx, i, s->worker, o, e);
        e->code = st; /* a bare status too */
        pthread_mutex_lock(&j->mu);
        if (st) {
            j->halt = 1; /* hand out no more: the failure is known */
            if (i < j->failed_at) {
                j->failed_at = i;
                j->fail = *e;
            }
        }
        j->done++;
        if (j->tick) j->tick(j->tick_ctx, j->done, j->total);
        pthread_mutex_unlock(&j->mu);
    }
    return NULL;
}

/* the workers of a map: this thread and nw - 1 more */
static void run_workers(job *j, int nw)
{
    pthread_t th[DRL_PAR_MAX];
    seat seats[DRL_PAR_MAX];
    if (nw > DRL_PAR_MAX) nw = DRL_PAR_MAX;
    int started = 0;
    for (int w = 1; w < nw; w++) {
        seats[w] = (seat){j, w};
        /* a thread the system refuses is work the others do */
        if (pthread_create(&th[started], NULL, work, &seats[w]) == 0) started++;
    }
    seats[0] = (seat){j, 0};
    work(&seats[0]);
    for (int t = 0; t < started; t++) pthread_join(th[t], NULL);
}

drl_status drl_par_map(const drl_par *p, int n, size_t rec, drl_par_fn fn,
                       void *ctx, void *out, drl_par_tick tick,
                       void *tick_ctx, drl_err *err)
{
    if (n < 0) return drl_err_set(err, DRL_EINVAL, "par: %d items", n);
    const drl_par_net *net = p ? p->net : NULL;
    char msg[200] = "";
    if (net) { /* rank 0 decides whether this map runs at all */
        int stop = p->stop && *p->stop;
        drl_status st = drl_par_agree(p, &stop, err);
        if (st) return st;
        if (stop) return drl_err_set(err, DRL_ESTOP, "interrupted");
    }
    if (n == 0) return DRL_OK;
    job j;
    memset(&j, 0, sizeof j);
    j.p = p;
    j.fn = fn;
    j.ctx = ctx;
    j.rec = rec;
    j.out = out;
    j.net = net;
    j.n = n;
    j.failed_at = INT_MAX;
    int lo;
    my_slice(p, n, &lo, &j.hi);
    j.next = lo;
    j.total = j.hi - lo;
    j.tick = tick;
    j.tick_ctx = tick_ctx;
    if (net) {
        /* the records travel: one allocation a map (alone, none) */
        j.stride = HDR + (rec + 15) / 16 * 16;
        if ((size_t)n > SIZE_MAX / j.stride)
            return drl_err_set(err, DRL_ENOMEM, "par: %d items of %zu bytes",
                               n, rec);
        j.buf = calloc((size_t)n, j.stride);
        if (!j.buf) return drl_err_set(err, DRL_ENOMEM, "par: out of memory");
        /* a record no one ran (a stop) says so */
        for (int i = 0; i < n; i++) {
            drl_err *e = rec_err(&j, i);
            e->code = DRL_ESTOP;
            snprintf(e->msg, sizeof e->msg, "interrupted");
        }
    }
    pthread_mutex_init(&j.mu, NULL);
    run_workers(&j, drl_par_workers(p, n));
    pthread_mutex_destroy(&j.mu);
    if (!net) {
        if (j.failed_at != INT_MAX)
            return drl_err_set(err, j.fail.code, "%s", j.fail.msg);
        if (j.done < j.total) return drl_err_set(err, DRL_ESTOP, "interrupted");
        return DRL_OK;
    }
    if (net->allgather(net->ctx, j.buf, n, j.stride, msg, sizeof msg)) {
        free(j.buf);
        return drl_err_set(err, DRL_EIO, "par: %s", msg);
    }
    drl_status st = DRL_OK;
    for (int i = 0; i < n; i++) {
        drl_err *e = rec_err(&j, slot_of(net, n, i));
        if (e->code != DRL_OK) {
            if (e->code == DRL_ESTOP)
                st = drl_err_set(err, DRL_ESTOP, "%s", e->msg);
            else
                st = drl_err_set(err, e->code, "rank %d: %s", i % net->size,
                                 e->msg);
            break;
        }
        if (out) memcpy((char *)out + (size_t)i * rec, (char *)e + HDR, rec);
    }
    free(j.buf);
    return st;
}
