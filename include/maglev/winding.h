/* winding.h - a coil's winding from its turns and window, and the heat it makes (issue 15).
 *
 * The window is the winding's cross-section, (D_out - D_in) / 2 x length. With a fill
 * factor k (copper over window: 0.7 for a layer winding of round wire, 0.9 the ideal
 * orthocyclic ceiling) each turn has k A_w / N of copper, which gives the bare wire's
 * diameter and the resistance rho N pi D_mean / (k A_w / N). Whatever the gauge, a window
 * carrying N I ampere-turns dissipates rho (N I)^2 pi D_mean / (k A_w). The inductance is
 * Wheeler's multilayer formula. Copper's resistance rises 0.393 %/K.
 *
 * Thermally a coil is one lump: the copper's heat capacity, and a thermal resistance to
 * ambient through its outer mantle and end faces, 1 / (h S) with h for natural convection
 * and radiation in still air (rig/winding/heat_transfer_w_per_m2_k). The steady state at a
 * current I solves T - T_a = I^2 R20 (1 + alpha (T - 20 C)) R_th, which has a solution
 * only while alpha I^2 R20 R_th < 1 (above, the heating outruns the cooling: a thermal
 * runaway).
 *
 * Start-up and tools, except winding_heating_k_per_s() and winding_thermal_step(), which are
 * RT-safe.
 */
#ifndef MAGLEV_WINDING_H
#define MAGLEV_WINDING_H

#include <stddef.h>

#include "maglev/common.h"

#define WINDING_RHO_CU_20C_OHM_M 1.72e-8 /* annealed copper at 20 C */
#define WINDING_ALPHA_CU_PER_K 0.00393   /* its temperature coefficient near 20 C */
#define WINDING_CP_CU_J_PER_KG_K 385.0
#define WINDING_DENSITY_CU_KG_M3 8960.0
#define WINDING_FILL_MAX 0.9             /* orthocyclic round wire: the ceiling */

/* rig/winding/: what every winding of the rig shares */
struct winding_params {
	double fill_factor;              /* copper over window (0.7: a layer winding) */
	double insulation_max_c;         /* the insulation class (B: 130 C) */
	double ambient_c;
	double heat_transfer_w_per_m2_k; /* to ambient, per area of mantle and end faces */
	double start_c;                  /* the windings at start-up (the simulated rig's, and
					  * the core's estimate's first value) */
};

struct winding {
	double window_m2;
	double copper_per_turn_m2;   /* k A_w / N */
	double wire_d_m;             /* the bare round wire that fills it */
	double wire_length_m;        /* N pi D_mean */
	double r20_ohm;              /* at 20 C */
	double inductance_h;         /* Wheeler */
	double heat_capacity_j_per_k;
	double surface_m2;           /* outer mantle and the two end faces */
	double r_th_k_per_w;         /* to ambient */
	double ohm_per_a_turn2;      /* dissipation per (ampere-turn)^2 at 20 C: r20 / N^2 */
};

/* The winding of N turns in a coil of inner and outer diameter and length. MAGLEV_EINVAL
 * with the reason for a geometry or parameter that is not one (NaN, an empty window, a
 * fill factor outside (0, WINDING_FILL_MAX]). */
int winding_derive(double turns, double inner_d_m, double outer_d_m, double length_m,
		   const struct winding_params *wp, struct winding *w, char *err, size_t errlen);

/* The same with a given bare wire (0: the one winding_derive() finds). MAGLEV_ERANGE, with
 * the copper it needs and the wire that would fit, when it fills more than
 * WINDING_FILL_MAX of the window: such a winding cannot be wound. */
int winding_of_wire(double turns, double inner_d_m, double outer_d_m, double length_m,
		    double wire_d_m, const struct winding_params *wp, struct winding *w, char *err,
		    size_t errlen);

/* The copper area N turns of bare wire_d_m need, over the window: fits when at most
 * WINDING_FILL_MAX. */
double winding_fill_of_wire(double turns, double wire_d_m, double inner_d_m, double outer_d_m,
			    double length_m);

/* R at temp_c. */
double winding_resistance_ohm(const struct winding *w, double temp_c);

/* The steady-state temperature (C) at a constant current and its dissipation (W, at that
 * temperature). MAGLEV_ERANGE when there is none (thermal runaway), *temp_c = INFINITY. */
int winding_steady_state(const struct winding *w, const struct winding_params *wp,
			 double current_a, double *temp_c, double *power_w);

/* The largest constant current whose steady state is at the insulation class (A). */
double winding_continuous_current_a(const struct winding *w, const struct winding_params *wp);

/* The rate at which a winding at temp_c heats at current_a (K/s; negative: it cools):
 * (i^2 R(T) - (T - T_a) / R_th) / C. RT-safe. */
double winding_heating_k_per_s(const struct winding *w, const struct winding_params *wp,
			       double temp_c, double current_a);

/* The winding's temperature after dt_s at a constant current_a from temp_c: the lumped
 * heat equation solved exactly over the step (it is linear in T), so any step is stable
 * and a thermal runaway grows as it would. RT-safe. */
double winding_thermal_step(const struct winding *w, const struct winding_params *wp,
			    double temp_c, double current_a, double dt_s);

#endif
