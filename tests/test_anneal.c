/* The annealer (lib/anneal.c): its random numbers, a known minimum found, the global well of
 * a double well reached from the other, the same seed giving the same result, bounded
 * iterations and steps. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "anneal.h"
#include "math3.h"
#include "test_util.h"

START_TEST(test_xorshift_reference)
{
    /* Marsaglia's xorshift32 (13, 17, 5) from state 1: 1 → 270369 (hand: 1 ^ 1<<13 = 8193,
     * 8193 >> 17 = 0, 8193 ^ 8193<<5 = 8193 ^ 262176 = 270369) */
    uint32_t st = 1u;
    ck_assert_uint_eq(at_anneal_rand(&st), 270369u);
    ck_assert_uint_eq(st, 270369u);
    /* a zero state would stick at zero forever: it is replaced */
    st = 0u;
    ck_assert_uint_ne(at_anneal_rand(&st), 0u);
    ck_assert_uint_ne(at_anneal_seed(0u), 0u);
    ck_assert_uint_ne(at_anneal_seed(1u), at_anneal_seed(2u));
}
END_TEST

typedef struct bowl {
    double c[6];
    unsigned calls;
    double max_step;
    double last[6];
    int have_last;
} bowl;

static at_real bowl_fn(const at_real *v, void *data)
{
    bowl *b = (bowl *)data;
    double e = 0.0;
    b->calls++;
    for (int i = 0; i < 3; i++) {
        double d = (double)v[i] - b->c[i];
        e += d * d;
    }
    return (at_real)e;
}

START_TEST(test_known_minimum)
{
    /* a quadratic bowl with its minimum 2 mm from the start in each of 3 coordinates: with
     * steps from 1 mm down to 0.1 mm and 50 proposals the annealer must end within 0.5 mm
     * (five smallest steps) of the minimum, and lower the energy by at least 10x */
    bowl b;
    memset(&b, 0, sizeof b);
    b.c[0] = 0.002;
    b.c[1] = -0.002;
    b.c[2] = 0.002;
    at_real v[3] = {0, 0, 0}, scale[3] = {1, 1, 1};
    at_anneal_params ap = {50u, AT_R(0.0001), AT_R(0.001), AT_R(1e-8), 0u};
    uint32_t rng = at_anneal_seed(7u + (uint32_t)_i);
    at_real E0 = bowl_fn(v, &b);
    at_anneal_result r = at_anneal_run(&ap, bowl_fn, &b, 3u, v, scale, E0, &rng);
    double d = 0.0;
    for (int i = 0; i < 3; i++)
        d += ((double)v[i] - b.c[i]) * ((double)v[i] - b.c[i]);
    ck_assert_double_le(sqrt(d), 0.0005);
    ck_assert_double_le((double)r.energy, (double)E0 / 10.0);
    ck_assert_double_eq_tol((double)r.energy, (double)bowl_fn(v, &b), 1e-18);
    ck_assert_uint_eq(r.iterations, 50u);
}
END_TEST

START_TEST(test_same_seed_same_result)
{
    bowl b1, b2;
    memset(&b1, 0, sizeof b1);
    b1.c[0] = 0.003;
    b2 = b1;
    at_real v1[3] = {0, 0, 0}, v2[3] = {0, 0, 0}, v3[3] = {0, 0, 0}, scale[3] = {1, 1, 1};
    at_anneal_params ap = {50u, AT_R(0.0001), AT_R(0.001), AT_R(1e-8), 0u};
    uint32_t r1 = at_anneal_seed(42u), r2 = at_anneal_seed(42u), r3 = at_anneal_seed(43u);
    at_anneal_result a1 = at_anneal_run(&ap, bowl_fn, &b1, 3u, v1, scale, bowl_fn(v1, &b1), &r1);
    at_anneal_result a2 = at_anneal_run(&ap, bowl_fn, &b2, 3u, v2, scale, bowl_fn(v2, &b2), &r2);
    at_anneal_run(&ap, bowl_fn, &b2, 3u, v3, scale, bowl_fn(v3, &b2), &r3);
    ck_assert(memcmp(v1, v2, sizeof v1) == 0);
    ck_assert(a1.energy == a2.energy);
    ck_assert_uint_eq(a1.accepted, a2.accepted);
    ck_assert_uint_eq(r1, r2);
    ck_assert(memcmp(v1, v3, sizeof v1) != 0); /* another seed, another path */
}
END_TEST

typedef struct tracer {
    at_real start[6];
    double max_dev;
} tracer;

static at_real trace_fn(const at_real *v, void *data)
{
    tracer *t = (tracer *)data;
    for (int i = 0; i < 6; i++) {
        double d = fabs((double)(v[i] - t->start[i]));
        if (d > t->max_dev)
            t->max_dev = d;
    }
    return AT_R(1.0); /* flat: every proposal is accepted, and so moves the current state */
}

START_TEST(test_bounds)
{
    /* 200 requested iterations are cut to 50; with a flat energy every move is accepted,
     * each component is at most step_max·scale, so after n moves no coordinate is more
     * than n·step_max·scale from the start */
    tracer t;
    memset(&t, 0, sizeof t);
    at_real v[6] = {0, 0, 0, 0, 0, 0};
    at_real scale[6] = {1, 1, 1, 4, 4, 4};
    at_anneal_params ap = {200u, AT_R(0.0001), AT_R(0.001), AT_R(1e-8), 0u};
    uint32_t rng = 99u;
    at_anneal_result r = at_anneal_run(&ap, trace_fn, &t, 6u, v, scale, AT_R(1.0), &rng);
    ck_assert_uint_eq(r.iterations, AT_ANNEAL_MAX_ITER);
    ck_assert_double_le(t.max_dev, 50.0 * 0.001 * 4.0 + 1e-12);
    ck_assert_double_gt(t.max_dev, 0.0);
    /* patience: a flat energy never gives a new best, so it stops after `patience` */
    ap.patience = 5u;
    r = at_anneal_run(&ap, trace_fn, &t, 6u, v, scale, AT_R(1.0), &rng);
    ck_assert_uint_eq(r.iterations, 5u);
    /* dimension out of range: nothing is done */
    r = at_anneal_run(&ap, trace_fn, &t, 7u, v, scale, AT_R(1.0), &rng);
    ck_assert_uint_eq(r.iterations, 0u);
}
END_TEST

/* A double well, f(x) = (x² − 1)² + 0.3·x: minima near x = −1.04 (global, f ≈ −0.31) and
 * x = +0.96 (local, f ≈ +0.29), a barrier of ~1 at x ≈ 0.07 between them (by hand: f'(x) =
 * 4x³ − 4x + 0.3 = 0). */
static at_real well_fn(const at_real *v, void *data)
{
    (void)data;
    double x = (double)v[0];
    return (at_real)((x * x - 1.0) * (x * x - 1.0) + 0.3 * x);
}

START_TEST(test_global_search)
{
    /* From the local minimum, the annealer with Cauchy steps up to 2 (the wells' spacing) must
     * end in the global well (x < 0, f < −0.25) in at least 15 of 20 random streams (17 in
     * the double and float builds when written); a local search (steps ≤ 0.02, no uphill
     * move: T0 → 0) must stay in the local well in all 20. This is the global search's
     * reach: the fast schedule (steps ∝ 1/k) leaves only the first proposals long, so steps
     * up to 1 (two moves needed) made it 6 of 20. */
    int global = 0, stuck = 0;
    for (uint32_t seed = 1; seed <= 20; seed++) {
        at_real v[1] = {AT_R(0.96)}, scale[1] = {1};
        at_anneal_params ap = {50u, AT_R(0.01), AT_R(2.0), AT_R(1.0), 0u};
        uint32_t rng = at_anneal_seed(seed);
        at_anneal_result r = at_anneal_run(&ap, well_fn, NULL, 1u, v, scale, well_fn(v, NULL), &rng);
        if ((double)v[0] < 0.0 && (double)r.energy < -0.25)
            global++;
        at_real w[1] = {AT_R(0.96)};
        at_anneal_params lp = {50u, AT_R(0.001), AT_R(0.02), AT_R(1e-9), 0u};
        rng = at_anneal_seed(seed);
        at_anneal_run(&lp, well_fn, NULL, 1u, w, scale, well_fn(w, NULL), &rng);
        if ((double)w[0] > 0.5)
            stuck++;
    }
    ck_assert_int_ge(global, 15);
    ck_assert_int_eq(stuck, 20);
}
END_TEST

static Suite *anneal_suite(void)
{
    Suite *s = suite_create("anneal");
    TCase *tc = tcase_create("random numbers");
    tcase_add_test(tc, test_xorshift_reference);
    suite_add_tcase(s, tc);
    tc = tcase_create("known minimum");
    tcase_add_loop_test(tc, test_known_minimum, 0, 5);
    suite_add_tcase(s, tc);
    tc = tcase_create("repeatable");
    tcase_add_test(tc, test_same_seed_same_result);
    suite_add_tcase(s, tc);
    tc = tcase_create("global search");
    tcase_add_test(tc, test_global_search);
    suite_add_tcase(s, tc);
    tc = tcase_create("bounds");
    tcase_add_test(tc, test_bounds);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return at_test_run(anneal_suite());
}
