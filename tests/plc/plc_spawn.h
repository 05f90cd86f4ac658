/* plc_spawn.h - what the loopback tests share: a drl plc process started
 * on a port (its stdout read until it says it listens), the pass/fail
 * counts, and a nap */
#ifndef PLC_SPAWN_H
#define PLC_SPAWN_H

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static int passed, failed;
static void check(const char *name, int ok, const char *detail)
{
    if (ok) passed++;
    else {
        failed++;
        printf("FAIL: %s %s\n", name, detail ? detail : "");
    }
}

static inline double wall_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void nap(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
    nanosleep(&ts, NULL);
}

/* drl plc --port PORT --speed SPEED --duration DURATION, with at most
 * NOFILE descriptors (soft and hard limit; 0: as the caller has); *out is
 * its stdout, *line its first line.  Returns 0 when it listens, else -1
 * (the process is gone). */
static inline int plc_spawn_nofile(const char *drl, int port, const char *speed,
                                   const char *duration, long nofile, pid_t *pid,
                                   FILE **out, char *line, size_t n)
{
    char ps[16];
    snprintf(ps, sizeof ps, "%d", port);
    int pfd[2];
    line[0] = 0;
    if (pipe(pfd)) return -1;
    *pid = fork();
    if (*pid == 0) {
        struct rlimit rl = {(rlim_t)nofile, (rlim_t)nofile};
        if (nofile > 0 && setrlimit(RLIMIT_NOFILE, &rl)) _exit(126);
        dup2(pfd[1], 1);
        close(pfd[0]);
        execl(drl, drl, "plc", "--port", ps, "--speed", speed, "--duration",
              duration, (char *)NULL);
        _exit(127);
    }
    close(pfd[1]);
    *out = fdopen(pfd[0], "r");
    if (*out && fgets(line, (int)n, *out) && strstr(line, "listening on 127.0.0.1:"))
        return 0;
    kill(*pid, SIGKILL);
    waitpid(*pid, NULL, 0);
    return -1;
}

static inline int plc_spawn(const char *drl, int port, const char *speed,
                            const char *duration, pid_t *pid, FILE **out,
                            char *line, size_t n)
{
    return plc_spawn_nofile(drl, port, speed, duration, 0, pid, out, line, n);
}

#endif
