/* view.h - what rviz shows of the coils, from a snapshot: each coil as a cylinder on its
 * top face whose height and colour tell its current (red positive, blue negative, grey
 * off; the height from 5 % to 100 % of the coil's length with |i| / limit), and the force
 * it exerts on its magnet as an arrow from the magnet (the controller's model: B_j i_j,
 * scaled). The node only copies these into visualization_msgs markers. */
#ifndef MAGLEV_APP_VIEW_H
#define MAGLEV_APP_VIEW_H

#include "maglev/app/bench.h"

#ifdef __cplusplus
extern "C" {
#endif

struct view_coil {
	double center_m[3];        /* the cylinder's centre, base frame */
	double quat_xyzw[4];       /* its z axis along the coil's axis */
	double diameter_m, height_m;
	float rgba[4];             /* its colour, a little transparent (the magnet shows through) */
	double force_from_m[3];    /* the arrow: from the magnet (at the estimated pose) */
	double force_to_m[3];      /* to the magnet + force x force_scale_m_per_n */
	double arrow_shaft_d_m, arrow_head_d_m, arrow_head_len_m; /* sized for mm-scale magnets */
	float arrow_rgba[4];       /* one colour for every arrow: the force, not the current */
};

/* The coils of b at snapshot s; out holds b->cfg.rig.n_coils. */
void view_coils(const struct bench *b, const struct maglev_snapshot *s,
		double force_scale_m_per_n, struct view_coil out[]);

/* The platform's angular velocity in the base frame (REP 103: what a Twist's angular part
 * is), rad/s, from its pose q and the rates v of its angles (common.h: R = Rz(theta)
 * Ry(phi) Rx(psi), so omega = z theta' + Rz y phi' + Rz Ry x psi'). */
void view_angular_velocity(const double q[AX_COUNT], const double v[AX_COUNT], double w[3]);

#ifdef __cplusplus
}
#endif

#endif
