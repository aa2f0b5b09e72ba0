/* model.c - the paper's linear model of the rig (eqs. (48)-(53), Table 3), built from the
 * rig's geometry, and the landing-pad contact.
 *
 * Each coil j and its magnet contribute, for a small displacement d_j = J_j q of the magnet
 * (J_j = [I, -[r_j]x], r_j its position on the platform), the force
 *   F_j = -k_a (n.d) n + k_r (d - (n.d) n) + k_i i_j n
 * with n the coil axis (a positive current pushes the magnet along +n), k_a the axial
 * restoring stiffness, k_r the radial destabilising stiffness and k_i the force constant.
 * Summing J_j^T F_j over the 14 pairs gives exactly (48)-(53) for the paper's geometry; a
 * unit test checks this against the printed formulas.
 */
#include "maglev/model.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/linalg.h"

/* J (3 x 6): displacement of platform point r for a small change of q. */
static void point_jacobian(const double r[3], double J[3][AX_COUNT])
{
	memset(J, 0, sizeof(double) * 3 * AX_COUNT);
	for (int i = 0; i < 3; i++)
		J[i][i] = 1.0;
	/* dOmega x r = -[r]x dOmega */
	J[0][AX_PHI] = r[2];
	J[0][AX_THETA] = -r[1];
	J[1][AX_PSI] = -r[2];
	J[1][AX_THETA] = r[0];
	J[2][AX_PSI] = r[1];
	J[2][AX_PHI] = -r[0];
}

void model_rigid_build(const struct rig *rig, struct lin_model *m)
{
	const struct rig_params *p = &rig->params;

	memset(m, 0, sizeof(*m));
	m->n_coils = rig->n_coils;
	m->inertia[AX_X] = m->inertia[AX_Y] = m->inertia[AX_Z] = rig->body.mass_kg;
	m->inertia[AX_PSI] = rig->body.inertia_kg_m2[0][0];
	m->inertia[AX_PHI] = rig->body.inertia_kg_m2[1][1];
	m->inertia[AX_THETA] = rig->body.inertia_kg_m2[2][2];
	for (int a = 0; a < 3; a++) {
		m->damping[a] = p->damping_trans_n_s_per_m;
		m->damping[a + 3] = p->damping_rot_n_m_s;
	}
	/* the weight acts at the platform origin (rig_build() requires the centre of mass
	 * there) */
	m->gravity_w[AX_Z] = -rig->body.mass_kg * p->gravity_m_s2;
	for (int j = 0; j < rig->n_coils; j++)
		m->limit_a[j] = p->kind[rig->coil[j].kind].current_limit_a;
}

int model_paper_build(const struct rig *rig, struct lin_model *m, char *err, size_t errlen)
{
	const struct rig_params *p = &rig->params;

	model_rigid_build(rig, m);
	for (int j = 0; j < rig->n_coils; j++) {
		const struct rig_coil *c = &rig->coil[j];
		const struct rig_kind_params *kp = &p->kind[c->kind];
		double J[3][AX_COUNT];
		double S[3][3];
		const double *n = c->axis;

		point_jacobian(c->magnet_pos_m, J);
		/* S: force = -S d  (axial restoring, radial destabilising) */
		for (int r = 0; r < 3; r++)
			for (int s = 0; s < 3; s++) {
				double nn = n[r] * n[s];
				double id = (r == s) ? 1.0 : 0.0;
				S[r][s] = kp->paper_k_axial_n_per_m * nn -
					  kp->paper_k_radial_n_per_m * (id - nn);
			}
		for (int a = 0; a < AX_COUNT; a++) {
			for (int b = 0; b < AX_COUNT; b++) {
				double sum = 0.0;
				for (int r = 0; r < 3; r++)
					for (int s = 0; s < 3; s++)
						sum += J[r][a] * S[r][s] * J[s][b];
				m->K_coil[j][a][b] = sum;
				m->K[a][b] += sum;
			}
			double bsum = 0.0;
			for (int r = 0; r < 3; r++)
				bsum += J[r][a] * n[r];
			m->B[a][j] = kp->paper_k_force_n_per_a * bsum;
		}
	}
	int rc = model_solve_bias(rig, m, err, errlen);
	if (rc)
		return rc;
	for (int j = 0; j < rig->n_coils; j++) {
		bool has_k = false;
		for (int a = 0; a < AX_COUNT; a++)
			has_k = has_k || m->K_coil[j][a][a] != 0.0;
		if (has_k && m->bias_a[j] == 0.0)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
				    "%s: the paper constants give it stiffness but it has no bias "
				    "current",
				    rig->coil[j].name);
	}
	return 0;
}

int model_solve_bias(const struct rig *rig, struct lin_model *m, char *err, size_t errlen)
{
	double lift_per_a = 0.0, w_other = m->gravity_w[AX_Z];

	/* coils with a configured bias keep it; the "solve" ones share the current that makes
	 * the vertical force carry the weight */
	for (int j = 0; j < rig->n_coils; j++) {
		double cfg = rig->params.kind[rig->coil[j].kind].bias_current_a;
		if (cfg >= 0.0) {
			m->bias_a[j] = cfg;
			w_other += m->B[AX_Z][j] * cfg;
		} else {
			lift_per_a += m->B[AX_Z][j];
		}
	}
	for (int j = 0; j < rig->n_coils; j++) {
		if (rig->params.kind[rig->coil[j].kind].bias_current_a >= 0.0)
			continue;
		if (!(lift_per_a > 0.0))
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "%s: the coils to solve for the weight do not lift",
					   rig->coil[j].name);
		m->bias_a[j] = -w_other / lift_per_a;
		if (!(fabs(m->bias_a[j]) < m->limit_a[j]))
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "%s: the weight needs %.3f A, above its %.3f A limit",
					   rig->coil[j].name, m->bias_a[j], m->limit_a[j]);
	}
	model_bias_residual(rig, m);
	return 0;
}

void model_bias_residual(const struct rig *rig, struct lin_model *m)
{
	for (int a = 0; a < AX_COUNT; a++) {
		double s = m->gravity_w[a];
		for (int j = 0; j < rig->n_coils; j++)
			s += m->B[a][j] * m->bias_a[j];
		m->bias_residual_w[a] = s;
	}
}

int model_least_dissipation_bias(const struct rig *rig, const struct lin_model *m,
				 const double r_ohm[], double bias_a[], char *err, size_t errlen)
{
	const int n = rig->n_coils;
	double A[AX_COUNT * AX_COUNT] = {0}, b[AX_COUNT], lambda[AX_COUNT];

	for (int j = 0; j < n; j++)
		if (!(r_ohm[j] > 0.0) || !isfinite(r_ohm[j]))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s: resistance %g ohm is not positive", rig->coil[j].name,
					   r_ohm[j]);
	/* A = B R^-1 B^T, b = -gravity; then i = R^-1 B^T lambda */
	for (int a = 0; a < AX_COUNT; a++) {
		for (int c = 0; c < AX_COUNT; c++)
			for (int j = 0; j < n; j++)
				A[a * AX_COUNT + c] += m->B[a][j] * m->B[c][j] / r_ohm[j];
		b[a] = -m->gravity_w[a];
	}
	if (la_solve_spd(AX_COUNT, A, b, lambda))
		return maglev_errf(err, errlen, MAGLEV_ESINGULAR,
				   "the coils cannot make every wrench: no least-dissipation bias");
	for (int j = 0; j < n; j++) {
		double s = 0.0;
		for (int a = 0; a < AX_COUNT; a++)
			s += m->B[a][j] * lambda[a];
		bias_a[j] = s / r_ohm[j];
		if (!(fabs(bias_a[j]) < m->limit_a[j]))
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "%s: the least-dissipation bias needs %.3f A, above its "
					   "%.3f A limit",
					   rig->coil[j].name, bias_a[j], m->limit_a[j]);
	}
	return 0;
}

int model_bias_heat_check(const struct rig *rig, const struct lin_model *m, char *err,
			  size_t errlen)
{
	const struct winding_params *wp = &rig->params.winding;
	for (int j = 0; j < rig->n_coils; j++) {
		const struct winding *w = &rig->winding[rig->coil[j].kind];
		double t, p;
		const int rc = winding_steady_state(w, wp, m->bias_a[j], &t, &p);
		if (!rc && t <= wp->insulation_max_c)
			continue;
		const double ic = winding_continuous_current_a(w, wp);
		if (rc) /* (two formats, not a composed string: no snprintf here) */
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "%s: its %.3f A bias has no steady state (a thermal "
					   "runaway), above the insulation's %.0f C: its winding (%.2f "
					   "ohm, %.1f K/W to %.0f C) carries %.3f A for good",
					   rig->coil[j].name, m->bias_a[j], wp->insulation_max_c,
					   w->r20_ohm, w->r_th_k_per_w, wp->ambient_c, ic);
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "%s: its %.3f A bias settles at %.1f C, above the insulation's "
				   "%.1f C: its winding (%.2f ohm, %.1f K/W to %.0f C) carries %.3f A "
				   "for good",
				   rig->coil[j].name, m->bias_a[j], t, wp->insulation_max_c,
				   w->r20_ohm, w->r_th_k_per_w, wp->ambient_c, ic);
	}
	return 0;
}

void model_wrench(const struct lin_model *m, const double q[AX_COUNT], const double v[AX_COUNT],
		  const double current_a[], double w[AX_COUNT])
{
	for (int a = 0; a < AX_COUNT; a++)
		w[a] = m->gravity_w[a] - m->damping[a] * v[a];
	for (int j = 0; j < m->n_coils; j++) {
		double scale = (m->bias_a[j] != 0.0) ? current_a[j] / m->bias_a[j] : 0.0;
		for (int a = 0; a < AX_COUNT; a++) {
			double kq = 0.0;
			if (scale != 0.0)
				for (int b = 0; b < AX_COUNT; b++)
					kq += m->K_coil[j][a][b] * q[b];
			w[a] += m->B[a][j] * current_a[j] - scale * kq;
		}
	}
}

double model_axis_rate(const struct lin_model *m, int axis)
{
	double k = m->K[axis][axis] / m->inertia[axis];

	return k >= 0.0 ? sqrt(k) : -sqrt(-k);
}

void model_contact_wrench(const struct rig *rig, const double q[AX_COUNT],
			  const double v[AX_COUNT], double w[AX_COUNT])
{
	const struct rig_params *p = &rig->params;
	const double v_slip_m_s = 1e-3; /* friction regularisation: full Coulomb above this */
	double R[3][3];

	memset(w, 0, sizeof(double) * AX_COUNT);
	la_pose_rotation(q, R);
	for (int k = 0; k < rig->n_pads; k++) {
		const struct rig_pad *pad = &rig->pad[k];
		double r[3], pw[3], vel[3], F[3], tau[3];
		double omega[3] = {v[AX_PSI], v[AX_PHI], v[AX_THETA]};

		for (int i = 0; i < 3; i++)
			r[i] = R[i][0] * pad->foot_m[0] + R[i][1] * pad->foot_m[1] +
			       R[i][2] * pad->foot_m[2];
		for (int i = 0; i < 3; i++)
			pw[i] = q[i] + r[i];
		double pen = pad->pad_m[2] - pw[2];
		if (pen <= 0.0)
			continue;
		la_cross(omega, r, vel);
		for (int i = 0; i < 3; i++)
			vel[i] += v[i];
		double N = p->pad_stiffness_n_per_m * pen - p->pad_damping_n_s_per_m * vel[2];
		if (N <= 0.0)
			continue;
		double vt = sqrt(vel[0] * vel[0] + vel[1] * vel[1]);
		double ft = p->pad_friction * N / sqrt(vt * vt + v_slip_m_s * v_slip_m_s);
		F[0] = -ft * vel[0];
		F[1] = -ft * vel[1];
		F[2] = N;
		la_cross(r, F, tau);
		for (int i = 0; i < 3; i++) {
			w[i] += F[i];
			w[3 + i] += tau[i];
		}
	}
	/* the end stops: the pads' stiffness and damping on the axis beyond its travel (the
	 * angles at a 50 mm lever) */
	for (int a = 0; a < AX_COUNT; a++) {
		const double lim = a < 3 ? MODEL_TRAVEL_TRANS_M : MODEL_TRAVEL_ROT_RAD;
		const double lever2 = a < 3 ? 1.0 : 0.05 * 0.05;
		const double over = fabs(q[a]) - lim;
		if (over > 0.0)
			w[a] -= lever2 * (p->pad_stiffness_n_per_m * over * (q[a] > 0 ? 1.0 : -1.0) +
					  p->pad_damping_n_s_per_m * v[a]);
	}
}

double model_pad_gap_min_m(const struct rig *rig, const double q[AX_COUNT], int *which)
{
	double R[3][3], gap = INFINITY;

	la_pose_rotation(q, R);
	for (int k = 0; k < rig->n_pads; k++) {
		const struct rig_pad *pad = &rig->pad[k];
		double z = q[AX_Z] + R[2][0] * pad->foot_m[0] + R[2][1] * pad->foot_m[1] +
			   R[2][2] * pad->foot_m[2];
		if (z - pad->pad_m[2] < gap) {
			gap = z - pad->pad_m[2];
			if (which)
				*which = k;
		}
	}
	return gap;
}

double model_landed_z_m(const struct rig *rig)
{
	double z = -INFINITY;

	for (int k = 0; k < rig->n_pads; k++) {
		double zk = rig->pad[k].pad_m[2] - rig->pad[k].foot_m[2];
		if (zk > z)
			z = zk;
	}
	return z;
}
