/* inject.c - a fault injection in words (see inject.h). */
#include "maglev/app/inject.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Append to buf (len bytes, always terminated; what does not fit is cut). */
static void append(char *buf, size_t len, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void append(char *buf, size_t len, const char *fmt, ...)
{
	const size_t at = strlen(buf);
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(buf + at, len - at, fmt, ap);
	va_end(ap);
}

/* "; label: a, b" appended to buf for the names of the bits of mask (of n sensors or
 * coils), nothing when none is set. */
static void add_names(char *buf, size_t len, const char *label, uint32_t mask, int n,
		      const struct rig *rig, bool coils)
{
	bool first = true;

	for (int k = 0; k < n; k++) {
		if (!(mask & (1u << k)))
			continue;
		if (first)
			append(buf, len, "%s%s: ", buf[0] ? "; " : "", label);
		append(buf, len, "%s%s", first ? "" : ", ",
		       coils ? rig->coil[k].name : rig->sensor[k].name);
		first = false;
	}
}

bool inject_describe(const struct sim_faults *f, const struct rig *rig, char *buf,
		     size_t len)
{
	const int ns = rig->n_sensors, nc = rig->n_coils;
	char label[96];

	buf[0] = '\0';
	add_names(buf, len, "silent sensors", f->silent_mask, ns, rig, false);
	add_names(buf, len, "stuck sensors", f->stuck_mask, ns, rig, false);
	snprintf(label, sizeof(label), "noisy sensors (x%f)", f->noise_factor);
	add_names(buf, len, label, f->noisy_mask, ns, rig, false);
	snprintf(label, sizeof(label), "sensors offset by %f um", 1e6 * f->offset_m);
	add_names(buf, len, label, f->offset_mask, ns, rig, false);
	if (f->sample_loss > 0.0)
		append(buf, len, "%ssensor samples lost: %f %%", buf[0] ? "; " : "",
		       100.0 * f->sample_loss);
	add_names(buf, len, "amplifiers over-temperature", f->amp_overtemp_mask, nc, rig, true);
	add_names(buf, len, "amplifiers over-current (off)", f->amp_overcurrent_mask, nc, rig,
		  true);
	if (buf[0])
		return true;
	snprintf(buf, len, "no fault injected: every sensor answers");
	return false;
}

int inject_post(struct bench *b, struct sim_faults *f, bool *any, char *msg, size_t len)
{
	*any = false;
	if (!b->sim_open)
		return maglev_errf(msg, len, MAGLEV_EINVAL,
				   "fault injection is the simulated rig's (~backend: sim); on the CAN "
				   "backend, use maglev_rig_emulator's fault options");
	if (!f->noisy_mask)
		f->noise_factor = 1.0;
	const int rc = bench_sim_faults(b, f, msg, len);
	if (rc)
		return rc;
	*any = inject_describe(f, &b->cfg.rig, msg, len);
	return 0;
}
