/* test_rec.c - a run's record: the envelope of each logged row, the whole
 * run's extremes at the plant rate, and the spill to a temporary file */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "thesis/drl_thesis.h"

static drl_scenario *new_scenario(void)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, DRL_SEC74, &rc, &e), DRL_OK);
    sc->sim.cfg.t_max = 30; /* past the first peaks of R/N and Prot */
    sc->sim.cfg.depth_stop = 0;
    return sc;
}

/* one run of the scenario every decim plant steps into a growing record */
static drl_status run_grow(drl_scenario *sc, int decim, size_t mem_max,
                           const char *tmpdir, drl_rec *rec, drl_err *e)
{
    sc->sim.cfg.decim = decim;
    drl_sim_reset(&sc->sim);
    drl_rec_init_grow(rec, mem_max, tmpdir);
    drl_status st = drl_sim_run(&sc->sim, rec, NULL, NULL, e);
    if (st) return st;
    return drl_rec_finish(rec, e);
}

/* every plant step logged (decim 1) against every 40th: each coarse row's
 * envelope holds the least and greatest of the fine rows it covers,
 * rounded outward to float, and the whole run's extremes are the fine
 * ones exactly */
static void envelope_holds_the_extremes_between_logged_rows(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario();
    drl_rec fine, coarse;
    drl_err e;
    assert_int_equal(run_grow(sc, 1, 0, NULL, &fine, &e), DRL_OK);
    assert_int_equal(run_grow(sc, 40, 0, NULL, &coarse, &e), DRL_OK);
    assert_true(coarse.n > 100 && coarse.n * 35 < fine.n);
    assert_non_null(coarse.env);
    size_t k = 0; /* the next fine row */
    int inside = 0; /* rows whose extremes fell between logged rows */
    for (size_t i = 0; i < coarse.n; i++) {
        double lo[DRL_NENV], hi[DRL_NENV];
        for (int j = 0; j < DRL_NENV; j++) {
            lo[j] = INFINITY;
            hi[j] = -INFINITY;
        }
        for (; k < fine.n && fine.rows[k].t <= coarse.rows[i].t + 1e-9; k++)
            for (int j = 0; j < DRL_NENV; j++) {
                double v = drl_row_get(&fine.rows[k], j + DRL_ENV_COL0);
                if (v < lo[j]) lo[j] = v;
                if (v > hi[j]) hi[j] = v;
            }
        for (int j = 0; j < DRL_NENV; j++) {
            const drl_env *en = &coarse.env[i];
            assert_true(en->lo[j] <= lo[j] && en->hi[j] >= hi[j]);
            /* outward by one float step at most */
            assert_true((double)nextafterf(en->lo[j], INFINITY) > lo[j]);
            assert_true((double)nextafterf(en->hi[j], -INFINITY) < hi[j]);
            double v = drl_row_get(&coarse.rows[i], j + DRL_ENV_COL0);
            if (hi[j] > v) inside++;
        }
    }
    assert_int_equal(k, fine.n);
    assert_true(inside > 0); /* the envelope carried something */
    drl_window all = {0, -INFINITY, INFINITY};
    for (int c = 0; c < DRL_NCOLS; c++) {
        assert_true(drl_q_max(&coarse, c, all) == drl_q_max(&fine, c, all));
        assert_true(drl_q_min(&coarse, c, all) == drl_q_min(&fine, c, all));
    }
    /* a window: exact at the plant rate, the steps before its first row
     * back to the row before included */
    drl_window w = {0, 2.0, 6.0};
    drl_window wf = {0, 2.0 - 40 * sc->sim.cfg.dt + 1e-9, 6.0};
    for (int c = DRL_ENV_COL0; c < DRL_NCOLS; c++) {
        assert_float_equal(drl_q_max(&coarse, c, w), drl_q_max(&fine, c, wf),
                           1e-6 * fabs(drl_q_max(&fine, c, wf)));
        assert_float_equal(drl_q_min(&coarse, c, w), drl_q_min(&fine, c, wf),
                           1e-6 * fabs(drl_q_min(&fine, c, wf)) + 1e-12);
    }
    drl_rec_free(&fine);
    drl_rec_free(&coarse);
    free(sc);
}

/* a record far past its memory cap (16 KB: 100 rows with their envelopes) moves to a
 * temporary file and answers every query as one kept in memory */
static void a_spilled_record_answers_as_one_in_memory(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario();
    drl_rec mem, disk;
    drl_err e;
    assert_int_equal(run_grow(sc, 4, 0, NULL, &mem, &e), DRL_OK);
    assert_int_equal(run_grow(sc, 4, 16 << 10, NULL, &disk, &e), DRL_OK);
    assert_false(drl_rec_spilled(&mem));
    assert_true(drl_rec_spilled(&disk));
    assert_true(disk.n * sizeof(drl_row) > 10 * (16 << 10));
    assert_int_equal(disk.n, mem.n);
    assert_memory_equal(disk.rows, mem.rows, mem.n * sizeof *mem.rows);
    assert_memory_equal(disk.env, mem.env, mem.n * sizeof *mem.env);
    drl_window ws[] = {{0, -INFINITY, INFINITY}, {0, 3.0, 17.5},
                       {1, 0.2, 0.4}};
    for (size_t i = 0; i < sizeof ws / sizeof ws[0]; i++)
        for (int c = 0; c < DRL_NCOLS; c++) {
            assert_true(drl_q_max(&disk, c, ws[i]) == drl_q_max(&mem, c, ws[i]));
            assert_true(drl_q_min(&disk, c, ws[i]) == drl_q_min(&mem, c, ws[i]));
            assert_true(drl_q_mean(&disk, c, ws[i]) == drl_q_mean(&mem, c, ws[i]));
            assert_true(drl_q_time_above(&disk, c, 0.3, ws[i]) ==
                        drl_q_time_above(&mem, c, 0.3, ws[i]));
        }
    assert_true(drl_q_first_cross(&disk, 7, 3000, 0, 0) ==
                drl_q_first_cross(&mem, 7, 3000, 0, 0));
    drl_rec_release(&disk, 0, disk.n); /* given back, read again */
    assert_memory_equal(disk.rows, mem.rows, mem.n * sizeof *mem.rows);
    drl_rec_free(&mem);
    drl_rec_free(&disk);
    free(sc);
}

/* no temporary folder to spill into: an I/O error, not a crash */
static void a_spill_that_cannot_be_written_is_an_io_error(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario();
    drl_rec r;
    drl_err e;
    assert_int_equal(run_grow(sc, 4, 64 << 10, "/nonexistent-drl-dir", &r, &e),
                     DRL_EIO);
    assert_non_null(strstr(e.msg, "/nonexistent-drl-dir"));
    drl_rec_free(&r);
    free(sc);
}

/* a fixed record still stops a run that outgrows it */
static void a_full_fixed_record_stops_the_run(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario();
    drl_rec r;
    drl_err e;
    assert_int_equal(drl_rec_init(&r, 100, &e), DRL_OK);
    drl_sim_reset(&sc->sim);
    assert_int_equal(drl_sim_run(&sc->sim, &r, NULL, NULL, &e), DRL_ENOMEM);
    assert_int_equal(r.n, 100);
    assert_non_null(strstr(e.msg, "recorder full"));
    drl_rec_free(&r);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(envelope_holds_the_extremes_between_logged_rows),
        cmocka_unit_test(a_spilled_record_answers_as_one_in_memory),
        cmocka_unit_test(a_spill_that_cannot_be_written_is_an_io_error),
        cmocka_unit_test(a_full_fixed_record_stops_the_run),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
