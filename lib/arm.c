/* The arm model (CONTRACT §1): forward and inverse kinematics, the two elbow solvers, and
 * the three ways of turning the fused sensor state into a pose:
 *   method 1 (kinematic): the dead-reckoned sensor and the fused orientation, exact
 *            rigid-body elbow; no feedback;
 *   method 2 (annealed):  the paper's pipeline: eq. (1) dead reckoning with feedback, the
 *            kinematic model, then LM seeding (eq. 7) and fast annealing of the energy of
 *            energy.h (eq. 6 + hinge + elbow limits + the dead-reckoned estimate); the
 *            dead-reckoned estimate and the velocity fed back come from the elbow filter
 *            (see "the elbow filter" below);
 *   method 3 (chain):     the elbow filter alone.
 * A left arm is tracked as the mirror image of a right arm (§1.6): inputs are mirrored
 * through the x–z plane on the way in and the results mirrored back on the way out. */
#include "arm.h"


#include "anneal.h"
#include "energy.h"
#include "seed.h"

/* Weights of the energy of method 2 (energy.h): the dead-reckoned wrist is a weak prior
 * next to the constraints, so the constraints hold to about 1 % of each step's offset; the
 * orientation is trusted a hundred times more than the dead-reckoned position. */
#define ARM_DR_WEIGHT AT_R(1e-2)
#define ARM_ROT_WEIGHT AT_R(1.0)
#define ARM_SEED_ITERS 3u
#define ARM_ANNEAL_PATIENCE 3u

/* The elbow filter (see ekf_step). Noise figures are for an MTx-class sensor at 100 Hz;
 * the priors were tuned on simulated 60-s trials of the five patterns (bench/accuracy.sh),
 * each value the middle of a range that measured alike.
 * θ̈ as white noise, (rad/s²)²·s: pattern 1 swings the elbow 110° at 0.4 Hz (θ̈ ≈ 6 rad/s²). */
#define EKF_Q_THETADD AT_R(30.0)
/* A little process noise on θ itself (rad²/s) keeps P from collapsing at rests. */
#define EKF_Q_THETA AT_R(1e-5)
/* Error of the dead-reckoned velocity as white acceleration noise, (m/s²)²·s: accelerometer
 * noise (0.002 m/s²/√Hz) plus what the bias states below do not capture. Measured: 5e-4
 * and above let the velocity follow the kinematic relation instead of constraining θ
 * (pattern 1 error 15 cm at 5e-4, 23 cm at 5e-3); 5e-6 to 5e-5 alike. */
#define EKF_Q_VEL AT_R(5e-5)
/* World-frame acceleration error b (accelerometer bias and the gravity leaked by a tilt
 * error: 0.02 m/s² and ~0.1 m/s² per 0.6°): initial σ (m/s²) and random walk ((m/s²)²/s). */
#define EKF_BIAS0_M_S2 AT_R(0.05)
#define EKF_Q_BIAS AT_R(1e-6)
/* Noise of the kinematic velocity ω×s: gyro white noise 0.1 °/s/√Hz over 50 Hz is
 * 0.012 rad/s per sample, times |s|; plus a floor for the model (m/s). */
#define EKF_GYR_NOISE_RAD_S AT_R(0.0125)
#define EKF_VEL_FLOOR_M_S AT_R(0.002)
/* Hinge prior: one of the two segments is nearly still about the flexion axis, the
 * forearm relative to the upper arm (θ̇ ≈ 0: patterns 2 and 3) or the upper arm (β =
 * ω_F·y − θ̇ ≈ 0: pattern 1), whichever the estimate is closer to; densities (rad/s)²·s.
 * Without it θ is unobservable to first order in pattern 3 (the elbow moves along y_F,
 * perpendicular to its circle, so θ changes only the speed, by cos δ). */
#define EKF_S_ELBOW_RATE AT_R(3e-4)
#define EKF_S_UPPER_RATE AT_R(1e-4)
/* ... but only where the data do not see θ: the prior's variance is multiplied by
 * 1 + I/I_ref, I the information rate |∂h/∂θ|² = |ω_U × e'|² ((m/s)² per rad², low-passed
 * over 0.5 s). A swinging upper arm (0.2 m/s per rad) makes it ~10× weaker. Measured
 * (60-s trials, three seed sets): reach and random 5.4-9.3 cm → 1.6-5.1 cm, the paper's
 * three patterns unchanged within ±0.3 cm; I_ref 0.002 favours reach, 0.01 the patterns. */
#define EKF_INFO_TAU_S AT_R(0.5)
#define EKF_INFO_REF AT_R(0.005)
/* Elbow ZUPT: the elbow is still while its low-passed acceleration a_e = a_s − b −
 * d(ω×r)/dt (τ = 0.2 s) stays below 0.25 m/s² (pattern 2/3 elbows: 0.4–0.6 m/s²; pattern
 * 1: < 0.1 m/s² plus the gravity a tilt error leaks) for 0.5 s; it is then held where the
 * stillness began with σ = 1 cm (per √s), until 0.3 s of motion end it. */
#define EKF_STILL_TAU_S AT_R(0.2)
#define EKF_STILL_M_S2 AT_R(0.25)
#define EKF_STILL_MIN_S AT_R(0.5)
#define EKF_MOVE_MIN_S AT_R(0.3)
#define EKF_PIN_M AT_R(0.01)
/* At a rest the velocity is zero to about 1 mm/s. */
#define EKF_REST_VEL_M_S AT_R(0.001)

static const at_real C0_M[9] = {AT_R(0.0),  AT_R(0.0),  AT_R(-1.0), AT_R(0.0), AT_R(-1.0),
                                AT_R(0.0),  AT_R(-1.0), AT_R(0.0),  AT_R(0.0)};

void at_arm_settings_default(at_arm_settings *s)
{
    if (!s)
        return;
    s->upper_arm_m = AT_R(0.26);
    s->forearm_m = AT_R(0.24);
    s->sensor_from_wrist_m = AT_R(0.01);
    s->upper_sensor_from_shoulder_m = AT_R(0.13);
    at_m3_identity(s->mount_fs);
    at_m3_identity(s->mount_us);
    for (int i = 0; i < 4; i++)
        s->start_pose_rad[i] = AT_R(0.0);
    s->side = AT_SIDE_RIGHT;
    s->method = AT_METHOD_ANNEALED;
    s->seeder = AT_SEEDER_BUILTIN;
    s->anneal_iterations = AT_ANNEAL_MAX_ITER;
    s->anneal_step_min_m = AT_R(0.0001);
    s->anneal_step_max_m = AT_R(0.001);
    s->rng_seed = 1u;
}

static int finite_n(const at_real *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

at_status at_arm_check(const at_arm_settings *s)
{
    if (!s)
        return AT_ERR_NULL;
    at_real scal[7] = {s->upper_arm_m, s->forearm_m, s->sensor_from_wrist_m,
                       s->upper_sensor_from_shoulder_m, s->anneal_step_min_m,
                       s->anneal_step_max_m, AT_R(0.0)};
    if (!finite_n(scal, 7) || !finite_n(s->mount_fs, 9) || !finite_n(s->mount_us, 9) ||
        !finite_n(s->start_pose_rad, 4))
        return AT_ERR_NOT_FINITE;
    if (!(s->upper_arm_m > AT_R(0.0)) || s->upper_arm_m > AT_R(1.0) ||
        !(s->forearm_m > AT_R(0.0)) || s->forearm_m > AT_R(1.0) ||
        s->sensor_from_wrist_m < AT_R(0.0) || s->sensor_from_wrist_m >= s->forearm_m ||
        !(s->upper_sensor_from_shoulder_m > AT_R(0.0)) ||
        s->upper_sensor_from_shoulder_m > AT_R(1.0))
        return AT_ERR_BAD_LENGTH;
    /* a mounting must be a proper rotation; the tolerance admits float round-off */
    if (!(at_m3_rotation_error(s->mount_fs) < AT_R(1e-3)) ||
        !(at_m3_rotation_error(s->mount_us) < AT_R(1e-3)))
        return AT_ERR_BAD_ROTATION;
    if ((s->side != AT_SIDE_RIGHT && s->side != AT_SIDE_LEFT) ||
        (s->method != AT_METHOD_KINEMATIC && s->method != AT_METHOD_ANNEALED &&
         s->method != AT_METHOD_CHAIN) ||
        (s->seeder != AT_SEEDER_BUILTIN && s->seeder != AT_SEEDER_NLOPT))
        return AT_ERR_BAD_ENUM;
    if (s->anneal_iterations == 0u || s->anneal_iterations > AT_ANNEAL_MAX_ITER)
        return AT_ERR_BAD_GAIN;
    if (!(s->anneal_step_min_m > AT_R(0.0)) || s->anneal_step_min_m > s->anneal_step_max_m ||
        s->anneal_step_max_m > AT_R(0.1))
        return AT_ERR_BAD_GAIN;
    const at_real *q = s->start_pose_rad;
    if (q[0] < AT_ARM_FLEX_MIN_RAD || q[0] > AT_ARM_FLEX_MAX_RAD || q[1] < AT_ARM_ABD_MIN_RAD ||
        q[1] > AT_ARM_ABD_MAX_RAD || q[2] < AT_ARM_ROT_MIN_RAD || q[2] > AT_ARM_ROT_MAX_RAD ||
        q[3] < AT_ARM_ELBOW_MIN_RAD || q[3] > AT_ARM_ELBOW_MAX_RAD)
        return AT_ERR_BAD_POSE;
#if !AT_HAVE_NLOPT
    if (s->seeder == AT_SEEDER_NLOPT)
        return AT_ERR_UNSUPPORTED;
#endif
    return AT_OK;
}

/* ------------------------------------------------------------------ kinematics */

void at_arm_c0(at_real C0[9])
{
    at_m3_copy(C0, C0_M);
}

void at_arm_frames(const at_real q[4], at_real R_wu[9], at_real R_wf[9])
{
    at_real Ry[9], Rz[9], Rx[9], t[9], t2[9];
    at_m3_ry(Ry, q[0]);
    at_m3_rz(Rz, q[1]);
    at_m3_rx(Rx, q[2]);
    at_m3_mul(t, C0_M, Ry);
    at_m3_mul(t2, t, Rz);
    at_m3_mul(R_wu, t2, Rx);
    at_m3_ry(Ry, q[3]);
    at_m3_mul(R_wf, R_wu, Ry);
}

void at_arm_positions(at_real L1, at_real L2, const at_real q[4], at_real elbow[3],
                      at_real wrist[3])
{
    at_real Ru[9], Rf[9], x[3];
    at_arm_frames(q, Ru, Rf);
    at_m3_column(x, Ru, 0);
    at_v3_scale(elbow, x, L1);
    at_m3_column(x, Rf, 0);
    for (int i = 0; i < 3; i++)
        wrist[i] = elbow[i] + L2 * x[i];
}

static at_real wrap_pi(at_real a)
{
    while (a > AT_PI)
        a -= AT_R(2.0) * AT_PI;
    while (a <= -AT_PI)
        a += AT_R(2.0) * AT_PI;
    return a;
}

int at_arm_shoulder_angles(const at_real R_wu[9], at_real rot_hint, at_real q3[3])
{
    /* A = C0ᵀ·R_WU = Ry(f)·Rz(a)·Rx(r) =
     *   [ cf·ca   −cf·sa·cr + sf·sr   cf·sa·sr + sf·cr ]
     *   [ sa       ca·cr              −ca·sr           ]
     *   [ −sf·ca   sf·sa·cr + cf·sr   −sf·sa·sr + cf·cr ] */
    at_real A[9];
    at_m3_mul_tn(A, C0_M, R_wu);
    at_real sa = A[3];
    at_real ca = at_sqrt(A[0] * A[0] + A[6] * A[6]);
#if AT_USE_FLOAT
    const at_real sing = AT_R(1e-4);
#else
    const at_real sing = AT_R(1e-9);
#endif
    q3[1] = at_atan2(sa, ca);
    if (ca > sing) {
        q3[0] = at_atan2(-A[6], A[0]);
        q3[2] = at_atan2(-A[5], A[4]);
        return 0;
    }
    /* |abd| = 90°: only flex + rot (abd = +90°) or flex − rot (abd = −90°) is defined:
     * keep the hinted rotation (the previous one) and give flex the rest */
    q3[2] = rot_hint;
    if (sa > AT_R(0.0))
        q3[0] = wrap_pi(at_atan2(A[7], A[8]) - rot_hint);
    else
        q3[0] = wrap_pi(at_atan2(-A[7], A[8]) + rot_hint);
    return 1;
}

void at_arm_angles_from(const at_real elbow[3], const at_real R_wf[9], at_real rot_hint,
                        at_real q[4])
{
    at_real ux[3], uy[3], uz[3], Ru[9], B[9];
    at_v3_copy(ux, elbow);
    if (at_v3_normalize(ux) < AT_EPS)
        at_m3_column(ux, R_wf, 0);
    at_m3_column(uy, R_wf, 1);
    at_v3_axpy(uy, -at_v3_dot(uy, ux), ux); /* the hinge: U and F share the flexion axis */
    if (at_v3_normalize(uy) < AT_EPS) {
        /* the upper arm along the flexion axis: no hinge frame; borrow the forearm's z */
        at_m3_column(uy, R_wf, 2);
        at_v3_cross(uz, uy, ux);
        at_v3_copy(uy, uz);
        at_v3_normalize(uy);
    }
    at_v3_cross(uz, ux, uy);
    at_m3_set_column(Ru, 0, ux);
    at_m3_set_column(Ru, 1, uy);
    at_m3_set_column(Ru, 2, uz);
    at_arm_shoulder_angles(Ru, rot_hint, q);
    at_m3_mul_tn(B, Ru, R_wf); /* ≈ Ry(elbow) */
    q[3] = at_atan2(B[2], B[0]);
}

void at_arm_elbow_exact(const at_real sensor[3], const at_real R_wf[9], at_real len,
                        at_real elbow[3])
{
    at_real x[3];
    at_m3_column(x, R_wf, 0);
    for (int i = 0; i < 3; i++)
        elbow[i] = sensor[i] - len * x[i];
}

/* E = C0·Rx(−90°): columns x = down, y = forward, z = to the right (the flexion axis) */
static const at_real E_M[9] = {AT_R(0.0),  AT_R(1.0), AT_R(0.0), AT_R(0.0), AT_R(0.0),
                               AT_R(-1.0), AT_R(-1.0), AT_R(0.0), AT_R(0.0)};

void at_arm_paper_euler(const at_real R_wf[9], at_real phi[3])
{
    at_real P[9], t[9], Q[9];
    at_m3_rx(P, AT_R(-90.0) * AT_DEG);
    at_m3_mul_tn(t, E_M, R_wf);
    at_m3_mul(Q, t, P);
    /* Q = Rz(φz)·Ry(φy)·Rx(φx) */
    at_real s = -Q[6];
    if (s > AT_R(1.0))
        s = AT_R(1.0);
    if (s < AT_R(-1.0))
        s = AT_R(-1.0);
    phi[1] = at_asin(s);
    phi[2] = at_atan2(Q[3], Q[0]);
    phi[0] = at_atan2(Q[7], Q[8]);
}

void at_arm_elbow_paper(const at_real sensor[3], const at_real phi[3], at_real len,
                        at_real elbow[3])
{
    at_real s2[3], e1[3];
    at_m3_apply_t(s2, E_M, sensor); /* sensor in E coordinates */
    at_real sx = at_sin(phi[0]), cx = at_cos(phi[0]);
    at_real sy = at_sin(phi[1]), cy = at_cos(phi[1]);
    at_real sz = at_sin(phi[2]), cz = at_cos(phi[2]);
    at_real L2 = len * len;
    if (at_fabs(cy) < AT_R(1e-6)) {
        e1[0] = s2[0]; /* eq. (2): φy = ±π/2 */
    } else {
        at_real num = cz * cz + sx * sx * sz * sz;
        at_real den = sx * sx * sz * sz + AT_R(1.0) / (cy * cy);
        at_real dx = len * at_sqrt(num / den);
        /* eq. (3) for −π/2 < φy < π/2, eq. (4) beyond (never reached with a ZYX pitch) */
        e1[0] = (phi[1] > -AT_PI / AT_R(2.0) && phi[1] < AT_PI / AT_R(2.0)) ? s2[0] - dx
                                                                           : s2[0] + dx;
    }
    at_real r = L2 - (s2[0] - e1[0]) * (s2[0] - e1[0]);
    e1[1] = s2[1] - at_sqrt(r > AT_R(0.0) ? r : AT_R(0.0)) * cx; /* eq. (5) */
    r = L2 - (s2[1] - e1[1]) * (s2[1] - e1[1]);
    e1[2] = s2[2] - at_sqrt(r > AT_R(0.0) ? r : AT_R(0.0)) * sy; /* eq. (5) */
    at_m3_apply(elbow, E_M, e1);
}

/* ------------------------------------------------------------------ mirror (§1.6) */

static void mirror_v(at_real v[3])
{
    v[1] = -v[1];
}

/* M·R·M with M = diag(1, −1, 1) */
static void mirror_m(at_real R[9])
{
    R[1] = -R[1];
    R[3] = -R[3];
    R[5] = -R[5];
    R[7] = -R[7];
}

void at_arm_start_sensor(const at_arm_settings *s, at_real R_ws[9], at_real pos_m[3])
{
    at_real Ru[9], Rf[9], x[3], e[3], w[3];
    at_arm_frames(s->start_pose_rad, Ru, Rf);
    at_arm_positions(s->upper_arm_m, s->forearm_m, s->start_pose_rad, e, w);
    at_m3_column(x, Rf, 0);
    for (int i = 0; i < 3; i++)
        pos_m[i] = w[i] - s->sensor_from_wrist_m * x[i];
    if (s->side == AT_SIDE_LEFT) {
        mirror_m(Rf);
        mirror_v(pos_m);
    }
    at_m3_mul(R_ws, Rf, s->mount_fs);
}

static void ekf_reset(at_arm *a, at_real theta);

/* ------------------------------------------------------------------ init */

at_status at_arm_init(at_arm *a, const at_arm_settings *s)
{
    if (!a || !s)
        return AT_ERR_NULL;
    at_status st = at_arm_check(s);
    if (st != AT_OK)
        return st;
    a->set = *s;
    a->rng = at_anneal_seed(s->rng_seed);
    a->nlopt = (void *)0;
    for (int i = 0; i < 4; i++)
        a->last_angles[i] = s->start_pose_rad[i];
    at_m3_identity(a->R_prev);
    a->have_prev = 0;
    ekf_reset(a, s->start_pose_rad[3]);
    if (s->method == AT_METHOD_ANNEALED && s->seeder == AT_SEEDER_NLOPT)
        return at_seed_create(s->seeder, &a->nlopt);
    return AT_OK;
}

void at_arm_free(at_arm *a)
{
    if (!a)
        return;
    at_seed_destroy(a->set.seeder, a->nlopt);
    a->nlopt = (void *)0;
}

/* ------------------------------------------------------------------ step */

/* Everything a method works on, in the right-arm domain. */
typedef struct arm_in {
    at_real R_wf[9];
    at_real x[3], y[3];
    at_real pos[3], vel[3], acc[3];
    at_real omega[3]; /* forearm angular velocity in W (see at_arm_step) */
} arm_in;

typedef struct arm_out {
    at_real R_wf[9]; /* possibly corrected forearm frame */
    at_real wrist[3], elbow[3], sensor[3];
    at_real vel[3];
    int feedback;    /* write sensor and vel back into the fusion */
    int at_limit;
    unsigned iterations;
    at_real energy;
} arm_out;

static at_real anneal_energy(const at_real *v, void *data)
{
    return at_energy_eval((const at_energy_params *)data, v, (at_real *)0);
}

static at_real elbow_limit_clamp(at_real th, int *hit)
{
    if (th < AT_ARM_ELBOW_MIN_RAD) {
        *hit = 1;
        return AT_ARM_ELBOW_MIN_RAD;
    }
    if (th > AT_ARM_ELBOW_MAX_RAD) {
        *hit = 1;
        return AT_ARM_ELBOW_MAX_RAD;
    }
    return th;
}

static void step_kinematic(const at_arm *a, const arm_in *in, arm_out *out)
{
    const at_arm_settings *s = &a->set;
    at_m3_copy(out->R_wf, in->R_wf);
    at_v3_copy(out->sensor, in->pos);
    for (int i = 0; i < 3; i++)
        out->wrist[i] = in->pos[i] + s->sensor_from_wrist_m * in->x[i];
    at_arm_elbow_exact(in->pos, in->R_wf, s->forearm_m - s->sensor_from_wrist_m, out->elbow);
    out->feedback = 0;
}

/* ------------------------------------------------------------------ the elbow filter
 *
 * With the forearm frame R = R_WF known from the fusion, the hinge leaves one unknown, the
 * elbow flexion θ (CONTRACT §1: R_WU = R_WF·Ry(−θ)):
 *   elbow   e(θ) = L1·R·n(θ),  n(θ) = (cos θ, 0, sin θ)   (forearm coordinates)
 *   sensor  s(θ) = e(θ) + ls·x_F,  ls = L2 − d_s
 *   velocity v_s = ω_F × s + θ̇·e'(θ),  e' = L1·R·n'(θ), n' = (−sin θ, 0, cos θ)
 * (ω_U = ω_F − θ̇·y_F, shoulder fixed). The filter's state is x = (θ, θ̇, v_s): v_s is the
 * dead-reckoned sensor velocity (the fusion's eq. (1) integrator, which this filter feeds
 * back), θ̇ a random walk, θ its integral. Each sample the kinematic relation above is a
 * 3-D pseudo-measurement 0 = v_s − ω_F×s(θ) − θ̇·e'(θ) with the gyroscope's noise.
 *
 * Why this and not a projection of the dead-reckoned position onto the constraints: such a
 * projection, with the velocity made chain-consistent at the projected point, is unstable
 * along the circle of possible elbows: an elbow estimated δ ahead on the circle receives the
 * true centripetal acceleration −ω²·e, whose tangential part ω²·L1·sin δ pushes it further
 * (δ̈ ≈ ω²·δ). Here the velocity is a state with its own memory; an error in θ shows up as
 * a mismatch between the integrated acceleration and ω_F × s(θ), which the filter turns into
 * a correction of θ (the centripetal and tangential accelerations of the elbow make θ
 * observable whenever the upper arm turns). Rests (the fusion's ZUPT) give v_s = 0. */

#define NX AT_ARM_NX

static void ekf_reset(at_arm *a, at_real theta)
{
    a->theta_rad = theta;
    a->theta_dot_rad_s = AT_R(0.0);
    at_v3_set(a->v_s, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    at_v3_set(a->acc_bias, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    at_v3_set(a->ae_lp, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    at_v3_set(a->wr_prev, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    a->still_s = AT_R(0.0);
    a->info_lp = AT_R(0.0);
    a->moving_s = AT_R(0.0);
    at_v3_set(a->pin_m, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    for (int i = 0; i < NX * NX; i++)
        a->P[i] = AT_R(0.0);
    a->P[0] = AT_R(1e-4);
    a->P[NX + 1] = AT_R(1e-4);
    for (int i = 2; i < 5; i++)
        a->P[i * NX + i] = AT_R(1e-6);
    for (int i = 5; i < NX; i++)
        a->P[i * NX + i] = EKF_BIAS0_M_S2 * EKF_BIAS0_M_S2;
}

/* One scalar measurement z = h(x) + noise (variance r), linearised as the row H, which has
 * nh ≤ 3 non-zero entries H[hi[k]] = hv[k]; nu is the innovation (already corrected for
 * earlier updates of this sample by the caller). Updates x and P (symmetric form; at these
 * sizes and with the process noise above P stays positive definite in float builds). */
static void ekf_scalar(at_real x[NX], at_real P[NX * NX], const int *hi, const at_real *hv,
                       int nh, at_real nu, at_real r)
{
    at_real PH[NX], S = r;
    for (int i = 0; i < NX; i++) {
        at_real t = AT_R(0.0);
        for (int k = 0; k < nh; k++)
            t += P[i * NX + hi[k]] * hv[k];
        PH[i] = t;
    }
    for (int k = 0; k < nh; k++)
        S += hv[k] * PH[hi[k]];
    if (!(S > AT_R(0.0)))
        return;
    at_real g = nu / S, is = AT_R(1.0) / S;
    for (int i = 0; i < NX; i++)
        x[i] += PH[i] * g;
    for (int i = 0; i < NX; i++) {
        at_real pi = PH[i] * is;
        for (int j = 0; j <= i; j++) {
            at_real v = P[i * NX + j] - pi * PH[j];
            P[i * NX + j] = P[j * NX + i] = v;
        }
    }
}

/* Elbow and its θ-derivative for the forearm frame R (columns x, z) at angle th. */
static void ekf_elbow(const arm_in *in, at_real L1, at_real th, at_real e[3], at_real ep[3])
{
    at_real c = at_cos(th), sn = at_sin(th), z[3];
    at_m3_column(z, in->R_wf, 2);
    for (int i = 0; i < 3; i++) {
        e[i] = L1 * (c * in->x[i] + sn * z[i]);
        ep[i] = L1 * (-sn * in->x[i] + c * z[i]);
    }
}

static void ekf_step(at_arm *a, const arm_in *in, int resting, at_real dt, arm_out *out)
{
    const at_arm_settings *s = &a->set;
    at_real L1 = s->upper_arm_m, ls = s->forearm_m - s->sensor_from_wrist_m;
    at_real *P = a->P;

    /* --- predict: θ += θ̇·dt; v_s is the fusion's integrator (eq. 1) since our feedback */
    a->theta_rad += a->theta_dot_rad_s * dt;
    for (int i = 0; i < 3; i++)
        a->v_s[i] = in->vel[i] - a->acc_bias[i] * dt;
    /* P = F·P·Fᵀ + Q with F = I + dt·(E_θ,θ̇ − E_v,b) */
    for (int j = 0; j < NX; j++) {
        P[0 * NX + j] += dt * P[1 * NX + j];
        for (int k = 0; k < 3; k++)
            P[(2 + k) * NX + j] -= dt * P[(5 + k) * NX + j];
    }
    for (int i = 0; i < NX; i++) {
        P[i * NX + 0] += dt * P[i * NX + 1];
        for (int k = 0; k < 3; k++)
            P[i * NX + 2 + k] -= dt * P[i * NX + 5 + k];
    }
    P[0] += EKF_Q_THETA * dt;
    P[NX + 1] += EKF_Q_THETADD * dt;
    for (int i = 2; i < 5; i++)
        P[i * NX + i] += EKF_Q_VEL * dt;
    for (int i = 5; i < NX; i++)
        P[i * NX + i] += EKF_Q_BIAS * dt;

    at_real x[NX] = {a->theta_rad, a->theta_dot_rad_s, a->v_s[0], a->v_s[1], a->v_s[2],
                     a->acc_bias[0], a->acc_bias[1], a->acc_bias[2]};
    at_real x0[NX];
    for (int i = 0; i < NX; i++)
        x0[i] = x[i];

    /* --- the kinematic velocity, linearised at the prediction */
    at_real e[3], ep[3], sp[3], ws[3], wep[3];
    ekf_elbow(in, L1, x[0], e, ep);
    for (int i = 0; i < 3; i++)
        sp[i] = e[i] + ls * in->x[i];
    at_v3_cross(ws, in->omega, sp);
    at_v3_cross(wep, in->omega, ep);
    {
        /* ∂h/∂θ = −ω_U × e' (ω_U = ω_F − θ̇·y): zero when the upper arm is still or turns
         * about e' (patterns 1 and 3), where only the priors hold θ */
        at_real h0v[3];
        for (int i = 0; i < 3; i++)
            h0v[i] = -wep[i] + x0[1] * e[i];
        at_real ki = dt / (EKF_INFO_TAU_S + dt);
        a->info_lp += ki * (at_v3_dot(h0v, h0v) - a->info_lp);
    }
    at_real sig = EKF_GYR_NOISE_RAD_S * at_v3_norm(sp) + EKF_VEL_FLOOR_M_S;
    at_real rv = sig * sig;
    for (int k = 0; k < 3; k++) {
        /* h_k = v_k − (ω×s)_k − θ̇·e'_k at x0; z = 0 */
        at_real h0 = x0[2 + k] - ws[k] - x0[1] * ep[k];
        /* ∂h/∂θ = −ω×e' + θ̇·e (n'' = −n), ∂h/∂θ̇ = −e', ∂h/∂v_k = 1 */
        int hi[3] = {0, 1, 2 + k};
        at_real hv[3] = {-wep[k] + x0[1] * e[k], -ep[k], AT_R(1.0)};
        /* innovation at the current x (earlier rows moved it), linearised about x0 */
        at_real hl = h0;
        for (int j = 0; j < 3; j++)
            hl += hv[j] * (x[hi[j]] - x0[hi[j]]);
        ekf_scalar(x, P, hi, hv, 3, -hl, rv);
    }
    {
        /* the hinge prior (see EKF_S_ELBOW_RATE) */
        static const int hi[1] = {1};
        static const at_real hv[1] = {AT_R(1.0)};
        at_real wy = at_v3_dot(in->omega, in->y);
        int elbow_still = at_fabs(x[1]) <= at_fabs(wy - x[1]);
        at_real target = elbow_still ? AT_R(0.0) : wy;
        at_real weak = AT_R(1.0) + a->info_lp / EKF_INFO_REF;
        ekf_scalar(x, P, hi, hv, 1, target - x[1],
                   (elbow_still ? EKF_S_ELBOW_RATE : EKF_S_UPPER_RATE) * weak / dt);
    }
    {
        /* the elbow ZUPT (see EKF_STILL_M_S2): pinned along the circle's tangent */
        at_real wr[3], r3[3];
        at_v3_scale(r3, in->x, ls);
        at_v3_cross(wr, in->omega, r3);
        at_real k = dt / (EKF_STILL_TAU_S + dt);
        for (int i = 0; i < 3; i++) {
            /* a_e = a_s − b − d(ω×r)/dt: the elbow's acceleration, no θ needed */
            at_real ae = in->acc[i] - x[5 + i] - (wr[i] - a->wr_prev[i]) / dt;
            a->ae_lp[i] += k * (ae - a->ae_lp[i]);
        }
        at_v3_copy(a->wr_prev, wr);
        at_real ec[3], epc[3];
        ekf_elbow(in, L1, x[0], ec, epc);
        if (at_v3_norm(a->ae_lp) < EKF_STILL_M_S2) {
            a->moving_s = AT_R(0.0);
            if (a->still_s < EKF_STILL_MIN_S) {
                a->still_s += dt;
                at_v3_copy(a->pin_m, ec);
            } else {
                static const int hi[1] = {0};
                at_real hv[1] = {L1}, d[3];
                at_v3_sub(d, a->pin_m, ec);
                ekf_scalar(x, P, hi, hv, 1, at_v3_dot(d, epc) / L1,
                           EKF_PIN_M * EKF_PIN_M / dt);
            }
        } else {
            a->moving_s += dt;
            if (a->moving_s >= EKF_MOVE_MIN_S)
                a->still_s = AT_R(0.0);
        }
    }
    if (resting) {
        for (int k = 0; k < 3; k++) {
            int hi[1] = {2 + k};
            static const at_real hv[1] = {AT_R(1.0)};
            ekf_scalar(x, P, hi, hv, 1, -x[2 + k], EKF_REST_VEL_M_S * EKF_REST_VEL_M_S);
        }
    }

    /* a variance cannot be negative; round-off (float builds) could make one so */
    for (int i = 0; i < NX; i++)
        if (!(P[i * NX + i] > AT_R(1e-12)))
            P[i * NX + i] = AT_R(1e-12);

    /* --- elbow limits: the state is clamped and the rate into the limit removed */
    int hit = 0;
    x[0] = elbow_limit_clamp(x[0], &hit);
    if ((x[0] <= AT_ARM_ELBOW_MIN_RAD && x[1] < AT_R(0.0)) ||
        (x[0] >= AT_ARM_ELBOW_MAX_RAD && x[1] > AT_R(0.0)))
        x[1] = AT_R(0.0);
    a->theta_rad = x[0];
    a->theta_dot_rad_s = x[1];
    at_v3_set(a->v_s, x[2], x[3], x[4]);
    at_v3_set(a->acc_bias, x[5], x[6], x[7]);

    ekf_elbow(in, L1, x[0], e, ep);
    for (int i = 0; i < 3; i++) {
        out->elbow[i] = e[i];
        out->sensor[i] = e[i] + ls * in->x[i];
        out->wrist[i] = out->sensor[i] + s->sensor_from_wrist_m * in->x[i];
    }
    at_v3_copy(out->vel, a->v_s);
    at_m3_copy(out->R_wf, in->R_wf);
    out->at_limit = hit;
    out->feedback = 1;
}

/* Method 2, the paper's pipeline: eq. (1) dead reckoning (the fusion's integrator, fed
 * back every sample), the kinematic model, and the correction of eqs. (6)-(7): LM seeding
 * then fast annealing of the constraint energy (energy.h) around the dead-reckoned wrist.
 * The elbow filter above provides the velocity that is fed back into the integrator (the
 * part that makes the loop stable, see there); the position fed back is the annealed one,
 * and the filter's θ is re-aligned to it. */
static void step_annealed(at_arm *a, const arm_in *in, int resting, at_real dt, arm_out *out)
{
    const at_arm_settings *s = &a->set;
    at_energy_params p;
    p.L1 = s->upper_arm_m;
    p.L2 = s->forearm_m;
    at_m3_copy(p.R0, in->R_wf);
    /* the dead-reckoned wrist: eq. (1) from the last corrected position */
    ekf_step(a, in, resting, dt, out);
    at_v3_copy(p.w_dr, out->wrist);
    p.w_dr_weight = ARM_DR_WEIGHT;
    p.rot_weight = ARM_ROT_WEIGHT;
    p.elbow_min_rad = AT_ARM_ELBOW_MIN_RAD;
    p.elbow_max_rad = AT_ARM_ELBOW_MAX_RAD;

    at_real v[6] = {p.w_dr[0], p.w_dr[1], p.w_dr[2], AT_R(0.0), AT_R(0.0), AT_R(0.0)};
    at_seed_result sr = at_seed_run(s->seeder, a->nlopt, &p, v, ARM_SEED_ITERS); /* eq. (7) */
    at_anneal_params ap;
    ap.max_iter = s->anneal_iterations;
    ap.step_min_m = s->anneal_step_min_m;
    ap.step_max_m = s->anneal_step_max_m;
    ap.t0 = s->anneal_step_min_m * s->anneal_step_min_m;
    ap.patience = ARM_ANNEAL_PATIENCE;
    at_real scale[6] = {AT_R(1.0), AT_R(1.0), AT_R(1.0), AT_R(1.0) / p.L2, AT_R(1.0) / p.L2,
                        AT_R(1.0) / p.L2};
    at_anneal_result ar = at_anneal_run(&ap, anneal_energy, &p, 6u, v, scale, sr.energy,
                                        &a->rng);
    out->iterations = sr.iterations + ar.iterations;
    out->energy = ar.energy;

    at_energy_frame(&p, v, out->R_wf);
    at_real x[3];
    at_m3_column(x, out->R_wf, 0);
    for (int i = 0; i < 3; i++) {
        out->wrist[i] = v[i];
        out->elbow[i] = v[i] - p.L2 * x[i];
        out->sensor[i] = v[i] - s->sensor_from_wrist_m * x[i];
    }
    at_real th = at_energy_elbow_angle(&p, v);
    int hit = 0;
    a->theta_rad = elbow_limit_clamp(th, &hit);
    out->at_limit = out->at_limit || th <= AT_ARM_ELBOW_MIN_RAD + AT_R(1e-3) ||
                    th >= AT_ARM_ELBOW_MAX_RAD - AT_R(1e-3);
    /* velocity: the filter's (out->vel from ekf_step) */
    out->feedback = 1;
}

static void step_chain(at_arm *a, const arm_in *in, int resting, at_real dt, arm_out *out)
{
    ekf_step(a, in, resting, dt, out);
}

void at_arm_step(at_arm *a, at_fusion *f, at_real dt, at_pose *pose)
{
    if (!a || !f || !pose)
        return;
    const at_arm_settings *s = &a->set;
    int left = s->side == AT_SIDE_LEFT;
    arm_in in;
    at_m3_mul_nt(in.R_wf, f->R_ws, s->mount_fs); /* R_WF = R_WS·R_FSᵀ */
    at_v3_copy(in.pos, f->pos_m);
    at_v3_copy(in.vel, f->vel_m_s);
    at_v3_copy(in.acc, f->acc_w);
    if (left) {
        mirror_m(in.R_wf);
        mirror_v(in.pos);
        mirror_v(in.vel);
        mirror_v(in.acc);
    }
    at_m3_column(in.x, in.R_wf, 0);
    at_m3_column(in.y, in.R_wf, 1);
    /* The forearm's angular velocity in W: the rate of R_WF as the fusion reports it, tilt
     * and heading corrections included, or positions from R and velocities from ω = v/s
     * part ways (the gyro's rate alone lowered the mean error slightly but failed the 120-s
     * drift test in 3 of 6 seed sets of bench/accuracy.sh, SEED_BASE=1..6, against none).
     * Less the Magnus step's higher-order terms (w_higher): they weight the last
     * three gyro samples (−1, 8, 5)/12, 25 % more noise variance than the trapezoid's, and
     * this filter differentiates ω×r once more; what they add to the orientation over a
     * trial is micro-radians. Measured on 6 seed sets, forearm pattern: 0.09–0.17 cm more
     * mean error with them in. A left arm is computed in the mirror image, where ω, a
     * pseudovector, is −M·ω. */
    at_v3_set(in.omega, AT_R(0.0), AT_R(0.0), AT_R(0.0));
    if (a->have_prev && dt > AT_R(0.0)) {
        at_real dR[9], hi_w[3];
        at_m3_mul_nt(dR, in.R_wf, a->R_prev);
        at_m3_to_rotvec(in.omega, dR);
        at_v3_scale(in.omega, in.omega, AT_R(1.0) / dt);
        at_m3_apply(hi_w, f->R_ws, f->w_higher);
        in.omega[0] -= left ? -hi_w[0] : hi_w[0];
        in.omega[1] -= hi_w[1];
        in.omega[2] -= left ? -hi_w[2] : hi_w[2];
    }
    at_m3_copy(a->R_prev, in.R_wf);
    a->have_prev = 1;

    arm_out out;
    out.iterations = 0u;
    out.energy = AT_R(0.0);
    out.at_limit = 0;
    out.feedback = 0;
    if (!f->initialised) {
        /* the initial rest: the start posture, and every estimator restarts from it */
        at_real Rf[9], Ru[9];
        at_arm_frames(s->start_pose_rad, Ru, Rf);
        at_m3_copy(out.R_wf, Rf);
        at_arm_positions(s->upper_arm_m, s->forearm_m, s->start_pose_rad, out.elbow,
                         out.wrist);
        at_real x[3];
        at_m3_column(x, Rf, 0);
        for (int i = 0; i < 3; i++)
            out.sensor[i] = out.wrist[i] - s->sensor_from_wrist_m * x[i];
        ekf_reset(a, s->start_pose_rad[3]);
        for (int i = 0; i < 4; i++)
            a->last_angles[i] = s->start_pose_rad[i];
    } else if (s->method == AT_METHOD_ANNEALED) {
        step_annealed(a, &in, f->at_rest, dt, &out);
    } else if (s->method == AT_METHOD_CHAIN) {
        step_chain(a, &in, f->at_rest, dt, &out);
    } else {
        step_kinematic(a, &in, &out);
    }

    at_real q[4];
    at_arm_angles_from(out.elbow, out.R_wf, a->last_angles[2], q);
    if (s->method == AT_METHOD_CHAIN && f->initialised)
        q[3] = a->theta_rad; /* the estimator's own θ, not a re-derived one */
    for (int i = 0; i < 4; i++)
        a->last_angles[i] = q[i];
    if (q[0] < AT_ARM_FLEX_MIN_RAD || q[0] > AT_ARM_FLEX_MAX_RAD || q[1] < AT_ARM_ABD_MIN_RAD ||
        q[1] > AT_ARM_ABD_MAX_RAD || q[2] < AT_ARM_ROT_MIN_RAD || q[2] > AT_ARM_ROT_MAX_RAD)
        out.at_limit = 1;

    if (left) {
        mirror_v(out.wrist);
        mirror_v(out.elbow);
        mirror_v(out.sensor);
        mirror_v(out.vel);
    }
    if (out.feedback) {
        at_v3_copy(f->pos_m, out.sensor);
        at_v3_copy(f->vel_m_s, out.vel);
    }
    at_v3_copy(pose->wrist_m, out.wrist);
    at_v3_copy(pose->elbow_m, out.elbow);
    at_v3_copy(pose->sensor_m, out.sensor);
    pose->sh_flex_rad = q[0];
    pose->sh_abd_rad = q[1];
    pose->sh_rot_rad = q[2];
    pose->elbow_flex_rad = q[3];
    pose->energy = out.energy;
    pose->anneal_iterations = out.iterations;
    if (out.at_limit)
        pose->flags |= AT_FLAG_JOINT_LIMIT;
}
