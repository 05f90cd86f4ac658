/*
 * fuzz_meas.c - libFuzzer target for the measured-data CSV reader
 * (src/meas/reader.c): drl_meas_read_file on the input through fmemopen,
 * then the holes of what it read.
 *
 * The first byte picks the options, the rest is the log:
 *   bits 0-1  separator: ',' ';' tab (3: ',')
 *   bit  2    indexed by depth (column "depth") instead of time ("t")
 *   bits 3-4  preamble lines to skip (0..3)
 *   bit  5    resample to a step of 0.5 (else the log's first step)
 *   bit  6    bridge gaps up to 2 (else 10 steps)
 *   bit  7    time in ms (index_scale 0.001)
 * The mapping is fixed: feed_cmd, feed, rpm (scale 2, offset -1) and, for
 * a time index, depth ("d").  Bit 6 also sets a where: filter
 * (rpm > 0 or not feed <= 10); for a depth index bit 3 (odd skips) refuses
 * repeated depths instead of dropping them.  Samples are capped at 2^18,
 * so the fuzzer explores the reader rather than the allocator.  The
 * header reader reads the same input too.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fuzz.h"
#include "meas/drl_meas.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > FUZZ_MAX_INPUT) return 0;
    unsigned b = data[0];
    drl_meas_opts o;
    drl_meas_opts_default(&o);
    o.sep = ",;\t,"[b & 3];
    o.by_depth = (b >> 2) & 1;
    o.skip = (int)((b >> 3) & 3);
    o.step = (b >> 5) & 1 ? 0.5 : 0;
    o.max_gap = (b >> 6) & 1 ? 2 : 0;
    o.index_scale = (b >> 7) & 1 ? 0.001 : 1;
    o.max_samples = 1u << 18;
    snprintf(o.index, sizeof o.index, "%s", o.by_depth ? "depth" : "t");
    drl_err e;
    if (drl_meas_map(&o, "feed_cmd", drl_col_index("feed_cmd"), 1, 0, &e) ||
        drl_meas_map(&o, "feed", drl_col_index("feed"), 1, 0, &e) ||
        drl_meas_map(&o, "rpm", drl_col_index("rpm"), 2, -1, &e) ||
        (!o.by_depth && drl_meas_map(&o, "d", drl_col_index("depth"), 1, 0, &e)))
        abort(); /* the fixed mapping is valid */
    if ((b >> 6) & 1) {
        static const struct { int op; double k; } prog[] = {
            {DRL_MW_SIG, 5}, {DRL_MW_NUM, 0}, {DRL_MW_GT, 0}, {DRL_MW_SIG, 3},
            {DRL_MW_NUM, 10}, {DRL_MW_LE, 0}, {DRL_MW_NOT, 0}, {DRL_MW_OR, 0}};
        for (size_t i = 0; i < sizeof prog / sizeof *prog; i++) {
            o.where.op[o.where.n] = (unsigned char)prog[i].op;
            o.where.k[o.where.n++] = prog[i].k;
        }
    }
    o.repeats = o.by_depth && (b >> 3) & 1 ? DRL_MEAS_REPEATS_ERROR
                                           : DRL_MEAS_REPEATS_DEEPEST;

    /* a copy: fmemopen takes a non-const buffer */
    size_t n = size - 1;
    char *text = malloc(n + 1);
    if (!text) return 0;
    memcpy(text, data + 1, n);
    text[n] = 0;
    FILE *f = fmemopen(text, n, "r");
    if (!f) {
        free(text);
        return 0;
    }
    drl_meas m;
    memset(&m, 0, sizeof m);
    drl_status st = drl_meas_read_file(&m, f, "fuzz.csv", &o, &e);
    fclose(f);
    if (st == DRL_OK) {
        /* what a read log promises: n samples of each channel */
        for (int i = 0; i < m.nch; i++)
            if (m.n && !m.v[i]) abort();
        drl_hole holes[8];
        int nh = 0;
        if (!o.by_depth) (void)drl_meas_holes(&m, 0.5, 1.0, holes, 8, &nh, &e);
    } else if (!e.msg[0]) {
        abort(); /* an error always says what */
    }
    drl_meas_free(&m);
    /* the header alone, by the same rules */
    f = fmemopen(text, n, "r");
    if (f) {
        drl_meas_header h;
        if (drl_meas_header_file(&h, f, "fuzz.csv", &o, &e) == DRL_OK) {
            for (int i = 0; i < h.n; i++)
                if (!h.name[i]) abort();
        } else if (!e.msg[0] || h.name) {
            abort();
        }
        drl_meas_header_free(&h);
        fclose(f);
    }
    free(text);
    return 0;
}
