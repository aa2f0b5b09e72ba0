/* bench_common.h - what the benchmarks share: the package's rig and configuration loaded as
 * the node loads them (urdf/maglev.urdf, config/{rig,controller,sim}.yaml), and a monotonic clock. */
#ifndef MAGLEV_BENCH_COMMON_H
#define MAGLEV_BENCH_COMMON_H

#include "maglev/app/bench.h"
#include "maglev/params.h"

/* Load dir/urdf/maglev.urdf and the YAML files of dir/config into a configuration of backend sim
 * (bench.h); exits on error. */
void bench_load(const char *dir, struct bench_config *b);
/* The simulated plant and the controller's model together (sim/plant, ctl_model/model:
 * "paper" or "field", what the tools' --plant sets); exits 2 on another name. */
void bench_set_plant(struct bench_config *b, const char *plant);
/* Another backend (bench.h's table; can/ parameters from the store); exits on error. */
void bench_set_backend(struct bench_config *b, const char *backend);
/* bench_open(), exiting with the reason on error. */
void bench_open_or_die(struct bench *bench, const struct bench_config *b);
/* The parameters bench_load() read (for more tables: params_store_source()). */
struct params_store *bench_store(void);
/* Set one controller/, ctl_model/, sim/ or loop/ parameter (and can/ when bench_set_applies_can) in
 * that store and load those tables into b again, so the parameter's range applies. Exits
 * with status 2 and the reason when the key is unknown, belongs to a table the tool does
 * not apply (rig/...: the rig is built already), or the value is not a decimal number
 * within the parameter's range. Changes made to b's tables by hand are lost: set first. */
void bench_set(struct bench_config *b, const char *key, const char *value);
void bench_set_double(struct bench_config *b, const char *key, double value);
/* The same for "KEY=VALUE" (a tool's --set); exits 2 without a '='. */
void bench_set_assignment(struct bench_config *b, const char *key_eq_value);
/* Whether the tool applies can/ parameters (maglev_headless does); false by default. */
extern bool bench_set_applies_can;
/* Keys of those tables the tool does not apply (a NULL-terminated list; NULL: none). The
 * tools that step the loop themselves name loop/cpu, loop/rt_priority, loop/lock_memory
 * (bench_set_loop_thread_keys). */
extern const char *const *bench_set_not_applied;
extern const char *const bench_set_loop_thread_keys[];
/* A command-line number: decimal only (no hex, inf or nan), finite, the whole text; else
 * exits 2 naming the option (cli_number() of src/tools/cli.h). */
double bench_number(const char *option, const char *text);
double bench_now_s(void);
/* qsort() order of doubles, ascending. */
int bench_cmp_double(const void *a, const void *b);
void bench_die(const char *what, const char *err);

#endif
