/* test_clients.c - drl plc serving many clients at once, none holding up
 * another: more than 1024 connections (past select()'s reach), a client
 * stalled mid-request, a client that never reads its replies, garbage and
 * frames that are not Modbus TCP, and the bound on clients.  Real server
 * processes on 127.0.0.1, raw sockets (the bytes are the point).  Timings
 * are asserted by orders of magnitude only (a request in under 0.2 s where
 * the fault costs 0.5 s).  Bounded: about 15 s, most of it waiting for the
 * server to drop the stalled clients. */
#include <errno.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "plc_spawn.h"

#define NMANY 1100 /* clients at once: past FD_SETSIZE in the server */
#define QUICK 0.2  /* s: a request answered; a stall costs 0.5 s */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* a connection to the server (not inherited by a second one) */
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
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

/* a read request (function fn, nb from addr) with transaction id tid */
static size_t req(uint8_t *q, int tid, int fn, int addr, int nb)
{
    uint8_t f[12] = {(uint8_t)(tid >> 8), (uint8_t)tid, 0, 0, 0, 6, 1, (uint8_t)fn,
                     (uint8_t)(addr >> 8), (uint8_t)addr, (uint8_t)(nb >> 8), (uint8_t)nb};
    memcpy(q, f, sizeof f);
    return sizeof f;
}

/* one whole reply within limit s: its length; 0 when the server closed the
 * connection, -1 on time-out, -2 when its header is not Modbus TCP */
static int reply(int fd, uint8_t *r, double limit)
{
    double end = now_s() + limit;
    int got = 0, need = 7;
    while (got < need) {
        double left = end - now_s();
        if (left <= 0) return -1;
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, (int)(left * 1000) + 1) <= 0) continue;
        ssize_t k = recv(fd, r + got, (size_t)(need - got), 0);
        if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (k <= 0) return 0;
        got += (int)k;
        if (got >= 6 && need == 7) {
            int len = (r[4] << 8) | r[5];
            if (r[2] || r[3] || len < 2 || len > 254) return -2;
            need = 6 + len;
        }
    }
    return got;
}

/* 1 when the server closes fd within limit s (whatever it sent first) */
static int closed_within(int fd, double limit)
{
    double end = now_s() + limit;
    uint8_t b[4096];
    for (;;) {
        double left = end - now_s();
        if (left <= 0) return 0;
        struct pollfd p = {fd, POLLIN, 0};
        if (poll(&p, 1, (int)(left * 1000) + 1) <= 0) continue;
        ssize_t k = recv(fd, b, sizeof b, MSG_DONTWAIT);
        if (k == 0 || (k < 0 && errno != EINTR && errno != EAGAIN)) return 1;
    }
}

/* 1 when r (n bytes) answers a read of input registers 18 and 19 with
 * transaction tid: the heartbeat and the status, running */
static int good_status(const uint8_t *r, int n, int tid)
{
    return n == 13 && r[0] == (uint8_t)(tid >> 8) && r[1] == (uint8_t)tid && r[2] == 0 &&
           r[3] == 0 && r[4] == 0 && r[5] == 7 && r[6] == 1 && r[7] == 4 && r[8] == 4 &&
           (r[12] & 1);
}

/* a status read on fd: 1 when answered right within limit s */
static int ask(int fd, int tid, double limit, double *took)
{
    uint8_t q[12], r[260];
    double t0 = now_s();
    if (send_all(fd, q, req(q, tid, 4, 18, 2))) return 0;
    int n = reply(fd, r, limit);
    if (took) *took = now_s() - t0;
    return good_status(r, n, tid);
}

/* plant time (input registers 0, 1: float32, the high word first) */
static double plant_t(int fd)
{
    uint8_t q[12], r[260];
    if (send_all(fd, q, req(q, 77, 4, 0, 2)) || reply(fd, r, 2) != 13) return NAN;
    uint32_t u = ((uint32_t)r[9] << 24) | ((uint32_t)r[10] << 16) | ((uint32_t)r[11] << 8) | r[12];
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static int alive(pid_t pid) { return waitpid(pid, NULL, WNOHANG) == 0; }

/* stops a server with SIGTERM: 1 when it exits 0 within 4 s */
static int stop(pid_t pid)
{
    kill(pid, SIGTERM);
    for (int i = 0; i < 80; i++) {
        int st;
        if (waitpid(pid, &st, WNOHANG) == pid) return WIFEXITED(st) && WEXITSTATUS(st) == 0;
        nap(0.05);
    }
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    return 0;
}

/* a server limited to 64 descriptors serves as many clients as it says,
 * refuses the next ones by closing them (not by hanging), and serves a
 * newcomer again once a place is free */
static void bound(const char *drl, int port)
{
    pid_t pid;
    FILE *out;
    char line[256];
    int ok = plc_spawn_nofile(drl, port, "1", "60", 64, &pid, &out, line, sizeof line) == 0;
    check("bounded_plc_starts", ok, line);
    if (!ok) return;
    const char *up = strstr(line, "up to ");
    int max = up ? atoi(up + 6) : 0;
    check("says_how_many_clients", max > 8 && max < 64, line);
    if (!(max > 8 && max < 64)) max = 8;
    int fd[80], nfd = max + 8, served = 0, refused = 0;
    for (int i = 0; i < nfd; i++) fd[i] = dial(port);
    for (int i = 0; i < max; i++) served += fd[i] >= 0 && ask(fd[i], i, 2, NULL);
    for (int i = max; i < nfd; i++) {
        uint8_t q[12];
        refused += fd[i] < 0 || send_all(fd[i], q, req(q, i, 4, 18, 2)) ||
                   closed_within(fd[i], 2);
    }
    char b[120];
    snprintf(b, sizeof b, "%d of %d served", served, max);
    check("serves_up_to_its_bound", served == max, b);
    snprintf(b, sizeof b, "%d of %d closed", refused, nfd - max);
    check("refuses_past_its_bound_by_closing", refused == nfd - max, b);
    for (int i = max; i < nfd; i++)
        if (fd[i] >= 0) close(fd[i]);
    close(fd[0]);
    /* the server sees the close in its own time: a few tries */
    int again = 0;
    for (int k = 0; k < 20 && !again; k++) {
        nap(0.1);
        int c = dial(port);
        again = c >= 0 && ask(c, 1000 + k, 1, NULL);
        if (c >= 0) close(c);
    }
    check("a_freed_place_serves_a_newcomer", again, NULL);
    for (int i = 1; i < max; i++)
        if (fd[i] >= 0) close(fd[i]);
    check("bounded_plc_stops_cleanly", stop(pid), NULL);
    fclose(out);
}

/* NMANY clients at once: every one, the newest included, answered */
static void many(int port, pid_t pid)
{
    static int fd[NMANY];
    static uint8_t buf[NMANY][16];
    static int got[NMANY];
    struct pollfd *pf = calloc(NMANY, sizeof *pf);
    int nconn = 0;
    for (int i = 0; i < NMANY; i++) {
        fd[i] = dial(port);
        nconn += fd[i] >= 0;
    }
    char b[160];
    snprintf(b, sizeof b, "%d of %d connected (%s)", nconn, NMANY, strerror(errno));
    check("1100_clients_connect", nconn == NMANY, b);
    for (int i = 0; i < NMANY; i++) {
        uint8_t q[12];
        if (fd[i] >= 0) send_all(fd[i], q, req(q, i, 4, 18, 2));
    }
    /* the replies, from whichever is ready; 15 s bounds a server that
     * never answers some */
    int done = 0, good = 0;
    double end = now_s() + 15;
    while (done < nconn && now_s() < end && pf) {
        int np = 0;
        for (int i = 0; i < NMANY; i++)
            if (fd[i] >= 0 && got[i] < 13) pf[np++] = (struct pollfd){fd[i], POLLIN, 0};
        if (poll(pf, (nfds_t)np, 200) <= 0) continue;
        for (int i = 0, j = 0; i < NMANY; i++) {
            if (fd[i] < 0 || got[i] >= 13) continue;
            if (pf[j++].revents == 0) continue;
            ssize_t k = recv(fd[i], buf[i] + got[i], (size_t)(13 - got[i]), MSG_DONTWAIT);
            if (k <= 0 && !(k < 0 && errno == EAGAIN)) got[i] = 99; /* closed */
            else if (k > 0) got[i] += (int)k;
            if (got[i] >= 13) {
                done++;
                good += got[i] == 13 && good_status(buf[i], 13, i);
            }
        }
    }
    snprintf(b, sizeof b, "%d of %d answered right", good, nconn);
    check("every_one_of_1100_clients_answered", good == NMANY, b);
    int newest = NMANY - 1;
    check("the_newest_client_answered", fd[newest] >= 0 && got[newest] == 13 &&
          good_status(buf[newest], 13, newest), NULL);
    /* and again, with all of them still connected */
    check("the_newest_answered_again", fd[newest] >= 0 && ask(fd[newest], 4242, 2, NULL),
          NULL);
    check("survives_1100_clients", alive(pid), NULL);
    for (int i = 0; i < NMANY; i++)
        if (fd[i] >= 0) close(fd[i]);
    free(pf);
}

int main(void)
{
    const char *drl = getenv("DRL") ? getenv("DRL") : "build/drl";
    int port = 12000 + (int)(getpid() % 8000);
    char b[200];
    /* room for NMANY sockets of our own */
    struct rlimit rl;
    getrlimit(RLIMIT_NOFILE, &rl);
    if (rl.rlim_cur != RLIM_INFINITY && rl.rlim_cur < NMANY + 100) {
        rlim_t want = NMANY + 100;
        rl.rlim_cur = rl.rlim_max != RLIM_INFINITY && rl.rlim_max < want ? rl.rlim_max : want;
        setrlimit(RLIMIT_NOFILE, &rl);
        getrlimit(RLIMIT_NOFILE, &rl);
    }
    snprintf(b, sizeof b, "descriptor limit %ld, %d needed", (long)rl.rlim_cur, NMANY + 100);
    int room = rl.rlim_cur == RLIM_INFINITY || rl.rlim_cur >= NMANY + 100;
    check("test_has_room_for_1100_sockets", room, b);

    bound(drl, port + 1);

    pid_t pid;
    FILE *out;
    char line[256];
    int ready = plc_spawn(drl, port, "5", "600", &pid, &out, line, sizeof line) == 0;
    check("plc_starts", ready, line);
    if (!ready) {
        printf("clients: %d passed, %d failed\n", passed, failed);
        return 1;
    }
    check("plc_allows_4096_clients", strstr(line, "up to 4096 clients") != NULL, line);
    int c = dial(port);
    check("a_client_connects", c >= 0, strerror(errno));
    double w0 = now_s(), p0 = plant_t(c);

    /* stalled mid-request: 3 bytes of a 12-byte request, then nothing;
     * s1 sends the rest later, s2 never does */
    uint8_t q[300];
    int s1 = dial(port), s2 = dial(port);
    req(q, 7, 4, 18, 2);
    check("stallers_send_3_bytes", s1 >= 0 && s2 >= 0 && !send_all(s1, q, 3) &&
          !send_all(s2, q, 3), NULL);
    double t_stall = now_s();

    /* a client that asks and asks and never reads: its replies back up
     * in the sockets, and then its requests */
    int f = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    int small = 4096;
    setsockopt(f, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    setsockopt(f, SOL_SOCKET, SO_SNDBUF, &small, sizeof small);
    {
        struct sockaddr_in a;
        memset(&a, 0, sizeof a);
        a.sin_family = AF_INET;
        a.sin_port = htons((uint16_t)port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        if (connect(f, (struct sockaddr *)&a, sizeof a)) f = -1;
    }
    long nflood = 0;
    double quiet = 0;
    for (int k = 0; f >= 0 && nflood < 200000 && k < 100000; k++) {
        req(q, (int)nflood, 4, 0, 27);
        ssize_t w = send(f, q, 12, MSG_DONTWAIT | MSG_NOSIGNAL);
        if (w == 12) {
            nflood++;
            quiet = 0;
        } else if (w < 0 && errno == EAGAIN) {
            /* full: a little more time for the server to take some */
            if (quiet == 0) quiet = now_s();
            else if (now_s() - quiet > 0.5) break;
            nap(0.01);
        } else
            break; /* a part of a request: the server is stuck on it too */
    }
    double t_flood = now_s();
    snprintf(b, sizeof b, "%ld requests sent", nflood);
    check("the_non_reader_backs_up", f >= 0 && nflood > 1000, b);

    many(port, pid);

    /* another client's 50 requests, with the stallers and the non-reader
     * still connected and a fresh one stalling every 5 requests: each
     * answered well inside the 0.5 s a blocking read of a stalled client
     * would cost */
    double worst = 0, total = 0;
    int answered = 0, fresh[10];
    req(q, 9, 4, 18, 2);
    for (int i = 0; i < 50; i++) {
        if (i % 5 == 0) {
            fresh[i / 5] = dial(port);
            if (fresh[i / 5] >= 0) send_all(fresh[i / 5], q, 3);
            nap(0.01); /* for the server to see those 3 bytes first */
        }
        double took = 9;
        answered += ask(c, 100 + i, 2, &took);
        if (took > worst) worst = took;
        total += took;
    }
    snprintf(b, sizeof b, "%d of 50 answered, worst %.3f s, total %.3f s", answered,
             worst, total);
    check("50_requests_answered_past_a_stalled_client", answered == 50, b);
    check("none_waits_for_the_stalled_client", worst < QUICK, b);
    check("all_50_far_below_50_stalls", total < 50 * 0.5 / 10, b);
    for (int i = 0; i < 10; i++)
        if (fresh[i] >= 0) close(fresh[i]);

    /* a request one byte at a time is answered once whole */
    req(q, 8, 4, 18, 2);
    int trickled = 1;
    for (int i = 0; i < 12 && trickled; i++) {
        trickled = !send_all(c, q + i, 1);
        nap(0.01);
    }
    uint8_t r[300];
    int n = reply(c, r, 2);
    check("a_request_in_12_pieces_is_answered", trickled && good_status(r, n, 8), NULL);

    /* two requests in one write: two replies, in order */
    size_t k2 = req(q, 21, 4, 18, 2);
    k2 += req(q + k2, 22, 4, 18, 2);
    int two = !send_all(c, q, k2);
    n = reply(c, r, 2);
    two = two && good_status(r, n, 21);
    n = reply(c, r, 2);
    check("two_requests_in_one_write_two_replies", two && good_status(r, n, 22), NULL);

    /* s1, stalled some seconds, still there: the rest of its request */
    if (now_s() - t_stall < 2) nap(2 - (now_s() - t_stall));
    req(q, 7, 4, 18, 2);
    int s1ok = !send_all(s1, q + 3, 9);
    n = reply(s1, r, 2);
    check("a_stalled_request_completed_is_answered", s1ok && good_status(r, n, 7), NULL);

    /* one client's bad bytes close it, and it alone */
    struct {
        const char *name;
        uint8_t b[24];
        size_t n;
    } bad[] = {
        {"garbage", "GET / HTTP/1.0\r\n\r\n", 18},
        {"protocol_id_1", {0, 1, 0, 1, 0, 6, 1, 4, 0, 18, 0, 2}, 12},
        {"length_65535", {0, 1, 0, 0, 0xFF, 0xFF, 1, 4, 0, 18, 0, 2}, 12},
        {"length_255_a_261_byte_frame", {0, 1, 0, 0, 0, 255, 1, 4, 0, 18, 0, 2}, 12},
        {"length_0", {0, 1, 0, 0, 0, 0, 1, 4, 0, 18, 0, 2}, 12},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int g = dial(port);
        int sent = g >= 0 && !send_all(g, bad[i].b, bad[i].n);
        double took = 9;
        int other = ask(c, 300 + (int)i, 2, &took);
        snprintf(b, sizeof b, "%s: closed_%s", bad[i].name, sent ? "" : "(not sent)");
        check(b, sent && closed_within(g, 2), NULL);
        snprintf(b, sizeof b, "%s: another_client_answered %.3f s", bad[i].name, took);
        check(b, other && took < QUICK, NULL);
        if (g >= 0) close(g);
    }
    /* frames that are Modbus TCP but a bad request: an exception reply,
     * at once, and the connection kept */
    {
        int g = dial(port);
        /* an unknown function code: illegal function */
        uint8_t u[8] = {0, 5, 0, 0, 0, 2, 1, 0x41};
        double t1 = now_s();
        int sent = g >= 0 && !send_all(g, u, sizeof u);
        n = reply(g, r, 2);
        double took = now_s() - t1;
        snprintf(b, sizeof b, "%d bytes, %.3f s", n, took);
        check("unknown_function_is_exception_1_at_once", sent && n == 9 && r[1] == 5 &&
              r[7] == 0xC1 && r[8] == 1 && took < QUICK, b);
        /* the longest frame, 260 bytes: answered (function 0x41 again) */
        uint8_t big[260];
        memset(big, 0xAA, sizeof big);
        memcpy(big, (uint8_t[]){0, 6, 0, 0, 0, 254, 1, 0x41}, 8);
        n = g >= 0 && !send_all(g, big, sizeof big) ? reply(g, r, 2) : -1;
        check("a_260_byte_frame_is_answered", n == 9 && r[1] == 6 && r[7] == 0xC1, NULL);
        /* a read with a byte too many in its frame: illegal data value */
        uint8_t x[13] = {0, 9, 0, 0, 0, 7, 1, 4, 0, 18, 0, 2, 0};
        n = g >= 0 && !send_all(g, x, sizeof x) ? reply(g, r, 2) : -1;
        check("a_misframed_read_is_exception_3", n == 9 && r[1] == 9 && r[7] == 0x84 &&
              r[8] == 3, NULL);
        /* past the map: illegal data address; too many: illegal value */
        n = g >= 0 && !send_all(g, q, req(q, 10, 4, 20, 10)) ? reply(g, r, 2) : -1;
        check("a_read_past_the_map_is_exception_2", n == 9 && r[7] == 0x84 && r[8] == 2,
              NULL);
        n = g >= 0 && !send_all(g, q, req(q, 11, 3, 0, 126)) ? reply(g, r, 2) : -1;
        check("126_registers_is_exception_3", n == 9 && r[7] == 0x83 && r[8] == 3, NULL);
        check("the_connection_is_kept_after_exceptions", g >= 0 && ask(g, 12, 2, NULL),
              NULL);
        if (g >= 0) close(g);
    }
    check("survives_bad_clients", alive(pid), NULL);

    /* the stalled and the non-reading clients are dropped, in time: s1
     * lived over 2 s stalled, s2 and the non-reader go within 25 s */
    check("a_client_stalled_mid_request_is_dropped",
          closed_within(s2, 25 - (now_s() - t_stall)), NULL);
    check("a_client_that_never_reads_is_dropped",
          f >= 0 && closed_within(f, 25 - (now_s() - t_flood)), NULL);
    check("others_still_served", ask(c, 500, 2, NULL), NULL);

    /* the plant kept to its clock (5 x real time) through all of it */
    double w1 = now_s(), p1 = plant_t(c);
    snprintf(b, sizeof b, "plant %.2f s in %.2f s of wall time", p1 - p0, w1 - w0);
    check("the_plant_keeps_real_time", (p1 - p0) / (w1 - w0) > 5 * 0.6 &&
          (p1 - p0) / (w1 - w0) < 5 * 1.4, b);
    if (c >= 0) close(c);
    if (s1 >= 0) close(s1);
    if (s2 >= 0) close(s2);
    if (f >= 0) close(f);
    check("stops_cleanly_on_sigterm", stop(pid), NULL);
    fclose(out);
    printf("clients: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
