/* field_rig.c - the rig's wrench from first principles and its linearisation (see
 * field_rig.h). */
#include "maglev/field_rig.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/linalg.h"

int field_rig_coil_nz(double length_m)
{
	const double n = ceil(length_m / FIELD_RIG_COIL_DZ_M);
	return !(n > 16.0) ? 16 : n > FIELD_MAX_QUAD ? FIELD_MAX_QUAD : (int)n;
}

int field_rig_init(struct field_rig *fr, const struct rig *rig, int nr, int nz,
		   enum field_magnet_model magnet_model, int n, char *err, size_t errlen)
{
	memset(fr, 0, sizeof(*fr));
	fr->rig = rig;
	for (int j = 0; j < MAGLEV_MAX_COILS; j++)
		fr->coil_scale[j] = fr->magnet_scale[j] = 1.0;
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct rig_kind_params *kp = &rig->params.kind[k];
		if (field_coil_init(&fr->coil[k], kp->coil_inner_d_m, kp->coil_outer_d_m,
				    kp->coil_length_m, kp->turns, nr,
				    nz > 0 ? nz : field_rig_coil_nz(kp->coil_length_m)) ||
		    field_magnet_init_model(&fr->magnet[k], magnet_model, kp->magnet_d_m,
					    kp->magnet_length_m, rig->params.magnet_br_t, n) ||
		    field_magnet_init_model(&fr->far[k], magnet_model, kp->magnet_d_m,
					    kp->magnet_length_m, rig->params.magnet_br_t,
					    magnet_model == FIELD_MAGNET_SOLID
						    ? FIELD_SOLID_FAR_NODES
						    : n) ||
		    field_magnet_init(&fr->dipole[k], kp->magnet_d_m, kp->magnet_length_m,
				      rig->params.magnet_br_t, 1))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "field model: bad %s coil or magnet dimensions",
					   rig_kind_name((enum rig_coil_kind)k));
	}
	for (int j = 0; j < rig->n_coils; j++) {
		/* any right-handed frame with z along the axis: the coil is axisymmetric */
		const double *z = rig->coil[j].axis;
		double x[3], y[3], t[3] = {1, 0, 0};
		if (fabs(z[0]) > 0.9) {
			t[0] = 0;
			t[1] = 1;
		}
		la_cross(t, z, y);
		double n = la_norm3(y);
		for (int i = 0; i < 3; i++)
			y[i] /= n;
		la_cross(y, z, x);
		for (int i = 0; i < 3; i++) {
			fr->coil_R[j][i][0] = x[i];
			fr->coil_R[j][i][1] = y[i];
			fr->coil_R[j][i][2] = z[i];
		}
	}
	return 0;
}

void field_rig_set_scales(struct field_rig *fr, const double *coil_scale,
			  const double *magnet_scale)
{
	fr->deviated = false;
	for (int j = 0; j < fr->rig->n_coils; j++) {
		fr->coil_scale[j] = coil_scale ? coil_scale[j] : 1.0;
		fr->magnet_scale[j] = magnet_scale ? magnet_scale[j] : 1.0;
		fr->deviated = fr->deviated || fr->coil_scale[j] != 1.0 || fr->magnet_scale[j] != 1.0;
	}
}

void field_rig_wrench_matrix(const struct field_rig *fr, const double pose[AX_COUNT],
			     double W[AX_COUNT][MAGLEV_MAX_COILS])
{
	const struct rig *rig = fr->rig;
	double R[3][3];

	la_pose_rotation(pose, R);
	for (int c = 0; c < rig->n_coils; c++) {
		const struct rig_coil *cc = &rig->coil[c];
		const double(*Rc)[3] = fr->coil_R[c];
		double wsum[AX_COUNT] = {0};

		for (int j = 0; j < rig->n_coils; j++) {
			const struct rig_coil *mj = &rig->coil[j]; /* magnet j rides with coil j's entry */
			double P[3], u[3], d[3], pl[3], ul[3], fl[3], tl[3], F[3], T[3], arm[3], tf[3];
			la_pose_apply(pose, mj->magnet_pos_m, P);
			for (int i = 0; i < 3; i++)
				u[i] = R[i][0] * mj->magnet_axis[0] + R[i][1] * mj->magnet_axis[1] +
				       R[i][2] * mj->magnet_axis[2];
			for (int i = 0; i < 3; i++)
				d[i] = P[i] - cc->pos_m[i];
			for (int i = 0; i < 3; i++) {
				pl[i] = Rc[0][i] * d[0] + Rc[1][i] * d[1] + Rc[2][i] * d[2];
				ul[i] = Rc[0][i] * u[0] + Rc[1][i] * u[1] + Rc[2][i] * u[2];
			}
			const struct field_magnet *mg =
				c == j ? &fr->magnet[mj->kind] : &fr->far[mj->kind];
			field_magnet_wrench(&fr->coil[cc->kind], 1.0, mg, pl, ul, fl, tl);
			const double scale = fr->coil_scale[c] * fr->magnet_scale[j];
			for (int i = 0; i < 3; i++) {
				fl[i] *= scale;
				tl[i] *= scale;
			}
			for (int i = 0; i < 3; i++) {
				F[i] = Rc[i][0] * fl[0] + Rc[i][1] * fl[1] + Rc[i][2] * fl[2];
				T[i] = Rc[i][0] * tl[0] + Rc[i][1] * tl[1] + Rc[i][2] * tl[2];
				arm[i] = P[i] - pose[i];
			}
			la_cross(arm, F, tf);
			for (int i = 0; i < 3; i++) {
				wsum[i] += F[i];
				wsum[3 + i] += T[i] + tf[i];
			}
		}
		for (int a = 0; a < AX_COUNT; a++)
			W[a][c] = wsum[a];
	}
}

int field_rig_linearise(const struct field_rig *fr, const double q0[AX_COUNT], double h,
		      struct lin_model *m, char *err, size_t errlen)
{
	return field_rig_linearise_at(fr, q0, h, NULL, m, err, errlen);
}

int field_rig_linearise_at(const struct field_rig *fr, const double q0[AX_COUNT], double h,
			   const double *bias_a, struct lin_model *m, char *err, size_t errlen)
{
	const struct rig *rig = fr->rig;
	static double Wp[AX_COUNT][AX_COUNT][MAGLEV_MAX_COILS], Wm[AX_COUNT][AX_COUNT][MAGLEV_MAX_COILS];
	double W0[AX_COUNT][MAGLEV_MAX_COILS];
	int rc;

	/* inertia, damping, gravity and limits from the rig; the rest from the fields */
	model_rigid_build(rig, m);
	field_rig_wrench_matrix(fr, q0, W0);
	for (int b = 0; b < AX_COUNT; b++) {
		double qp[AX_COUNT], qm[AX_COUNT];
		memcpy(qp, q0, sizeof(qp));
		memcpy(qm, q0, sizeof(qm));
		qp[b] += h;
		qm[b] -= h;
		field_rig_wrench_matrix(fr, qp, Wp[b]);
		field_rig_wrench_matrix(fr, qm, Wm[b]);
	}
	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < rig->n_coils; j++)
			m->B[a][j] = W0[a][j];
	if (bias_a) {
		memcpy(m->bias_a, bias_a, rig->n_coils * sizeof(double));
		model_bias_residual(rig, m);
	} else if (rig->params.operating_point == RIG_OP_LEAST_DISSIPATION) {
		double r[MAGLEV_MAX_COILS];
		for (int j = 0; j < rig->n_coils; j++)
			r[j] = rig->winding[rig->coil[j].kind].r20_ohm;
		rc = model_least_dissipation_bias(rig, m, r, m->bias_a, err, errlen);
		if (rc)
			return rc;
		model_bias_residual(rig, m);
	} else {
		rc = model_solve_bias(rig, m, err, errlen);
		if (rc)
			return rc;
	}
	for (int j = 0; j < rig->n_coils; j++)
		for (int a = 0; a < AX_COUNT; a++)
			for (int b = 0; b < AX_COUNT; b++) {
				double k = -(Wp[b][a][j] - Wm[b][a][j]) / (2.0 * h) * m->bias_a[j];
				m->K_coil[j][a][b] = k;
				m->K[a][b] += k;
			}
	return 0;
}

void model_mode_eigenvalues(const struct lin_model *m, double lambda[AX_COUNT],
			    double V[AX_COUNT][AX_COUNT])
{
	double A[AX_COUNT][AX_COUNT];

	/* symmetrised M^-1/2 K M^-1/2 */
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = 0; j < AX_COUNT; j++)
			A[i][j] = 0.5 * (m->K[i][j] + m->K[j][i]) /
				  sqrt(m->inertia[i] * m->inertia[j]);
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = 0; j < AX_COUNT; j++)
			V[i][j] = i == j;
	for (int sweep = 0; sweep < 100; sweep++) {
		double off = 0.0;
		for (int p = 0; p < AX_COUNT; p++)
			for (int q = p + 1; q < AX_COUNT; q++)
				off += A[p][q] * A[p][q];
		if (off < 1e-30)
			break;
		for (int p = 0; p < AX_COUNT; p++)
			for (int q = p + 1; q < AX_COUNT; q++) {
				if (fabs(A[p][q]) < 1e-300)
					continue;
				double th = 0.5 * atan2(2.0 * A[p][q], A[q][q] - A[p][p]);
				double c = cos(th), s = sin(th);
				for (int k = 0; k < AX_COUNT; k++) {
					double akp = A[k][p], akq = A[k][q];
					A[k][p] = c * akp - s * akq;
					A[k][q] = s * akp + c * akq;
				}
				for (int k = 0; k < AX_COUNT; k++) {
					double apk = A[p][k], aqk = A[q][k];
					A[p][k] = c * apk - s * aqk;
					A[q][k] = s * apk + c * aqk;
				}
				for (int k = 0; k < AX_COUNT; k++) {
					double vkp = V[k][p], vkq = V[k][q];
					V[k][p] = c * vkp - s * vkq;
					V[k][q] = s * vkp + c * vkq;
				}
			}
	}
	for (int i = 0; i < AX_COUNT; i++)
		lambda[i] = A[i][i];
	/* ascending, columns of V alongside */
	for (int i = 0; i < AX_COUNT; i++)
		for (int j = i + 1; j < AX_COUNT; j++)
			if (lambda[j] < lambda[i]) {
				double t = lambda[i];
				lambda[i] = lambda[j];
				lambda[j] = t;
				for (int k = 0; k < AX_COUNT; k++) {
					t = V[k][i];
					V[k][i] = V[k][j];
					V[k][j] = t;
				}
			}
}

int field_rig_build_tables(struct field_rig *fr, char *err, size_t errlen)
{
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct field_coil *c = &fr->coil[k];
		double ro = c->r_out_m, hl = 0.5 * c->length_m;
		/* fine around the coil and its own magnet, coarse over the whole rig; the fine
		 * box reaches 40 mm past the coil's ends so that no magnet crosses the seam
		 * between the grids in its travel */
		if (field_table_build(&fr->table[k], c, ro + 0.016, hl + 0.040, 2.5e-4, 0.2, 0.2,
				      2e-3)) {
			field_rig_free(fr);
			return maglev_errf(err, errlen, MAGLEV_ESYS,
					   "field model: cannot build the %s coil's tables",
					   rig_kind_name((enum rig_coil_kind)k));
		}
	}
	fr->tables = true;
	return 0;
}

void field_rig_free(struct field_rig *fr)
{
	for (int k = 0; k < RIG_KIND_COUNT; k++)
		field_table_free(&fr->table[k]);
	fr->tables = false;
}

/* B (coil c's frame, T/A) at pl (coil c's frame) from the tables, or directly outside them. */
static void coil_b_fast(struct field_rig *fr, int c, const double pl[3], double b[3])
{
	const int kind = fr->rig->coil[c].kind;
	double G[3][3];
	if (!field_table_eval(&fr->table[kind], pl, b, G)) {
		fr->table_misses++;
		field_coil_b(&fr->coil[kind], 1.0, pl, b);
	}
}

/* As pair_wrench_fast() for a solid magnet mg: the charges on its faces (field.h,
 * FIELD_MAGNET_SOLID) in the field from the tables. */
static void pair_wrench_solid_fast(struct field_rig *fr, int c, const struct field_magnet *mg,
				   const double p[3], const double P[3], const double u[3],
				   double F[3], double T[3])
{
	const struct rig_coil *cc = &fr->rig->coil[c];
	const double(*Rc)[3] = fr->coil_R[c];
	double e[2][3];
	field_solid_frame(u, e);
	for (int k = 0; k < 2 * mg->n_face_r * mg->n_face_t; k++) {
		double node[3], x[3], d[3], pl[3], bl[3], fw[3], arm[3], tf[3];
		const double q = field_solid_node(mg, u, e, k, node);
		for (int m = 0; m < 3; m++) {
			x[m] = P[m] + node[m];
			d[m] = x[m] - cc->pos_m[m];
		}
		for (int m = 0; m < 3; m++)
			pl[m] = Rc[0][m] * d[0] + Rc[1][m] * d[1] + Rc[2][m] * d[2];
		coil_b_fast(fr, c, pl, bl);
		for (int m = 0; m < 3; m++) {
			fw[m] = q * (Rc[m][0] * bl[0] + Rc[m][1] * bl[1] + Rc[m][2] * bl[2]);
			arm[m] = x[m] - p[m];
		}
		la_cross(arm, fw, tf);
		for (int m = 0; m < 3; m++) {
			F[m] += fw[m];
			T[m] += tf[m];
		}
	}
}

/* Force and torque about the platform origin p (maglev_base, per ampere) of coil c on
 * magnet j, whose centre is P and axis u, from the tables, both undeviated; added to F and
 * T. RT-safe. */
static void pair_wrench_unit(struct field_rig *fr, int c, int j, const double p[3],
			     const double P[3], const double u[3], double F[3], double T[3])
{
	const struct rig *rig = fr->rig;
	const struct rig_coil *mj = &rig->coil[j];
	const struct rig_coil *cc = &rig->coil[c];
	const double(*Rc)[3] = fr->coil_R[c];
	/* a coil's own magnet as its model, the others as one dipole */
	const struct field_magnet *mg = c == j ? &fr->magnet[mj->kind] : &fr->dipole[mj->kind];
	if (mg->model == FIELD_MAGNET_SOLID) {
		pair_wrench_solid_fast(fr, c, mg, p, P, u, F, T);
		return;
	}
	double ml = mg->moment_am2 / mg->n_layers;

	for (int k = 0; k < mg->n_layers; k++) {
		double s = mg->layer_pos_m[k], d[3], pl[3], ul[3], b[3], G[3][3];
		for (int i = 0; i < 3; i++)
			d[i] = P[i] + s * u[i] - cc->pos_m[i];
		for (int i = 0; i < 3; i++) {
			pl[i] = Rc[0][i] * d[0] + Rc[1][i] * d[1] + Rc[2][i] * d[2];
			ul[i] = Rc[0][i] * u[0] + Rc[1][i] * u[1] + Rc[2][i] * u[2];
		}
		if (!field_table_eval(&fr->table[cc->kind], pl, b, G)) {
			fr->table_misses++;
			field_coil_grad(&fr->coil[cc->kind], 1.0, pl, 0.0, b, G);
		}
		/* coil frame: f = G^T m, t = m x B (+ arm x f) */
		double m[3] = {ml * ul[0], ml * ul[1], ml * ul[2]};
		double fl[3], tl[3], fw[3], tw[3], arm[3], tf[3];
		for (int q = 0; q < 3; q++)
			fl[q] = m[0] * G[0][q] + m[1] * G[1][q] + m[2] * G[2][q];
		la_cross(m, b, tl);
		for (int i = 0; i < 3; i++) {
			fw[i] = Rc[i][0] * fl[0] + Rc[i][1] * fl[1] + Rc[i][2] * fl[2];
			tw[i] = Rc[i][0] * tl[0] + Rc[i][1] * tl[1] + Rc[i][2] * tl[2];
			arm[i] = P[i] + s * u[i] - p[i];
		}
		la_cross(arm, fw, tf);
		for (int i = 0; i < 3; i++) {
			F[i] += fw[i];
			T[i] += tw[i] + tf[i];
		}
	}
}

/* As pair_wrench_unit(), with the pair's deviation (field_rig_set_scales()). RT-safe. */
static void pair_wrench_fast(struct field_rig *fr, int c, int j, const double p[3],
			     const double P[3], const double u[3], double F[3], double T[3])
{
	if (!fr->deviated) {
		pair_wrench_unit(fr, c, j, p, P, u, F, T);
		return;
	}
	double f[3] = {0}, t[3] = {0};
	const double scale = fr->coil_scale[c] * fr->magnet_scale[j];
	pair_wrench_unit(fr, c, j, p, P, u, f, t);
	for (int i = 0; i < 3; i++) {
		F[i] += scale * f[i];
		T[i] += scale * t[i];
	}
}

/* Centre and axis (maglev_base) of magnet j with the platform at p, R. */
static void magnet_place(const struct rig_coil *mj, const double p[3], const double R[3][3],
			 double P[3], double u[3])
{
	for (int i = 0; i < 3; i++) {
		P[i] = p[i] + R[i][0] * mj->magnet_pos_m[0] + R[i][1] * mj->magnet_pos_m[1] +
		       R[i][2] * mj->magnet_pos_m[2];
		u[i] = R[i][0] * mj->magnet_axis[0] + R[i][1] * mj->magnet_axis[1] +
		       R[i][2] * mj->magnet_axis[2];
	}
}

void field_rig_wrench_fast(struct field_rig *fr, const double p[3], const double R[3][3],
			   const double current_a[], double force[3], double torque[3])
{
	const struct rig *rig = fr->rig;

	memset(force, 0, 3 * sizeof(double));
	memset(torque, 0, 3 * sizeof(double));
	for (int j = 0; j < rig->n_coils; j++) {
		double P[3], u[3];
		magnet_place(&rig->coil[j], p, R, P, u);
		for (int c = 0; c < rig->n_coils; c++) {
			double I = current_a[c], F[3] = {0}, T[3] = {0};
			if (I == 0.0)
				continue;
			pair_wrench_fast(fr, c, j, p, P, u, F, T);
			for (int i = 0; i < 3; i++) {
				force[i] += I * F[i];
				torque[i] += I * T[i];
			}
		}
	}
}

void field_rig_wrench_matrix_fast(struct field_rig *fr, const double pose[AX_COUNT],
				  double W[AX_COUNT][MAGLEV_MAX_COILS])
{
	const struct rig *rig = fr->rig;
	double R[3][3], F[MAGLEV_MAX_COILS][3] = {{0}}, T[MAGLEV_MAX_COILS][3] = {{0}};

	la_pose_rotation(pose, R);
	for (int j = 0; j < rig->n_coils; j++) {
		double P[3], u[3];
		magnet_place(&rig->coil[j], pose, R, P, u);
		for (int c = 0; c < rig->n_coils; c++)
			pair_wrench_fast(fr, c, j, pose, P, u, F[c], T[c]);
	}
	for (int c = 0; c < rig->n_coils; c++)
		for (int i = 0; i < 3; i++) {
			W[i][c] = F[c][i];
			W[3 + i][c] = T[c][i];
		}
}
