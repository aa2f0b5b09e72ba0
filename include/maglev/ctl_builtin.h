/* ctl_builtin.h - the bench's own feedback law in hold, lift-off and landing, as the first
 * plug-in (ctl_plugin.h): a PID per axis on the decoupled model with the trajectory's
 * acceleration fed forward,
 *
 *   a = ref_a - kd (v - ref_v) - kp (q - ref) - ki int(q - ref)
 *   wrench = M a + D v - bias_wrench           (0 on a released axis)
 *
 * The controller (controller.c) steps it through the same ops every cycle, in its own
 * thread, with the same inputs a plug-in gets; it also runs beside any plug-in as the law
 * that takes over. Loaded as a plug-in itself (its ops, "builtin_pid"), it designs its
 * gains from the model's bandwidths (the triple pole: kp = 3 w^2, kd = 3 w, ki = w^3) and
 * starts bumpless from the bench's wrench.
 */
#ifndef MAGLEV_CTL_BUILTIN_H
#define MAGLEV_CTL_BUILTIN_H

#include "maglev/ctl_plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CTL_BUILTIN_NAME "builtin_pid"

struct ctl_builtin {
	double kp[AX_COUNT], kd[AX_COUNT], ki[AX_COUNT]; /* 1/s^2, 1/s, 1/s^3 */
	double int_limit[AX_COUNT];  /* |integral| at most (m s, rad s) */
	double integ[AX_COUNT];      /* the integral of the error */
	double inertia[AX_COUNT], damping[AX_COUNT]; /* the model's M and D */
};

const struct ctl_plugin_ops *ctl_builtin_ops(void);

/* The triple pole at bandwidth bw_hz on axis a, with the integral limited to an
 * acceleration of int_accel (m/s^2, rad/s^2). RT-safe (tuning). */
void ctl_builtin_set_axis(struct ctl_builtin *b, int a, double bw_hz, double int_accel);

#ifdef __cplusplus
}
#endif

#endif
