/* The start posture from the initial rest's gravity (see start_posture.c). */
#ifndef AT_START_POSTURE_H
#define AT_START_POSTURE_H

#include "arm.h"

/* Gauss-Newton iterations: in the sagittal plane the problem is linear and one settles it;
 * tests/test_start_posture.c's 55° mismatch out of that plane needs 2. Assumed, with
 * margin. */
#define AT_START_POSTURE_ITER 16u

/* The start posture nearest to the configured one (s->start_pose_rad) that explains the
 * mean specific force of the initial rest in the forearm sensor's frame (acc_f) and, with
 * two sensors, in the upper-arm sensor's (acc_u; NULL for one sensor); both in any unit.
 * Only when the configured posture's gravity is more than gate_rad from the forearm
 * sensor's: then q (flex, abd, rot, elbow, pron; inside their ranges) is that posture after
 * AT_START_POSTURE_ITER Gauss-Newton iterations, else the configured one. Returns the
 * angle (rad) between the forearm sensor's measured gravity and the one q predicts (what
 * is left to the mounting), and in *tilt0_rad the one the configured posture predicts.
 * Bounded cost, no heap. */
at_real at_start_posture_fit(const at_arm_settings *s, const at_real acc_f[3],
                             const at_real *acc_u, at_real gate_rad, at_real q[5],
                             at_real *tilt0_rad);

#endif
