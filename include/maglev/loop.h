/* loop.h - the real-time loop: owns the clock and the cycle
 *
 *     backend read -> estimate pose -> control -> allocate currents -> backend write
 *
 * and hands its state to the ROS side, and takes commands from it, through seqlock
 * mailboxes. The loop runs in a thread of its own at the configured rate on absolute
 * CLOCK_MONOTONIC deadlines, with SCHED_FIFO and locked memory when permitted (a flag in the
 * state says when not). Loop time advances by exactly one period per cycle, so the
 * simulated rig's time and the controller's time agree whatever the host's scheduling.
 */
#ifndef MAGLEV_LOOP_H
#define MAGLEV_LOOP_H

#include "maglev/controller.h"
#include "maglev/hw.h"
#include "maglev/params.h"

struct rec_ring; /* rec_ring.h: C11 atomics, so not in this header (the C++ node includes it) */

struct loop_config {
	double rate_hz;
	int rt_priority;      /* SCHED_FIFO priority; 0: normal scheduling */
	bool lock_memory;     /* mlockall() */
	int cpu;              /* the CPU the loop thread is pinned to; -1: not pinned (0 is CPU 0:
			       * a zeroed config pins, so set it) */
};

/* Everything the node hands over to the loop; the loop does not own these. */
struct loop_parts {
	struct hw *hw;              /* (a simulated rig's samples carry its ground truth) */
	const struct rig *rig;
	const struct lin_model *lin;
	struct ctl_config ctl;
	struct field_poly *wmap;    /* the controller's W(q) (ctl_set_wrench_map), or NULL */
	struct rec_ring *rec;       /* the full-rate recorder's ring (recorder.h), or NULL */
	/* a calibration's gap sensors (est_set_sensor_correction), or NULL both: none */
	const double *gap_gain, *gap_offset_m;
};

/* The loop's state as it hands it over, once per cycle. */
struct maglev_snapshot {
	uint64_t cycle;
	double t_s;
	int32_t mode;
	uint32_t faults;
	uint32_t hw_faults;           /* the backend's latched faults (enum hw_fault_bits) */
	int32_t n_coils, n_sensors;
	int32_t est_valid, saturated;
	int32_t est_degraded;         /* not valid, landing on the degraded estimate */
	double pose[AX_COUNT], vel[AX_COUNT];
	double ref[AX_COUNT], goal[AX_COUNT], err[AX_COUNT];
	double truth_pose[AX_COUNT];  /* the sample's ground truth (a simulated rig); NAN otherwise */
	double current_a[MAGLEV_MAX_COILS];       /* setpoints sent this cycle */
	double current_meas_a[MAGLEV_MAX_COILS];  /* as the backend measured them */
	double current_max_abs_a;
	double coil_temp_c[MAGLEV_MAX_COILS];       /* the core's estimate (thermal.h), C */
	double coil_temp_truth_c[MAGLEV_MAX_COILS]; /* the simulated rig's truth; NAN otherwise */
	double coil_temp_pred_max_c;  /* the hottest coil, coil_temp_horizon_s ahead */
	int32_t coil_temp_hottest;    /* which coil that is */
	double coil_temp_land_c;      /* a prediction above this lands (CTL_FAULT_OVERTEMP) */
	double coil_temp_liftoff_c;   /* a lift-off waits until every coil is below this */
	int32_t overtemp_coil;        /* the coil that latched CTL_FAULT_OVERTEMP */
	double gap_m[MAGLEV_MAX_SENSORS];
	uint32_t gap_valid_mask;
	int32_t gap_stale;            /* 1: the readings are not this cycle's own: no new
				       * sample from the backend this cycle (over CAN: the
				       * rig's answer came late, or no exchange on this cycle
				       * with can/exchange_divider > 1), or one answering an
				       * earlier exchange (hw_sample.late_exchanges) */
	uint32_t est_used_mask;
	uint32_t est_excluded_mask;   /* readings the estimator found faulty (frozen, inconsistent) */
	uint64_t est_rejected_solutions; /* solves outside the platform's physical range */
	uint64_t goals_accepted, goals_rejected, requests_refused;
	uint64_t overruns, clamped;
	double loop_rate_hz;          /* measured over the last second */
	double wake_latency_max_s;    /* since start */
	/* wake-up latencies since start: bin 0 below 1 us, bin k in [2^(k-1), 2^k) us, the
	 * last one everything from 2^(LOOP_LATENCY_BINS-2) us (32 ms) up */
#define LOOP_LATENCY_BINS 17
	uint64_t wake_latency_hist[LOOP_LATENCY_BINS];
	double cycle_time_max_s;      /* compute time of one cycle, since start */
	int32_t rt_sched, mlocked;
	uint32_t tuning_seq;          /* the last loop_tune() applied */
	double wrench_cmd[AX_COUNT];  /* the magnets' wrench commanded (controller.h), N, N m */
	uint32_t released_mask;       /* axes released (free vibration), bit AX_* */
	uint32_t release_seq;         /* the last release the controller took (ctl_command's) */
	double release_left_s;        /* of their lease (0 with none released), loop time */
	uint64_t releases_expired;    /* leases that ran out: the bench held the axes again */
	uint64_t releases_refused;    /* releases the loop ignored (a lease out of range) */
	bool exciting;                /* the calibration's excitation is under way */
	uint32_t excite_seq;          /* the last excitation the loop took (ctl_command) */
	uint64_t excites_refused;     /* excitations ignored (controller.h) */
	uint64_t excite_clamped;      /* cycles an excited coil's sum was clamped at its limit */
	struct ctl_tuning tuning;     /* the controller's tunable values now */
	/* a plug-in controller (ctl_plugin.h): its name ("" none), whether it has the coils,
	 * why the bench took over (enum ctl_plugin_stop), and its counters */
	char plugin_name[32];
	int32_t plugin_running, plugin_stopped;
	uint64_t plugin_cycles, plugin_clamped, plugin_takeovers, plugin_limited, plugin_late;
	int32_t plugin_slot;          /* the one selected (loop_plugin_select), -1 none */
	uint32_t plugin_select_seq;   /* the last selection applied */
	int32_t plugin_in_cycle;      /* 1: called in the cycle (loop_plugin_add_in_cycle) */
	double plugin_time_max_s;     /* its longest call in its thread since it was selected
				       * (0 for one called in the cycle: not timed) */
};

struct maglev_loop;

int loop_create(struct maglev_loop **out, const struct loop_parts *parts,
		const struct loop_config *cfg, char *err, size_t errlen);
void loop_destroy(struct maglev_loop *lp);

/* Start the loop thread / stop it (the backend is stopped safely). With a plug-in, its
 * code runs in a thread of its own (ctl_runner.h), one priority below the loop's.
 * Start-up/shutdown. */
int loop_start(struct maglev_loop *lp);

/* Start the core's coil temperature estimate (thermal.h) at temp_c[] (one per coil, each
 * finite) instead of rig/winding/start_c: a bench started on a rig whose coils are still
 * warm (app/heat_memory.h). Before loop_start() and before any loop_cycle() only:
 * MAGLEV_EINVAL otherwise, or for a value that is not finite. */
int loop_seed_coil_temps(struct maglev_loop *lp, const double temp_c[]);
void loop_stop(struct maglev_loop *lp);

/* Tune the controller while it runs (ctl_tune): checked here against the safe bounds
 * (MAGLEV_ERANGE and why in err), then applied by the next cycle; the snapshot's
 * tuning_seq says when. t->seq must differ from the last one posted. */
int loop_tune(struct maglev_loop *lp, const struct ctl_tuning *t, char *err, size_t errlen);

/* Plug-ins to switch between while the loop runs, in the spirit of controller_manager: up
 * to LOOP_PLUGINS_MAX are added (each with its thread while the loop's runs), one at a
 * time is selected for the controller's feedback in hold. The ops and the state
 * (init()ed) stay the caller's, and must stay until loop_plugin_remove() says they are
 * free. One thread adds, selects and removes.
 *
 * Add ops (ctl_plugin_check, MAGLEV_EINVAL and why) with state: its slot (>= 0), or
 * MAGLEV_ERANGE when LOOP_PLUGINS_MAX are added already, MAGLEV_ESYS no thread. Any time. */
#define LOOP_PLUGINS_MAX 4
int loop_plugin_add(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state,
		    char *err, size_t errlen);
/* The same for the bench's own code whose calls are bounded and take no lock (the external
 * controller's, which reads a mailbox): called in the cycle itself, with no thread of its
 * own, so that it cannot be late when its thread would be starved on a loaded machine
 * without real-time scheduling. Its call time is not measured (loop_latency_take). */
int loop_plugin_add_in_cycle(struct maglev_loop *lp, const struct ctl_plugin_ops *ops,
			     void *state, char *err, size_t errlen);
/* Select slot (-1: the bench's own controller) from the next cycle on: the one before is
 * stopped, the new one start()ed from that cycle's state (bumpless: ctl_plugin.h) when in
 * hold, else at the next hold. Selecting the one selected starts it again after a
 * take-over. seq: the selection's number (loop_plugin_selected). MAGLEV_EINVAL for a
 * slot not added, MAGLEV_EBUSY for one whose thread was given up (it blocks in its code).
 * Without the thread running, at once. Any time. */
int loop_plugin_select(struct maglev_loop *lp, int slot, uint32_t *seq);
/* Whether the cycle has applied selection seq, and the slot it selected then (-1: the
 * bench's own, also for a slot given up meanwhile). */
bool loop_plugin_selected(struct maglev_loop *lp, uint32_t seq, int *active);
/* Whether slot's thread was given up inside its code (it blocked): never selected again.
 * The selecting thread. */
bool loop_plugin_given_up(const struct maglev_loop *lp, int slot);
/* The slot of the last selection posted (-1: the bench's own). The selecting thread. */
int loop_plugin_posted(const struct maglev_loop *lp);
/* Remove a slot that is not selected (nor was the last selection not yet applied):
 * MAGLEV_EBUSY otherwise, MAGLEV_EINVAL when not added. Its thread is ended; abandoned:
 * it could not be (inside its code for good), so the caller must not unload that code. */
int loop_plugin_remove(struct maglev_loop *lp, int slot, bool *abandoned);

/* Add ops (NULL: none) and select it at once: before loop_start() only, or between
 * loop_cycle() calls; MAGLEV_EBUSY while the thread runs. */
int loop_use_plugin(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state);

/* The window since the last take (lat_hist.h) of the loop thread's wake-up latency
 * (LOOP_LATENCY_WAKE), or of the time the selected plug-in's call took in its thread
 * (LOOP_LATENCY_PLUGIN). One reader thread for each. */
enum { LOOP_LATENCY_WAKE = 0, LOOP_LATENCY_PLUGIN = 1 };
struct lat_window;
int loop_latency_take(struct maglev_loop *lp, int which, struct lat_window *w);

/* After loop_stop(): a plug-in in its own thread never came back from a call (it blocks
 * or spins for good), so its thread still runs its code: the caller must not unload it
 * (any slot's; loop_plugin_remove says which). */
bool loop_plugin_abandoned(const struct maglev_loop *lp);

/* The histogram bin of a wake-up latency (see maglev_snapshot). RT-safe. */
int loop_latency_bin(int64_t latency_ns);

/* One cycle, without the thread: tests and batch runs step the loop themselves. */
void loop_cycle(struct maglev_loop *lp);

/* Post a command (only one thread may post). Any time. */
void loop_post(struct maglev_loop *lp, const struct ctl_command *cmd);

/* The latest state; false when none yet (or a write raced: try again). Any thread. */
bool loop_snapshot(struct maglev_loop *lp, struct maglev_snapshot *out);

double loop_period_s(const struct maglev_loop *lp);
/* The longest landing its controller can make from hold (ctl_landing_time_max_s), s. */
double loop_landing_time_max_s(const struct maglev_loop *lp);

/* What loop_start() obtained: SCHED_FIFO, locked memory. The starting thread only. */
void loop_realtime(const struct maglev_loop *lp, bool *rt_sched, bool *mlocked);

/* The loop/ parameters (struct loop_config). */
extern const struct param_table loop_param_table;

#endif
