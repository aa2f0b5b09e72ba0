/* field.h - magnetic field of the rig's air-core coils and the force and torque on its
 * permanent magnets, from first principles (issue 3, first part).
 *
 * A coil is a thick solenoid: its field is the sum of exact circular-loop fields (complete
 * elliptic integrals) over a Gauss-Legendre quadrature of the winding cross-section, with
 * the turns spread uniformly over it. A magnet is a uniformly magnetised solid cylinder
 * (magnetic charges sigma = +-Br/mu0 on its two end faces), or, as a named approximation, a
 * stack of thin dipole layers along its axis (the paper's method) with the moment Br V / mu0.
 * The force on a dipole m is grad(m . B) = G m (G_ij = dB_i/dx_j, symmetric since
 * curl B = 0) and its torque m x B.
 * Coordinates of a coil are its own frame: z along the coil axis, origin at its centre.
 * Everything is SI. The evaluation functions allocate nothing and may run in the cycle.
 */
#ifndef MAGLEV_FIELD_H
#define MAGLEV_FIELD_H

#include "maglev/common.h"

#define FIELD_MU0 (4e-7 * MAGLEV_PI) /* T m / A (the paper's value) */
#define FIELD_MAX_QUAD 64
#define FIELD_MAX_LAYERS 32

/* Complete elliptic integrals K(m) and E(m) of parameter m = k^2, 0 <= m < 1 (AGM). */
void field_ellip_ke(double m, double *K, double *E);

/* Field (T) of one circular loop of radius a_m carrying current_a, at (rho_m, z_m) in the
 * loop's cylindrical coordinates (loop in the plane z = 0, centred on the axis). */
void field_loop(double a_m, double current_a, double rho_m, double z_m, double *brho_t,
		double *bz_t);

/* A thick solenoid and its quadrature. */
struct field_coil {
	double r_in_m, r_out_m, length_m, turns;
	int nr, nz;
	double r_m[FIELD_MAX_QUAD], wr[FIELD_MAX_QUAD];  /* radial nodes and weights */
	double z_m[FIELD_MAX_QUAD], wz[FIELD_MAX_QUAD];  /* axial nodes and weights */
};

/* inner/outer diameter, length, turns; nr x nz quadrature nodes (1..FIELD_MAX_QUAD).
 * Start-up only. */
int field_coil_init(struct field_coil *c, double inner_d_m, double outer_d_m, double length_m,
		    double turns, int nr, int nz);

/* Field (T) at point p_m (coil frame, Cartesian) for current_a. */
void field_coil_b(const struct field_coil *c, double current_a, const double p_m[3],
		  double b_t[3]);

/* Field and its gradient G_ij = dB_i/dx_j (T/m) at p_m, by central differences of step
 * h_m (0: a default of 1e-6 m, well inside the smooth region off the winding). */
void field_coil_grad(const struct field_coil *c, double current_a, const double p_m[3],
		     double h_m, double b_t[3], double G[3][3]);

/* On-axis field of the solenoid by the paper's eq. (7), with its misprint corrected
 * (PAPER_NOTES.md item 5: the second logarithm has l - 2z). */
double field_coil_axis_bz_eq7(const struct field_coil *c, double current_a, double z_m);

#define FIELD_MAX_FACE_ANGLES 64

/* How a magnet is modelled. */
enum field_magnet_model {
	/* n_layers dipoles along the axis, each at the centre of an equal slice (1 layer: a
	 * single dipole at the centre). Ignores the magnet's radius: an approximation, kept
	 * for comparison (issue 15). */
	FIELD_MAGNET_DIPOLE_LINE,
	/* A uniformly magnetised solid cylinder: magnetic charge sigma = +Br/mu0 on the face
	 * the magnetisation points out of and -Br/mu0 on the other, force = sum over the faces
	 * of integral sigma B dA and torque about the centre = integral r x sigma B dA. Exact
	 * for uniform magnetisation in a field that is source-free in the magnet's volume (the
	 * magnet off the winding), up to the faces' quadrature: Gauss-Legendre in the radius
	 * (n_face_r nodes, weight r dr) times the trapezoidal rule in the angle (n_face_t
	 * nodes, spectrally accurate for a periodic integrand). */
	FIELD_MAGNET_SOLID,
	FIELD_MAGNET_MODEL_COUNT
};

/* The models' names, in enum order (a parameter table's names: params.h's PARAM_ENUM). */
#define FIELD_MAGNET_MODEL_NAMES {"dipole_line", "solid", NULL}
const char *field_magnet_model_name(enum field_magnet_model m);

struct field_magnet {
	enum field_magnet_model model;
	double moment_am2; /* total Br V / mu0 */
	double radius_m, length_m;
	/* dipole line */
	int n_layers;
	double layer_pos_m[FIELD_MAX_LAYERS]; /* along the magnet axis from its centre */
	/* solid: a face's nodes; each carries sigma (A/m) times its area (m^2) in face_q */
	double sigma_a_per_m;
	int n_face_r, n_face_t;
	double face_r_m[FIELD_MAX_QUAD], face_q_am[FIELD_MAX_QUAD]; /* radius, sigma w_r w_t */
	double face_cos[FIELD_MAX_FACE_ANGLES], face_sin[FIELD_MAX_FACE_ANGLES];
};

/* A dipole line of n_layers (1..FIELD_MAX_LAYERS). Start-up only. */
int field_magnet_init(struct field_magnet *mg, double diameter_m, double length_m, double br_t,
		      int n_layers);

/* A solid cylinder, n_face_r (1..FIELD_MAX_QUAD) x n_face_t (3..FIELD_MAX_FACE_ANGLES)
 * nodes per face. Start-up only. */
int field_magnet_init_solid(struct field_magnet *mg, double diameter_m, double length_m,
			    double br_t, int n_face_r, int n_face_t);

/* A solid magnet's face nodes (2 n_face_r n_face_t of them) with the magnet's axis u: the
 * frame across the axis (field_solid_frame), then node k's offset from the magnet's centre
 * (arm) and its charge in A m (returned): the north face (+L/2 along u) +sigma times the
 * node's area, the south one -sigma. RT-safe. */
void field_solid_frame(const double u[3], double e[2][3]);
double field_solid_node(const struct field_magnet *mg, const double u[3], const double e[2][3],
			int k, double arm[3]);

/* Either model: n is the layers of a dipole line, or the radial nodes of a solid's faces
 * (with FIELD_SOLID_ANGLES_PER_R x n angles, at most FIELD_MAX_FACE_ANGLES). */
#define FIELD_SOLID_ANGLES_PER_R 3
int field_magnet_init_model(struct field_magnet *mg, enum field_magnet_model model,
			    double diameter_m, double length_m, double br_t, int n);

/* The n that field_magnet_init_model() takes for model: of a configuration's layers and
 * face nodes, the one the model uses. */
int field_magnet_nodes(enum field_magnet_model model, int layers, int face_nodes);

/* Force (N) and torque about the magnet's centre (N m) on magnet mg with centre p_m and
 * unit axis u (both in coil c's frame) from coil c carrying current_a. */
void field_magnet_wrench(const struct field_coil *c, double current_a,
			 const struct field_magnet *mg, const double p_m[3], const double u[3],
			 double force_n[3], double torque_n_m[3]);

#endif
