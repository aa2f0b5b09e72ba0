/* field.c - coil fields and magnet forces from first principles (see field.h). */
#include "maglev/field.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

void field_ellip_ke(double m, double *K, double *E)
{
	/* arithmetic-geometric mean; E = K (1 - sum 2^(n-1) c_n^2). c falls quadratically,
	 * c_n+1 = c_n^2 / (4 a_n+1): once below 1e-9 the next step changes a by 1e-18 and the
	 * sum by 1e-18, below double precision (a stop at 1e-17 could wait on round-off up to
	 * the 12th iteration) */
	double a = 1.0, b = sqrt(1.0 - m), c = sqrt(m);
	double sum = 0.5 * c * c, pow2 = 0.5;

	for (int n = 0; n < 12 && fabs(c) > 1e-9; n++) {
		double an = 0.5 * (a + b);
		c = 0.5 * (a - b);
		b = sqrt(a * b);
		a = an;
		pow2 *= 2.0;
		sum += pow2 * c * c;
	}
	*K = MAGLEV_PI / (2.0 * a);
	*E = *K * (1.0 - sum);
}

void field_loop(double a, double current_a, double rho, double z, double *brho_t, double *bz_t)
{
	const double k0 = FIELD_MU0 * current_a / (2.0 * MAGLEV_PI);
	double alpha2 = (a - rho) * (a - rho) + z * z;
	double beta2 = (a + rho) * (a + rho) + z * z;
	double beta = sqrt(beta2);
	double m = 4.0 * a * rho / beta2;
	double K, E;

	/* On the filament itself the field is infinite. Such a point lies inside a winding,
	 * where no magnet can be, but a NaN there would poison every sum it enters: give 0
	 * (within a millionth of the radius of the wire's line). */
	if (alpha2 < 1e-12 * a * a) {
		*brho_t = 0.0;
		*bz_t = 0.0;
		return;
	}
	field_ellip_ke(m, &K, &E);
	*bz_t = k0 / beta * (K + (a * a - rho * rho - z * z) / alpha2 * E);
	if (rho < 1e-4 * a) {
		/* near the axis the closed form cancels: its first-order series */
		double R2 = a * a + z * z;
		*brho_t = 3.0 * FIELD_MU0 * current_a * a * a * z * rho / (4.0 * R2 * R2 * sqrt(R2));
	} else {
		*brho_t = k0 * z / (beta * rho) * ((a * a + rho * rho + z * z) / alpha2 * E - K);
	}
}

/* Gauss-Legendre nodes and weights on [-1, 1]. Start-up only. */
static void gauss_legendre(int n, double *x, double *w)
{
	for (int i = 0; i < n; i++) {
		double t = cos(MAGLEV_PI * (i + 0.75) / (n + 0.5));
		double dp = 1.0;
		for (int it = 0; it < 100; it++) {
			double p0 = 1.0, p1 = t;
			for (int k = 2; k <= n; k++) {
				double p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
				p0 = p1;
				p1 = p2;
			}
			dp = n * (t * p1 - p0) / (t * t - 1.0);
			double dt = p1 / dp;
			t -= dt;
			if (fabs(dt) < 1e-16)
				break;
		}
		x[i] = t;
		w[i] = 2.0 / ((1.0 - t * t) * dp * dp);
	}
}

int field_coil_init(struct field_coil *c, double inner_d_m, double outer_d_m, double length_m,
		    double turns, int nr, int nz)
{
	double x[FIELD_MAX_QUAD], w[FIELD_MAX_QUAD];

	memset(c, 0, sizeof(*c));
	if (!(inner_d_m >= 0.0) || !(outer_d_m > inner_d_m) || !(length_m > 0.0) ||
	    !(turns > 0.0) || nr < 1 || nz < 1 || nr > FIELD_MAX_QUAD || nz > FIELD_MAX_QUAD)
		return MAGLEV_EINVAL;
	c->r_in_m = 0.5 * inner_d_m;
	c->r_out_m = 0.5 * outer_d_m;
	c->length_m = length_m;
	c->turns = turns;
	c->nr = nr;
	c->nz = nz;
	gauss_legendre(nr, x, w);
	for (int i = 0; i < nr; i++) {
		c->r_m[i] = c->r_in_m + 0.5 * (x[i] + 1.0) * (c->r_out_m - c->r_in_m);
		c->wr[i] = 0.5 * w[i];
	}
	gauss_legendre(nz, x, w);
	for (int j = 0; j < nz; j++) {
		c->z_m[j] = 0.5 * x[j] * length_m;
		c->wz[j] = 0.5 * w[j];
	}
	return 0;
}

void field_coil_b(const struct field_coil *c, double current_a, const double p[3], double b[3])
{
	double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
	double brho = 0.0, bz = 0.0;

	/* turns spread uniformly over the cross-section: each node carries N w_r w_z of them
	 * (the weights of each direction sum to 1) */
	for (int i = 0; i < c->nr; i++)
		for (int j = 0; j < c->nz; j++) {
			double br1, bz1;
			field_loop(c->r_m[i], current_a * c->turns * c->wr[i] * c->wz[j], rho,
				   p[2] - c->z_m[j], &br1, &bz1);
			brho += br1;
			bz += bz1;
		}
	if (rho > 0.0) {
		b[0] = brho * p[0] / rho;
		b[1] = brho * p[1] / rho;
	} else {
		b[0] = b[1] = 0.0;
	}
	b[2] = bz;
}

void field_coil_grad(const struct field_coil *c, double current_a, const double p[3], double h,
		     double b[3], double G[3][3])
{
	if (!(h > 0.0))
		h = 1e-6;
	field_coil_b(c, current_a, p, b);
	for (int j = 0; j < 3; j++) {
		double pp[3], pm[3], bp[3], bm[3];
		memcpy(pp, p, sizeof(pp));
		memcpy(pm, p, sizeof(pm));
		pp[j] += h;
		pm[j] -= h;
		field_coil_b(c, current_a, pp, bp);
		field_coil_b(c, current_a, pm, bm);
		for (int i = 0; i < 3; i++)
			G[i][j] = (bp[i] - bm[i]) / (2.0 * h);
	}
}

double field_coil_axis_bz_eq7(const struct field_coil *c, double current_a, double z)
{
	double D = 2.0 * c->r_out_m, d = 2.0 * c->r_in_m, l = c->length_m;
	double up = l + 2.0 * z, dn = l - 2.0 * z;
	double k = FIELD_MU0 * c->turns * current_a / (2.0 * l * (D - d));

	return k * (up * log((D + sqrt(D * D + up * up)) / (d + sqrt(d * d + up * up))) +
		    dn * log((D + sqrt(D * D + dn * dn)) / (d + sqrt(d * d + dn * dn))));
}

const char *field_magnet_model_name(enum field_magnet_model m)
{
	static const char *const names[] = FIELD_MAGNET_MODEL_NAMES;
	return (int)m >= 0 && m < FIELD_MAGNET_MODEL_COUNT ? names[m] : "?";
}

int field_magnet_nodes(enum field_magnet_model model, int layers, int face_nodes)
{
	return model == FIELD_MAGNET_SOLID ? face_nodes : layers;
}

static int magnet_common(struct field_magnet *mg, enum field_magnet_model model,
			 double diameter_m, double length_m, double br_t)
{
	memset(mg, 0, sizeof(*mg));
	if (!(diameter_m > 0.0) || !(length_m > 0.0) || !(br_t > 0.0) ||
	    !isfinite(diameter_m * length_m * br_t))
		return MAGLEV_EINVAL;
	mg->model = model;
	mg->radius_m = 0.5 * diameter_m;
	mg->length_m = length_m;
	mg->moment_am2 = br_t * MAGLEV_PI * 0.25 * diameter_m * diameter_m * length_m / FIELD_MU0;
	mg->sigma_a_per_m = br_t / FIELD_MU0;
	return 0;
}

int field_magnet_init(struct field_magnet *mg, double diameter_m, double length_m, double br_t,
		      int n_layers)
{
	if (magnet_common(mg, FIELD_MAGNET_DIPOLE_LINE, diameter_m, length_m, br_t) ||
	    n_layers < 1 || n_layers > FIELD_MAX_LAYERS)
		return MAGLEV_EINVAL;
	mg->n_layers = n_layers;
	for (int k = 0; k < n_layers; k++)
		mg->layer_pos_m[k] = ((k + 0.5) / n_layers - 0.5) * length_m;
	return 0;
}

int field_magnet_init_solid(struct field_magnet *mg, double diameter_m, double length_m,
			    double br_t, int n_face_r, int n_face_t)
{
	double x[FIELD_MAX_QUAD], w[FIELD_MAX_QUAD];

	if (magnet_common(mg, FIELD_MAGNET_SOLID, diameter_m, length_m, br_t) || n_face_r < 1 ||
	    n_face_r > FIELD_MAX_QUAD || n_face_t < 3 || n_face_t > FIELD_MAX_FACE_ANGLES)
		return MAGLEV_EINVAL;
	mg->n_face_r = n_face_r;
	mg->n_face_t = n_face_t;
	gauss_legendre(n_face_r, x, w);
	const double R = mg->radius_m, dt = 2.0 * MAGLEV_PI / n_face_t;
	/* integral over the disc of f = int_0^R r dr int_0^2pi f dtheta: radial nodes on
	 * [0, R] with weight (R/2) w_i r_i, angles (j + 1/2) dt with weight dt; the weights
	 * sum to the face's area pi R^2 */
	for (int i = 0; i < n_face_r; i++) {
		mg->face_r_m[i] = 0.5 * R * (x[i] + 1.0);
		mg->face_q_am[i] = mg->sigma_a_per_m * 0.5 * R * w[i] * mg->face_r_m[i] * dt;
	}
	for (int j = 0; j < n_face_t; j++) {
		mg->face_cos[j] = cos((j + 0.5) * dt);
		mg->face_sin[j] = sin((j + 0.5) * dt);
	}
	return 0;
}

int field_magnet_init_model(struct field_magnet *mg, enum field_magnet_model model,
			    double diameter_m, double length_m, double br_t, int n)
{
	switch (model) {
	case FIELD_MAGNET_DIPOLE_LINE:
		return field_magnet_init(mg, diameter_m, length_m, br_t, n);
	case FIELD_MAGNET_SOLID:
		if (n < 1 || n > FIELD_MAX_FACE_ANGLES / FIELD_SOLID_ANGLES_PER_R) {
			memset(mg, 0, sizeof(*mg));
			return MAGLEV_EINVAL;
		}
		return field_magnet_init_solid(mg, diameter_m, length_m, br_t, n,
					       FIELD_SOLID_ANGLES_PER_R * n);
	default:
		memset(mg, 0, sizeof(*mg));
		return MAGLEV_EINVAL;
	}
}

void field_solid_frame(const double u[3], double e[2][3])
{
	/* any right-handed pair across the axis u */
	double t[3] = {1, 0, 0};
	if (fabs(u[0]) > 0.9) {
		t[0] = 0;
		t[1] = 1;
	}
	la_cross(u, t, e[0]);
	const double n1 = la_norm3(e[0]);
	for (int i = 0; i < 3; i++)
		e[0][i] /= n1;
	la_cross(u, e[0], e[1]);
}

double field_solid_node(const struct field_magnet *mg, const double u[3], const double e[2][3],
			int k, double arm[3])
{
	const int per_face = mg->n_face_r * mg->n_face_t, face = k / per_face;
	const int i = (k % per_face) / mg->n_face_t, j = k % mg->n_face_t;
	/* the north face (+L/2 along u) carries +sigma, the south one -sigma */
	const double s = face ? -0.5 * mg->length_m : 0.5 * mg->length_m;
	const double a = mg->face_r_m[i] * mg->face_cos[j], b = mg->face_r_m[i] * mg->face_sin[j];
	for (int m = 0; m < 3; m++)
		arm[m] = s * u[m] + a * e[0][m] + b * e[1][m];
	return face ? -mg->face_q_am[i] : mg->face_q_am[i];
}

/* The solid cylinder: the charges of its two faces in the coil's field. */
static void solid_wrench(const struct field_coil *c, double current_a,
			 const struct field_magnet *mg, const double p[3], const double u[3],
			 double force[3], double torque[3])
{
	double e[2][3];
	field_solid_frame(u, e);
	for (int k = 0; k < 2 * mg->n_face_r * mg->n_face_t; k++) {
		double arm[3], pt[3], B[3], f[3], tf[3];
		const double q = field_solid_node(mg, u, e, k, arm);
		for (int m = 0; m < 3; m++)
			pt[m] = p[m] + arm[m];
		field_coil_b(c, current_a, pt, B);
		for (int m = 0; m < 3; m++)
			f[m] = q * B[m];
		la_cross(arm, f, tf);
		for (int m = 0; m < 3; m++) {
			force[m] += f[m];
			torque[m] += tf[m];
		}
	}
}

void field_magnet_wrench(const struct field_coil *c, double current_a,
			 const struct field_magnet *mg, const double p[3], const double u[3],
			 double force[3], double torque[3])
{
	memset(force, 0, 3 * sizeof(double));
	memset(torque, 0, 3 * sizeof(double));
	if (mg->model == FIELD_MAGNET_SOLID) {
		solid_wrench(c, current_a, mg, p, u, force, torque);
		return;
	}
	const double m_layer = mg->moment_am2 / mg->n_layers;
	for (int k = 0; k < mg->n_layers; k++) {
		double s = mg->layer_pos_m[k];
		double q[3] = {p[0] + s * u[0], p[1] + s * u[1], p[2] + s * u[2]};
		double b[3], G[3][3], m[3], f[3], t[3], arm[3];
		field_coil_grad(c, current_a, q, 0.0, b, G);
		for (int i = 0; i < 3; i++)
			m[i] = m_layer * u[i];
		/* F_j = sum_i m_i dB_i/dx_j */
		for (int j = 0; j < 3; j++)
			f[j] = m[0] * G[0][j] + m[1] * G[1][j] + m[2] * G[2][j];
		la_cross(m, b, t);
		for (int i = 0; i < 3; i++)
			arm[i] = s * u[i];
		double tf[3];
		la_cross(arm, f, tf);
		for (int i = 0; i < 3; i++) {
			force[i] += f[i];
			torque[i] += t[i] + tf[i];
		}
	}
}
