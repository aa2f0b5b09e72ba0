/* body.h - the platform as a rigid body in six degrees of freedom (issue 3).
 *
 * State: position of the platform origin (its centre of mass) in maglev_base, its
 * orientation as a unit quaternion (platform -> base), its velocity in maglev_base and its
 * angular velocity in platform axes. Newton for the translation, Euler's equations with the
 * full inertia tensor for the rotation, integrated with RK4 and the quaternion renormalised
 * after each step. The wrench comes from a callback (field model, pads, gravity, damping).
 * Everything is RT-safe.
 */
#ifndef MAGLEV_BODY_H
#define MAGLEV_BODY_H

#include "maglev/common.h"

struct body_state {
	double p_m[3];
	double q[4];        /* x, y, z, w */
	double v_m_s[3];    /* in maglev_base */
	double w_rad_s[3];  /* in platform axes */
};

struct body {
	double mass_kg;
	double I[3][3], I_inv[3][3]; /* platform axes, about the centre of mass */
};

/* Force (maglev_base, N) and torque about the centre of mass (maglev_base, N m) on the
 * body in state s. */
typedef void (*body_wrench_fn)(void *ctx, const struct body_state *s, double force_n[3],
			       double torque_n_m[3]);

/* Start-up only: inverts the inertia (symmetric positive definite). */
int body_init(struct body *b, double mass_kg, const double I[3][3]);

/* One RK4 step of dt_s. */
void body_step(const struct body *b, struct body_state *s, double dt_s, body_wrench_fn fn,
	       void *ctx);

/* Kinetic energy (J) and angular momentum in maglev_base (N m s). */
double body_kinetic_energy(const struct body *b, const struct body_state *s);
void body_angular_momentum(const struct body *b, const struct body_state *s, double L[3]);

/* The state as the paper's coordinates (X Y Z psi phi theta, R = Rz Ry Rx) and their rates
 * (position rates, and the world angular velocity, which equals the angle rates to first
 * order in the angles); and back (angular rates taken as the world angular velocity). */
void body_to_pose(const struct body_state *s, double pose[AX_COUNT], double rate[AX_COUNT]);
void body_from_pose(struct body_state *s, const double pose[AX_COUNT],
		    const double rate[AX_COUNT]);

/* Rotate a platform-frame vector into maglev_base. */
void body_rotate(const struct body_state *s, const double v_body[3], double v_world[3]);

#endif
