/* test_par.c - drl_par_map: results in item order for any number of
 * threads, the lowest failure whatever ran first, a stop, the slices, and
 * three ranks (threads standing in for processes, through a transport of
 * their own) that end with the same numbers */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "par/drl_par.h"

typedef struct {
    int fail_a, fail_b;      /* items that fail (-1: none) */
    int nworkers;            /* the bound on worker numbers */
    int ran[512];            /* how often each item ran */
    int bad_worker;
    volatile sig_atomic_t *stop;
    int stop_at;             /* raise *stop when this item runs */
    pthread_mutex_t mu;
} itemctx;

typedef struct {
    int item;
    double value;
} result;

/* work that takes a while and differs by item, so threads interleave */
static double busy(int i)
{
    double x = 0;
    for (int k = 0; k < 2000 + 300 * (i % 7); k++) x += 1.0 / (k + i + 1.0);
    return x;
}

static drl_status item(void *p, int i, int worker, void *out, drl_err *err)
{
    itemctx *c = p;
    result *r = out;
    pthread_mutex_lock(&c->mu);
    c->ran[i]++;
    if (worker < 0 || worker >= c->nworkers) c->bad_worker = 1;
    if (c->stop && i == c->stop_at) *c->stop = 1;
    pthread_mutex_unlock(&c->mu);
    r->item = i;
    r->value = busy(i);
    if (i == c->fail_a || i == c->fail_b)
        return drl_err_set(err, DRL_EINVAL, "item %d is bad", i);
    return DRL_OK;
}

static void ctx_init(itemctx *c, int fa, int fb)
{
    memset(c, 0, sizeof *c);
    c->fail_a = fa;
    c->fail_b = fb;
    c->stop_at = -1;
    pthread_mutex_init(&c->mu, NULL);
}

static void results_come_back_in_item_order_for_any_thread_count(void **state)
{
    (void)state;
    static const int ns[] = {0, 1, 7, 100};
    static const int jobs[] = {1, 2, 4, 8};
    for (size_t a = 0; a < 4; a++)
        for (size_t b = 0; b < 4; b++) {
            int n = ns[a];
            drl_par p = {.jobs = jobs[b]};
            itemctx c;
            ctx_init(&c, -1, -1);
            c.nworkers = drl_par_workers(&p, n);
            assert_true(c.nworkers >= 1 && c.nworkers <= jobs[b]);
            result out[100];
            drl_err e;
            assert_int_equal(drl_par_map(&p, n, sizeof *out, item, &c, out,
                                         NULL, NULL, &e), DRL_OK);
            assert_false(c.bad_worker);
            for (int i = 0; i < n; i++) {
                assert_int_equal(c.ran[i], 1);
                assert_int_equal(out[i].item, i);
                assert_true(out[i].value == busy(i));
            }
        }
}

static void the_lowest_failure_is_reported_whatever_the_threads(void **state)
{
    (void)state;
    for (int jobs = 1; jobs <= 4; jobs++)
        for (int rep = 0; rep < 5; rep++) {
            drl_par p = {.jobs = jobs};
            itemctx c;
            ctx_init(&c, 40, 13);
            c.nworkers = drl_par_workers(&p, 60);
            result out[60];
            drl_err e;
            assert_int_equal(drl_par_map(&p, 60, sizeof *out, item, &c, out,
                                         NULL, NULL, &e), DRL_EINVAL);
            assert_string_equal(e.msg, "item 13 is bad");
            /* every item below the failure ran: its error is the first */
            for (int i = 0; i < 13; i++) assert_int_equal(c.ran[i], 1);
        }
}

static void a_stop_ends_the_map_with_estop(void **state)
{
    (void)state;
    for (int jobs = 1; jobs <= 3; jobs++) {
        volatile sig_atomic_t flag = 0;
        drl_par p = {.jobs = jobs, .stop = &flag};
        itemctx c;
        ctx_init(&c, -1, -1);
        c.stop = &flag;
        c.stop_at = 5;
        c.nworkers = drl_par_workers(&p, 200);
        result out[200];
        drl_err e;
        assert_int_equal(drl_par_map(&p, 200, sizeof *out, item, &c, out, NULL,
                                     NULL, &e), DRL_ESTOP);
        int ran = 0;
        for (int i = 0; i < 200; i++) ran += c.ran[i];
        assert_true(ran < 200);
    }
}

static void slices_cover_every_item_once(void **state)
{
    (void)state;
    for (int n = 0; n < 40; n++)
        for (int size = 1; size <= 7; size++) {
            int next = 0;
            for (int r = 0; r < size; r++) {
                int lo, hi;
                drl_par_slice(n, r, size, &lo, &hi);
                assert_int_equal(lo, next);
                assert_true(hi >= lo && hi - lo <= n / size + 1);
                next = hi;
            }
            assert_int_equal(next, n);
        }
}

/* called on the workers' threads: it counts, the test asserts after */
static int ticks, last_done, tick_bad;
static void tick(void *p, int done, int total)
{
    (void)p;
    if (total != 30 || done != last_done + 1) tick_bad = 1; /* under the lock */
    last_done = done;
    ticks++;
}

static void progress_ticks_once_an_item_in_order(void **state)
{
    (void)state;
    drl_par p = {.jobs = 3};
    itemctx c;
    ctx_init(&c, -1, -1);
    c.nworkers = 3;
    result out[30];
    drl_err e;
    ticks = last_done = 0;
    assert_int_equal(drl_par_map(&p, 30, sizeof *out, item, &c, out, tick, NULL,
                                 &e), DRL_OK);
    assert_int_equal(ticks, 30);
    assert_false(tick_bad);
}

/* ---- three ranks as threads: a transport through shared memory */

enum { NR = 3 };
typedef struct {
    pthread_barrier_t bar;
    char *buf[NR];
    int flag;
} wire;

typedef struct {
    wire *w;
    int rank;
} end;

static int t_allgather(void *ctx, void *buf, int n, size_t rec, char *msg,
                       size_t ml)
{
    (void)msg;
    (void)ml;
    end *me = ctx;
    wire *w = me->w;
    w->buf[me->rank] = buf;
    pthread_barrier_wait(&w->bar);
    /* take every other rank's slice into this rank's buffer */
    for (int r = 0; r < NR; r++) {
        if (r == me->rank) continue;
        int lo, hi;
        drl_par_slice(n, r, NR, &lo, &hi);
        memcpy((char *)buf + (size_t)lo * rec, w->buf[r] + (size_t)lo * rec,
               (size_t)(hi - lo) * rec);
    }
    pthread_barrier_wait(&w->bar);
    return 0;
}

static int t_bcast(void *ctx, int *v, char *msg, size_t ml)
{
    (void)msg;
    (void)ml;
    end *me = ctx;
    if (me->rank == 0) me->w->flag = *v;
    pthread_barrier_wait(&me->w->bar);
    *v = me->w->flag;
    pthread_barrier_wait(&me->w->bar);
    return 0;
}

typedef struct {
    end e;
    drl_par_net net;
    int fail;
    drl_status st;
    drl_err err;
    result out[50];
    int ran;
} rankrun;

static void *rank_main(void *p)
{
    rankrun *rr = p;
    rr->net = (drl_par_net){rr->e.rank, NR, t_allgather, t_bcast, &rr->e};
    drl_par par = {.jobs = 2, .net = &rr->net};
    itemctx c;
    ctx_init(&c, rr->fail, -1);
    c.nworkers = drl_par_workers(&par, 50);
    rr->st = drl_par_map(&par, 50, sizeof(result), item, &c, rr->out, NULL,
                         NULL, &rr->err);
    for (int i = 0; i < 50; i++) rr->ran += c.ran[i];
    return NULL;
}

static void three_ranks_end_with_every_result_and_the_same_failure(void **state)
{
    (void)state;
    for (int pass = 0; pass < 2; pass++) {
        wire w;
        memset(&w, 0, sizeof w);
        pthread_barrier_init(&w.bar, NULL, NR);
        rankrun rr[NR];
        pthread_t th[NR];
        memset(rr, 0, sizeof rr);
        for (int r = 0; r < NR; r++) {
            rr[r].e = (end){&w, r};
            rr[r].fail = pass ? 31 : -1; /* item 31 is rank 1's (31 % 3: dealt round robin) */
            pthread_create(&th[r], NULL, rank_main, &rr[r]);
        }
        for (int r = 0; r < NR; r++) pthread_join(th[r], NULL);
        pthread_barrier_destroy(&w.bar);
        int total = 0;
        for (int r = 0; r < NR; r++) {
            total += rr[r].ran;
            if (!pass) {
                assert_int_equal(rr[r].st, DRL_OK);
                for (int i = 0; i < 50; i++) {
                    assert_int_equal(rr[r].out[i].item, i);
                    assert_true(rr[r].out[i].value == busy(i));
                }
            } else {
                assert_int_equal(rr[r].st, DRL_EINVAL);
                assert_string_equal(rr[r].err.msg, "rank 1: item 31 is bad");
            }
        }
        /* each item ran on one rank only (all of them, without a failure) */
        if (!pass) assert_int_equal(total, 50);
        else assert_true(total <= 50);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(results_come_back_in_item_order_for_any_thread_count),
        cmocka_unit_test(the_lowest_failure_is_reported_whatever_the_threads),
        cmocka_unit_test(a_stop_ends_the_map_with_estop),
        cmocka_unit_test(slices_cover_every_item_once),
        cmocka_unit_test(progress_ticks_once_an_item_in_order),
        cmocka_unit_test(three_ranks_end_with_every_result_and_the_same_failure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
