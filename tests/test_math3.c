/* math3: the small linear algebra everything else stands on. Expected values are worked
 * by hand (elementary rotations of basis vectors, known quaternion products). */
#include <math.h>
#include <stdio.h>

#include "math3.h"
#include "test_util.h"

#if AT_USE_FLOAT
#define TOL 1e-5
#else
#define TOL 1e-12
#endif

static void assert_m3_eq(const at_real a[9], const double b[9], double tol)
{
    for (int i = 0; i < 9; i++)
        ck_assert_double_eq_tol((double)a[i], b[i], tol);
}

START_TEST(elementary_rotations_turn_basis_vectors)
{
    at_real R[9], v[3];
    const at_real ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    at_m3_rz(R, AT_PI / 2); /* z by +90°: x → y */
    at_m3_apply(v, R, ex);
    ck_assert_double_eq_tol((double)v[0], 0.0, TOL);
    ck_assert_double_eq_tol((double)v[1], 1.0, TOL);
    at_m3_rx(R, AT_PI / 2); /* x by +90°: y → z */
    at_m3_apply(v, R, ey);
    ck_assert_double_eq_tol((double)v[2], 1.0, TOL);
    at_m3_ry(R, AT_PI / 2); /* y by +90°: x → −z */
    at_m3_apply(v, R, ex);
    ck_assert_double_eq_tol((double)v[2], -1.0, TOL);
}
END_TEST

START_TEST(multiply_and_transpose)
{
    const at_real a[9] = {1, 2, 3, 4, 5, 6, 7, 8, 10};
    const at_real b[9] = {2, 0, 1, 1, 3, 0, 0, 1, 4};
    at_real c[9];
    at_m3_mul(c, a, b);
    /* row 1: (1·2+2·1+3·0, 1·0+2·3+3·1, 1·1+2·0+3·4) = (4, 9, 13) */
    const double want[9] = {4, 9, 13, 13, 21, 28, 22, 34, 47};
    assert_m3_eq(c, want, TOL);
    at_real tn[9], at[9];
    at_m3_mul_tn(tn, a, b);
    at_m3_transpose(at, a);
    at_m3_mul(c, at, b);
    for (int i = 0; i < 9; i++)
        ck_assert_double_eq_tol((double)tn[i], (double)c[i], TOL);
    ck_assert_double_eq_tol((double)at_m3_det(a), -3.0, 1e-4);
}
END_TEST

START_TEST(quaternion_matrix_round_trip)
{
    uint32_t rng = 7;
    for (int k = 0; k < 200; k++) {
        at_real r[3];
        for (int i = 0; i < 3; i++)
            r[i] = (at_real)((double)(at_test_rand(&rng) % 20001) / 10000.0 - 1.0) * AT_R(3.0);
        at_real q[4], m[9], q2[4], m2[9];
        at_q_from_rotvec(q, r);
        at_q_to_m3(m, q);
        ck_assert((double)at_m3_rotation_error(m) < 1e-5);
        at_q_from_m3(q2, m);
        at_q_to_m3(m2, q2);
        for (int i = 0; i < 9; i++)
            ck_assert_double_eq_tol((double)m[i], (double)m2[i], 1e-5);
        at_real r2[3], m3[9];
        at_m3_to_rotvec(r2, m);
        at_m3_from_rotvec(m3, r2);
        for (int i = 0; i < 9; i++)
            ck_assert_double_eq_tol((double)m[i], (double)m3[i], 1e-5);
    }
}
END_TEST

START_TEST(quaternion_product_composes_rotations)
{
    /* 90° about z then 90° about x (in the body): q = qz ⊗ qx */
    const at_real rz[3] = {0, 0, AT_PI / 2}, rx[3] = {AT_PI / 2, 0, 0};
    at_real qz[4], qx[4], q[4], mz[9], mx[9], m[9], mq[9];
    at_q_from_rotvec(qz, rz);
    at_q_from_rotvec(qx, rx);
    at_q_mul(q, qz, qx);
    at_m3_rz(mz, AT_PI / 2);
    at_m3_rx(mx, AT_PI / 2);
    at_m3_mul(m, mz, mx);
    at_q_to_m3(mq, q);
    for (int i = 0; i < 9; i++)
        ck_assert_double_eq_tol((double)mq[i], (double)m[i], 1e-5);
    /* the product is (1/2)(1, 1, 1, 1) */
    for (int i = 0; i < 4; i++)
        ck_assert_double_eq_tol((double)q[i], 0.5, 1e-5);
}
END_TEST

START_TEST(orthonormalize_repairs_drift)
{
    at_real m[9];
    at_m3_rz(m, AT_R(0.3));
    m[0] += AT_R(0.01);
    m[4] -= AT_R(0.02);
    m[1] += AT_R(0.005);
    at_real before = at_m3_orthonormalize(m);
    ck_assert((double)before > 0.005);
    ck_assert((double)at_m3_rotation_error(m) < 1e-5);
}
END_TEST

START_TEST(cross_skew_and_small_rotvec)
{
    const at_real a[3] = {1, 2, 3}, b[3] = {-2, 0.5, 4};
    at_real c[3], S[9], d[3];
    at_v3_cross(c, a, b); /* (2·4−3·0.5, 3·(−2)−1·4, 1·0.5−2·(−2)) = (6.5, −10, 4.5) */
    ck_assert_double_eq_tol((double)c[0], 6.5, TOL);
    ck_assert_double_eq_tol((double)c[1], -10.0, TOL);
    ck_assert_double_eq_tol((double)c[2], 4.5, TOL);
    at_m3_skew(S, a);
    at_m3_apply(d, S, b);
    for (int i = 0; i < 3; i++)
        ck_assert_double_eq_tol((double)d[i], (double)c[i], TOL);
    const at_real tiny[3] = {1e-7f, -2e-7f, 3e-7f};
    at_real q[4];
    at_q_from_rotvec(q, tiny);
    ck_assert_double_eq_tol((double)q[1], 0.5e-7, 1e-12);
    ck_assert_double_eq_tol((double)q[0], 1.0, 1e-7);
}
END_TEST

/* The trigonometry the library uses (its own in float builds, libm's in double builds)
 * against double libm: absolute error on a fine grid over ±100 rad, at the quadrant
 * boundaries, far out (reduced through 2π first), and NaN/Inf in → NaN out. */
START_TEST(trigonometry_matches_libm)
{
    double worst_s = 0, worst_c = 0, worst_t = 0;
    for (int i = -200000; i <= 200000; i++) {
        at_real x = (at_real)(i * 5e-4); /* 0.0005 rad steps, ±100 rad */
        double xd = (double)x;
        double es = fabs((double)at_sin(x) - sin(xd));
        double ec = fabs((double)at_cos(x) - cos(xd));
        worst_s = es > worst_s ? es : worst_s;
        worst_c = ec > worst_c ? ec : worst_c;
        if (fabs(cos(xd)) > 0.1) { /* tan relative, away from its poles */
            double et = fabs((double)at_tan(x) - tan(xd)) / (1.0 + fabs(tan(xd)));
            worst_t = et > worst_t ? et : worst_t;
        }
    }
    fprintf(stderr, "trigonometry over +-100 rad: sin %.2g, cos %.2g, tan %.2g (relative)\n",
            worst_s, worst_c, worst_t);
#if AT_USE_FLOAT
    ck_assert_double_lt(worst_s, 2.5e-7);
    ck_assert_double_lt(worst_c, 2.5e-7);
    ck_assert_double_lt(worst_t, 5e-7);
#else
    ck_assert_double_lt(worst_s, 1e-15);
    ck_assert_double_lt(worst_c, 1e-15);
    ck_assert_double_lt(worst_t, 1e-15);
#endif
    static const double pts[] = {0.0, 1e-30, 0.785398163, 1.570796327, 3.141592654, -4.71238898,
                                 1e4, -123456.7};
    for (unsigned k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        at_real x = (at_real)pts[k];
        double xd = (double)x, tol = fabs(xd) > 6000 ? 1e-2 : 3e-7;
        ck_assert_double_eq_tol((double)at_sin(x), sin(xd), AT_USE_FLOAT ? tol : 1e-15);
        ck_assert_double_eq_tol((double)at_cos(x), cos(xd), AT_USE_FLOAT ? tol : 1e-15);
    }
    ck_assert(isnan((double)at_sin((at_real)NAN)));
    ck_assert(isnan((double)at_cos((at_real)INFINITY)));
    ck_assert(isnan((double)at_tan((at_real)-INFINITY)));
}
END_TEST

/* atan2, asin and acos as the library uses them (its own in float builds, libm's in double
 * builds) against double libm: every direction on a fine circle and at radii from 1e-30 to
 * 1e30, the axes, signed zeros, the infinite diagonal, asin/acos across [−1, 1] and their
 * ends, and NaN in or an argument beyond ±1 → NaN out. */
START_TEST(inverse_trigonometry_matches_libm)
{
    double worst_a = 0, worst_s = 0, worst_c = 0;
    static const double radii[] = {1e-30, 1e-3, 1.0, 7.5, 1e30};
    for (unsigned r = 0; r < sizeof radii / sizeof radii[0]; r++)
        for (int i = -20000; i <= 20000; i++) {
            double ang = i * (3.14159265358979 / 20000.0);
            at_real y = (at_real)(radii[r] * sin(ang)), x = (at_real)(radii[r] * cos(ang));
            double e = fabs((double)at_atan2(y, x) - atan2((double)y, (double)x));
            worst_a = e > worst_a ? e : worst_a;
        }
    for (int i = -100000; i <= 100000; i++) {
        at_real x = (at_real)(i * 1e-5);
        double es = fabs((double)at_asin(x) - asin((double)x));
        double ec = fabs((double)at_acos(x) - acos((double)x));
        worst_s = es > worst_s ? es : worst_s;
        worst_c = ec > worst_c ? ec : worst_c;
    }
    fprintf(stderr, "inverse trigonometry: atan2 %.2g, asin %.2g, acos %.2g (absolute)\n",
            worst_a, worst_s, worst_c);
#if AT_USE_FLOAT
    /* float's own rounding of results near π is 1.2e-7; an asin/acos argument carries a
     * relative 6e-8, which near |x| = 1 the steep slope turns into ~3e-4 in libm's too:
     * both are compared on the same float argument, so only the algorithm's error counts */
    ck_assert_double_lt(worst_a, 3e-7);
    ck_assert_double_lt(worst_s, 3e-7);
    ck_assert_double_lt(worst_c, 3e-7);
#else
    ck_assert_double_lt(worst_a, 1e-15);
    ck_assert_double_lt(worst_s, 1e-15);
    ck_assert_double_lt(worst_c, 1e-15);
#endif
    const double pi = 3.14159265358979324;
    const double tol = AT_USE_FLOAT ? 3e-7 : 1e-15;
    ck_assert_double_eq_tol((double)at_atan2(AT_R(0.0), AT_R(1.0)), 0.0, tol);
    ck_assert_double_eq_tol((double)at_atan2(AT_R(1.0), AT_R(0.0)), pi / 2, tol);
    ck_assert_double_eq_tol((double)at_atan2(AT_R(0.0), AT_R(-1.0)), pi, tol);
    ck_assert_double_eq_tol((double)at_atan2(AT_R(-1.0), AT_R(0.0)), -pi / 2, tol);
    ck_assert_double_eq_tol((double)at_atan2(AT_R(0.0), AT_R(-0.0)), pi, tol);
    ck_assert(signbit((double)at_atan2(AT_R(-0.0), AT_R(1.0))));
    ck_assert_double_eq((double)at_atan2(AT_R(0.0), AT_R(0.0)), 0.0);
    ck_assert_double_eq_tol((double)at_atan2((at_real)INFINITY, (at_real)-INFINITY), 3 * pi / 4,
                            tol);
    ck_assert_double_eq_tol((double)at_atan2(AT_R(1.0), (at_real)INFINITY), 0.0, tol);
    ck_assert_double_eq_tol((double)at_asin(AT_R(1.0)), pi / 2, tol);
    ck_assert_double_eq_tol((double)at_asin(AT_R(-1.0)), -pi / 2, tol);
    ck_assert_double_eq_tol((double)at_acos(AT_R(-1.0)), pi, tol);
    ck_assert_double_eq((double)at_acos(AT_R(1.0)), 0.0);
    ck_assert(isnan((double)at_atan2((at_real)NAN, AT_R(1.0))));
    ck_assert(isnan((double)at_atan2(AT_R(1.0), (at_real)NAN)));
    ck_assert(isnan((double)at_asin(AT_R(1.5))));
    ck_assert(isnan((double)at_acos((at_real)NAN)));
}
END_TEST

static Suite *math3_suite(void)
{
    Suite *s = suite_create("math3");
    TCase *tc = tcase_create("math3");
    tcase_add_test(tc, elementary_rotations_turn_basis_vectors);
    tcase_add_test(tc, multiply_and_transpose);
    tcase_add_test(tc, quaternion_matrix_round_trip);
    tcase_add_test(tc, quaternion_product_composes_rotations);
    tcase_add_test(tc, orthonormalize_repairs_drift);
    tcase_add_test(tc, cross_skew_and_small_rotvec);
    tcase_add_test(tc, trigonometry_matches_libm);
    tcase_add_test(tc, inverse_trigonometry_matches_libm);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return at_test_run(math3_suite());
}
