/* testlib.c - the unit-test harness and the helpers that load the package's rig. */
#include "testlib.h"

#include <stdlib.h>
#include <string.h>

#include "maglev/hw_sim.h"
#include "maglev/loop.h"
#include "maglev/params.h"
#include "maglev/rig_urdf.h"

int test_failures;

int test_run(const struct test_case *cases, int n, int argc, char **argv)
{
	int ran = 0;

	for (int i = 0; i < n; i++) {
		if (argc > 1 && strcmp(argv[1], cases[i].name) != 0)
			continue;
		int before = test_failures;
		cases[i].fn();
		printf("%s %s\n", test_failures == before ? "PASS" : "FAIL", cases[i].name);
		ran++;
	}
	if (ran == 0) {
		fprintf(stderr, "no test named %s\n", argc > 1 ? argv[1] : "(any)");
		return 2;
	}
	return test_failures ? 1 : 0;
}

int test_coil(const struct rig *rig, const char *name)
{
	for (int j = 0; j < rig->n_coils; j++)
		if (strcmp(rig->coil[j].name, name) == 0)
			return j;
	fprintf(stderr, "no coil %s\n", name);
	test_failures++;
	return 0;
}

static void die(const char *what, const char *err)
{
	fprintf(stderr, "test setup: %s: %s\n", what, err);
	exit(2);
}

static void load_store(struct params_store *st)
{
	char err[256];

	if (params_store_load_package(st, MAGLEV_SOURCE_DIR, err, sizeof(err)))
		die("config", err);
}

void test_load_rig(struct rig *rig)
{
	static struct rig_frame frames[RIG_URDF_MAX_FRAMES];
	static struct params_store st;
	struct rig_params params;
	struct rig_body body;
	struct param_source src;
	char err[256], path[512];
	int n;

	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", MAGLEV_SOURCE_DIR);
	if (rig_urdf_parse_file(path, frames, RIG_URDF_MAX_FRAMES, &n, &body, err, sizeof(err)))
		die(path, err);
	load_store(&st);
	src = params_store_source(&st);
	if (params_load(&rig_param_table, &params, &src, err, sizeof(err)))
		die("rig parameters", err);
	if (rig_build(rig, frames, n, &body, &params, err, sizeof(err)))
		die("rig_build", err);
}

void test_load_ctl(struct ctl_config *ctl, double *loop_rate_hz)
{
	static struct params_store st;
	struct loop_config loop;
	struct param_source src;
	char err[256];

	load_store(&st);
	src = params_store_source(&st);
	if (params_load(&ctl_param_table, ctl, &src, err, sizeof(err)))
		die("controller parameters", err);
	if (params_load(&loop_param_table, &loop, &src, err, sizeof(err)))
		die("loop parameters", err);
	if (loop_rate_hz)
		*loop_rate_hz = loop.rate_hz;
}

void test_load_sim(struct sim_config *sim, struct plant_config *plant)
{
	static struct params_store st;
	struct param_source src;
	char err[256];

	load_store(&st);
	src = params_store_source(&st);
	if (params_load(&hw_sim_param_table, sim, &src, err, sizeof(err)) ||
	    params_load(&plant_param_table, plant, &src, err, sizeof(err)))
		die("sim parameters", err);
	plant->kind = PLANT_PAPER;
}

static int fault_read(struct hw *hw, struct hw_sample *out)
{
	struct hw_fault *f = maglev_container_of(hw, struct hw_fault, hw);
	int rc = hw_read(f->inner, out);

	out->gap_valid_mask &= ~f->hide_mask;
	return f->fail_reads ? MAGLEV_EIO : rc;
}

static int fault_write(struct hw *hw, const struct hw_command *cmd)
{
	struct hw_fault *f = maglev_container_of(hw, struct hw_fault, hw);

	return hw_write(f->inner, cmd);
}

static void fault_stop(struct hw *hw)
{
	struct hw_fault *f = maglev_container_of(hw, struct hw_fault, hw);

	hw_safe_stop(f->inner);
}

static const struct hw_ops fault_ops = {"fault", fault_read, fault_write, fault_stop, fault_stop};

void test_fault_init(struct hw_fault *f, struct hw *inner)
{
	memset(f, 0, sizeof(*f));
	f->inner = inner;
	hw_init(&f->hw, &fault_ops, inner->n_coils, inner->limit_a);
}

struct hw *test_fault_wrap(struct hw *inner, void *ctx)
{
	struct hw_fault *f = ctx;

	test_fault_init(f, inner);
	return &f->hw;
}

void test_bench_config(struct bench_config *cfg, const char *plant)
{
	static struct params_store st;
	struct param_source src;
	char err[320], path[512];

	load_store(&st);
	if (bench_store_plant(&st, MAGLEV_SOURCE_DIR, plant, err, sizeof(err)))
		die("test_bench_config", err);
	src = params_store_source(&st);
	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", MAGLEV_SOURCE_DIR);
	if (bench_config_load_file(cfg, path, &src, "sim", err, sizeof(err)))
		die("test_bench_config", err);
	cfg->loop.rt_priority = 0;
	cfg->loop.lock_memory = 0;
	cfg->loop.cpu = -1;
}

int test_paper_bench(struct bench *b, double rate_hz, double force_scale, struct rec_ring *rec,
		     int cpu, char *err, size_t errlen)
{
	static struct bench_config cfg;

	test_bench_config(&cfg, "paper");
	cfg.plant.force_scale = force_scale;
	if (rate_hz > 0.0)
		cfg.loop.rate_hz = rate_hz;
	cfg.loop.cpu = cpu;
	cfg.rec = rec;
	return bench_open(b, &cfg, err, errlen);
}

double test_fallen_z(double g, double beta, double t)
{
	return -g / beta * t + g / (beta * beta) * (1.0 - exp(-beta * t));
}
