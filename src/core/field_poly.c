/* field_poly.c - the wrench per ampere as a pose polynomial (see field_poly.h). */
#include "maglev/field_poly.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Deterministic sample poses: a splitmix64 stream (the fit must not depend on libc). */
static double poly_uniform(uint64_t *s)
{
	uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	z ^= z >> 31;
	return (z >> 11) * (1.0 / 9007199254740992.0);
}

/* Monomials of total degree <= d in 6 variables, in graded order (0: 1, 1..6: u_v,
 * 7..27: degree 2, ...); each one is an earlier monomial times one variable (the largest
 * variable index it contains, so each is made once). Writes exponents (may be NULL) and
 * returns the count. */
static int poly_monomials(int d, int *parent, int *var, unsigned char (*e)[AX_COUNT])
{
	static unsigned char scratch[FIELD_POLY_MAX_MONO][AX_COUNT];
	int n = 1, first = 0;

	if (!e)
		e = scratch;
	memset(e[0], 0, sizeof(e[0]));
	for (int deg = 1; deg <= d; deg++) {
		int end = n;
		for (int k = first; k < end; k++) {
			int top = 0; /* the largest variable in monomial k */
			for (int v = 0; v < AX_COUNT; v++)
				if (e[k][v])
					top = v;
			for (int v = top; v < AX_COUNT; v++) {
				memcpy(e[n], e[k], sizeof(e[n]));
				e[n][v]++;
				if (parent) {
					parent[n] = k;
					var[n] = v;
				}
				n++;
			}
		}
		first = end;
	}
	return n;
}

static int poly_find(const unsigned char (*e)[AX_COUNT], int n, const unsigned char x[AX_COUNT])
{
	for (int k = 0; k < n; k++)
		if (!memcmp(e[k], x, AX_COUNT))
			return k;
	return -1;
}

/* The monomials of the force degree (the potential's derivatives) at pose. */
static void poly_eval_mono(const struct field_poly *fp, const double pose[AX_COUNT], double *m)
{
	double u[AX_COUNT];

	for (int v = 0; v < AX_COUNT; v++)
		u[v] = (pose[v] - fp->mid[v]) * fp->inv_half[v];
	m[0] = 1.0;
	for (int k = 1; k < fp->n_mono; k++)
		m[k] = m[fp->parent[k]] * u[fp->var[k]];
	for (int k = fp->n_mono; k < fp->n_pad; k++)
		m[k] = 0.0;
}

/* Euler angles (R = Rz(theta) Ry(phi) Rx(psi)) and torque: the world angular velocity is
 * E (psi', phi', theta')^T, so the generalised forces of the angles are Q = E^T tau. */
static void torque_to_q(const double pose[AX_COUNT], const double t[3], double q[3])
{
	double cf = cos(pose[AX_PHI]), sf = sin(pose[AX_PHI]);
	double ct = cos(pose[AX_THETA]), st = sin(pose[AX_THETA]);

	q[0] = ct * cf * t[0] + st * cf * t[1] - sf * t[2];
	q[1] = -st * t[0] + ct * t[1];
	q[2] = t[2];
}

static void q_to_torque(const double pose[AX_COUNT], const double q[3], double t[3])
{
	double cf = cos(pose[AX_PHI]), sf = sin(pose[AX_PHI]);
	double ct = cos(pose[AX_THETA]), st = sin(pose[AX_THETA]);

	t[2] = q[2];
	double a = (q[0] + sf * t[2]) / cf, b = q[1];
	t[0] = ct * a - st * b;
	t[1] = st * a + ct * b;
}

/* The generalised forces per ampere (N/A, N m/A) of every coil at pose, from the tables:
 * Q[v][c] = -dU_c/dq_v. */
static void poly_sample_q(struct field_rig *fr, const double pose[AX_COUNT],
			  double Q[AX_COUNT][MAGLEV_MAX_COILS])
{
	double W[AX_COUNT][MAGLEV_MAX_COILS];

	field_rig_wrench_matrix_fast(fr, pose, W);
	for (int c = 0; c < MAGLEV_MAX_COILS; c++) {
		double t[3] = {W[3][c], W[4][c], W[5][c]}, q[3];
		torque_to_q(pose, t, q);
		for (int i = 0; i < 3; i++) {
			Q[i][c] = W[i][c];
			Q[3 + i][c] = q[i];
		}
	}
}

bool field_poly_contains(const struct field_poly *fp, const double pose[AX_COUNT])
{
	for (int v = 0; v < AX_COUNT; v++)
		if (!(pose[v] >= fp->lo[v] && pose[v] <= fp->hi[v]))
			return false;
	return true;
}

/* Least squares A x = B by Householder QR, A m x n (row-major, m >= n), B m x r; x overwrites
 * the first n rows of B. Returns nonzero when A is rank deficient. Start-up only. */
static int poly_lstsq(int m, int n, int r, double *A, double *B)
{
	double *v = malloc(sizeof(double) * (size_t)m);

	if (!v)
		return -1;
	for (int k = 0; k < n; k++) {
		double norm = 0.0;
		for (int i = k; i < m; i++)
			norm += A[(size_t)i * n + k] * A[(size_t)i * n + k];
		norm = sqrt(norm);
		if (norm < 1e-300) {
			free(v);
			return -1;
		}
		double alpha = A[(size_t)k * n + k] > 0 ? -norm : norm, vnorm2 = 0.0;
		for (int i = k; i < m; i++)
			v[i] = A[(size_t)i * n + k];
		v[k] -= alpha;
		for (int i = k; i < m; i++)
			vnorm2 += v[i] * v[i];
		/* reflect the remaining columns and the right-hand sides, row by row */
		double s_col[FIELD_POLY_MAX_MONO] = {0}, s_rhs[FIELD_POLY_OUT] = {0};
		for (int i = k; i < m; i++) {
			const double *a = &A[(size_t)i * n];
			for (int j = k + 1; j < n; j++)
				s_col[j] += v[i] * a[j];
			for (int j = 0; j < r; j++)
				s_rhs[j] += v[i] * B[(size_t)i * r + j];
		}
		for (int i = k; i < m; i++) {
			double f = 2.0 * v[i] / vnorm2;
			double *a = &A[(size_t)i * n];
			for (int j = k + 1; j < n; j++)
				a[j] -= f * s_col[j];
			for (int j = 0; j < r; j++)
				B[(size_t)i * r + j] -= f * s_rhs[j];
		}
		A[(size_t)k * n + k] = alpha; /* R's diagonal */
	}
	free(v);
	for (int k = n - 1; k >= 0; k--) {
		if (fabs(A[(size_t)k * n + k]) < 1e-12 * fabs(A[0]))
			return -1;
		for (int j = 0; j < r; j++) {
			double s = B[(size_t)k * r + j];
			for (int i = k + 1; i < n; i++)
				s -= A[(size_t)k * n + i] * B[(size_t)i * r + j];
			B[(size_t)k * r + j] = s / A[(size_t)k * n + k];
		}
	}
	return 0;
}

/* A sample pose: uniform in the box, with one in four drawn from the faces (the fit's
 * largest errors are at the box's edges). */
static void poly_sample(const struct field_poly *fp, uint64_t *rng, double pose[AX_COUNT])
{
	bool face = poly_uniform(rng) < 0.25;
	int fv = (int)(poly_uniform(rng) * AX_COUNT) % AX_COUNT;

	for (int v = 0; v < AX_COUNT; v++) {
		double t = poly_uniform(rng);
		if (face && v == fv)
			t = t < 0.5 ? 0.0 : 1.0;
		pose[v] = fp->lo[v] + t * (fp->hi[v] - fp->lo[v]);
		if (pose[v] > fp->hi[v]) /* rounding */
			pose[v] = fp->hi[v];
	}
}

int field_poly_build(struct field_poly *fp, struct field_rig *fr, int degree,
		     const double q_ref[AX_COUNT], const double lo[AX_COUNT],
		     const double hi[AX_COUNT], int n_fit, int n_check, const double *bias_a,
		     char *err, size_t errlen)
{
	const int nc = fr->rig->n_coils;
	double Q[AX_COUNT][MAGLEV_MAX_COILS], Qm[AX_COUNT][MAGLEV_MAX_COILS];
	double W[AX_COUNT][MAGLEV_MAX_COILS], Wp[AX_COUNT][MAGLEV_MAX_COILS];
	double *A = NULL, *B = NULL, *pot = NULL;
	unsigned char(*ep)[AX_COUNT] = NULL, (*ef)[AX_COUNT] = NULL;
	int *didx = NULL;
	uint64_t rng = 0x6d61676c6576ULL;
	int rc = 0;

	memset(fp, 0, sizeof(*fp));
	if (degree < 1 || degree >= FIELD_POLY_MAX_DEGREE)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "field poly: force degree %d not in 1..%d", degree,
				   FIELD_POLY_MAX_DEGREE - 1);
	if (!fr->tables)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "field poly: the tables are not built");
	for (int v = 0; v < AX_COUNT; v++) {
		if (!(isfinite(lo[v]) && isfinite(hi[v]) && hi[v] > lo[v] && q_ref[v] > lo[v] &&
		      q_ref[v] < hi[v]))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "field poly: empty box or reference outside it on axis %d",
					   v);
		fp->lo[v] = lo[v];
		fp->hi[v] = hi[v];
		fp->mid[v] = q_ref[v];
		fp->inv_half[v] = 2.0 / (hi[v] - lo[v]);
	}
	fp->degree = degree;
	fp->n_coils = nc;
	fp->n_mono = poly_monomials(degree, NULL, NULL, NULL);
	fp->n_pot = poly_monomials(degree + 1, NULL, NULL, NULL);
	fp->n_pad = (fp->n_mono + 3) / 4 * 4;
	/* the potential's monomials of degree 0..2 come from the reference pose */
	const int n_low = poly_monomials(2, NULL, NULL, NULL), n_hi = fp->n_pot - n_low;
	if (n_fit <= 0)
		n_fit = fp->n_pot / 2;
	if (6 * n_fit < 2 * n_hi)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "field poly: %d poses for %d coefficients (need >= %d)", n_fit,
				   n_hi, (2 * n_hi + 5) / 6);
	const int rows = AX_COUNT * n_fit;
	fp->parent = calloc((size_t)fp->n_mono, sizeof(int));
	fp->var = calloc((size_t)fp->n_mono, sizeof(int));
	fp->pot_parent = calloc((size_t)fp->n_pot, sizeof(int));
	fp->pot_var = calloc((size_t)fp->n_pot, sizeof(int));
	fp->pot = calloc((size_t)fp->n_pot * MAGLEV_MAX_COILS, sizeof(double));
	fp->cm = calloc((size_t)fp->n_pad * FIELD_POLY_OUT, sizeof(double));
	fp->bound = calloc((size_t)fp->n_pad * AX_COUNT, sizeof(double));
	fp->mono = calloc((size_t)fp->n_pad, sizeof(double));
	ep = calloc((size_t)fp->n_pot, sizeof(*ep));
	ef = calloc((size_t)fp->n_mono, sizeof(*ef));
	didx = calloc((size_t)fp->n_pot * AX_COUNT, sizeof(int));
	A = malloc(sizeof(double) * (size_t)rows * n_hi);
	B = calloc((size_t)rows * MAGLEV_MAX_COILS, sizeof(double));
	if (!fp->parent || !fp->var || !fp->pot_parent || !fp->pot_var || !fp->pot ||
	    !fp->cm || !fp->bound || !fp->mono || !ep || !ef || !didx || !A ||
	    !B) {
		rc = maglev_errf(err, errlen, MAGLEV_ESYS, "field poly: out of memory");
		goto out;
	}
	poly_monomials(degree, fp->parent, fp->var, ef);
	poly_monomials(degree + 1, fp->pot_parent, fp->pot_var, ep);
	for (int k = 0; k < fp->n_pot; k++)
		for (int v = 0; v < AX_COUNT; v++) {
			unsigned char x[AX_COUNT];
			memcpy(x, ep[k], AX_COUNT);
			didx[k * AX_COUNT + v] = -1;
			if (x[v]) {
				x[v]--;
				didx[k * AX_COUNT + v] = poly_find((const unsigned char(*)[AX_COUNT])ef,
								   fp->n_mono, x);
			}
		}
	pot = fp->pot; /* pot[c * n_pot + k]: U_c (J/A) over the potential's monomials */

	/* Degrees 1 and 2 of each coil's potential from the generalised forces at q_ref and
	 * their central differences over 10 um and 0.1 mrad (large against rounding, small
	 * against the 0.25 mm cells of the tables): the slope and the stiffness there are the
	 * tables'. */
	double H[MAGLEV_MAX_COILS][AX_COUNT][AX_COUNT];
	poly_sample_q(fr, fp->mid, Q);
	for (int c = 0; c < nc; c++)
		for (int v = 0; v < AX_COUNT; v++)
			pot[c * fp->n_pot + 1 + v] = -Q[v][c] / fp->inv_half[v];
	for (int w = 0; w < AX_COUNT; w++) {
		double qp[AX_COUNT], qm[AX_COUNT], hq = w < 3 ? 1e-5 : 1e-4;
		memcpy(qp, fp->mid, sizeof(qp));
		memcpy(qm, fp->mid, sizeof(qm));
		qp[w] += hq;
		qm[w] -= hq;
		poly_sample_q(fr, qp, Q);
		poly_sample_q(fr, qm, Qm);
		for (int c = 0; c < nc; c++)
			for (int v = 0; v < AX_COUNT; v++)
				H[c][v][w] = -(Q[v][c] - Qm[v][c]) / (2.0 * hq);
	}
	for (int c = 0; c < nc; c++)
		for (int v = 0; v < AX_COUNT; v++)
			for (int w = v; w < AX_COUNT; w++) {
				unsigned char x[AX_COUNT] = {0};
				x[v]++;
				x[w]++;
				int k = poly_find((const unsigned char(*)[AX_COUNT])ep, n_low, x);
				double h = 0.5 * (H[c][v][w] + H[c][w][v]) /
					   (fp->inv_half[v] * fp->inv_half[w]);
				pot[c * fp->n_pot + k] = v == w ? 0.5 * h : h;
			}

	/* Degrees 3 .. d+1 by least squares on the generalised forces at n_fit poses: each pose
	 * gives six rows, dU/du_v = -Q_v / inv_half_v (all in J/A). */
	for (int s = 0; s < n_fit; s++) {
		double pose[AX_COUNT];
		poly_sample(fp, &rng, pose);
		poly_eval_mono(fp, pose, fp->mono);
		poly_sample_q(fr, pose, Q);
		for (int v = 0; v < AX_COUNT; v++) {
			int row = s * AX_COUNT + v;
			for (int k = n_low; k < fp->n_pot; k++) {
				int d = didx[k * AX_COUNT + v];
				A[(size_t)row * n_hi + (k - n_low)] = d >= 0 ? ep[k][v] * fp->mono[d] : 0.0;
			}
			for (int c = 0; c < nc; c++) {
				double low = 0.0;
				const double *a = &pot[c * fp->n_pot];
				for (int k = 1; k < n_low; k++) {
					int d = didx[k * AX_COUNT + v];
					if (d >= 0)
						low += a[k] * ep[k][v] * fp->mono[d];
				}
				B[(size_t)row * MAGLEV_MAX_COILS + c] = -Q[v][c] / fp->inv_half[v] - low;
			}
		}
	}
	if (poly_lstsq(rows, n_hi, MAGLEV_MAX_COILS, A, B)) {
		rc = maglev_errf(err, errlen, MAGLEV_ESINGULAR, "field poly: singular fit");
		goto out;
	}
	for (int c = 0; c < nc; c++)
		for (int k = n_low; k < fp->n_pot; k++)
			pot[c * fp->n_pot + k] = B[(size_t)(k - n_low) * MAGLEV_MAX_COILS + c];

	/* The generalised forces Q_v = -inv_half_v dU/du_v over the force monomials, coil-major */
	for (int c = 0; c < nc; c++)
		for (int v = 0; v < AX_COUNT; v++) {
			double *x = &fp->cm[(size_t)(v * MAGLEV_MAX_COILS + c) * fp->n_pad];
			for (int k = 1; k < fp->n_pot; k++) {
				int d = didx[k * AX_COUNT + v];
				if (d >= 0)
					x[d] -= fp->inv_half[v] * ep[k][v] * pot[c * fp->n_pot + k];
			}
		}
	

	/* the error on poses the fit has not seen, against the tables */
	double se = 0.0, sw = 0.0;
	for (int s = 0; s < n_check; s++) {
		double pose[AX_COUNT], wt[AX_COUNT] = {0}, wp[AX_COUNT] = {0};
		poly_sample(fp, &rng, pose);
		field_rig_wrench_matrix_fast(fr, pose, W);
		field_poly_matrix(fp, pose, Wp);
		for (int a = 0; a < AX_COUNT; a++)
			for (int c = 0; c < nc; c++) {
				double e = fabs(Wp[a][c] - W[a][c]);
				se += e * e;
				sw += W[a][c] * W[a][c];
				double *mx = a < 3 ? &fp->fit.max_force_n_per_a :
						     &fp->fit.max_torque_n_m_per_a;
				if (e > *mx)
					*mx = e;
				if (bias_a) {
					wt[a] += W[a][c] * bias_a[c];
					wp[a] += Wp[a][c] * bias_a[c];
				}
			}
		for (int a = 0; a < AX_COUNT; a++) {
			double e = fabs(wp[a] - wt[a]);
			double *mx = a < 3 ? &fp->fit.max_wrench_n : &fp->fit.max_wrench_n_m;
			if (e > *mx)
				*mx = e;
		}
	}
	fp->fit.rms_rel = sw > 0.0 ? sqrt(se / sw) : 0.0;
	fp->fit.n_fit = n_fit;
	fp->fit.n_check = n_check;
out:
	free(A);
	free(B);
	free(ep);
	free(ef);
	free(didx);
	if (rc)
		field_poly_free(fp);
	return rc;
}

int field_poly_build_rig(struct field_poly *fp, struct field_rig *fr, int degree,
			 double bt, double br, const double *bias_a, char *err, size_t errlen)
{
	const double q0[AX_COUNT] = {0};
	double lo[AX_COUNT] = {-bt, -bt, model_landed_z_m(fr->rig) - 3e-4, -br, -br, -br};
	double hi[AX_COUNT] = {bt, bt, bt, br, br, br};

	return field_poly_build(fp, fr, degree, q0, lo, hi, 0, 100, bias_a, err, errlen);
}

void field_poly_free(struct field_poly *fp)
{
	free(fp->parent);
	free(fp->var);
	free(fp->pot_parent);
	free(fp->pot_var);
	free(fp->pot);
	free(fp->cm);
	free(fp->bound);
	free(fp->mono);
	memset(fp, 0, sizeof(*fp));
}

/* Generalised-force coefficients of coil c along v: cm[(v * MAX_COILS + c) * n_pad + k]. */
static const double *poly_cm(const struct field_poly *fp, int v, int c)
{
	return &fp->cm[(size_t)(v * MAGLEV_MAX_COILS + c) * fp->n_pad];
}

static double poly_dot(const double *x, const double *m, int n_pad)
{
	/* four partial sums: independent chains (n_pad is a multiple of 4) */
	double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;

	for (int k = 0; k < n_pad; k += 4) {
		s0 += x[k] * m[k];
		s1 += x[k + 1] * m[k + 1];
		s2 += x[k + 2] * m[k + 2];
		s3 += x[k + 3] * m[k + 3];
	}
	return (s0 + s1) + (s2 + s3);
}

/* Q of every coil at pose (monomials already in fp->mono). */
static void poly_q_matrix(const struct field_poly *fp, double Q[AX_COUNT][MAGLEV_MAX_COILS])
{
	for (int v = 0; v < AX_COUNT; v++)
		for (int c = 0; c < MAGLEV_MAX_COILS; c++)
			Q[v][c] = c < fp->n_coils ? poly_dot(poly_cm(fp, v, c), fp->mono, fp->n_pad)
						  : 0.0;
}

bool field_poly_matrix(struct field_poly *fp, const double pose[AX_COUNT],
		       double W[AX_COUNT][MAGLEV_MAX_COILS])
{
	double Q[AX_COUNT][MAGLEV_MAX_COILS];

	if (!field_poly_contains(fp, pose))
		return false;
	poly_eval_mono(fp, pose, fp->mono);
	poly_q_matrix(fp, Q);
	for (int c = 0; c < MAGLEV_MAX_COILS; c++) {
		double q[3] = {Q[3][c], Q[4][c], Q[5][c]}, t[3];
		q_to_torque(pose, q, t);
		for (int i = 0; i < 3; i++) {
			W[i][c] = Q[i][c];
			W[3 + i][c] = t[i];
		}
	}
	return true;
}

void field_poly_bind(struct field_poly *fp, const double pose[AX_COUNT],
		     const double current_a[])
{
	for (int v = 0; v < AX_COUNT; v++) {
		double *b = &fp->bound[(size_t)v * fp->n_pad];
		memset(b, 0, sizeof(double) * (size_t)fp->n_pad);
		for (int c = 0; c < fp->n_coils; c++) {
			const double *x = poly_cm(fp, v, c), i = current_a[c];
			for (int k = 0; k < fp->n_pad; k++)
				b[k] += i * x[k];
		}
	}
	for (int c = 0; c < fp->n_coils; c++)
		fp->bound_a[c] = current_a[c];
	fp->bound_in_box = field_poly_contains(fp, pose);
	if (fp->bound_in_box) {
		poly_eval_mono(fp, pose, fp->mono);
		poly_q_matrix(fp, fp->bound_Q);
	}
}

bool field_poly_wrench(struct field_poly *fp, const double pose[AX_COUNT],
		       const double current_a[], double force_n[3], double torque_n_m[3])
{
	double Q[AX_COUNT];

	if (!fp->bound_in_box || !field_poly_contains(fp, pose))
		return false;
	poly_eval_mono(fp, pose, fp->mono);
	for (int v = 0; v < AX_COUNT; v++) {
		/* the currents' change since the bind, through Q at the bind pose */
		double d = 0.0;
		for (int c = 0; c < fp->n_coils; c++)
			d += fp->bound_Q[v][c] * (current_a[c] - fp->bound_a[c]);
		Q[v] = poly_dot(&fp->bound[(size_t)v * fp->n_pad], fp->mono, fp->n_pad) + d;
	}
	for (int i = 0; i < 3; i++)
		force_n[i] = Q[i];
	q_to_torque(pose, Q + 3, torque_n_m);
	return true;
}

double field_poly_energy(const struct field_poly *fp, const double pose[AX_COUNT],
			 const double current_a[])
{
	double u[AX_COUNT], e = 0.0;
	double m[FIELD_POLY_MAX_MONO]; /* its own scratch: fp is not written */

	for (int v = 0; v < AX_COUNT; v++)
		u[v] = (pose[v] - fp->mid[v]) * fp->inv_half[v];
	m[0] = 1.0;
	for (int k = 1; k < fp->n_pot; k++)
		m[k] = m[fp->pot_parent[k]] * u[fp->pot_var[k]];
	for (int c = 0; c < fp->n_coils; c++) {
		double s = 0.0;
		for (int k = 0; k < fp->n_pot; k++)
			s += fp->pot[c * fp->n_pot + k] * m[k];
		e += current_a[c] * s;
	}
	return e;
}
