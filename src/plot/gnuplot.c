/* gnuplot.c - a script piped into gnuplot, its image and its complaints
 * kept for the caller (nothing reaches our stderr), SIGPIPE held off
 * while writing */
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

static void close_pair(int p[2])
{
    if (p[0] >= 0) close(p[0]);
    if (p[1] >= 0) close(p[1]);
}

int drl_gnuplot(const char *prog, const char *script, size_t len, FILE *img,
                char *msg, size_t msgn)
{
    if (msgn) msg[0] = 0;
    int in[2] = {-1, -1}, out[2] = {-1, -1}, er[2] = {-1, -1};
    if (pipe(in) || pipe(er) || (img && pipe(out))) {
        snprintf(msg, msgn, "gnuplot: no pipe: %s", strerror(errno));
        close_pair(in);
        close_pair(er);
        close_pair(out);
        return -1;
    }
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, er[1], 2);
    if (img) posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    else posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addclose(&fa, in[1]);
    posix_spawn_file_actions_addclose(&fa, er[0]);
    if (img) posix_spawn_file_actions_addclose(&fa, out[0]);
    char *argv[] = {(char *)prog, NULL};
    pid_t pid;
    int rc = posix_spawnp(&pid, prog, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(in[0]);
    close(er[1]);
    if (img) close(out[1]);
    if (rc) {
        close(in[1]);
        close(er[0]);
        if (img) close(out[0]);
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
    char ebuf[512], tmp[16384];
    /* until gnuplot has closed its output and its complaints */
    int wfd = in[1], ofd = img ? out[0] : -1, efd = er[0];
    int broke = 0, stuck = 0, img_err = 0;
    if (len == 0) {
        close(wfd);
        wfd = -1;
    }
    while (ofd >= 0 || efd >= 0) {
        struct pollfd pf[3] = {{wfd, POLLOUT, 0}, {ofd, POLLIN, 0}, {efd, POLLIN, 0}};
        int np = poll(pf, 3, 30000);
        if (np < 0 && errno == EINTR) continue;
        if (np <= 0) {
            stuck = 1;
            break;
        }
        if (wfd >= 0 && (pf[0].revents & (POLLOUT | POLLERR | POLLHUP))) {
            ssize_t w = write(wfd, script + off, len - off);
            if (w > 0) off += (size_t)w;
            if (w < 0 && errno != EAGAIN && errno != EINTR) broke = 1;
            if (off == len || broke) {
                close(wfd);
                wfd = -1;
            }
        }
        if (ofd >= 0 && (pf[1].revents & (POLLIN | POLLHUP | POLLERR))) {
            ssize_t r = read(ofd, tmp, sizeof tmp);
            if (r < 0 && errno == EINTR) continue;
            if (r <= 0) {
                close(ofd);
                ofd = -1;
            } else if (!img_err) {
                /* a full img is not fatal to gnuplot: keep draining it */
                errno = 0;
                if (fwrite(tmp, 1, (size_t)r, img) != (size_t)r)
                    img_err = errno ? errno : EIO;
            }
        }
        if (efd >= 0 && (pf[2].revents & (POLLIN | POLLHUP | POLLERR))) {
            ssize_t r = read(efd, tmp, sizeof tmp);
            if (r < 0 && errno == EINTR) continue;
            if (r <= 0) {
                close(efd);
                efd = -1;
            }
            for (ssize_t i = 0; i < r && ne < sizeof ebuf - 1; i++) ebuf[ne++] = tmp[i];
        }
    }
    if (wfd >= 0) {
        /* it closed its outputs without reading the whole script */
        if (!stuck) broke = 1;
        close(wfd);
    }
    if (ofd >= 0) close(ofd);
    if (efd >= 0) close(efd);
    if (stuck) kill(pid, SIGKILL);
    if (broke) {
        const struct timespec zero = {0, 0};
        sigtimedwait(&pipe_set, NULL, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (img && !img_err && fflush(img)) img_err = errno ? errno : EIO;
    ebuf[ne] = 0;
    /* gnuplot's first complaint, on one line */
    char *p = ebuf;
    while (*p == '\n' || *p == ' ') p++;
    for (char *q = p; *q; q++)
        if (*q == '\n') *q = ' ';
    if (stuck) {
        snprintf(msg, msgn, "gnuplot stopped: nothing from it in 30 s");
        return -1;
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || broke) {
        snprintf(msg, msgn, "gnuplot failed%s%s", *p ? ": " : "", p);
        return -1;
    }
    if (img_err) {
        snprintf(msg, msgn, "cannot keep gnuplot's image: %s", strerror(img_err));
        return -1;
    }
    if (*p) snprintf(msg, msgn, "%s", p); /* warnings */
    return 0;
}
