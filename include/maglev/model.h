/* model.h - the rig's dynamics about its operating point, and the `paper` plant.
 *
 * struct lin_model is what the controller and estimator know of the rig: the generalised
 * inertia, the stiffness of each coil's magnet pair, the wrench per ampere of each coil, the
 * bias currents that carry the weight, and the current limits. model_paper_build() derives
 * it from the rig geometry with the paper's spring and force constants (Table 3, eqs.
 * (48)-(53) as corrected in PAPER_NOTES.md); a later field model fills the same struct from
 * its own linearisation.
 *
 * Wrenches are generalised forces in the paper's coordinates (N on X, Y, Z; N m on psi, phi,
 * theta); the model is the small-angle one of the paper.
 */
#ifndef MAGLEV_MODEL_H
#define MAGLEV_MODEL_H

#include "maglev/common.h"
#include "maglev/rig.h"

struct lin_model {
	int n_coils;
	double inertia[AX_COUNT];                     /* kg (X, Y, Z); kg m^2 (psi, phi, theta) */
	double damping[AX_COUNT];                     /* N s/m; N m s */
	double K_coil[MAGLEV_MAX_COILS][AX_COUNT][AX_COUNT]; /* stiffness of coil j at its bias */
	double K[AX_COUNT][AX_COUNT];                 /* sum of K_coil (and K_extra): wrench =
						       * -K q */
	double K_extra[AX_COUNT][AX_COUNT];           /* the stiffness beyond the coils' pairs
						       * (a calibration's stiffness_scale - 1 of
						       * theirs, ctl_model.h; zero otherwise): in
						       * K, not in K_coil or a W(q) */
	double B[AX_COUNT][MAGLEV_MAX_COILS];         /* wrench per ampere of coil j */
	double bias_a[MAGLEV_MAX_COILS];              /* operating-point currents */
	double limit_a[MAGLEV_MAX_COILS];             /* |current| never exceeds this */
	double gravity_w[AX_COUNT];                   /* weight as a generalised wrench */
	double bias_residual_w[AX_COUNT];             /* B bias + gravity: ~0 when balanced */
};

/* What every model shares, from the rig alone: inertia, damping, the weight and the current
 * limits; the rest of *m zeroed. Start-up only. */
void model_rigid_build(const struct rig *rig, struct lin_model *m);

/* Derive the paper's linear model from the rig (its biases: model_solve_bias(), whatever
 * rig/operating_point says: Table 3's constants hold only at the paper's). Start-up only. */
int model_paper_build(const struct rig *rig, struct lin_model *m, char *err, size_t errlen);

/* Bias currents from m->B: configured ones as given, the coils whose configured bias is -1
 * sharing the current that carries the weight; then bias_residual_w. Start-up only. */
int model_solve_bias(const struct rig *rig, struct lin_model *m, char *err, size_t errlen);

/* bias_residual_w = B bias_a + gravity_w. Start-up only. */
void model_bias_residual(const struct rig *rig, struct lin_model *m);

/* The currents that carry the weight (the whole wrench: B i + gravity = 0, all six rows)
 * with the least dissipation sum_j r_ohm[j] i_j^2 (issue 15: with all six axes under active
 * control no bias is needed for stiffness, and a bias beyond the weight's only heats):
 * i = -R^-1 B^T (B R^-1 B^T)^-1 gravity, R = diag(r_ohm). Reads m->B and m->gravity_w;
 * writes bias_a[m's coils]. MAGLEV_ESINGULAR when B R^-1 B^T is not positive definite (the
 * coils cannot make every wrench), MAGLEV_ERANGE (and why) when a current is beyond its
 * limit; MAGLEV_EINVAL when a resistance is not positive. Start-up only. */
int model_least_dissipation_bias(const struct rig *rig, const struct lin_model *m,
				 const double r_ohm[], double bias_a[], char *err, size_t errlen);

/* Each coil's bias held for good must settle below the insulation class (winding.h, in
 * still air at rig/winding/ambient_c): MAGLEV_ERANGE naming the first coil that does not,
 * with the current its winding can carry. Start-up only. */
int model_bias_heat_check(const struct rig *rig, const struct lin_model *m, char *err,
			  size_t errlen);

/* The magnetic and gravity wrench of the model at pose q (small angles) and coil currents:
 *   w = sum_j (i_j / bias_j) (-K_coil_j q) + B i + gravity - damping * v
 * (a coil's stiffness scales with its current; a coil without bias has none). RT-safe. */
void model_wrench(const struct lin_model *m, const double q[AX_COUNT], const double v[AX_COUNT],
		  const double current_a[], double w_out[AX_COUNT]);

/* Natural frequency (rad/s, > 0) or growth rate (rad/s, returned negative) of each decoupled
 * axis from the diagonal of K / inertia; used for the reports and tests. */
double model_axis_rate(const struct lin_model *m, int axis);

/* The wrench of the landing pads on the platform at pose q, velocity v (spring-damper
 * normal force with regularised Coulomb friction at each pad), and of the end stops that
 * bound its travel (MODEL_TRAVEL_*: the rig's 1-2 mm and 1-2 degrees; beyond them a stiff
 * spring-damper on that axis), so that a plant without control cannot leave the rig (the
 * paper's linear model, unstable sideways, would otherwise run off to infinity). RT-safe. */
#define MODEL_TRAVEL_TRANS_M 2.5e-3
#define MODEL_TRAVEL_ROT_RAD 0.05
void model_contact_wrench(const struct rig *rig, const double q[AX_COUNT],
			  const double v[AX_COUNT], double w_out[AX_COUNT]);

/* Pose at which the platform rests on its pads with zero load (Z of the highest pad
 * contact; other axes zero). */
double model_landed_z_m(const struct rig *rig);

/* The smallest height of a landing foot over its pad at pose q (m; negative: in contact),
 * and which pad (*which, may be NULL). The workspace is a box in the six coordinates;
 * where z is low and the platform tilted, a corner of it comes down onto a pad inside that
 * box. RT-safe. */
double model_pad_gap_min_m(const struct rig *rig, const double q[AX_COUNT], int *which);

#endif
