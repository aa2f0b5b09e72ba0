/* testlib.h - a small table-driven test harness for the C unit tests (libuv style).
 *
 * A test file defines its cases with TEST(name) at the start of a line (CMake registers
 * each one as a CTest test), lists them in a table and ends with TEST_MAIN(table). Run
 * `test_x NAME` for one case or `test_x` for all. CHECK*() record a failure and go on.
 */
#ifndef MAGLEV_TESTLIB_H
#define MAGLEV_TESTLIB_H

#include <math.h>
#include <stdio.h>

#include "maglev/controller.h"
#include "maglev/rig.h"

#define TEST(name) static void test_##name(void)

struct test_case {
	const char *name;
	void (*fn)(void);
};

extern int test_failures;

#define CHECK(cond)                                                                   \
	do {                                                                          \
		if (!(cond)) {                                                        \
			fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
			test_failures++;                                              \
		}                                                                     \
	} while (0)

#define CHECK_NEAR(a, b, tol)                                                          \
	do {                                                                           \
		double a_ = (a), b_ = (b), t_ = (tol);                                 \
		if (!(fabs(a_ - b_) <= t_)) {                                          \
			fprintf(stderr, "%s:%d: CHECK_NEAR failed: %s = %.12g, %s = %.12g, tol %.3g\n", \
				__FILE__, __LINE__, #a, a_, #b, b_, t_);               \
			test_failures++;                                               \
		}                                                                      \
	} while (0)

int test_run(const struct test_case *cases, int n, int argc, char **argv);

#define TEST_MAIN(table)                                                             \
	int main(int argc, char **argv)                                              \
	{                                                                            \
		return test_run(table, (int)(sizeof(table) / sizeof(table[0])), argc, argv); \
	}

/* Index of the coil named name in rig (a failure, and 0, when there is none). */
int test_coil(const struct rig *rig, const char *name);

/* The package's own rig: urdf/maglev.urdf with config/rig.yaml. Aborts the test on error. */
void test_load_rig(struct rig *rig);
/* config/controller.yaml's controller and loop sections. */
void test_load_ctl(struct ctl_config *ctl, double *loop_rate_hz);
/* config/sim.yaml's sim section: the simulator's and the plant's parameters, the plant
 * the paper's. */
struct sim_config;
struct plant_config;
void test_load_sim(struct sim_config *sim, struct plant_config *plant);

/* A backend wrapped around another (the simulated rig) that can fail reads and hide
 * sensors; test_fault_wrap is its bench_config.wrap_hw (ctx: the struct hw_fault). */
#include "maglev/hw_sim.h"
struct hw_fault {
	struct hw hw;
	struct hw *inner;
	bool fail_reads;
	uint32_t hide_mask; /* readings reported invalid */
};
void test_fault_init(struct hw_fault *f, struct hw *inner);
struct hw *test_fault_wrap(struct hw *inner, void *ctx);

/* The package's configuration (urdf/maglev.urdf, config/), backend sim, as the tools load
 * it (bench_config_load_file), with the simulated plant and the controller's model both of
 * kind plant ("paper" or "field"), and the loop at normal scheduling, not pinned, memory
 * not locked (so the tests need no privileges). Aborts the test on error. */
#include "maglev/app/bench.h"
void test_bench_config(struct bench_config *cfg, const char *plant);

/* The package's rig on the simulated backend with the paper plant (its force per ampere
 * scaled by force_scale), the paper's linear model and the configured controller, and a
 * loop over them at rate_hz (0: the configured rate) pinned to cpu (-1: none), pushing
 * into rec (may be NULL): bench_open() of test_bench_config(). bench_close() ends it. */
int test_paper_bench(struct bench *b, double rate_hz, double force_scale, struct rec_ring *rec,
		     int cpu, char *err, size_t errlen);

/* z(t) of m z'' = -m g - c z' from rest at 0, beta = c / m (a damped mass's fall). */
double test_fallen_z(double g, double beta, double t);

#endif
