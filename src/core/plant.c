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
	model_contact_wrench(p->rig, q, v, wc);
	for (int a = 0; a < AX_COUNT; a++) {
		dq[a] = v[a];
		dv[a] = (w[a] + wc[a]) / p->lin.inertia[a];
	}
}

/* The field plant's wrench on the rigid body: coils (polynomial or tables), weight,
 * damping, pads. */
static void field_wrench(void *ctx, const struct body_state *st, double f[3], double t[3])
{
	struct plant *p = ctx;
	const struct rig_params *rp = &p->rig->params;
	double pose[AX_COUNT], rate[AX_COUNT], R[3][3], wc[AX_COUNT];

	body_to_pose(st, pose, rate);
	if (!p->poly || !field_poly_wrench(p->poly, pose, p->current_a, f, t)) {
		if (p->poly)
			p->poly_misses++;
		la_pose_rotation(pose, R);
		field_rig_wrench_fast(p->field, st->p_m, R, p->current_a, f, t);
	}
	model_contact_wrench(p->rig, pose, rate, wc);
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
	f[2] -= p->rig->body.mass_kg * rp->gravity_m_s2;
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
	body_to_pose(&p->bs, p->q, p->v);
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

	p->field = calloc(1, sizeof(*p->field));
	if (!p->field)
		return maglev_errf(err, errlen, MAGLEV_ESYS, "plant: out of memory");
	rc = field_rig_init(p->field, rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ,
			    (enum field_magnet_model)cfg->field_magnet,
			    field_magnet_nodes((enum field_magnet_model)cfg->field_magnet,
					       cfg->field_magnet_layers, cfg->field_magnet_face_nodes),
			    err, errlen);
	if (!rc)
		rc = field_rig_build_tables(p->field, err, errlen);
	if (!rc)
		rc = field_rig_linearise(p->field, q0, 1e-6, &p->lin, err, errlen);
	if (!rc)
		rc = body_init(&p->body, rig->body.mass_kg, rig->body.inertia_kg_m2);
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
	if (p->kind == PLANT_FIELD) {
		if ((rc = open_field(p, rig, cfg, err, errlen))) {
			plant_close(p);
			return rc;
		}
		p->field_scale = cfg->force_scale;
		p->field_stiffness_extra = cfg->stiffness_scale - 1.0;
	} else if (p->kind == PLANT_PAPER) {
		if ((rc = model_paper_build(rig, &p->lin, err, errlen)))
			return rc;
		/* its deliberate model errors (the field plant's are applied in field_wrench()) */
		for (int a = 0; a < AX_COUNT; a++) {
			for (int j = 0; j < rig->n_coils; j++) {
				p->lin.B[a][j] *= cfg->force_scale;
				for (int b = 0; b < AX_COUNT; b++)
					p->lin.K_coil[j][a][b] *= cfg->stiffness_scale;
			}
			for (int b = 0; b < AX_COUNT; b++)
				p->lin.K[a][b] *= cfg->stiffness_scale;
		}
	} else {
		return maglev_errf(err, errlen, MAGLEV_ENOTSUP, "sim/plant: unknown plant %d",
				   p->kind);
	}
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0};
	q[AX_Z] = plant_rest_z_m(rig);
	plant_set_state(p, q, v);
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
};

const struct param_table plant_param_table = {"sim", plant_desc, MAGLEV_ARRAY_SIZE(plant_desc)};
