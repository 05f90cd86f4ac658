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

#include "drl_thesis.h"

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(sim_run_allocates_nothing_per_step),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
