/* field_poly.h - the rig's magnetic forces as a polynomial of the pose, for a field plant
 * that runs many times faster than real time (issue 3).
 *
 * The tables of field_table.h make one evaluation of all 14 x 14 pairs cost about 30 us,
 * four of them per RK4 step: the plant then runs slower than real time at 10 kHz. But the
 * platform moves only 1-2 mm and 1-2 degrees, and over that box each coil's magnetic
 * potential energy per ampere, U_c(q) = -sum over magnets of m . B_c (J/A), is a smooth
 * function of the six pose coordinates q = (X Y Z psi phi theta). Here it is fitted at
 * start-up as a polynomial of total degree d + 1 in q scaled by the half box:
 * - degrees 1 and 2 from the generalised forces and their differences at a reference pose
 *   (the plant's force and stiffness there are the tables'),
 * - the rest by least squares to the generalised forces of a few hundred poses evaluated
 *   with the tables,
 * and the forces are its exact gradient, Q_c = -dU_c/dq (polynomials of degree d): at fixed
 * currents the plant stays conservative, as the physics is. Torques follow from the angles'
 * generalised forces through the Euler-angle rate matrix. The fit's error against the
 * tables is measured on poses it was not fitted to and reported.
 *
 * Evaluating all 84 entries costs n_mono x 84 multiply-adds; the plant instead contracts
 * the polynomial with the currents now and then (field_poly_bind(): Q(q) i_b as one
 * 6-output polynomial) and evaluates only that at each RK4 stage (n_mono x 6), with the
 * currents' change since the bind entering through Q at the bind pose.
 * Outside the box field_poly_*() return false and the caller falls back to the tables.
 * Building allocates (start-up only); binding and evaluation are RT-safe, and use the
 * object's scratch: one caller (thread) per object, the plant and the controller each
 * have their own.
 */
#ifndef MAGLEV_FIELD_POLY_H
#define MAGLEV_FIELD_POLY_H

#include "maglev/field_rig.h"

#define FIELD_POLY_MAX_DEGREE 6 /* of the potential */
#define FIELD_POLY_MAX_MONO 924 /* C(6 + 6, 6) */
#define FIELD_POLY_OUT (AX_COUNT * MAGLEV_MAX_COILS) /* W[a][c] at a * MAX_COILS + c */

struct field_poly_fit {
	double rms_rel;          /* RMS error / RMS of W over the check poses */
	double max_force_n_per_a;   /* largest error of a force entry of W */
	double max_torque_n_m_per_a; /* largest error of a torque entry */
	double max_wrench_n;     /* largest error of the wrench at the bias currents (force) */
	double max_wrench_n_m;   /* same, torque */
	int n_fit, n_check;
};

struct field_poly {
	int degree;    /* of the forces; the potential's is one more */
	int n_mono, n_pad, n_pot, n_coils;
	double lo[AX_COUNT], hi[AX_COUNT]; /* the box, pose units (m, rad) */
	double mid[AX_COUNT], inv_half[AX_COUNT]; /* u = (q - mid) inv_half; mid = q_ref */
	int *parent, *var;         /* force monomial k = monomial parent[k] x u[var[k]] */
	int *pot_parent, *pot_var; /* the same for the potential's monomials */
	double *pot;   /* n_coils x n_pot: each coil's potential per ampere (J/A) */
	double *cm;    /* (AX_COUNT x MAX_COILS) x n_pad: Q_v of coil c = -dU_c/dq_v */
	double *bound; /* AX_COUNT x n_pad: cm contracted with the bound currents */
	double *mono;  /* n_pad scratch */
	double bound_a[MAGLEV_MAX_COILS];            /* the bound currents */
	double bound_Q[AX_COUNT][MAGLEV_MAX_COILS];  /* Q at the bind pose */
	bool bound_in_box;
	struct field_poly_fit fit;
};

/* Fit the potentials over the box lo..hi (pose X Y Z psi phi theta, m and rad) for forces of
 * degree `degree` (1..5), with force and stiffness exact at q_ref (inside the box), from
 * n_fit poses (six equations each; at least a third of the fitted coefficients; 0 picks
 * half the potential's monomials), and check it on n_check other poses (bias_a gives the
 * currents at which max_wrench_* are measured; may be NULL). The field rig must have its
 * tables. Start-up only (about 0.3 s for degree 4). */
int field_poly_build(struct field_poly *fp, struct field_rig *fr, int degree,
		     const double q_ref[AX_COUNT], const double lo[AX_COUNT],
		     const double hi[AX_COUNT], int n_fit,
		     int n_check, const double *bias_a, char *err, size_t errlen);
void field_poly_free(struct field_poly *fp);

/* The rig's usual box around the nominal pose: +-box_trans_m in X and Y and up in Z, down
 * to 0.3 mm below the landed height, +-box_rot_rad on the angles; 100 check poses at the
 * bias currents. Start-up only. */
int field_poly_build_rig(struct field_poly *fp, struct field_rig *fr, int degree,
			 double box_trans_m, double box_rot_rad, const double *bias_a, char *err,
			 size_t errlen);

/* True when pose lies in the box. */
bool field_poly_contains(const struct field_poly *fp, const double pose[AX_COUNT]);

/* W(pose) (N/A and N m/A, as field_rig_wrench_matrix()); false outside the box. RT-safe. */
bool field_poly_matrix(struct field_poly *fp, const double pose[AX_COUNT],
		       double W[AX_COUNT][MAGLEV_MAX_COILS]);

/* Contract with the currents i_b at pose q_b (and keep W(q_b)). RT-safe, about as costly
 * as two field_poly_matrix() calls: the plant binds once in a while, not every stage. */
void field_poly_bind(struct field_poly *fp, const double pose[AX_COUNT],
		     const double current_a[]);

/* The wrench W(q) i_b + W(q_b) (i - i_b) at pose q and currents i: force (N) and torque
 * about the platform origin (N m), both in maglev_base. Exact at the bound currents; the
 * change of the currents since the bind enters with W at the bind pose, an error of
 * (W(q) - W(q_b)) (i - i_b), about 50 N/m/A x |q - q_b| x |i - i_b|. False outside the
 * box or when the bind pose was (nothing written). RT-safe. */
bool field_poly_wrench(struct field_poly *fp, const double pose[AX_COUNT],
		       const double current_a[], double force_n[3], double torque_n_m[3]);

/* The magnetic potential energy sum_c i_c U_c(pose) (J; zero at the reference pose), whose
 * negative gradient the wrench is. For tests and tools; no allocation. */
double field_poly_energy(const struct field_poly *fp, const double pose[AX_COUNT],
			 const double current_a[]);

#endif
