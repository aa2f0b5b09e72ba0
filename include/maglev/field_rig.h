/* field_rig.h - the whole rig from first principles: the wrench of every coil on every
 * magnet (all 14 x 14 pairs) at the platform's actual pose, and the linearisation of that
 * model at any pose and currents (issue 3).
 *
 * Direct evaluation (field.c) is exact but slow (about 0.1 s for the full wrench matrix):
 * it serves the linearisation, the tools and the tests. The tables (field_table.h) bring
 * one evaluation of all pairs to about 30 us; the plant uses a pose polynomial fitted to
 * them (field_poly.h).
 */
#ifndef MAGLEV_FIELD_RIG_H
#define MAGLEV_FIELD_RIG_H

#include "maglev/field.h"
#include "maglev/field_table.h"
#include "maglev/model.h"
#include "maglev/rig.h"

struct field_rig {
	const struct rig *rig;
	struct field_coil coil[RIG_KIND_COUNT];
	struct field_magnet magnet[RIG_KIND_COUNT];
	/* the direct model's magnets facing another coil than their own (13 of each 14
	 * pairs): as magnet[] for a dipole line; for a solid, its faces with
	 * FIELD_SOLID_FAR_NODES radial nodes, since the field there is smooth across them
	 * (test_field_rig: within 1e-6 of the full quadrature) */
	struct field_magnet far[RIG_KIND_COUNT];
	double coil_R[MAGLEV_MAX_COILS][3][3]; /* coil frame axes in maglev_base (z = axis) */
	/* fast evaluation: tables per coil type; a coil's own magnet as its model (all its
	 * layers, or its faces), the other 13 magnets as one dipole each (their fields there
	 * are 1e-2 .. 1e-4 of the own pair's, and the magnet's extent changes them by
	 * ~(l/r)^2) */
	bool tables;
	struct field_table table[RIG_KIND_COUNT];
	struct field_magnet dipole[RIG_KIND_COUNT];
	uint64_t table_misses; /* points outside the tables, evaluated directly */
	/* a simulated rig's deliberate deviations (plant.h, sim/deviation/): the wrench of
	 * coil c on magnet j scaled by coil_scale[c] * magnet_scale[j] (a coil's field, a
	 * magnet's remanence: the force is linear in both); all 1 and deviated false unless
	 * field_rig_set_scales() was called. A deviated field_rig is the rig's hidden truth:
	 * the controller's model never shares it (ctl_model.c). */
	bool deviated;
	double coil_scale[MAGLEV_MAX_COILS], magnet_scale[MAGLEV_MAX_COILS];
};

/* Scale each coil's field and each magnet's remanence (n_coils factors each; NULL: all
 * 1), before field_rig_build_tables() and anything fitted to it. Start-up only. */
void field_rig_set_scales(struct field_rig *fr, const double *coil_scale,
			  const double *magnet_scale);

#define FIELD_SOLID_FAR_NODES 3

/* The rig's coil quadrature (field_coil_init's nr x nz), everywhere the rig is modelled:
 * the plant, the controller's model, the tools. 6 nodes across the winding, and along it
 * one per FIELD_RIG_COIL_DZ_M of the coil's length (16 at the least): 64 for the 40 mm
 * levitating coils, 16 for the 10 mm others. A solid magnet's faces come within 2.7 mm of
 * the levitating winding (1.3 mm when 1.2 mm off the axis): there 16 nodes along it left
 * the pair's stiffness 0.9 % low on the axis and 32 nodes 8e-4 of it off 1.2 mm across
 * (a review's finding); test_magnet checks the rig's nodes against 16 x 128. */
#define FIELD_RIG_COIL_NR 6
#define FIELD_RIG_COIL_DZ_M 0.625e-3
#define FIELD_RIG_COIL_NZ 0 /* for field_rig_init: each kind by its length */

/* Axial nodes for a coil of length_m: ceil(length / FIELD_RIG_COIL_DZ_M), 16 to
 * FIELD_MAX_QUAD. */
int field_rig_coil_nz(double length_m);

/* Quadrature nr x nz per coil (nz FIELD_RIG_COIL_NZ, 0: field_rig_coil_nz of each kind);
 * each coil's own magnet as magnet_model with n (the layers
 * of a dipole line, or the radial nodes of a solid's faces: field_magnet_init_model()).
 * Start-up only. */
int field_rig_init(struct field_rig *fr, const struct rig *rig, int nr, int nz,
		   enum field_magnet_model magnet_model, int n, char *err, size_t errlen);

/* Build the tables (about 1 s). Start-up only; field_rig_free() releases them. */
int field_rig_build_tables(struct field_rig *fr, char *err, size_t errlen);
void field_rig_free(struct field_rig *fr);

/* Force (maglev_base, N) and torque about the platform origin (maglev_base, N m) of all
 * coils at currents current_a on all magnets, the platform at position p_m with rotation R
 * (platform -> base), from the tables. RT-safe. */
void field_rig_wrench_fast(struct field_rig *fr, const double p_m[3], const double R[3][3],
			   const double current_a[], double force_n[3], double torque_n_m[3]);

/* As field_rig_wrench_matrix(), from the tables. RT-safe. */
void field_rig_wrench_matrix_fast(struct field_rig *fr, const double pose[AX_COUNT],
				  double W[AX_COUNT][MAGLEV_MAX_COILS]);

/* Wrench per ampere of each coil on the platform at pose (X Y Z psi phi theta): force in
 * maglev_base (N/A), torque about the platform origin in maglev_base (N m/A). W is 6 x n_coils,
 * stored with stride MAGLEV_MAX_COILS. */
void field_rig_wrench_matrix(const struct field_rig *fr, const double pose[AX_COUNT],
			     double W[AX_COUNT][MAGLEV_MAX_COILS]);

/* The linear model of the field model at pose q0 with the weight carried at the rig's
 * operating point (rig/operating_point): the least-dissipation currents
 * (model_least_dissipation_bias() with each winding's R at 20 C), or the configured biases
 * (model_solve_bias(): centering coils at their bias, levitating coils solved):
 * B = W(q0), and each coil's stiffness K_coil_j = -d(W_j i0_j)/dq by central differences
 * of step h (m and rad). Start-up only (slow). */
int field_rig_linearise(const struct field_rig *fr, const double q0[AX_COUNT], double h,
		      struct lin_model *m, char *err, size_t errlen);
/* The same at given bias currents (bias_a[n_coils]; NULL: as field_rig_linearise), the
 * weight's residual in bias_residual_w. Start-up only (slow). */
int field_rig_linearise_at(const struct field_rig *fr, const double q0[AX_COUNT], double h,
			   const double *bias_a, struct lin_model *m, char *err, size_t errlen);

/* Eigenvalues (ascending) of M^-1/2 K M^-1/2: each mode's squared natural frequency (rad^2/s^2),
 * negative for an unstable mode. Jacobi rotations. */
void model_mode_eigenvalues(const struct lin_model *m, double lambda[AX_COUNT],
			    double modes[AX_COUNT][AX_COUNT]);

#endif
