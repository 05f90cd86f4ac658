/* test_mbtcp.c - the Modbus TCP client's cut-off: a read cut short by the
 * caller (a field run's watchdog) keeps the link with its reply owed; the
 * next transaction takes in exactly that reply and drops it; a reply that
 * answers no request, or none by the owed request's own deadline, closes
 * the link as before.
 *
 * The client talks to a peer thread over a socketpair: for each exchange
 * the peer reads one request, waits as told, and answers it (the
 * transaction id copied from the request, shifted when told). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <pthread.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "field/drl_field.h"

#define MAXX 4

typedef struct {
    int fd, n;
    int delay_ms[MAXX];
    int tid_shift[MAXX];
    int answer[MAXX];      /* 0: no reply */
    uint16_t value[MAXX];  /* the register a read gives */
    uint8_t req[MAXX][260];
} peer;

static int read_n(int fd, uint8_t *b, int n)
{
    int got = 0;
    while (got < n) {
        ssize_t r = read(fd, b + got, (size_t)(n - got));
        if (r <= 0) return -1;
        got += (int)r;
    }
    return 0;
}

static void *peer_main(void *arg)
{
    peer *p = arg;
    for (int k = 0; k < p->n; k++) {
        uint8_t *q = p->req[k];
        if (read_n(p->fd, q, 7)) break;
        int len = q[4] << 8 | q[5];
        if (read_n(p->fd, q + 7, len - 1)) break;
        if (!p->answer[k]) continue;
        uint8_t f[16];
        int tid = ((q[0] << 8 | q[1]) + p->tid_shift[k]) & 0xFFFF, n;
        f[0] = (uint8_t)(tid >> 8);
        f[1] = (uint8_t)tid;
        f[2] = f[3] = 0;
        f[6] = q[6];
        f[7] = q[7];
        if (q[7] == 3 || q[7] == 4) {   /* one register */
            f[8] = 2;
            f[9] = (uint8_t)(p->value[k] >> 8);
            f[10] = (uint8_t)p->value[k];
            n = 11;
        } else {                        /* a write: its echo */
            memcpy(f + 8, q + 8, 4);
            n = 12;
        }
        f[4] = 0;
        f[5] = (uint8_t)(n - 6);
        if (p->delay_ms[k]) usleep((useconds_t)p->delay_ms[k] * 1000);
        if (send(p->fd, f, (size_t)n, MSG_NOSIGNAL) < 0) break;
    }
    return NULL;
}

typedef struct {
    int sv[2];
    pthread_t th;
    peer p;
    drl_mbtcp c;
} rig;

static void rig_up(rig *r)
{
    memset(r, 0, sizeof *r);
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, r->sv), 0);
    drl_mbtcp_init(&r->c);
    r->c.fd = r->sv[0];
    r->c.unit = 1;
    r->p.fd = r->sv[1];
}

static void rig_go(rig *r)
{
    assert_int_equal(pthread_create(&r->th, NULL, peer_main, &r->p), 0);
}

static void rig_down(rig *r)
{
    pthread_join(r->th, NULL);
    if (r->c.fd >= 0) close(r->c.fd);
    close(r->sv[1]);
}

/* a read of one register cut off 20 ms in: the link stands, the reply
 * owed, and nothing waited for past the cut-off */
static void cut_read(rig *r, double deadline)
{
    uint16_t v = 0;
    drl_err e;
    double t0 = drl_mono();
    r->c.cut = t0 + 0.02;
    assert_int_equal(drl_mbtcp_read(&r->c, 4, 0, 1, &v, NULL, deadline, &e), DRL_EPARSE);
    double took = drl_mono() - t0;
    assert_true(took >= 0.019 && took < 0.07);
    assert_true(r->c.fd >= 0 && r->c.owed && r->c.cut_off);
    assert_non_null(strstr(e.msg, "cut off"));
    r->c.cut = 0;
}

static void a_read_cut_off_keeps_the_link_and_drops_its_late_reply(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 3;
    r.p.answer[0] = r.p.answer[1] = r.p.answer[2] = 1;
    r.p.delay_ms[0] = 80;
    r.p.value[0] = 111;
    r.p.value[2] = 222;
    rig_go(&r);
    cut_read(&r, drl_mono() + 0.5);
    drl_err e;
    uint16_t w = 5, v = 0;
    /* the period's write takes the late reply in first */
    assert_int_equal(drl_mbtcp_write(&r.c, 6, 0, 1, &w, drl_mono() + 1, &e), DRL_OK);
    assert_false(r.c.owed);
    /* the read after it reads its own reply, not the late one */
    assert_int_equal(drl_mbtcp_read(&r.c, 4, 0, 1, &v, NULL, drl_mono() + 1, &e), DRL_OK);
    assert_int_equal(v, 222);
    rig_down(&r);
    assert_int_equal(r.p.req[1][7], 6);
    assert_int_equal((r.p.req[1][0] << 8 | r.p.req[1][1]), (r.p.req[0][0] << 8 | r.p.req[0][1]) + 1);
}

static void a_late_reply_of_another_transaction_answers_nothing_and_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 1;
    r.p.answer[0] = 1;
    r.p.delay_ms[0] = 60;
    r.p.tid_shift[0] = 3;
    rig_go(&r);
    cut_read(&r, drl_mono() + 0.5);
    drl_err e;
    uint16_t w = 5;
    assert_int_equal(drl_mbtcp_write(&r.c, 6, 0, 1, &w, drl_mono() + 1, &e), DRL_EIO);
    assert_true(r.c.fd < 0);
    assert_false(r.c.owed);
    assert_non_null(strstr(e.msg, "answer no request"));
    rig_down(&r);
}

static void an_owed_reply_that_never_comes_is_lost_at_its_own_deadline(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 1; /* read, not answered */
    rig_go(&r);
    double t0 = drl_mono();
    cut_read(&r, t0 + 0.15);
    drl_err e;
    uint16_t w = 5;
    assert_int_equal(drl_mbtcp_write(&r.c, 6, 0, 1, &w, t0 + 5, &e), DRL_EIO);
    double took = drl_mono() - t0;
    assert_true(took >= 0.149 && took < 1.0);
    assert_non_null(strstr(e.msg, "no reply within the time-out"));
    assert_true(r.c.fd < 0);
    rig_down(&r);
}

static void a_write_waits_for_an_owed_reply_only_until_the_cut_off(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 1;
    r.p.answer[0] = 1;
    r.p.delay_ms[0] = 150;
    rig_go(&r);
    cut_read(&r, drl_mono() + 0.5);
    drl_err e;
    uint16_t w = 5;
    double t0 = drl_mono();
    r.c.cut = t0 + 0.02;
    assert_int_equal(drl_mbtcp_write(&r.c, 6, 0, 1, &w, t0 + 1, &e), DRL_EPARSE);
    assert_true(drl_mono() - t0 < 0.1);
    assert_true(r.c.fd >= 0 && r.c.owed && r.c.cut_off);
    rig_down(&r);
}

static void a_read_with_no_time_left_sends_nothing(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 0;
    rig_go(&r);
    uint16_t v;
    drl_err e;
    unsigned short tid = r.c.tid;
    r.c.cut = drl_mono() - 0.001;
    assert_int_equal(drl_mbtcp_read(&r.c, 4, 0, 1, &v, NULL, drl_mono() + 1, &e), DRL_EPARSE);
    assert_true(r.c.fd >= 0 && !r.c.owed && r.c.cut_off);
    assert_int_equal(r.c.tid, tid);
    assert_non_null(strstr(e.msg, "none sent"));
    rig_down(&r);
}

static void without_a_cut_off_a_late_reply_is_a_lost_link(void **st)
{
    (void)st;
    rig r;
    rig_up(&r);
    r.p.n = 1;
    r.p.answer[0] = 1;
    r.p.delay_ms[0] = 100;
    rig_go(&r);
    uint16_t v;
    drl_err e;
    assert_int_equal(drl_mbtcp_read(&r.c, 4, 0, 1, &v, NULL, drl_mono() + 0.03, &e), DRL_EIO);
    assert_true(r.c.fd < 0 && !r.c.cut_off);
    assert_non_null(strstr(e.msg, "no reply within the time-out"));
    rig_down(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_read_cut_off_keeps_the_link_and_drops_its_late_reply),
        cmocka_unit_test(a_late_reply_of_another_transaction_answers_nothing_and_is_lost),
        cmocka_unit_test(an_owed_reply_that_never_comes_is_lost_at_its_own_deadline),
        cmocka_unit_test(a_write_waits_for_an_owed_reply_only_until_the_cut_off),
        cmocka_unit_test(a_read_with_no_time_left_sends_nothing),
        cmocka_unit_test(without_a_cut_off_a_late_reply_is_a_lost_link),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
