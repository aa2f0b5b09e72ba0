/* view.c - the coils as rviz shows them (see view.h). */
#include "maglev/app/view.h"

#include <math.h>

#include "maglev/linalg.h"

void view_coils(const struct bench *b, const struct maglev_snapshot *s,
		double force_scale_m_per_n, struct view_coil out[])
{
	const struct rig *rig = &b->cfg.rig;

	for (int j = 0; j < rig->n_coils; j++) {
		const struct rig_coil *c = &rig->coil[j];
		const struct rig_kind_params *kp = &rig->params.kind[c->kind];
		struct view_coil *v = &out[j];
		const double i = j < s->n_coils ? s->current_a[j] : 0.0;
		const double lim = b->model.lin.limit_a[j];
		const double frac = lim > 0 ? fmin(1.0, fabs(i) / lim) : 0.0;
		const double h = fmax(0.05, frac) * kp->coil_length_m;

		/* the rotation taking z onto the axis: about z x axis by their angle (the
		 * half-angle quaternion (z x a, 1 + z.a), normalised); straight down: half a
		 * turn about x */
		const double z[3] = {0, 0, 1};
		double cr[3];
		la_cross(z, c->axis, cr);
		const double cw = 1.0 + la_dot3(z, c->axis);
		double q[4] = {cr[0], cr[1], cr[2], cw};
		if (cw < 1e-9) {
			q[0] = 1;
			q[1] = q[2] = q[3] = 0;
		}
		const double qn = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
		for (int k = 0; k < 4; k++)
			v->quat_xyzw[k] = q[k] / qn;
		/* its base on the coil's top face */
		const double off = 0.5 * kp->coil_length_m + 0.5 * h;
		for (int k = 0; k < 3; k++)
			v->center_m[k] = c->pos_m[k] + off * c->axis[k];
		v->diameter_m = kp->coil_outer_d_m;
		v->height_m = h;
		const bool on = fabs(i) > 1e-6, pos = i > 0;
		v->rgba[0] = (float)(!on ? 0.5 : pos ? 0.3 + 0.7 * frac : 0.15);
		v->rgba[1] = (float)(on ? 0.15 : 0.5);
		v->rgba[2] = (float)(!on ? 0.5 : pos ? 0.15 : 0.3 + 0.7 * frac);
		v->rgba[3] = 0.8f;
		/* a 0.5 mm shaft and a 1 mm head: visible beside the magnets without hiding them */
		v->arrow_shaft_d_m = 0.0005;
		v->arrow_head_d_m = v->arrow_head_len_m = 0.001;
		v->arrow_rgba[0] = 0.9f; /* amber */
		v->arrow_rgba[1] = 0.8f;
		v->arrow_rgba[2] = 0.0f;
		v->arrow_rgba[3] = 1.0f;
		la_pose_apply(s->pose, c->magnet_pos_m, v->force_from_m);
		for (int k = 0; k < 3; k++)
			v->force_to_m[k] = v->force_from_m[k] +
					   force_scale_m_per_n * b->model.lin.B[AX_X + k][j] * i;
	}
}

void view_angular_velocity(const double q[AX_COUNT], const double v[AX_COUNT], double w[3])
{
	const double cf = cos(q[AX_PHI]), sf = sin(q[AX_PHI]);
	const double ct = cos(q[AX_THETA]), st = sin(q[AX_THETA]);
	const double dpsi = v[AX_PSI], dphi = v[AX_PHI], dtheta = v[AX_THETA];
	w[0] = ct * cf * dpsi - st * dphi;
	w[1] = st * cf * dpsi + ct * dphi;
	w[2] = -sf * dpsi + dtheta;
}
