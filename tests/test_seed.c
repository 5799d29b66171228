/* Seeding (lib/seed.c, lib/seed_nlopt.c): the built-in LM reaches a stationary point of the
 * energy, agrees with NLopt on a test set, and allocates nothing; NLopt's allocations per
 * call are counted (malloc is interposed for this program). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arm.h"
#include "energy.h"
#include "math3.h"
#include "seed.h"
#include "test_util.h"

#include "alloc_count.h"

static double urand(uint32_t *s)
{
    return (double)at_test_rand(s) / 4294967296.0;
}

/* A problem of the test set: a true arm, its frame rotated by up to 0.02 rad and a
 * dead-reckoned wrist up to 1 cm off. */
static void make_problem(uint32_t *rs, at_energy_params *p, at_real v[6])
{
    at_real q[4] = {(at_real)(urand(rs) * 1.5 - 0.3), (at_real)(urand(rs) * 1.2 - 0.2),
                    (at_real)(urand(rs) * 1.2 - 0.6), (at_real)(0.1 + urand(rs) * 2.0)};
    at_real Ru[9], Rf[9], e[3], w[3], d[3], Rd[9];
    at_arm_frames(q, Ru, Rf);
    at_arm_positions(AT_R(0.26), AT_R(0.24), q, e, w);
    for (int i = 0; i < 3; i++)
        d[i] = (at_real)((urand(rs) - 0.5) * 0.02);
    at_m3_from_rotvec(Rd, d);
    p->L1 = AT_R(0.26);
    p->L2 = AT_R(0.24);
    at_m3_mul(p->R0, Rd, Rf);
    for (int i = 0; i < 3; i++)
        p->w_dr[i] = w[i] + (at_real)((urand(rs) - 0.5) * 0.02);
    p->w_dr_weight = AT_R(0.01);
    p->rot_weight = AT_R(1.0);
    p->elbow_min_rad = AT_R(0.0);
    p->elbow_max_rad = AT_R(160.0) * AT_DEG;
    for (int i = 0; i < 3; i++) {
        v[i] = p->w_dr[i];
        v[3 + i] = AT_R(0.0);
    }
}

/* Tolerances: TOL(double build, float build). In float builds (ε = 1.2e-7) a residual of a
 * state near 0.5 m carries ~ε·0.5 m = 6e-8 m of round-off, so the gradient at a float
 * minimiser is only zero to ~2·√9·6e-8 ≈ 4e-7; along the directions the constraints leave
 * free the energy's curvature is only 2·λ = 0.02 (the dead-reckoning weight), so two
 * minimisers agree to ~4e-7/0.02 = 2e-5 m, and their energies (~1e-6 m²) to ~1e-4
 * relative. */
#if AT_USE_FLOAT
#define TOL(d, f) (f)
#else
#define TOL(d, f) (d)
#endif

static double grad_norm(const at_energy_params *p, const at_real v[6])
{
    at_real g[6];
    at_energy_eval(p, v, g);
    double s = 0.0;
    for (int i = 0; i < 6; i++)
        s += (double)g[i] * (double)g[i];
    return sqrt(s);
}

START_TEST(test_lm_stationary)
{
    /* At a minimiser ∇E = 0. Scale: E ~ 1e-6 m², its gradient ~ 1e-4 m at the start. */
    uint32_t rs = 2024u;
    for (int k = 0; k < 40; k++) {
        at_energy_params p;
        at_real v[6];
        make_problem(&rs, &p, v);
        double g0 = grad_norm(&p, v);
        at_real E0 = at_energy_eval(&p, v, NULL);
        at_seed_result r = at_seed_lm(&p, v, 10u);
        ck_assert_int_eq(r.status, AT_OK);
        ck_assert_double_le((double)r.energy, (double)E0);
        ck_assert_double_le(grad_norm(&p, v), 1e-6 * g0 + TOL(1e-12, 4e-7));
        ck_assert_uint_le(r.iterations, 10u);
        /* the constraints then hold to the prior's share: |r_sph| and |r_hinge| ≤ 2 % of
         * the 1 cm offset scale */
        at_real res[AT_ENERGY_NRES];
        at_energy_residuals(&p, v, res, NULL);
        ck_assert_double_le(fabs((double)res[0]), 2e-4);
        ck_assert_double_le(fabs((double)res[1]), 2e-4);
    }
}
END_TEST

START_TEST(test_lm_no_heap)
{
    uint32_t rs = 77u;
    at_energy_params p;
    at_real v[6];
    make_problem(&rs, &p, v);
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
        at_real v1[6], v2[6];
        make_problem(&rs, &p, v1);
        memcpy(v2, v1, sizeof v1);
        at_seed_result a = at_seed_lm(&p, v1, 10u);
        at_seed_result b = at_seed_run(AT_SEEDER_NLOPT, opt, &p, v2, 20u);
        ck_assert_int_eq(b.status, AT_OK);
        /* the same minimiser: positions within 1 µm, rotations within 10 µrad, energies
         * within 1e-6 relative (float builds: 50 µm, 0.2 mrad, 1e-4; see TOL) */
        for (int i = 0; i < 3; i++) {
            ck_assert_double_le(fabs((double)(v1[i] - v2[i])), TOL(1e-6, 5e-5));
            ck_assert_double_le(fabs((double)(v1[3 + i] - v2[3 + i])), TOL(1e-5, 2e-4));
        }
        ck_assert_double_le(fabs((double)(a.energy - b.energy)),
                            TOL(1e-6, 1e-4) * (double)a.energy + TOL(1e-18, 1e-13));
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
        at_real v[6];
        make_problem(&rs, &p, v);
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
