/* traj.h - smooth reference trajectories for the six axes.
 *
 * A move is a quintic per axis from the present reference position, velocity and
 * acceleration to the goal at rest, all axes sharing one duration chosen so that no axis
 * exceeds its speed or acceleration limit on a move from rest. Starting a new move from the
 * reference of the old one preempts it without a jump in position, velocity or acceleration.
 */
#ifndef MAGLEV_TRAJ_H
#define MAGLEV_TRAJ_H

#include "maglev/common.h"

struct traj_limits {
	double speed[AX_COUNT]; /* m/s or rad/s */
	double accel[AX_COUNT]; /* m/s^2 or rad/s^2 */
	double min_duration_s;
};

struct traj {
	double t0_s, duration_s;
	double c[AX_COUNT][6]; /* polynomial coefficients in (t - t0) */
	double goal[AX_COUNT];
};

/* Hold still at p. RT-safe. */
void traj_hold(struct traj *tr, double t_s, const double p[AX_COUNT]);

/* Start a move at t_s from (p, v, a) to goal. RT-safe. */
void traj_start(struct traj *tr, double t_s, const double p[AX_COUNT],
		const double v[AX_COUNT], const double a[AX_COUNT], const double goal[AX_COUNT],
		const struct traj_limits *lim);

/* Reference at t_s (clamped to the move's end). RT-safe. */
void traj_sample(const struct traj *tr, double t_s, double p[AX_COUNT], double v[AX_COUNT],
		 double a[AX_COUNT]);

bool traj_done(const struct traj *tr, double t_s);

#endif
