/* Small fixed-size linear algebra shared by every module (see math3.h). */
#include "math3.h"

#include <string.h>

void at_v3_set(at_real v[3], at_real x, at_real y, at_real z)
{
    v[0] = x;
    v[1] = y;
    v[2] = z;
}

void at_v3_copy(at_real out[3], const at_real a[3])
{
    out[0] = a[0];
    out[1] = a[1];
    out[2] = a[2];
}

void at_v3_add(at_real out[3], const at_real a[3], const at_real b[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = a[i] + b[i];
}

void at_v3_sub(at_real out[3], const at_real a[3], const at_real b[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = a[i] - b[i];
}

void at_v3_scale(at_real out[3], const at_real a[3], at_real s)
{
    for (int i = 0; i < 3; i++)
        out[i] = a[i] * s;
}

void at_v3_axpy(at_real y[3], at_real a, const at_real x[3])
{
    for (int i = 0; i < 3; i++)
        y[i] += a * x[i];
}

at_real at_v3_dot(const at_real a[3], const at_real b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void at_v3_cross(at_real out[3], const at_real a[3], const at_real b[3])
{
    at_real x = a[1] * b[2] - a[2] * b[1];
    at_real y = a[2] * b[0] - a[0] * b[2];
    at_real z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

at_real at_v3_norm(const at_real a[3])
{
    return at_sqrt(at_v3_dot(a, a));
}

at_real at_v3_dist(const at_real a[3], const at_real b[3])
{
    at_real d[3];
    at_v3_sub(d, a, b);
    return at_v3_norm(d);
}

at_real at_v3_normalize(at_real a[3])
{
    at_real n = at_v3_norm(a);
    if (n > AT_R(0.0))
        at_v3_scale(a, a, AT_R(1.0) / n);
    return n;
}

int at_v3_finite(const at_real a[3])
{
    return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]);
}

void at_m3_identity(at_real m[9])
{
    for (int i = 0; i < 9; i++)
        m[i] = (i % 4 == 0) ? AT_R(1.0) : AT_R(0.0);
}

void at_m3_mul(at_real out[9], const at_real a[9], const at_real b[9])
{
    at_real r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(out, r, sizeof r); /* r is local: out may alias a or b */
}

void at_m3_mul_tn(at_real out[9], const at_real a[9], const at_real b[9])
{
    at_real r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
    memcpy(out, r, sizeof r); /* r is local: out may alias a or b */
}

void at_m3_mul_nt(at_real out[9], const at_real a[9], const at_real b[9])
{
    at_real r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] +
                           a[3 * i + 2] * b[3 * j + 2];
    memcpy(out, r, sizeof r); /* r is local: out may alias a or b */
}

void at_m3_transpose(at_real out[9], const at_real a[9])
{
    at_real r[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * j + i];
    memcpy(out, r, sizeof r); /* r is local: out may alias a or b */
}

void at_m3_apply(at_real out[3], const at_real m[9], const at_real v[3])
{
    at_real r[3];
    for (int i = 0; i < 3; i++)
        r[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
    at_v3_copy(out, r);
}

void at_m3_apply_t(at_real out[3], const at_real m[9], const at_real v[3])
{
    at_real r[3];
    for (int i = 0; i < 3; i++)
        r[i] = m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2];
    at_v3_copy(out, r);
}

void at_m3_skew(at_real out[9], const at_real w[3])
{
    out[0] = AT_R(0.0);
    out[1] = -w[2];
    out[2] = w[1];
    out[3] = w[2];
    out[4] = AT_R(0.0);
    out[5] = -w[0];
    out[6] = -w[1];
    out[7] = w[0];
    out[8] = AT_R(0.0);
}

at_real at_m3_det(const at_real m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

void at_m3_column(at_real out[3], const at_real m[9], int c)
{
    at_v3_set(out, m[c], m[3 + c], m[6 + c]);
}

void at_m3_set_column(at_real m[9], int c, const at_real v[3])
{
    m[c] = v[0];
    m[3 + c] = v[1];
    m[6 + c] = v[2];
}

at_real at_m3_rotation_error(const at_real m[9])
{
    at_real p[9], worst = AT_R(0.0);
    at_m3_mul_tn(p, m, m);
    for (int i = 0; i < 9; i++) {
        at_real e = at_fabs(p[i] - ((i % 4 == 0) ? AT_R(1.0) : AT_R(0.0)));
        if (e > worst || !isfinite(e))
            worst = e;
    }
    at_real d = at_fabs(at_m3_det(m) - AT_R(1.0));
    return (d > worst || !isfinite(d)) ? d : worst;
}

at_real at_m3_orthonormalize(at_real m[9])
{
    /* Rows x, y: split their mutual error equally (the classic DCM renormalisation), make
     * z = x × y, then rescale each row. Cheap, and exact to first order. */
    at_real before = at_m3_rotation_error(m);
    at_real x[3] = {m[0], m[1], m[2]}, y[3] = {m[3], m[4], m[5]}, z[3];
    at_real err = at_v3_dot(x, y) * AT_R(0.5);
    at_real xn[3], yn[3];
    for (int i = 0; i < 3; i++) {
        xn[i] = x[i] - err * y[i];
        yn[i] = y[i] - err * x[i];
    }
    at_v3_normalize(xn);
    /* one Gram–Schmidt pass keeps the result orthonormal to rounding error */
    at_v3_axpy(yn, -at_v3_dot(xn, yn), xn);
    at_v3_normalize(yn);
    at_v3_cross(z, xn, yn);
    for (int i = 0; i < 3; i++) {
        m[i] = xn[i];
        m[3 + i] = yn[i];
        m[6 + i] = z[i];
    }
    return before;
}

void at_m3_rx(at_real out[9], at_real a)
{
    at_real c = at_cos(a), s = at_sin(a);
    at_m3_identity(out);
    out[4] = c;
    out[5] = -s;
    out[7] = s;
    out[8] = c;
}

void at_m3_ry(at_real out[9], at_real a)
{
    at_real c = at_cos(a), s = at_sin(a);
    at_m3_identity(out);
    out[0] = c;
    out[2] = s;
    out[6] = -s;
    out[8] = c;
}

void at_m3_rz(at_real out[9], at_real a)
{
    at_real c = at_cos(a), s = at_sin(a);
    at_m3_identity(out);
    out[0] = c;
    out[1] = -s;
    out[3] = s;
    out[4] = c;
}

void at_m3_from_rotvec(at_real out[9], const at_real r[3])
{
    at_real q[4];
    at_q_from_rotvec(q, r);
    at_q_to_m3(out, q);
}

void at_m3_to_rotvec(at_real r[3], const at_real m[9])
{
    at_real q[4];
    at_q_from_m3(q, m);
    at_real s = at_sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (s < AT_EPS) {
        /* small angle: r ≈ 2·vec(q) */
        at_v3_set(r, AT_R(2.0) * q[1], AT_R(2.0) * q[2], AT_R(2.0) * q[3]);
        return;
    }
    at_real angle = AT_R(2.0) * at_atan2(s, q[0]);
    at_v3_set(r, q[1] / s * angle, q[2] / s * angle, q[3] / s * angle);
}

void at_q_identity(at_real q[4])
{
    q[0] = AT_R(1.0);
    q[1] = q[2] = q[3] = AT_R(0.0);
}

void at_q_mul(at_real out[4], const at_real a[4], const at_real b[4])
{
    at_real w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    at_real x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    at_real y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    at_real z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
}

void at_q_conj(at_real out[4], const at_real q[4])
{
    out[0] = q[0];
    out[1] = -q[1];
    out[2] = -q[2];
    out[3] = -q[3];
}

at_real at_q_normalize(at_real q[4])
{
    at_real n = at_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > AT_R(0.0))
        for (int i = 0; i < 4; i++)
            q[i] /= n;
    return n;
}

void at_q_to_m3(at_real m[9], const at_real q[4])
{
    at_real w = q[0], x = q[1], y = q[2], z = q[3];
    m[0] = AT_R(1.0) - AT_R(2.0) * (y * y + z * z);
    m[1] = AT_R(2.0) * (x * y - w * z);
    m[2] = AT_R(2.0) * (x * z + w * y);
    m[3] = AT_R(2.0) * (x * y + w * z);
    m[4] = AT_R(1.0) - AT_R(2.0) * (x * x + z * z);
    m[5] = AT_R(2.0) * (y * z - w * x);
    m[6] = AT_R(2.0) * (x * z - w * y);
    m[7] = AT_R(2.0) * (y * z + w * x);
    m[8] = AT_R(1.0) - AT_R(2.0) * (x * x + y * y);
}

void at_q_from_m3(at_real q[4], const at_real m[9])
{
    /* Shepperd's method: pick the largest of w, x, y, z to divide by. */
    at_real tr = m[0] + m[4] + m[8];
    if (tr > m[0] && tr > m[4] && tr > m[8]) {
        at_real s = at_sqrt(AT_R(1.0) + tr) * AT_R(2.0);
        q[0] = AT_R(0.25) * s;
        q[1] = (m[7] - m[5]) / s;
        q[2] = (m[2] - m[6]) / s;
        q[3] = (m[3] - m[1]) / s;
    } else if (m[0] > m[4] && m[0] > m[8]) {
        at_real s = at_sqrt(AT_R(1.0) + m[0] - m[4] - m[8]) * AT_R(2.0);
        q[0] = (m[7] - m[5]) / s;
        q[1] = AT_R(0.25) * s;
        q[2] = (m[1] + m[3]) / s;
        q[3] = (m[2] + m[6]) / s;
    } else if (m[4] > m[8]) {
        at_real s = at_sqrt(AT_R(1.0) + m[4] - m[0] - m[8]) * AT_R(2.0);
        q[0] = (m[2] - m[6]) / s;
        q[1] = (m[1] + m[3]) / s;
        q[2] = AT_R(0.25) * s;
        q[3] = (m[5] + m[7]) / s;
    } else {
        at_real s = at_sqrt(AT_R(1.0) + m[8] - m[0] - m[4]) * AT_R(2.0);
        q[0] = (m[3] - m[1]) / s;
        q[1] = (m[2] + m[6]) / s;
        q[2] = (m[5] + m[7]) / s;
        q[3] = AT_R(0.25) * s;
    }
    if (q[0] < AT_R(0.0))
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
    at_q_normalize(q);
}

void at_q_from_rotvec(at_real q[4], const at_real r[3])
{
    at_real angle = at_v3_norm(r);
    at_real half = AT_R(0.5) * angle;
    /* sin(θ/2)/θ by its series below 1e-4 rad, where the division loses precision */
    at_real k = (angle < AT_R(1e-4)) ? AT_R(0.5) - angle * angle / AT_R(48.0)
                                     : at_sin(half) / angle;
    q[0] = at_cos(half);
    q[1] = r[0] * k;
    q[2] = r[1] * k;
    q[3] = r[2] * k;
}

void at_q_rotate(at_real out[3], const at_real q[4], const at_real v[3])
{
    at_real m[9];
    at_q_to_m3(m, q);
    at_m3_apply(out, m, v);
}

#if AT_USE_FLOAT
/* sin, cos and tan in float without libm. newlib's sinf/cosf/tanf reduce any argument
 * exactly (Payne–Hanek: __kernel_rem_pio2f and a 2/π table, ~3 KB of flash on a Cortex-M4);
 * the library's arguments are angles of a few radians at most (a step's rotation, a
 * heading, joint angles, the annealer's Cauchy draw inside ±π/2). So: Cody–Waite reduction
 * x = k·π/2 + r with π/2 split in three floats (k·P1 and k·P2 exact for |k| < 4096, i.e.
 * |x| < 6400 rad), then Taylor polynomials on |r| ≤ π/4, truncated where the next term is
 * below 3e-9 (sin: r¹¹/11!, cos: r¹²/12!), far under float's 6e-8. Larger arguments are
 * first brought into range through 2π·floor(x/2π), losing accuracy as float must. Measured
 * against double sin/cos in test_math3: within 8.8e-8 absolute over |x| ≤ 100. */
#define AT_PIO2_1 1.5703125f             /* π/2, first 8 bits */
#define AT_PIO2_2 4.838705062866211e-4f  /* next 12 bits */
#define AT_PIO2_3 -4.371138828673793e-8f /* the rest */

static float reduce_pio2(float x, int *quadrant)
{
    if (!(fabsf(x) < 6000.0f)) {
        if (!isfinite(x)) {
            *quadrant = 0;
            return x - x; /* NaN */
        }
        x -= 6.28318530717958648f * floorf(x * 0.159154943091895336f);
    }
    float kf = x * 0.636619772367581343f;
    int k = (int)(kf < 0.0f ? kf - 0.5f : kf + 0.5f);
    kf = (float)k;
    *quadrant = k & 3;
    return ((x - kf * AT_PIO2_1) - kf * AT_PIO2_2) - kf * AT_PIO2_3;
}

static float sin_poly(float r)
{
    float r2 = r * r;
    return r + r * r2 * (-1.0f / 6.0f +
                         r2 * (1.0f / 120.0f + r2 * (-1.0f / 5040.0f + r2 * (1.0f / 362880.0f))));
}

static float cos_poly(float r)
{
    /* 1 − (r²/2 − tail): the small terms are summed before the one rounding against 1 */
    float r2 = r * r;
    float tail = r2 * r2 * (1.0f / 24.0f + r2 * (-1.0f / 720.0f +
                                                  r2 * (1.0f / 40320.0f - r2 * (1.0f / 3628800.0f))));
    return 1.0f - (0.5f * r2 - tail);
}

float at_sinf(float x)
{
    int q;
    float r = reduce_pio2(x, &q);
    switch (q) {
    case 0: return sin_poly(r);
    case 1: return cos_poly(r);
    case 2: return -sin_poly(r);
    default: return -cos_poly(r);
    }
}

float at_cosf(float x)
{
    int q;
    float r = reduce_pio2(x, &q);
    switch (q) {
    case 0: return cos_poly(r);
    case 1: return -sin_poly(r);
    case 2: return -cos_poly(r);
    default: return sin_poly(r);
    }
}

float at_tanf(float x)
{
    int q;
    float r = reduce_pio2(x, &q);
    float s = sin_poly(r), c = cos_poly(r);
    return (q & 1) ? -c / s : s / c;
}
/* atan(t) for 0 ≤ t ≤ 1: above tan(π/8), atan t = π/4 + atan((t − 1)/(t + 1)) brings the
 * argument to |u| ≤ tan(π/8) = 0.4142; there the Taylor series u − u³/3 + u⁵/5 − …,
 * truncated where the next term (u¹⁹/19 ≤ 2.8e-9) is below 3e-9 as for sin/cos above. */
static float atan_01(float t)
{
    float off = 0.0f;
    if (t > 0.41421356f) {
        t = (t - 1.0f) / (t + 1.0f);
        off = 0.785398163397448310f;
    }
    float z = t * t;
    float p = 1.0f / 17.0f;
    p = -1.0f / 15.0f + z * p;
    p = 1.0f / 13.0f + z * p;
    p = -1.0f / 11.0f + z * p;
    p = 1.0f / 9.0f + z * p;
    p = -1.0f / 7.0f + z * p;
    p = 1.0f / 5.0f + z * p;
    p = -1.0f / 3.0f + z * p;
    return off + (t + t * z * p);
}

/* atan2 with C99's quadrants and signed zeros: the smaller of |x|, |y| over the larger
 * through atan_01, then reflected (π/2 − a, π − a, the sign of y). Measured against double
 * atan2 in test_math3. */
float at_atan2f(float y, float x)
{
    if (isnan(x) || isnan(y))
        return x + y;
    float ax = fabsf(x), ay = fabsf(y);
    if (isinf(ax) && isinf(ay))
        ax = ay = 1.0f; /* the diagonal: ±π/4, ±3π/4 */
    float a;
    if (ay <= ax)
        a = ax > 0.0f ? atan_01(ay / ax) : 0.0f;
    else
        a = 1.57079632679489662f - atan_01(ax / ay);
    if (signbit(x))
        a = 3.14159265358979324f - a;
    return signbit(y) ? -a : a;
}

/* asin and acos through atan2 of the sine and cosine; (1 − x)(1 + x) rather than 1 − x²
 * keeps the relative accuracy near |x| = 1. Beyond [−1, 1]: NaN, as libm's. */
float at_asinf(float x)
{
    if (!(fabsf(x) <= 1.0f))
        return (x - x) / (x - x);
    return at_atan2f(x, sqrtf((1.0f - x) * (1.0f + x)));
}

float at_acosf(float x)
{
    if (!(fabsf(x) <= 1.0f))
        return (x - x) / (x - x);
    return at_atan2f(sqrtf((1.0f - x) * (1.0f + x)), x);
}
#endif
