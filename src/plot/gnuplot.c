/* gnuplot.c - a script piped into gnuplot, its complaints kept for the
 * caller (nothing reaches our stderr), SIGPIPE held off while writing */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "plot/drl_plot.h"

extern char **environ;

int drl_gnuplot(const char *prog, const char *script, size_t len, char *msg,
                size_t msgn)
{
    if (msgn) msg[0] = 0;
    int in[2], er[2];
    if (pipe(in)) {
        snprintf(msg, msgn, "gnuplot: no pipe: %s", strerror(errno));
        return -1;
    }
    if (pipe(er)) {
        close(in[0]);
        close(in[1]);
        snprintf(msg, msgn, "gnuplot: no pipe: %s", strerror(errno));
        return -1;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, er[1], 2);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    posix_spawn_file_actions_addclose(&fa, er[0]);
    char *argv[] = {(char *)prog, NULL};
    pid_t pid;
    int rc = posix_spawnp(&pid, prog, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(er[1]);
    if (rc) {
        close(in[1]);
        close(er[0]);
        snprintf(msg, msgn, "%s: %s", prog, strerror(rc));
        return rc == ENOENT || rc == EACCES ? 1 : -1;
    }
    /* a gnuplot that quits early must not kill us with SIGPIPE */
    sigset_t pipe_set, old;
    sigemptyset(&pipe_set);
    sigaddset(&pipe_set, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
    fcntl(in[1], F_SETFL, O_NONBLOCK);
    size_t off = 0, ne = 0;
    char ebuf[512];
    int wfd = in[1], broke = 0;
    for (;;) {
        struct pollfd pf[2] = {{wfd, POLLOUT, 0}, {er[0], POLLIN, 0}};
        int np = poll(pf, 2, 30000);
        if (np < 0 && errno == EINTR) continue;
        if (np <= 0) break; /* a gnuplot stuck for 30 s */
        if (wfd >= 0 && (pf[0].revents & (POLLOUT | POLLERR | POLLHUP))) {
            ssize_t w = write(wfd, script + off, len - off);
            if (w > 0) off += (size_t)w;
            if (w < 0 && errno != EAGAIN && errno != EINTR) broke = 1;
            if (off == len || broke) {
                close(wfd);
                wfd = -1;
            }
        }
        if (pf[1].revents & (POLLIN | POLLHUP)) {
            char tmp[512];
            ssize_t r = read(er[0], tmp, sizeof tmp);
            if (r <= 0) break;
            for (ssize_t i = 0; i < r && ne < sizeof ebuf - 1; i++) ebuf[ne++] = tmp[i];
        }
    }
    if (wfd >= 0) close(wfd);
    close(er[0]);
    if (broke) {
        const struct timespec zero = {0, 0};
        sigtimedwait(&pipe_set, NULL, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    ebuf[ne] = 0;
    /* gnuplot's first complaint, on one line */
    char *p = ebuf;
    while (*p == '\n' || *p == ' ') p++;
    for (char *q = p; *q; q++)
        if (*q == '\n') *q = ' ';
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || broke) {
        snprintf(msg, msgn, "gnuplot failed%s%s", *p ? ": " : "", p);
        return -1;
    }
    if (*p) snprintf(msg, msgn, "%s", p); /* warnings */
    return 0;
}
