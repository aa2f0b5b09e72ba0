/* heat_memory.c - the windings' heat across restarts (see heat_memory.h). */
#define _POSIX_C_SOURCE 200809L
#include "maglev/app/heat_memory.h"

#include "maglev/app/bench.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAGIC "maglev_bench coil temperatures 1"
_Static_assert(MAGLEV_NAME_LEN == 32, "the sscanf width below");

double heat_memory_cooled_c(const struct rig *rig, int coil, double from_c, double t_s)
{
	const struct winding_params *wp = &rig->params.winding;
	const double t = t_s > 0.0 ? t_s : 0.0; /* a clock set back: no cooling */
	/* the winding's own law at no current: Newton's cooling, stepped exactly */
	const double cooled = winding_thermal_step(&rig->winding[rig->coil[coil].kind], wp,
						   from_c, 0.0, t);
	return cooled > wp->start_c ? cooled : wp->start_c;
}

static int fail(char *err, size_t errlen, const char *path, int line, const char *what)
{
	snprintf(err, errlen,
		 "%s: line %d: %s (a file of the coils' temperatures, heat_memory.h; delete it if "
		 "the coils are known to be at the ambient)",
		 path, line, what);
	return MAGLEV_EINVAL;
}

int heat_memory_load(const char *path, const struct rig *rig, double now_unix_s,
		     double temp_c[], char *note, size_t notelen, char *err, size_t errlen)
{
	static char text[HEAT_MEMORY_MAX_BYTES + 1]; /* start-up only: not reentrant */
	bool named[MAGLEV_MAX_COILS] = {false};

	for (int j = 0; j < rig->n_coils; j++)
		temp_c[j] = rig->params.winding.start_c;
	if (notelen)
		note[0] = '\0';
	FILE *f = fopen(path, "r");
	if (!f) {
		if (errno == ENOENT)
			return 1;
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		return MAGLEV_ESYS;
	}
	const size_t n = fread(text, 1, sizeof(text), f);
	const bool bad = ferror(f);
	fclose(f);
	if (bad)
		return fail(err, errlen, path, 0, "could not be read");
	if (n > HEAT_MEMORY_MAX_BYTES)
		return fail(err, errlen, path, 0, "longer than any such file");
	text[n] = '\0';
	if (memchr(text, '\0', n))
		return fail(err, errlen, path, 0, "not text");
	double saved = NAN, saved_c[MAGLEV_MAX_COILS];
	int line = 0, found = 0;
	for (char *next, *l = text; *l; l = next) {
		line++;
		next = strchr(l, '\n');
		if (next)
			*next++ = '\0';
		else
			next = l + strlen(l);
		if (line == 1) {
			if (strcmp(l, MAGIC))
				return fail(err, errlen, path, 1, "not \"" MAGIC "\"");
			continue;
		}
		char name[MAGLEV_NAME_LEN + 1], rest; /* (%32s: MAGLEV_NAME_LEN) */
		double v;
		if (sscanf(l, "%32s %lf %c", name, &v, &rest) != 2 || !isfinite(v))
			return fail(err, errlen, path, line, "not a name and a number");
		if (line == 2) {
			if (strcmp(name, "saved_unix_s") || !(v > 0.0))
				return fail(err, errlen, path, 2, "not saved_unix_s and a time");
			saved = v;
			continue;
		}
		if (!(v >= -100.0 && v <= 1000.0))
			return fail(err, errlen, path, line, "a temperature beyond -100 .. 1000 C");
		for (int j = 0; j < rig->n_coils; j++)
			if (!strcmp(name, rig->coil[j].name)) {
				if (named[j])
					return fail(err, errlen, path, line, "a coil named twice");
				named[j] = true;
				saved_c[j] = v;
				found++;
			}
	}
	if (!isfinite(saved))
		return fail(err, errlen, path, line, "no saved_unix_s");
	if (!found)
		return fail(err, errlen, path, line, "names no coil of this rig");
	double hot_c = -1e300, hot_then_c = 0.0;
	int hot = -1;
	for (int j = 0; j < rig->n_coils; j++) {
		if (!named[j])
			continue;
		temp_c[j] = heat_memory_cooled_c(rig, j, saved_c[j], now_unix_s - saved);
		if (temp_c[j] > hot_c)
			hot_c = temp_c[j], hot_then_c = saved_c[j], hot = j;
	}
	snprintf(note, notelen,
		 "the coils' temperatures from %s, saved %.0f s ago: %s was at %.1f C, cooled "
		 "since to %.1f C (the hottest; %d of %d coils named)",
		 path, now_unix_s > saved ? now_unix_s - saved : 0.0, rig->coil[hot].name,
		 hot_then_c, hot_c, found, rig->n_coils);
	return 0;
}

int heat_memory_save(const char *path, const struct rig *rig, const double temp_c[],
		     const double prev_c[], double now_unix_s, char *err, size_t errlen)
{
	char tmp[4096];
	if (snprintf(tmp, sizeof(tmp), "%s.tmp", path) >= (int)sizeof(tmp)) {
		snprintf(err, errlen, "%.200s...: a path too long", path);
		return MAGLEV_EINVAL;
	}
	FILE *f = fopen(tmp, "w");
	if (!f && errno == ENOENT) { /* its directory ($ROS_HOME/maglev) is made once */
		char dir[4096];
		snprintf(dir, sizeof(dir), "%s", path);
		char *slash = strrchr(dir, '/');
		if (slash && slash != dir) {
			*slash = '\0';
			if (mkdir(dir, 0755) == 0 || errno == EEXIST)
				f = fopen(tmp, "w");
		}
	}
	if (!f) {
		snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
		return MAGLEV_ESYS;
	}
	fprintf(f, MAGIC "\nsaved_unix_s %.3f\n", now_unix_s);
	for (int j = 0; j < rig->n_coils; j++) {
		double t = temp_c[j];
		if (prev_c && t > prev_c[j])
			t += t - prev_c[j]; /* the next period's heating, were we to die first */
		/* a temperature that is not a number is saved as the class (it errs hot) */
		fprintf(f, "%s %.4f\n", rig->coil[j].name,
			isfinite(t) ? t : rig->params.winding.insulation_max_c);
	}
	const bool bad = ferror(f);
	if (fclose(f) != 0 || bad) {
		snprintf(err, errlen, "%s: %s", tmp, strerror(errno));
		remove(tmp);
		return MAGLEV_ESYS;
	}
	if (rename(tmp, path) != 0) {
		snprintf(err, errlen, "%s: %s", path, strerror(errno));
		remove(tmp);
		return MAGLEV_ESYS;
	}
	return 0;
}

int heat_keeper_open(struct heat_keeper *k, const char *path, struct bench *b,
		     double now_unix_s, char *note, size_t notelen, char *err, size_t errlen)
{
	double t[MAGLEV_MAX_COILS];

	memset(k, 0, sizeof(*k));
	if (notelen)
		note[0] = '\0';
	if (!path || !path[0])
		return 0;
	if (strlen(path) >= sizeof(k->path) - 4) /* (and its .tmp) */
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%.64s...: a path too long", path);
	snprintf(k->path, sizeof(k->path), "%s", path);
	const int rc = heat_memory_load(path, &b->cfg.rig, now_unix_s, t, note, notelen, err,
					errlen);
	if (rc < 0)
		return rc;
	if (rc == 0 && loop_seed_coil_temps(b->loop, t))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "%s: read after the loop had run (a caller's error)", path);
	return 0;
}

int heat_keeper_step(struct heat_keeper *k, const struct rig *rig,
		     const struct maglev_snapshot *s, double now_s, double now_unix_s, bool last,
		     char *err, size_t errlen)
{
	if (!k->path[0] || (!last && now_s < k->next_save_s))
		return 0;
	k->next_save_s = now_s + HEAT_MEMORY_PERIOD_S;
	const int rc = heat_memory_save(k->path, rig, s->coil_temp_c,
					k->have_prev && !last ? k->prev_c : NULL, now_unix_s, err,
					errlen);
	memcpy(k->prev_c, s->coil_temp_c, sizeof(k->prev_c));
	k->have_prev = true;
	if (rc)
		k->errors++;
	return rc;
}
