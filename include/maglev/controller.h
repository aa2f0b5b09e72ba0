/* controller.h - the coil controller: modes, six-axis feedback, and the hand-over to the
 * allocator. The design: docs/control.md.
 *
 * Control law: with e = q_est - q_ref on each axis,
 *   a = a_ref - kd (v_est - v_ref) - kp e - ki int(e)
 *   w = M a + D v_est - (W(q_est) bias + gravity)
 * where W(q) bias is the model's magnetic wrench of the bias currents at the present pose
 * (with the linear model: B bias - K q), so that, on the model, every axis behaves as a
 * triple pole at its bandwidth w_c (kp = 3 w_c^2, kd = 3 w_c, ki = w_c^3), including the
 * axes the model says are unstable. w goes through the allocator to the coils, with the
 * current-to-wrench map at the present pose when the model has one (ctl_set_wrench_map).
 *
 * Modes: idle (coils off, on the pads) -> lift-off (currents ramped in with the reference
 * held at the landed pose, then a smooth rise to the goal) -> hold (tracks goals) ->
 * landing (smooth descent onto the pads, currents ramped out) -> idle. A latched fault
 * (sensors, backend, e-stop, tracking) starts a landing and blocks lift-off until reset.
 */
#ifndef MAGLEV_CONTROLLER_H
#define MAGLEV_CONTROLLER_H

#include "maglev/alloc.h"
#include "maglev/ctl_builtin.h"
#include "maglev/ctl_plugin.h"
#include "maglev/estimator.h"
#include "maglev/hw_io.h"
#include "maglev/model.h"
#include "maglev/traj.h"
#include "maglev/params.h"

struct ctl_config {
	double bandwidth_trans_hz, bandwidth_rot_hz;
	double observer_bandwidth_hz;
	double workspace_trans_m, workspace_rot_rad;
	double speed_trans_m_s, speed_rot_rad_s;
	double accel_trans_m_s2, accel_rot_rad_s2;
	double jerk_trans_m_s3, jerk_rot_rad_s3;
	double liftoff_ramp_s;
	double landing_speed_m_s;
	double landing_lost_speed_m_s; /* the landing on a degraded pose: quicker */
	double lost_ramp_s;        /* no reading at all: the currents ramp out over this */
	double sensor_grace_s;     /* no valid pose for longer than this latches a sensor
				    * fault; shorter dropouts coast on the observer's model
				    * prediction (a lost sample or two) */
	double landing_press_m;   /* the landing reference ends this far into the pads */
	double landed_dwell_s;
	double touchdown_speed_max_m_s; /* the landing reference reaches the pads slower */
	double max_error_trans_m, max_error_rot_rad; /* beyond: tracking fault */
	/* the envelope on the estimated state: beyond the workspace (the lift-off's box while
	 * rising) by the margin, or faster than the speed: envelope fault */
	double envelope_margin_trans_m, envelope_margin_rot_rad;
	double envelope_speed_trans_m_s, envelope_speed_rot_rad_s;
	double envelope_persist_s; /* beyond the envelope for longer than this: the fault */
	double coil_temp_margin_k;  /* a coil predicted this close to its insulation class
				     * lands the bench; a lift-off waits until every coil is
				     * twice this below it */
	double coil_temp_horizon_s; /* the prediction: the present heating over this long */
	/* a goal that brings a landing foot closer than this to its pad is rejected (the
	 * workspace box's low, tilted corners: model_pad_gap_min_m) */
	double pad_clearance_m;
	double integral_limit_trans_m_s2, integral_limit_rot_rad_s2;
	/* a plug-in's authority (ctl_plugin.h): its acceleration beyond what the bench's own
	 * law asks, at most this on each axis; held to it for longer than the persistence,
	 * the bench takes over */
	double plugin_authority_trans_m_s2, plugin_authority_rot_rad_s2;
	double plugin_limited_persist_s;
	/* in its own thread (ctl_runner.h): its output due within this fraction of the
	 * period; late for longer than the persistence (or never back), the bench takes over */
	double plugin_deadline_fraction, plugin_late_persist_s;
	/* per axis, overriding the derived gains when > 0 */
	double kp_override[AX_COUNT], kd_override[AX_COUNT], ki_override[AX_COUNT];
};

enum ctl_mode {
	CTL_IDLE = 0,
	CTL_LIFTOFF = 1,
	CTL_HOLD = 2,
	CTL_LANDING = 3,
};

enum ctl_request {
	CTL_REQ_NONE = 0,
	CTL_REQ_LEVITATE,
	CTL_REQ_LAND,
	CTL_REQ_ESTOP,
	CTL_REQ_RESET,
};

enum ctl_fault {
	CTL_FAULT_SENSOR = 1u << 0,   /* the valid readings do not determine the pose */
	CTL_FAULT_BACKEND = 1u << 1,  /* the backend failed to read or write */
	CTL_FAULT_ESTOP = 1u << 2,    /* an e-stop was requested */
	CTL_FAULT_TRACKING = 1u << 3, /* the pose error exceeded its limit */
	CTL_FAULT_ENVELOPE = 1u << 4, /* the estimated pose or speed left the envelope */
	CTL_FAULT_OVERTEMP = 1u << 5, /* a coil predicted within coil_temp_margin_k of its
				       * insulation class (thermal.h) */
};

/* What the node asks of the loop. Each field group has its own sequence number, so a
 * request and a goal posted between two cycles are both seen. */
struct ctl_command {
	uint32_t request_seq;
	int32_t request;        /* enum ctl_request */
	uint32_t goal_seq;
	double goal[AX_COUNT];  /* platform pose in maglev_base */
	/* axes (bit AX_*) left to the magnets alone while holding, for the free-vibration
	 * experiment: no feedback on them, the bias currents' own stiffness and the rig's
	 * damping act; a released axis is watched by the envelope (the workspace plus its
	 * margin), not by the tracking limit.
	 * Taken when release_seq changes, in hold only; leaving hold (a landing, a fault)
	 * forgets it, so a new lift-off never starts with an axis released. Clearing a bit
	 * re-engages the axis on a smooth move back.
	 * A release is a lease: it lasts release_for_s of loop time (0 < it <= CTL_RELEASE_MAX_S)
	 * from the cycle that takes it, then every axis is held again by the controller
	 * itself, whatever the client does. The same mask posted again renews it from that
	 * cycle. A release with a lease out of range is ignored (what was released stays so
	 * until its own lease ends); an empty mask needs none. */
	uint32_t release_seq;
	uint32_t release_mask;
	double release_for_s;
	/* a renewal only: taken when exactly release_mask is released now, else ignored
	 * (counted): a renewal that arrives after its lease ran out frees nothing again */
	bool release_renew;
	/* identification (the calibration, calib.h): a multisine added to the currents the
	 * hold commands, coil j's excite_amp_a[j] sin(2 pi excite_freq_hz[j] (t - t0)), t0 the
	 * cycle that takes it, for excite_for_s of loop time (a lease, at most
	 * CTL_EXCITE_MAX_S), in hold only (leaving hold ends it); each coil's sum clamped to
	 * its limit. Taken when excite_seq changes; excite_for_s 0 ends it. Refused (counted,
	 * nothing changes) with an amplitude out of 0 .. CTL_EXCITE_MAX_FRACTION of the coil's
	 * limit, a frequency out of 0 .. a quarter of the loop rate, a lease out of range, or
	 * with axes released or a plug-in holding. */
	uint32_t excite_seq;
	double excite_for_s;
	double excite_amp_a[MAGLEV_MAX_COILS];
	double excite_freq_hz[MAGLEV_MAX_COILS];
};

/* The longest lease of a release (ctl_command.release_for_s), s */
#define CTL_RELEASE_MAX_S 60.0
/* The longest excitation (ctl_command.excite_for_s), s, and its largest amplitude, of
 * each coil's limit */
#define CTL_EXCITE_MAX_S 60.0
#define CTL_EXCITE_MAX_FRACTION 0.25

struct field_poly;

struct controller {
	struct ctl_config cfg;
	const struct lin_model *lin;
	const struct rig *rig;     /* the pads, for the goals' clearance */
	struct field_poly *wmap;   /* the model's W(q), or NULL: the linear model */
	uint64_t wmap_misses;      /* cycles outside wmap's box (the linear model used) */
	bool alloc_linear;         /* the allocator holds the linear model's P */
	/* W(q) of the last evaluation, at wmap_q, and the allocator's P for it: used again
	 * while the pose stays within CTL_WMAP_REUSE_* of wmap_q (step_feedback) */
	bool wmap_valid;
	double wmap_q[AX_COUNT];
	double wmap_W[AX_COUNT][MAGLEV_MAX_COILS];
	uint64_t wmap_evals;       /* evaluations of W(q) (the rest reused it) */
	struct alloc alloc;
	double dt_s;
	/* the bench's own feedback law (ctl_builtin.h: gains, integral limits, the integral),
	 * stepped through its plug-in ops every cycle */
	struct ctl_builtin pid;
	struct traj_limits lim, landing_lim, lost_landing_lim;
	struct traj_limits liftoff_lim; /* lim in a box that takes in the landed pose */
	/* state */
	enum ctl_mode mode;
	int phase;
	uint32_t faults;
	double t_phase_s;
	double gain;               /* scales every current: ramps at lift-off and landing */
	double invalid_s;          /* how long the pose has been invalid, in a mode not idle */
	double gain_ramp_from;
	struct traj traj;
	double goal[AX_COUNT];
	double ref[AX_COUNT], ref_v[AX_COUNT], ref_a[AX_COUNT];
	double err[AX_COUNT];
	double wrench[AX_COUNT];
	/* the magnets' wrench the currents commanded this cycle ask for, on the controller's
	 * model at the estimated pose (step_allocate), gravity excluded: N, N m in the base
	 * frame about the platform's origin; 0 when the coils are off or ramping out blind
	 * (a calibration's excitation, added after, is not in it) */
	double wrench_cmd[AX_COUNT];
	double wrench_bias[AX_COUNT]; /* the bias currents' net wrench this cycle (with gravity) */
	bool wrench_at_pose;          /* step_feedback used W(q) (wmap_W), else the linear B */
	double current_a[MAGLEV_MAX_COILS];
	bool saturated;
	double landed_z_m;
	uint32_t last_request_seq, last_goal_seq;
	uint32_t released;          /* the axes released now (ctl_command.release_mask) */
	const struct est_state *est_now; /* this step's estimate (valid during ctl_step only) */
	uint32_t last_release_seq;
	double release_until_s;     /* the lease of the axes released ends at this loop time */
	uint64_t releases_expired;  /* leases that ran out (the axes held again by the bench) */
	uint64_t releases_refused;  /* releases ignored: a lease out of range */
	/* the excitation (ctl_command.excite_*) under way: until excite_until_s, from t0 */
	uint32_t last_excite_seq;
	bool exciting;
	double excite_t0_s, excite_until_s;
	double excite_amp_a[MAGLEV_MAX_COILS], excite_w_rad_s[MAGLEV_MAX_COILS];
	uint64_t excites_refused;   /* excitations ignored: out of range, or not in hold */
	uint64_t excite_clamped;    /* cycles in which an excited coil's sum was clamped */
	uint64_t goals_accepted, goals_rejected, requests_refused;
	uint64_t goals_repeated;
	uint64_t goals_near_pads;   /* rejected: a foot within pad_clearance_m of its pad */    /* accepted, the active goal already: no new move */
	uint32_t envelope_axis;     /* the axes outside when the envelope fault latched (AX_*) */
	double coil_temp_pred_c;    /* the hottest coil's predicted temperature (ctl_coil_temps) */
	double coil_temp_now_c;     /* and the hottest one's present temperature */
	int32_t coil_temp_coil;     /* which coil the prediction is */
	int32_t overtemp_coil;      /* the coil when CTL_FAULT_OVERTEMP latched */
	double envelope_out_s;      /* how long the estimate has been outside the envelope */
	/* a plug-in's feedback in hold (ctl_plugin.h); NULL: the bench's own alone. plugin
	 * points to the bench's copy of its ops and name, taken at ctl_plugin_use (its own
	 * memory is its to change) */
	const struct ctl_plugin_ops *plugin;
	struct ctl_plugin_ops plugin_ops;
	char plugin_name[32];
	void *plugin_state;
	bool plugin_running;        /* it has the coils this cycle (started, in hold) */
	int plugin_stopped;         /* enum ctl_plugin_stop: why the bench took it over */
	uint64_t plugin_cycles;     /* cycles it had the coils */
	uint64_t plugin_clamped;    /* cycles a current it asked for was clamped to its limit */
	uint64_t plugin_takeovers;  /* times the bench took over from it */
	uint64_t plugin_limited;    /* cycles its output was held to its authority */
	double plugin_limited_s;    /* how long it has been, without a break */
	struct ctl_plugin_inputs plugin_in; /* this cycle's (the raw part: ctl_plugin_sense) */
	struct ctl_runner *plugin_runner; /* its thread with a deadline (ctl_runner.h), or NULL:
					   * it runs in the cycle's */
	uint64_t plugin_late;       /* cycles its output did not come in time */
	double plugin_late_s;       /* how long it has been late, without a break */
	int64_t plugin_took_ns;     /* this cycle's call in its thread (ctl_runner_step), or -1 */
	bool plugin_currents;       /* this cycle's currents are the plug-in's (below) */
	double plugin_current_a[MAGLEV_MAX_COILS];
};

/* How far the pose may move from where W(q) was evaluated before it is evaluated again:
 * W changes by at most 0.02 % (relative) over such a step on the package's rig, under a
 * tenth of the polynomial fit's own RMS error (test_controller.c), and the estimate's
 * noise in hold mostly stays inside it (docs/benchmarks.md: W evaluated in 200 of 9000
 * cycles of maglev_bench_cycle, lift-off included). */
#define CTL_WMAP_REUSE_TRANS_M 1e-6
#define CTL_WMAP_REUSE_ROT_RAD 2e-5

/* Why the bench's own controller took over from a plug-in. */
enum ctl_plugin_stop {
	CTL_PLUGIN_OK = 0,          /* not stopped */
	CTL_PLUGIN_NONFINITE,       /* a NaN or an infinity in its output */
	CTL_PLUGIN_GAVE_UP,         /* its step returned nonzero */
	CTL_PLUGIN_DIVERGED,        /* the pose error past half the tracking limit */
	CTL_PLUGIN_LATE,            /* no output within its deadline (a runner's report) */
	CTL_PLUGIN_LIMITED,         /* held to its authority for longer than the persistence */
	CTL_PLUGIN_BAD_KIND,        /* an output kind that is neither a wrench nor currents */
	CTL_PLUGIN_STALE,           /* its step returned CTL_PLUGIN_RC_STALE */
};
const char *ctl_plugin_stop_name(int why);

/* Gains from the model and the configured bandwidths. Start-up only. */
int ctl_init(struct controller *c, const struct ctl_config *cfg, const struct rig *rig,
	     const struct lin_model *lin, double dt_s, char *err, size_t errlen);

/* Use W(q) of a field model (field_poly.h) for the bias wrench and the allocation at the
 * present pose. The controller evaluates it every cycle (a few us); it must be the
 * controller's own (not shared with another thread). Start-up only. */
void ctl_set_wrench_map(struct controller *c, struct field_poly *wmap);

/* The largest speed at which a landing reference with limits lim reaches the pads, from
 * any height up to z_top_m. Start-up only. */
double ctl_landing_contact_speed(const struct controller *c, const struct traj_limits *lim,
				 double z_top_m);

/* The longest landing from hold: from the workspace's corner to the pads, the dwell and
 * the ramp-out (s). Start-up only. */
double ctl_landing_time_max_s(const struct controller *c);

/* The coils' temperatures for this cycle's step (the loop's estimate, thermal.h): the
 * hottest one now, and the hottest predicted coil_temp_horizon_s ahead. RT. */
void ctl_coil_temps(struct controller *c, double hottest_now_c, double predicted_c, int coil);
/* The predicted temperature that lands the bench, and the one below which every coil must
 * be for a lift-off (C). */
double ctl_coil_temp_land_c(const struct controller *c);
double ctl_coil_temp_liftoff_c(const struct controller *c);

/* Hand the feedback in hold to a plug-in: ops (ctl_plugin_check()ed) with its state,
 * init()ed, from the next cycle in hold on (start() then); NULL: the bench's own. A
 * plug-in the bench took over from stays stopped until handed over again. Between
 * cycles, from the thread that runs them. */
void ctl_plugin_use(struct controller *c, const struct ctl_plugin_ops *ops, void *state);
/* Run the plug-in's code in runner's thread (NULL: in the cycle's own) from the next
 * cycle. Between cycles, from the thread that runs them. */
struct ctl_runner;
void ctl_plugin_use_runner(struct controller *c, struct ctl_runner *runner);
/* This cycle's raw readings for a plug-in's inputs: the gaps, the coil currents and their
 * temperatures (the estimate and the reference are the controller's own). RT. */
void ctl_plugin_sense(struct controller *c, const struct hw_sample *sample,
		      const double coil_temp_c[]);

/* One cycle at time t_s: take the command, update mode and reference, compute the coil
 * currents into out. backend_ok: the last read and write succeeded. RT: every cycle. */
void ctl_step(struct controller *c, double t_s, const struct est_state *est,
	      const struct ctl_command *cmd, bool backend_ok, struct hw_command *out);

/* 0 when a goal is finite and inside the configured workspace; else MAGLEV_ERANGE and, when
 * bad_axis is not NULL, the first axis that is not there in *bad_axis. RT-safe. */
int ctl_goal_check(const struct ctl_config *cfg, const double goal[AX_COUNT], int *bad_axis);

const char *ctl_mode_name(int mode);

/* The checks of a goal from outside (a PoseStamped, a MoveTo): position p_m and orientation
 * quaternion (x y z w) finite, the quaternion's length within quat_tolerance of 1. 0, or
 * MAGLEV_EINVAL with the reason in why. Not for the cycle (it formats text). */
int ctl_goal_pose_check(const double p_m[3], const double quat_xyzw[4], double quat_tolerance,
		   char *why, size_t whylen);

/* A checked pose in maglev_base (after any frame transform) as the core's goal q: the
 * quaternion normalised, turned into the angles, and the workspace checked (the reason
 * names the axis, its value and the limit). 0 and q, or MAGLEV_ERANGE / MAGLEV_EINVAL with
 * the reason in why. Not for the cycle. */
int ctl_goal_from_pose(const struct ctl_config *cfg, const double p_m[3],
		       const double quat_xyzw[4], double q[AX_COUNT], char *why, size_t whylen);

/* What may be tuned while the loop runs (dynamic_reconfigure), within safe bounds. The
 * landing's limits are not among them: they were checked against the touchdown speed at
 * start-up. A move under way keeps its plan; the next one uses the new limits. */
enum ctl_tuning_key {
	CTL_TUNE_BANDWIDTH_TRANS,
	CTL_TUNE_BANDWIDTH_ROT,
	CTL_TUNE_SPEED_TRANS,
	CTL_TUNE_SPEED_ROT,
	CTL_TUNE_ACCEL_TRANS,
	CTL_TUNE_ACCEL_ROT,
	CTL_TUNE_JERK_TRANS,
	CTL_TUNE_JERK_ROT,
	CTL_TUNE_MAX_ERROR_TRANS,
	CTL_TUNE_MAX_ERROR_ROT,
	CTL_TUNING_COUNT
};

struct ctl_tuning {
	uint32_t seq;                      /* the loop applies each new seq once */
	double value[CTL_TUNING_COUNT];    /* SI units, enum ctl_tuning_key order */
};

struct ctl_tuning_bound {
	const char *name; /* as the controller/ parameter */
	double min, max;  /* the bandwidths' max is also 1/20 of the loop rate */
	const char *unit;
};
extern const struct ctl_tuning_bound ctl_tuning_bounds[CTL_TUNING_COUNT];

/* The tunable values of a configuration. */
void ctl_tuning_from_config(const struct ctl_config *cfg, struct ctl_tuning *t);

/* 0 when every value is within its safe bound at loop period dt_s, else MAGLEV_ERANGE and
 * (err not NULL) which one and why. RT-safe with err NULL. */
int ctl_tuning_check(const struct ctl_tuning *t, double dt_s, char *err, size_t errlen);

/* Apply a checked tuning: gains (those not overridden), integral limits, move and tracking
 * limits; the integral action carries over unchanged (bumpless). Out-of-bounds tunings
 * are ignored. RT-safe. */
void ctl_tune(struct controller *c, const struct ctl_tuning *t);

/* The controller/ parameters (struct ctl_config). */
extern const struct param_table ctl_param_table;

#endif
