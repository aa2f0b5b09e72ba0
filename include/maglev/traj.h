/* traj.h - smooth reference trajectories for the six axes.
 *
 * A move is a rest-to-rest quintic per axis to the goal, all axes sharing one duration
 * chosen so that no axis exceeds its speed, acceleration or jerk limit (a quintic's peaks
 * are 1.875 d/T, 5.7735 d/T^2 and 60 d/T^3). A move started while the
 * reference is moving (a preemption) first brakes it to rest with a quintic that starts
 * from the present position, velocity and acceleration, so there is no jump in any of them
 * and the reference never runs past the old goal.
 */
#ifndef MAGLEV_TRAJ_H
#define MAGLEV_TRAJ_H

#include "maglev/common.h"

struct traj_limits {
	double speed[AX_COUNT]; /* m/s or rad/s */
	double accel[AX_COUNT]; /* m/s^2 or rad/s^2 */
	double jerk[AX_COUNT];  /* m/s^3 or rad/s^3 */
	double min_duration_s;
};

struct traj_segment {
	double duration_s;
	double c[AX_COUNT][6]; /* polynomial coefficients in time since the segment's start */
};

/* A move: an optional braking segment (when it preempted a moving reference), then a
 * rest-to-rest quintic to the goal. */
struct traj {
	double t0_s, brake_s, duration_s;
	struct traj_segment brake, move;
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
