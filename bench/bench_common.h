/* bench_common.h - what the benchmarks share: the package's rig and configuration loaded as
 * the node loads them (urdf/maglev.urdf, config/{rig,controller,sim}.yaml), and a monotonic clock. */
#ifndef MAGLEV_BENCH_COMMON_H
#define MAGLEV_BENCH_COMMON_H

#include "maglev/hw_sim.h"
#include "maglev/loop.h"
#include "maglev/params.h"

struct bench_setup {
	struct rig rig;
	struct ctl_config ctl;
	struct sim_config sim;
	struct loop_config loop;
};

/* Load dir/urdf/maglev.urdf and dir/config/{rig,controller,sim,can}.yaml; exits on error. */
void bench_load(const char *dir, struct bench_setup *b);
/* The parameters bench_load() read (for more tables: params_store_source()). */
struct params_store *bench_store(void);
/* Set one controller/, sim/ or loop/ parameter in that store and load those three tables
 * into b again, so the parameter's range applies; exits with the reason when the value is
 * refused (a key no table knows is kept and changes nothing). Changes made to b's tables by
 * hand are lost: set first. */
void bench_set(struct bench_setup *b, const char *key, const char *value);
void bench_set_double(struct bench_setup *b, const char *key, double value);
/* The same for "KEY=VALUE" (a tool's --set); the caller has checked that it has a '='. */
void bench_set_assignment(struct bench_setup *b, const char *key_eq_value);
double bench_now_s(void);
/* qsort() order of doubles, ascending. */
int bench_cmp_double(const void *a, const void *b);
void bench_die(const char *what, const char *err);

#endif
