/* traj.h - smooth reference trajectories for the six axes, inside a box and within speed,
 * acceleration and jerk limits from any state and at any preemption.
 *
 * A plan is a brake, then a move:
 * - The brake takes each axis from the state it has when the plan starts (p, v, a) to rest
 *   as quickly as the limits allow: the jerk-limited stop (jerk -J until the acceleration
 *   reaches -A or the point from which +J brings velocity and acceleration to zero
 *   together; then -A; then +J), at most three phases of constant jerk, each axis on its
 *   own. From rest there is no brake.
 * - The move is a rest-to-rest quintic per axis from where the brake stopped to the goal,
 *   all axes sharing one duration chosen so that none exceeds its speed, acceleration or
 *   jerk limit (a quintic's peaks are 15/8 d/T, 10/sqrt(3) d/T^2 and 60 d/T^3). It never
 *   leaves the segment between its ends.
 *
 * The invariant (docs/control.md has the proof sketch): a state on any plan is admissible:
 * within the box, |v| <= V, |a| <= A, and its brake keeps |v| <= V and stays within
 * the box, moving one way only. Both kinds of segment keep it, so every preemption, in any
 * state and any number of times, brakes within the limits and inside the box, and the
 * reference never leaves the box. A state from outside (an axis re-engaged after a release)
 * that is not admissible is made so first (traj_start's normalised count), by the
 * smallest change to its speed and acceleration.
 */
#ifndef MAGLEV_TRAJ_H
#define MAGLEV_TRAJ_H

#include "maglev/common.h"

struct traj_limits {
	double speed[AX_COUNT]; /* m/s or rad/s */
	double accel[AX_COUNT]; /* m/s^2 or rad/s^2 */
	double jerk[AX_COUNT];  /* m/s^3 or rad/s^3 */
	double pos_min[AX_COUNT], pos_max[AX_COUNT]; /* the box, m or rad */
	double min_duration_s;  /* of a move (not of a brake) */
};

/* One axis's brake: up to three phases of constant jerk. */
struct traj_brake {
	int n_phases;
	double t_end_s[3];          /* each phase's end, since the plan's start */
	double p[3], v[3], a[3], j[3]; /* each phase's start state and jerk */
	double stop;                /* where it rests */
};

struct traj_segment {
	double duration_s;
	double c[AX_COUNT][6]; /* polynomial coefficients in time since the segment's start */
};

struct traj {
	double t0_s, brake_s, duration_s;
	struct traj_brake brake[AX_COUNT];
	struct traj_segment move;
	double goal[AX_COUNT];
	struct traj_limits lim;       /* the move's limits */
	struct traj_limits brake_lim; /* the brake's: the larger of the old plan's and lim */
	uint32_t normalised;     /* plans whose start state was not admissible (see above) */
};

/* Hold still at p. RT-safe. */
void traj_hold(struct traj *tr, double t_s, const double p[AX_COUNT]);

/* Start a plan at t_s from (p, v, a) to goal (clamped into lim's box): brake, then move.
 * The brake uses the larger of the old plan's and lim's speed, acceleration and jerk
 * limits (a state of the old plan is admissible under its own), the move lim's. RT-safe. */
void traj_start(struct traj *tr, double t_s, const double p[AX_COUNT],
		const double v[AX_COUNT], const double a[AX_COUNT], const double goal[AX_COUNT],
		const struct traj_limits *lim);

/* Reference at t_s (clamped to the plan's end). RT-safe. */
void traj_sample(const struct traj *tr, double t_s, double p[AX_COUNT], double v[AX_COUNT],
		 double a[AX_COUNT]);

bool traj_done(const struct traj *tr, double t_s);

/* The jerk-limited stop of one axis from (p, v, a) with limits A, J: its phases into *b
 * (times from 0). Assumes |a| <= A. RT-safe. */
void traj_brake_plan(struct traj_brake *b, double p, double v, double a, double A, double J);

/* The lowest and highest position and the largest |v| over a brake. RT-safe. */
void traj_brake_extent(const struct traj_brake *b, double *lo, double *hi, double *vmax);

#endif
