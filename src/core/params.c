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
		if (d->type == PARAM_BOOL && v != 0.0 && v != 1.0) {
			snprintf(err, errlen, "%s: must be true or false (or 1 or 0), not %g", d->key,
				 v);
			return MAGLEV_EINVAL;
		}
		if (d->type == PARAM_INT && v != floor(v)) {
			snprintf(err, errlen, "%s: must be a whole number, not %g", d->key, v);
			return MAGLEV_EINVAL;
		}
		if (v < d->min || v > d->max) {
			snprintf(err, errlen, "%s: %g is outside %g .. %g %s", d->key, v, d->min,
				 d->max, d->unit);
			return MAGLEV_ERANGE;
		}
		char *at = (char *)obj + d->offset;
		if (d->type == PARAM_BOOL) {
			const bool b = v != 0.0;
			memcpy(at, &b, sizeof(b));
		} else if (d->type == PARAM_INT) {
			const int i = (int)v; /* within min .. max, which an int holds */
			memcpy(at, &i, sizeof(i));
		} else {
			memcpy(at, &v, sizeof(v));
		}
	}
	return 0;
}

double params_value(const struct param_desc *d, const void *obj)
{
	const char *at = (const char *)obj + d->offset;
	if (d->type == PARAM_BOOL) {
		bool b;
		memcpy(&b, at, sizeof(b));
		return b ? 1.0 : 0.0;
	}
	if (d->type == PARAM_INT) {
		int i;
		memcpy(&i, at, sizeof(i));
		return i;
	}
	double v;
	memcpy(&v, at, sizeof(v));
	return v;
}
