/* bench_common.c - see bench_common.h. */
#define _POSIX_C_SOURCE 200809L
#include "bench_common.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "maglev/params.h"
#include "../src/tools/cli.h"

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
static char g_dir[900] = "."; /* bench_load()'s package directory */

struct params_store *bench_store(void)
{
	return &st;
}

void bench_load(const char *dir, struct bench_config *b)
{
	struct param_source src;
	char err[320], path[1024];

	if (params_store_load_package(&st, dir, err, sizeof(err)))
		bench_die("config", err);
	snprintf(g_dir, sizeof(g_dir), "%s", dir);
	src = params_store_source(&st);
	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", dir);
	if (bench_config_load_file(b, path, &src, "sim", err, sizeof(err)))
		bench_die("parameters", err);
}

/* The store's parameters into b again (the rig stays); exits 2 naming key on error. */
static void reload(struct bench_config *b, const char *key);
static void set_refused(const char *key, const char *why);

void bench_set_plant(struct bench_config *b, const char *plant)
{
	char err[320], path[1024], backend[BENCH_BACKEND_NAME_MAX];
	if (bench_store_plant(&st, g_dir, plant, err, sizeof(err))) {
		fprintf(stderr, "--plant: %s\n", err);
		exit(2);
	}
	/* the whole configuration again, the rig too: the paper's model brings its cooling,
	 * from which the windings' thermal resistance is derived */
	struct param_source src = params_store_source(&st);
	snprintf(backend, sizeof(backend), "%s", b->backend);
	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", g_dir);
	if (bench_config_load_file(b, path, &src, backend, err, sizeof(err)))
		set_refused("--plant", err);
}

void bench_set_backend(struct bench_config *b, const char *backend)
{
	struct param_source src = params_store_source(&st);
	char err[320];

	if (bench_config_load_params(b, &src, backend, err, sizeof(err))) {
		fprintf(stderr, "--backend %.32s: %s\n", backend, err);
		exit(2);
	}
}

void bench_open_or_die(struct bench *bench, const struct bench_config *b)
{
	char err[512];

	if (bench_open(bench, b, err, sizeof(err)))
		bench_die("bench", err);
	if (bench->note[0])
		fprintf(stderr, "warning: %s\n", bench->note);
}

bool bench_set_applies_can;
const char *const *bench_set_not_applied;
const char *const bench_set_loop_thread_keys[] = {"loop/cpu", "loop/rt_priority",
						  "loop/lock_memory", NULL};

static const struct param_desc *desc_of(const struct param_table *t, const char *key)
{
	for (size_t i = 0; i < t->n; i++)
		if (!strcmp(t->desc[i].key, key))
			return &t->desc[i];
	return NULL;
}

/* Whether key is a name parameter (PARAM_ENUM) of a table bench_set() applies. */
static bool is_enum(const char *key)
{
	const struct param_table *const tables[] = {&plant_param_table, &ctl_model_param_table,
						    &hw_socketcan_param_table};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(tables); k++) {
		const struct param_desc *d = desc_of(tables[k], key);
		if (d && d->type == PARAM_ENUM)
			return true;
	}
	return false;
}

/* Whether key is a list parameter of a table bench_set() applies. */
static bool is_list(const char *key)
{
	const struct param_table *const tables[] = {&plant_param_table, &hw_sim_param_table,
						    &ctl_param_table, &ctl_model_param_table,
						    &loop_param_table};
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(tables); k++) {
		const struct param_desc *d = desc_of(tables[k], key);
		if (d && d->count > 0)
			return true;
	}
	return false;
}

/* Whether text is a flow list of finite decimal numbers, "[a, b, ...]" or "[]". */
static bool is_decimal_list(const char *text)
{
	char buf[2048];
	size_t len = strlen(text);
	if (len < 2 || text[0] != '[' || text[len - 1] != ']' || len >= sizeof(buf))
		return false;
	memcpy(buf, text + 1, len - 2);
	buf[len - 2] = '\0';
	char *p = buf;
	while (*p == ' ')
		p++;
	if (!*p)
		return true;
	for (char *tok = strtok(p, ","); tok; tok = strtok(NULL, ",")) {
		while (*tok == ' ')
			tok++;
		char *end = tok + strlen(tok);
		while (end > tok && end[-1] == ' ')
			*--end = '\0';
		if (!cli_is_decimal(tok))
			return false;
	}
	/* (strtok skips empty fields: ",," and a trailing comma are refused here) */
	return !strstr(text, ",,") && !strstr(text, ",]") && !strstr(text, "[,");
}

static bool table_has(const struct param_table *t, const char *key)
{
	return desc_of(t, key) != NULL;
}

double bench_number(const char *option, const char *text)
{
	return cli_number(option, text);
}

static void set_refused(const char *key, const char *why)
{
	fprintf(stderr, "--set %.96s: %s\n", key, why);
	exit(2);
}

void bench_set(struct bench_config *b, const char *key, const char *value)
{
	struct param_source src = params_store_source(&st);
	char err[256];
	bool applied = table_has(&ctl_param_table, key) || table_has(&hw_sim_param_table, key) ||
		       table_has(&plant_param_table, key) ||
		       table_has(&loop_param_table, key) || table_has(&ctl_model_param_table, key) ||
		       (bench_set_applies_can && table_has(&hw_socketcan_param_table, key));

	if (!applied)
		set_refused(key, !(table_has(&rig_param_table, key) ||
				   table_has(&hw_socketcan_param_table, key))
					 ? "no such parameter"
				 : bench_set_applies_can
					 ? "not a parameter this tool applies (it applies controller/, "
					   "ctl_model/, sim/, loop/ and can/ ones)"
					 : "not a parameter this tool applies (it applies controller/, "
					   "ctl_model/, sim/ and loop/ ones)");
	for (const char *const *k = bench_set_not_applied; k && *k; k++)
		if (!strcmp(key, *k))
			set_refused(key, "not applied by this tool (it steps the loop itself, without "
					 "the loop's thread)");
	/* can/interface and the names (sim/plant, ctl_model/model, can/layout) are strings;
	 * every other one a number */
	if (is_list(key)) {
		if (!is_decimal_list(value))
			set_refused(key, "the value is not a list of finite decimal numbers, "
					 "e.g. [0,2e-5,0]");
	} else if (strcmp(key, "can/interface") && !is_enum(key) && !cli_is_decimal(value)) {
		set_refused(key, value[0] == '[' ? "the parameter is a number, not a list"
						 : "the value is not a finite decimal number");
	}
	if (is_list(key) ? params_store_set_text(&st, key, value) : params_store_set(&st, key, value))
		set_refused(key, "the parameter store is full or the value too long");
	reload(b, key);
	if (bench_set_applies_can) {
		struct hw_socketcan_config cc;
		if (hw_socketcan_load_config(&cc, &src, err, sizeof(err)))
			set_refused(key, err);
	}
}

static void reload(struct bench_config *b, const char *key)
{
	struct param_source src = params_store_source(&st);
	char err[320];

	if (bench_config_load_params(b, &src, b->backend, err, sizeof(err)))
		set_refused(key, err);
}

void bench_set_assignment(struct bench_config *b, const char *key_eq_value)
{
	const char *eq = strchr(key_eq_value, '=');
	char key[96];

	if (!eq)
		set_refused(key_eq_value, "not KEY=VALUE");
	snprintf(key, sizeof(key), "%.*s", (int)(eq - key_eq_value), key_eq_value);
	bench_set(b, key, eq + 1);
}

void bench_set_double(struct bench_config *b, const char *key, double value)
{
	char val[32];

	snprintf(val, sizeof(val), "%.17g", value);
	bench_set(b, key, val);
}
