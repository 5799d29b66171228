/* The start posture fitted to the initial rest's gravity (lib/start_posture.c). Gravity is
 * made with the kinematics' own matrix chain (at_arm_start_sensor, at_two_start_upper:
 * CONTRACT §1's R_WS), not the fit's; the expected angles are derived by hand: in the
 * sagittal plane a forearm tilt T is flex + elbow and an upper-arm tilt is flex, so the fit
 * minimises the quadratic
 *   (f + e − T)²/σ_m² [+ f²/σ_m², two sensors] + f²/σ_f² + e²/σ_e²
 * with σ_m = 5°, σ_f = 30°, σ_e = 25° (the priors documented in start_posture.c), whose
 * minimum is, one sensor: e = T/(1 + (σ_f² + σ_m²)/σ_e²) = T/2.48, f = e·σ_f²/σ_e²; two
 * sensors: f = e·(1/σ_e²)/(1/σ_m² + 1/σ_f²) = 0.038919·e, e = T/1.078919. */
#include <check.h>
#include <math.h>
#include <string.h>

#include "arm.h"
#include "math3.h"
#include "start_posture.h"
#include "test_util.h"
#include "twosensor.h"

#define DEG (3.14159265358979323846 / 180.0)
#if AT_USE_FLOAT
#define ATOL 0.01 /* degrees */
#else
#define ATOL 1e-4
#endif

/* The mean specific force at rest (m/s², sensor frames) in posture qd (degrees). */
static void rest_gravity(const at_arm_settings *base, const double qd[5], at_real acc_f[3],
                         at_real acc_u[3])
{
    at_arm_settings s = *base;
    at_real R[9], p[3], up[3] = {AT_R(0.0), AT_R(0.0), AT_R(9.81)};
    for (int i = 0; i < 5; i++)
        s.start_pose_rad[i] = (at_real)(qd[i] * DEG);
    at_arm_start_sensor(&s, R, p);
    at_m3_apply_t(acc_f, R, up);
    at_two_start_upper(&s, R, p);
    at_m3_apply_t(acc_u, R, up);
}

static void fit(const at_arm_settings *s, const double truth[5], int two, double qd[5],
                double *left_deg, double *tilt0_deg)
{
    at_real af[3], au[3], q[5], t0;
    rest_gravity(s, truth, af, au);
    at_real left = at_start_posture_fit(s, af, two ? au : NULL, AT_R(-1.0), q, &t0);
    for (int i = 0; i < 5; i++)
        qd[i] = (double)q[i] / DEG;
    *left_deg = (double)left / DEG;
    *tilt0_deg = (double)t0 / DEG;
}

static void assert_pose(const double got[5], const double want[5], double tol)
{
    for (int i = 0; i < 5; i++)
        ck_assert_msg(fabs(got[i] - want[i]) <= tol, "joint %d: %.6f deg, want %.6f", i, got[i],
                      want[i]);
}

/* Started in the configured posture (any posture, mounting, side): the fit keeps it. */
START_TEST(configured_posture_is_kept)
{
    static const double q0[5] = {20, 30, 10, 45, 60};
    at_arm_settings s;
    at_arm_settings_default(&s);
    s.side = _i & 1 ? AT_SIDE_LEFT : AT_SIDE_RIGHT;
    at_m3_from_rotvec(s.mount_fs, (const at_real[3]){AT_R(0.2), AT_R(-0.1), AT_R(0.3)});
    at_m3_from_rotvec(s.mount_us, (const at_real[3]){AT_R(-0.1), AT_R(0.25), AT_R(0.05)});
    for (int i = 0; i < 5; i++)
        s.start_pose_rad[i] = (at_real)(q0[i] * DEG);
    double q[5], left, t0;
    fit(&s, q0, _i >= 2, q, &left, &t0);
    assert_pose(q, q0, ATOL);
    ck_assert_double_lt(left, ATOL);
    ck_assert_double_lt(t0, ATOL);
}
END_TEST

/* The elbow flexed by T with the arm hanging, the configured posture straight: one sensor
 * splits T between shoulder and elbow by the priors (header comment), both sides alike. */
START_TEST(one_sensor_splits_a_forward_tilt)
{
    const double T = _i < 2 ? 30.0 : 90.0;
    const double truth[5] = {0, 0, 0, T, 0};
    const double e = T / 2.48, want[5] = {e * 900.0 / 625.0, 0, 0, e, 0};
    at_arm_settings s;
    at_arm_settings_default(&s);
    s.side = _i & 1 ? AT_SIDE_LEFT : AT_SIDE_RIGHT;
    double q[5], left, t0;
    fit(&s, truth, 0, q, &left, &t0);
    assert_pose(q, want, ATOL);
    ck_assert_double_eq_tol(t0, T, ATOL);
    ck_assert_double_eq_tol(left, T - want[0] - want[3], ATOL);
}
END_TEST

/* Two sensors: the upper arm's own gravity says it hangs, so the elbow takes the tilt. */
START_TEST(two_sensors_find_the_elbow)
{
    static const double truth[5] = {0, 0, 0, 30, 0};
    const double e = 30.0 / 1.078919, want[5] = {0.038919 * e, 0, 0, e, 0};
    at_arm_settings s;
    at_arm_settings_default(&s);
    s.side = _i ? AT_SIDE_LEFT : AT_SIDE_RIGHT;
    double q[5], left, t0;
    fit(&s, truth, 1, q, &left, &t0);
    assert_pose(q, want, 1e-3 + ATOL);
}
END_TEST

/* Tilted backward (shoulder extension 10°): the elbow cannot hyperextend, so it stays at its
 * limit and the shoulder takes the tilt: f = −10·σ_f²/(σ_f² + σ_m²). */
START_TEST(elbow_held_at_its_limit)
{
    static const double truth[5] = {-10, 0, 0, 0, 0};
    static const double want[5] = {-10.0 * 900.0 / 925.0, 0, 0, 0, 0};
    at_arm_settings s;
    at_arm_settings_default(&s);
    double q[5], left, t0;
    fit(&s, truth, 0, q, &left, &t0);
    assert_pose(q, want, ATOL);
}
END_TEST

/* With the arm hanging straight, humeral rotation and forearm rotation turn both segments
 * about the vertical: gravity cannot see them, and the fit keeps the configured 0. */
START_TEST(hanging_roll_is_not_seen)
{
    static const double truth[5] = {0, 0, 25, 0, 40};
    static const double want[5] = {0, 0, 0, 0, 0};
    at_arm_settings s;
    at_arm_settings_default(&s);
    double q[5], left, t0;
    fit(&s, truth, _i, q, &left, &t0);
    assert_pose(q, want, ATOL);
    ck_assert_double_lt(t0, ATOL);
}
END_TEST

/* Out of the sagittal plane (no hand-derived optimum): the fit must explain both sensors'
 * gravity but for the mounting's share, at most σ_m²/(σ_m² + σ_e²) = 3.8 % of the
 * mismatch (the smallest prior; taken as 10 % for the nonlinearity). */
START_TEST(two_sensors_explain_both_gravities)
{
    static const double truth[5] = {20, 30, 10, 45, 30};
    at_arm_settings s;
    at_arm_settings_default(&s);
    double q[5], left, t0;
    fit(&s, truth, 1, q, &left, &t0);
    ck_assert_double_gt(t0, 40.0);
    ck_assert_double_lt(left, 0.1 * t0);
    /* the upper arm's residual: its gravity for the fitted posture against the truth's */
    at_real af[3], au[3], bf[3], bu[3];
    rest_gravity(&s, truth, af, au);
    rest_gravity(&s, q, bf, bu);
    at_real c = at_v3_dot(au, bu) / (at_v3_norm(au) * at_v3_norm(bu));
    double upper = acos(fmin(1.0, (double)c)) / DEG;
    at_real s0[3];
    rest_gravity(&s, (const double[5]){0, 0, 0, 0, 0}, af, s0);
    c = at_v3_dot(au, s0) / (at_v3_norm(au) * at_v3_norm(s0));
    ck_assert_double_lt(upper, 0.1 * acos(fmin(1.0, (double)c)) / DEG);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("start_posture");
    TCase *tc = tcase_create("fit");
    tcase_add_loop_test(tc, one_sensor_splits_a_forward_tilt, 0, 4);
    tcase_add_test(tc, elbow_held_at_its_limit);
#if AT_HAVE_TWO_SENSOR /* the fit reads the upper-arm sensor in a two-sensor build only */
    tcase_add_loop_test(tc, configured_posture_is_kept, 0, 4);
    tcase_add_loop_test(tc, two_sensors_find_the_elbow, 0, 2);
    tcase_add_loop_test(tc, hanging_roll_is_not_seen, 0, 2);
    tcase_add_test(tc, two_sensors_explain_both_gravities);
#else
    tcase_add_loop_test(tc, configured_posture_is_kept, 0, 2);
    tcase_add_test(tc, hanging_roll_is_not_seen);
#endif
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return at_test_run(suite());
}
