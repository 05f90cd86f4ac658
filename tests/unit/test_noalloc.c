/*
 * test_noalloc.c - the simulator's step loop allocates nothing.
 *
 * Linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc (see the
 * Makefile), so every allocation the library makes goes through a counter.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include <string.h>

#include "field/drl_field.h"
#include "tune/drl_tune.h"

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
static long allocs;
void *__wrap_malloc(size_t n) { allocs++; return __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t m) { allocs++; return __real_calloc(n, m); }
void *__wrap_realloc(void *p, size_t n) { allocs++; return __real_realloc(p, n); }

static void sim_run_allocates_nothing_per_step(void **state)
{
    (void)state;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = __real_malloc(sizeof *sc);
    assert_non_null(sc);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, DRL_SEC74, &rc, &e), DRL_OK);
    drl_rec rec;
    assert_int_equal(drl_rec_init(&rec, drl_sim_rows_needed(&sc->sim), &e),
                     DRL_OK);
    long before = allocs;
    drl_sim_reset(&sc->sim);
    assert_int_equal(drl_sim_run(&sc->sim, &rec, NULL, NULL, &e), DRL_OK);
    assert_true(sc->sim.k > 10000); /* it really ran */
    assert_int_equal(allocs - before, 0);
    /* and the counter does count: the recorder's own allocation */
    drl_rec r2;
    drl_rec_init(&r2, 10, &e);
    assert_int_equal(allocs - before, 1);
    drl_rec_free(&r2);
    drl_rec_free(&rec);
    free(sc);
}

/* the tuner builds its simulators once: an evaluation (every scenario
 * simulated through the cost) allocates nothing */
static void tuner_eval_allocates_nothing(void **state)
{
    (void)state;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = __real_malloc(sizeof *sc);
    drl_tuner *t = __real_malloc(sizeof *t);
    assert_non_null(sc);
    assert_non_null(t);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, DRL_SEC74, &rc, &e), DRL_OK);
    drl_ctlspec start;
    drl_thesis_gains(&rc, 0, &start.rn, &start.prot);
    drl_thesis_presets(&start.p);
    start.logic = DRL_LOGIC_SEC74;
    start.bumpless = 0;
    drl_costcfg cc;
    drl_costcfg_default(&cc);
    cc.w[DRL_TERM_RN_PEAK] = 1;
    cc.limit[DRL_LIM_PROT] = 3300;
    assert_int_equal(drl_tuner_init(t, &start, &cc, &e), DRL_OK);
    for (int k = 0; k < 2; k++)
        assert_int_equal(drl_tuner_scenario(t, &sc->sim.cfg, &sc->drill,
                                            &sc->strata, NULL, &e), DRL_OK);
    drl_costval v, per[2];
    long before = allocs;
    for (int i = 0; i < 3; i++) {
        start.rn.kp = 1000.0 * (i + 1);
        assert_int_equal(drl_tuner_eval(t, &start, &v, per, &e), DRL_OK);
    }
    assert_int_equal(allocs - before, 0);
    assert_true(v.term[DRL_TERM_IAE] > 0 && per[1].term[DRL_TERM_TIME] > 70);
    /* on two threads, and without per-scenario figures asked for: the
     * same figures, and still nothing allocated */
    drl_par par = {.jobs = 2};
    t->par = &par;
    drl_costval v2, per2[2];
    before = allocs;
    assert_int_equal(drl_tuner_eval(t, &start, &v2, per2, &e), DRL_OK);
    assert_int_equal(drl_tuner_eval(t, &start, &v2, NULL, &e), DRL_OK);
    assert_int_equal(allocs - before, 0);
    assert_memory_equal(per, per2, sizeof per);
    assert_true(v2.total == v.total);
    drl_tuner_free(t);
    free(t);
    free(sc);
}

/* a field run on the in-process plant: the loop (read, rules, control,
 * guard, write) allocates nothing either */
static void field_run_allocates_nothing(void **state)
{
    (void)state;
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = __real_malloc(sizeof *sc);
    drl_drv_sim *ds = __real_malloc(sizeof *ds);
    assert_non_null(sc);
    assert_non_null(ds);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, DRL_SEC74, &rc, &e), DRL_OK);
    drl_drv d;
    assert_int_equal(drl_drv_sim_init(&d, ds, &sc->drill, &sc->strata, 0.1,
                                      0.0025, &e), DRL_OK);
    drl_guard_cfg gc;
    memset(&gc, 0, sizeof gc);
    gc.feed = (drl_cmd_limit){0, 4600, 0};
    gc.rpm = (drl_cmd_limit){0, 140, 0};
    gc.watchdog = 0.1;
    gc.safe = DRL_SAFE_RAMP;
    gc.ramp_rate = 1000;
    drl_guard g;
    assert_int_equal(drl_guard_init(&g, &gc, &e), DRL_OK);
    drl_field_cfg fc;
    drl_field_cfg_default(&fc);
    fc.t_max = 30;
    fc.rpm_set = 130;
    long before = allocs;
    drl_field_result r;
    assert_int_equal(drl_field_run(&fc, &d, &sc->ctl, &g, &r, &e), DRL_OK);
    assert_int_equal(allocs - before, 0);
    assert_true(r.periods > 1000 && r.depth_end > 1);
    free(ds);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sim_run_allocates_nothing_per_step),
        cmocka_unit_test(tuner_eval_allocates_nothing),
        cmocka_unit_test(field_run_allocates_nothing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
