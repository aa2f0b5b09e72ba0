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
		const int kind = t->rig->coil[j].kind;
		const struct winding *w = &t->rig->winding[kind];
		/* a current that is not one, or beyond the limit the backend clamps to, heats
		 * as the limit does: the estimate errs hot, never cold */
		const double lim = t->rig->params.kind[kind].current_limit_a;
		const double i = fabs(current_a[j]) <= lim ? current_a[j] : lim;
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
		if (!(p <= best)) { /* a NaN is the hottest: it lands */
			best = p;
			at = j;
			if (isnan(p))
				break;
		}
	}
	if (coil)
		*coil = at;
	return best;
}

double thermal_max_c(const struct thermal_est *t)
{
	double best = -INFINITY;
	for (int j = 0; j < t->n_coils; j++) {
		if (isnan(t->temp_c[j]))
			return NAN;
		best = fmax(best, t->temp_c[j]);
	}
	return best;
}
