/* rig.c - builds and checks the rig description from URDF frames and parameters. */
#include "maglev/rig.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/linalg.h"

static const char *const kind_names[RIG_KIND_COUNT] = {"centering", "stabilizing",
						       "levitating"};

const char *rig_kind_name(enum rig_coil_kind kind)
{
	return (kind >= 0 && kind < RIG_KIND_COUNT) ? kind_names[kind] : "unknown";
}

#define fail(err, errlen, ...) maglev_errf(err, errlen, MAGLEV_EINVAL, __VA_ARGS__)

static bool finite3(const double v[3])
{
	return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static bool frame_is_finite(const struct rig_frame *f)
{
	if (!finite3(f->pos_m))
		return false;
	for (int i = 0; i < 3; i++)
		if (!finite3(f->R[i]))
			return false;
	return true;
}

static void frame_z_axis(const struct rig_frame *f, double axis[3])
{
	for (int i = 0; i < 3; i++)
		axis[i] = f->R[i][2];
}

/* "coil_levitating_G" -> kind, id. Returns false when the name does not parse. */
static bool parse_kind_id(const char *name, const char *prefix, enum rig_coil_kind *kind,
			  const char **id)
{
	size_t pl = strlen(prefix);

	if (strncmp(name, prefix, pl) != 0)
		return false;
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		size_t kl = strlen(kind_names[k]);
		if (strncmp(name + pl, kind_names[k], kl) == 0 && name[pl + kl] == '_' &&
		    name[pl + kl + 1] != '\0') {
			*kind = (enum rig_coil_kind)k;
			*id = name + pl + kl + 1;
			return true;
		}
	}
	return false;
}

static const struct rig_frame *find_frame(const struct rig_frame *frames, int n,
					  const char *name)
{
	for (int i = 0; i < n; i++)
		if (strcmp(frames[i].name, name) == 0)
			return &frames[i];
	return NULL;
}

/* Parse "gap_sensor_7" style names; returns the number or -1. */
static int parse_index(const char *name, const char *prefix)
{
	size_t pl = strlen(prefix);
	char *end;
	long v;

	if (strncmp(name, prefix, pl) != 0 || name[pl] == '\0')
		return -1;
	v = strtol(name + pl, &end, 10);
	if (*end != '\0' || v < 0 || v > 9999)
		return -1;
	return (int)v;
}

static int check_params(const struct rig_params *p, char *err, size_t errlen)
{
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct rig_kind_params *kp = &p->kind[k];
		const char *n = kind_names[k];
		if (!(kp->current_limit_a > 0.0) || !isfinite(kp->current_limit_a))
			return fail(err, errlen, "rig/%s/current_limit_a must be > 0", n);
		if (!(kp->coil_inner_d_m < kp->coil_outer_d_m))
			return fail(err, errlen, "rig/%s: coil_inner_d_m must be below coil_outer_d_m",
				    n);
		if (!isfinite(kp->bias_current_a) ||
		    fabs(kp->bias_current_a) > kp->current_limit_a)
			return fail(err, errlen,
				    "rig/%s/bias_current_a must be finite and within the limit", n);
		if (!isfinite(kp->paper_k_axial_n_per_m) || !isfinite(kp->paper_k_radial_n_per_m) ||
		    !isfinite(kp->paper_k_force_n_per_a) || kp->paper_k_force_n_per_a <= 0.0)
			return fail(err, errlen, "rig/%s/paper_* constants must be finite, force > 0",
				    n);
	}
	if (!(p->damping_trans_n_s_per_m >= 0.0) || !(p->damping_rot_n_m_s >= 0.0) ||
	    !isfinite(p->damping_trans_n_s_per_m) || !isfinite(p->damping_rot_n_m_s))
		return fail(err, errlen, "rig/damping_* must be finite and >= 0");
	if (!(p->gravity_m_s2 >= 0.0) || !isfinite(p->gravity_m_s2))
		return fail(err, errlen, "rig/gravity_m_s2 must be finite and >= 0");
	if (!(p->sensor_range_min_m >= 0.0) || !(p->sensor_range_max_m > p->sensor_range_min_m) ||
	    !isfinite(p->sensor_range_max_m))
		return fail(err, errlen, "rig/sensor/range_* must satisfy 0 <= min < max");
	if (!(p->sensor_noise_m >= 0.0) || !isfinite(p->sensor_noise_m))
		return fail(err, errlen, "rig/sensor/noise_m must be finite and >= 0");
	if (!(p->amp_supply_v > 0.0) || !isfinite(p->amp_supply_v) ||
	    !(p->amp_rise_time_s > 0.0) || !isfinite(p->amp_rise_time_s))
		return fail(err, errlen,
			    "rig/amplifier/supply_v and rise_time_s must be finite and > 0");
	if (!isfinite(p->winding.start_c) || !(p->winding.start_c < p->winding.insulation_max_c))
		return fail(err, errlen, "rig/winding/start_c: %g C must be below insulation_max_c "
			    "(%g C): a coil that hot must cool before a start", p->winding.start_c,
			    p->winding.insulation_max_c);
	if (p->operating_point != RIG_OP_LEAST_DISSIPATION &&
	    p->operating_point != RIG_OP_CONFIGURED)
		return fail(err, errlen, "rig/operating_point: %d is not one (least_dissipation, "
			    "configured)", p->operating_point);
	if (!(p->pad_stiffness_n_per_m > 0.0) || !(p->pad_damping_n_s_per_m >= 0.0) ||
	    !(p->pad_friction >= 0.0) || !isfinite(p->pad_stiffness_n_per_m) ||
	    !isfinite(p->pad_damping_n_s_per_m) || !isfinite(p->pad_friction))
		return fail(err, errlen, "rig/pads/* must be finite, stiffness > 0");
	return 0;
}

/* Each kind's winding (winding.h): it must fit its window, and the amplifiers' supply must
 * drive the current limit through it hot (at the insulation class) with room for L di/dt. */
static int derive_windings(struct rig *rig, char *err, size_t errlen)
{
	const struct rig_params *p = &rig->params;
	char why[320];
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct rig_kind_params *kp = &p->kind[k];
		struct winding *w = &rig->winding[k];
		if (winding_of_wire(kp->turns, kp->coil_inner_d_m, kp->coil_outer_d_m,
				    kp->coil_length_m, kp->wire_d_m, &p->winding, w, why,
				    sizeof(why)))
			return strncmp(why, "rig/", 4) == 0
				       ? fail(err, errlen, "%s", why)
				       : fail(err, errlen, "rig/%s/%s", kind_names[k], why);
		const double r_hot = winding_resistance_ohm(w, p->winding.insulation_max_c);
		const double v_r = r_hot * kp->current_limit_a;
		const double v_l = w->inductance_h * kp->current_limit_a / p->amp_rise_time_s;
		if (!(v_r + v_l <= p->amp_supply_v))
			return fail(err, errlen,
				    "rig/amplifier/supply_v: %.3g V cannot drive the %s coils to their "
				    "%.3g A limit: %.3g V through the winding hot (%.2f ohm at %.0f C) "
				    "and %.3g V for L di/dt (%.2f mH, 0 to the limit in %.3g ms) need "
				    "%.3g V",
				    p->amp_supply_v, kind_names[k], kp->current_limit_a, v_r, r_hot,
				    p->winding.insulation_max_c, v_l, 1e3 * w->inductance_h,
				    1e3 * p->amp_rise_time_s, v_r + v_l);
	}
	return 0;
}

static int check_body(const struct rig_body *b, char *err, size_t errlen)
{
	double I[9];
	double x[3], one[3] = {1.0, 1.0, 1.0};

	if (!(b->mass_kg > 0.0) || !isfinite(b->mass_kg))
		return fail(err, errlen, "maglev_platform: mass must be finite and > 0");
	if (!finite3(b->com_m))
		return fail(err, errlen, "maglev_platform: centre of mass is not finite");
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			I[i * 3 + j] = b->inertia_kg_m2[i][j];
			if (!isfinite(I[i * 3 + j]))
				return fail(err, errlen, "maglev_platform: inertia is not finite");
		}
	if (la_solve_spd(3, I, one, x) != 0)
		return fail(err, errlen, "maglev_platform: inertia is not positive definite");
	/* The paper's model takes the platform frame as principal axes through the centre of
	 * mass; a URDF that says otherwise would be silently misread, so it is refused. */
	double tr = I[0] + I[4] + I[8];
	if (fabs(I[1]) + fabs(I[2]) + fabs(I[5]) > 1e-9 * tr)
		return fail(err, errlen,
			    "maglev_platform: products of inertia must be zero (principal axes "
			    "along the platform frame)");
	if (la_norm3(b->com_m) > 1e-9)
		return fail(err, errlen,
			    "maglev_platform: the centre of mass must be the link origin");
	return 0;
}

static int add_coil(struct rig *rig, const struct rig_frame *f, const struct rig_frame *frames,
		    int n_frames, char *err, size_t errlen)
{
	enum rig_coil_kind kind;
	const char *id;
	char mname[MAGLEV_NAME_LEN + 16];
	const struct rig_frame *m;
	struct rig_coil *c;

	if (!parse_kind_id(f->name, "coil_", &kind, &id))
		return fail(err, errlen, "%s: coil names must be coil_<kind>_<id>", f->name);
	if (f->parent != RIG_ON_BASE)
		return fail(err, errlen, "%s: coils must be fixed to maglev_base", f->name);
	if (rig->n_coils >= MAGLEV_MAX_COILS)
		return fail(err, errlen, "too many coils (at most %d)", MAGLEV_MAX_COILS);
	snprintf(mname, sizeof(mname), "magnet_%s_%s", kind_names[kind], id);
	m = find_frame(frames, n_frames, mname);
	if (!m)
		return fail(err, errlen, "%s: no paired magnet %s", f->name, mname);
	if (m->parent != RIG_ON_PLATFORM)
		return fail(err, errlen, "%s: magnets must be fixed to maglev_platform", mname);
	if (!frame_is_finite(m))
		return fail(err, errlen, "%s: pose is not finite", mname);
	c = &rig->coil[rig->n_coils++];
	snprintf(c->name, sizeof(c->name), "%s", f->name);
	c->kind = kind;
	memcpy(c->pos_m, f->pos_m, sizeof(c->pos_m));
	frame_z_axis(f, c->axis);
	memcpy(c->magnet_pos_m, m->pos_m, sizeof(c->magnet_pos_m));
	frame_z_axis(m, c->magnet_axis);
	if (fabs(la_norm3(c->axis) - 1.0) > 1e-6 || fabs(la_norm3(c->magnet_axis) - 1.0) > 1e-6)
		return fail(err, errlen, "%s: axis is not a unit vector", f->name);
	return 0;
}

static int add_sensor(struct rig *rig, const struct rig_frame *f, int idx,
		      const struct rig_frame *frames, int n_frames, char *err, size_t errlen)
{
	char tname[MAGLEV_NAME_LEN + 16];
	const struct rig_frame *t;
	struct rig_sensor *s;
	double zero[AX_COUNT] = {0};

	if (f->parent != RIG_ON_BASE)
		return fail(err, errlen, "%s: gap sensors must be fixed to maglev_base", f->name);
	if (rig->n_sensors >= MAGLEV_MAX_SENSORS)
		return fail(err, errlen, "too many gap sensors (at most %d)", MAGLEV_MAX_SENSORS);
	snprintf(tname, sizeof(tname), "gap_target_%d", idx);
	t = find_frame(frames, n_frames, tname);
	if (!t)
		return fail(err, errlen, "%s: no target %s", f->name, tname);
	if (t->parent != RIG_ON_PLATFORM)
		return fail(err, errlen, "%s: gap targets must be fixed to maglev_platform", tname);
	if (!frame_is_finite(t))
		return fail(err, errlen, "%s: pose is not finite", tname);
	s = &rig->sensor[rig->n_sensors++];
	snprintf(s->name, sizeof(s->name), "%s", f->name);
	memcpy(s->pos_m, f->pos_m, sizeof(s->pos_m));
	frame_z_axis(f, s->axis);
	memcpy(s->target_m, t->pos_m, sizeof(s->target_m));
	frame_z_axis(t, s->target_normal);
	if (fabs(la_norm3(s->axis) - 1.0) > 1e-6 || fabs(la_norm3(s->target_normal) - 1.0) > 1e-6)
		return fail(err, errlen, "%s: measuring axis is not a unit vector", f->name);
	if (la_dot3(s->axis, s->target_normal) > -0.5)
		return fail(err, errlen, "%s: target %s does not face the sensor", f->name, tname);
	s->nominal_gap_m = rig_sensor_gap_m(s, zero);
	if (!(s->nominal_gap_m > rig->params.sensor_range_min_m) ||
	    !(s->nominal_gap_m < rig->params.sensor_range_max_m))
		return fail(err, errlen, "%s: nominal gap %.6g m is outside the sensor range",
			    f->name, s->nominal_gap_m);
	return 0;
}

static int add_pad(struct rig *rig, const struct rig_frame *f, int idx,
		   const struct rig_frame *frames, int n_frames, char *err, size_t errlen)
{
	char fname[MAGLEV_NAME_LEN + 16];
	const struct rig_frame *foot;
	struct rig_pad *p;

	if (f->parent != RIG_ON_BASE)
		return fail(err, errlen, "%s: landing pads must be fixed to maglev_base", f->name);
	if (rig->n_pads >= MAGLEV_MAX_PADS)
		return fail(err, errlen, "too many landing pads (at most %d)", MAGLEV_MAX_PADS);
	snprintf(fname, sizeof(fname), "landing_foot_%d", idx);
	foot = find_frame(frames, n_frames, fname);
	if (!foot || foot->parent != RIG_ON_PLATFORM || !frame_is_finite(foot))
		return fail(err, errlen, "%s: needs a finite %s on maglev_platform", f->name, fname);
	p = &rig->pad[rig->n_pads++];
	memcpy(p->pad_m, f->pos_m, sizeof(p->pad_m));
	memcpy(p->foot_m, foot->pos_m, sizeof(p->foot_m));
	if (!(p->foot_m[2] > p->pad_m[2]))
		return fail(err, errlen, "%s: the foot must sit above the pad at the nominal pose",
			    f->name);
	return 0;
}

/* The six axes must be observable: the sensors' Jacobian at the nominal pose has rank 6. */
static int check_observable(const struct rig *rig, char *err, size_t errlen)
{
	double H[MAGLEV_MAX_SENSORS * AX_COUNT];
	double N[AX_COUNT * AX_COUNT], b[AX_COUNT] = {1, 1, 1, 1, 1, 1}, x[AX_COUNT];

	if (rig->n_sensors < AX_COUNT)
		return fail(err, errlen, "%d gap sensors: at least %d are needed", rig->n_sensors,
			    AX_COUNT);
	for (int s = 0; s < rig->n_sensors; s++) {
		double zero[AX_COUNT] = {0};
		rig_sensor_jacobian(&rig->sensor[s], zero, &H[s * AX_COUNT]);
	}
	/* Gram matrix of the unit-normalised columns: its inverse stays moderate only if no
	 * combination of axes leaves every gap unchanged. */
	for (int a = 0; a < AX_COUNT; a++) {
		double n2 = 0.0;
		for (int s = 0; s < rig->n_sensors; s++)
			n2 += H[s * AX_COUNT + a] * H[s * AX_COUNT + a];
		if (!(n2 > 0.0))
			return fail(err, errlen, "no gap sensor sees axis %s", maglev_axis_name(a));
		for (int s = 0; s < rig->n_sensors; s++)
			H[s * AX_COUNT + a] /= sqrt(n2);
	}
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = 0; j < AX_COUNT; j++) {
			double sum = 0.0;
			for (int s = 0; s < rig->n_sensors; s++)
				sum += H[s * AX_COUNT + i] * H[s * AX_COUNT + j];
			N[i * AX_COUNT + j] = sum;
		}
	if (la_solve_spd(AX_COUNT, N, b, x) != 0 || !(la_norm3(x) + la_norm3(x + 3) < 1e6))
		return fail(err, errlen, "the gap sensors do not determine all six axes");
	return 0;
}

int rig_build(struct rig *rig, const struct rig_frame *frames, int n_frames,
	      const struct rig_body *body, const struct rig_params *params, char *err,
	      size_t errlen)
{
	int rc;

	memset(rig, 0, sizeof(*rig));
	if (!frames || n_frames < 0 || !body || !params)
		return fail(err, errlen, "rig_build: missing input");
	rc = check_params(params, err, errlen);
	if (rc)
		goto out_clear;
	rc = check_body(body, err, errlen);
	if (rc)
		goto out_clear;
	rig->params = *params;
	rig->body = *body;
	rc = derive_windings(rig, err, errlen);
	if (rc)
		goto out_clear;

	for (int i = 0; i < n_frames && rc == 0; i++) {
		const struct rig_frame *f = &frames[i];
		int idx;

		if (strncmp(f->name, "coil_", 5) != 0 && strncmp(f->name, "gap_sensor_", 11) != 0 &&
		    strncmp(f->name, "landing_pad_", 12) != 0)
			continue;
		if (!frame_is_finite(f)) {
			rc = fail(err, errlen, "%s: pose is not finite", f->name);
			break;
		}
		if (strncmp(f->name, "coil_", 5) == 0) {
			rc = add_coil(rig, f, frames, n_frames, err, errlen);
		} else if ((idx = parse_index(f->name, "gap_sensor_")) >= 0) {
			rc = add_sensor(rig, f, idx, frames, n_frames, err, errlen);
		} else if ((idx = parse_index(f->name, "landing_pad_")) >= 0) {
			rc = add_pad(rig, f, idx, frames, n_frames, err, errlen);
		} else {
			rc = fail(err, errlen, "%s: cannot parse the part's number", f->name);
		}
	}
	if (rc)
		goto out_clear;
	/* every magnet must have a coil */
	for (int i = 0; i < n_frames; i++) {
		enum rig_coil_kind kind;
		const char *id;
		bool found = false;
		if (!parse_kind_id(frames[i].name, "magnet_", &kind, &id))
			continue;
		for (int c = 0; c < rig->n_coils; c++)
			if (strcmp(rig->coil[c].name + 5, frames[i].name + 7) == 0)
				found = true;
		if (!found) {
			rc = fail(err, errlen, "%s: no paired coil", frames[i].name);
			goto out_clear;
		}
	}
	if (rig->n_coils < AX_COUNT) {
		rc = fail(err, errlen, "%d coils: at least %d are needed", rig->n_coils, AX_COUNT);
		goto out_clear;
	}
	if (rig->n_pads < 3) {
		rc = fail(err, errlen, "%d landing pads: at least 3 are needed", rig->n_pads);
		goto out_clear;
	}
	rc = check_observable(rig, err, errlen);
	if (rc)
		goto out_clear;
	return 0;

out_clear:
	memset(rig, 0, sizeof(*rig));
	return rc;
}

double rig_sensor_gap_m(const struct rig_sensor *s, const double pose[AX_COUNT])
{
	double R[3][3];

	la_pose_rotation(pose, R);
	return rig_sensor_gap_rot_m(s, pose, R);
}

double rig_sensor_gap_rot_m(const struct rig_sensor *s, const double pose[AX_COUNT],
			    const double R[3][3])
{
	double t_w[3], n_w[3], d[3];
	double denom;

	for (int i = 0; i < 3; i++) {
		t_w[i] = pose[i] + R[i][0] * s->target_m[0] + R[i][1] * s->target_m[1] +
			 R[i][2] * s->target_m[2];
		n_w[i] = R[i][0] * s->target_normal[0] + R[i][1] * s->target_normal[1] +
			 R[i][2] * s->target_normal[2];
	}
	for (int i = 0; i < 3; i++)
		d[i] = t_w[i] - s->pos_m[i];
	/* beam p + g * axis meets the plane (x - t_w) . n_w = 0 */
	denom = la_dot3(s->axis, n_w);
	if (fabs(denom) < 1e-9)
		return NAN;
	return la_dot3(d, n_w) / denom;
}

void rig_angle_axes(const double pose[AX_COUNT], double w[3][3])
{
	const double cf = cos(pose[AX_PHI]), sf = sin(pose[AX_PHI]);
	const double ct = cos(pose[AX_THETA]), st = sin(pose[AX_THETA]);
	/* psi turns about Rz Ry x, phi about Rz y, theta about z */
	w[0][0] = ct * cf, w[0][1] = st * cf, w[0][2] = -sf;
	w[1][0] = -st, w[1][1] = ct, w[1][2] = 0.0;
	w[2][0] = 0.0, w[2][1] = 0.0, w[2][2] = 1.0;
}

static void cross3(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

double rig_sensor_gap_jac(const struct rig_sensor *s, const double pose[AX_COUNT],
			  const double R[3][3], const double w[3][3], double row[AX_COUNT])
{
	double r[3], n[3], d[3];

	for (int i = 0; i < 3; i++) {
		r[i] = R[i][0] * s->target_m[0] + R[i][1] * s->target_m[1] +
		       R[i][2] * s->target_m[2];
		n[i] = R[i][0] * s->target_normal[0] + R[i][1] * s->target_normal[1] +
		       R[i][2] * s->target_normal[2];
		d[i] = pose[i] + r[i] - s->pos_m[i];
	}
	/* g = (d . n) / (a . n): the beam p + g a meets the plane (x - t) . n = 0 */
	const double num = la_dot3(d, n), den = la_dot3(s->axis, n);
	if (fabs(den) < 1e-9) {
		for (int a = 0; a < AX_COUNT; a++)
			row[a] = NAN;
		return NAN;
	}
	const double g = num / den;
	for (int i = 0; i < 3; i++) /* a translation moves d alone */
		row[i] = n[i] / den;
	for (int k = 0; k < 3; k++) { /* an angle turns r and n about w[k] */
		double dr[3], dn[3];
		cross3(w[k], r, dr);
		cross3(w[k], n, dn);
		const double dnum = la_dot3(dr, n) + la_dot3(d, dn);
		row[3 + k] = (dnum - g * la_dot3(s->axis, dn)) / den;
	}
	return g;
}

void rig_sensor_jacobian(const struct rig_sensor *s, const double pose[AX_COUNT],
			 double row[AX_COUNT])
{
	const double h = 1e-7; /* m or rad: ~1e-9 relative error for 1e-3 gaps */
	double g0 = rig_sensor_gap_m(s, pose);

	for (int a = 0; a < AX_COUNT; a++) {
		double p[AX_COUNT];
		memcpy(p, pose, sizeof(p));
		p[a] += h;
		row[a] = (rig_sensor_gap_m(s, p) - g0) / h;
	}
}

static const char *const op_names[] = {"least_dissipation", "configured", NULL};

/* ---- the configuration table (params.h): every key once, with its default (NAN: must
 * be given), range and unit; the files under config/ and docs/user-guide.md follow it */
#define REQ NAN
#define RIG(key, field, min, max, unit) \
	PARAM_ENTRY("rig/" key, struct rig_params, field, REQ, min, max, unit)
#define KIND(k, name)                                                                      \
	RIG(name "/turns", kind[k].turns, 1, 1e6, "turns"),                                \
	RIG(name "/coil_outer_d_m", kind[k].coil_outer_d_m, 1e-4, 1, "m"),                 \
	RIG(name "/coil_inner_d_m", kind[k].coil_inner_d_m, 0, 1, "m"),                    \
	RIG(name "/coil_length_m", kind[k].coil_length_m, 1e-4, 1, "m"),                   \
	PARAM_ENTRY("rig/" name "/wire_d_m", struct rig_params, kind[k].wire_d_m, 0, 0, 0.01, \
		    "m (0: the wire that fills the window)"),                              \
	RIG(name "/magnet_d_m", kind[k].magnet_d_m, 1e-4, 1, "m"),                         \
	RIG(name "/magnet_length_m", kind[k].magnet_length_m, 1e-4, 1, "m"),               \
	RIG(name "/current_limit_a", kind[k].current_limit_a, 1e-3, 100, "A"),             \
	RIG(name "/bias_current_a", kind[k].bias_current_a, -1, 100,                       \
	    "A (-1: solved for weight balance)"),                                          \
	RIG(name "/paper_k_axial_n_per_m", kind[k].paper_k_axial_n_per_m, -1e6, 1e6, "N/m"), \
	RIG(name "/paper_k_radial_n_per_m", kind[k].paper_k_radial_n_per_m, -1e6, 1e6, "N/m"), \
	RIG(name "/paper_k_force_n_per_a", kind[k].paper_k_force_n_per_a, 1e-6, 1e3, "N/A")

static const struct param_desc rig_desc[] = {
	KIND(RIG_CENTERING, "centering"),
	KIND(RIG_STABILIZING, "stabilizing"),
	KIND(RIG_LEVITATING, "levitating"),
	RIG("magnet_br_t", magnet_br_t, 0.01, 2.0, "T"),
	RIG("damping/trans_n_s_per_m", damping_trans_n_s_per_m, 0, 1e3, "N s/m"),
	RIG("damping/rot_n_m_s", damping_rot_n_m_s, 0, 10, "N m s"),
	RIG("gravity_m_s2", gravity_m_s2, 0, 20, "m/s^2"),
	RIG("sensor/range_min_m", sensor_range_min_m, 0, 0.1, "m"),
	RIG("sensor/range_max_m", sensor_range_max_m, 0, 0.1, "m"),
	RIG("sensor/noise_m", sensor_noise_m, 0, 1e-3, "m"),
	RIG("sensor/resolution_m", sensor_resolution_m, 0, 1e-4, "m"),
	RIG("sensor/rate_hz", sensor_rate_hz, 10, 1e6, "Hz"),
	RIG("sensor/latency_s", sensor_latency_s, 0, 0.01, "s"),
	RIG("sensor/silent_after_s", sensor_silent_after_s, 1e-4, 0.1, "s"),
	RIG("amplifier/bandwidth_hz", amp_bandwidth_hz, 1, 1e6, "Hz"),
	RIG("amplifier/supply_v", amp_supply_v, 0.1, 1000, "V"),
	PARAM_ENTRY("rig/amplifier/rise_time_s", struct rig_params, amp_rise_time_s, 0.002, 1e-6,
		    1.0, "s"),
	PARAM_ENUM_ENTRY("rig/operating_point", struct rig_params, operating_point,
			 RIG_OP_LEAST_DISSIPATION, op_names, "an operating point"),
	RIG("pads/stiffness_n_per_m", pad_stiffness_n_per_m, 1, 1e8, "N/m"),
	RIG("pads/damping_n_s_per_m", pad_damping_n_s_per_m, 0, 1e5, "N s/m"),
	RIG("pads/friction", pad_friction, 0, 5, "1"),
	PARAM_ENTRY("rig/winding/fill_factor", struct rig_params, winding.fill_factor, 0.7, 0.05,
		    WINDING_FILL_MAX, "1 (copper over window)"),
	PARAM_ENTRY("rig/winding/insulation_max_c", struct rig_params, winding.insulation_max_c,
		    130, 60, 300, "C (class B: 130)"),
	PARAM_ENTRY("rig/winding/ambient_c", struct rig_params, winding.ambient_c, 25, -40, 80,
		    "C"),
	PARAM_ENTRY("rig/winding/heat_transfer_w_per_m2_k", struct rig_params,
		    winding.heat_transfer_w_per_m2_k, 12, 1, 1e4, "W/(m^2 K)"),
	PARAM_ENTRY("rig/winding/start_c", struct rig_params, winding.start_c, 25, -40, 200,
		    "C"),
};

const struct param_table rig_param_table = {"rig", rig_desc, MAGLEV_ARRAY_SIZE(rig_desc)};
