/* field_table.c - interpolated per-ampere coil fields (see field_table.h). */
#include "maglev/field_table.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Exact B_rho, B_z at (rho, z) for 1 A, rho of either sign (B_rho odd, B_z even). */
static void exact(const struct field_coil *c, double rho, double z, double *br, double *bz)
{
	double p[3] = {fabs(rho), 0.0, z}, b[3];

	field_coil_b(c, 1.0, p, b);
	*br = rho < 0.0 ? -b[0] : b[0];
	*bz = b[2];
}

static int grid_build(struct field_grid *g, const struct field_coil *c, double rho_max,
		      double z_half, double h)
{
	int nr = (int)ceil(rho_max / h) + 1, nz = (int)ceil(2.0 * z_half / h) + 1;
	/* samples on the grid extended by 2 nodes each way, for the difference stencils */
	int er = nr + 4, ez = nz + 4;
	double *f = malloc(sizeof(double) * 2 * (size_t)er * (size_t)ez);

	memset(g, 0, sizeof(*g));
	g->node = malloc(sizeof(double) * 8 * (size_t)nr * (size_t)nz);
	if (!f || !g->node) {
		free(f);
		free(g->node);
		g->node = NULL;
		return MAGLEV_ESYS;
	}
	g->rho_max_m = (nr - 1) * h;
	g->z_min_m = -z_half;
	g->h_m = h;
	g->n_rho = nr;
	g->n_z = nz;
#define F(k, i, j) f[2 * ((size_t)(i) * ez + (j)) + (k)]
	for (int i = 0; i < er; i++)
		for (int j = 0; j < ez; j++)
			exact(c, (i - 2) * h, g->z_min_m + (j - 2) * h, &F(0, i, j), &F(1, i, j));
	for (int i = 0; i < nr; i++)
		for (int j = 0; j < nz; j++) {
			int I = i + 2, J = j + 2;
			double *nd = &g->node[8 * ((size_t)i * nz + j)];
			for (int k = 0; k < 2; k++) {
				/* fourth-order central differences: along rho at rows J-2..J+2, then
				 * those along z for the cross derivative */
#define D4R(jj) ((-F(k, I + 2, jj) + 8 * F(k, I + 1, jj) - 8 * F(k, I - 1, jj) + \
		  F(k, I - 2, jj)) / (12 * h))
				double dr = D4R(J);
				double dz = (-F(k, I, J + 2) + 8 * F(k, I, J + 1) - 8 * F(k, I, J - 1) +
					     F(k, I, J - 2)) /
					    (12 * h);
				double drz = (-D4R(J + 2) + 8 * D4R(J + 1) - 8 * D4R(J - 1) + D4R(J - 2)) /
					     (12 * h);
#undef D4R
				nd[4 * k + 0] = F(k, I, J);
				nd[4 * k + 1] = dr;
				nd[4 * k + 2] = dz;
				nd[4 * k + 3] = drz;
			}
		}
#undef F
	free(f);
	return 0;
}

int field_table_build(struct field_table *t, const struct field_coil *c, double fine_rho_m,
		      double fine_z_m, double fine_h_m, double coarse_rho_m, double coarse_z_m,
		      double coarse_h_m)
{
	int rc;

	memset(t, 0, sizeof(*t));
	if (!(fine_h_m > 0.0) || !(coarse_h_m > 0.0) || !(fine_rho_m > 0.0) || !(fine_z_m > 0.0) ||
	    !(coarse_rho_m >= fine_rho_m) || !(coarse_z_m >= fine_z_m))
		return MAGLEV_EINVAL;
	rc = grid_build(&t->fine, c, fine_rho_m, fine_z_m, fine_h_m);
	if (rc)
		return rc;
	rc = grid_build(&t->coarse, c, coarse_rho_m, coarse_z_m, coarse_h_m);
	if (rc) {
		field_table_free(t);
		return rc;
	}
	return 0;
}

void field_table_free(struct field_table *t)
{
	free(t->fine.node);
	free(t->coarse.node);
	memset(t, 0, sizeof(*t));
}

/* Bicubic Hermite on one cell: value and the two derivatives of B_rho and B_z. */
static bool grid_eval(const struct field_grid *g, double rho, double z, double out[2][3])
{
	double x = rho / g->h_m, y = (z - g->z_min_m) / g->h_m;
	int i = (int)floor(x), j = (int)floor(y);

	if (!g->node || i < 0 || j < 0 || i >= g->n_rho - 1 || j >= g->n_z - 1)
		return false;
	double t = x - i, u = y - j, h = g->h_m;
	/* Hermite basis and derivatives */
	double ht[4] = {2 * t * t * t - 3 * t * t + 1, -2 * t * t * t + 3 * t * t,
			t * t * t - 2 * t * t + t, t * t * t - t * t};
	double dt[4] = {6 * t * t - 6 * t, -6 * t * t + 6 * t, 3 * t * t - 4 * t + 1,
			3 * t * t - 2 * t};
	double hu[4] = {2 * u * u * u - 3 * u * u + 1, -2 * u * u * u + 3 * u * u,
			u * u * u - 2 * u * u + u, u * u * u - u * u};
	double du[4] = {6 * u * u - 6 * u, -6 * u * u + 6 * u, 3 * u * u - 4 * u + 1,
			3 * u * u - 2 * u};
	for (int k = 0; k < 2; k++) {
		double v = 0.0, vr = 0.0, vz = 0.0;
		for (int a = 0; a < 2; a++)
			for (int b = 0; b < 2; b++) {
				const double *nd = &g->node[8 * ((size_t)(i + a) * g->n_z + (j + b)) + 4 * k];
				/* f H_a(t) H_b(u) + h f_r G_a(t) H_b(u) + h f_z H_a(t) G_b(u) +
				 * h^2 f_rz G_a(t) G_b(u), G the derivative-carrying basis */
				double c0 = nd[0], c1 = h * nd[1], c2 = h * nd[2], c3 = h * h * nd[3];
				v += c0 * ht[a] * hu[b] + c1 * ht[2 + a] * hu[b] + c2 * ht[a] * hu[2 + b] +
				     c3 * ht[2 + a] * hu[2 + b];
				vr += c0 * dt[a] * hu[b] + c1 * dt[2 + a] * hu[b] + c2 * dt[a] * hu[2 + b] +
				      c3 * dt[2 + a] * hu[2 + b];
				vz += c0 * ht[a] * du[b] + c1 * ht[2 + a] * du[b] + c2 * ht[a] * du[2 + b] +
				      c3 * ht[2 + a] * du[2 + b];
			}
		out[k][0] = v;
		out[k][1] = vr / h;
		out[k][2] = vz / h;
	}
	return true;
}

bool field_table_eval(const struct field_table *t, const double p[3], double b[3],
		      double G[3][3])
{
	double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
	double f[2][3]; /* [B_rho, B_z][value, d/drho, d/dz] */

	if (!grid_eval(&t->fine, rho, p[2], f) && !grid_eval(&t->coarse, rho, p[2], f))
		return false;
	double c, s, br_over_rho;
	if (rho > 1e-12) {
		c = p[0] / rho;
		s = p[1] / rho;
		br_over_rho = f[0][0] / rho;
	} else {
		c = 1.0;
		s = 0.0;
		br_over_rho = f[0][1]; /* B_rho / rho -> dB_rho/drho on the axis */
	}
	b[0] = f[0][0] * c;
	b[1] = f[0][0] * s;
	b[2] = f[1][0];
	G[0][0] = f[0][1] * c * c + br_over_rho * s * s;
	G[0][1] = (f[0][1] - br_over_rho) * c * s;
	G[1][0] = G[0][1];
	G[1][1] = f[0][1] * s * s + br_over_rho * c * c;
	G[0][2] = f[0][2] * c;
	G[1][2] = f[0][2] * s;
	G[2][0] = f[1][1] * c;
	G[2][1] = f[1][1] * s;
	G[2][2] = f[1][2];
	return true;
}
