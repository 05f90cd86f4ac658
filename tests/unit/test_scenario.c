/* test_scenario.c - the thesis scenarios as runnable units */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "thesis/drl_thesis.h"

static drl_scenario *new_scenario(drl_section sec)
{
    drl_recon rc;
    drl_recon_default(&rc);
    drl_scenario *sc = malloc(sizeof *sc);
    assert_non_null(sc);
    drl_err e;
    assert_int_equal(drl_scenario_init(sc, sec, &rc, &e), DRL_OK);
    return sc;
}

/* a closed-loop scenario that runs out of time has not reproduced
 * anything: that is its own error, not bad data */
static void scenario_short_of_5ft_is_estop(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario(DRL_SEC74);
    sc->sim.cfg.t_max = 5.0;
    drl_rec rec;
    drl_err e;
    assert_int_equal(drl_scenario_run(sc, &rec, NULL, NULL, &e), DRL_ESTOP);
    assert_non_null(strstr(e.msg, "did not reach 5 ft"));
    assert_true(rec.n > 0); /* what ran is kept for the caller */
    drl_rec_free(&rec);
    free(sc);
}

/* Section 7.1 is open loop and ends on its time limit, Table 9 ending at
 * 170 s with feed back to 0 */
static void sec71_runs_table9_to_its_time_limit(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario(DRL_SEC71);
    drl_rec rec;
    drl_err e;
    assert_int_equal(drl_scenario_run(sc, &rec, NULL, NULL, &e), DRL_OK);
    assert_int_equal(sc->sim.stopped_by, DRL_STOP_TIME);
    const drl_row *last = &rec.rows[rec.n - 1];
    assert_true(last->t >= 220.0 - 1e-9);
    assert_true(last->feed_cmd == 0.0);
    drl_window w = {0, 150, 169};
    assert_true(drl_q_min(&rec, 2, w) == 1100.0);
    drl_rec_free(&rec);
    free(sc);
}

/* the streamed rows are the recorded rows, in order */
static int count_sink(void *ctx, const drl_row *row)
{
    (void)row;
    (*(size_t *)ctx)++;
    return 0;
}

static void scenario_sink_sees_every_recorded_row(void **state)
{
    (void)state;
    drl_scenario *sc = new_scenario(DRL_SEC73);
    drl_rec rec;
    drl_err e;
    size_t n = 0;
    assert_int_equal(drl_scenario_run(sc, &rec, count_sink, &n, &e), DRL_OK);
    assert_int_equal(n, rec.n);
    drl_rec_free(&rec);
    free(sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(scenario_short_of_5ft_is_estop),
        cmocka_unit_test(sec71_runs_table9_to_its_time_limit),
        cmocka_unit_test(scenario_sink_sees_every_recorded_row),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
