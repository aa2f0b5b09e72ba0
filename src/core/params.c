/* params.c - the loader of the configuration tables (see params.h); each table sits beside
 * its module (rig.c, controller.c, loop.c, hw_sim.c, hw_socketcan.c). */
#include "maglev/params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const char *params_enum_name(const struct param_desc *d, int v)
{
	return v >= d->min && v <= d->max ? d->names[v] : "?";
}

/* "a, b or c": the names of enum entry d, for messages. */
static void enum_list(const struct param_desc *d, char *buf, size_t len)
{
	size_t at = 0;
	buf[0] = '\0';
	for (int k = 0; d->names[k] && at < len; k++) {
		const char *sep = k == 0 ? "" : d->names[k + 1] ? ", " : " or ";
		int n = snprintf(buf + at, len - at, "%s%s", sep, d->names[k]);
		if (n < 0)
			break;
		at += (size_t)n;
	}
}

/* An enum entry: its name from the source's string (the default when absent). */
static int load_enum(const struct param_desc *d, void *obj, const struct param_source *src,
		     char *err, size_t errlen)
{
	char name[64], list[128];
	int v = -1;
	int rc = src->get_str ? src->get_str(src->ctx, d->key, name, sizeof(name)) : MAGLEV_ENOENT;

	enum_list(d, list, sizeof(list));
	if (rc == MAGLEV_ENOENT) {
		if (isnan(d->def))
			return maglev_errf(err, errlen, MAGLEV_ENOENT, "%s: missing (%s)", d->key,
					   list);
		if (!(d->def >= d->min && d->def <= d->max)) /* (a table's own error) */
			return maglev_errf(err, errlen, MAGLEV_ERANGE, "%s: no default name %g",
					   d->key, d->def);
		v = (int)d->def;
	} else if (rc == MAGLEV_ERANGE) {
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: too long for a name (%s)",
				   d->key, list);
	} else if (rc != 0) {
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: must be a string (%s)", d->key,
				   list);
	} else {
		v = -1;
		for (int k = 0; d->names[k]; k++)
			if (strcmp(name, d->names[k]) == 0)
				v = k;
		if (v < 0)
			return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: '%.32s' is not %s (%s)",
					   d->key, name, d->unit, list);
	}
	memcpy((char *)obj + d->offset, &v, sizeof(v));
	return 0;
}

/* A list entry: every element its default when absent, else the source's list, each
 * element finite and within the range. */
static int load_list(const struct param_desc *d, void *obj, const struct param_source *src,
		     char *err, size_t errlen)
{
	double v[PARAMS_LIST_MAX];
	int n = 0, rc;

	if (d->count <= 0 || d->count > PARAMS_LIST_MAX) /* (a table's own error) */
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "%s: a list of %d", d->key,
				   d->count);
	rc = src->get_list ? src->get_list(src->ctx, d->key, v, d->count, &n) : MAGLEV_ENOENT;
	if (rc == MAGLEV_ENOENT && !src->get_list) {
		/* a source without lists: a scalar there is a mistake, not an absence */
		double one;
		if (src->get(src->ctx, d->key, &one) != MAGLEV_ENOENT)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s: must be a list of at most %d numbers", d->key,
					   d->count);
	}
	if (rc == MAGLEV_ENOENT) {
		if (isnan(d->def))
			return maglev_errf(err, errlen, MAGLEV_ENOENT, "%s: missing (a list, %s)",
					   d->key, d->unit);
		n = 0;
		for (int k = 0; k < d->count; k++)
			v[k] = d->def;
	} else if (rc == MAGLEV_ERANGE) {
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "%s: more than %d values", d->key,
				   d->count);
	} else if (rc != 0) {
		if (n < 0)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s: must be a list of at most %d numbers, e.g. [1, 2]",
					   d->key, d->count);
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s[%d]: not a number", d->key, n);
	} else {
		for (int k = n; k < d->count; k++)
			v[k] = d->def;
	}
	for (int k = 0; k < n; k++) {
		if (!isfinite(v[k]))
			return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s[%d]: must be finite",
					   d->key, k);
		if (v[k] < d->min || v[k] > d->max)
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "%s[%d]: %g is outside %g .. %g%s%s", d->key, k, v[k],
					   d->min, d->max, strcmp(d->unit, "1") ? " " : "",
					   strcmp(d->unit, "1") ? d->unit : "");
	}
	memcpy((char *)obj + d->offset, v, (size_t)d->count * sizeof(double));
	memcpy((char *)obj + d->count_offset, &n, sizeof(n));
	return 0;
}

int params_load(const struct param_table *table, void *obj, const struct param_source *src,
		char *err, size_t errlen)
{
	for (size_t i = 0; i < table->n; i++) {
		const struct param_desc *d = &table->desc[i];
		if (d->count > 0) {
			int rc = load_list(d, obj, src, err, errlen);
			if (rc)
				return rc;
			continue;
		}
		if (d->type == PARAM_ENUM) {
			int rc = load_enum(d, obj, src, err, errlen);
			if (rc)
				return rc;
			continue;
		}
		double v = d->def;
		int rc = src->get(src->ctx, d->key, &v);

		if (rc == MAGLEV_ENOENT) {
			if (isnan(d->def)) {
				snprintf(err, errlen, "%s: missing (%s)", d->key, d->unit);
				return MAGLEV_ENOENT;
			}
			v = d->def;
		} else if (rc != 0) {
			int n;
			double one;
			const bool list = src->get_list &&
					  src->get_list(src->ctx, d->key, &one, 1, &n) != MAGLEV_EINVAL;
			snprintf(err, errlen, "%s: not a number%s", d->key, list ? " (a list)" : "");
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
			snprintf(err, errlen, "%s: must be a whole number, not %.17g", d->key, v);
			return MAGLEV_EINVAL;
		}
		if (v < d->min || v > d->max) {
			/* (a ratio's unit, "1", is left out) */
			snprintf(err, errlen, "%s: %g is outside %g .. %g%s%s", d->key, v, d->min,
				 d->max, strcmp(d->unit, "1") ? " " : "",
				 strcmp(d->unit, "1") ? d->unit : "");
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
	if (d->type == PARAM_INT || d->type == PARAM_ENUM) {
		int i;
		memcpy(&i, at, sizeof(i));
		return i;
	}
	double v;
	memcpy(&v, at, sizeof(v));
	return v;
}
