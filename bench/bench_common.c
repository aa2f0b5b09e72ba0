/* bench_common.c - see bench_common.h. */
#define _POSIX_C_SOURCE 200809L
#include "bench_common.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "maglev/params.h"
#include "maglev/rig_urdf.h"

double bench_now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

int bench_cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

void bench_die(const char *what, const char *err)
{
	fprintf(stderr, "%s: %s\n", what, err);
	exit(1);
}

static struct params_store st;

struct params_store *bench_store(void)
{
	return &st;
}

void bench_load(const char *dir, struct bench_setup *b)
{
	static struct rig_frame frames[RIG_URDF_MAX_FRAMES];
	struct rig_params rp;
	struct rig_body body;
	struct param_source src;
	char err[256], path[1024];
	int nf;

	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", dir);
	if (rig_urdf_parse_file(path, frames, RIG_URDF_MAX_FRAMES, &nf, &body, err, sizeof(err)))
		bench_die(path, err);
	if (params_store_load_package(&st, dir, err, sizeof(err)))
		bench_die("config", err);
	src = params_store_source(&st);
	if (params_load(&params_rig_table, &rp, &src, err, sizeof(err)) ||
	    params_load(&params_ctl_table, &b->ctl, &src, err, sizeof(err)) ||
	    params_load(&params_sim_table, &b->sim, &src, err, sizeof(err)) ||
	    params_load(&params_loop_table, &b->loop, &src, err, sizeof(err)))
		bench_die("parameters", err);
	if (rig_build(&b->rig, frames, nf, &body, &rp, err, sizeof(err)))
		bench_die("rig", err);
}

void bench_set(struct bench_setup *b, const char *key, const char *value)
{
	struct param_source src = params_store_source(&st);
	char err[256];

	if (params_store_set(&st, key, value)) {
		snprintf(err, sizeof(err), "cannot set %s to %s", key, value);
		bench_die("parameters", err);
	}
	if (params_load(&params_ctl_table, &b->ctl, &src, err, sizeof(err)) ||
	    params_load(&params_sim_table, &b->sim, &src, err, sizeof(err)) ||
	    params_load(&params_loop_table, &b->loop, &src, err, sizeof(err)))
		bench_die("parameters", err);
}

void bench_set_assignment(struct bench_setup *b, const char *key_eq_value)
{
	const char *eq = strchr(key_eq_value, '=');
	char key[96];

	snprintf(key, sizeof(key), "%.*s", (int)(eq - key_eq_value), key_eq_value);
	bench_set(b, key, eq + 1);
}

void bench_set_double(struct bench_setup *b, const char *key, double value)
{
	char val[32];

	snprintf(val, sizeof(val), "%.17g", value);
	bench_set(b, key, val);
}
