/* test_rock.c - the rock power laws, strata and the stratdata2 parser */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "drl.h"

static void assert_msg_has(const drl_err *err, const char *needle)
{
    if (!strstr(err->msg, needle))
        fail_msg("message '%s' does not contain '%s'", err->msg, needle);
}

static void assert_msg_starts(const drl_err *err, const char *prefix)
{
    if (strncmp(err->msg, prefix, strlen(prefix)) != 0)
        fail_msg("message '%s' does not start with '%s'", err->msg, prefix);
}

static void assert_rel(double got, double want, double rel)
{
    if (!(fabs(got - want) <= rel * fabs(want)))
        fail_msg("got %.17g want %.17g (rel %g)", got, want, rel);
}

static drl_strata *new_strata(void)
{
    drl_strata *s = calloc(1, sizeof *s);
    assert_non_null(s);
    return s;
}

static drl_rock mkrock(const char *name, const double a[11])
{
    drl_rock r;
    memset(&r, 0, sizeof r);
    snprintf(r.name, sizeof r.name, "%s", name);
    memcpy(r.a, a, sizeof r.a);
    return r;
}

/* Anvil Rock Sandstone, Tables 6-8 */
static const double anvil[11] = {0,     0.029,  0.614, 1.028,  2.3376, 1.1594,
                                 11.756, 0.707, 0.0058, 0.614, 0.028};

/* -------------------------------------------------------------- eval */

static void rock_eval_simple_known_answer(void **state)
{
    (void)state;
    /* R = 2 W N, Pdist = 5 W^2, R/N = 0.5 / N */
    const double a[11] = {0, 2.0, 1.0, 1.0, 0, 0, 5.0, 2.0, 0.5, 0.0, -1.0};
    drl_rock r = mkrock("simple", a);
    drl_rockout o;
    drl_rock_eval(&r, 3.0, 4.0, &o);
    assert_rel(o.rop, 24.0, 1e-14);
    assert_rel(o.pdist, 45.0, 1e-14);
    assert_rel(o.rn, 0.125, 1e-14);
}

static void rock_eval_power_laws_match_pow(void **state)
{
    (void)state;
    drl_rock r = mkrock("Anvil Rock", anvil);
    const double w = 2000.0, n = 60.0;
    drl_rockout o;
    drl_rock_eval(&r, w, n, &o);
    assert_rel(o.rop, 0.029 * pow(w, 0.614) * pow(n, 1.028), 1e-12);
    assert_rel(o.pdist, 11.756 * pow(w, 0.707), 1e-12);
    assert_rel(o.rn, 0.0058 * pow(w, 0.614) * pow(n, 0.028), 1e-12);
    /* A4, A5 are data only: changing them changes nothing */
    drl_rock r2 = r;
    r2.a[4] = 1e6;
    r2.a[5] = -3;
    drl_rockout o2;
    drl_rock_eval(&r2, w, n, &o2);
    assert_true(o2.rop == o.rop && o2.pdist == o.pdist && o2.rn == o.rn);
}

static void rock_eval_no_thrust_or_rotation_gives_zero_not_nan(void **state)
{
    (void)state;
    drl_rock r = mkrock("Anvil Rock", anvil);
    drl_rockout o;
    const double ws[] = {0.0, -100.0, NAN};
    for (size_t i = 0; i < sizeof ws / sizeof ws[0]; i++) {
        o.rop = o.rn = o.pdist = 123.0;
        drl_rock_eval(&r, ws[i], 60.0, &o);
        assert_true(o.rop == 0.0);
        assert_true(o.rn == 0.0);
        assert_true(o.pdist == 0.0);
    }
    const double ns[] = {0.0, -5.0, NAN};
    for (size_t i = 0; i < sizeof ns / sizeof ns[0]; i++) {
        o.rop = o.rn = o.pdist = 123.0;
        drl_rock_eval(&r, 2000.0, ns[i], &o);
        assert_true(o.rop == 0.0);
        assert_true(o.rn == 0.0);
        /* Pdist depends on W only */
        assert_rel(o.pdist, 11.756 * pow(2000.0, 0.707), 1e-12);
    }
}

static void rock_check_rejects_missing_coefficient_naming_it(void **state)
{
    (void)state;
    drl_rock r = mkrock("Test Shale", anvil);
    drl_err err;
    assert_int_equal(drl_rock_check(&r, &err), DRL_OK);
    r.a[7] = NAN;
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_rock_check(&r, &err), DRL_EINVAL);
    assert_msg_has(&err, "A7 is missing");
    assert_msg_has(&err, "Test Shale");
    r = mkrock("", anvil);
    r.a[10] = NAN;
    assert_int_equal(drl_rock_check(&r, &err), DRL_EINVAL);
    assert_msg_has(&err, "A10 is missing");
    r = mkrock("x", anvil);
    r.a[2] = INFINITY;
    assert_int_equal(drl_rock_check(&r, &err), DRL_EINVAL);
    assert_msg_has(&err, "A2");
}

static void rock_check_rejects_negative_scale_coefficients(void **state)
{
    (void)state;
    drl_err err;
    const int idx[3] = {1, 6, 8};
    const char *nm[3] = {"A1", "A6", "A8"};
    for (int j = 0; j < 3; j++) {
        drl_rock r = mkrock("neg", anvil);
        r.a[idx[j]] = -0.1;
        memset(&err, 0, sizeof err);
        assert_int_equal(drl_rock_check(&r, &err), DRL_EINVAL);
        assert_msg_has(&err, nm[j]);
        assert_msg_has(&err, "negative");
    }
    /* negative exponents are fine (Sandy Shale's A10 is -0.3809) */
    drl_rock r = mkrock("neg exp", anvil);
    r.a[10] = -0.3809;
    assert_int_equal(drl_rock_check(&r, &err), DRL_OK);
}

/* ------------------------------------------------------------ strata */

static drl_strata *three_layers(void)
{
    drl_strata *s = new_strata();
    drl_err err;
    drl_strata_clear(s);
    for (int i = 0; i < 3; i++) {
        double a[11];
        memcpy(a, anvil, sizeof a);
        a[1] = 1.0 + i; /* tell the layers apart */
        drl_rock r = mkrock("layer", a);
        assert_int_equal(drl_strata_add(s, 10.0 * i, &r, &err), DRL_OK);
    }
    return s;
}

static void strata_find_top_belongs_to_lower_layer(void **state)
{
    (void)state;
    drl_strata *s = three_layers();
    assert_int_equal(s->n, 3);
    assert_int_equal(drl_strata_find(s, 0.0, 0), 0);
    assert_int_equal(drl_strata_find(s, 9.999, 0), 0);
    assert_int_equal(drl_strata_find(s, 10.0, 0), 1);
    assert_int_equal(drl_strata_find(s, 19.999, 0), 1);
    assert_int_equal(drl_strata_find(s, 20.0, 0), 2);
    assert_int_equal(drl_strata_find(s, 1e6, 0), 2); /* last extends down */
    assert_true(s->rock[drl_strata_find(s, 10.0, 0)].a[1] == 2.0);
    free(s);
}

static void strata_find_above_first_top_gives_first_layer(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    drl_rock r = mkrock("a", anvil);
    assert_int_equal(drl_strata_add(s, 5.0, &r, &err), DRL_OK);
    assert_int_equal(drl_strata_add(s, 8.0, &r, &err), DRL_OK);
    assert_int_equal(drl_strata_find(s, 0.0, 0), 0);
    assert_int_equal(drl_strata_find(s, -100.0, 1), 0);
    free(s);
}

static void strata_find_hint_works_both_ways(void **state)
{
    (void)state;
    drl_strata *s = three_layers();
    assert_int_equal(drl_strata_find(s, 25.0, 0), 2); /* forwards */
    assert_int_equal(drl_strata_find(s, 5.0, 2), 0);  /* backwards */
    assert_int_equal(drl_strata_find(s, 10.0, 2), 1);
    assert_int_equal(drl_strata_find(s, 15.0, 1), 1); /* already right */
    assert_int_equal(drl_strata_find(s, 15.0, -3), 1); /* bad hints */
    assert_int_equal(drl_strata_find(s, 15.0, 99), 1);
    free(s);
}

static void strata_add_rejects_out_of_order_and_equal_tops(void **state)
{
    (void)state;
    drl_strata *s = three_layers();
    drl_err err;
    drl_rock r = mkrock("late", anvil);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_strata_add(s, 15.0, &r, &err), DRL_EINVAL);
    assert_msg_has(&err, "layer 4");
    assert_int_equal(drl_strata_add(s, 20.0, &r, &err), DRL_EINVAL);
    assert_int_equal(drl_strata_add(s, NAN, &r, &err), DRL_EINVAL);
    assert_int_equal(s->n, 3); /* nothing was added */
    r.a[3] = NAN;               /* a bad rock is rejected too */
    assert_int_equal(drl_strata_add(s, 30.0, &r, &err), DRL_EINVAL);
    assert_msg_has(&err, "A3");
    assert_int_equal(s->n, 3);
    free(s);
}

static void strata_add_rejects_more_than_max_layers(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    drl_rock r = mkrock("a", anvil);
    for (int i = 0; i < DRL_STRATA_MAX; i++)
        assert_int_equal(drl_strata_add(s, (double)i, &r, &err), DRL_OK);
    assert_int_equal(drl_strata_add(s, 1000.0, &r, &err), DRL_EINVAL);
    assert_int_equal(s->n, DRL_STRATA_MAX);
    free(s);
}

static void strata_check_rejects_empty_and_disordered(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    drl_strata_clear(s);
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_strata_check(s, &err), DRL_EINVAL);
    assert_msg_has(&err, "no layers");
    free(s);
    s = three_layers();
    assert_int_equal(drl_strata_check(s, &err), DRL_OK);
    s->top[2] = 5.0; /* edited behind the API's back */
    assert_int_equal(drl_strata_check(s, &err), DRL_EINVAL);
    assert_msg_has(&err, "layer 3");
    s->top[2] = 20.0;
    s->rock[1].a[9] = NAN;
    assert_int_equal(drl_strata_check(s, &err), DRL_EINVAL);
    assert_msg_has(&err, "A9");
    free(s);
}

/* ------------------------------------------------------------- parse */

static const char valid_text[] =
    "# stratdata2.txt - depth (ft) A1 .. A10\n"
    "\n"
    "0 0.001178 0.9 1.085 1.443 0.6364 5.046 0.791 0.000235 0.9 0.085\n"
    "   # an indented comment\n"
    "1\t0.49012 0.4889 0.6191 2.8638 1.6986 14.525 0.664 0.098 0.4889 "
    "-0.3809   # trailing comment\n"
    "\n"
    "2 0.029 0.614 1.028 2.3376 1.1594 11.756 0.707 0.0058 0.614 0.028\n"
    "999 0.029 0.614 1.028 2.3376 1.1594 11.756 0.707 0.0058 0.614 0.028";

static void strata_parse_reads_stratdata2_with_sentinel(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    assert_int_equal(drl_strata_parse(s, valid_text, "strat.txt", &err),
                     DRL_OK);
    assert_int_equal(s->n, 4);
    assert_true(s->top[0] == 0.0 && s->top[1] == 1.0 && s->top[2] == 2.0);
    assert_true(s->top[3] == 999.0); /* the sentinel is a last layer */
    assert_true(s->rock[0].a[1] == 0.001178);
    assert_true(s->rock[0].a[10] == 0.085);
    assert_true(s->rock[1].a[1] == 0.49012);
    assert_true(s->rock[1].a[10] == -0.3809);
    assert_true(s->rock[2].a[6] == 11.756);
    assert_true(s->rock[3].a[8] == 0.0058);
    assert_int_equal(drl_strata_check(s, &err), DRL_OK);
    assert_int_equal(drl_strata_find(s, 1.5, 0), 1);
    assert_int_equal(drl_strata_find(s, 1000.0, 0), 3);
    free(s);
}

static void strata_parse_accepts_crlf_lines(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "0 1 2 3 4 5 6 7 8 9 10\r\n5 1 2 3 4 5 6 7 8 9 10\r\n";
    assert_int_equal(drl_strata_parse(s, t, "crlf", &err), DRL_OK);
    assert_int_equal(s->n, 2);
    assert_true(s->top[1] == 5.0 && s->rock[1].a[10] == 10.0);
    free(s);
}

static void strata_parse_bad_token_reports_line_and_col(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "# header\n"
                    "0 1 2 3 4 5 6 7 8 9 10\n"
                    "  1 1 2 x 4 5 6 7 8 9 10\n";
    /* line 3; 'x' is the 9th character of "  1 1 2 x" */
    memset(&err, 0, sizeof err);
    assert_int_equal(drl_strata_parse(s, t, "name", &err), DRL_EPARSE);
    assert_int_equal(err.code, DRL_EPARSE);
    assert_string_equal(err.msg, "name:3:9: expected a number (a depth or a coefficient)");
    /* a token glued to a number is one bad token */
    const char *t2 = "0 1 2 3 4 5 6 7 8 9 10\n1 1 2 3 4 5 6 7 8 9 1O\n";
    assert_int_equal(drl_strata_parse(s, t2, "f", &err), DRL_EPARSE);
    assert_string_equal(err.msg, "f:2:21: expected a number, found '1O'");
    /* non-finite numbers are not numbers here */
    const char *t3 = "0 1 2 nan 4 5 6 7 8 9 10\n";
    assert_int_equal(drl_strata_parse(s, t3, "f", &err), DRL_EPARSE);
    assert_string_equal(err.msg, "f:1:7: expected a number (a depth or a coefficient)");
    free(s);
}

static void strata_parse_comma_separated_row_asks_for_whitespace(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "0 1 2 3 4 5 6 7 8 9 10\n1,1,2,3,4,5,6,7,8,9,10\n";
    assert_int_equal(drl_strata_parse(s, t, "f", &err), DRL_EPARSE);
    assert_string_equal(err.msg, "f:2:2: expected whitespace between columns; "
                                 "got ','");
    /* a comma alone between blanks is no separator either */
    const char *t2 = "0 , 1 2 3 4 5 6 7 8 9 10\n";
    assert_int_equal(drl_strata_parse(s, t2, "f", &err), DRL_EPARSE);
    assert_string_equal(err.msg, "f:1:3: expected whitespace between columns; "
                                 "got ','");
    free(s);
}

/* ----------------------------------------------------- R/N = R/(5N) */

static void rock_consistent_accepts_tables_6_to_8(void **state)
{
    (void)state;
    /* the five rocks as printed: a8..a10 meet a1/5, a2, a3 - 1 to their
     * digits */
    static const double rocks[5][11] = {
        {0, 0.001178, 0.9, 1.085, 0, 0, 5.046, 0.791, 0.000235, 0.9, 0.085},
        {0, 0.49012, 0.4889, 0.6191, 0, 0, 14.525, 0.664, 0.098, 0.4889, -0.3809},
        {0, 0.029, 0.614, 1.028, 0, 0, 11.756, 0.707, 0.0058, 0.614, 0.028},
        {0, 0.335, 0.5053, 0.6796, 0, 0, 16.418, 0.645, 0.067, 0.5053, -0.3204},
        {0, 0.0004696, 1.08, 0.982, 0, 0, 6.098, 0.779, 0.00009392, 1.08, -0.018}};
    drl_err err;
    for (int i = 0; i < 5; i++) {
        drl_rock r = mkrock("t", rocks[i]);
        assert_int_equal(drl_rock_consistent(&r, &err), DRL_OK);
    }
}

static void rock_consistent_refuses_rn_not_r_over_5n_naming_the_point(void **state)
{
    (void)state;
    drl_err err;
    /* a8 = a1 (R/N = R/N in ft/hr per rpm, five times too big) */
    double a[11];
    memcpy(a, anvil, sizeof a);
    a[8] = a[1];
    drl_rock r = mkrock("anvil", a);
    assert_int_equal(drl_rock_consistent(&r, &err), DRL_EINVAL);
    assert_msg_starts(&err, "anvil: a8..a10 disagree with a1..a3: R/N ");
    assert_msg_has(&err, " at 1000 psi, 60 rpm; want a8 = a1/5 = 0.0058, a9 = "
                         "a2 = 0.614, a10 = a3 - 1 = 0.028");
    /* an exponent off: the same */
    memcpy(a, anvil, sizeof a);
    a[10] = 1.028;
    r = mkrock("x", a);
    assert_int_equal(drl_rock_consistent(&r, &err), DRL_EINVAL);
    /* within the tolerance of printed digits: accepted */
    memcpy(a, anvil, sizeof a);
    a[8] = anvil[1] / 5 * (1 + DRL_ROCK_RN_TOL / 2);
    r = mkrock("y", a);
    assert_int_equal(drl_rock_consistent(&r, &err), DRL_OK);
}

static void strata_parse_short_row_reports_line(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "0 1 2 3 4 5 6 7 8 9 10\n"
                    "\n"
                    "1 1 2 3 4 5 6 7 8 9   # one short\n";
    assert_int_equal(drl_strata_parse(s, t, "name", &err), DRL_EPARSE);
    assert_msg_starts(&err, "name:3: expected 11 numbers");
    assert_msg_has(&err, "found 10");
    free(s);
}

static void strata_parse_long_row_reports_line_and_col(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "0 1 2 3 4 5 6 7 8 9 10 11\n";
    assert_int_equal(drl_strata_parse(s, t, "name", &err), DRL_EPARSE);
    assert_msg_starts(&err, "name:1:24: too many numbers");
    free(s);
}

static void strata_parse_out_of_order_depth_reports_line(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *t = "0 1 2 3 4 5 6 7 8 9 10\n"
                    "# comment\n"
                    "5 1 2 3 4 5 6 7 8 9 10\n"
                    "3 1 2 3 4 5 6 7 8 9 10\n";
    assert_int_equal(drl_strata_parse(s, t, "name", &err), DRL_EPARSE);
    assert_msg_starts(&err, "name:4:");
    assert_msg_has(&err, "layer 3");
    /* a negative A1 is reported with its line too */
    const char *t2 = "0 1 2 3 4 5 6 7 8 9 10\n1 -1 2 3 4 5 6 7 8 9 10\n";
    assert_int_equal(drl_strata_parse(s, t2, "neg", &err), DRL_EPARSE);
    assert_msg_starts(&err, "neg:2:");
    assert_msg_has(&err, "A1");
    free(s);
}

static void strata_parse_empty_text_gives_no_layers(void **state)
{
    (void)state;
    drl_strata *s = new_strata();
    drl_err err;
    const char *texts[] = {"", "\n\n", "# only a comment\n   \n# another"};
    for (size_t i = 0; i < sizeof texts / sizeof texts[0]; i++) {
        memset(&err, 0, sizeof err);
        assert_int_equal(drl_strata_parse(s, texts[i], "e", &err), DRL_EPARSE);
        assert_msg_starts(&err, "e:");
        assert_msg_has(&err, "no layers");
        assert_int_equal(s->n, 0);
    }
    free(s);
}

/* A number written with many digits is still one number.  The parser copies
 * tokens into a 64-byte buffer and advances by the truncated length, so the
 * rest of a long token is read as a further number. */
static void strata_parse_long_number_token_is_one_number(void **state)
{
    (void)state;
    static drl_strata s_static; /* a failing assertion must not leak */
    drl_strata *s = &s_static;
    drl_err err;
    char longnum[100];
    memset(longnum, 0, sizeof longnum);
    strcpy(longnum, "1.");
    memset(longnum + 2, '0', 80); /* "1.000...0": 82 characters, value 1 */
    char text[256];
    snprintf(text, sizeof text, "0 %s 2 3 4 5 6 7 8 9 10\n", longnum);
    drl_status st = drl_strata_parse(s, text, "long", &err);
    if (st != DRL_OK) fail_msg("parse failed: %s", err.msg);
    assert_int_equal(s->n, 1);
    assert_true(s->rock[0].a[1] == 1.0);
    assert_true(s->rock[0].a[2] == 2.0);
    assert_true(s->rock[0].a[10] == 10.0);
    /* and a 10-number row with a long token must not pass as 11 numbers */
    snprintf(text, sizeof text, "0 %s 2 3 4 5 6 7 8 9\n", longnum);
    assert_int_equal(drl_strata_parse(s, text, "long", &err), DRL_EPARSE);
    assert_msg_has(&err, "expected 11 numbers");
}


/* a compiled law: 2 W + N, on the stack machine */
static void expr_eval_known_answer_and_guard(void **state)
{
    (void)state;
    drl_expr e;
    memset(&e, 0, sizeof e);
    const unsigned char ops[] = {DRL_OP_CONST, DRL_OP_W, DRL_OP_MUL, DRL_OP_N,
                                 DRL_OP_ADD};
    e.n = 5;
    memcpy(e.op, ops, sizeof ops);
    e.k[0] = 2.0;
    drl_err err;
    assert_int_equal(drl_expr_check(&e, &err), DRL_OK);
    assert_true(drl_expr_eval(&e, 10.0, 3.0) == 23.0);
    /* a rock using it as its rop law: W <= 0 or N <= 0 still cuts nothing */
    drl_rock r;
    memset(&r, 0, sizeof r);
    for (int i = 1; i <= 10; i++) r.a[i] = 1.0;
    r.rop_law = &e;
    assert_int_equal(drl_rock_check(&r, &err), DRL_OK);
    drl_rockout o;
    drl_rock_eval(&r, 10.0, 3.0, &o);
    assert_true(o.rop == 23.0);
    drl_rock_eval(&r, 0.0, 3.0, &o);
    assert_true(o.rop == 0.0 && o.rn == 0.0);
    /* a program that pops more than it pushed is refused */
    e.n = 2;
    e.op[0] = DRL_OP_W;
    e.op[1] = DRL_OP_ADD;
    assert_int_equal(drl_expr_check(&e, &err), DRL_EINVAL);
    assert_non_null(strstr(err.msg, "lacks operands"));
    assert_int_equal(drl_rock_check(&r, &err), DRL_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(rock_eval_simple_known_answer),
        cmocka_unit_test(rock_eval_power_laws_match_pow),
        cmocka_unit_test(rock_eval_no_thrust_or_rotation_gives_zero_not_nan),
        cmocka_unit_test(rock_check_rejects_missing_coefficient_naming_it),
        cmocka_unit_test(rock_check_rejects_negative_scale_coefficients),
        cmocka_unit_test(strata_find_top_belongs_to_lower_layer),
        cmocka_unit_test(strata_find_above_first_top_gives_first_layer),
        cmocka_unit_test(strata_find_hint_works_both_ways),
        cmocka_unit_test(strata_add_rejects_out_of_order_and_equal_tops),
        cmocka_unit_test(strata_add_rejects_more_than_max_layers),
        cmocka_unit_test(strata_check_rejects_empty_and_disordered),
        cmocka_unit_test(strata_parse_reads_stratdata2_with_sentinel),
        cmocka_unit_test(strata_parse_accepts_crlf_lines),
        cmocka_unit_test(strata_parse_bad_token_reports_line_and_col),
        cmocka_unit_test(strata_parse_comma_separated_row_asks_for_whitespace),
        cmocka_unit_test(rock_consistent_accepts_tables_6_to_8),
        cmocka_unit_test(rock_consistent_refuses_rn_not_r_over_5n_naming_the_point),
        cmocka_unit_test(strata_parse_short_row_reports_line),
        cmocka_unit_test(strata_parse_long_row_reports_line_and_col),
        cmocka_unit_test(strata_parse_out_of_order_depth_reports_line),
        cmocka_unit_test(strata_parse_empty_text_gives_no_layers),
        cmocka_unit_test(strata_parse_long_number_token_is_one_number),
        cmocka_unit_test(expr_eval_known_answer_and_guard),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
