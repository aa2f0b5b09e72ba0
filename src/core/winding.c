/* winding.c - a coil's winding from its turns and window, and its heat (see winding.h). */
#include "maglev/winding.h"

#include <math.h>

static bool pos(double x)
{
	return x > 0.0 && isfinite(x);
}

int winding_derive(double turns, double inner_d_m, double outer_d_m, double length_m,
		   const struct winding_params *wp, struct winding *w, char *err, size_t errlen)
{
	*w = (struct winding){0};
	if (!pos(turns) || !(inner_d_m >= 0.0) || !pos(outer_d_m) || !(outer_d_m > inner_d_m) ||
	    !pos(length_m))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "winding: turns and the coil's diameters and length must be "
				   "positive numbers, outer above inner");
	if (!pos(wp->fill_factor) || wp->fill_factor > WINDING_FILL_MAX)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "rig/winding/fill_factor: %g is not in (0, %.1f] (a layer "
				   "winding of round wire: 0.7; orthocyclic: 0.9 at the most)",
				   wp->fill_factor, WINDING_FILL_MAX);
	if (!pos(wp->heat_transfer_w_per_m2_k) || !isfinite(wp->ambient_c) ||
	    !isfinite(wp->insulation_max_c) || !(wp->insulation_max_c > wp->ambient_c))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "rig/winding: heat_transfer_w_per_m2_k must be > 0, "
				   "insulation_max_c above ambient_c");
	const double depth = 0.5 * (outer_d_m - inner_d_m), mean_d = 0.5 * (outer_d_m + inner_d_m);
	w->window_m2 = depth * length_m;
	w->copper_per_turn_m2 = wp->fill_factor * w->window_m2 / turns;
	w->wire_d_m = sqrt(4.0 * w->copper_per_turn_m2 / MAGLEV_PI);
	w->wire_length_m = turns * MAGLEV_PI * mean_d;
	w->r20_ohm = WINDING_RHO_CU_20C_OHM_M * w->wire_length_m / w->copper_per_turn_m2;
	w->ohm_per_a_turn2 = w->r20_ohm / (turns * turns);
	/* Wheeler: L = 31.6e-6 N^2 a^2 / (6 a + 9 b + 10 c), a mean radius, b length, c depth
	 * (all in m, L in H) */
	const double a = 0.5 * mean_d;
	w->inductance_h = 31.6e-6 * turns * turns * a * a / (6.0 * a + 9.0 * length_m + 10.0 * depth);
	w->heat_capacity_j_per_k = WINDING_CP_CU_J_PER_KG_K * WINDING_DENSITY_CU_KG_M3 *
				   w->copper_per_turn_m2 * w->wire_length_m;
	w->surface_m2 = MAGLEV_PI * outer_d_m * length_m +
			2.0 * 0.25 * MAGLEV_PI * (outer_d_m * outer_d_m - inner_d_m * inner_d_m);
	w->r_th_k_per_w = 1.0 / (wp->heat_transfer_w_per_m2_k * w->surface_m2);
	return 0;
}

int winding_of_wire(double turns, double inner_d_m, double outer_d_m, double length_m,
		    double wire_d_m, const struct winding_params *wp, struct winding *w, char *err,
		    size_t errlen)
{
	int rc = winding_derive(turns, inner_d_m, outer_d_m, length_m, wp, w, err, errlen);
	if (rc || wire_d_m == 0.0)
		return rc;
	if (!pos(wire_d_m))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "wire_d_m: %g is not a diameter (0: derived from the window)",
				   wire_d_m);
	const double depth = 0.5 * (outer_d_m - inner_d_m);
	if (!(wire_d_m <= depth && wire_d_m <= length_m))
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "wire_d_m: %.3f mm is thicker than the winding (%.3f mm deep, "
				   "%.3f mm long)",
				   1e3 * wire_d_m, 1e3 * depth, 1e3 * length_m);
	const double copper = 0.25 * MAGLEV_PI * wire_d_m * wire_d_m;
	const double fill = turns * copper / w->window_m2;
	if (fill > WINDING_FILL_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "wire_d_m: %.0f turns of %.3f mm wire need %.1f mm^2 of copper, "
				   "%.*f of the %.1f mm^2 window (at most %.1f): the winding cannot be "
				   "wound (a wire that fills %.2f of it: %.3f mm; 0 derives it)",
				   turns, 1e3 * wire_d_m, 1e6 * turns * copper,
				   fill < 0.95 ? 3 : 2, fill, /* 0.905 is not "0.90 (at most 0.9)" */
				   1e6 * w->window_m2, WINDING_FILL_MAX, wp->fill_factor,
				   1e3 * w->wire_d_m);
	w->copper_per_turn_m2 = copper;
	w->wire_d_m = wire_d_m;
	w->r20_ohm = WINDING_RHO_CU_20C_OHM_M * w->wire_length_m / copper;
	w->ohm_per_a_turn2 = w->r20_ohm / (turns * turns);
	w->heat_capacity_j_per_k =
		WINDING_CP_CU_J_PER_KG_K * WINDING_DENSITY_CU_KG_M3 * copper * w->wire_length_m;
	return 0;
}

double winding_fill_of_wire(double turns, double wire_d_m, double inner_d_m, double outer_d_m,
			    double length_m)
{
	const double window = 0.5 * (outer_d_m - inner_d_m) * length_m;
	return turns * 0.25 * MAGLEV_PI * wire_d_m * wire_d_m / window;
}

double winding_resistance_ohm(const struct winding *w, double temp_c)
{
	return w->r20_ohm * (1.0 + WINDING_ALPHA_CU_PER_K * (temp_c - 20.0));
}

int winding_steady_state(const struct winding *w, const struct winding_params *wp,
			 double current_a, double *temp_c, double *power_w)
{
	/* T - Ta = I^2 R20 (1 + alpha (T - 20)) Rth: linear in T */
	const double g = current_a * current_a * w->r20_ohm * w->r_th_k_per_w; /* K at 20 C */
	const double den = 1.0 - WINDING_ALPHA_CU_PER_K * g;
	if (!(den > 0.0)) {
		*temp_c = INFINITY;
		*power_w = INFINITY;
		return MAGLEV_ERANGE;
	}
	*temp_c = wp->ambient_c + g * (1.0 + WINDING_ALPHA_CU_PER_K * (wp->ambient_c - 20.0)) / den;
	*power_w = current_a * current_a * winding_resistance_ohm(w, *temp_c);
	return 0;
}

double winding_continuous_current_a(const struct winding *w, const struct winding_params *wp)
{
	/* I^2 R(T_max) R_th = T_max - T_a */
	const double dt = wp->insulation_max_c - wp->ambient_c;
	return sqrt(dt / (winding_resistance_ohm(w, wp->insulation_max_c) * w->r_th_k_per_w));
}

double winding_heating_k_per_s(const struct winding *w, const struct winding_params *wp,
			       double temp_c, double current_a)
{
	const double p_w = current_a * current_a * winding_resistance_ohm(w, temp_c);
	return (p_w - (temp_c - wp->ambient_c) / w->r_th_k_per_w) / w->heat_capacity_j_per_k;
}

double winding_thermal_step(const struct winding *w, const struct winding_params *wp,
			    double temp_c, double current_a, double dt_s)
{
	/* C dT/dt = i^2 R20 (1 + alpha (T - 20)) - (T - Ta) / R_th is linear in T:
	 * dT/dt = c0 + k T, so over dt at a constant current T += (c0 + k T) expm1(k dt) / k */
	const double g = current_a * current_a * w->r20_ohm, C = w->heat_capacity_j_per_k;
	const double k = (g * WINDING_ALPHA_CU_PER_K - 1.0 / w->r_th_k_per_w) / C;
	const double c0 = (g * (1.0 - 20.0 * WINDING_ALPHA_CU_PER_K) + wp->ambient_c / w->r_th_k_per_w) / C;
	const double x = k * dt_s;
	const double f = fabs(x) < 1e-9 ? dt_s * (1.0 + 0.5 * x) : expm1(x) / k;
	return temp_c + (c0 + k * temp_c) * f;
}
