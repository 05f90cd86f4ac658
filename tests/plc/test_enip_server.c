/* test_enip_server.c - drl plc's EtherNet/IP server at its edges, on raw
 * sockets (the bytes are the point; none of drl's client code is used):
 * sessions and wrong session handles, a frame in two pieces, a frame past
 * the limit, unknown commands, services, tags and files, writes of the
 * wrong type or to a sensor, a burst of requests in one segment, many
 * clients at once, a stalled client beside a working one, connected
 * messaging, PCCC, one plant behind both protocols, and the faults of
 * --fault in the EtherNet/IP image.  One server process (--proto both,
 * 5 x real time) on 127.0.0.1 for each group.
 * Waits are bounded (a reply within 5 s, however loaded the machine);
 * nothing is timed. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cmocka.h>

#define WAIT_MS 5000 /* a reply's bound */

static const char *drl = "build/drl";
static pid_t plc_pid = -1;
static FILE *plc_out; /* its stdout, read to the end at teardown */
static int mb_port, en_port;

/* ---- little-endian bytes */
static unsigned g16(const uint8_t *p) { return (unsigned)p[0] | (unsigned)p[1] << 8; }
static uint32_t g32(const uint8_t *p) { return g16(p) | (uint32_t)g16(p + 2) << 16; }
static void p16(uint8_t *p, unsigned v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}
static void p32(uint8_t *p, uint32_t v)
{
    p16(p, v & 0xFFFF);
    p16(p + 2, v >> 16);
}
static float gf(const uint8_t *p)
{
    uint32_t u = g32(p);
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static void pf(uint8_t *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    p32(p, u);
}

static void nap_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* ---- the server: drl plc --proto both on two ports, and faults; 0 once
 * it listens */
static const char *faults[4]; /* the group's --fault arguments */
static int spawn(void)
{
    for (int try = 0; try < 5; try++) {
        mb_port = 24400 + (int)((getpid() * 13 + try * 97) % 280) * 2;
        en_port = mb_port + 1;
        char a[16], b[16];
        snprintf(a, sizeof a, "%d", mb_port);
        snprintf(b, sizeof b, "%d", en_port);
        int fd[2];
        if (pipe(fd)) return -1;
        pid_t pid = fork();
        if (pid == 0) {
            dup2(fd[1], 1);
            close(fd[0]);
            const char *argv[32] = {drl, "plc", "--proto", "both", "--port", a, "--enip-port", b,
                                    "--speed", "5", "--duration", "900"};
            int k = 12;
            for (int i = 0; i < 4 && faults[i]; i++) {
                argv[k++] = "--fault";
                argv[k++] = faults[i];
            }
            argv[k] = NULL;
            execv(drl, (char *const *)argv);
            _exit(127);
        }
        close(fd[1]);
        FILE *out = fdopen(fd[0], "r");
        char line[256];
        int seen = 0;
        while (out && seen < 2 && fgets(line, sizeof line, out))
            if (strstr(line, "listening on 127.0.0.1:")) seen++;
        if (seen == 2) {
            plc_pid = pid;
            plc_out = out;
            return 0;
        }
        if (out) fclose(out);
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
    }
    return -1;
}

static int group_setup(void **state)
{
    (void)state;
    faults[0] = NULL;
    signal(SIGPIPE, SIG_IGN);
    const char *e = getenv("DRL");
    if (e && *e) drl = e;
    return spawn();
}

static int group_teardown(void **state)
{
    (void)state;
    if (plc_pid > 0) {
        kill(plc_pid, SIGTERM);
        char line[256];
        while (fgets(line, sizeof line, plc_out)) continue;
        fclose(plc_out);
        waitpid(plc_pid, NULL, 0);
    }
    return 0;
}

/* ---- sockets */
static int dial(int port)
{
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, (struct sockaddr *)&a, sizeof a)) {
        close(fd);
        return -1;
    }
    int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    return fd;
}

static int send_all(int fd, const void *b, size_t n)
{
    const uint8_t *p = b;
    while (n > 0) {
        ssize_t w = send(fd, p, n, MSG_NOSIGNAL);
        if (w <= 0) return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* n bytes within ms: 0; -1 closed (or reset); -2 not in time */
static int recv_n(int fd, uint8_t *b, int n, int ms)
{
    int got = 0;
    while (got < n) {
        struct pollfd p = {fd, POLLIN, 0};
        int r = poll(&p, 1, ms);
        if (r == 0) return -2;
        if (r < 0) return -1;
        ssize_t k = recv(fd, b + got, (size_t)(n - got), 0);
        if (k <= 0) return -1;
        got += (int)k;
    }
    return 0;
}

/* one encapsulation frame: its whole length, -1 closed, -2 not in time */
static int recv_frame(int fd, uint8_t *b, int cap, int ms)
{
    int r = recv_n(fd, b, 24, ms);
    if (r) return r;
    int len = (int)g16(b + 2);
    if (24 + len > cap) return -1;
    r = recv_n(fd, b + 24, len, ms);
    return r ? r : 24 + len;
}

/* a frame: command, session handle, context, options, data */
static int frame(uint8_t *b, unsigned cmd, uint32_t h, uint32_t ctx, uint32_t opt,
                 const uint8_t *d, int n)
{
    memset(b, 0, 24);
    p16(b, cmd);
    p16(b + 2, (unsigned)n);
    p32(b + 4, h);
    p32(b + 12, ctx);
    p32(b + 20, opt);
    if (n) memcpy(b + 24, d, (size_t)n);
    return 24 + n;
}

static uint32_t reg(int fd)
{
    uint8_t q[64], r[256], d[4] = {1, 0, 0, 0};
    int n = frame(q, 0x65, 0, 7, 0, d, 4);
    if (send_all(fd, q, (size_t)n)) return 0;
    int k = recv_frame(fd, r, sizeof r, WAIT_MS);
    if (k != 28 || g16(r) != 0x65 || g32(r + 8) != 0) return 0;
    return g32(r + 4);
}

/* a SendRRData frame carrying CIP request c (n bytes) into b */
static int rr_frame(uint8_t *b, uint32_t h, uint32_t ctx, const uint8_t *c, int n)
{
    uint8_t d[1100];
    memset(d, 0, 16);
    p16(d + 4, 5);      /* timeout */
    p16(d + 6, 2);      /* two items */
    p16(d + 12, 0xB2);  /* (the first: Null, empty) */
    p16(d + 14, (unsigned)n);
    memcpy(d + 16, c, (size_t)n);
    return frame(b, 0x6F, h, ctx, 0, d, 16 + n);
}

/* a CIP request through SendRRData: the CIP reply (into out, its length),
 * or -1 when the frame's answer is not a good SendRRData */
static int rr(int fd, uint32_t h, const uint8_t *c, int n, uint8_t *out)
{
    uint8_t q[1200], r[1200];
    int k = rr_frame(q, h, 99, c, n);
    if (send_all(fd, q, (size_t)k)) return -1;
    k = recv_frame(fd, r, sizeof r, WAIT_MS);
    if (k < 24 + 16 || g16(r) != 0x6F || g32(r + 8) != 0 || g32(r + 12) != 99) return -1;
    if (g16(r + 30) != 2 || g16(r + 32) != 0 || g16(r + 36) != 0xB2) return -1;
    int m = (int)g16(r + 38);
    if (40 + m != k) return -1;
    memcpy(out, r + 40, (size_t)m);
    return m;
}

/* CIP requests: Read Tag, Write Tag (on a symbol) */
static int sym(uint8_t *p, const char *name)
{
    int n = (int)strlen(name), k = 2 + n + (n & 1);
    p[0] = 0x91;
    p[1] = (uint8_t)n;
    memcpy(p + 2, name, (size_t)n);
    if (n & 1) p[2 + n] = 0;
    return k;
}
static int read_req(uint8_t *c, const char *name)
{
    c[0] = 0x4C;
    int k = sym(c + 2, name);
    c[1] = (uint8_t)(k / 2);
    p16(c + 2 + k, 1);
    return 4 + k;
}
static int write_req(uint8_t *c, const char *name, unsigned type, const uint8_t *v, int nv)
{
    c[0] = 0x4D;
    int k = sym(c + 2, name);
    c[1] = (uint8_t)(k / 2);
    p16(c + 2 + k, type);
    p16(c + 4 + k, 1);
    memcpy(c + 6 + k, v, (size_t)nv);
    return 6 + k + nv;
}

/* a REAL tag's value through a session; NAN when it does not read */
static float read_real(int fd, uint32_t h, const char *name)
{
    uint8_t c[64], r[256];
    int n = read_req(c, name), m = rr(fd, h, c, n, r);
    if (m != 10 || r[0] != 0xCC || r[2] != 0 || g16(r + 4) != 0xCA) return NAN;
    return gf(r + 6);
}

/* ---- the encapsulation */

static void test_register_session(void **state)
{
    (void)state;
    int a = dial(en_port), b = dial(en_port);
    assert_true(a >= 0 && b >= 0);
    uint32_t ha = reg(a), hb = reg(b);
    assert_true(ha != 0 && hb != 0);
    assert_true(ha != hb); /* one per session */
    /* a second registration on the same connection: refused */
    uint8_t q[64], r[256], d[4] = {1, 0, 0, 0};
    int n = frame(q, 0x65, 0, 8, 0, d, 4);
    assert_int_equal(send_all(a, q, (size_t)n), 0);
    assert_int_equal(recv_frame(a, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0001);
    /* a protocol version other than 1 */
    int c = dial(en_port);
    d[0] = 2;
    n = frame(q, 0x65, 0, 9, 0, d, 4);
    assert_int_equal(send_all(c, q, (size_t)n), 0);
    assert_int_equal(recv_frame(c, r, sizeof r, WAIT_MS), 28);
    assert_int_equal(g32(r + 8), 0x0069);
    assert_int_equal(g16(r + 24), 1); /* the version it speaks */
    close(a);
    close(b);
    close(c);
}

static void test_wrong_session_handle(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    assert_true(h != 0);
    uint8_t c[64], q[256], r[256];
    int n = read_req(c, "Feed"), k = rr_frame(q, h + 1, 5, c, n);
    assert_int_equal(send_all(fd, q, (size_t)k), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0064);
    assert_int_equal(g32(r + 12), 5); /* its context */
    /* and the connection is closed */
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), -1);
    close(fd);
    /* SendRRData before any session: the same */
    fd = dial(en_port);
    k = rr_frame(q, 12345, 6, c, n);
    assert_int_equal(send_all(fd, q, (size_t)k), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0064);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), -1);
    close(fd);
}

static void test_truncated_then_rest(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[64], q[256], r[256];
    int n = read_req(c, "Heartbeat"), k = rr_frame(q, h, 11, c, n);
    /* the header cut short, then the rest of the frame cut short */
    assert_int_equal(send_all(fd, q, 10), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, 300), -2);
    assert_int_equal(send_all(fd, q + 10, (size_t)(k - 10 - 3)), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, 300), -2);
    /* whole: answered */
    assert_int_equal(send_all(fd, q + k - 3, 3), 0);
    int m = recv_frame(fd, r, sizeof r, WAIT_MS);
    assert_int_equal(m, 40 + 10);
    assert_int_equal(g32(r + 12), 11);
    assert_int_equal(r[40], 0xCC);
    assert_int_equal(r[42], 0);
    assert_int_equal(g16(r + 44), 0xC4); /* DINT */
    close(fd);
}

static void test_frame_past_limit(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    assert_true(h != 0);
    uint8_t q[64], r[256];
    frame(q, 0x6F, h, 1, 0, NULL, 0);
    p16(q + 2, 2000); /* past the 1024-byte frame */
    assert_int_equal(send_all(fd, q, 24), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), -1); /* closed, no reply */
    close(fd);
}

static void test_unknown_command_and_options(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint8_t q[128], r[256];
    int n = frame(q, 0x0099, 0, 21, 0, NULL, 0);
    assert_int_equal(send_all(fd, q, (size_t)n), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g16(r), 0x0099);
    assert_int_equal(g32(r + 8), 0x0001);
    /* options not zero: dropped, the next frame answered */
    n = frame(q, 0x0063, 0, 22, 1, NULL, 0);
    n += frame(q + n, 0x0063, 0, 23, 0, NULL, 0);
    assert_int_equal(send_all(fd, q, (size_t)n), 0);
    int k = recv_frame(fd, r, sizeof r, WAIT_MS);
    assert_true(k > 24 + 6 + 34);
    assert_int_equal(g32(r + 12), 23);
    assert_int_equal(g16(r + 24), 1);      /* one item */
    assert_int_equal(g16(r + 26), 0x0C);   /* identity */
    assert_int_equal(r[30 + 2], 0);        /* AF_INET, big-endian */
    assert_int_equal(r[30 + 3], AF_INET);
    assert_int_equal((r[30 + 4] << 8) | r[30 + 5], en_port);
    assert_int_equal(g16(r + 30 + 18), 0); /* no vendor's */
    assert_int_equal(recv_frame(fd, r, sizeof r, 200), -2); /* and nothing more */
    /* NOP: never answered; ListServices, ListInterfaces */
    n = frame(q, 0x0000, 0, 24, 0, (const uint8_t *)"abc", 3);
    n += frame(q + n, 0x0004, 0, 25, 0, NULL, 0);
    n += frame(q + n, 0x0064, 0, 26, 0, NULL, 0);
    assert_int_equal(send_all(fd, q, (size_t)n), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24 + 26);
    assert_int_equal(g32(r + 12), 25);
    assert_int_equal(g16(r + 26), 0x0100);
    assert_int_equal(g16(r + 32) & 0x0020, 0x0020); /* CIP over TCP */
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24 + 2);
    assert_int_equal(g32(r + 12), 26);
    assert_int_equal(g16(r + 24), 0);
    close(fd);
}

static void test_bad_cpf(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t q[256], r[256], c[64];
    int n = read_req(c, "Feed"), k = rr_frame(q, h, 31, c, n);
    p16(q + 24 + 6, 1); /* one item where two are */
    assert_int_equal(send_all(fd, q, (size_t)k), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0003);
    k = rr_frame(q, h, 32, c, n);
    p16(q + 24 + 14, (unsigned)n + 4); /* an item longer than the frame */
    assert_int_equal(send_all(fd, q, (size_t)k), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0065);
    /* still in session */
    assert_false(isnan(read_real(fd, h, "Depth")));
    close(fd);
}

/* ---- CIP */

static void test_unknown_service_tag_class(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[64], r[256];
    int n = read_req(c, "Feed");
    c[0] = 0x33;
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[0], 0xB3);
    assert_int_equal(r[2], 0x08); /* service not supported */
    n = read_req(c, "NoSuchTag");
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[0], 0xCC);
    assert_int_equal(r[2], 0x04); /* path segment error */
    const uint8_t cls[] = {0x0E, 0x03, 0x20, 0x99, 0x24, 0x01, 0x30, 0x01};
    assert_int_equal(rr(fd, h, cls, sizeof cls, r), 4);
    assert_int_equal(r[2], 0x05); /* path destination unknown */
    /* names are case-insensitive, as Logix's */
    assert_false(isnan(read_real(fd, h, "fEED")));
    /* more elements than a scalar has */
    n = read_req(c, "Feed");
    p16(c + n - 2, 3);
    assert_int_equal(rr(fd, h, c, n, r), 6);
    assert_int_equal(r[2], 0xFF);
    assert_int_equal(r[3], 1);
    assert_int_equal(g16(r + 4), 0x2105);
    close(fd);
}

static void test_writes(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[64], r[256], v[4];
    int n = read_req(c, "WriteCount");
    assert_int_equal(rr(fd, h, c, n, r), 10);
    uint32_t w0 = g32(r + 6);
    /* the wrong type: refused, nothing written */
    p32(v, 5);
    n = write_req(c, "FeedSp", 0xC4, v, 4);
    assert_int_equal(rr(fd, h, c, n, r), 6);
    assert_int_equal(r[0], 0xCD);
    assert_int_equal(r[2], 0xFF);
    assert_int_equal(g16(r + 4), 0x2107);
    /* a sensor: privilege violation */
    pf(v, 10);
    n = write_req(c, "Feed", 0xCA, v, 4);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[2], 0x0F);
    /* the value short of its type */
    n = write_req(c, "FeedSp", 0xCA, v, 2);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[2], 0x13);
    /* and a good one, read back */
    pf(v, 1234.5f);
    n = write_req(c, "FeedSp", 0xCA, v, 4);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[2], 0);
    assert_true(read_real(fd, h, "FeedSp") == 1234.5f);
    /* an INT set-point replaces the REAL one */
    p16(v, 800);
    n = write_req(c, "RpmSpX10", 0xC3, v, 2);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[2], 0);
    assert_true(read_real(fd, h, "RpmSp") == 80.0f);
    /* every write request counted, refused ones too */
    n = read_req(c, "WriteCount");
    assert_int_equal(rr(fd, h, c, n, r), 10);
    assert_int_equal(g32(r + 6) - w0, 5);
    close(fd);
}

static void test_multiple_service_packet(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[256], r[512], one[3][64];
    const char *names[3] = {"T", "Nope", "Heartbeat"};
    int len[3], k = 0;
    for (int i = 0; i < 3; i++) len[i] = read_req(one[i], names[i]);
    c[k++] = 0x0A;
    c[k++] = 2;
    c[k++] = 0x20;
    c[k++] = 0x02;
    c[k++] = 0x24;
    c[k++] = 0x01;
    int base = k, off = 2 + 2 * 3;
    p16(c + k, 3);
    for (int i = 0; i < 3; i++) {
        p16(c + base + 2 + 2 * i, (unsigned)off);
        memcpy(c + base + off, one[i], (size_t)len[i]);
        off += len[i];
    }
    int m = rr(fd, h, c, base + off, r);
    assert_true(m > 4 + 8);
    assert_int_equal(r[0], 0x8A);
    assert_int_equal(r[2], 0x1E); /* an embedded service failed */
    const uint8_t *d = r + 4;
    assert_int_equal(g16(d), 3);
    const uint8_t *a = d + g16(d + 2), *b = d + g16(d + 4), *e = d + g16(d + 6);
    assert_int_equal(a[0], 0xCC);
    assert_int_equal(a[2], 0);
    assert_int_equal(b[2], 0x04);
    assert_int_equal(e[2], 0);
    /* one packet, one plant period: the heartbeat is T / 10 ms */
    float t = gf(a + 6);
    uint32_t beat = g32(e + 6);
    assert_true(fabs(beat * 0.01 - t) < 0.002);
    /* offsets out of order: refused whole */
    p16(c + base + 4, 1);
    m = rr(fd, h, c, base + off, r);
    assert_int_equal(m, 4);
    assert_int_equal(r[2], 0x20);
    close(fd);
}

/* Unconnected Send around a Read Tag: route port 1, the given link */
static int usend(uint8_t *c, int port, int slot, const char *name)
{
    uint8_t in[64];
    int m = read_req(in, name), k = 0;
    c[k++] = 0x52;
    c[k++] = 2;
    c[k++] = 0x20;
    c[k++] = 0x06;
    c[k++] = 0x24;
    c[k++] = 0x01;
    c[k++] = 0x0A;
    c[k++] = 0x09;
    p16(c + k, (unsigned)m);
    k += 2;
    memcpy(c + k, in, (size_t)m);
    k += m;
    if (m & 1) c[k++] = 0;
    c[k++] = 1;
    c[k++] = 0;
    c[k++] = (uint8_t)port;
    c[k++] = (uint8_t)slot;
    return k;
}

static void test_unconnected_send(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[128], r[256];
    int n = usend(c, 1, 3, "Depth"); /* any slot */
    assert_int_equal(rr(fd, h, c, n, r), 10);
    assert_int_equal(r[0], 0xCC); /* the embedded request's own reply */
    assert_int_equal(r[2], 0);
    assert_true(gf(r + 6) >= 0.099f);
    n = usend(c, 2, 0, "Depth"); /* port 2: not ours */
    assert_true(rr(fd, h, c, n, r) >= 6);
    assert_int_equal(r[0], 0xD2);
    assert_int_equal(r[2], 0x01);
    assert_int_equal(g16(r + 4), 0x0311);
    close(fd);
}

static void test_connected(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t c[128], r[256], q[256];
    int k = 0;
    c[k++] = 0x54;
    c[k++] = 2;
    c[k++] = 0x20;
    c[k++] = 0x06;
    c[k++] = 0x24;
    c[k++] = 0x01;
    uint8_t *d = c + k;
    memset(d, 0, 36);
    d[0] = 0x0A;
    d[1] = 0x0E;
    p32(d + 6, 0xABCD1234);  /* T->O id, ours to use */
    p16(d + 10, 77);         /* serial */
    p16(d + 12, 0x1111);     /* vendor */
    p32(d + 14, 0x2222);     /* originator's serial */
    d[18] = 1;
    p32(d + 22, 100000);
    p16(d + 26, 0x43F4);
    p32(d + 28, 100000);
    p16(d + 32, 0x43F4);
    d[34] = 0xA3;
    d[35] = 3;
    const uint8_t path[6] = {0x01, 0x00, 0x20, 0x02, 0x24, 0x01};
    memcpy(d + 36, path, 6);
    k += 42;
    assert_int_equal(rr(fd, h, c, k, r), 4 + 26);
    assert_int_equal(r[0], 0xD4);
    assert_int_equal(r[2], 0);
    uint32_t ot = g32(r + 4);
    assert_int_equal(g32(r + 8), 0xABCD1234);
    /* the same triple again: in use */
    assert_true(rr(fd, h, c, k, r) >= 6);
    assert_int_equal(r[2], 0x01);
    assert_int_equal(g16(r + 4), 0x0100);
    /* SendUnitData on it: the id, a sequence count, Read Tag */
    uint8_t u[128];
    memset(u, 0, 8);
    p16(u + 6, 2);
    p16(u + 8, 0xA1);
    p16(u + 10, 4);
    p32(u + 12, ot);
    p16(u + 16, 0xB1);
    int m = read_req(u + 22, "Rpm");
    p16(u + 18, (unsigned)(2 + m));
    p16(u + 20, 4242);
    int n = frame(q, 0x70, h, 3, 0, u, 22 + m);
    assert_int_equal(send_all(fd, q, (size_t)n), 0);
    int got = recv_frame(fd, r, sizeof r, WAIT_MS);
    assert_int_equal(got, 24 + 22 + 10);
    assert_int_equal(g32(r + 8), 0);
    assert_int_equal(g16(r + 32), 0xA1);
    assert_int_equal(g32(r + 36), 0xABCD1234);
    assert_int_equal(g16(r + 40), 0xB1);
    assert_int_equal(g16(r + 44), 4242); /* the count, echoed */
    assert_int_equal(r[46], 0xCC);
    assert_int_equal(g16(r + 50), 0xCA);
    /* an id we did not give */
    p32(u + 12, ot ^ 1);
    n = frame(q, 0x70, h, 4, 0, u, 22 + m);
    assert_int_equal(send_all(fd, q, (size_t)n), 0);
    assert_int_equal(recv_frame(fd, r, sizeof r, WAIT_MS), 24);
    assert_int_equal(g32(r + 8), 0x0003);
    /* Forward Close by the triple; then it is gone */
    k = 0;
    c[k++] = 0x4E;
    c[k++] = 2;
    c[k++] = 0x20;
    c[k++] = 0x06;
    c[k++] = 0x24;
    c[k++] = 0x01;
    d = c + k;
    memset(d, 0, 12);
    d[0] = 0x0A;
    d[1] = 0x0E;
    p16(d + 2, 77);
    p16(d + 4, 0x1111);
    p32(d + 6, 0x2222);
    d[10] = 3;
    memcpy(d + 12, path, 6);
    k += 18;
    assert_int_equal(rr(fd, h, c, k, r), 4 + 10);
    assert_int_equal(r[0], 0xCE);
    assert_int_equal(r[2], 0);
    assert_true(rr(fd, h, c, k, r) >= 6);
    assert_int_equal(r[2], 0x01);
    assert_int_equal(g16(r + 4), 0x0107);
    close(fd);
}

static void test_identity_and_tag_list(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t r[600];
    const uint8_t all[] = {0x01, 0x02, 0x20, 0x01, 0x24, 0x01};
    int m = rr(fd, h, all, sizeof all, r);
    assert_true(m > 4 + 15);
    assert_int_equal(r[0], 0x81);
    assert_int_equal(g16(r + 4), 0);        /* vendor: none claimed */
    assert_int_equal(g16(r + 4 + 2), 0x0E); /* a PLC */
    assert_int_equal(r[4 + 14], m - 4 - 15);
    assert_memory_equal(r + 4 + 15, "drl plc", 7);
    const uint8_t one[] = {0x0E, 0x03, 0x20, 0x01, 0x24, 0x01, 0x30, 0x07};
    m = rr(fd, h, one, sizeof one, r);
    assert_int_equal(r[2], 0);
    assert_int_equal(r[4], m - 5);
    /* the tag list: every tag once, in order, from instance 1 */
    const uint8_t list[] = {0x55, 0x03, 0x20, 0x6B, 0x25, 0x00, 0x00, 0x00, 0x02, 0x00, 0x01, 0x00, 0x02, 0x00};
    m = rr(fd, h, list, sizeof list, r);
    assert_true(m > 4);
    assert_int_equal(r[2], 0);
    int i = 4, count = 0, feed = 0;
    while (i < m) {
        assert_int_equal(g32(r + i), (uint32_t)(count + 1));
        int nl = (int)g16(r + i + 4);
        if (nl == 4 && !memcmp(r + i + 6, "Feed", 4)) feed = (int)g16(r + i + 6 + nl);
        i += 6 + nl + 2;
        count++;
    }
    assert_int_equal(i, m);
    assert_int_equal(count, 20);
    assert_int_equal(feed, 0xCA);
    close(fd);
}

/* ---- PCCC */

/* Execute PCCC: requester id, CMD 0x0F, STS, TNS, FNC and its fields */
static int pccc(int fd, uint32_t h, int fnc, const uint8_t *f, int nf, uint8_t *r)
{
    uint8_t c[128];
    int k = 0;
    c[k++] = 0x4B;
    c[k++] = 2;
    c[k++] = 0x20;
    c[k++] = 0x67;
    c[k++] = 0x24;
    c[k++] = 0x01;
    c[k++] = 7;
    p16(c + k, 0x3333);
    p32(c + k + 2, 0x01020304);
    k += 6;
    c[k++] = 0x0F;
    c[k++] = 0;
    p16(c + k, 0x5678);
    k += 2;
    c[k++] = (uint8_t)fnc;
    memcpy(c + k, f, (size_t)nf);
    return rr(fd, h, c, k + nf, r);
}

static void test_pccc(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint8_t r[256];
    /* N7:0 .. N7:8, one read: heartbeat, status (running) */
    const uint8_t rd[] = {18, 7, 0x89, 0, 0};
    int m = pccc(fd, h, 0xA2, rd, sizeof rd, r);
    assert_int_equal(m, 4 + 7 + 4 + 18);
    assert_int_equal(r[0], 0xCB);
    assert_int_equal(r[4], 7);          /* the requester id, echoed */
    assert_int_equal(r[11], 0x4F);      /* CMD | 0x40 */
    assert_int_equal(r[12], 0);         /* STS */
    assert_int_equal(g16(r + 13), 0x5678);
    assert_int_equal(g16(r + 15 + 2) & 1, 1);
    /* no N9; past the end of N7; the wrong type for file 7 */
    const uint8_t n9[] = {2, 9, 0x89, 0, 0}, past[] = {4, 7, 0x89, 15, 0}, ty[] = {2, 7, 0x8A, 0, 0};
    assert_int_equal(pccc(fd, h, 0xA2, n9, sizeof n9, r), 15);
    assert_int_equal(r[12], 0x10);
    assert_int_equal(pccc(fd, h, 0xA2, past, sizeof past, r), 15);
    assert_int_equal(r[12], 0x10);
    assert_int_equal(pccc(fd, h, 0xA2, ty, sizeof ty, r), 15);
    assert_int_equal(r[12], 0x10);
    /* an unknown function */
    assert_int_equal(pccc(fd, h, 0x99, rd, sizeof rd, r), 15);
    assert_int_equal(r[12], 0x10);
    /* F8:10 written, read back; F8:2 (a sensor) refused */
    uint8_t wr[16] = {4, 8, 0x8A, 10, 0};
    pf(wr + 5, 999.5f);
    assert_int_equal(pccc(fd, h, 0xAA, wr, 9, r), 15);
    assert_int_equal(r[12], 0);
    const uint8_t rf[] = {8, 8, 0x8A, 10, 0};
    assert_int_equal(pccc(fd, h, 0xA2, rf, sizeof rf, r), 15 + 8);
    assert_true(gf(r + 15) == 999.5f);
    assert_true(read_real(fd, h, "FeedSp") == 999.5f); /* one image */
    wr[3] = 2;
    assert_int_equal(pccc(fd, h, 0xAA, wr, 9, r), 16);
    assert_int_equal(r[12], 0xF0);
    assert_int_equal(r[15], 0x0B);
    /* B3:0/0 by a masked write; bit 1 (ready) refused */
    const uint8_t on[] = {2, 3, 0x85, 0, 0, 0x01, 0x00, 0x01, 0x00};
    const uint8_t rdy[] = {2, 3, 0x85, 0, 0, 0x02, 0x00, 0x00, 0x00};
    const uint8_t rb[] = {2, 3, 0x85, 0, 0};
    assert_int_equal(pccc(fd, h, 0xAB, on, sizeof on, r), 15);
    assert_int_equal(r[12], 0);
    assert_int_equal(pccc(fd, h, 0xA2, rb, sizeof rb, r), 17);
    assert_int_equal(g16(r + 15), 3); /* enable, ready */
    assert_int_equal(pccc(fd, h, 0xAB, rdy, sizeof rdy, r), 16);
    assert_int_equal(r[12], 0xF0);
    close(fd);
}

/* ---- many clients */

static void test_burst_in_one_segment(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    enum { N = 40 };
    static uint8_t q[N * 64];
    uint8_t c[64], r[256];
    int n = read_req(c, "T"), k = 0;
    for (int i = 0; i < N; i++) k += rr_frame(q + k, h, 1000 + (uint32_t)i, c, n);
    assert_int_equal(send_all(fd, q, (size_t)k), 0);
    float last = -1;
    for (int i = 0; i < N; i++) {
        int m = recv_frame(fd, r, sizeof r, WAIT_MS);
        assert_int_equal(m, 40 + 10);
        assert_int_equal(g32(r + 12), 1000 + (uint32_t)i); /* in order */
        assert_int_equal(r[42], 0);
        float t = gf(r + 46);
        assert_true(t >= last);
        last = t;
    }
    close(fd);
}

static void test_many_clients(void **state)
{
    (void)state;
    enum { N = 300 };
    static int fd[N];
    static uint32_t h[N];
    for (int i = 0; i < N; i++) {
        fd[i] = dial(en_port);
        assert_true(fd[i] >= 0);
    }
    for (int i = 0; i < N; i++) {
        h[i] = reg(fd[i]);
        assert_true(h[i] != 0);
    }
    for (int i = 0; i < N; i++) assert_false(isnan(read_real(fd[i], h[i], "Prot")));
    for (int i = 0; i < N; i++) close(fd[i]);
}

static void test_stalled_client(void **state)
{
    (void)state;
    /* one sends half a frame and stops; one floods and never reads */
    int stall = dial(en_port), flood = dial(en_port), fd = dial(en_port);
    uint32_t hs = reg(stall), hf = reg(flood), h = reg(fd);
    assert_true(hs && hf && h);
    uint8_t c[64], q[256];
    int n = read_req(c, "Rn"), k = rr_frame(q, hs, 1, c, n);
    assert_int_equal(send_all(stall, q, (size_t)k / 2), 0);
    int rcv = 4096;
    setsockopt(flood, SOL_SOCKET, SO_RCVBUF, &rcv, sizeof rcv);
    struct pollfd p = {flood, POLLOUT, 0};
    k = rr_frame(q, hf, 2, c, n);
    for (int i = 0; i < 20000 && poll(&p, 1, 0) == 1 && (p.revents & POLLOUT); i++)
        if (send(flood, q, (size_t)k, MSG_NOSIGNAL | MSG_DONTWAIT) <= 0) break;
    /* the third is served throughout */
    for (int i = 0; i < 50; i++) assert_false(isnan(read_real(fd, h, "Rn")));
    close(stall);
    close(flood);
    close(fd);
}

/* ---- one plant behind both protocols */

/* a Modbus request (function, data) and its reply's PDU into r: length */
static int modbus(int fd, const uint8_t *pdu, int n, uint8_t *r)
{
    uint8_t q[64];
    q[0] = 0;
    q[1] = 7;
    q[2] = q[3] = 0;
    q[4] = 0;
    q[5] = (uint8_t)(n + 1);
    q[6] = 1;
    memcpy(q + 7, pdu, (size_t)n);
    if (send_all(fd, q, (size_t)(7 + n))) return -1;
    uint8_t h[7];
    if (recv_n(fd, h, 7, WAIT_MS)) return -1;
    int len = (h[4] << 8 | h[5]) - 1;
    if (len < 1 || len > 250 || recv_n(fd, r, len, WAIT_MS)) return -1;
    return len;
}

static void test_both_protocols(void **state)
{
    (void)state;
    int mb = dial(mb_port), fd = dial(en_port);
    assert_true(mb >= 0 && fd >= 0);
    uint32_t h = reg(fd);
    /* EtherNet/IP writes RpmSp: Modbus reads it at once (holding 2-3) */
    uint8_t c[64], r[256], v[4];
    pf(v, 66.5f);
    int n = write_req(c, "RpmSp", 0xCA, v, 4);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_int_equal(r[2], 0);
    const uint8_t rd[] = {3, 0, 2, 0, 2};
    assert_int_equal(modbus(mb, rd, sizeof rd, r), 6);
    uint32_t u = (uint32_t)r[2] << 24 | (uint32_t)r[3] << 16 | (uint32_t)r[4] << 8 | r[5];
    float f;
    memcpy(&f, &u, 4);
    assert_true(f == 66.5f);
    /* Modbus writes the feed set-point (holding 4, psi): EtherNet/IP's
     * FeedSp follows once the plant period takes it */
    const uint8_t wr[] = {6, 0, 4, 0x03, 0x84}; /* 900 */
    assert_int_equal(modbus(mb, wr, sizeof wr, r), 5);
    float sp = NAN;
    for (int i = 0; i < 100 && !(sp == 900.0f); i++) {
        sp = read_real(fd, h, "FeedSp");
        if (!(sp == 900.0f)) nap_ms(20);
    }
    assert_true(sp == 900.0f);
    /* and the plant takes it: the echo */
    float echo = NAN;
    for (int i = 0; i < 100 && !(echo == 900.0f); i++) {
        echo = read_real(fd, h, "FeedSpEcho");
        if (!(echo == 900.0f)) nap_ms(20);
    }
    assert_true(echo == 900.0f);
    close(mb);
    close(fd);
}

/* requests made of plausible pieces and noise, from a fixed seed: each
 * answered with a well-formed reply to the service it names, the session
 * still served after them all */
static uint32_t lcg(uint32_t *x)
{
    *x = *x * 1103515245u + 12345u;
    return *x >> 8;
}

static void test_random_requests(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd), x = 20;
    static const uint8_t svc[] = {0x4C, 0x4D, 0x4E, 0x0A, 0x52, 0x54, 0x4E, 0x4B, 0x55, 0x01, 0x0E, 0x33};
    static const uint8_t paths[][8] = {
        {3, 0x91, 4, 'F', 'e', 'e', 'd'}, {2, 0x20, 0x02, 0x24, 0x01}, {2, 0x20, 0x06, 0x24, 0x01},
        {2, 0x20, 0x67, 0x24, 0x01},      {2, 0x20, 0x6B, 0x24, 0x01}, {2, 0x20, 0x01, 0x24, 0x01},
        {3, 0x91, 6, 'F', 'e', 'e', 'd'}, {0}};
    for (int it = 0; it < 3000; it++) {
        uint8_t c[128], r[1100];
        int k = 0;
        c[k++] = svc[lcg(&x) % sizeof svc];
        const uint8_t *p = paths[lcg(&x) % 8];
        c[k++] = p[0];
        for (int i = 0; i < 2 * p[0]; i++) c[k++] = i + 1 < 8 ? p[i + 1] : (uint8_t)lcg(&x);
        int nd = (int)(lcg(&x) % 60);
        for (int i = 0; i < nd; i++) {
            uint32_t v = lcg(&x);
            /* small numbers now and then: counts, sizes, offsets that fit */
            c[k++] = (uint8_t)(v % 4 == 0 ? v % 16 : v >> 4);
        }
        int m = rr(fd, h, c, k, r);
        assert_true(m >= 4);
        assert_int_equal(r[0], c[0] | 0x80);
        assert_int_equal(r[1], 0);
        assert_true(4 + 2 * r[3] <= m);
    }
    assert_false(isnan(read_real(fd, h, "Feed")));
    close(fd);
}

static void test_command_line(void **state)
{
    (void)state;
    const char *bad[][4] = {{"--proto", "profinet", NULL, NULL},
                            {"--enip-port", "0", NULL, NULL},
                            {"--enip-port", "70000", NULL, NULL}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        pid_t pid = fork();
        if (pid == 0) {
            int null = open("/dev/null", 1);
            dup2(null, 1);
            dup2(null, 2);
            execl(drl, drl, "plc", bad[i][0], bad[i][1], (char *)NULL);
            _exit(127);
        }
        int st = 0;
        waitpid(pid, &st, 0);
        assert_true(WIFEXITED(st));
        assert_int_equal(WEXITSTATUS(st), 64);
    }
}

/* ---- faults: the EtherNet/IP image carries them as the registers do */

/* a REAL tag: 0 and its value, or -1 when it does not read */
static int read_f(int fd, uint32_t h, const char *name, float *v)
{
    uint8_t c[64], r[256];
    int n = read_req(c, name), m = rr(fd, h, c, n, r);
    if (m != 10 || r[2] != 0 || g16(r + 4) != 0xCA) return -1;
    *v = gf(r + 6);
    return 0;
}

/* N7:i through PCCC; -99999 when it does not read */
static int n7(int fd, uint32_t h, int i)
{
    uint8_t f[5] = {2, 7, 0x89, (uint8_t)i, 0}, r[64];
    int m = pccc(fd, h, 0xA2, f, 5, r);
    return m == 17 && r[12] == 0 ? (int)(int16_t)g16(r + 15) : -99999;
}

/* waits (bounded) for the heartbeat to pass beats: its last value */
static uint32_t beat_past(int fd, uint32_t h, uint32_t beats)
{
    uint8_t c[64], r[64];
    int n = read_req(c, "Heartbeat");
    uint32_t b = 0;
    for (int i = 0; i < 1000; i++) {
        if (rr(fd, h, c, n, r) == 10) b = g32(r + 6);
        if (b > beats) break;
        nap_ms(20);
    }
    return b;
}

static int fault_setup(void **state)
{
    (void)state;
    signal(SIGPIPE, SIG_IGN);
    const char *e = getenv("DRL");
    if (e && *e) drl = e;
    faults[0] = "nan:prot@0";
    faults[1] = "range:rop@0";
    faults[2] = "freeze:feed@2";
    faults[3] = "garbage@15";
    return spawn();
}

static void test_fault_nan_range_freeze(void **state)
{
    (void)state;
    int fd = dial(en_port), mb = dial(mb_port);
    uint32_t h = reg(fd);
    uint8_t c[64], r[256], v[4];
    pf(v, 1500);
    int n = write_req(c, "FeedSp", 0xCA, v, 4);
    assert_int_equal(rr(fd, h, c, n, r), 4);
    assert_true(beat_past(fd, h, 250) > 250); /* t past 2.5 s: the freeze is on */
    assert_true(beat_past(fd, h, 250) < 1500); /* and garbage not yet */
    float prot, rop, f1, f2, t1, t2;
    assert_int_equal(read_f(fd, h, "Prot", &prot), 0);
    assert_true(isnan(prot));
    assert_int_equal(n7(fd, h, 4), -1);   /* prot psi: NaN reads -1 */
    assert_int_equal(read_f(fd, h, "Rop", &rop), 0);
    assert_true(rop == 1e6f);
    assert_int_equal(n7(fd, h, 6), -1);   /* rop x 10, past an INT's 16 bits */
    assert_int_equal(read_f(fd, h, "Feed", &f1), 0);
    assert_int_equal(read_f(fd, h, "T", &t1), 0);
    beat_past(fd, h, (uint32_t)lround(t1 * 100) + 30);
    assert_int_equal(read_f(fd, h, "Feed", &f2), 0);
    assert_int_equal(read_f(fd, h, "T", &t2), 0);
    assert_true(t2 > t1);
    assert_true(f1 > 0 && f1 == f2); /* frozen where it was at 2 s */
    assert_int_equal(n7(fd, h, 2), (int)lround(f1));
    /* the Modbus registers say the same */
    const uint8_t rd[] = {4, 0, 4, 0, 6};
    assert_int_equal(modbus(mb, rd, sizeof rd, r), 2 + 12);
    uint32_t u = (uint32_t)r[2] << 24 | (uint32_t)r[3] << 16 | (uint32_t)r[4] << 8 | r[5];
    float mf, mp;
    memcpy(&mf, &u, 4);
    u = (uint32_t)r[10] << 24 | (uint32_t)r[11] << 16 | (uint32_t)r[12] << 8 | r[13];
    memcpy(&mp, &u, 4);
    assert_true(mf == f1);
    assert_true(isnan(mp));
    close(fd);
    close(mb);
}

static void test_fault_garbage(void **state)
{
    (void)state;
    int fd = dial(en_port);
    uint32_t h = reg(fd);
    uint32_t b0 = beat_past(fd, h, 1550); /* t past 15.5 s: noise */
    assert_true(b0 > 1550);
    /* time read five times: noise, not a clock (a noise float lands in
     * a plausible time now and then, not five times in order) */
    float t[5];
    int clock = 1;
    for (int i = 0; i < 5; i++) {
        assert_int_equal(read_f(fd, h, "T", &t[i]), 0);
        if (!(t[i] > 15 && t[i] < 300) || (i && !(t[i] >= t[i - 1]))) clock = 0;
        nap_ms(30);
    }
    assert_false(clock);
    /* the heartbeat is kept alive, and Ready */
    uint32_t b1 = beat_past(fd, h, b0);
    assert_true(b1 > b0);
    uint8_t c[64], r[64];
    int n = read_req(c, "Ready");
    assert_int_equal(rr(fd, h, c, n, r), 7);
    assert_int_equal(r[6], 1);
    close(fd);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_register_session),
        cmocka_unit_test(test_wrong_session_handle),
        cmocka_unit_test(test_truncated_then_rest),
        cmocka_unit_test(test_frame_past_limit),
        cmocka_unit_test(test_unknown_command_and_options),
        cmocka_unit_test(test_bad_cpf),
        cmocka_unit_test(test_unknown_service_tag_class),
        cmocka_unit_test(test_writes),
        cmocka_unit_test(test_multiple_service_packet),
        cmocka_unit_test(test_unconnected_send),
        cmocka_unit_test(test_connected),
        cmocka_unit_test(test_identity_and_tag_list),
        cmocka_unit_test(test_pccc),
        cmocka_unit_test(test_burst_in_one_segment),
        cmocka_unit_test(test_many_clients),
        cmocka_unit_test(test_stalled_client),
        cmocka_unit_test(test_both_protocols),
        cmocka_unit_test(test_random_requests),
        cmocka_unit_test(test_command_line),
    };
    const struct CMUnitTest fault_tests[] = {
        cmocka_unit_test(test_fault_nan_range_freeze),
        cmocka_unit_test(test_fault_garbage),
    };
    int rc = cmocka_run_group_tests_name("plc/enip", tests, group_setup, group_teardown);
    plc_pid = -1;
    return rc | cmocka_run_group_tests_name("plc/enip faults", fault_tests, fault_setup,
                                            group_teardown);
}
