/* Vectors, 3x3 matrices (row-major at_real[9]) and unit quaternions (w, x, y, z).
 * Internal to the library; every function is pure and allocation-free. */
#ifndef AT_MATH3_H
#define AT_MATH3_H

#include <math.h>

#include "armtrack/at_common.h"

#if AT_USE_FLOAT
#define AT_R(x) ((float)(x))
#define at_sqrt sqrtf
/* sin/cos/tan of our own in float builds: see math3.c (libm's large-argument reduction is
 * 3 KB of a Cortex-M firmware) */
#define at_sin at_sinf
#define at_cos at_cosf
#define at_tan at_tanf
/* and atan2/asin/acos (newlib's pull 1.7 KB and errno's reentrancy block into RAM) */
#define at_atan2 at_atan2f
#define at_asin at_asinf
#define at_acos at_acosf
#define at_fabs fabsf
#define at_exp expf
#define at_log logf
#define AT_EPS 1e-6f
#else
#define AT_R(x) ((double)(x))
#define at_sqrt sqrt
#define at_sin sin
#define at_cos cos
#define at_tan tan
#define at_atan2 atan2
#define at_asin asin
#define at_acos acos
#define at_fabs fabs
#define at_exp exp
#define at_log log
#define AT_EPS 1e-12
#endif

#if AT_USE_FLOAT
float at_sinf(float x);
float at_cosf(float x);
float at_tanf(float x);
float at_atan2f(float y, float x);
float at_asinf(float x);
float at_acosf(float x);
#endif

#define AT_PI AT_R(3.14159265358979323846)
#define AT_DEG (AT_PI / AT_R(180.0))

/* vectors */
void at_v3_set(at_real v[3], at_real x, at_real y, at_real z);
void at_v3_copy(at_real out[3], const at_real a[3]);
void at_v3_add(at_real out[3], const at_real a[3], const at_real b[3]);
void at_v3_sub(at_real out[3], const at_real a[3], const at_real b[3]);
void at_v3_scale(at_real out[3], const at_real a[3], at_real s);
void at_v3_axpy(at_real y[3], at_real a, const at_real x[3]); /* y += a·x */
at_real at_v3_dot(const at_real a[3], const at_real b[3]);
void at_v3_cross(at_real out[3], const at_real a[3], const at_real b[3]);
at_real at_v3_norm(const at_real a[3]);
at_real at_v3_dist(const at_real a[3], const at_real b[3]);
/* Normalises in place; returns the old norm (leaves a zero vector alone). */
at_real at_v3_normalize(at_real a[3]);
int at_v3_finite(const at_real a[3]);

/* 3x3 matrices, row-major: m[3*r + c] */
void at_m3_identity(at_real m[9]);
/* out = a; inline: it sits on every sample's path, a call per copy cost more than the copy */
static inline void at_m3_copy(at_real out[9], const at_real a[9])
{
    for (int i = 0; i < 9; i++)
        out[i] = a[i];
}
void at_m3_mul(at_real out[9], const at_real a[9], const at_real b[9]);    /* a·b */
void at_m3_mul_tn(at_real out[9], const at_real a[9], const at_real b[9]); /* aᵀ·b */
void at_m3_mul_nt(at_real out[9], const at_real a[9], const at_real b[9]); /* a·bᵀ */
void at_m3_transpose(at_real out[9], const at_real a[9]);
void at_m3_apply(at_real out[3], const at_real m[9], const at_real v[3]);   /* m·v */
void at_m3_apply_t(at_real out[3], const at_real m[9], const at_real v[3]); /* mᵀ·v */
void at_m3_skew(at_real out[9], const at_real w[3]);                        /* S(w) = [w×] */
at_real at_m3_det(const at_real m[9]);
void at_m3_column(at_real out[3], const at_real m[9], int c);
void at_m3_set_column(at_real m[9], int c, const at_real v[3]);
/* Nearest rotation by symmetric re-orthonormalisation (error split between rows) followed by
 * one Gram–Schmidt pass; returns max |RᵀR − I| before the fix. */
at_real at_m3_orthonormalize(at_real m[9]);
/* max |mᵀm − I| and |det − 1|: how far m is from a rotation. */
at_real at_m3_rotation_error(const at_real m[9]);
/* Elementary right-handed rotations about x, y, z by angle a (radians). */
void at_m3_rx(at_real out[9], at_real a);
void at_m3_ry(at_real out[9], at_real a);
void at_m3_rz(at_real out[9], at_real a);
/* Rotation by the rotation vector r (axis · angle), Rodrigues' formula. */
void at_m3_from_rotvec(at_real out[9], const at_real r[3]);
/* Rotation vector of a rotation (inverse of the above), angle in [0, π]. */
void at_m3_to_rotvec(at_real r[3], const at_real m[9]);

/* quaternions, w first, Hamilton convention: q ⊗ p; rotation v' = q v q* */
void at_q_identity(at_real q[4]);
void at_q_mul(at_real out[4], const at_real a[4], const at_real b[4]);
void at_q_conj(at_real out[4], const at_real q[4]);
at_real at_q_normalize(at_real q[4]);
void at_q_to_m3(at_real m[9], const at_real q[4]);
void at_q_from_m3(at_real q[4], const at_real m[9]); /* result has w >= 0 */
void at_q_from_rotvec(at_real q[4], const at_real r[3]);
void at_q_rotate(at_real out[3], const at_real q[4], const at_real v[3]);

#endif
