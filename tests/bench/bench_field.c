/*
 * bench_field.c - a 100 Hz field run against the virtual PLC on loopback:
 * how late each control period starts (median, 99th percentile, worst),
 * measured side by side with a bare 100 Hz sleep loop in the same run,
 * which is what the machine itself gives.  Target: p99 under 1 ms.
 *
 *   bench_field DRL [SECONDS]
 */
#include <math.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "field/drl_field.h"
#include "meas/drl_meas.h"
#include "thesis/drl_thesis.h"

extern char **environ;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void stats(const char *what, double *v, size_t n, double *p99)
{
    qsort(v, n, sizeof *v, drl_cmp_double);
    *p99 = v[(size_t)(0.99 * (double)(n - 1))];
    printf("%-34s %6zu periods: median %.3f ms, p99 %.3f ms, worst %.3f ms\n",
           what, n, v[n / 2] * 1e3, *p99 * 1e3, v[n - 1] * 1e3);
}

static drl_mb_point pt(int sig, drl_mb_table tab, int addr, drl_mb_type t)
{
    drl_mb_point p = {sig, tab, addr, t, DRL_MB_ABCD, 1, 0};
    return p;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_field DRL [SECONDS]\n");
        return 64;
    }
    double secs = argc > 2 ? atof(argv[2]) : 10;
    const double period = 0.01;
    size_t n = (size_t)(secs / period) + 16;
    double *late = malloc(n * sizeof *late), *bare = malloc(n * sizeof *bare);
    if (!late || !bare) return 70;

    /* the machine alone: a bare absolute-time sleep loop at 100 Hz */
    double t0 = mono();
    size_t nb = (size_t)(secs / period);
    for (size_t k = 1; k <= nb; k++) {
        double target = t0 + (double)k * period;
        struct timespec ts = {(time_t)floor(target),
                              (long)((target - floor(target)) * 1e9)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
        bare[k - 1] = mono() - target;
    }

    /* the virtual PLC, in real time */
    char port[16];
    snprintf(port, sizeof port, "%d", 30000 + (int)(getpid() % 20000));
    char dur[32];
    snprintf(dur, sizeof dur, "%g", secs + 30);
    char *pargv[] = {argv[1], "plc", "--port", port, "--duration", dur, NULL};
    pid_t pid;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", 1, 0);
    if (posix_spawn(&pid, argv[1], &fa, NULL, pargv, environ)) {
        perror("bench_field: drl plc");
        return 70;
    }
    usleep(300000);

    drl_mb_cfg c;
    memset(&c, 0, sizeof c);
    snprintf(c.host, sizeof c.host, "127.0.0.1");
    c.port = atoi(port);
    c.unit = 1;
    c.timeout = 0.005;
    c.read[c.nread++] = pt(1, DRL_MB_INPUT, 2, DRL_MB_F32);
    c.read[c.nread++] = pt(3, DRL_MB_INPUT, 4, DRL_MB_F32);
    c.read[c.nread++] = pt(5, DRL_MB_INPUT, 6, DRL_MB_F32);
    c.read[c.nread++] = pt(7, DRL_MB_INPUT, 8, DRL_MB_F32);
    c.read[c.nread++] = pt(6, DRL_MB_INPUT, 10, DRL_MB_F32);
    c.read[c.nread++] = pt(8, DRL_MB_INPUT, 12, DRL_MB_F32);
    c.read[c.nread++] = pt(DRL_MB_HEARTBEAT, DRL_MB_INPUT, 18, DRL_MB_U16);
    c.write[c.nwrite++] = pt(2, DRL_MB_HOLDING, 0, DRL_MB_F32);
    c.write[c.nwrite++] = pt(4, DRL_MB_HOLDING, 2, DRL_MB_F32);
    drl_drv d;
    drl_drv_modbus m;
    drl_err e;
    int rc = 0;
    if (drl_drv_modbus_init(&d, &m, &c, &e)) {
        fprintf(stderr, "bench_field: %s\n", e.msg);
        rc = 70;
    }
    /* Section 7.4's tuned controller at a 10 ms period */
    drl_recon r;
    drl_recon_default(&r);
    drl_pivcfg rn, prot;
    drl_presets p;
    drl_thesis_gains(&r, 1, &rn, &prot);
    drl_thesis_presets(&p);
    rn.ts = prot.ts = period;
    drl_ctl ctl;
    drl_guard_cfg gc;
    memset(&gc, 0, sizeof gc);
    gc.feed = (drl_cmd_limit){0, 4600, 0};
    gc.rpm = (drl_cmd_limit){0, 140, 0};
    gc.watchdog = 0.1;
    gc.safe = DRL_SAFE_RAMP;
    gc.ramp_rate = 2000;
    drl_guard g;
    drl_field_cfg fc;
    drl_field_cfg_default(&fc);
    fc.t_max = secs;
    fc.finish = 0;
    fc.rpm_set = 130;
    fc.late = late;
    fc.late_cap = n;
    drl_field_result res;
    if (!rc && (drl_ctl_init(&ctl, &rn, &prot, &p, DRL_LOGIC_SEC74, 0, &e) ||
                drl_guard_init(&g, &gc, &e) ||
                drl_field_run(&fc, &d, &ctl, &g, &res, &e))) {
        fprintf(stderr, "bench_field: %s\n", e.msg);
        rc = 70;
    }
    kill(pid, SIGTERM);
    waitpid(pid, NULL, 0);
    if (rc) return rc;
    printf("field run: %ld periods of 10 ms against drl plc on 127.0.0.1, %d "
           "trips, %ld missed, depth %.3f ft\n", res.periods, res.trips,
           res.missed, res.depth_end);
    double p99_bare, p99_field;
    stats("bare sleep loop, 100 Hz", bare, nb, &p99_bare);
    stats("field run (read, control, write)", late, res.nlate, &p99_field);
    printf("p99 ratio field/bare %.2f; target p99 < 1 ms: %s\n",
           p99_field / p99_bare, p99_field < 1e-3 ? "met" : "NOT met");
    free(late);
    free(bare);
    return 0;
}
