/* test_enip.c - the EtherNet/IP client's frames byte by byte against frames
 * written out by hand from the specifications, every check of a reply
 * (each rejection its own test), and values through the point types.
 *
 * The client talks to a peer thread over a socketpair: the peer reads one
 * encapsulation frame for each exchange, keeps it, and answers with the
 * bytes the test wrote (the sender context copied from the request unless
 * the test is about it). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "field/drl_field.h"

#define SESSION 0x11223344u
#define MAXX 4

typedef struct {
    int fd;
    int n;                       /* exchanges */
    uint8_t rsp[MAXX][700];
    int nrsp[MAXX];
    int echo_ctx;                /* copy the request's context into the reply */
    int close_after;             /* close once the last reply is out */
    int delay_ms[MAXX];          /* wait so long before a reply */
    int bad_ctx[MAXX];           /* a reply with another sender context */
    uint8_t req[MAXX][700];
    int nreq[MAXX];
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
        if (read_n(p->fd, p->req[k], 24)) break;
        int len = p->req[k][2] | p->req[k][3] << 8;
        if (read_n(p->fd, p->req[k] + 24, len)) break;
        p->nreq[k] = 24 + len;
        if (p->echo_ctx && p->nrsp[k] >= 20) memcpy(p->rsp[k] + 12, p->req[k] + 12, 8);
        if (p->bad_ctx[k]) p->rsp[k][12] ^= 0x55;
        if (p->delay_ms[k]) usleep((useconds_t)p->delay_ms[k] * 1000);
        if (p->nrsp[k] > 0 && write(p->fd, p->rsp[k], (size_t)p->nrsp[k]) < 0) break;
    }
    if (p->close_after) shutdown(p->fd, SHUT_RDWR);
    return NULL;
}

typedef struct {
    int sv[2];
    pthread_t th;
    peer p;
    drl_enip c;
} rig;

/* a client on a registered session (slot: -1 direct) and a peer that
 * echoes the sender context */
static void rig_up(rig *r, int slot)
{
    memset(r, 0, sizeof *r);
    assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, r->sv), 0);
    drl_enip_init(&r->c);
    r->c.fd = r->sv[0];
    r->c.session = SESSION;
    r->c.slot = slot;
    r->c.timeout = 0.05;
    r->p.fd = r->sv[1];
    r->p.echo_ctx = 1;
}

static void rig_go(rig *r) { assert_int_equal(pthread_create(&r->th, NULL, peer_main, &r->p), 0); }

static void rig_down(rig *r)
{
    pthread_join(r->th, NULL);
    if (r->c.fd >= 0) close(r->c.fd);
    close(r->sv[1]);
}

static double soon(void) { return drl_mono() + 1.0; }

/* a reply frame: the header (context left 0 for the peer to fill) and
 * SendRRData's CPF around the CIP reply */
static int mk_rr(uint8_t *b, uint32_t session, const uint8_t *cip, int n)
{
    static const uint8_t cpf[16] = {0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0xB2, 0, 0, 0};
    memset(b, 0, 24);
    b[0] = 0x6F;
    b[2] = (uint8_t)(16 + n);
    b[3] = (uint8_t)((16 + n) >> 8);
    memcpy(b + 4, &session, 4); /* little-endian host */
    memcpy(b + 24, cpf, 16);
    b[24 + 14] = (uint8_t)n;
    b[24 + 15] = (uint8_t)(n >> 8);
    memcpy(b + 40, cip, (size_t)n);
    return 40 + n;
}

static void reply(rig *r, int k, const uint8_t *cip, int n)
{
    r->p.nrsp[k] = mk_rr(r->p.rsp[k], SESSION, cip, n);
    if (r->p.n < k + 1) r->p.n = k + 1;
}

static void f32le(uint8_t *b, float f) { memcpy(b, &f, 4); }

/* ------------------------------------------------ requests, by hand */

static void register_session_request_and_reply_are_as_the_spec_lays_out(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.c.session = 0;
    static const uint8_t rsp[28] = {0x65, 0, 4, 0, 0x44, 0x33, 0x22, 0x11,
                                    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                    0, 0, 0, 0, 1, 0, 0, 0};
    memcpy(r.p.rsp[0], rsp, 28);
    r.p.nrsp[0] = 28;
    r.p.n = 1;
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_register(&r.c, soon(), &e), DRL_OK);
    rig_down(&r);
    static const uint8_t want[28] = {
        0x65, 0x00, 0x04, 0x00,             /* RegisterSession, 4 bytes */
        0, 0, 0, 0,                         /* session handle 0 */
        0, 0, 0, 0,                         /* status */
        1, 0, 0, 0, 0, 0, 0, 0,             /* sender context: the first */
        0, 0, 0, 0,                         /* options */
        0x01, 0x00, 0x00, 0x00};            /* protocol version 1, flags 0 */
    assert_int_equal(r.p.nreq[0], 28);
    assert_memory_equal(r.p.req[0], want, 28);
    assert_int_equal(r.c.session, SESSION);
}

static void read_tag_in_unconnected_send_to_slot_0(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, 0);
    uint8_t cip[10] = {0xCC, 0, 0, 0, 0xCA, 0};
    f32le(cip + 6, 1234.5f);
    reply(&r, 0, cip, 10);
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_OK);
    rig_down(&r);
    assert_true(raw[0] == 1234.5);
    static const uint8_t want[64] = {
        0x6F, 0x00, 0x28, 0x00,             /* SendRRData, 40 bytes */
        0x44, 0x33, 0x22, 0x11,             /* session */
        0, 0, 0, 0,
        1, 0, 0, 0, 0, 0, 0, 0,             /* context */
        0, 0, 0, 0,
        0, 0, 0, 0,                         /* interface handle */
        0, 0,                               /* timeout */
        2, 0,                               /* two items */
        0, 0, 0, 0,                         /* Null address */
        0xB2, 0, 24, 0,                     /* Unconnected Data, 24 bytes */
        0x52, 0x02, 0x20, 0x06, 0x24, 0x01, /* Unconnected Send to the CM */
        0x00, 50,                           /* 1 ms ticks, 50 of them */
        10, 0,                              /* the embedded message: 10 bytes */
        0x4C, 0x03, 0x91, 0x04, 'F', 'e', 'e', 'd', 0x01, 0x00,
        0x01, 0x00,                         /* route path: 1 word, reserved */
        0x01, 0x00};                        /* port 1, slot 0 */
    assert_int_equal(r.p.nreq[0], 64);
    assert_memory_equal(r.p.req[0], want, 64);
}

static void an_odd_message_is_padded_and_the_ticks_fit_the_timeout(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, 3);
    r.c.timeout = 2.0; /* 2000 ms: 8 ms ticks, 250 of them */
    uint8_t cip[8] = {0xCC, 0, 0, 0, 0xC3, 0, 0x39, 0x30};
    reply(&r, 0, cip, 8);
    rig_go(&r);
    const char *nm[1] = {"Rpm"};
    drl_eip_type ty[1] = {DRL_EIP_INT};
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_OK);
    rig_down(&r);
    assert_true(raw[0] == 12345);
    /* the Read Tag is 10 bytes (Rpm padded to 4); no pad needed after it */
    const uint8_t *u = r.p.req[0] + 40;
    assert_int_equal(u[6], 3);
    assert_int_equal(u[7], 250);
    static const uint8_t rt[10] = {0x4C, 0x03, 0x91, 0x03, 'R', 'p', 'm', 0, 1, 0};
    assert_memory_equal(u + 10, rt, 10);
    static const uint8_t route[4] = {1, 0, 1, 3};
    assert_memory_equal(u + 20, route, 4);
}

static void multiple_service_packet_reads_two_tags_direct(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    uint8_t cip[30] = {0x8A, 0, 0, 0, 2, 0, 6, 0, 16, 0,
                       0xCC, 0, 0, 0, 0xCA, 0, 0, 0, 0, 0,
                       0xCC, 0, 0, 0, 0xC4, 0, 0xFE, 0xFF, 0xFF, 0xFF};
    f32le(cip + 16, 2.5f);
    reply(&r, 0, cip, 30);
    rig_go(&r);
    const char *nm[2] = {"Feed", "Rpm"};
    drl_eip_type ty[2] = {DRL_EIP_REAL, DRL_EIP_DINT};
    double raw[2];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 2, nm, ty, raw, soon(), &e), DRL_OK);
    rig_down(&r);
    assert_true(raw[0] == 2.5);
    assert_true(raw[1] == -2);
    static const uint8_t want[32] = {
        0x0A, 0x02, 0x20, 0x02, 0x24, 0x01, /* to the Message Router */
        2, 0,                               /* two services */
        6, 0, 16, 0,                        /* at 6 and 16 from the count */
        0x4C, 0x03, 0x91, 0x04, 'F', 'e', 'e', 'd', 1, 0,
        0x4C, 0x03, 0x91, 0x03, 'R', 'p', 'm', 0, 1, 0};
    assert_int_equal(r.p.nreq[0], 40 + 32);
    assert_int_equal(r.p.req[0][38], 32); /* the data item's length */
    assert_memory_equal(r.p.req[0] + 40, want, 32);
}

static void many_tags_split_into_packets_under_504_bytes(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    /* 16 tags of 40 characters: 46 bytes each, 10 fit in one packet */
    char names[16][41];
    const char *nm[16];
    drl_eip_type ty[16];
    for (int i = 0; i < 16; i++) {
        memset(names[i], 'A' + i, 40);
        names[i][40] = 0;
        nm[i] = names[i];
        ty[i] = DRL_EIP_SINT;
    }
    int per[2] = {10, 6};
    for (int k = 0; k < 2; k++) {
        uint8_t cip[200];
        int m = per[k], n = 4;
        cip[0] = 0x8A; cip[1] = cip[2] = cip[3] = 0;
        cip[n++] = (uint8_t)m; cip[n++] = 0;
        for (int i = 0; i < m; i++) {
            int o = 2 + 2 * m + 7 * i;
            cip[n++] = (uint8_t)o; cip[n++] = 0;
        }
        for (int i = 0; i < m; i++) {
            static const uint8_t sub[6] = {0xCC, 0, 0, 0, 0xC2, 0};
            memcpy(cip + n, sub, 6);
            cip[n + 6] = (uint8_t)(k * 10 + i);
            n += 7;
        }
        reply(&r, k, cip, n);
    }
    rig_go(&r);
    double raw[16];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 16, nm, ty, raw, soon(), &e), DRL_OK);
    rig_down(&r);
    for (int i = 0; i < 16; i++) assert_true(raw[i] == i);
    assert_true(r.p.nreq[0] - 40 <= 504 && r.p.nreq[1] - 40 <= 504);
    assert_int_equal(r.p.req[0][40 + 6], 10);
    assert_int_equal(r.p.req[1][40 + 6], 6);
}

static const uint8_t pccc_req_head[13] = {
    0x4B, 0x02, 0x20, 0x67, 0x24, 0x01, /* Execute PCCC to the PCCC object */
    0x07, 0xFE, 0xFF, 0x31, 0x6C, 0x72, 0x64}; /* requestor id: 7, vendor, serial */

static int pccc_reply(uint8_t *b, int tns, int sts, const uint8_t *data, int n)
{
    static const uint8_t head[11] = {0xCB, 0, 0, 0, 0x07, 0xFE, 0xFF, 0x31, 0x6C,
                                     0x72, 0x64};
    memcpy(b, head, 11);
    b[11] = 0x4F;
    b[12] = (uint8_t)sts;
    b[13] = (uint8_t)tns;
    b[14] = (uint8_t)(tns >> 8);
    if (n) memcpy(b + 15, data, (size_t)n);
    return 15 + n;
}

static void pccc_typed_read_of_n7_0(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    uint8_t cip[32], v[2] = {0xFF, 0x7F};
    reply(&r, 0, cip, pccc_reply(cip, 1, 0, v, 2));
    rig_go(&r);
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_pccc_read(&r.c, 'N', 7, 0, 1, raw, soon(), &e), DRL_OK);
    rig_down(&r);
    assert_true(raw[0] == 32767);
    uint8_t want[23];
    memcpy(want, pccc_req_head, 13);
    static const uint8_t cmd[10] = {
        0x0F, 0x00, 0x01, 0x00,             /* CMD, STS, TNS 1 */
        0xA2, 0x02,                         /* typed read, 2 bytes */
        0x07, 0x89, 0x00, 0x00};            /* file 7, type N, element 0, sub 0 */
    memcpy(want + 13, cmd, 10);
    assert_int_equal(r.p.nreq[0], 40 + 23);
    assert_memory_equal(r.p.req[0] + 40, want, 23);
}

static void pccc_typed_write_of_f8_10(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    uint8_t cip[32];
    reply(&r, 0, cip, pccc_reply(cip, 1, 0, NULL, 0));
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_pccc_write(&r.c, 'F', 8, 10, 1234.5, soon(), &e), DRL_OK);
    rig_down(&r);
    uint8_t want[27];
    memcpy(want, pccc_req_head, 13);
    static const uint8_t cmd[14] = {
        0x0F, 0x00, 0x01, 0x00,
        0xAA, 0x04,                         /* typed write, 4 bytes */
        0x08, 0x8A, 0x0A, 0x00,             /* file 8, type F, element 10, sub 0 */
        0x00, 0x50, 0x9A, 0x44};            /* 1234.5 */
    memcpy(want + 13, cmd, 14);
    assert_int_equal(r.p.nreq[0], 40 + 27);
    assert_memory_equal(r.p.req[0] + 40, want, 27);
}

static void pccc_masked_write_sets_one_bit_of_b3_0(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    uint8_t cip[32];
    reply(&r, 0, cip, pccc_reply(cip, 1, 0, NULL, 0));
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_pccc_bit(&r.c, 3, 0, 1, 1, soon(), &e), DRL_OK);
    rig_down(&r);
    static const uint8_t cmd[14] = {0x0F, 0x00, 0x01, 0x00, 0xAB, 0x02, 0x03, 0x85,
                                    0x00, 0x00, 0x02, 0x00, 0x02, 0x00};
    assert_int_equal(r.p.nreq[0], 40 + 27);
    assert_memory_equal(r.p.req[0] + 40 + 13, cmd, 14);
}

static void write_tag_carries_type_count_and_value(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    static const uint8_t cip[4] = {0xCD, 0, 0, 0};
    reply(&r, 0, cip, 4);
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_write_tag(&r.c, "Enable", DRL_EIP_BOOL, 1, soon(), &e),
                     DRL_OK);
    rig_down(&r);
    static const uint8_t want[15] = {0x4D, 0x04, 0x91, 0x06, 'E', 'n', 'a', 'b', 'l',
                                     'e', 0xC1, 0x00, 0x01, 0x00, 0x01};
    assert_int_equal(r.p.nreq[0], 40 + 15);
    assert_memory_equal(r.p.req[0] + 40, want, 15);
}

static void close_unregisters_the_session(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.p.n = 1; /* one frame in, nothing out */
    rig_go(&r);
    drl_enip_close(&r.c);
    assert_int_equal(r.c.fd, -1);
    assert_int_equal(r.c.session, 0);
    rig_down(&r);
    static const uint8_t want[8] = {0x66, 0, 0, 0, 0x44, 0x33, 0x22, 0x11};
    assert_int_equal(r.p.nreq[0], 24);
    assert_memory_equal(r.p.req[0], want, 8);
}

/* ------------------------------------------------ replies refused */

/* one Read Tag of a REAL against the reply frame f[0..n): its status, and
 * the connection's state after */
static drl_status read_against(const uint8_t *f, int n, int echo, int close_after,
                               int *open_after, drl_err *e)
{
    rig r;
    rig_up(&r, -1);
    memcpy(r.p.rsp[0], f, (size_t)n);
    r.p.nrsp[0] = n;
    r.p.n = 1;
    r.p.echo_ctx = echo;
    r.p.close_after = close_after;
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_status s = drl_enip_read_tags(&r.c, 1, nm, ty, raw, drl_mono() + 0.3, e);
    *open_after = r.c.fd >= 0;
    rig_down(&r);
    return s;
}

static int good_read_reply(uint8_t *f)
{
    uint8_t cip[10] = {0xCC, 0, 0, 0, 0xCA, 0};
    f32le(cip + 6, 7.0f);
    return mk_rr(f, SESSION, cip, 10);
}

static void expect_lost(const uint8_t *f, int n, int echo, const char *why)
{
    int open;
    drl_err e;
    drl_status s = read_against(f, n, echo, 0, &open, &e);
    if (s != DRL_EIO || open || !strstr(e.msg, why))
        fail_msg("want DRL_EIO and closed with '%s'; got %d, open %d: %s", why, s,
                 open, e.msg);
}

static void the_good_reply_reads(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f), open;
    drl_err e;
    assert_int_equal(read_against(f, n, 1, 0, &open, &e), DRL_OK);
    assert_true(open);
}

static void a_reply_to_another_command_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[0] = 0x70;
    expect_lost(f, n, 1, "command 0x0070");
}

static void an_over_long_frame_is_lost_before_it_is_read(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[2] = 0xFF;
    f[3] = 0xFF;
    expect_lost(f, n, 1, "over-long");
}

static void a_frame_cut_short_by_a_close_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    good_read_reply(f);
    int open;
    drl_err e;
    drl_status s = read_against(f, 30, 1, 1, &open, &e);
    assert_int_equal(s, DRL_EIO);
    assert_false(open);
    assert_non_null(strstr(e.msg, "truncated"));
}

static void a_frame_that_never_completes_times_out(void **st)
{
    (void)st;
    uint8_t f[64];
    good_read_reply(f);
    int open;
    drl_err e;
    double t0 = drl_mono();
    drl_status s = read_against(f, 30, 1, 0, &open, &e);
    assert_int_equal(s, DRL_EIO);
    assert_false(open);
    assert_non_null(strstr(e.msg, "within the time-out"));
    assert_true(drl_mono() - t0 >= 0.29); /* the deadline, not sooner */
}

static void a_wrong_session_handle_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[4] ^= 1;
    expect_lost(f, n, 1, "session 0x11223345");
}

static void a_wrong_sender_context_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[12] = 9; /* the request's is 1 */
    expect_lost(f, n, 0, "sender context 9");
}

static void an_encapsulation_status_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[8] = 0x64;
    expect_lost(f, n, 1, "invalid session handle");
}

static void a_cpf_item_count_other_than_two_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[24 + 6] = 3;
    expect_lost(f, n, 1, "3 CPF items");
}

static void a_first_item_that_is_not_null_address_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[24 + 8] = 0xA1; /* a connected address item */
    expect_lost(f, n, 1, "Null address");
}

static void a_second_item_that_is_not_unconnected_data_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[24 + 12] = 0xB1; /* connected data */
    expect_lost(f, n, 1, "0x00B1");
}

static void a_data_item_longer_than_its_frame_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[24 + 14] = 11;
    expect_lost(f, n, 1, "truncated");
}

static void a_frame_longer_than_its_data_item_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[24 + 14] = 9;
    expect_lost(f, n, 1, "over-long");
}

static void a_reply_to_another_service_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[40] = 0xCD;
    expect_lost(f, n, 1, "service 0x4D");
}

static void extended_status_past_the_reply_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[43] = 5; /* 5 words in 10 bytes */
    expect_lost(f, n, 1, "extended status");
}

static void a_type_code_other_than_declared_is_lost(void **st)
{
    (void)st;
    uint8_t f[64];
    int n = good_read_reply(f);
    f[44] = 0xC4; /* DINT, declared REAL */
    expect_lost(f, n, 1, "reads as DINT");
}

static void a_value_longer_than_its_type_is_lost(void **st)
{
    (void)st;
    uint8_t cip[11] = {0xCC, 0, 0, 0, 0xCA, 0, 0, 0, 0x80, 0x3F, 0};
    uint8_t f[64];
    int n = mk_rr(f, SESSION, cip, 11);
    expect_lost(f, n, 1, "5 bytes of value");
}

static void a_general_status_is_an_error_reply_on_a_usable_link(void **st)
{
    (void)st;
    static const uint8_t cip[6] = {0xCC, 0, 0x05, 1, 0x00, 0x00};
    uint8_t f[64];
    int n = mk_rr(f, SESSION, cip, 6), open;
    drl_err e;
    assert_int_equal(read_against(f, n, 1, 0, &open, &e), DRL_EPARSE);
    assert_true(open);
    assert_non_null(strstr(e.msg, "'Feed'"));
    assert_non_null(strstr(e.msg, "0x05"));
}

static void bytes_before_the_request_answer_nothing_and_are_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    assert_int_equal(write(r.sv[1], "x", 1), 1);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_EIO);
    assert_int_equal(r.c.fd, -1);
    assert_non_null(strstr(e.msg, "answer no request"));
    close(r.sv[1]);
}

static void register_session_giving_handle_0_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.c.session = 0;
    static const uint8_t rsp[28] = {0x65, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                                    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0};
    memcpy(r.p.rsp[0], rsp, 28);
    r.p.nrsp[0] = 28;
    r.p.n = 1;
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_register(&r.c, soon(), &e), DRL_EIO);
    assert_non_null(strstr(e.msg, "handle 0"));
    rig_down(&r);
}

static void register_session_of_another_version_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.c.session = 0;
    static const uint8_t rsp[28] = {0x65, 0, 4, 0, 1, 0, 0, 0, 0, 0, 0, 0,
                                    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0};
    memcpy(r.p.rsp[0], rsp, 28);
    r.p.nrsp[0] = 28;
    r.p.n = 1;
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_register(&r.c, soon(), &e), DRL_EIO);
    assert_int_equal(r.c.fd, -1);
    assert_non_null(strstr(e.msg, "protocol version 1"));
    rig_down(&r);
}

static void a_failed_routing_is_an_error_reply(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, 2);
    static const uint8_t cip[7] = {0xD2, 0, 0x01, 1, 0x04, 0x02, 0};
    reply(&r, 0, cip, 7);
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_EPARSE);
    assert_true(r.c.fd >= 0);
    assert_non_null(strstr(e.msg, "slot 2"));
    assert_non_null(strstr(e.msg, "not answer in time"));
    rig_down(&r);
}

/* ------------------------------------ a read cut off by the watchdog */

/* a read of Feed cut off 20 ms in, its reply (Feed 7) 80 ms late: the
 * link stands with the reply owed, and nothing was waited for past the
 * cut-off */
static void cut_read(rig *r)
{
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1] = {0}, t0 = drl_mono();
    drl_err e;
    r->c.cut = t0 + 0.02;
    assert_int_equal(drl_enip_read_tags(&r->c, 1, nm, ty, raw, t0 + 0.5, &e), DRL_EPARSE);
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
    rig_up(&r, -1);
    uint8_t cip[10] = {0xCC, 0, 0, 0, 0xCA, 0};
    f32le(cip + 6, 7.0f);
    reply(&r, 0, cip, 10);
    r.p.delay_ms[0] = 80;
    static const uint8_t wr[4] = {0xCD, 0, 0, 0};
    reply(&r, 1, wr, 4);
    f32le(cip + 6, 9.5f);
    reply(&r, 2, cip, 10);
    rig_go(&r);
    cut_read(&r);
    drl_err e;
    /* the next request (a write: the period's) takes the late reply in
     * first, then goes out and is answered */
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 5, soon(), &e), DRL_OK);
    assert_false(r.c.owed);
    assert_false(r.c.cut_off);
    /* and the read after it reads its own reply, not the late one */
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_OK);
    assert_true(raw[0] == 9.5);
    rig_down(&r);
    assert_int_equal(r.p.req[1][0], 0x6F);
    assert_int_equal(r.p.req[1][12], r.p.req[0][12] + 1);
}

static void a_late_reply_of_another_context_answers_nothing_and_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.p.nrsp[0] = good_read_reply(r.p.rsp[0]);
    r.p.delay_ms[0] = 60;
    r.p.bad_ctx[0] = 1;
    r.p.n = 1;
    rig_go(&r);
    cut_read(&r);
    drl_err e;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 5, soon(), &e), DRL_EIO);
    assert_true(r.c.fd < 0);
    assert_false(r.c.owed);
    assert_non_null(strstr(e.msg, "answer no request"));
    rig_down(&r);
}

static void an_owed_reply_that_never_comes_is_lost_at_its_own_deadline(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.p.n = 1; /* the request read, no reply */
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1], t0 = drl_mono();
    drl_err e;
    r.c.cut = t0 + 0.02;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, t0 + 0.15, &e), DRL_EPARSE);
    r.c.cut = 0;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 5, t0 + 5, &e), DRL_EIO);
    double took = drl_mono() - t0;
    /* by the read's own deadline (0.15 s), not the write's (5 s) */
    assert_true(took >= 0.149 && took < 1.0);
    assert_non_null(strstr(e.msg, "no reply within the time-out"));
    assert_true(r.c.fd < 0);
    rig_down(&r);
}

static void a_write_waits_for_an_owed_reply_only_until_the_cut_off(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.p.nrsp[0] = good_read_reply(r.p.rsp[0]);
    r.p.delay_ms[0] = 150;
    r.p.n = 1;
    rig_go(&r);
    cut_read(&r);
    drl_err e;
    double t0 = drl_mono();
    r.c.cut = t0 + 0.02;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 5, t0 + 1, &e), DRL_EPARSE);
    assert_true(drl_mono() - t0 < 0.1);
    assert_true(r.c.fd >= 0 && r.c.owed && r.c.cut_off);
    rig_down(&r);
}

static void a_read_with_no_time_left_sends_nothing(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    r.p.n = 0;
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_err e;
    uint64_t ctx = r.c.ctx;
    r.c.cut = drl_mono() - 0.001;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_EPARSE);
    assert_true(r.c.fd >= 0 && !r.c.owed && r.c.cut_off);
    assert_true(r.c.ctx == ctx);
    assert_non_null(strstr(e.msg, "none sent"));
    rig_down(&r);
}

static void a_refused_route_gives_its_extended_status(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, 0);
    static const uint8_t cip[7] = {0xD2, 0, 0x01, 1, 0x12, 0x03, 0};
    reply(&r, 0, cip, 7);
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 5, soon(), &e), DRL_EPARSE);
    assert_true(r.c.fd >= 0);
    assert_non_null(strstr(e.msg, "slot 0 failed: status 0x01 (connection failure, "
                           "extended 0x0312)"));
    rig_down(&r);
}

static void a_routing_reply_with_status_0_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, 0);
    static const uint8_t cip[4] = {0xD2, 0, 0, 0};
    reply(&r, 0, cip, 4);
    rig_go(&r);
    const char *nm[1] = {"Feed"};
    drl_eip_type ty[1] = {DRL_EIP_REAL};
    double raw[1];
    drl_err e;
    assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, ty, raw, soon(), &e), DRL_EIO);
    rig_down(&r);
}

static void a_type_mismatch_on_write_says_so(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    static const uint8_t cip[6] = {0xCD, 0, 0xFF, 1, 0x07, 0x21};
    reply(&r, 0, cip, 6);
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_DINT, 3, soon(), &e),
                     DRL_EPARSE);
    assert_true(r.c.fd >= 0);
    assert_non_null(strstr(e.msg, "0x2107"));
    assert_non_null(strstr(e.msg, "type does not match"));
    rig_down(&r);
}

static void a_write_reply_carrying_data_is_lost(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    static const uint8_t cip[6] = {0xCD, 0, 0, 0, 0xCA, 0};
    reply(&r, 0, cip, 6);
    rig_go(&r);
    drl_err e;
    assert_int_equal(drl_enip_write_tag(&r.c, "FeedSp", DRL_EIP_REAL, 3, soon(), &e),
                     DRL_EIO);
    assert_int_equal(r.c.fd, -1);
    assert_non_null(strstr(e.msg, "2 bytes of data"));
    rig_down(&r);
}

static void a_pccc_read_past_236_bytes_is_refused_unsent(void **st)
{
    (void)st;
    rig r;
    rig_up(&r, -1);
    double raw[64];
    drl_err e;
    assert_int_equal(drl_enip_pccc_read(&r.c, 'F', 8, 0, 60, raw, soon(), &e), DRL_EINVAL);
    assert_true(r.c.fd >= 0); /* nothing sent, nothing lost */
    close(r.c.fd);
    close(r.sv[1]);
}

/* a two-tag packet's reply with its bytes patched by fix */
static drl_status msp_against(void (*fix)(uint8_t *cip), double *raw, int *open,
                              drl_err *e)
{
    rig r;
    rig_up(&r, -1);
    uint8_t cip[30] = {0x8A, 0, 0, 0, 2, 0, 6, 0, 16, 0,
                       0xCC, 0, 0, 0, 0xCA, 0, 0, 0, 0x20, 0x41,
                       0xCC, 0, 0, 0, 0xC4, 0, 5, 0, 0, 0};
    int n = 30;
    if (fix) fix(cip);
    if (cip[0] == 0x8A && cip[2] == 0x1E) n = 24; /* the second failed: no value */
    reply(&r, 0, cip, n);
    rig_go(&r);
    const char *nm[2] = {"Feed", "Beat"};
    drl_eip_type ty[2] = {DRL_EIP_REAL, DRL_EIP_DINT};
    drl_status s = drl_enip_read_tags(&r.c, 2, nm, ty, raw, soon(), e);
    *open = r.c.fd >= 0;
    rig_down(&r);
    return s;
}

static void fix_count(uint8_t *c) { c[4] = 3; }
static void fix_offset(uint8_t *c) { c[8] = 40; }
static void fix_order(uint8_t *c) { c[6] = 16; c[8] = 6; }
static void fix_failed(uint8_t *c) { c[2] = 0x1E; c[22] = 0x04; }

static void a_packet_reply_of_another_count_is_lost(void **st)
{
    (void)st;
    double raw[2];
    int open;
    drl_err e;
    assert_int_equal(msp_against(fix_count, raw, &open, &e), DRL_EIO);
    assert_false(open);
    assert_non_null(strstr(e.msg, "3 replies, not 2"));
}

static void a_packet_offset_past_the_reply_is_lost(void **st)
{
    (void)st;
    double raw[2];
    int open;
    drl_err e;
    assert_int_equal(msp_against(fix_offset, raw, &open, &e), DRL_EIO);
    assert_false(open);
}

static void packet_offsets_out_of_order_are_lost(void **st)
{
    (void)st;
    double raw[2];
    int open;
    drl_err e;
    assert_int_equal(msp_against(fix_order, raw, &open, &e), DRL_EIO);
    assert_false(open);
}

static void one_failed_tag_in_a_packet_is_an_error_the_others_read(void **st)
{
    (void)st;
    double raw[2];
    int open;
    drl_err e;
    assert_int_equal(msp_against(NULL, raw, &open, &e), DRL_OK);
    assert_true(raw[0] == 10.0 && raw[1] == 5);
    assert_int_equal(msp_against(fix_failed, raw, &open, &e), DRL_EPARSE);
    assert_true(open);
    assert_true(raw[0] == 10.0);
    assert_true(isnan(raw[1]));
    assert_non_null(strstr(e.msg, "'Beat'"));
}

/* a PCCC read of N7:0..1 against a reply patched by fix */
static drl_status pccc_against(void (*fix)(uint8_t *cip, int *n), int *open,
                               drl_err *e)
{
    rig r;
    rig_up(&r, -1);
    uint8_t cip[40], v[4] = {1, 0, 2, 0};
    int n = pccc_reply(cip, 1, 0, v, 4);
    if (fix) fix(cip, &n);
    reply(&r, 0, cip, n);
    rig_go(&r);
    double raw[2];
    drl_status s = drl_enip_pccc_read(&r.c, 'N', 7, 0, 2, raw, soon(), e);
    if (s == DRL_OK) assert_true(raw[0] == 1 && raw[1] == 2);
    *open = r.c.fd >= 0;
    rig_down(&r);
    return s;
}

static void fix_tns(uint8_t *c, int *n) { (void)n; c[13] = 7; }
static void fix_cmd(uint8_t *c, int *n) { (void)n; c[11] = 0x4E; }
static void fix_requestor(uint8_t *c, int *n) { (void)n; c[9] ^= 1; }
static void fix_idlen(uint8_t *c, int *n) { (void)n; c[4] = 8; }
static void fix_short(uint8_t *c, int *n) { (void)c; *n -= 2; }
static void fix_sts(uint8_t *c, int *n) { c[12] = 0x10; *n = 15; }
static void fix_ext(uint8_t *c, int *n) { c[12] = 0xF0; c[15] = 0x06; *n = 16; }

static void pccc_good_reply_reads(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(NULL, &open, &e), DRL_OK);
    assert_true(open);
}

static void pccc_reply_for_another_tns_is_lost(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_tns, &open, &e), DRL_EIO);
    assert_false(open);
    assert_non_null(strstr(e.msg, "TNS 7"));
}

static void pccc_reply_with_another_cmd_is_lost(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_cmd, &open, &e), DRL_EIO);
    assert_non_null(strstr(e.msg, "CMD 0x4E"));
}

static void pccc_reply_for_another_requestor_is_lost(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_requestor, &open, &e), DRL_EIO);
    assert_non_null(strstr(e.msg, "another requestor"));
}

static void pccc_requestor_id_of_another_length_is_lost(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_idlen, &open, &e), DRL_EIO);
    assert_non_null(strstr(e.msg, "length 8"));
}

static void pccc_data_short_of_the_request_is_lost(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_short, &open, &e), DRL_EIO);
    assert_non_null(strstr(e.msg, "2 bytes of data, not 4"));
}

static void pccc_sts_is_an_error_reply_on_a_usable_link(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_sts, &open, &e), DRL_EPARSE);
    assert_true(open);
    assert_non_null(strstr(e.msg, "N7:0"));
    assert_non_null(strstr(e.msg, "STS 0x10"));
}

static void pccc_ext_sts_is_named(void **st)
{
    (void)st;
    int open;
    drl_err e;
    assert_int_equal(pccc_against(fix_ext, &open, &e), DRL_EPARSE);
    assert_true(open);
    assert_non_null(strstr(e.msg, "EXT STS 0x06"));
}

/* ------------------------------------------------------ values */

static drl_eip_point tagpt(drl_eip_type t, double scale, double offset)
{
    drl_eip_point p;
    memset(&p, 0, sizeof p);
    p.type = t;
    p.bit = -1;
    snprintf(p.tag, sizeof p.tag, "X");
    p.scale = scale;
    p.offset = offset;
    return p;
}

static void values_round_trip_through_every_type(void **st)
{
    (void)st;
    static const struct { drl_eip_type t; double v, scale, offset; } c[] = {
        {DRL_EIP_REAL, 1234.5, 1, 0}, {DRL_EIP_REAL, -3.25, 2, 1},
        {DRL_EIP_DINT, -2000000000, 1, 0}, {DRL_EIP_DINT, 51.5, 0.1, 0},
        {DRL_EIP_INT, -32768, 1, 0}, {DRL_EIP_INT, 1300, 0.1, 0},
        {DRL_EIP_SINT, -5, 1, 2}, {DRL_EIP_BOOL, 1, 1, 0}, {DRL_EIP_BOOL, 0, 1, 0}};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        drl_eip_point p = tagpt(c[i].t, c[i].scale, c[i].offset);
        double raw;
        assert_int_equal(drl_eip_encode(&p, c[i].v, &raw), 0);
        /* through the wire's bytes and back, with the client's own coding */
        rig r;
        rig_up(&r, -1);
        static const uint8_t ok[4] = {0xCD, 0, 0, 0};
        reply(&r, 0, ok, 4);
        rig_go(&r);
        drl_err e;
        assert_int_equal(drl_enip_write_tag(&r.c, "X", c[i].t, raw, soon(), &e), DRL_OK);
        rig_down(&r);
        /* past 4D 02 91 01 'X' 00: the type code, the count, the value */
        const uint8_t *w = r.p.req[0] + 40 + 6;
        uint8_t rsp[12] = {0xCC, 0, 0, 0};
        int size = w[0] == 0xCA || w[0] == 0xC4 ? 4 : w[0] == 0xC3 ? 2 : 1;
        memcpy(rsp + 4, w, 2);
        memcpy(rsp + 6, w + 4, (size_t)size);
        rig_up(&r, -1);
        reply(&r, 0, rsp, 6 + size);
        rig_go(&r);
        const char *nm[1] = {"X"};
        double back;
        assert_int_equal(drl_enip_read_tags(&r.c, 1, nm, &c[i].t, &back, soon(), &e),
                         DRL_OK);
        rig_down(&r);
        double v = drl_eip_decode(&p, back);
        double tol = c[i].t == DRL_EIP_REAL ? 1e-6 * fabs(c[i].v) : 1e-9;
        if (fabs(v - c[i].v) > tol) fail_msg("case %zu: %g came back as %g", i, c[i].v, v);
    }
}

static void values_the_type_cannot_hold_are_clamped_and_said(void **st)
{
    (void)st;
    double raw;
    drl_eip_point p = tagpt(DRL_EIP_INT, 1, 0);
    assert_int_equal(drl_eip_encode(&p, 1e6, &raw), -1);
    assert_true(raw == 32767);
    assert_int_equal(drl_eip_encode(&p, NAN, &raw), -1);
    assert_true(raw == 0);
    p = tagpt(DRL_EIP_SINT, 1, 0);
    assert_int_equal(drl_eip_encode(&p, -INFINITY, &raw), -1);
    assert_true(raw == -128);
    p = tagpt(DRL_EIP_REAL, 1, 0);
    assert_int_equal(drl_eip_encode(&p, INFINITY, &raw), -1);
    assert_true(raw == FLT_MAX);
    assert_int_equal(drl_eip_encode(&p, NAN, &raw), -1);
    assert_true(raw == 0);
    assert_int_equal(drl_eip_encode(&p, 2e39, &raw), -1);
    p = tagpt(DRL_EIP_DINT, 0.5, 0);
    assert_int_equal(drl_eip_encode(&p, 10.2, &raw), 0);
    assert_true(raw == 20); /* rounded to the nearest */
}

static void a_subnormal_real_is_no_value(void **st)
{
    (void)st;
    drl_eip_point p = tagpt(DRL_EIP_REAL, 1, 0);
    assert_true(isnan(drl_eip_decode(&p, (double)(FLT_MIN / 4))));
    assert_true(drl_eip_decode(&p, 0) == 0);
    assert_true(drl_eip_decode(&p, (double)FLT_MIN) == (double)FLT_MIN);
    p.file = 'F';
    assert_true(isnan(drl_eip_decode(&p, (double)(-FLT_MIN / 8))));
}

/* ------------------------------------------------------ driver config */

static void base_cfg(drl_eip_cfg *c, int pccc)
{
    memset(c, 0, sizeof *c);
    snprintf(c->host, sizeof c->host, "127.0.0.1");
    c->port = 44818;
    c->timeout = 0.05;
    c->pccc = pccc;
    c->nread = 1;
    drl_eip_point *p = &c->read[0];
    p->signal = 7;
    p->scale = 1;
    p->bit = -1;
    if (pccc) { p->file = 'F'; p->fnum = 8; p->elem = 4; }
    else snprintf(p->tag, sizeof p->tag, "Prot");
}

static void driver_config_errors_name_what_is_wrong(void **st)
{
    (void)st;
    drl_eip_cfg c;
    drl_drv d;
    drl_drv_enip m;
    drl_err e;
    base_cfg(&c, 0);
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_OK);
    assert_string_equal(d.ops->name, "enip");
    base_cfg(&c, 1);
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_OK);
    /* a file among tags */
    base_cfg(&c, 0);
    c.read[c.nread] = c.read[0];
    c.read[c.nread].file = 'N';
    c.read[c.nread++].tag[0] = 0;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "not both"));
    /* a bit on an N file, none on a B file */
    base_cfg(&c, 1);
    c.read[0].file = 'N';
    c.read[0].bit = 3;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "N8:4/3"));
    c.read[0].file = 'B';
    c.read[0].bit = -1;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    /* an F span wider than one typed read */
    base_cfg(&c, 1);
    c.read[1] = c.read[0];
    c.read[1].elem = 70;
    c.nread = 2;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "F8"));
    /* a REAL enable */
    base_cfg(&c, 0);
    c.write[0] = c.read[0];
    c.write[0].signal = DRL_MB_ENABLE;
    c.nwrite = 1;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    assert_non_null(strstr(e.msg, "enable"));
    /* a slot past a chassis' byte, a zero scale */
    base_cfg(&c, 0);
    c.slot = 256;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
    base_cfg(&c, 0);
    c.read[0].scale = 0;
    assert_int_equal(drl_drv_enip_init(&d, &m, &c, &e), DRL_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(register_session_request_and_reply_are_as_the_spec_lays_out),
        cmocka_unit_test(read_tag_in_unconnected_send_to_slot_0),
        cmocka_unit_test(an_odd_message_is_padded_and_the_ticks_fit_the_timeout),
        cmocka_unit_test(multiple_service_packet_reads_two_tags_direct),
        cmocka_unit_test(many_tags_split_into_packets_under_504_bytes),
        cmocka_unit_test(pccc_typed_read_of_n7_0),
        cmocka_unit_test(pccc_typed_write_of_f8_10),
        cmocka_unit_test(pccc_masked_write_sets_one_bit_of_b3_0),
        cmocka_unit_test(write_tag_carries_type_count_and_value),
        cmocka_unit_test(close_unregisters_the_session),
        cmocka_unit_test(the_good_reply_reads),
        cmocka_unit_test(a_reply_to_another_command_is_lost),
        cmocka_unit_test(an_over_long_frame_is_lost_before_it_is_read),
        cmocka_unit_test(a_frame_cut_short_by_a_close_is_lost),
        cmocka_unit_test(a_frame_that_never_completes_times_out),
        cmocka_unit_test(a_wrong_session_handle_is_lost),
        cmocka_unit_test(a_wrong_sender_context_is_lost),
        cmocka_unit_test(an_encapsulation_status_is_lost),
        cmocka_unit_test(a_cpf_item_count_other_than_two_is_lost),
        cmocka_unit_test(a_first_item_that_is_not_null_address_is_lost),
        cmocka_unit_test(a_second_item_that_is_not_unconnected_data_is_lost),
        cmocka_unit_test(a_data_item_longer_than_its_frame_is_lost),
        cmocka_unit_test(a_frame_longer_than_its_data_item_is_lost),
        cmocka_unit_test(a_reply_to_another_service_is_lost),
        cmocka_unit_test(extended_status_past_the_reply_is_lost),
        cmocka_unit_test(a_type_code_other_than_declared_is_lost),
        cmocka_unit_test(a_value_longer_than_its_type_is_lost),
        cmocka_unit_test(a_general_status_is_an_error_reply_on_a_usable_link),
        cmocka_unit_test(bytes_before_the_request_answer_nothing_and_are_lost),
        cmocka_unit_test(register_session_giving_handle_0_is_lost),
        cmocka_unit_test(register_session_of_another_version_is_lost),
        cmocka_unit_test(a_failed_routing_is_an_error_reply),
        cmocka_unit_test(a_routing_reply_with_status_0_is_lost),
        cmocka_unit_test(a_refused_route_gives_its_extended_status),
        cmocka_unit_test(a_read_cut_off_keeps_the_link_and_drops_its_late_reply),
        cmocka_unit_test(a_late_reply_of_another_context_answers_nothing_and_is_lost),
        cmocka_unit_test(an_owed_reply_that_never_comes_is_lost_at_its_own_deadline),
        cmocka_unit_test(a_write_waits_for_an_owed_reply_only_until_the_cut_off),
        cmocka_unit_test(a_read_with_no_time_left_sends_nothing),
        cmocka_unit_test(a_type_mismatch_on_write_says_so),
        cmocka_unit_test(a_write_reply_carrying_data_is_lost),
        cmocka_unit_test(a_pccc_read_past_236_bytes_is_refused_unsent),
        cmocka_unit_test(a_packet_reply_of_another_count_is_lost),
        cmocka_unit_test(a_packet_offset_past_the_reply_is_lost),
        cmocka_unit_test(packet_offsets_out_of_order_are_lost),
        cmocka_unit_test(one_failed_tag_in_a_packet_is_an_error_the_others_read),
        cmocka_unit_test(pccc_good_reply_reads),
        cmocka_unit_test(pccc_reply_for_another_tns_is_lost),
        cmocka_unit_test(pccc_reply_with_another_cmd_is_lost),
        cmocka_unit_test(pccc_reply_for_another_requestor_is_lost),
        cmocka_unit_test(pccc_requestor_id_of_another_length_is_lost),
        cmocka_unit_test(pccc_data_short_of_the_request_is_lost),
        cmocka_unit_test(pccc_sts_is_an_error_reply_on_a_usable_link),
        cmocka_unit_test(pccc_ext_sts_is_named),
        cmocka_unit_test(values_round_trip_through_every_type),
        cmocka_unit_test(values_the_type_cannot_hold_are_clamped_and_said),
        cmocka_unit_test(a_subnormal_real_is_no_value),
        cmocka_unit_test(driver_config_errors_name_what_is_wrong),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
