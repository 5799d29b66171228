/* The start posture from the initial rest's gravity.
 *
 * A recording starts with the subject still (CONTRACT §1). With the mountings known, the
 * mean specific force of that rest in a sensor's frame is g·R_WSᵀ·e_z: it fixes the tilt of
 * the sensor's segment, two equations per sensor, and nothing about the segment's turn
 * about the vertical. The five joint angles q = (flex, abd, rot, elbow, pron) are then
 *   one sensor:  2 equations, 5 unknowns: e.g. a forearm tilted forward is a flexed
 *                shoulder or a flexed elbow or any mix;
 *   two sensors: 4 equations, 5 unknowns: every reading is unchanged when the whole arm
 *                turns about the vertical through the shoulder (a mix of flex, abd and rot);
 *                the magnetometers do not help: that turn leaves the sensors' relative
 *                heading unchanged too, and the body's own heading is not measured.
 * So the posture is the most likely one given gravity and a prior centred on the
 * configured posture (the user's statement of how the subject starts):
 *   minimise  Σ_sensors |u(q) − u_meas|² / σ_m²  +  Σ_j (q_j − q_cfg,j)² / σ_j²
 * over q inside the joint ranges, u the unit "up" in the sensor frame. The gravity term is
 * soft: a wrong mounting and a wrong posture look alike to gravity, and σ_m (the strap's
 * mounting error) is how much of the mismatch is left to the mounting; the posture takes
 * the rest in proportion to the prior variances. Joints gravity cannot see (the forearm's
 * roll with the arm hanging: a heading) keep their configured value.
 *
 * Solved by Gauss-Newton in the measurement-space form of the iterated Kalman update
 * (Bell & Cathey 1993: the iterated EKF is Gauss-Newton on this cost):
 *   q⁺ = c + P·Tᵀ·(T·P·Tᵀ + σ_m²·I)⁻¹·(δ(q) + T·(q − c)),   P = diag(σ_j²),
 * where δ(q) is the world rotation (its horizontal part; the vertical part is the heading
 * gravity does not see) that takes the up the posture q predicts onto the measured one, and
 * the columns of T are the joints' world axes (horizontal parts) at q: a joint turned by Δ
 * turns the segments beyond it by Δ about its axis. A joint that reaches its limit is held
 * there. A fixed number of iterations; 2 rows a sensor, so a 2×2 or 4×4 solve. */
#include "start_posture.h"

/* Prior spread of each joint about the configured posture: a sixth of its normal range of
 * motion (the range is ±3σ; assumed), the ranges from AAOS (Greene & Heckman 1994):
 * shoulder flexion 180°, abduction 180°, rotation 90° external + 70° internal, elbow
 * flexion 150°, forearm 80° pronation + 80° supination. Their ratios decide how a tilt is
 * shared between joints: a forearm tilted forward from the hanging arm is 59 % shoulder
 * flexion, 41 % elbow. Variances, rad². */
#define SP_VAR(deg) ((at_real)((deg) * (deg)) * AT_DEG * AT_DEG)
static const at_real SP_P[5] = {SP_VAR(30.0), SP_VAR(30.0), SP_VAR(26.7), SP_VAR(25.0),
                                SP_VAR(26.7)};
/* A strap's mounting error about each axis: 5° (assumed; a few degrees, as the warning
 * threshold in tracker.c). */
#define SP_MOUNT_RAD (AT_R(5.0) * AT_DEG)
/* rows of the update: 2 a sensor */
#if AT_HAVE_TWO_SENSOR
#define SP_NR 4
#else
#define SP_NR 2
#endif

/* The horizontal rotation δ (x, y) that takes u (unit) onto e_z: axis u × e_z. */
static void sp_tilt(const at_real u[3], at_real d[2])
{
    at_real sn = at_sqrt(u[0] * u[0] + u[1] * u[1]);
    at_real k = sn > AT_R(1e-9) ? at_atan2(sn, u[2]) / sn : AT_R(1.0);
    d[0] = k * u[1];
    d[1] = -k * u[0];
}

#if AT_HAVE_TWO_SENSOR
/* Solves S·z = y in place for a symmetric positive definite n×n S (Cholesky). */
static void sp_solve(at_real S[SP_NR * SP_NR], at_real y[SP_NR], int n)
{
    for (int j = 0; j < n; j++)
        for (int i = j; i < n; i++) {
            at_real v = S[i * n + j];
            for (int k = 0; k < j; k++)
                v -= S[i * n + k] * S[j * n + k];
            S[i * n + j] = i == j ? at_sqrt(v) : v / S[j * n + j];
        }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++)
            y[i] -= S[i * n + k] * y[k];
        y[i] /= S[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++)
            y[i] -= S[k * n + i] * y[k];
        y[i] /= S[i * n + i];
    }
}
#else
/* Solves S·z = y in place for a symmetric positive definite 2×2 S (one sensor). */
static void sp_solve(at_real S[4], at_real y[2], int n)
{
    (void)n;
    at_real det = S[0] * S[3] - S[1] * S[1], y0 = y[0];
    y[0] = (S[3] * y0 - S[1] * y[1]) / det;
    y[1] = (S[0] * y[1] - S[1] * y0) / det;
}
#endif

at_real at_start_posture_fit(const at_arm_settings *s, const at_real acc_f[3],
                             const at_real *acc_u, at_real gate_rad, at_real q[5],
                             at_real *tilt0_rad)
{
    unsigned iterations = AT_START_POSTURE_ITER;
    const at_real *lo = at_arm_limit_lo, *hi = at_arm_limit_hi;
    /* the measured up in each segment's frame, right-arm domain: R_mount·m, y mirrored for
     * a left arm (R_WS = M·R_W·M·R_mount and M·e_z = e_z) */
    at_real m[2][3], c[5], P[5];
    int ns = 1;
    at_m3_apply(m[0], s->mount_fs, acc_f);
#if AT_HAVE_TWO_SENSOR
    if (acc_u) {
        at_m3_apply(m[1], s->mount_us, acc_u);
        ns = 2;
    }
#else
    (void)acc_u;
#endif
    for (int k = 0; k < ns; k++) {
        at_v3_normalize(m[k]);
        if (s->side == AT_SIDE_LEFT)
            m[k][1] = -m[k][1];
    }
    for (int j = 0; j < 5; j++) {
        q[j] = c[j] = s->start_pose_rad[j];
        P[j] = SP_P[j];
    }
    at_real d[SP_NR];
    for (unsigned it = 0;; it++) {
        at_real Ru[9], Rf[9], u[3], T[SP_NR][5], a[5][3];
        at_arm_frames_pron(q, Ru, Rf);
        at_m3_apply(u, Rf, m[0]);
        sp_tilt(u, d);
        if (it == 0) {
            *tilt0_rad = at_sqrt(d[0] * d[0] + d[1] * d[1]);
            if (!(*tilt0_rad > gate_rad))
                iterations = 0u;
        }
        if (it >= iterations)
            break;
        /* the joints' world axes: C0·e_y, C0·Ry(f)·e_z, R_WU·e_x, R_WU·e_y, −R_WF·e_x */
        at_v3_set(a[0], AT_R(0.0), AT_R(-1.0), AT_R(0.0));
        at_v3_set(a[1], -at_cos(q[0]), AT_R(0.0), -at_sin(q[0]));
        at_m3_column(a[2], Ru, 0);
        at_m3_column(a[3], Ru, 1);
        at_m3_column(a[4], Rf, 0);
        at_v3_scale(a[4], a[4], AT_R(-1.0));
        int n = 2;
#if AT_HAVE_TWO_SENSOR
        if (ns == 2) {
            at_m3_apply(u, Ru, m[1]);
            sp_tilt(u, d + 2);
            n = 4;
        }
#endif
        /* y = δ + T·(q − c); S = T·P·Tᵀ + σ_m²·I (the upper arm's rows: joints 0-2) */
        at_real S[SP_NR * SP_NR], y[SP_NR];
        for (int i = 0; i < n; i++) {
            y[i] = d[i];
            for (int j = 0; j < 5; j++) {
                T[i][j] = i < 2 || j < 3 ? a[j][i & 1] : AT_R(0.0);
                y[i] += T[i][j] * (q[j] - c[j]);
            }
        }
        for (int i = 0; i < n; i++)
            for (int k = 0; k < n; k++) {
                at_real v = i == k ? SP_MOUNT_RAD * SP_MOUNT_RAD : AT_R(0.0);
                for (int j = 0; j < 5; j++)
                    v += T[i][j] * P[j] * T[k][j];
                S[i * n + k] = v;
            }
        sp_solve(S, y, n);
        /* q = c + P·Tᵀ·z; a joint beyond its limit is held at it from here on */
        for (int j = 0; j < 5; j++) {
            at_real v = c[j];
            for (int i = 0; i < n; i++)
                v += P[j] * T[i][j] * y[i];
            if (v < lo[j] || v > hi[j]) {
                v = c[j] = v < lo[j] ? lo[j] : hi[j];
                P[j] = AT_R(0.0);
            }
            q[j] = v;
        }
    }
    return at_sqrt(d[0] * d[0] + d[1] * d[1]);
}
