/* plant.c - the simulated rig's physics (see plant.h). */
#include "maglev/plant.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/linalg.h"

static const char *const kind_names[] = {"paper", "field", NULL}; /* enum plant_kind */
static const char *const magnet_names[] = FIELD_MAGNET_MODEL_NAMES;

const char *plant_kind_name(int kind)
{
	return kind >= 0 && kind < (int)MAGLEV_ARRAY_SIZE(kind_names) - 1 ? kind_names[kind] : "?";
}

/* The paper plant's derivative: the linear model's wrench and the pads'. */
static void paper_deriv(const struct plant *p, const double q[AX_COUNT],
			const double v[AX_COUNT], double dq[AX_COUNT], double dv[AX_COUNT])
{
	double w[AX_COUNT], wc[AX_COUNT];

	model_wrench(&p->lin, q, v, p->current_a, w);
	model_contact_wrench(&p->truth, q, v, wc);
	for (int a = 0; a < AX_COUNT; a++) {
		dq[a] = v[a];
		dv[a] = (w[a] + wc[a]) / p->lin.inertia[a];
	}
}

/* The field plant's wrench on the rigid body: coils (polynomial or tables), weight,
 * damping, pads. */
/* The platform frame's pose and rates from the body's state, which is its centre of mass's:
 * the origin is R r behind it (r: sim/deviation/com_offset_m), and moves at v - w x R r
 * (rate's angular part is the world angular velocity, body_to_pose()). */
static void pose_of(const struct plant *p, const struct body_state *st, double pose[AX_COUNT],
		    double rate[AX_COUNT])
{
	double rc[3], wxr[3];

	body_to_pose(st, pose, rate);
	if (p->com_offset_m[0] == 0.0 && p->com_offset_m[1] == 0.0 && p->com_offset_m[2] == 0.0)
		return;
	body_rotate(st, p->com_offset_m, rc);
	la_cross(&rate[3], rc, wxr);
	for (int i = 0; i < 3; i++) {
		pose[i] -= rc[i];
		rate[i] -= wxr[i];
	}
}

static void field_wrench(void *ctx, const struct body_state *st, double f[3], double t[3])
{
	struct plant *p = ctx;
	const struct rig_params *rp = &p->truth.params;
	double pose[AX_COUNT], rate[AX_COUNT], R[3][3], wc[AX_COUNT];

	pose_of(p, st, pose, rate);
	if (!p->poly || !field_poly_wrench(p->poly, pose, p->current_a, f, t)) {
		if (p->poly)
			p->poly_misses++;
		la_pose_rotation(pose, R);
		field_rig_wrench_fast(p->field, pose, R, p->current_a, f, t);
	}
	model_contact_wrench(&p->truth, pose, rate, wc);
	/* a deliberate stiffness error: (scale - 1) of the nominal stiffness at the bias, on
	 * top of the field's own (which force_scale scales with everything magnetic) */
	double ws[AX_COUNT] = {0};
	if (p->field_stiffness_extra != 0.0)
		for (int a = 0; a < AX_COUNT; a++)
			for (int b = 0; b < AX_COUNT; b++)
				ws[a] -= p->field_stiffness_extra * p->lin.K[a][b] * pose[b];
	for (int i = 0; i < 3; i++) {
		f[i] = p->field_scale * (f[i] + ws[i]) - rp->damping_trans_n_s_per_m * rate[i] + wc[i];
		t[i] = p->field_scale * (t[i] + ws[3 + i]) - rp->damping_rot_n_m_s * rate[3 + i] +
		       wc[3 + i];
	}
	/* every torque so far is about the platform origin; the body's is about its centre of
	 * mass C: t_C = t_O - (C - O) x F, C - O = R r. The weight acts at C. */
	if (p->com_offset_m[0] != 0.0 || p->com_offset_m[1] != 0.0 || p->com_offset_m[2] != 0.0) {
		double rc[3], x[3];
		body_rotate(st, p->com_offset_m, rc);
		la_cross(rc, f, x);
		for (int i = 0; i < 3; i++)
			t[i] -= x[i];
	}
	f[2] -= p->truth.body.mass_kg * rp->gravity_m_s2;
}

static void field_step(struct plant *p, double dt)
{
	/* the polynomial holds the currents of its last bind; their change since enters
	 * linearly, so a bind every millisecond or so is enough (field_poly.h) */
	if (p->poly) {
		if (dt != p->poly_dt_s) {
			const double every = nearbyint(1e-3 / dt);
			p->poly_rebind_every = every < 1.0 ? 1 : every > 1e6 ? 1000000 : (int)every;
			p->poly_dt_s = dt;
		}
		if (p->poly_step-- <= 0) {
			p->poly_step = p->poly_rebind_every - 1;
			field_poly_bind(p->poly, p->q, p->current_a);
		}
	}
	body_step(&p->body, &p->bs, dt, field_wrench, p);
	pose_of(p, &p->bs, p->q, p->v);
}

static void paper_step(struct plant *p, double dt)
{
	double k1q[AX_COUNT], k1v[AX_COUNT], k2q[AX_COUNT], k2v[AX_COUNT];
	double k3q[AX_COUNT], k3v[AX_COUNT], k4q[AX_COUNT], k4v[AX_COUNT];
	double tq[AX_COUNT], tv[AX_COUNT];

	paper_deriv(p, p->q, p->v, k1q, k1v);
	for (int a = 0; a < AX_COUNT; a++) {
		tq[a] = p->q[a] + 0.5 * dt * k1q[a];
		tv[a] = p->v[a] + 0.5 * dt * k1v[a];
	}
	paper_deriv(p, tq, tv, k2q, k2v);
	for (int a = 0; a < AX_COUNT; a++) {
		tq[a] = p->q[a] + 0.5 * dt * k2q[a];
		tv[a] = p->v[a] + 0.5 * dt * k2v[a];
	}
	paper_deriv(p, tq, tv, k3q, k3v);
	for (int a = 0; a < AX_COUNT; a++) {
		tq[a] = p->q[a] + dt * k3q[a];
		tv[a] = p->v[a] + dt * k3v[a];
	}
	paper_deriv(p, tq, tv, k4q, k4v);
	for (int a = 0; a < AX_COUNT; a++) {
		p->q[a] += dt / 6.0 * (k1q[a] + 2 * k2q[a] + 2 * k3q[a] + k4q[a]);
		p->v[a] += dt / 6.0 * (k1v[a] + 2 * k2v[a] + 2 * k3v[a] + k4v[a]);
	}
}

void plant_step(struct plant *p, const double current_a[], double dt_s)
{
	p->current_a = current_a;
	if (p->kind == PLANT_FIELD)
		field_step(p, dt_s);
	else
		paper_step(p, dt_s);
	p->current_a = NULL;
}

double plant_coil_emf_v(const struct plant *p, int coil)
{
	double emf = 0.0;
	for (int a = 0; a < AX_COUNT; a++)
		emf += p->lin.B[a][coil] * p->v[a];
	return p->kind == PLANT_FIELD ? p->field_scale * emf : emf; /* paper: in B */
}

void plant_close(struct plant *p)
{
	if (p->poly) {
		field_poly_free(p->poly);
		free(p->poly);
		p->poly = NULL;
	}
	if (p->field) {
		field_rig_free(p->field);
		free(p->field);
		p->field = NULL;
	}
}

/* The field plant: tables, its linearisation, the rigid body and the polynomial. */
static int open_field(struct plant *p, const struct rig *rig, const struct plant_config *cfg,
		      char *err, size_t errlen)
{
	const double q0[AX_COUNT] = {0};
	int rc;

	const struct plant_deviation *d = &cfg->dev;
	p->field = calloc(1, sizeof(*p->field));
	if (!p->field)
		return maglev_errf(err, errlen, MAGLEV_ESYS, "plant: out of memory");
	/* deviated: the tables are the truth's (the controller's model then builds its own) */
	if (p->deviated)
		rig = &p->truth;
	rc = field_rig_init(p->field, rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ,
			    (enum field_magnet_model)cfg->field_magnet,
			    field_magnet_nodes((enum field_magnet_model)cfg->field_magnet,
					       cfg->field_magnet_layers, cfg->field_magnet_face_nodes),
			    err, errlen);
	if (!rc)
		field_rig_set_scales(p->field, d->coil_force_scale, d->magnet_br_scale);
	if (!rc)
		rc = field_rig_build_tables(p->field, err, errlen);
	if (!rc)
		rc = field_rig_linearise(p->field, q0, 1e-6, &p->lin, err, errlen);
	if (!rc)
		rc = body_init(&p->body, p->truth.body.mass_kg, p->truth.body.inertia_kg_m2);
	if (rc || cfg->field_degree <= 0)
		return rc;
	p->poly = calloc(1, sizeof(*p->poly));
	if (!p->poly)
		return maglev_errf(err, errlen, MAGLEV_ESYS, "plant: out of memory");
	/* with 100 check poses: the fit's error is always measured */
	rc = field_poly_build_rig(p->poly, p->field, cfg->field_degree, cfg->field_box_trans_m,
				  cfg->field_box_rot_rad, p->lin.bias_a, err, errlen);
	if (rc) {
		free(p->poly);
		p->poly = NULL;
		return rc;
	}
	/* a box too large for the degree would simulate a different rig: refuse a force error
	 * above 5 % of the weight (the default fit: 0.4 %) */
	const double weight = rig->body.mass_kg * rig->params.gravity_m_s2;
	if (p->poly->fit.max_wrench_n > 0.05 * weight)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "sim/field_box_*: the degree-%d force polynomial is %.3g N off "
				   "the tables in that box (weight %.3g N): use a smaller box or a "
				   "higher sim/field_degree",
				   cfg->field_degree, p->poly->fit.max_wrench_n, weight);
	return 0;
}

int plant_open(struct plant *p, const struct rig *rig, const struct plant_config *cfg,
	       char *err, size_t errlen)
{
	int rc;

	memset(p, 0, sizeof(*p));
	p->rig = rig;
	p->kind = cfg->kind;
	if ((rc = plant_deviation_check(&cfg->dev, rig, cfg->kind, err, errlen)))
		return rc;
	/* the truth: the description with the deviations' mass and inertia (and, in the
	 * field plant, the scales of its tables and the centre of mass in the body) */
	p->truth = *rig;
	p->deviated = plant_deviation_any(&cfg->dev);
	p->truth.body.mass_kg *= cfg->dev.mass_scale;
	for (int i = 0; i < 3; i++) {
		for (int j = 0; j < 3; j++)
			p->truth.body.inertia_kg_m2[i][j] *= cfg->dev.mass_scale;
		p->com_offset_m[i] = cfg->dev.com_offset_m[i];
	}
	if (p->kind == PLANT_FIELD) {
		if ((rc = open_field(p, rig, cfg, err, errlen))) {
			plant_close(p);
			return rc;
		}
		p->field_scale = cfg->force_scale;
		p->field_stiffness_extra = cfg->stiffness_scale - 1.0;
	} else if (p->kind == PLANT_PAPER) {
		/* the truth's mass, inertia and weight (model_rigid_build of p->truth) */
		if ((rc = model_paper_build(&p->truth, &p->lin, err, errlen)))
			return rc;
		/* a pair's stiffness is its current times its column's slope: at the truth's
		 * biases (a heavier platform's are larger) each K_coil is the description's
		 * times its bias's ratio. (Table 3's constants, which model_paper_build takes
		 * whatever the bias, would otherwise make a heavier rig's stiffness per ampere
		 * smaller, a stiffness error that the mass alone does not make.) */
		static struct lin_model described; /* (start-up only) */
		if ((rc = model_paper_build(rig, &described, err, errlen)))
			return rc;
		for (int j = 0; j < rig->n_coils; j++) {
			const double f = described.bias_a[j] != 0.0
						 ? p->lin.bias_a[j] / described.bias_a[j] : 1.0;
			for (int a = 0; a < AX_COUNT; a++)
				for (int b = 0; b < AX_COUNT; b++)
					p->lin.K_coil[j][a][b] = described.K_coil[j][a][b] * f;
		}
		/* its deliberate model errors (the field plant's are applied in field_wrench()):
		 * each coil's pair scaled, force and stiffness, then the stiffness once more */
		for (int a = 0; a < AX_COUNT; a++)
			for (int b = 0; b < AX_COUNT; b++)
				p->lin.K[a][b] = 0.0;
		for (int j = 0; j < rig->n_coils; j++) {
			const double pair = cfg->dev.coil_force_scale[j] * cfg->dev.magnet_br_scale[j];
			for (int a = 0; a < AX_COUNT; a++) {
				p->lin.B[a][j] *= cfg->force_scale * pair;
				for (int b = 0; b < AX_COUNT; b++) {
					p->lin.K_coil[j][a][b] *= cfg->stiffness_scale * pair;
					p->lin.K[a][b] += p->lin.K_coil[j][a][b];
				}
			}
		}
	} else {
		return maglev_errf(err, errlen, MAGLEV_ENOTSUP, "sim/plant: unknown plant %d",
				   p->kind);
	}
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0};
	q[AX_Z] = plant_rest_z_m(&p->truth);
	plant_set_state(p, q, v);
	return 0;
}

bool plant_deviation_any(const struct plant_deviation *d)
{
	bool any = d->mass_scale != 1.0;
	for (int j = 0; j < MAGLEV_MAX_COILS; j++)
		any = any || d->coil_force_scale[j] != 1.0 || d->magnet_br_scale[j] != 1.0;
	for (int i = 0; i < 3; i++)
		any = any || d->com_offset_m[i] != 0.0;
	return any;
}

int plant_deviation_check(const struct plant_deviation *d, const struct rig *rig, int kind,
			  char *err, size_t errlen)
{
	if (d->n_coil_force_scale && d->n_coil_force_scale != rig->n_coils)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "sim/deviation/coil_force_scale: %d values for the rig's %d coils",
				   d->n_coil_force_scale, rig->n_coils);
	if (d->n_magnet_br_scale && d->n_magnet_br_scale != rig->n_coils)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "sim/deviation/magnet_br_scale: %d values for the rig's %d magnets",
				   d->n_magnet_br_scale, rig->n_coils);
	if (d->n_com_offset_m && d->n_com_offset_m != 3)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "sim/deviation/com_offset_m: %d values, not [x, y, z]",
				   d->n_com_offset_m);
	if (kind == PLANT_PAPER &&
	    (d->com_offset_m[0] != 0.0 || d->com_offset_m[1] != 0.0 || d->com_offset_m[2] != 0.0))
		return maglev_errf(err, errlen, MAGLEV_ENOTSUP,
				   "sim/deviation/com_offset_m: the paper plant's linear model has "
				   "no centre-of-mass offset (use sim/plant: field)");
	return 0;
}

double plant_rest_z_m(const struct rig *rig)
{
	return model_landed_z_m(rig) - rig->body.mass_kg * rig->params.gravity_m_s2 /
					       (rig->n_pads * rig->params.pad_stiffness_n_per_m);
}

void plant_state(const struct plant *p, double q[AX_COUNT], double v[AX_COUNT])
{
	memcpy(q, p->q, sizeof(p->q));
	memcpy(v, p->v, sizeof(p->v));
}

void plant_set_state(struct plant *p, const double q[AX_COUNT], const double v[AX_COUNT])
{
	memcpy(p->q, q, sizeof(p->q));
	memcpy(p->v, v, sizeof(p->v));
	body_from_pose(&p->bs, q, v);
	/* the body's state is its centre of mass's, R r ahead of the origin, moving at
	 * v + w x R r (pose_of()'s inverse) */
	if (p->com_offset_m[0] != 0.0 || p->com_offset_m[1] != 0.0 || p->com_offset_m[2] != 0.0) {
		double rc[3], wxr[3];
		body_rotate(&p->bs, p->com_offset_m, rc);
		la_cross(&v[3], rc, wxr);
		for (int i = 0; i < 3; i++) {
			p->bs.p_m[i] += rc[i];
			p->bs.v_m_s[i] += wxr[i];
		}
	}
	p->poly_step = 0; /* bind again at the new pose, on the next step */
}

int plant_set_model_error(struct plant *p, double stiffness_scale, double force_scale)
{
	if (p->kind != PLANT_FIELD || !(force_scale > 0.0) || !isfinite(stiffness_scale))
		return MAGLEV_EINVAL;
	p->field_scale = force_scale;
	p->field_stiffness_extra = stiffness_scale - 1.0;
	return 0;
}

/* ---- the configuration table (params.h), under sim/ with the simulator's own */
#define PLANT(key, field, def, min, max, unit) \
	PARAM_ENTRY("sim/" key, struct plant_config, field, def, min, max, unit)
static const struct param_desc plant_desc[] = {
	PARAM_ENUM_ENTRY("sim/plant", struct plant_config, kind, PLANT_FIELD, kind_names,
			 "a plant"),
	PLANT("stiffness_scale", stiffness_scale, 1, 0, 10, "1"),
	PLANT("force_scale", force_scale, 1, 0.01, 10, "1"),
	PLANT("field_degree", field_degree, 4, 0, 5, "1, 0: tables at every stage"),
	PARAM_ENUM_ENTRY("sim/field_magnet", struct plant_config, field_magnet,
			 FIELD_MAGNET_SOLID, magnet_names, "a magnet model"),
	PLANT("field_magnet_layers", field_magnet_layers, 8, 1, FIELD_MAX_LAYERS,
	      "1: each magnet one dipole"),
	PLANT("field_magnet_face_nodes", field_magnet_face_nodes, 5, 1,
	      FIELD_MAX_FACE_ANGLES / FIELD_SOLID_ANGLES_PER_R, "1"),
	PLANT("field_box_trans_m", field_box_trans_m, 0.0012, 1e-4, 0.005, "m"),
	PLANT("field_box_rot_rad", field_box_rot_rad, 0.022, 1e-3, 0.1, "rad"),
	/* the hidden truth (struct plant_deviation) */
	PARAM_LIST_ENTRY("sim/deviation/coil_force_scale", struct plant_config,
			 dev.coil_force_scale, dev.n_coil_force_scale, 1, 0.5, 1.5, "1"),
	PARAM_LIST_ENTRY("sim/deviation/magnet_br_scale", struct plant_config,
			 dev.magnet_br_scale, dev.n_magnet_br_scale, 1, 0.5, 1.5, "1"),
	PLANT("deviation/mass_scale", dev.mass_scale, 1, 0.5, 2, "1"),
	PARAM_LIST_ENTRY("sim/deviation/com_offset_m", struct plant_config, dev.com_offset_m,
			 dev.n_com_offset_m, 0, -2e-3, 2e-3, "m"),
};

const struct param_table plant_param_table = {"sim", plant_desc, MAGLEV_ARRAY_SIZE(plant_desc)};
