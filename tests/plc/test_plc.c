/* test_plc.c - drl plc as a real server process on 127.0.0.1, talked to
 * by a libmodbus client: the register map, the plant following the
 * set-points in (scaled) real time, the uint16 copies, and a clean stop on
 * SIGTERM.  Bounded: about 6 s of wall time. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <modbus/modbus.h>

#include "plc_spawn.h"

/* float32 in two registers, word order ABCD (the high word first) */
static void f32_set(float f, uint16_t *r)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    r[0] = (uint16_t)(u >> 16);
    r[1] = (uint16_t)(u & 0xFFFF);
}

static float f32_get(const uint16_t *r)
{
    uint32_t u = ((uint32_t)r[0] << 16) | r[1];
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}


int main(void)
{
    const char *drl = getenv("DRL") ? getenv("DRL") : "build/drl";
    int port = 20000 + (int)(getpid() % 20000);
    char ps[16];
    snprintf(ps, sizeof ps, "%d", port);
    pid_t pid;
    FILE *out;
    char line[256];
    int ready = plc_spawn(drl, port, "5", "120", &pid, &out, line, sizeof line) == 0;
    check("plc_announces_its_address", ready, line);
    if (!ready) {
        printf("plc: %d passed, %d failed\n", passed, failed);
        return 1;
    }
    modbus_t *c = modbus_new_tcp("127.0.0.1", port);
    modbus_set_response_timeout(c, 1, 0);
    int conn = modbus_connect(c) == 0;
    check("client_connects_on_loopback", conn, modbus_strerror(errno));
    uint16_t hr[4], in[26];
    f32_set(2000.0f, hr + 0);
    f32_set(100.0f, hr + 2);
    check("writes_the_float_set_points", conn && modbus_write_registers(c, 0, 4, hr) == 4,
          modbus_strerror(errno));
    unsigned beat0 = 0;
    double t0 = 0, d0 = 0;
    /* the wall time around each read: a loaded machine may sleep longer */
    double w0 = wall_s(), w1 = w0, w2, w3;
    if (conn && modbus_read_input_registers(c, 0, 26, in) == 26) {
        w1 = wall_s();
        beat0 = in[18];
        t0 = f32_get(in + 0);
        d0 = f32_get(in + 2);
    }
    /* 4 s of wall time at 5x: 20 s of plant time, several actuator time
     * constants */
    nap(4.0);
    w2 = wall_s();
    int got = conn && modbus_read_input_registers(c, 0, 26, in) == 26;
    w3 = wall_s();
    check("reads_the_input_registers", got, modbus_strerror(errno));
    if (got) {
        double t = f32_get(in + 0), depth = f32_get(in + 2);
        double feed = f32_get(in + 4), rpm = f32_get(in + 6);
        double prot = f32_get(in + 8), fset = f32_get(in + 14);
        char b[200];
        /* 5x the wall time between the reads, give or take the reads
         * themselves and a plant period (2 ms of wall time) each side */
        double lo = 5 * (w2 - w1) - 0.05, hi = 5 * (w3 - w0) + 0.05;
        snprintf(b, sizeof b, "t %g -> %g, expected %.2f .. %.2f", t0, t, lo, hi);
        check("plant_time_runs_at_the_asked_speed", t - t0 > lo && t - t0 < hi && lo > 15, b);
        snprintf(b, sizeof b, "beat %u -> %u", beat0, (unsigned)in[18]);
        check("heartbeat_advances", (uint16_t)(in[18] - beat0) > 1000, b);
        /* the P&H 120A's drilling gains: feed 0.648, rotary 0.850 */
        snprintf(b, sizeof b, "feed %g psi", feed);
        check("feed_follows_its_set_point", fabs(feed / (0.648 * 2000) - 1) < 0.05, b);
        snprintf(b, sizeof b, "rpm %g", rpm);
        check("rpm_follows_its_set_point", fabs(rpm / (0.850 * 100) - 1) < 0.05, b);
        snprintf(b, sizeof b, "depth %g -> %g ft, prot %g psi", d0, depth, prot);
        check("the_drill_drills", depth > d0 + 0.1 && prot > 500, b);
        check("set_point_is_echoed", fabs(fset - 2000) < 1e-3, NULL);
        snprintf(b, sizeof b, "uint16 feed %u rpm x10 %u prot %u", in[20], in[21], in[22]);
        check("uint16_copies_match", abs((int)in[20] - (int)lround(feed)) <= 2 &&
              abs((int)in[21] - (int)lround(10 * rpm)) <= 20 &&
              abs((int)in[22] - (int)lround(prot)) <= 20, b);
    }
    /* a second server on the same port cannot listen: 74 */
    {
        pid_t p2 = fork();
        if (p2 == 0) {
            int devnull = open("/dev/null", 1);
            if (devnull >= 0) {
                dup2(devnull, 1);
                dup2(devnull, 2);
            }
            execl(drl, drl, "plc", "--port", ps, "--duration", "1", (char *)NULL);
            _exit(127);
        }
        int st2 = -1;
        for (int i = 0; i < 60 && waitpid(p2, &st2, WNOHANG) != p2; i++) {
            nap(0.05);
            st2 = -1;
        }
        if (st2 == -1) {
            kill(p2, SIGKILL);
            waitpid(p2, &st2, 0);
        }
        check("a_busy_port_is_74", WIFEXITED(st2) && WEXITSTATUS(st2) == 74, NULL);
    }
    /* a uint16 write replaces the float set-point */
    uint16_t h4 = 1000, hr2[2];
    int w = conn && modbus_write_register(c, 4, h4) == 1 &&
            modbus_read_registers(c, 0, 2, hr2) == 2;
    check("uint16_set_point_replaces_the_float", w && fabs(f32_get(hr2) - 1000) < 1e-3,
          NULL);
    /* every function a libmodbus server answers, answered alike; each
     * write counted in input register 26 */
    {
        uint16_t n0 = 0, n1 = 0, st = 0, h5 = 0, rw[6] = {0}, one = 1500;
        uint8_t rdy = 0, coil = 9, zero = 0, bits[1] = {1};
        int ok = conn && modbus_read_input_registers(c, 26, 1, &n0) == 1;
        check("reads_the_ready_input",
              conn && modbus_read_input_bits(c, 0, 1, &rdy) == 1 && rdy == 1, NULL);
        ok = ok && modbus_write_bit(c, 0, 1) == 1 && modbus_read_bits(c, 0, 1, &coil) == 1;
        check("writes_and_reads_the_coil", ok && coil == 1, NULL);
        /* the status follows at the next plant period (2 ms of wall time):
         * up to 2 s for a loaded machine to run it, said when it took more
         * than 0.1 s */
        double ws = wall_s();
        int mirrored = 0;
        while (conn && !mirrored && wall_s() - ws < 2) {
            nap(0.01);
            mirrored = modbus_read_input_registers(c, 19, 1, &st) == 1 && st == 3;
        }
        if (mirrored && wall_s() - ws > 0.1)
            printf("note: status_mirrors_the_coil: after %.2f s (a loaded machine)\n",
                   wall_s() - ws);
        check("status_mirrors_the_coil", mirrored, NULL);
        ok = ok && modbus_write_bits(c, 0, 1, &zero) == 1 &&
             modbus_read_bits(c, 0, 1, bits) == 1;
        check("writes_the_coils", ok && bits[0] == 0, NULL);
        /* mask write of the rpm x 10 copy: 0 AND 0, OR 900: 90 rpm */
        ok = ok && modbus_mask_write_register(c, 5, 0, 900) == 1 &&
             modbus_read_registers(c, 5, 1, &h5) == 1;
        check("mask_write_replaces_the_float", ok && h5 == 900 &&
              modbus_read_registers(c, 0, 4, rw) == 4 && fabs(f32_get(rw + 2) - 90) < 1e-3,
              NULL);
        /* write the feed copy, read all six back: the float already new */
        ok = ok && modbus_write_and_read_registers(c, 4, 1, &one, 0, 6, rw) == 6;
        check("write_and_read_registers", ok && rw[4] == 1500 &&
              fabs(f32_get(rw) - 1500) < 1e-3, NULL);
        ok = ok && modbus_read_input_registers(c, 26, 1, &n1) == 1;
        char b[80];
        snprintf(b, sizeof b, "%u -> %u", n0, n1);
        check("each_write_is_counted", ok && (uint16_t)(n1 - n0) == 4, b);
        errno = 0;
        check("a_read_past_the_map_is_illegal_address",
              conn && modbus_read_registers(c, 6, 1, &h5) == -1 && errno == EMBXILADD,
              modbus_strerror(errno));
        check("the_connection_survives_the_exception",
              conn && modbus_read_registers(c, 5, 1, &h5) == 1, NULL);
    }
    modbus_close(c);
    modbus_free(c);
    kill(pid, SIGTERM);
    int status = -1;
    for (int i = 0; i < 40; i++) {
        if (waitpid(pid, &status, WNOHANG) == pid) break;
        nap(0.05);
        status = -1;
    }
    if (status == -1) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        check("stops_on_sigterm_within_2_s", 0, NULL);
    } else {
        check("stops_on_sigterm_with_0", WIFEXITED(status) && WEXITSTATUS(status) == 0, NULL);
        char l2[256] = "";
        check("says_where_it_stopped", fgets(l2, sizeof l2, out) && strstr(l2, "stopped at t ="), l2);
    }
    fclose(out);
    printf("plc: %d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
