/*
 * bench.c - plant+controller steps per second on the Section 7.4 scenario,
 * measured side by side with a minimal hand-written loop of the same
 * equations, in one run (machines here are noisy: read the ratio).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "thesis/drl_thesis.h"
#include "lang.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------ the hand-written loop */

/* order <= 2: y = b0 u[k-d] + b1 u[k-1-d] + b2 u[k-2-d] - a1 y1 - a2 y2 */
typedef struct { double b0, b1, b2, a1, a2; int d; } lag;
typedef struct { double u[4096]; unsigned h; double y1, y2; } lagst;

static lag mklag(const drl_tf *tf)
{
    lag l = {tf->b[0], tf->nb > 1 ? tf->b[1] : 0.0, tf->nb > 2 ? tf->b[2] : 0.0,
             tf->na > 1 ? tf->a[1] : 0.0, tf->na > 2 ? tf->a[2] : 0.0,
             tf->delay};
    return l;
}

static double lagstep(const lag *l, lagst *s, double u)
{
    s->h = (s->h + 1) & 4095;
    s->u[s->h] = u;
    unsigned b = s->h - (unsigned)l->d;
    double y = l->b0 * s->u[b & 4095] + l->b1 * s->u[(b - 1) & 4095] +
               l->b2 * s->u[(b - 2) & 4095] - l->a1 * s->y1 - l->a2 * s->y2;
    s->y2 = s->y1;
    s->y1 = y;
    return y;
}

typedef struct { double kp, ki, kv, a, imin, imax, umax, i, yf; int primed; } pivh;

static double pivstep(pivh *p, double r, double y, double ts)
{
    double prev = p->yf, d = 0;
    if (!p->primed) { p->yf = y; p->primed = 1; }
    else { p->yf = p->a * p->yf + (1 - p->a) * y; d = p->kv * (p->yf - prev) / ts; }
    double e = r - y;
    p->i += p->ki * e * ts;
    if (p->i < p->imin) p->i = p->imin;
    if (p->i > p->imax) p->i = p->imax;
    double u = p->kp * e + p->i - d;
    return u < 0 ? 0 : (u > p->umax ? p->umax : u);
}

static lagst fu_s, fd_s, ru_s, rd_s;

/* returns steps; *depth_out to keep the work observable */
static long hand_run(const drl_recon *rc, const drl_drill *dr, double *depth_out)
{
    lag fu = mklag(&dr->feed.up), fd = mklag(&dr->feed.down);
    lag ru = mklag(&dr->rot.up), rd = mklag(&dr->rot.down);
    int fdiv = (int)lround(dr->feed.up.ts * 400);
    fu_s = fd_s = ru_s = rd_s = (lagst){{0}, 0, 0, 0};
    drl_pivcfg rnc, prc;
    drl_thesis_gains(rc, 1, &rnc, &prc);
    pivh rn = {rnc.k * rnc.kp, rnc.k * rnc.ki, rnc.kv, exp(-rnc.ts / rnc.tau),
               rnc.imin, rnc.imax, rnc.umax, rnc.preload, 0, 0};
    pivh pr = {prc.k * prc.kp, prc.k * prc.ki, prc.kv,
               prc.tau > 0 ? exp(-prc.ts / prc.tau) : 0, prc.imin, prc.imax,
               prc.umax, prc.preload, 0, 0};
    const double dt = 1.0 / 400;
    int cdiv = (int)lround(rc->ctl_ts / dt);
    double depth = 0.1, w = 0, n = 0, rnv = 0, prot = 0, u = 0;
    int mode = 0, layer = 0, ph = 0, fph = 0;
    long k = 0;
    drl_strata s;
    drl_thesis_bench(&s);
    for (; depth < 5.0; k++) {
        if (ph == 0) {
            if (mode == 0) { if (rnv < 0.5 && prot > 3200) mode = 1; }
            else if (rnv > 0.6) mode = 0;
            double ur = pivstep(&rn, mode ? 0.0 : 0.5, rnv, rc->ctl_ts);
            double up = pivstep(&pr, 2800, prot, rc->ctl_ts);
            u = mode ? up : ur;
        }
        if (++ph == cdiv) ph = 0;
        if (fph == 0) {
            double a = u - w;
            if (fabs(a) < 250) a = 0;
            double y1 = lagstep(&fu, &fu_s, u), y2 = lagstep(&fd, &fd_s, u);
            w = a >= 0 ? y1 : y2;
        }
        if (++fph == fdiv) fph = 0;
        double y1 = lagstep(&ru, &ru_s, 130), y2 = lagstep(&rd, &rd_s, 130);
        n = (130 - n) >= 0 ? y1 : y2;
        while (layer + 1 < s.n && depth >= s.top[layer + 1]) layer++;
        const double *A = s.rock[layer].a;
        double rop = 0;
        rnv = 0;
        double pd = 0;
        if (w > 0) { /* the power laws through one log per input */
            double lw = log(w);
            pd = A[6] * exp(A[7] * lw);
            if (n > 0) {
                double ln = log(n);
                rop = A[1] * exp(A[2] * lw + A[3] * ln);
                rnv = A[8] * exp(A[9] * lw + A[10] * ln);
            }
        }
        prot = pd + 325 + 1.8443 * n;
        depth += rop * dt / 3600;
    }
    *depth_out = depth;
    return k;
}

/* the Section 7.4 run as a script: parse, check, build, simulate */
static const char *const script74 =
    "use \"thesis\"\n"
    "run sec7_4 { drill: ph120a, strata: bench, controller: tuned,\n"
    "             rpm: 130 rpm, from: 0.1 ft, until: depth >= 5 ft }\n";

static const char *const script74h =
    "use \"thesis\"\n"
    "run sec7_4 { drill: ph120a, strata: bench, controller: tuned,\n"
    "             rpm: 130 rpm, from: 0.1 ft, until: time >= 3600 s }\n";

static double time_script(const char *text, int check_only, int reps,
                          const char *stdlib)
{
    drl_script_opts o;
    memset(&o, 0, sizeof o);
    o.stdlib_dir = stdlib;
    o.check_only = check_only;
    double best = 1e30;
    /* rep 0 warms the allocator up (a 1 h log is 31 MB), so both sides
     * are timed on reused memory */
    for (int i = 0; i <= reps; i++) {
        drl_script *s = drl_script_new(&o);
        double t0 = now();
        drl_script_status st = drl_script_run_text(s, "bench.drl", text);
        double t1 = now();
        if (st != DRL_SCRIPT_OK) {
            char buf[512];
            drl_diag_format(drl_script_diag(s, 0), buf, sizeof buf);
            fprintf(stderr, "bench: script failed: %s", buf);
            exit(70);
        }
        drl_script_free(s);
        if (i > 0 && t1 - t0 < best) best = t1 - t0;
    }
    return best;
}

/* hour = 0: the scenario to 5 ft; else an hour of drilling on (the last
 * layer continues to 999 ft) */
static double time_c74(int reps, int hour)
{
    drl_recon rc;
    drl_recon_default(&rc);
    double best = 1e30;
    for (int i = 0; i <= reps; i++) {
        double t0 = now();
        drl_scenario *sc = malloc(sizeof *sc);
        drl_err e;
        drl_rec rec;
        if (drl_scenario_init(sc, DRL_SEC74, &rc, &e)) exit(70);
        if (hour) {
            sc->sim.cfg.depth_stop = 0;
            sc->sim.cfg.t_max = 3600;
        }
        drl_status st = drl_scenario_run(sc, &rec, NULL, NULL, &e);
        if (st && !(hour && st == DRL_ESTOP)) exit(70);
        drl_rec_free(&rec);
        free(sc);
        double t1 = now();
        if (i > 0 && t1 - t0 < best) best = t1 - t0;
    }
    return best;
}

extern char **environ;

/* wall time of a whole REPL process: start, load the stdlib, read its
 * input, print, leave; the first prompt comes no later than this */
static double time_repl(const char *drl, int reps)
{
    double best = 1e30;
    for (int i = 0; i < reps; i++) {
        int fd[2];
        if (pipe(fd)) return NAN;
        posix_spawn_file_actions_t fa;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_adddup2(&fa, fd[0], 0);
        posix_spawn_file_actions_addclose(&fa, fd[1]);
        posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
        char *argv[] = {(char *)drl, NULL};
        pid_t pid;
        double t0 = now();
        int rc = posix_spawn(&pid, drl, &fa, NULL, argv, environ);
        close(fd[0]);
        static const char in[] = "use \"thesis\"\n:quit\n";
        if (write(fd[1], in, sizeof in - 1) < 0) rc = -1;
        close(fd[1]);
        int status = 0;
        if (rc == 0) waitpid(pid, &status, 0);
        double t1 = now();
        posix_spawn_file_actions_destroy(&fa);
        if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return NAN;
        if (t1 - t0 < best) best = t1 - t0;
    }
    return best;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 200;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = malloc(sizeof *sc);
    drl_err e;
    if (!sc || drl_scenario_init(sc, DRL_SEC74, &rc, &e)) {
        fprintf(stderr, "bench: %s\n", sc ? e.msg : "out of memory");
        return 70;
    }
    double best_core = 1e30, best_hand = 1e30, best_rec = 1e30, chk = 0;
    long steps_core = 0, steps_hand = 0;
    drl_rec rec;
    drl_rec_init(&rec, drl_sim_rows_needed(&sc->sim), &e);
    /* interleave the contenders so load changes hit both alike */
    for (int round = 0; round < 5; round++) {
        double t0 = now();
        for (int i = 0; i < reps; i++) {
            drl_sim_reset(&sc->sim);
            if (drl_sim_run(&sc->sim, NULL, NULL, NULL, &e)) {
                fprintf(stderr, "bench: %s\n", e.msg);
                return 70;
            }
            steps_core = sc->sim.k + 1;
        }
        double t1 = now();
        for (int i = 0; i < reps; i++) steps_hand = hand_run(&rc, &sc->drill, &chk);
        double t2 = now();
        for (int i = 0; i < reps; i++) {
            drl_sim_reset(&sc->sim);
            rec.n = 0;
            drl_sim_run(&sc->sim, &rec, NULL, NULL, &e);
        }
        double t3 = now();
        if (t1 - t0 < best_core) best_core = t1 - t0;
        if (t2 - t1 < best_hand) best_hand = t2 - t1;
        if (t3 - t2 < best_rec) best_rec = t3 - t2;
    }
    double core = (double)steps_core * reps / best_core;
    double hand = (double)steps_hand * reps / best_hand;
    double recd = (double)steps_core * reps / best_rec;
    const double hour = 3600.0 * 400;
    printf("Section 7.4 scenario: %ld plant steps at 400 Hz per run, %d runs, "
           "best of 5 rounds\n", steps_core, reps);
    printf("  drl core (no recording)    %7.2f M steps/s   1 h of drilling in "
           "%6.1f ms\n", core / 1e6, 1e3 * hour / core);
    printf("  drl core (recording, 1/4)  %7.2f M steps/s   1 h of drilling in "
           "%6.1f ms\n", recd / 1e6, 1e3 * hour / recd);
    printf("  hand-written loop          %7.2f M steps/s   1 h of drilling in "
           "%6.1f ms  (%ld steps, depth %.3f)\n", hand / 1e6, 1e3 * hour / hand,
           steps_hand, chk);
    printf("  core / hand-written        %7.2f\n", core / hand);
    printf("  target: >= 20 M steps/s per core (1 h in < 75 ms)\n");
    drl_rec_free(&rec);
    free(sc);

    /* the same scenario from its .drl script against the C set-up, both
     * recording every 10 ms, interleaved */
    const char *lib = getenv("DRL_STDLIB") ? getenv("DRL_STDLIB") : "stdlib";
    double ts = 1e30, tc = 1e30, hs = 1e30, hc = 1e30;
    for (int round = 0; round < 3; round++) {
        double a = time_script(script74, 0, 10, lib), b = time_c74(10, 0);
        double c = time_script(script74h, 0, 3, lib), d = time_c74(3, 1);
        if (a < ts) ts = a;
        if (b < tc) tc = b;
        if (c < hs) hs = c;
        if (d < hc) hc = d;
    }
    printf("Section 7.4 (76 s of drilling) from its .drl script %7.2f ms, "
           "from C %7.2f ms: script / C %.2f\n", 1e3 * ts, 1e3 * tc, ts / tc);
    printf("the same set-up for 1 h of drilling:  script %7.2f ms, "
           "C %7.2f ms: script / C %.3f (target <= 1.10)\n", 1e3 * hs,
           1e3 * hc, hs / hc);
    double tl = time_script("use \"thesis\"\nuse \"tails\"\n", 1, 50, lib);
    printf("parse and check of the whole stdlib: %.2f ms (target < 5 ms)\n",
           1e3 * tl);
    const char *drl = getenv("DRL") ? getenv("DRL") : "build/drl";
    double tr = time_repl(drl, 20);
    if (isnan(tr))
        printf("REPL start-up: could not run %s\n", drl);
    else
        printf("REPL start-up to first prompt, stdlib loaded (a whole %s "
               "session): %.2f ms (target < 10 ms)\n", drl, 1e3 * tr);
    return 0;
}
