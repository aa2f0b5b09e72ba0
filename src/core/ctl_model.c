/* ctl_model.c - the controller's model from the rig description (see ctl_model.h). */
#include "maglev/ctl_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const kind_names[] = {"paper", "field", NULL}; /* enum ctl_model_kind */
static const char *const magnet_names[] = FIELD_MAGNET_MODEL_NAMES;

static int magnet_nodes(const struct ctl_model_config *cfg)
{
	return field_magnet_nodes((enum field_magnet_model)cfg->field_magnet,
				  cfg->field_magnet_layers, cfg->field_magnet_face_nodes);
}

/* The plant's tables serve the controller's model when their magnets are modelled alike. */
static bool same_magnets(const struct field_rig *fr, const struct ctl_model_config *cfg)
{
	const struct field_magnet *mg = &fr->magnet[0];
	return (int)mg->model == cfg->field_magnet &&
	       field_magnet_nodes(mg->model, mg->n_layers, mg->n_face_r) == magnet_nodes(cfg);
}

const char *ctl_model_kind_name(int kind)
{
	return kind >= 0 && kind < (int)MAGLEV_ARRAY_SIZE(kind_names) - 1 ? kind_names[kind] : "?";
}

/* A calibration's stiffness scale: (s - 1) of the model's stiffness at the bias beyond
 * the field's (K_extra), in K. */
static void scale_stiffness(struct lin_model *lin, const struct ctl_model_config *cfg)
{
	const double s = cfg->calibrated ? cfg->stiffness_scale : 1.0;
	for (int a = 0; a < AX_COUNT; a++)
		for (int b = 0; b < AX_COUNT; b++) {
			lin->K_extra[a][b] = s != 1.0 ? (s - 1.0) * lin->K[a][b] : 0.0;
			lin->K[a][b] += lin->K_extra[a][b];
		}
}

static int build(struct ctl_model *m, const struct rig *rig, const struct ctl_model_config *cfg,
		 struct field_rig *tables, const struct lin_model *tables_lin, char *err,
		 size_t errlen);

int ctl_model_build(struct ctl_model *m, const struct rig *rig,
		    const struct ctl_model_config *cfg, struct field_rig *tables,
		    const struct lin_model *tables_lin, char *err, size_t errlen)
{
	if (cfg->calibrated && !(cfg->stiffness_scale > 0.0 && isfinite(cfg->stiffness_scale)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "ctl_model: a stiffness scale of %g", cfg->stiffness_scale);
	for (int i = 0; i < 3 && cfg->calibrated; i++)
		if (!(fabs(cfg->com_offset_m[i]) <= 0.01))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "ctl_model: a centre of mass %g m off", cfg->com_offset_m[i]);
	int rc = build(m, rig, cfg, tables, tables_lin, err, errlen);
	if (rc)
		return rc;
	scale_stiffness(&m->lin, cfg);
	if (cfg->calibrated) {
		/* the weight at the centre of mass: its torque about the origin, r x (0, 0, -m g) */
		const double *r = cfg->com_offset_m, fz = m->lin.gravity_w[AX_Z];
		m->lin.gravity_w[AX_PSI] = r[1] * fz;
		m->lin.gravity_w[AX_PHI] = -r[0] * fz;
		m->lin.gravity_w[AX_THETA] = 0.0;
		model_bias_residual(rig, &m->lin);
	}
	return 0;
}

static int build(struct ctl_model *m, const struct rig *rig, const struct ctl_model_config *cfg,
		 struct field_rig *tables, const struct lin_model *tables_lin, char *err,
		 size_t errlen)
{
	const double q0[AX_COUNT] = {0};
	int rc;

	memset(m, 0, sizeof(*m));
	m->kind = cfg->kind;
	if (cfg->kind == CTL_MODEL_PAPER) {
		if ((rc = model_paper_build(rig, &m->lin, err, errlen)) || !cfg->calibrated)
			return rc;
		/* each coil's force and stiffness (a pair's stiffness is linear in its field),
		 * then the biases that carry the weight with those */
		for (int j = 0; j < rig->n_coils; j++)
			for (int a = 0; a < AX_COUNT; a++) {
				m->lin.B[a][j] *= cfg->coil_scale[j];
				for (int b = 0; b < AX_COUNT; b++)
					m->lin.K_coil[j][a][b] *= cfg->coil_scale[j];
			}
		double old_bias[MAGLEV_MAX_COILS];
		memcpy(old_bias, m->lin.bias_a, sizeof(old_bias));
		if ((rc = model_solve_bias(rig, &m->lin, err, errlen)))
			return rc;
		memset(m->lin.K, 0, sizeof(m->lin.K));
		for (int j = 0; j < rig->n_coils; j++) {
			const double f = old_bias[j] != 0.0 ? m->lin.bias_a[j] / old_bias[j] : 1.0;
			for (int a = 0; a < AX_COUNT; a++)
				for (int b = 0; b < AX_COUNT; b++) {
					m->lin.K_coil[j][a][b] *= f;
					m->lin.K[a][b] += m->lin.K_coil[j][a][b];
				}
		}
		return 0;
	}
	if (cfg->kind != CTL_MODEL_FIELD)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "ctl_model: unknown model %d",
				   cfg->kind);
	/* the same rig and layering, or tables of its own */
	if (!tables || tables->rig != rig || !tables->tables || tables->deviated ||
	    cfg->calibrated || !same_magnets(tables, cfg)) {
		m->own_field = calloc(1, sizeof(*m->own_field));
		if (!m->own_field)
			return maglev_errf(err, errlen, MAGLEV_ESYS, "ctl_model: out of memory");
		rc = field_rig_init(m->own_field, rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ,
				    (enum field_magnet_model)cfg->field_magnet,
				    magnet_nodes(cfg), err, errlen);
		if (!rc && cfg->calibrated)
			field_rig_set_scales(m->own_field, cfg->coil_scale, NULL);
		if (!rc)
			rc = field_rig_build_tables(m->own_field, err, errlen);
		if (rc) {
			ctl_model_free(m);
			return rc;
		}
		tables = m->own_field;
		tables_lin = NULL;
	}
	/* the plant's linearisation is this one when the tables are its (the same call) */
	if (tables_lin) {
		m->lin = *tables_lin;
		rc = 0;
	} else {
		rc = field_rig_linearise(tables, q0, 1e-6, &m->lin, err, errlen);
	}
	if (!rc && cfg->field_degree > 0) {
		rc = field_poly_build_rig(&m->wmap, tables, cfg->field_degree,
					  cfg->field_box_trans_m, cfg->field_box_rot_rad,
					  m->lin.bias_a, err, errlen);
		m->has_wmap = rc == 0;
		/* a map too coarse for its box misleads the allocation: refuse a force error
		 * above 5 % of the weight (the default fit: 0.4 %) */
		const double weight = rig->body.mass_kg * rig->params.gravity_m_s2;
		if (!rc && m->wmap.fit.max_wrench_n > 0.05 * weight)
			rc = maglev_errf(err, errlen, MAGLEV_ERANGE,
					 "ctl_model/field_box_*: the degree-%d W(q) is %.3g N off the "
					 "tables in that box (weight %.3g N): use a smaller box or a "
					 "higher ctl_model/field_degree",
					 cfg->field_degree, m->wmap.fit.max_wrench_n, weight);
	}
	/* the tables served the build; the controller needs only lin and W(q) */
	if (m->own_field) {
		field_rig_free(m->own_field);
		free(m->own_field);
		m->own_field = NULL;
	}
	if (rc)
		ctl_model_free(m);
	return rc;
}

struct field_poly *ctl_model_wmap(struct ctl_model *m)
{
	return m->has_wmap ? &m->wmap : NULL;
}

void ctl_model_free(struct ctl_model *m)
{
	if (m->has_wmap)
		field_poly_free(&m->wmap);
	m->has_wmap = false;
	if (m->own_field) {
		field_rig_free(m->own_field);
		free(m->own_field);
		m->own_field = NULL;
	}
}

#define CM(key, field, def, min, max, unit) \
	PARAM_ENTRY("ctl_model/" key, struct ctl_model_config, field, def, min, max, unit)
static const struct param_desc ctl_model_desc[] = {
	PARAM_ENUM_ENTRY("ctl_model/model", struct ctl_model_config, kind, CTL_MODEL_FIELD,
			 kind_names, "a model"),
	CM("field_degree", field_degree, 4, 0, 5, "1, 0: the linearisation alone"),
	PARAM_ENUM_ENTRY("ctl_model/field_magnet", struct ctl_model_config, field_magnet,
			 FIELD_MAGNET_SOLID, magnet_names, "a magnet model"),
	CM("field_magnet_layers", field_magnet_layers, 8, 1, FIELD_MAX_LAYERS,
	   "1: each magnet one dipole"),
	CM("field_magnet_face_nodes", field_magnet_face_nodes, 5, 1,
	   FIELD_MAX_FACE_ANGLES / FIELD_SOLID_ANGLES_PER_R, "1"),
	CM("field_box_trans_m", field_box_trans_m, 0.0012, 1e-4, 0.005, "m"),
	CM("field_box_rot_rad", field_box_rot_rad, 0.022, 1e-3, 0.1, "rad"),
};

const struct param_table ctl_model_param_table = {"ctl_model", ctl_model_desc,
						  MAGLEV_ARRAY_SIZE(ctl_model_desc)};
