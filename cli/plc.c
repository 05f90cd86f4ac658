/* plc.c - drl plc: a virtual drill behind a Modbus TCP server.  The plant
 * (the P&H 120A of the thesis on the Table 10 bench) runs in real time, or
 * faster; its sensors are published in input registers, its feed and rpm
 * set-points are taken from holding registers.  It is the peer a field
 * script is commissioned against before it meets a drill.  The program's
 * side: it prints and exits; the plant is the core library's.
 *
 * Register map (word order ABCD, big-endian words as Modbus sends them):
 *   input registers (function 4), float32 pairs:
 *     0 t (s)   2 depth (ft)   4 feed (psi)   6 rpm   8 prot (psi)
 *     10 rop (ft/hr)   12 rn (in/rev)   14 feed set-point echo (psi)
 *     16 rpm set-point echo (rpm)
 *   input registers, uint16:
 *     18 heartbeat (one more every plant period, wrapping)
 *     19 status: bit 0 running, bit 1 coil 0
 *     20 feed psi   21 rpm x 10   22 prot psi   23 depth x 100 ft
 *     24 rop x 10 ft/hr   25 rn x 1000 in/rev
 *     26 write requests received (wrapping)
 *   coil 0: a controller in charge (written by its enable output),
 *     mirrored in status bit 1; discrete input 0: ready (1 while running)
 *   holding registers (functions 3, 6, 16):
 *     0 feed set-point (float32, psi)   2 rpm set-point (float32, rpm)
 *     4 feed set-point (uint16 psi)     5 rpm set-point x 10 (uint16)
 *       (a write to 4 or 5 replaces the float set-point)
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>

#include <modbus/modbus.h>

#include "field/drl_field.h"
#include "thesis/drl_thesis.h"
#include "plc.h"

#define NIN 27
#define NHOLD 6

/* float32 in two registers, word order ABCD (the high word first), by
 * the core's Modbus packing (libmodbus 3.1.6's float helpers swap bytes
 * wrongly on little endian machines) */
static const drl_mb_point f32 = {0, DRL_MB_INPUT, 0, DRL_MB_F32, DRL_MB_ABCD, 1, 0};

static void f32_set(double v, uint16_t *r)
{
    /* a value a float cannot hold is stored as the nearest it can */
    (void)drl_mb_encode(&f32, v, r);
}

static double f32_get(const uint16_t *r) { return drl_mb_decode(&f32, r); }

static volatile sig_atomic_t plc_stop;
static void on_term(int sig)
{
    (void)sig;
    plc_stop = 1;
}

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint16_t u16(double x)
{
    return x <= 0 ? 0 : x >= 65535 ? 65535 : (uint16_t)lround(x);
}

/* the signals a fault may name, and their float register pair (index) */
static const struct { const char *name; int idx; } fsig[] = {
    {"depth", 1}, {"feed", 2}, {"rpm", 3}, {"prot", 4}, {"rop", 5}, {"rn", 6}};

int plc_parse_fault(plc_opts *o, const char *s)
{
    static const char *const kinds[] = {"nan", "range", "freeze", "garbage"};
    if (o->nfault >= 8) return -1;
    const char *at = strchr(s, '@');
    if (!at) return -1;
    int kind = -1, sig = -1;
    for (int k = 0; k < 4; k++) {
        size_t n = strlen(kinds[k]);
        if (!strncmp(s, kinds[k], n) && (s[n] == ':' || s + n == at)) {
            kind = k;
            if (s[n] == ':') {
                const char *nm = s + n + 1;
                for (size_t j = 0; j < sizeof fsig / sizeof fsig[0]; j++)
                    if (strlen(fsig[j].name) == (size_t)(at - nm) &&
                        !strncmp(nm, fsig[j].name, (size_t)(at - nm)))
                        sig = fsig[j].idx;
            }
        }
    }
    if (kind < 0 || (kind == PLC_GARBAGE) != (sig < 0)) return -1;
    char *end;
    double t = strtod(at + 1, &end);
    if (*end || !(t >= 0) || !isfinite(t)) return -1;
    o->fault[o->nfault].kind = kind;
    o->fault[o->nfault].sig = sig;
    o->fault[o->nfault].at = t;
    o->nfault++;
    return 0;
}

static void publish(modbus_mapping_t *mb, double t, const drl_plantsig *s,
                    double fset, double rset, unsigned beat, const plc_opts *o,
                    double *frozen, uint64_t *rng)
{
    uint16_t *r = mb->tab_input_registers;
    double v[9] = {t, s->depth, s->feed, s->rpm, s->prot, s->rop, s->rn, fset, rset};
    int garbage = 0;
    for (int i = 0; i < o->nfault; i++) {
        int k = o->fault[i].sig;
        if (t < o->fault[i].at) {
            if (k >= 0) frozen[k] = v[k];
            continue;
        }
        switch (o->fault[i].kind) {
        case PLC_NAN: v[k] = NAN; break;
        case PLC_RANGE: v[k] = 1e6; break;
        case PLC_FREEZE: v[k] = frozen[k]; break;
        default: garbage = 1; break;
        }
    }
    for (int i = 0; i < 9; i++) f32_set(v[i], r + 2 * i);
    r[18] = (uint16_t)beat;
    r[19] = (uint16_t)(1 | (mb->tab_bits[0] ? 2 : 0));
    r[20] = isnan(v[2]) ? 65535 : u16(v[2]);
    r[21] = isnan(v[3]) ? 65535 : u16(10 * v[3]);
    r[22] = isnan(v[4]) ? 65535 : u16(v[4]);
    r[23] = isnan(v[1]) ? 65535 : u16(100 * v[1]);
    r[24] = isnan(v[5]) ? 65535 : u16(10 * v[5]);
    r[25] = isnan(v[6]) ? 65535 : u16(1000 * v[6]);
    if (garbage) /* noise in every register but the heartbeat: it must
                  * look alive to be a garbage test, not a watchdog one */
        for (int i = 0; i < 26; i++) {
            if (i == 18) continue;
            *rng = *rng * 6364136223846793005ULL + 1442695040888963407ULL;
            r[i] = (uint16_t)(*rng >> 48);
        }
}

int plc_main(const plc_opts *o)
{
    drl_err e;
    drl_drill *dr = malloc(sizeof *dr);
    drl_strata *st = malloc(sizeof *st);
    if (!dr || !st) {
        fprintf(stderr, "drl plc: out of memory\n");
        free(dr);
        free(st);
        return 70;
    }
    drl_thesis_bench(st);
    if (drl_thesis_ph120a(dr, DRL_ACT_THESIS, 1, &e) ||
        drl_act_set_rate(&dr->feed, 0.0025, &e) || drl_act_set_rate(&dr->rot, 0.0025, &e)) {
        fprintf(stderr, "drl plc: %s\n", e.msg);
        free(dr);
        free(st);
        return 70;
    }
    drl_act_reset(&dr->feed, 0);
    drl_act_reset(&dr->rot, 0);
    /* coil 0: a controller in charge (its enable output), mirrored in
     * status bit 1; discrete input 0: ready */
    modbus_mapping_t *mb = modbus_mapping_new(1, 1, NHOLD, NIN);
    if (mb) {
        mb->tab_bits[0] = 0;
        mb->tab_input_bits[0] = 1;
    }
    modbus_t *ctx = modbus_new_tcp(o->bind, o->port);
    if (!mb || !ctx) {
        fprintf(stderr, "drl plc: cannot set up Modbus TCP on %s:%d\n", o->bind, o->port);
        free(dr);
        free(st);
        if (mb) modbus_mapping_free(mb);
        if (ctx) modbus_free(ctx);
        return 70;
    }
    int server = modbus_tcp_listen(ctx, 8);
    if (server < 0) {
        fprintf(stderr, "drl plc: cannot listen on %s:%d: %s\n", o->bind, o->port,
                modbus_strerror(errno));
        modbus_mapping_free(mb);
        modbus_free(ctx);
        free(dr);
        free(st);
        return 74;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_term;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    plc_stop = 0;
    printf("drl plc: listening on %s:%d (P&H 120A on the Table 10 bench, %g x "
           "real time)\n", o->bind, o->port, o->speed);
    fflush(stdout);

    drl_plantsig s;
    memset(&s, 0, sizeof s);
    s.depth = 0.1;
    s.layer = drl_strata_find(st, s.depth, 0);
    double fset = 0, rset = 0, t = 0;
    const double period = 0.01; /* plant time published each period, s */
    const int sub = 4;          /* 2.5 ms plant steps a period */
    unsigned beat = 0;
    double frozen[9] = {0};
    uint64_t rng = 12345;
    publish(mb, t, &s, fset, rset, beat, o, frozen, &rng);
    fd_set all;
    FD_ZERO(&all);
    FD_SET(server, &all);
    int maxfd = server;
    uint8_t *q = malloc(MODBUS_TCP_MAX_ADU_LENGTH);
    double t0 = mono(), next = t0;
    int rc = 0;
    while (!plc_stop && q) {
        if (o->duration > 0 && t >= o->duration) break;
        double now = mono();
        if (now >= next) {
            /* the set-points as the registers hold them */
            uint16_t *h = mb->tab_registers;
            fset = f32_get(h + 0);
            rset = f32_get(h + 2);
            if (!isfinite(fset) || fset < 0) fset = 0;
            if (!isfinite(rset) || rset < 0) rset = 0;
            for (int k = 0; k < sub; k++) {
                drl_plant_advance(dr, st, fset, rset, 0.0025, &s);
                t += 0.0025;
            }
            beat++;
            publish(mb, t, &s, fset, rset, beat, o, frozen, &rng);
            next += period / o->speed;
            if (next < now - 1.0) next = now; /* fell far behind: no burst */
        }
        double wait = next - mono();
        if (wait < 0) wait = 0;
        struct timeval tv = {(time_t)wait, (suseconds_t)((wait - floor(wait)) * 1e6)};
        fd_set rd = all;
        int n = select(maxfd + 1, &rd, NULL, NULL, &tv);
        if (n < 0) {
            if (errno == EINTR) continue;
            rc = 74;
            break;
        }
        for (int fd = 0; fd <= maxfd && n > 0; fd++) {
            if (!FD_ISSET(fd, &rd)) continue;
            n--;
            if (fd == server) {
                int c = modbus_tcp_accept(ctx, &server);
                if (c >= 0) {
                    FD_SET(c, &all);
                    if (c > maxfd) maxfd = c;
                }
                continue;
            }
            modbus_set_socket(ctx, fd);
            int len = modbus_receive(ctx, q);
            if (len > 0) {
                modbus_reply(ctx, q, len, mb);
                /* a uint16 set-point write replaces the float one */
                uint16_t *h = mb->tab_registers;
                int fn = q[7], addr = (q[8] << 8) | q[9];
                int end = addr + (fn == 16 ? ((q[10] << 8) | q[11]) : 1);
                /* writes received, for checking a client's write policy */
                if (fn == 5 || fn == 6 || fn == 15 || fn == 16)
                    mb->tab_input_registers[26]++;
                if (fn == 6 || fn == 16) {
                    if (addr <= 4 && end > 4) f32_set(h[4], h + 0);
                    if (addr <= 5 && end > 5)
                        f32_set(h[5] / 10.0, h + 2);
                }
            } else if (len < 0) {
                close(fd);
                FD_CLR(fd, &all);
            }
        }
    }
    printf("drl plc: stopped at t = %.2f s, depth %.3f ft\n", t, s.depth);
    free(q);
    for (int fd = 0; fd <= maxfd; fd++)
        if (FD_ISSET(fd, &all) && fd != server) close(fd);
    close(server);
    modbus_mapping_free(mb);
    modbus_free(ctx);
    free(dr);
    free(st);
    return rc;
}
