/* bench.h - one assembly of the bench, used by the ROS node, maglev_headless, the fault and
 * goal-stream campaigns, every benchmark and the test library:
 *
 *   configuration (URDF text + a parameter source)   bench_config_load()
 *     -> rig -> backend sim: the plant (plant.h), then the simulated rig around it
 *     -> controller model (ctl_model.h, from the rig description alone)
 *     -> other backends, chosen by name (bench_backends: SocketCAN)
 *     -> loop (controller, estimator, allocation; loop.h)              bench_open()
 *
 * The application layer: no ROS, and the core does not know it (src/core/ includes none of
 * its headers). Start-up and shutdown only; the loop it builds runs as loop.h says.
 */
#ifndef MAGLEV_APP_BENCH_H
#define MAGLEV_APP_BENCH_H

#include "maglev/app/plugin_load.h"
#include "maglev/calib.h"
#include "maglev/ctl_external.h"
#include "maglev/ctl_model.h"
#include "maglev/hw_sim.h"
#include "maglev/hw_socketcan.h"
#include "maglev/loop.h"
#include "maglev/plant.h"
#include "maglev/params.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BENCH_BACKEND_NAME_MAX 16

/* Everything a bench is built from, loaded (bench_config_load) or filled by a tool. */
struct bench_config {
	struct rig rig;
	struct ctl_config ctl;
	struct ctl_model_config model;  /* the controller's model (ctl_model/) */
	struct sim_config sim;          /* the simulated rig (sim/), backend sim */
	struct plant_config plant;      /* its plant (sim/plant, sim/field_*, ...), backend sim */
	struct loop_config loop;
	char backend[BENCH_BACKEND_NAME_MAX]; /* one of bench_backend_names() */
	struct hw_socketcan_config can; /* backend socketcan (can/) */
	struct rec_ring *rec;           /* the full-rate recorder's ring, or NULL (not owned) */
	/* Optional: what the loop drives instead of the opened backend, given it (a backend
	 * in between: maglev_faults' late answers). NULL: the backend itself. */
	struct hw *(*wrap_hw)(struct hw *backend, void *ctx);
	void *wrap_ctx;
	/* Optional: a controller plug-in (ctl_plugin.h) that holds instead of the bench's own
	 * feedback, loaded from this shared object ("": none), its parameters read from
	 * plugin_params (not owned; at bench_open only; NULL: none). */
	char plugin_path[PLUGIN_PATH_MAX];
	const struct param_source *plugin_params;
	/* Optional: a calibration (calib_file_load, app/calibrate.h; loaded false: none):
	 * its coil scales into the controller's model, its sensors' gains and offsets into the
	 * estimator. Its centre of mass is reported, not yet used. */
	struct calib_correction calib;
};

struct bench {
	struct bench_config cfg;        /* a copy: the loop points into cfg.rig */
	struct ctl_model model;
	struct plant plant;             /* backend sim only (plant_open) */
	bool plant_open;
	struct hw_sim sim;              /* backend sim only (sim_open), around plant */
	bool sim_open;
	struct hw_socketcan *can;       /* backend socketcan only */
	struct hw *hw;                  /* the backend the loop drives */
	struct maglev_loop *loop;
	/* the plug-ins loaded (bench_plugin_load; the first: cfg.plugin_path's), each added
	 * to the loop; the one the hold is started with (-1: the bench's own) */
	struct bench_plugin {
		const struct ctl_plugin_ops *ops; /* NULL: a free entry */
		struct plugin_lib lib;          /* its shared object (none for "external") */
		void *state;                    /* its state (ops->state_size bytes) */
		int slot;                       /* in the loop (loop_plugin_add) */
		bool abandoned;                 /* a loop gave its thread up inside its code: it
						 * stays loaded, and no loop runs it again */
	} plugins[LOOP_PLUGINS_MAX];
	int plugin_first;               /* the one selected at each (re)start, -1 none */
	char note[640];                 /* a warning for the user, "" for none: the simulated
					 * plant and the controller's model of different kinds */
};

/* The backends by name: "sim, socketcan" (for messages); 0 when name is one of them. */
const char *bench_backend_names(void);
int bench_backend_check(const char *name, char *err, size_t errlen);

/* Load a configuration: the rig from URDF text (every link name starting with
 * frame_prefix, "" for none) and the parameters rig/, controller/, ctl_model/, loop/ and,
 * for backend sim, sim/ (the simulator's and the plant's), for socketcan can/, from src. On error
 * the reason names the parameter or the part of the URDF. Start-up only. */
int bench_config_load(struct bench_config *cfg, const char *urdf_xml, const char *frame_prefix,
		      const struct param_source *src, const char *backend, char *err,
		      size_t errlen);
/* The same with the URDF from a file. */
int bench_config_load_file(struct bench_config *cfg, const char *urdf_path,
			   const struct param_source *src, const char *backend, char *err,
			   size_t errlen);

/* Load every parameter again but the rig's (cfg->rig and cfg->rec stay): a tool's
 * changes to the source take effect, within each parameter's range. Start-up only. */
int bench_config_load_params(struct bench_config *cfg, const struct param_source *src,
			     const char *backend, char *err, size_t errlen);

/* sim/plant and ctl_model/model in st set to plant ("paper" or "field"), with what that
 * plant's model needs from the package in dir: the paper's, the forced cooling of
 * config/paper_cooling.yaml (its biases have no steady state in still air). The tools'
 * --plant and the tests use it; the launch files load the same file. Start-up only. */
int bench_store_plant(struct params_store *st, const char *dir, const char *plant, char *err,
		      size_t errlen);

/* Build the bench of cfg (copied): the controller's model, the backend, the loop (not
 * started: loop_start(b->loop), or loop_cycle() to step it). On error nothing is left
 * open. Start-up only. */
int bench_open(struct bench *b, const struct bench_config *cfg, char *err, size_t errlen);
/* A fresh loop (controller, estimator, counters) on the same backend and model, for runs
 * that start again from a state the caller gives the simulated rig; the old loop is
 * destroyed (its thread stopped). b->cfg.ctl and b->cfg.loop may be changed before. On
 * error b->loop is NULL. Start-up only. */
int bench_restart_loop(struct bench *b, char *err, size_t errlen);
/* Stop the loop if running, then close everything bench_open() built. Idempotent. */
void bench_close(struct bench *b);

/* Start b's loop thread (loop_start) as configured: 0, with warn saying what of the
 * real-time set-up was not granted ("" when all was: SCHED_FIFO at loop/rt_priority,
 * locked memory); or < 0 and err: "loop/cpu: CPU n is not a CPU of this machine the loop
 * may run on", "loop: could not start its thread". */
int bench_start(struct bench *b, char *err, size_t errlen, char *warn, size_t warnlen);

/* bench_config_load()'s error err as said to a user whose parameters live under ns (the
 * node's namespace): a parameter's reason starts with its key, so it gets "parameter
 * <ns>/" in front; the URDF's ("robot_description...") and the rig's ("rig: ...") stand as
 * they are. */
void bench_config_error(const char *err, const char *ns, char *out, size_t outlen);

/* What was assembled, for the start-up log, one line at a time (i = 0, 1, ... until it
 * returns false): the field plant's fit to its tables, the CAN bus. */
bool bench_describe(const struct bench *b, int i, char *buf, size_t len);
/* "14 coils, 8 gap sensors, loop 5000 Hz, backend sim, plant field, controller model field" */
void bench_summary(const struct bench *b, char *buf, size_t len);

/* ---- plug-in controllers, switched while the loop runs (controller_manager's spirit).
 * One thread (a service's) calls these; docs/controllers.md explains. */

/* Load a plug-in: name (plugin_resolve: a package plug-in's bare name, a path when
 * allow_path, or "external") with its parameters from params (its init(); NULL: none),
 * and add it to the loop. Its index (>= 0), or a negative code and why: refused at load
 * (plugin_load's checks), its init's refusal, a plug-in of that name loaded already, no
 * room (LOOP_PLUGINS_MAX), a path when !allow_path (a ROS client's request: only the
 * package's own plug-ins, or one the launch named). Nothing changes on error. */
int bench_plugin_load(struct bench *b, const char *name, const struct param_source *params,
		      bool allow_path, char *err, size_t errlen);
/* The index of the plug-in loaded as name (ops->name), or -1. */
int bench_plugin_find(const struct bench *b, const char *name);
/* The hold from the next cycle on is name's ("builtin" or "": the bench's own), started
 * from the state then (bumpless), and waited for (at most timeout_s of wall time) until
 * the cycle took it: 0, or MAGLEV_EINVAL (not loaded), MAGLEV_EBUSY (given up: it blocked
 * in its code), MAGLEV_ETIMEDOUT (the loop did not take it in time: it may still), and why.
 * The one selected may be selected again: a start after the bench took over from it. */
#define BENCH_PLUGIN_BUILTIN "builtin"
int bench_plugin_switch(struct bench *b, const char *name, double timeout_s, char *err,
			size_t errlen);
/* Unload name: not while it holds (switch away first) or while its thread is stuck in its
 * code. 0, or MAGLEV_EINVAL / MAGLEV_EBUSY and why. */
int bench_plugin_unload(struct bench *b, const char *name, char *err, size_t errlen);
/* Whether plug-in k was given up inside its code (its thread blocked): it is never run
 * again, and stays loaded until the process ends. */
bool bench_plugin_given_up(const struct bench *b, int k);
/* The external controller's state (ctl_external.h) when loaded, else NULL. */
struct ctl_external *bench_external(struct bench *b);

/* The simulated rig and its plant, or NULL on another backend. */
struct hw_sim *bench_sim(struct bench *b);
struct plant *bench_plant(struct bench *b);
/* Fault injection into the simulated rig while the loop runs (hw_sim_post_faults; one
 * thread posts). MAGLEV_EINVAL and why in err on another backend or when f is not within
 * the rig; nothing changes then. */
int bench_sim_faults(struct bench *b, const struct sim_faults *f, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
