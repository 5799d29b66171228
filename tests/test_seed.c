/* Seeding (lib/seed.c, lib/seed_nlopt.c): the built-in LM finds the true shift of a synthetic
 * window, agrees with NLopt on a test set, and allocates nothing; NLopt's allocations per
 * call are counted (malloc is interposed for this program). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "energy.h"
#include "energy_window.h"
#include "math3.h"
#include "seed.h"
#include "test_util.h"

#include "alloc_count.h"

static double urand(uint32_t *s)
{
    return (double)at_test_rand(s) / 4294967296.0;
}

/* A problem of the test set: a synthetic window (energy_window.h) whose estimator is off
 * the truth by up to ±0.3 rad in θ and p; the search starts at v = 0. */
static at_energy_snap g_snap[AT_ENERGY_K];
static void make_problem(uint32_t *rs, at_energy_params *p, at_real v[2], double vt[2])
{
    vt[0] = (urand(rs) - 0.5) * 0.6;
    vt[1] = (urand(rs) - 0.5) * 0.6;
    window_make(g_snap, p, urand(rs) * 6.0, vt[0], vt[1]);
    v[0] = v[1] = AT_R(0.0);
}

/* Tolerances: TOL(double build, float build). The window's curvature is ~|∂s/∂v|²/σ² ≈
 * (0.02 m)²/(5 mm)² per row; float round-off of ~2e-4 per row (test_energy) then leaves the
 * minimiser uncertain to ~1e-4 rad; the prior (σ 10 rad) moves it by < 1e-6 rad. */
#if AT_USE_FLOAT
#define TOL(d, f) (f)
#else
#define TOL(d, f) (d)
#endif

START_TEST(test_lm_stationary)
{
    uint32_t rs = 2024u;
    for (int k = 0; k < 40; k++) {
        at_energy_params p;
        at_real v[2];
        double vt[2];
        make_problem(&rs, &p, v, vt);
        at_real E0 = at_energy_eval(&p, v, NULL);
        at_seed_result r = at_seed_lm(&p, v, 20u);
        ck_assert_int_eq(r.status, AT_OK);
        ck_assert_double_le((double)r.energy, (double)E0);
        ck_assert_uint_le(r.iterations, 20u);
        /* the true shift, found from 0.3 rad away */
        ck_assert_msg(fabs((double)v[0] - vt[0]) <= TOL(1e-5, 1e-3), "k %d it %u E %g: %g vs %g, %g vs %g", k, r.iterations, (double)r.energy, (double)v[0], vt[0], (double)v[1], vt[1]);
        ck_assert_double_le(fabs((double)v[1] - vt[1]), TOL(1e-5, 1e-3));
    }
}
END_TEST

START_TEST(test_lm_no_heap)
{
    uint32_t rs = 77u;
    at_energy_params p;
    at_real v[2];
    double vt[2];
    make_problem(&rs, &p, v, vt);
    at_alloc_count = 0;
    at_alloc_counting = 1;
    at_seed_result r = at_seed_lm(&p, v, 10u);
    at_alloc_counting = 0;
    ck_assert_uint_eq(at_alloc_count, 0u);
    ck_assert_int_eq(r.status, AT_OK);
}
END_TEST

START_TEST(test_dispatch)
{
    void *opt = (void *)1;
    ck_assert_int_eq(at_seed_create(AT_SEEDER_BUILTIN, &opt), AT_OK);
    ck_assert_ptr_null(opt);
    ck_assert_int_eq(at_seed_create((at_seeder)7, &opt), AT_ERR_BAD_ENUM);
#if !AT_HAVE_NLOPT
    ck_assert_int_eq(at_seed_create(AT_SEEDER_NLOPT, &opt), AT_ERR_UNSUPPORTED);
#endif
}
END_TEST

#if AT_HAVE_NLOPT
START_TEST(test_nlopt_agrees)
{
    void *opt = NULL;
    ck_assert_int_eq(at_seed_create(AT_SEEDER_NLOPT, &opt), AT_OK);
    ck_assert_ptr_nonnull(opt);
    uint32_t rs = 2024u;
    for (int k = 0; k < 40; k++) {
        at_energy_params p;
        at_real v1[2], v2[2];
        double vt[2];
        make_problem(&rs, &p, v1, vt);
        memcpy(v2, v1, sizeof v1);
        at_seed_result a = at_seed_lm(&p, v1, 20u);
        at_seed_result b = at_seed_run(AT_SEEDER_NLOPT, opt, &p, v2, 20u);
        ck_assert_int_eq(b.status, AT_OK);
        /* the same minimiser, the true shift (see TOL); energies near 0 agree to 1e-3 */
        for (int i = 0; i < 2; i++)
            ck_assert_double_le(fabs((double)(v1[i] - v2[i])), TOL(1e-4, 2e-3));
        ck_assert_double_le(fabs((double)(a.energy - b.energy)), TOL(1e-3, 1e-1));
        (void)vt;
    }
    at_seed_destroy(AT_SEEDER_NLOPT, opt);
}
END_TEST

START_TEST(test_nlopt_allocations)
{
    /* NLopt allocates its work arrays inside nlopt_optimize(): count them per call, for the
     * README. Counting is done with no ck_assert inside the window. */
    void *opt = NULL;
    ck_assert_int_eq(at_seed_create(AT_SEEDER_NLOPT, &opt), AT_OK);
    uint32_t rs = 5u;
    unsigned long per[20];
    for (int k = 0; k < 20; k++) {
        at_energy_params p;
        at_real v[2];
        double vt[2];
        make_problem(&rs, &p, v, vt);
        at_alloc_count = 0;
        at_alloc_counting = 1;
        at_seed_run(AT_SEEDER_NLOPT, opt, &p, v, 20u);
        at_alloc_counting = 0;
        per[k] = at_alloc_count;
    }
    at_seed_destroy(AT_SEEDER_NLOPT, opt);
    unsigned long lo = per[0], hi = per[0];
    for (int k = 1; k < 20; k++) {
        lo = per[k] < lo ? per[k] : lo;
        hi = per[k] > hi ? per[k] : hi;
    }
    fprintf(stderr, "NLopt LD_LBFGS: %lu to %lu heap allocations per nlopt_optimize call\n",
            lo, hi);
    ck_assert_uint_ge(lo, 1u); /* documented: it allocates; if this changes, so must the README */
}
END_TEST
#endif

static Suite *seed_suite(void)
{
    Suite *s = suite_create("seed");
    TCase *tc = tcase_create("LM reaches a minimiser");
    tcase_add_test(tc, test_lm_stationary);
    suite_add_tcase(s, tc);
    tc = tcase_create("dispatch");
    tcase_add_test(tc, test_dispatch);
    suite_add_tcase(s, tc);
    return s;
}

/* The LM seeder's allocation count: its own meson test (test_seed_alloc), a skip where
 * allocations cannot be counted (AddressSanitizer, valgrind). */
static Suite *seed_alloc_suite(void)
{
    Suite *s = suite_create("seed_alloc");
    TCase *tc = tcase_create("LM without heap");
    tcase_add_test(tc, test_lm_no_heap);
    suite_add_tcase(s, tc);
    return s;
}

#if AT_HAVE_NLOPT
/* The NLopt cases, run as their own meson test (test_seed_nlopt) so that a build without
 * NLopt reports them skipped rather than passed. */
static Suite *seed_nlopt_suite(void)
{
    Suite *s = suite_create("seed_nlopt");
    TCase *tc = tcase_create("NLopt agrees with LM");
    tcase_add_test(tc, test_nlopt_agrees);
    suite_add_tcase(s, tc);
    return s;
}

/* NLopt's allocations, counted: its own meson test (test_seed_nlopt_alloc), a skip without
 * NLopt and where allocations cannot be counted (AddressSanitizer, valgrind). */
static Suite *seed_nlopt_alloc_suite(void)
{
    Suite *s = suite_create("seed_nlopt_alloc");
    TCase *tc = tcase_create("NLopt allocations");
    tcase_add_test(tc, test_nlopt_allocations);
    suite_add_tcase(s, tc);
    return s;
}
#endif

int main(int argc, char **argv)
{
    if (argc == 2 && strcmp(argv[1], "nlopt") == 0) {
#if AT_HAVE_NLOPT
        return at_test_run(seed_nlopt_suite());
#else
        fprintf(stderr, "test_seed nlopt: built without NLopt: skipped\n");
        return AT_TEST_SKIP;
#endif
    }
    if (argc == 2 && strcmp(argv[1], "alloc") == 0) {
        if (!at_alloc_count_available("test_seed alloc"))
            return AT_TEST_SKIP;
        return at_test_run(seed_alloc_suite());
    }
    if (argc == 2 && strcmp(argv[1], "nlopt_alloc") == 0) {
#if AT_HAVE_NLOPT
        if (!at_alloc_count_available("test_seed nlopt_alloc"))
            return AT_TEST_SKIP;
        return at_test_run(seed_nlopt_alloc_suite());
#else
        fprintf(stderr, "test_seed nlopt_alloc: built without NLopt: skipped\n");
        return AT_TEST_SKIP;
#endif
    }
    return at_test_run(seed_suite());
}
