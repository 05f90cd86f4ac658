/* test_stats.c - a log's sampling read from the series alone (held
 * readings, quantisation, correlated noise) and the noise floor it gives;
 * the periodic-line test's false alarms by Monte Carlo on white, red,
 * held and step-transient residuals, and its detection of a modest line */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "meas/drl_meas.h"
#include "rng.h"

#define N 40000
#define DX 0.0025

/* a feed pressure of steps every 20 s through a 0.3 s lag, as a drill's
 * step test shows it, plus noise of sigma: one reading every hold rows
 * (a slow logger on a fast grid, hold 1: none) */
static float *feed_log(size_t n, double sigma, double hold, double lsb)
{
    float *y = malloc(n * sizeof *y);
    assert_non_null(y);
    static const double lv[] = {400, 900, 600, 1200, 700};
    double x = lv[0], v = 0, next = 0;
    for (size_t k = 0; k < n; k++) {
        double t = (double)k * DX, u = lv[(size_t)(t / 20) % 5];
        x += (u - x) * DX / 0.3;
        if ((double)k >= next) { /* a new reading */
            v = x + sigma * nrand();
            if (lsb > 0) v = lsb * round(v / lsb);
            next += hold;
        }
        y[k] = (float)v;
    }
    return y;
}

static void white_noise_reads_as_one_sample_a_reading_uncorrelated(void **s)
{
    (void)s;
    rng_state = 1;
    float *y = feed_log(N, 7.5, 1, 0);
    drl_sampling sp;
    drl_sampling_of(y, N, &sp);
    print_message("  white: rows %.2f held %d lsb %g rho %.3f noise %.3f neff %.3f\n",
                  sp.rows_per_reading, sp.held, sp.lsb, sp.rho, sp.noise, sp.neff_ratio);
    assert_int_equal(sp.held, 0);
    assert_true(sp.rows_per_reading == 1);
    assert_true(sp.lsb == 0);
    assert_true(sp.rho < 0.05);
    assert_true(fabs(sp.noise / 7.5 - 1) < 0.05);
    assert_true(sp.neff_ratio > 0.9);
    assert_true(fabs(drl_noise_floor(y, N) - sp.noise) < 1e-12);
    free(y);
}

/* the log: 7.5 psi of noise, a 10 Hz logger held on a 400 Hz
 * grid; the old floor, from second differences that are zero inside the
 * holds, read 0.002 psi */
static void held_readings_keep_the_noise_floor(void **s)
{
    (void)s;
    static const double holds[] = {40, 400.0 / 30, 5, 2};
    for (int i = 0; i < 4; i++) {
        rng_state = 2 + (unsigned long long)i;
        size_t n = 4 * N;
        float *y = feed_log(n, 7.5, holds[i], 0);
        drl_sampling sp;
        drl_sampling_of(y, n, &sp);
        print_message("  hold %.2f: rows %.2f held %d lsb %g rho %.3f noise %.3f "
                      "neff %.4f\n", holds[i], sp.rows_per_reading, sp.held, sp.lsb,
                      sp.rho, sp.noise, sp.neff_ratio);
        assert_int_equal(sp.held, 1);
        assert_true(fabs(sp.rows_per_reading / holds[i] - 1) < 0.02);
        assert_true(fabs(sp.noise / 7.5 - 1) < 0.1);
        assert_true(sp.rho < 0.1);
        assert_true(fabs(sp.neff_ratio * holds[i] - 1) < 0.2);
        free(y);
    }
}

/* values on a 0.5 psi grid: found whether the noise is far above the
 * step (the floor is the noise) or far below it (the floor is the step's
 * LSB / sqrt 12, never the zero the differences give) */
static void quantised_values_give_their_step_and_a_floor_at_lsb_over_sqrt12(void **s)
{
    (void)s;
    rng_state = 7;
    float *y = feed_log(N, 3, 1, 0.5);
    drl_sampling sp;
    drl_sampling_of(y, N, &sp);
    print_message("  q 0.5, noise 3: held %d lsb %g noise %.3f\n", sp.held, sp.lsb, sp.noise);
    assert_true(fabs(sp.lsb - 0.5) < 1e-4);
    assert_int_equal(sp.held, 0);
    assert_true(fabs(sp.noise / 3 - 1) < 0.05);
    free(y);
    /* a quiet signal on a coarse grid: runs of equal values, but no
     * logger's holds */
    y = malloc(N * sizeof *y);
    assert_non_null(y);
    for (size_t k = 0; k < N; k++)
        y[k] = (float)(0.5 * round((100 + 2 * sin((double)k * DX * 0.7) +
                                    0.05 * nrand()) / 0.5));
    drl_sampling_of(y, N, &sp);
    print_message("  q 0.5, noise 0.05: rows %.2f held %d lsb %g noise %.3f\n",
                  sp.rows_per_reading, sp.held, sp.lsb, sp.noise);
    assert_true(fabs(sp.lsb - 0.5) < 1e-4);
    assert_int_equal(sp.held, 0);
    assert_true(sp.noise >= 0.5 / sqrt(12.0) - 1e-9);
    free(y);
    /* and held and quantised at once */
    rng_state = 8;
    y = feed_log(4 * N, 7.5, 40, 0.5);
    drl_sampling_of(y, 4 * N, &sp);
    assert_int_equal(sp.held, 1);
    assert_true(fabs(sp.lsb - 0.5) < 1e-4);
    assert_true(fabs(sp.noise / 7.5 - 1) < 0.1);
    free(y);
}

/* a scaled channel (0.1 psi counts times a float scale) is on its grid
 * to within the float's rounding, and a continuous one on none */
static void a_scaled_grid_is_found_through_float_rounding(void **s)
{
    (void)s;
    rng_state = 9;
    float *y = feed_log(N, 2, 1, 0);
    for (size_t k = 0; k < N; k++) y[k] = (float)(0.1 * round(y[k] / 0.1));
    drl_sampling sp;
    drl_sampling_of(y, N, &sp);
    assert_true(fabs(sp.lsb - 0.1) < 1e-3);
    free(y);
    y = feed_log(N, 2, 1, 0);
    drl_sampling_of(y, N, &sp);
    assert_true(sp.lsb == 0);
    free(y);
}

static void ar1_noise_gives_its_correlation_and_fewer_effective_samples(void **s)
{
    (void)s;
    static const double rhos[] = {0.3, 0.6, 0.9};
    for (int i = 0; i < 3; i++) {
        rng_state = 11 + (unsigned long long)i;
        float *y = malloc(N * sizeof *y);
        assert_non_null(y);
        double e = 0, r = rhos[i];
        for (size_t k = 0; k < N; k++) {
            e = r * e + sqrt(1 - r * r) * nrand();
            y[k] = (float)(500 + 5 * e);
        }
        drl_sampling sp;
        drl_sampling_of(y, N, &sp);
        double want = (1 - r) / (1 + r);
        print_message("  rho %.1f: rho %.3f neff %.3f (%.3f)\n", r, sp.rho,
                      sp.neff_ratio, want);
        assert_true(fabs(sp.rho - r) < 0.05);
        assert_true(fabs(sp.neff_ratio / want - 1) < 0.25);
        assert_int_equal(sp.held, 0);
        free(y);
    }
}

/* a drive's rises under the noise: its slope is the signal's, not the
 * noise's correlation (first differences read 0.95 at 0.2 psi of white
 * noise); white noise on it reads about 0, AR(1) 0.6 about 0.6 */
static void a_moving_signal_is_not_correlated_noise(void **s)
{
    (void)s;
    static const double rhos[] = {0, 0.6};
    static const double sds[] = {0.2, 7.5};
    for (int i = 0; i < 2; i++)
        for (int q = 0; q < 2; q++) {
            rng_state = 21 + (unsigned long long)(2 * i + q);
            float *y = malloc(N * sizeof *y);
            assert_non_null(y);
            double e = 0, r = rhos[i], x = 1000;
            for (size_t k = 0; k < N; k++) {
                /* a 0.8 s lag at 400 Hz toward a command stepping every 5 s */
                double u = (k / 2000) % 2 ? 2000 : 1000;
                x += (u - x) * (1 - exp(-0.0025 / 0.8));
                e = r * e + sqrt(1 - r * r) * nrand();
                y[k] = (float)(x + sds[q] * e);
            }
            drl_sampling sp;
            drl_sampling_of(y, N, &sp);
            print_message("  rho %.1f under a rising drive, noise %.1f: rho %.3f\n",
                          r, sds[q], sp.rho);
            assert_true(fabs(sp.rho - r) < 0.08);
            free(y);
        }
}

static void missing_samples_and_a_rest_break_no_reading(void **s)
{
    (void)s;
    rng_state = 13;
    size_t n = 4 * N;
    float *y = feed_log(n, 7.5, 40, 0);
    for (size_t k = 10000; k < 10437; k++) y[k] = NAN;
    for (size_t k = 0; k < n; k += 997) y[k] = NAN;
    drl_sampling sp;
    drl_sampling_of(y, n, &sp);
    assert_int_equal(sp.held, 1);
    assert_true(fabs(sp.rows_per_reading / 40 - 1) < 0.05);
    assert_true(fabs(sp.noise / 7.5 - 1) < 0.1);
    /* and a drill at rest, its reading constant for 40 s, is no less held */
    for (size_t k = 20000; k < 36000; k++) y[k] = 0;
    drl_sampling_of(y, n, &sp);
    assert_int_equal(sp.held, 1);
    assert_true(fabs(sp.noise / 7.5 - 1) < 0.15);
    float none[5] = {NAN, NAN, NAN, NAN, NAN};
    assert_true(isnan(drl_noise_floor(none, 5)));
    free(y);
}

/* ------------------------------------------------------ line test */

#define LN 8192
#define TRIALS 600
enum { R_WHITE, R_RED, R_HELD, R_STEPS, R_WALK, R_KINDS };
static const char *kind_name[] = {"white", "AR(1) 0.95 red", "held 40x",
                                  "step transients", "random walk"};

/* a residual under the null: no line */
static void null_residual(int kind, float *y)
{
    double e = 0, tr = 0;
    for (size_t k = 0; k < LN; k++) {
        switch (kind) {
        case R_WHITE: y[k] = (float)nrand(); break;
        case R_RED:
            e = 0.95 * e + nrand();
            y[k] = (float)e;
            break;
        case R_HELD:
            if (k % 40 == 0) e = nrand();
            y[k] = (float)e;
            break;
        case R_STEPS:
            /* a model's misfit at each command step: a decaying transient
             * of random size at random times, over the noise */
            if (urand() < 1.0 / 2000) tr += 8 * nrand();
            tr *= exp(-DX / 0.4);
            y[k] = (float)(tr + nrand());
            break;
        default:
            /* a drifting misfit: the old check (the highest bin against a
             * median of mostly higher bins) took 87 % of these for a line
             * below 10 cycles, the 0.05-0.2 Hz lines */
            e += 0.05 * nrand();
            y[k] = (float)(e + nrand());
        }
    }
}

static void the_line_test_false_alarms_at_most_alpha_on_lineless_residuals(void **s)
{
    (void)s;
    float *y = malloc(LN * sizeof *y), *z = calloc(LN, sizeof *z);
    assert_non_null(y);
    assert_non_null(z);
    /* binomial: alpha N plus three standard deviations */
    double bound = 0.01 * TRIALS + 3 * sqrt(0.01 * 0.99 * TRIALS);
    for (int kind = 0; kind < R_KINDS; kind++) {
        rng_state = 100 + (unsigned long long)kind;
        int fa = 0, low = 0;
        double tested = 0;
        for (int t = 0; t < TRIALS; t++) {
            null_residual(kind, y);
            drl_line ln;
            drl_line_test(y, z, LN, DX, 0.01, &ln);
            tested += ln.tested;
            if (ln.found) {
                fa++;
                if (ln.cycles < 10) low++;
            }
        }
        print_message("  %-16s false alarms %d / %d (bound %.0f), at < 10 cycles %d, "
                      "%.0f frequencies tested\n", kind_name[kind], fa, TRIALS, bound,
                      low, tested / TRIALS);
        if (fa > bound)
            fail_msg("%s: %d false alarms in %d at alpha 1 %%", kind_name[kind], fa,
                     TRIALS);
    }
    free(y);
    free(z);
}

/* a sine of 0.15 sigma (power 1/90 of the noise's) anywhere between the
 * bins, in white or red noise: found at its frequency nearly always */
static void a_modest_line_is_found_at_its_frequency(void **s)
{
    (void)s;
    float *y = malloc(LN * sizeof *y), *z = calloc(LN, sizeof *z);
    assert_non_null(y);
    assert_non_null(z);
    double span = LN * DX;
    for (int red = 0; red < 2; red++) {
        rng_state = 200 + (unsigned long long)red;
        int hit = 0, right = 0, trials = 200;
        for (int t = 0; t < trials; t++) {
            double f = (20 + urand() * 2000) / span, ph = 2 * M_PI * urand(), e = 0;
            /* red: on the same footing, against its spectrum's level there */
            double c = cos(2 * M_PI * f * DX);
            double amp = 0.15 * (red ? 1 / sqrt(1 - 2 * 0.95 * c + 0.95 * 0.95) : 1);
            for (size_t k = 0; k < LN; k++) {
                e = red ? 0.95 * e + nrand() : nrand();
                y[k] = (float)(e + amp * sin(2 * M_PI * f * (double)k * DX + ph));
            }
            drl_line ln;
            drl_line_test(y, z, LN, DX, 0.01, &ln);
            if (ln.found) {
                hit++;
                if (fabs(ln.freq - f) <= 1.0 / span) right++;
            }
        }
        print_message("  %s: found %d / %d, at its frequency %d\n",
                      red ? "red" : "white", hit, trials, right);
        assert_true(hit >= trials * 95 / 100);
        assert_true(right >= hit * 98 / 100);
    }
    free(y);
    free(z);
}

/* fewer than 5 cycles in the log is no line however strong; nor is one
 * above half a held log's readings rate */
static void a_line_needs_five_cycles_and_the_readings_rate(void **s)
{
    (void)s;
    float *y = malloc(LN * sizeof *y), *z = calloc(LN, sizeof *z);
    assert_non_null(y);
    assert_non_null(z);
    double span = LN * DX;
    rng_state = 300;
    for (size_t k = 0; k < LN; k++)
        y[k] = (float)(nrand() + 5 * sin(2 * M_PI * 3 / span * (double)k * DX));
    drl_line ln;
    drl_line_test(y, z, LN, DX, 0.01, &ln);
    assert_int_equal(ln.found, 0);
    /* and at 8 cycles it is */
    for (size_t k = 0; k < LN; k++)
        y[k] = (float)(nrand() + 5 * sin(2 * M_PI * 8 / span * (double)k * DX));
    drl_line_test(y, z, LN, DX, 0.01, &ln);
    assert_int_equal(ln.found, 1);
    assert_true(fabs(ln.cycles - 8) < 1.5);
    assert_true(ln.p < 1e-6 && ln.g > 0 && ln.ratio > 10);
    /* held 40 rows a reading (10 Hz): up to 5 Hz tested */
    double e = 0;
    for (size_t k = 0; k < LN; k++) {
        if (k % 40 == 0) e = nrand();
        y[k] = (float)e;
    }
    drl_line_test(y, z, LN, DX, 0.01, &ln);
    assert_true(ln.tested > 0 && ln.tested < 5.0 * span);
    /* a missing residual is no test, not a line */
    for (size_t k = 0; k < LN; k++) y[k] = NAN;
    drl_line_test(y, z, LN, DX, 0.01, &ln);
    assert_int_equal(ln.found, 0);
    assert_true(ln.p == 1);
    free(y);
    free(z);
}

/* a long log is taken in block means (here 6 samples a point) and
 * missing stretches are no obstacle: a 1.7 Hz line in 500 s is found
 * there, and the same noise without it is not */
static void a_long_gappy_log_is_tested_on_block_means(void **s)
{
    (void)s;
    size_t n = 200000;
    float *y = malloc(n * sizeof *y), *z = calloc(n, sizeof *z);
    assert_non_null(y);
    assert_non_null(z);
    for (int with = 0; with < 2; with++) {
        rng_state = 400;
        for (size_t k = 0; k < n; k++)
            y[k] = (float)(nrand() + with * 0.05 * sin(2 * M_PI * 1.7 * (double)k * DX));
        for (size_t k = 50000; k < 60000; k++) y[k] = NAN;
        for (size_t k = 0; k < n; k += 101) z[k] = NAN;
        drl_line ln;
        drl_line_test(y, z, n, DX, 0.01, &ln);
        print_message("  %s: found %d at %.4f Hz, p %.3g, %d tested\n",
                      with ? "line" : "none", ln.found, ln.freq, ln.p, ln.tested);
        assert_int_equal(ln.found, with);
        if (with) assert_true(fabs(ln.freq - 1.7) < 1.0 / (n * DX));
        assert_true(ln.tested > 10000);
    }
    free(y);
    free(z);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(white_noise_reads_as_one_sample_a_reading_uncorrelated),
        cmocka_unit_test(held_readings_keep_the_noise_floor),
        cmocka_unit_test(quantised_values_give_their_step_and_a_floor_at_lsb_over_sqrt12),
        cmocka_unit_test(a_scaled_grid_is_found_through_float_rounding),
        cmocka_unit_test(ar1_noise_gives_its_correlation_and_fewer_effective_samples),
        cmocka_unit_test(a_moving_signal_is_not_correlated_noise),
        cmocka_unit_test(missing_samples_and_a_rest_break_no_reading),
        cmocka_unit_test(the_line_test_false_alarms_at_most_alpha_on_lineless_residuals),
        cmocka_unit_test(a_modest_line_is_found_at_its_frequency),
        cmocka_unit_test(a_line_needs_five_cycles_and_the_readings_rate),
        cmocka_unit_test(a_long_gappy_log_is_tested_on_block_means),
    };
    return cmocka_run_group_tests_name("stats", tests, NULL, NULL);
}
