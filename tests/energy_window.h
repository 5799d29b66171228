/* A synthetic window for the correction's energy (tests only): a right arm moving with a
 * fixed shoulder, its sensor positions from the kinematics module (at_arm_frames_pron,
 * independent of energy.c's parametrisation), the "dead reckoning" D_k = s_k plus an
 * arbitrary quadratic in time (unknown start, velocity and acceleration error), and the
 * estimator's θ_k, p_k off the truth by (dth, dp). */
#ifndef TEST_ENERGY_WINDOW_H
#define TEST_ENERGY_WINDOW_H

#include "arm.h"
#include "energy.h"
#include "math3.h"

static void window_make(at_energy_snap snap[AT_ENERGY_K], at_energy_params *p, double phase,
                        double dth, double dp)
{
    const double L1 = 0.26, L2 = 0.24, ds = 0.01;
    p->L1 = (at_real)L1;
    p->ls = (at_real)(L2 - ds);
    for (unsigned k = 0; k < AT_ENERGY_K; k++) {
        double t = 0.125 * (double)k - 0.875; /* the newest at t = 0 */
        double w = phase + 2.0 * t;           /* about 2 rad/s of shoulder and forearm motion */
        at_real q[5] = {(at_real)(0.6 + 0.5 * sin(w)), (at_real)(0.3 + 0.2 * cos(w)),
                        (at_real)(-0.2 + 0.3 * sin(0.7 * w)), (at_real)(1.2 + 0.4 * sin(1.3 * w)),
                        (at_real)(1.4 + 0.6 * cos(w))};
        at_real Ru[9], Rf[9], e[3], x[3];
        at_arm_frames_pron(q, Ru, Rf);
        at_m3_column(e, Ru, 0);
        at_m3_column(x, Rf, 0);
        at_energy_snap *sn = &snap[k];
        at_v3_copy(sn->x, x);
        at_m3_column(sn->z, Rf, 2);
        sn->theta = (at_real)((double)q[3] - dth);
        sn->pron = (at_real)((double)q[4] - dp);
        sn->t = (at_real)t;
        for (int i = 0; i < 3; i++) {
            double s = L1 * (double)e[i] + (L2 - ds) * (double)x[i];
            sn->D[i] = (at_real)(s + 0.3 * (i + 1) - 0.7 * t + 0.05 * (i - 1) * t * t);
        }
    }
    p->snap = snap;
    p->n = AT_ENERGY_K;
    at_energy_prepare(p);
    p->sigma_m = AT_R(0.005);
    p->sigma_theta_rad = AT_R(1000.0);
    p->sigma_pron_rad = AT_R(1000.0);
    p->sigma_lim_rad = AT_R(1.0) * AT_DEG;
    p->elbow_min_rad = AT_R(0.0);
    p->elbow_max_rad = AT_R(160.0) * AT_DEG;
    p->pron_min_rad = AT_R(0.0);
    p->pron_max_rad = AT_R(170.0) * AT_DEG;
}

#endif
