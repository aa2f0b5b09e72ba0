/* ctl_plugin.h - a controller of one's own on the bench: the feedback law while the
 * platform holds, as a small ops table (like a backend's, hw.h). The bench keeps
 * everything else: the modes (lift-off and landing are always its own controller's), the
 * reference from the trajectory, the allocation of a wrench within the current limits,
 * the envelope, the thermal limits, the touchdown. docs/controllers.md explains.
 *
 * The real-time contract of step(): called once a cycle, in hold only, from the thread
 * that runs the cycle. No allocation, no locks, no blocking call, no I/O: it computes from
 * its inputs and its own state (storage the bench gives: state_size bytes) and returns.
 * Budget: the cycle's period less the bench's own part (docs/benchmarks.md).
 *
 * What the bench does with a step's output, every cycle:
 *   - currents are clamped to each coil's limit (and counted);
 *   - its authority is bounded: the acceleration its output gives beyond what the bench's
 *     own law asks this cycle is at most controller/plugin_authority_* on every axis (the
 *     difference is scaled down until it is: the output then lies between the bench's own
 *     and the plug-in's, so a current stays within its limit); a wrench is allocated to
 *     the coils within their limits (alloc.h), like the bench's own;
 *   - held to its authority for longer than controller/plugin_limited_persist_s, a
 *     non-finite number anywhere, a step that returns nonzero, or a pose error past half
 *     the tracking limit (max_error_*: diverging) stops the plug-in: the bench's own
 *     controller takes over from the next cycle on (that same cycle for a bad output),
 *     bumpless (it runs beside the plug-in every cycle, so its reference and integrator
 *     are current), and holds;
 *   - past the tracking limit, the envelope or a thermal limit, it lands as always.
 */
#ifndef MAGLEV_CTL_PLUGIN_H
#define MAGLEV_CTL_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#include "maglev/common.h"
#include "maglev/model.h"
#include "maglev/params.h"
#include "maglev/rig.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The interface's version: a plug-in built against another is refused at load. */
#define CTL_PLUGIN_ABI 2

/* What a plug-in is given each cycle (SI units, the core's axis order X Y Z psi phi
 * theta: common.h). */
struct ctl_plugin_inputs {
	double t_s, dt_s;                      /* the loop's time and period */
	double q[AX_COUNT], v[AX_COUNT];       /* the estimated pose and its rate */
	double ref[AX_COUNT], ref_v[AX_COUNT], ref_a[AX_COUNT]; /* the trajectory's reference */
	double bias_wrench[AX_COUNT];          /* the bias currents' wrench less the weight, at
						* q (the model's): what the coils give with no
						* command on top */
	uint32_t released_mask;                /* axes left to the magnets (free vibration):
						* a wrench on them is not applied */
	int32_t mode;                          /* enum ctl_mode (controller.h): CTL_HOLD
						* whenever a plug-in steps */
	int32_t integrate;                     /* 1 when an integral may grow this cycle:
						* the bench's allocation did not saturate in
						* the last (anti-windup), in hold or rising */
	double wrench_bench[AX_COUNT];         /* what the bench's own law asks this cycle,
						* on top of the bias: a start() that sets its
						* state to give the same is bumpless */
	int n_sensors;
	double gap_m[MAGLEV_MAX_SENSORS];      /* the raw gap readings */
	uint32_t gap_valid_mask;
	int n_coils;
	double current_a[MAGLEV_MAX_COILS];    /* measured (or, without, the last commanded) */
	double coil_temp_c[MAGLEV_MAX_COILS];  /* the windings' estimated temperatures */
	double current_limit_a[MAGLEV_MAX_COILS];
};

enum ctl_plugin_output_kind {
	CTL_PLUGIN_WRENCH = 0,   /* wrench: the coils' wrench on top of the bias (allocated) */
	CTL_PLUGIN_CURRENTS = 1, /* current_a: every coil's current, bias included */
};

struct ctl_plugin_output {
	int kind;                              /* enum ctl_plugin_output_kind */
	double wrench[AX_COUNT];               /* N, N m */
	double current_a[MAGLEV_MAX_COILS];
};

/* What a plug-in designs with, at init. */
struct ctl_plugin_model {
	const struct rig *rig;                 /* the rig's description */
	const struct lin_model *lin;           /* the controller's linear model at the
						* operating point (model.h): M, D, K, B, bias */
	double dt_s;                           /* the loop's period */
	double bandwidth_trans_hz, bandwidth_rot_hz; /* the bench's own, as a starting point */
	double integral_limit_trans_m_s2, integral_limit_rot_rad_s2; /* the bench's own: the
						* most acceleration its integrals give */
};

struct ctl_plugin_ops {
	uint32_t abi;            /* CTL_PLUGIN_ABI */
	const char *name;        /* for the reports: [a-z0-9_]+, under 32 characters */
	size_t state_size;       /* bytes of state the bench provides (aligned for double) */
	/* Start-up: design from m, and read this plug-in's parameters from params (keys below
	 * its own prefix, e.g. "pid/kp_scale"; NULL: none). 0, or nonzero and why in err. */
	int (*init)(void *state, const struct ctl_plugin_model *m,
		    const struct param_source *params, char *err, size_t errlen);
	/* It takes over in the cycle of in, from the state there (bumpless). RT. */
	void (*start)(void *state, const struct ctl_plugin_inputs *in);
	/* One cycle: out from in. 0, or nonzero to give up (the bench takes over);
	 * CTL_PLUGIN_RC_STALE to give up because what it steps from is stale (an external
	 * controller's commands stopped coming). RT. */
	int (*step)(void *state, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out);
	/* The bench took over or switched away. RT. */
	void (*stop)(void *state);
};

/* step()'s return: its inputs from elsewhere stopped coming in time (reported so). */
#define CTL_PLUGIN_RC_STALE 2

/* A shared object's one entry point, by this name: it returns its ops (static storage).
 * Define it with CTL_PLUGIN_EXPORT, which keeps it visible when the rest is hidden:
 *   CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *maglev_controller_plugin(void) { ... } */
#define CTL_PLUGIN_ENTRY "maglev_controller_plugin"
#define CTL_PLUGIN_EXPORT __attribute__((visibility("default")))
typedef const struct ctl_plugin_ops *(*ctl_plugin_entry_fn)(void);

/* The most state a plug-in may ask for, bytes. */
#define CTL_PLUGIN_STATE_MAX 65536

/* 0 when ops can be used: the ABI, a name, every function, its state size. MAGLEV_EINVAL
 * and why otherwise. Start-up only. */
int ctl_plugin_check(const struct ctl_plugin_ops *ops, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
