/* params.c - the loader of the configuration tables (see params.h); each table sits beside
 * its module (rig.c, controller.c, loop.c, hw_sim.c, hw_socketcan.c). */
#include "maglev/params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int params_load(const struct param_table *table, void *obj, const struct param_source *src,
		char *err, size_t errlen)
{
	for (size_t i = 0; i < table->n; i++) {
		const struct param_desc *d = &table->desc[i];
		double *field = (double *)(void *)((char *)obj + d->offset);
		double v = d->def;
		int rc = src->get(src->ctx, d->key, &v);

		if (rc == MAGLEV_ENOENT) {
			if (isnan(d->def)) {
				snprintf(err, errlen, "%s: missing (%s)", d->key, d->unit);
				return MAGLEV_ENOENT;
			}
			v = d->def;
		} else if (rc != 0) {
			snprintf(err, errlen, "%s: not a number", d->key);
			return MAGLEV_EINVAL;
		}
		if (!isfinite(v)) {
			snprintf(err, errlen, "%s: must be finite", d->key);
			return MAGLEV_EINVAL;
		}
		if (v < d->min || v > d->max) {
			snprintf(err, errlen, "%s: %g is outside %g .. %g %s", d->key, v, d->min,
				 d->max, d->unit);
			return MAGLEV_ERANGE;
		}
		*field = v;
	}
	return 0;
}
