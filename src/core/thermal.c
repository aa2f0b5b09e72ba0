/* thermal.c - the coils' temperatures, estimated (see thermal.h). */
#include "maglev/thermal.h"

#include <math.h>

void thermal_init(struct thermal_est *t, const struct rig *rig)
{
	*t = (struct thermal_est){.n_coils = rig->n_coils, .rig = rig};
	for (int j = 0; j < rig->n_coils; j++)
		t->temp_c[j] = rig->params.winding.start_c;
}

void thermal_step(struct thermal_est *t, const double current_a[], double dt_s)
{
	const struct winding_params *wp = &t->rig->params.winding;
	for (int j = 0; j < t->n_coils; j++) {
		const struct winding *w = &t->rig->winding[t->rig->coil[j].kind];
		const double i = current_a[j];
		t->temp_c[j] = winding_thermal_step(w, wp, t->temp_c[j], i, dt_s);
		t->rate_k_per_s[j] = winding_heating_k_per_s(w, wp, t->temp_c[j], i);
	}
}

double thermal_predicted_max_c(const struct thermal_est *t, double horizon_s, int *coil)
{
	double best = -INFINITY;
	int at = 0;
	for (int j = 0; j < t->n_coils; j++) {
		const double r = t->rate_k_per_s[j];
		const double p = t->temp_c[j] + (r > 0.0 ? r * horizon_s : 0.0);
		if (p > best) {
			best = p;
			at = j;
		}
	}
	if (coil)
		*coil = at;
	return best;
}
