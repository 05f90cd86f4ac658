/* tcp.c - the TCP link under the field clients: connect, send and
 * receive, each bounded by a deadline (see tcp.h). */
#include <errno.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "field/tcp.h"

double drl_mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int drl_tcp_wait(int fd, short ev, double deadline)
{
    for (;;) {
        double left = deadline - drl_mono();
        if (left <= 0) return 0;
        struct pollfd p = {fd, ev, 0};
        int ms = (int)ceil(left * 1e3);
        int n = poll(&p, 1, ms < 1 ? 1 : ms);
        if (n > 0) return (p.revents & (POLLERR | POLLNVAL)) && !(p.revents & POLLIN)
                          ? -1 : 1;
        if (n == 0) continue; /* the deadline decides, not poll's rounding */
        if (errno != EINTR) return -1;
    }
}

drl_status drl_tcp_connect(const char *who, const char *host, int port,
                           double timeout, int *fdp, double *deadline,
                           drl_err *err)
{
    *fdp = -1;
    char ps[16];
    snprintf(ps, sizeof ps, "%d", port);
    struct addrinfo hint, *ai = NULL;
    memset(&hint, 0, sizeof hint);
    hint.ai_family = AF_UNSPEC;
    hint.ai_socktype = SOCK_STREAM;
    int g = getaddrinfo(host, ps, &hint, &ai);
    if (g)
        return drl_err_set(err, DRL_EIO, "%s: cannot find %s: %s", who, host,
                           gai_strerror(g));
    *deadline = drl_mono() + timeout;
    int e = ETIMEDOUT;
    for (struct addrinfo *a = ai; a && *fdp < 0; a = a->ai_next) {
        int fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                        a->ai_protocol);
        if (fd < 0) { e = errno; continue; }
        int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        if (connect(fd, a->ai_addr, a->ai_addrlen) < 0 && errno != EINPROGRESS) {
            e = errno;
            close(fd);
            continue;
        }
        int w = drl_tcp_wait(fd, POLLOUT, *deadline);
        int soerr = 0;
        socklen_t sl = sizeof soerr;
        if (w != 0 && getsockopt(fd, SOL_SOCKET, SO_ERROR, &soerr, &sl) < 0)
            soerr = errno;
        if (w != 0 && soerr == 0) {
            *fdp = fd;
        } else {
            e = w == 0 ? ETIMEDOUT : soerr;
            close(fd);
        }
    }
    freeaddrinfo(ai);
    if (*fdp < 0)
        return drl_err_set(err, DRL_EIO, "%s: cannot connect to %s:%d: %s",
                           who, host, port, strerror(e));
    return DRL_OK;
}

int drl_tcp_send(int fd, const unsigned char *b, int n, double deadline)
{
    int sent = 0;
    while (sent < n) {
        ssize_t w = send(fd, b + sent, (size_t)(n - sent), MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w > 0) { sent += (int)w; continue; }
        if (w < 0 && errno == EINTR) continue;
        if (w < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (drl_tcp_wait(fd, POLLOUT, deadline) != 1) return 1;
            continue;
        }
        return -1;
    }
    return 0;
}

int drl_tcp_take(int fd, unsigned char *b, int *got, int n, double deadline,
                 double cut, int truncated, const char **why)
{
    while (*got < n) {
        ssize_t r = recv(fd, b + *got, (size_t)(n - *got), MSG_DONTWAIT);
        if (r > 0) { *got += (int)r; continue; }
        if (r == 0) {
            *why = truncated && *got ? "the server closed the connection inside "
                                       "a reply (a truncated frame)"
                                     : "the server closed the connection";
            return -1;
        }
        if (errno == EINTR) continue;
        if (errno != EAGAIN && errno != EWOULDBLOCK) { *why = strerror(errno); return -1; }
        int at_cut = cut > 0 && cut < deadline;
        int w = drl_tcp_wait(fd, POLLIN, at_cut ? cut : deadline);
        if (w == 0 && at_cut) return 1;
        if (w == 0) {
            *why = *got ? "the reply did not arrive whole within the time-out"
                        : "no reply within the time-out";
            return -1;
        }
        if (w < 0) { *why = "the connection failed"; return -1; }
    }
    return 0;
}
