/* params.c - the configuration tables and their loader (see params.h).
 *
 * Every configurable number of the core is listed here once, with its key, default (NAN:
 * must be given), range and unit; docs/architecture.md and the YAML files under config/
 * follow these tables.
 */
#include "maglev/params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/controller.h"
#include "maglev/hw_sim.h"
#include "maglev/loop.h"
#include "maglev/rig.h"

#define REQ NAN
#define RIG(key, field, min, max, unit) \
	{"rig/" key, offsetof(struct rig_params, field), REQ, min, max, unit}
#define KIND(k, name)                                                                      \
	RIG(name "/turns", kind[k].turns, 1, 1e6, "turns"),                                \
	RIG(name "/coil_outer_d_m", kind[k].coil_outer_d_m, 1e-4, 1, "m"),                 \
	RIG(name "/coil_inner_d_m", kind[k].coil_inner_d_m, 0, 1, "m"),                    \
	RIG(name "/coil_length_m", kind[k].coil_length_m, 1e-4, 1, "m"),                   \
	RIG(name "/wire_d_m", kind[k].wire_d_m, 1e-5, 0.01, "m"),                          \
	RIG(name "/magnet_d_m", kind[k].magnet_d_m, 1e-4, 1, "m"),                         \
	RIG(name "/magnet_length_m", kind[k].magnet_length_m, 1e-4, 1, "m"),               \
	RIG(name "/current_limit_a", kind[k].current_limit_a, 1e-3, 100, "A"),             \
	RIG(name "/bias_current_a", kind[k].bias_current_a, -1, 100,                       \
	    "A (-1: solved for weight balance)"),                                          \
	RIG(name "/paper_k_axial_n_per_m", kind[k].paper_k_axial_n_per_m, -1e6, 1e6, "N/m"), \
	RIG(name "/paper_k_radial_n_per_m", kind[k].paper_k_radial_n_per_m, -1e6, 1e6, "N/m"), \
	RIG(name "/paper_k_force_n_per_a", kind[k].paper_k_force_n_per_a, 1e-6, 1e3, "N/A")

static const struct param_desc rig_desc[] = {
	KIND(RIG_CENTERING, "centering"),
	KIND(RIG_STABILIZING, "stabilizing"),
	KIND(RIG_LEVITATING, "levitating"),
	RIG("magnet_br_t", magnet_br_t, 0.01, 2.0, "T"),
	RIG("damping/trans_n_s_per_m", damping_trans_n_s_per_m, 0, 1e3, "N s/m"),
	RIG("damping/rot_n_m_s", damping_rot_n_m_s, 0, 10, "N m s"),
	RIG("gravity_m_s2", gravity_m_s2, 0, 20, "m/s^2"),
	RIG("sensor/range_min_m", sensor_range_min_m, 0, 0.1, "m"),
	RIG("sensor/range_max_m", sensor_range_max_m, 0, 0.1, "m"),
	RIG("sensor/noise_m", sensor_noise_m, 0, 1e-3, "m"),
	RIG("sensor/resolution_m", sensor_resolution_m, 0, 1e-4, "m"),
	RIG("sensor/rate_hz", sensor_rate_hz, 10, 1e6, "Hz"),
	RIG("sensor/latency_s", sensor_latency_s, 0, 0.01, "s"),
	RIG("sensor/silent_after_s", sensor_silent_after_s, 1e-4, 0.1, "s"),
	RIG("amplifier/bandwidth_hz", amp_bandwidth_hz, 1, 1e6, "Hz"),
	RIG("amplifier/supply_v", amp_supply_v, 0.1, 1000, "V"),
	RIG("pads/stiffness_n_per_m", pad_stiffness_n_per_m, 1, 1e8, "N/m"),
	RIG("pads/damping_n_s_per_m", pad_damping_n_s_per_m, 0, 1e5, "N s/m"),
	RIG("pads/friction", pad_friction, 0, 5, "1"),
};

#define CTL(key, field, def, min, max, unit) \
	{"controller/" key, offsetof(struct ctl_config, field), def, min, max, unit}
static const struct param_desc ctl_desc[] = {
	CTL("bandwidth_trans_hz", bandwidth_trans_hz, 15, 0.1, 500, "Hz"),
	CTL("bandwidth_rot_hz", bandwidth_rot_hz, 15, 0.1, 500, "Hz"),
	CTL("observer_bandwidth_hz", observer_bandwidth_hz, 120, 1, 5000, "Hz"),
	CTL("workspace_trans_m", workspace_trans_m, 1e-3, 1e-6, 5e-3, "m"),
	CTL("workspace_rot_rad", workspace_rot_rad, 0.017453292519943295, 1e-6, 0.1, "rad"),
	CTL("speed_trans_m_s", speed_trans_m_s, 0.025, 1e-6, 1, "m/s"),
	CTL("speed_rot_rad_s", speed_rot_rad_s, 0.5, 1e-6, 10, "rad/s"),
	CTL("accel_trans_m_s2", accel_trans_m_s2, 1.0, 1e-6, 50, "m/s^2"),
	CTL("accel_rot_rad_s2", accel_rot_rad_s2, 20, 1e-6, 1000, "rad/s^2"),
	CTL("jerk_trans_m_s3", jerk_trans_m_s3, 100, 1e-3, 1e5, "m/s^3"),
	CTL("jerk_rot_rad_s3", jerk_rot_rad_s3, 2000, 1e-3, 1e6, "rad/s^3"),
	CTL("liftoff_ramp_s", liftoff_ramp_s, 0.3, 0.01, 10, "s"),
	CTL("landing_speed_m_s", landing_speed_m_s, 0.002, 1e-5, 0.005, "m/s"),
	CTL("landing_lost_speed_m_s", landing_lost_speed_m_s, 0.008, 1e-5, 0.01,
	    "m/s, peak; touchdown is slower"),
	CTL("lost_ramp_s", lost_ramp_s, 0.5, 0.01, 10, "s"),
	CTL("sensor_grace_s", sensor_grace_s, 0.002, 0, 0.02, "s"),
	CTL("landing_press_m", landing_press_m, 5e-5, 0, 1e-3, "m"),
	CTL("landed_dwell_s", landed_dwell_s, 0.1, 0, 10, "s"),
	CTL("touchdown_speed_max_m_s", touchdown_speed_max_m_s, 0.005, 1e-4, 0.05, "m/s"),
	CTL("max_error_trans_m", max_error_trans_m, 5e-4, 1e-6, 1e-2, "m"),
	CTL("max_error_rot_rad", max_error_rot_rad, 0.01, 1e-6, 0.2, "rad"),
	CTL("envelope_margin_trans_m", envelope_margin_trans_m, 2e-4, 1e-6, 1e-3, "m"),
	CTL("envelope_margin_rot_rad", envelope_margin_rot_rad, 3.5e-3, 1e-5, 0.02, "rad"),
	CTL("envelope_speed_trans_m_s", envelope_speed_trans_m_s, 0.1, 1e-4, 1, "m/s"),
	CTL("envelope_speed_rot_rad_s", envelope_speed_rot_rad_s, 2.0, 1e-3, 20, "rad/s"),
	CTL("pad_clearance_m", pad_clearance_m, 1e-4, 0, 1e-3, "m"),
	CTL("envelope_persist_s", envelope_persist_s, 0.004, 0, 0.02, "s"),
	CTL("integral_limit_trans_m_s2", integral_limit_trans_m_s2, 3, 0, 100, "m/s^2"),
	CTL("integral_limit_rot_rad_s2", integral_limit_rot_rad_s2, 100, 0, 1e4, "rad/s^2"),
	/* gains overriding the derived ones, per axis (0: derived from the bandwidth) */
#define GAINS(ax, i)                                                                     \
	CTL("gains/kp_" ax, kp_override[i], 0, 0, 1e9, "1/s^2 (acceleration per error)"),  \
	CTL("gains/kd_" ax, kd_override[i], 0, 0, 1e6, "1/s"),                              \
	CTL("gains/ki_" ax, ki_override[i], 0, 0, 1e12, "1/s^3")
	GAINS("x", 0), GAINS("y", 1), GAINS("z", 2), GAINS("psi", 3), GAINS("phi", 4),
	GAINS("theta", 5),
#undef GAINS
};

#define SIM(key, field, def, min, max, unit) \
	{"sim/" key, offsetof(struct sim_config, field), def, min, max, unit}
static const struct param_desc sim_desc[] = {
	SIM("rate_hz", rate_hz, 10000, 100, 1e6, "Hz"),
	SIM("seed", seed, 1, 0, 4294967295.0, "1"),
	SIM("noise_scale", noise_scale, 1, 0, 1000, "1"),
	SIM("stiffness_scale", stiffness_scale, 1, 0, 10, "1"),
	SIM("force_scale", force_scale, 1, 0.01, 10, "1"),
	SIM("field_degree", field_degree, 4, 0, 5, "1, 0: tables at every stage"),
	SIM("field_magnet_layers", field_magnet_layers, 8, 1, 32, "1: each magnet one dipole"),
	SIM("field_box_trans_m", field_box_trans_m, 0.0012, 1e-4, 0.005, "m"),
	SIM("field_box_rot_rad", field_box_rot_rad, 0.022, 1e-3, 0.1, "rad"),
};

#define LOOP(key, field, def, min, max, unit) \
	{"loop/" key, offsetof(struct loop_config, field), def, min, max, unit}
static const struct param_desc loop_desc[] = {
	LOOP("rate_hz", rate_hz, 2000, 500, 10000, "Hz"),
	LOOP("rt_priority", rt_priority, 80, 0, 99, "SCHED_FIFO priority, 0: none"),
	LOOP("lock_memory", lock_memory, 1, 0, 1, "bool"),
	LOOP("cpu", cpu, -1, -1, 1023, "CPU index, -1: not pinned"),
};

const struct param_table params_rig_table = {"rig", rig_desc, MAGLEV_ARRAY_SIZE(rig_desc)};
const struct param_table params_ctl_table = {"controller", ctl_desc,
					     MAGLEV_ARRAY_SIZE(ctl_desc)};
const struct param_table params_sim_table = {"sim", sim_desc, MAGLEV_ARRAY_SIZE(sim_desc)};
const struct param_table params_loop_table = {"loop", loop_desc,
					      MAGLEV_ARRAY_SIZE(loop_desc)};

int params_load(const struct param_table *table, void *obj, const struct param_source *src,
		char *err, size_t errlen)
{
	for (size_t i = 0; i < table->n; i++) {
		const struct param_desc *d = &table->desc[i];
		double *field = (double *)(void *)((char *)obj + d->offset);
		double v = d->def;
		int rc = src->get(src->ctx, d->key, &v);

		if (rc == MAGLEV_ENOENT) {
			if (isnan(d->def)) {
				snprintf(err, errlen, "%s: missing (%s)", d->key, d->unit);
				return MAGLEV_ENOENT;
			}
			v = d->def;
		} else if (rc != 0) {
			snprintf(err, errlen, "%s: not a number", d->key);
			return MAGLEV_EINVAL;
		}
		if (!isfinite(v)) {
			snprintf(err, errlen, "%s: must be finite", d->key);
			return MAGLEV_EINVAL;
		}
		if (v < d->min || v > d->max) {
			snprintf(err, errlen, "%s: %g is outside %g .. %g %s", d->key, v, d->min,
				 d->max, d->unit);
			return MAGLEV_ERANGE;
		}
		*field = v;
	}
	return 0;
}
