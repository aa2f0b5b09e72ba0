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
/* Set one controller/, sim/ or loop/ parameter (and can/ when bench_set_applies_can) in
 * that store and load those tables into b again, so the parameter's range applies. Exits
 * with status 2 and the reason when the key is unknown, belongs to a table the tool does
 * not apply (rig/...: the rig is built already), or the value is not a decimal number
 * within the parameter's range. Changes made to b's tables by hand are lost: set first. */
void bench_set(struct bench_setup *b, const char *key, const char *value);
void bench_set_double(struct bench_setup *b, const char *key, double value);
/* The same for "KEY=VALUE" (a tool's --set); exits 2 without a '='. */
void bench_set_assignment(struct bench_setup *b, const char *key_eq_value);
/* Whether the tool applies can/ parameters (maglev_headless does); false by default. */
extern bool bench_set_applies_can;
/* Keys of those tables the tool does not apply (a NULL-terminated list; NULL: none). The
 * tools that step the loop themselves name loop/cpu, loop/rt_priority, loop/lock_memory
 * (bench_set_loop_thread_keys). */
extern const char *const *bench_set_not_applied;
extern const char *const bench_set_loop_thread_keys[];
/* A command-line number: decimal only (no hex, inf or nan), finite, the whole text; else
 * exits 2 naming the option. */
double bench_number(const char *option, const char *text);
double bench_now_s(void);
/* qsort() order of doubles, ascending. */
int bench_cmp_double(const void *a, const void *b);
void bench_die(const char *what, const char *err);

#endif
