/* health.h - the bench's health for diagnostics: a level, a reason and the figures behind
 * them, for each of five parts (loop, backend, coils, sensors, controller), from two
 * snapshots of the loop (now, and one diagnostic period before) and the backend's and the
 * recorder's counters. Pure functions: no ROS, no clock, no I/O; the node only copies the
 * result into diagnostic_msgs (whose levels OK, WARN, ERROR these are, in that order).
 */
#ifndef MAGLEV_APP_HEALTH_H
#define MAGLEV_APP_HEALTH_H

#include "maglev/app/bench.h"
#include "maglev/recorder.h"

#ifdef __cplusplus
extern "C" {
#endif

enum health_level {
	HEALTH_OK = 0,
	HEALTH_WARN = 1,
	HEALTH_ERROR = 2,
};

#define HEALTH_MAX_VALUES 96
#define HEALTH_KEY_MAX 64
#define HEALTH_VALUE_MAX 256 /* a recording's path: up to 200 + its name */
#define HEALTH_MESSAGE_MAX 1024 /* (14 coils' names in a list) */

struct health_value {
	char key[HEALTH_KEY_MAX];
	char value[HEALTH_VALUE_MAX];
};

struct health_status {
	int level;                      /* enum health_level */
	char message[HEALTH_MESSAGE_MAX];
	int n;                          /* values used */
	struct health_value values[HEALTH_MAX_VALUES];
};

/* What one diagnostic period saw. */
struct health_input {
	const struct bench *bench;                 /* names, limits, configuration, backend */
	const struct maglev_snapshot *s;           /* now */
	const struct maglev_snapshot *prev;        /* a period before; NULL: none yet */
	const struct hw_socketcan_stats *can;      /* now and before on the CAN backend; NULL:
						    * the simulated rig */
	const struct hw_socketcan_stats *can_prev;
	const struct recorder_stats *rec;               /* the recorder's; NULL: none */
	const struct sim_faults *injected;         /* into the simulated rig; NULL: none */
	uint64_t node_goals_rejected;              /* goals the node refused before the core */
	double plugin_time_p99_s;                  /* the plug-in's calls' p99 over the last
						    * window (loop_latency_take); NAN: none */
};

/* The loop: its rate against the configured one, overruns in the period, real-time
 * scheduling, the recorder's losses. */
void health_loop(const struct health_input *in, struct health_status *out);
/* The backend: the simulated rig (its plant, what is injected), or the CAN link (latched
 * faults, missed gap groups, refused and error frames in the period); clamped setpoints. */
void health_backend(const struct health_input *in, struct health_status *out);
/* The coils: every setpoint, measurement and limit; amplifier faults, saturation, near
 * the limit. */
void health_coils(const struct health_input *in, struct health_status *out);
/* The gap sensors: each reading and whether the estimate uses it. */
void health_sensors(const struct health_input *in, struct health_status *out);
/* The controller: mode, latched faults, goal counters, tracking errors. */
void health_controller(const struct health_input *in, struct health_status *out);

/* The calibration (app/calibrate.h): which file is loaded, its date, its description's
 * hash, its largest corrections; OK either way (none: the description's model). */
void health_calibration(const struct health_input *in, struct health_status *out);

/* "sensor backend" for controller faults (enum ctl_fault_bits), "none" for none. */
void health_fault_names(uint32_t faults, char *buf, size_t len);
/* " (backend: sensor timeout, bus fault)" for a backend's latched faults, "" for none. */
void health_backend_fault_names(uint32_t hw_faults, char *buf, size_t len);

/* The bench's service names, as the ROS master maps them: a name another node registered
 * takes it from the bench, which registers it again; the names' part of the diagnostics is
 * ERROR for HEALTH_NAMES_HOLD_S after one was found taken. */
#define HEALTH_NAMES_HOLD_S 30.0
/* Register a taken name again at now_s? At once when nobody has it (by_other false); from
 * another node at most once in HEALTH_NAMES_HOLD_S after the last time (last_s; 0: never),
 * so that two nodes claiming one name (a second bench in the same namespace) do not fight
 * every second (each registration drops calls). */
bool health_names_should_retake(bool by_other, double last_s, double now_s);
/* Is the names' part in ERROR at now_s, count names having been found taken, the last at
 * taken_at_s? */
bool health_names_in_error(uint64_t count, double taken_at_s, double now_s);

/* What the names' checks found, for the part and the retakes. The checking thread calls
 * health_names_seen (it alone writes retaken_at_s); health_names_commit and
 * health_names_status are under one lock of the caller's (another thread reads them). */
#define HEALTH_NAMES_MAX 16 /* the bench's services */
/* each name and owner quoted to 64 characters (then "..."), every service taken */
#define HEALTH_NAMES_TAKEN_MAX (HEALTH_NAMES_MAX * (2 * 67 + 16))
struct health_names {
	uint64_t count;                        /* names found taken, in all */
	double taken_at_s;                     /* when last, s */
	char taken[HEALTH_NAMES_TAKEN_MAX];    /* which, and by whom: "/maglev/land (taken by /x)" */
	double retaken_at_s[HEALTH_NAMES_MAX]; /* each service's last registration again; 0: never */
};
/* One check's findings (the master's map, once). */
struct health_names_round {
	int n;
	char taken[HEALTH_NAMES_TAKEN_MAX];
};
/* The bench's service id (< HEALTH_NAMES_MAX), called name, which the master maps to owner
 * ("": to no node); me: this node. True when the caller is to register it again now
 * (health_names_should_retake), with the ERROR line for the log in log. */
bool health_names_seen(struct health_names *g, struct health_names_round *r, int id,
		       const char *name, const char *owner, const char *me, double now_s,
		       char *log, size_t loglen);
/* The round's findings, if any, become the part's at now_s. */
void health_names_commit(struct health_names *g, const struct health_names_round *r,
			 double now_s);
/* The names' part at now_s: ERROR for HEALTH_NAMES_HOLD_S after a name was found taken,
 * naming them (a list too long for the message is cut with "...", the end kept). */
void health_names_status(const struct health_names *g, double now_s, struct health_status *out);

/* One diagnostic period: the loop's snapshot and the CAN backend's counters, now and one
 * period before (the parts compare the two). */
struct health_period {
	struct maglev_snapshot s, prev;
	struct hw_socketcan_stats can, can_prev;
	bool have_prev;
};
/* A new period from b (false, and p unchanged, when the loop shows no state). */
bool health_period_take(struct health_period *p, const struct bench *b);
/* The parts' input for period p of bench b: the CAN counters on that backend, the injected
 * faults (injected) on the simulated rig, the recorder's counters (rec, NULL: none), the
 * goals the node refused before the core. */
void health_input_of(struct health_input *in, const struct health_period *p,
		     const struct bench *b, const struct recorder_stats *rec,
		     const struct sim_faults *injected, uint64_t node_goals_rejected);

#define HEALTH_STATUS_LINE_MAX 512
/* The status line the node prints (~print_status): loop time, mode, the translational and
 * rotational tracking errors' lengths (um, urad), the height (mm), the largest current, the
 * loop's rate and overruns, the latched faults, after the bench's namespace ns (its ROS
 * namespace without the leading /, "maglev" for "" or NULL). No newline. */
void health_status_line(const struct maglev_snapshot *s, const char *ns, char *buf, size_t len);

#ifdef __cplusplus
}
#endif

#endif
