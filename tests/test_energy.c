/* The energy of method 2's correction (lib/energy.c) on a synthetic window
 * (energy_window.h): its window rows vanish at the true shift whatever quadratic in time the
 * dead reckoning carries, grow away from it, the prior and range-of-motion rows match hand
 * values, and the analytic gradient matches central finite differences. */
#include <check.h>
#include <math.h>

#include "arm.h"
#include "energy.h"
#include "energy_window.h"
#include "math3.h"
#include "test_util.h"

/* Tolerances: TOL(double build, float build). A window row is (s_k − D_k)/σ projected, with
 * s_k and D_k near 0.5-1 m: round-off ~10 ε·1 m / 5 mm, i.e. 4e-13 (double) and 2e-4
 * (float). */
#if AT_USE_FLOAT
#define TOL(d, f) (f)
#else
#define TOL(d, f) (d)
#endif

START_TEST(test_zero_at_truth)
{
    at_energy_snap snap[AT_ENERGY_K];
    at_energy_params p;
    const double dth = 0.3 * (_i - 1), dp = -0.5 + 0.4 * _i;
    window_make(snap, &p, 0.4 * _i, dth, dp);
    at_real v[2] = {(at_real)dth, (at_real)dp}, r[AT_ENERGY_NRES];
    at_energy_residuals(&p, v, r, NULL);
    for (int k = 0; k < 3 * AT_ENERGY_K; k++)
        ck_assert_double_le(fabs((double)r[k]), TOL(1e-9, 1e-3));
    /* the prior rows are v/σ, the limit rows 0 inside the range */
    ck_assert_double_eq_tol(r[3 * AT_ENERGY_K], dth / 1000.0, TOL(1e-12, 1e-6));
    ck_assert_double_eq_tol(r[3 * AT_ENERGY_K + 1], dp / 1000.0, TOL(1e-12, 1e-6));
    ck_assert(r[3 * AT_ENERGY_K + 2] == AT_R(0.0));
    ck_assert(r[3 * AT_ENERGY_K + 3] == AT_R(0.0));
    /* 0.3 rad off in either unknown moves the elbow by ~8 cm, but mostly by a smooth
     * function of time that the fitted start, velocity and constant acceleration absorb:
     * what is left must still exceed the float round-off (~1e-6) by far */
    at_real v1[2] = {(at_real)(dth + 0.3), (at_real)dp}, v2[2] = {(at_real)dth, (at_real)(dp + 0.3)};
    ck_assert_double_ge((double)at_energy_eval(&p, v1, NULL), 0.1);
    ck_assert_double_ge((double)at_energy_eval(&p, v2, NULL), 0.1);
}
END_TEST

START_TEST(test_limits_and_short_window)
{
    at_energy_snap snap[AT_ENERGY_K];
    at_energy_params p;
    window_make(snap, &p, 0.0, 0.0, 0.0);
    /* the newest snapshot's θ + Δθ 2° beyond 160°: r_lim = 2°/1° = 2; p 3° below 0: −3 */
    snap[AT_ENERGY_K - 1].theta = AT_R(160.0) * AT_DEG;
    snap[AT_ENERGY_K - 1].pron = AT_R(0.0);
    at_real v[2] = {AT_R(2.0) * AT_DEG, AT_R(-3.0) * AT_DEG}, r[AT_ENERGY_NRES];
    at_energy_residuals(&p, v, r, NULL);
    ck_assert_double_eq_tol(r[3 * AT_ENERGY_K + 2], 2.0, TOL(1e-9, 1e-4));
    ck_assert_double_eq_tol(r[3 * AT_ENERGY_K + 3], -3.0, TOL(1e-9, 1e-4));
    /* three snapshots cannot be fitted beyond a quadratic: only the prior and the limits */
    p.n = 3;
    at_energy_prepare(&p);
    at_energy_residuals(&p, v, r, NULL);
    for (int k = 0; k < 3 * AT_ENERGY_K; k++)
        ck_assert(r[k] == AT_R(0.0));
}
END_TEST

START_TEST(test_gradient_fd)
{
    uint32_t rs = 1234u + (uint32_t)_i;
    for (int trial = 0; trial < 30; trial++) {
        double u[4];
        for (int k = 0; k < 4; k++)
            u[k] = (double)at_test_rand(&rs) / 4294967296.0 - 0.5;
        at_energy_snap snap[AT_ENERGY_K];
        at_energy_params p;
        window_make(snap, &p, 6.0 * u[0], 0.5 * u[1], 0.8 * u[2]);
        p.sigma_theta_rad = AT_R(0.2);
        p.sigma_pron_rad = AT_R(0.3);
        at_real v[2] = {(at_real)(0.4 * u[3]), (at_real)(-0.3 * u[1])};
        if (_i == 1) {
            /* beyond both ranges: the limit rows are active */
            p.elbow_max_rad = AT_R(0.5);
            p.pron_min_rad = AT_R(2.5);
        }
        at_real g[2];
        at_energy_eval(&p, v, g);
        for (int k = 0; k < 2; k++) {
            /* central differences: double h = 1e-6 rad; float h = 1e-2 rad, E ~ 1e2-1e4 in
             * float carries ~1e-3 of round-off, hence the relative tolerance */
            const double h = TOL(1e-6, 1e-2);
            at_real vp[2] = {v[0], v[1]}, vm[2] = {v[0], v[1]};
            vp[k] += (at_real)h;
            vm[k] -= (at_real)h;
            double fd = ((double)at_energy_eval(&p, vp, NULL) -
                         (double)at_energy_eval(&p, vm, NULL)) / (2.0 * h);
            ck_assert_msg(fabs(fd - (double)g[k]) <= TOL(1e-5, 2e-2) * (1.0 + fabs(fd)),
                          "trial %d coord %d: analytic %g, finite difference %g", trial, k,
                          (double)g[k], fd);
        }
    }
}
END_TEST

static Suite *energy_suite(void)
{
    Suite *s = suite_create("energy");
    TCase *tc = tcase_create("zero at the true shift");
    tcase_add_loop_test(tc, test_zero_at_truth, 0, 3);
    suite_add_tcase(s, tc);
    tc = tcase_create("limits, short window");
    tcase_add_test(tc, test_limits_and_short_window);
    suite_add_tcase(s, tc);
    tc = tcase_create("gradient vs finite differences");
    tcase_add_loop_test(tc, test_gradient_fd, 0, 2);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return at_test_run(energy_suite());
}
