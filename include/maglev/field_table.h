/* field_table.h - per-ampere field tables of a coil over (rho, z), with bicubic Hermite
 * interpolation of B_rho and B_z and their derivatives, for fast evaluation in the plant
 * (issue 3). Two tables per coil type: a fine one around the coil and a coarse one over
 * the whole rig; outside both, the caller evaluates directly.
 *
 * The nodal derivatives come from fourth-order differences of the exact field on the grid
 * (B_rho is odd and B_z even in rho, which extends the grid across the axis). Within a
 * grid the interpolant is C1, so the gradient it gives is continuous; at the seam between
 * the fine and the coarse grid it jumps by about 1e-4 of itself (the rig keeps magnets
 * away from it). Near the winding itself the
 * field is not smooth (its derivative jumps at the winding's surface) and the error grows;
 * magnets never go there. Building allocates (start-up only); evaluation does not.
 */
#ifndef MAGLEV_FIELD_TABLE_H
#define MAGLEV_FIELD_TABLE_H

#include "maglev/field.h"

struct field_grid {
	double rho_max_m, z_min_m, h_m;
	int n_rho, n_z;
	double *node; /* n_rho x n_z x 8: (B_rho, dB_rho/drho, dB_rho/dz, d2, same for B_z) */
};

struct field_table {
	struct field_grid fine, coarse;
};

/* fine: rho <= fine_rho_m, |z| <= fine_z_m at step fine_h_m; coarse: rho <= coarse_rho_m,
 * |z| <= coarse_z_m at coarse_h_m. Start-up only. */
int field_table_build(struct field_table *t, const struct field_coil *c, double fine_rho_m,
		      double fine_z_m, double fine_h_m, double coarse_rho_m, double coarse_z_m,
		      double coarse_h_m);
void field_table_free(struct field_table *t);

/* B (T/A) and G = dB_i/dx_j (T/m/A) at p (coil frame, Cartesian) for 1 A. Returns false
 * when p is outside both grids (nothing written). RT-safe. */
bool field_table_eval(const struct field_table *t, const double p[3], double b[3],
		      double G[3][3]);

#endif
