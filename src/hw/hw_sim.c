/* hw_sim.c - the simulated rig backend (see hw_sim.h). */
#include "maglev/hw_sim.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/linalg.h"

/* xorshift64* and Box-Muller: deterministic Gaussian sensor noise without libc state. */
static double sim_uniform(struct hw_sim *s)
{
	s->rng ^= s->rng >> 12;
	s->rng ^= s->rng << 25;
	s->rng ^= s->rng >> 27;
	return ((s->rng * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
}

static double sim_gauss(struct hw_sim *s)
{
	double u1, u2, r;

	if (s->spare_valid) {
		s->spare_valid = false;
		return s->spare;
	}
	do
		u1 = sim_uniform(s);
	while (u1 <= 1e-300);
	u2 = sim_uniform(s);
	r = sqrt(-2.0 * log(u1));
	s->spare = r * sin(2.0 * MAGLEV_PI * u2);
	s->spare_valid = true;
	return r * cos(2.0 * MAGLEV_PI * u2);
}

/* Sample every gap sensor now (noise, quantisation, range) into the ring. RT-safe. */
static void sim_sample(struct hw_sim *s, double t_s)
{
	const struct rig_params *p = &s->rig->params;
	int i = (s->ring_head + 1) % HW_SIM_RING;
	double R[3][3];

	la_pose_rotation(s->plant->q, R);
	s->ring[i].t_s = t_s;
	s->ring[i].valid_mask = 0;
	/* a lost sample: every sensor keeps its last value and time, as when frames are lost */
	const bool lost = s->faults.sample_loss > 0.0 && s->ring_count > 0 &&
			  sim_uniform(s) < s->faults.sample_loss;
	if (lost)
		s->samples_lost++;
	for (int k = 0; k < s->rig->n_sensors; k++) {
		if ((lost || (s->faults.silent_mask & (1u << k))) && s->ring_count > 0) {
			/* silent: the last value stays, and so does its time */
			const int prev = s->ring_head;
			s->ring[i].gap_m[k] = s->ring[prev].gap_m[k];
			s->ring[i].sampled_s[k] = s->ring[prev].sampled_s[k];
			if (s->ring[prev].valid_mask & (1u << k))
				s->ring[i].valid_mask |= 1u << k;
			continue;
		}
		s->ring[i].sampled_s[k] = t_s;
		if (s->faults.stuck_mask & (1u << k)) { /* frozen, and looks fresh */
			s->ring[i].gap_m[k] = s->stuck_gap_m[k];
			s->ring[i].valid_mask |= 1u << k;
			continue;
		}
		const struct rig_sensor *rs = &s->rig->sensor[k];
		double g = rig_sensor_gap_rot_m(rs, s->plant->q, R);
		g = rs->nominal_gap_m + s->sensor_gain[k] * (g - rs->nominal_gap_m) +
		    s->sensor_offset_m[k];
		if (s->noise_m > 0.0)
			g += s->noise_m * sim_gauss(s) *
			     ((s->faults.noisy_mask & (1u << k)) ? s->faults.noise_factor : 1.0);
		if (s->faults.offset_mask & (1u << k))
			g += s->faults.offset_m;
		if (p->sensor_resolution_m > 0.0)
			g = p->sensor_resolution_m * nearbyint(g / p->sensor_resolution_m);
		s->ring[i].gap_m[k] = g;
		if (isfinite(g) && g >= p->sensor_range_min_m && g <= p->sensor_range_max_m)
			s->ring[i].valid_mask |= 1u << k;
	}
	s->ring_head = i;
	if (s->ring_count < HW_SIM_RING)
		s->ring_count++;
}

static int sim_read(struct hw *hw, struct hw_sample *out)
{
	struct hw_sim *s = maglev_container_of(hw, struct hw_sim, hw);
	/* faults posted from another thread: copied out only after a new post */
	const uint32_t fault_version = mbox_version(&s->fault_box);
	struct hw_sim_fault_post fp;
	if (fault_version != s->fault_version_seen && mbox_try_read(&s->fault_box, &fp)) {
		if (fp.seq != s->fault_seq_applied)
			hw_sim_set_faults(s, &fp.f);
		s->fault_seq_applied = fp.seq;
		s->fault_version_seen = fault_version;
	}
	double due = s->t_s - s->rig->params.sensor_latency_s + 1e-12;
	int i = s->ring_head;

	/* the newest sample old enough to have arrived (the oldest at start-up) */
	for (int n = 1; n < s->ring_count && s->ring[i].t_s > due; n++)
		i = (i - 1 + HW_SIM_RING) % HW_SIM_RING;
	/* the cycle before's readings again (readings_late): the rest is this cycle's */
	const bool late = s->faults.readings_late > 0.0 && s->have_read &&
			  sim_uniform(s) < s->faults.readings_late;
	out->seq = s->seq;
	out->faults = (s->faults.amp_overtemp_mask | s->faults.amp_overcurrent_mask) ? HW_FAULT_AMP : 0;
	out->t_s = s->ring[i].t_s;
	out->n_sensors = s->rig->n_sensors;
	out->gap_valid_mask = s->ring[i].valid_mask;
	/* a reading not renewed for silent_after_s is not fresh: the backend's timeout */
	for (int k = 0; k < s->rig->n_sensors; k++)
		if (s->ring[i].t_s - s->ring[i].sampled_s[k] >
		    s->rig->params.sensor_silent_after_s + 1e-12)
			out->gap_valid_mask &= ~(1u << k);
	memcpy(out->gap_m, s->ring[i].gap_m, sizeof(double) * (size_t)s->rig->n_sensors);
	out->n_coils = s->rig->n_coils;
	memcpy(out->current_a, s->current_a, sizeof(double) * (size_t)s->rig->n_coils);
	out->truth_valid = true;
	plant_state(s->plant, out->truth_q, out->truth_v);
	memcpy(out->truth_coil_temp_c, s->temp_c, sizeof(double) * (size_t)s->rig->n_coils);
	if (late) {
		out->seq = s->last_read.seq;
		out->t_s = s->last_read.t_s;
		out->gap_valid_mask = s->last_read.gap_valid_mask;
		memcpy(out->gap_m, s->last_read.gap_m, sizeof(out->gap_m));
	}
	s->last_read = *out;
	s->have_read = true;
	return 0;
}

/* The amplifiers over one substep: first-order towards the setpoint, no faster than the
 * supply allows across the coil, L di/dt = V - R(T) i - e with |V| <= supply, where e is
 * the back-EMF of the moving magnets (plant_coil_emf_v) and R(T) the winding's at its
 * temperature; then each winding's heat over the substep. RT-safe. */
static void sim_amplifiers(struct hw_sim *s, double dt)
{
	double vs = s->rig->params.amp_supply_v;

	const struct winding_params *wp = &s->rig->params.winding;
	for (int j = 0; j < s->rig->n_coils; j++) {
		const struct winding *w = &s->rig->winding[s->rig->coil[j].kind];
		const double i = s->current_a[j], R = winding_resistance_ohm(w, s->temp_c[j]);
		const double emf = plant_coil_emf_v(s->plant, j);
		double di = (s->setpoint_a[j] - i) * s->amp_alpha;
		/* the exact RL response to +-supply over dt bounds the change */
		double e = 1.0 - exp(-R * dt / w->inductance_h);
		double up = ((vs - emf) / R - i) * e;
		double dn = ((-vs - emf) / R - i) * e;
		if (di > up)
			di = up;
		if (di < dn)
			di = dn;
		s->current_a[j] = i + di;
		/* its heat over the substep, at the current it now carries */
		s->temp_c[j] = winding_thermal_step(w, wp, s->temp_c[j], s->current_a[j], dt);
	}
}

static int sim_write(struct hw *hw, const struct hw_command *cmd)
{
	struct hw_sim *s = maglev_container_of(hw, struct hw_sim, hw);
	double dt = s->period_s / s->substeps;

	for (int j = 0; j < s->rig->n_coils; j++) /* a tripped amplifier drives no current */
		s->setpoint_a[j] = cmd->enable && !(s->faults.amp_overcurrent_mask & (1u << j))
					   ? cmd->current_a[j] : 0.0;
	for (int k = 0; k < s->substeps; k++) {
		sim_amplifiers(s, dt);
		plant_step(s->plant, s->current_a, dt);
		s->t_s += dt;
		/* every sample instant within this substep (several when the sensors are faster
		 * than the integration; they then see the same pose with their own noise) */
		while (s->t_s + 1e-12 >= s->next_sample_s) {
			sim_sample(s, s->next_sample_s);
			s->next_sample_s += s->sample_period_s;
		}
	}
	/* keep loop time exact: the substeps' sum drifts by rounding */
	s->seq++;
	s->t_s = s->seq * s->period_s;
	return 0;
}

/* The amplifiers are switched off: the setpoints go to zero (the coils' currents decay
 * through the amplifiers as the simulation goes on). */
static void sim_safe_stop(struct hw *hw)
{
	struct hw_sim *s = maglev_container_of(hw, struct hw_sim, hw);

	memset(s->setpoint_a, 0, sizeof(s->setpoint_a));
}

static void sim_close(struct hw *hw)
{
	struct hw_sim *s = maglev_container_of(hw, struct hw_sim, hw);

	sim_safe_stop(hw);
	memset(s->current_a, 0, sizeof(s->current_a));
}

static const struct hw_ops sim_ops = {
	.name = "sim",
	.read = sim_read,
	.write = sim_write,
	.safe_stop = sim_safe_stop,
	.close = sim_close,
};

int hw_sim_open(struct hw_sim *sim, struct plant *plant, const struct sim_config *cfg,
		double loop_period_s, char *err, size_t errlen)
{
	const struct rig *rig = plant->rig;
	double n_sub;

	memset(sim, 0, sizeof(*sim));
	if (!(loop_period_s > 0.0) || !(cfg->rate_hz > 0.0)) {
		snprintf(err, errlen, "sim: loop period and sim/rate_hz must be > 0");
		return MAGLEV_EINVAL;
	}
	sim->plant = plant;
	sim->rig = rig;
	sim->period_s = loop_period_s;
	n_sub = ceil(cfg->rate_hz * loop_period_s - 1e-9);
	sim->substeps = n_sub < 1.0 ? 1 : (int)n_sub;
	sim->noise_m = rig->params.sensor_noise_m * cfg->noise_scale;
	if ((cfg->n_sensor_offset_m && cfg->n_sensor_offset_m != rig->n_sensors) ||
	    (cfg->n_sensor_gain && cfg->n_sensor_gain != rig->n_sensors)) {
		snprintf(err, errlen, "sim/deviation/sensor_%s: %d values for the rig's %d sensors",
			 cfg->n_sensor_offset_m && cfg->n_sensor_offset_m != rig->n_sensors
				 ? "offset_m" : "gain",
			 cfg->n_sensor_offset_m && cfg->n_sensor_offset_m != rig->n_sensors
				 ? cfg->n_sensor_offset_m : cfg->n_sensor_gain,
			 rig->n_sensors);
		return MAGLEV_EINVAL;
	}
	for (int k = 0; k < MAGLEV_MAX_SENSORS; k++) {
		sim->sensor_offset_m[k] = cfg->sensor_offset_m[k];
		sim->sensor_gain[k] = cfg->sensor_gain[k];
	}
	sim->rng = 0x9E3779B97F4A7C15ULL ^ (uint64_t)cfg->seed;
	if (sim->rng == 0)
		sim->rng = 1;
	for (int j = 0; j < rig->n_coils; j++)
		sim->temp_c[j] = rig->params.winding.start_c;
	sim->amp_alpha = 1.0 - exp(-2.0 * MAGLEV_PI * rig->params.amp_bandwidth_hz *
				   loop_period_s / sim->substeps);
	sim->sample_period_s = 1.0 / rig->params.sensor_rate_hz;
	if (rig->params.sensor_latency_s * rig->params.sensor_rate_hz > HW_SIM_RING - 2)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "rig/sensor/latency_s: %.3g s at %.0f Hz is more than the %d "
				   "samples the simulated sensors keep in flight",
				   rig->params.sensor_latency_s, rig->params.sensor_rate_hz,
				   HW_SIM_RING - 2);
	sim_sample(sim, 0.0);
	sim->next_sample_s = sim->sample_period_s;
	mbox_init(&sim->fault_box, sizeof(struct hw_sim_fault_post));
	hw_init(&sim->hw, &sim_ops, rig->n_coils, plant->lin.limit_a);
	return 0;
}

void hw_sim_set_faults(struct hw_sim *sim, const struct sim_faults *f)
{
	const int h = sim->ring_head;
	for (int k = 0; k < sim->rig->n_sensors; k++) /* newly stuck: at the present reading */
		if ((f->stuck_mask & (1u << k)) && !(sim->faults.stuck_mask & (1u << k)))
			sim->stuck_gap_m[k] = sim->ring_count > 0 ? sim->ring[h].gap_m[k] : 0.0;
	sim->faults = *f;
}

int hw_sim_faults_check(const struct hw_sim *sim, const struct sim_faults *f, char *err,
			size_t errlen)
{
	const uint32_t sensors = sim->rig->n_sensors >= 32 ? ~0u : (1u << sim->rig->n_sensors) - 1u;
	const uint32_t coils = sim->rig->n_coils >= 32 ? ~0u : (1u << sim->rig->n_coils) - 1u;

	if ((f->silent_mask | f->stuck_mask | f->noisy_mask | f->offset_mask) & ~sensors)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "a sensor mask names a sensor the rig does not have (it has %d)",
				   sim->rig->n_sensors);
	if ((f->amp_overtemp_mask | f->amp_overcurrent_mask) & ~coils)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "an amplifier mask names a coil the rig does not have (it has %d)",
				   sim->rig->n_coils);
	if (!(f->sample_loss >= 0.0 && f->sample_loss <= 1.0))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "sample_loss must be in 0..1");
	if (!(f->readings_late >= 0.0 && f->readings_late <= 0.5))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "readings_late must be in 0..0.5 (sensors that answer late "
				   "more often than not: silent_mask)");
	if (!(fabs(f->offset_m) <= 1e-3))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "offset_m must be within 1 mm");
	if (!(f->noise_factor >= 0.0 && f->noise_factor <= 1000.0))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "noise_factor must be in 0..1000");
	return 0;
}

int hw_sim_post_faults(struct hw_sim *sim, const struct sim_faults *f, char *err,
		       size_t errlen)
{
	int rc = hw_sim_faults_check(sim, f, err, errlen);
	if (rc)
		return rc;
	sim->fault_posted.seq++;
	sim->fault_posted.f = *f;
	mbox_write(&sim->fault_box, &sim->fault_posted);
	return 0;
}

int hw_sim_post_silence(struct hw_sim *sim, uint32_t mask)
{
	char err[160];
	struct sim_faults f = sim->fault_posted.f;

	f.silent_mask = mask;
	return hw_sim_post_faults(sim, &f, err, sizeof(err));
}

void hw_sim_set_silent(struct hw_sim *sim, uint32_t mask)
{
	sim->faults.silent_mask = mask;
}

void hw_sim_coil_temps(const struct hw_sim *sim, double temp_c[])
{
	memcpy(temp_c, sim->temp_c, sizeof(double) * (size_t)sim->rig->n_coils);
}

void hw_sim_currents(const struct hw_sim *sim, double current_a[])
{
	memcpy(current_a, sim->current_a, sizeof(double) * (size_t)sim->rig->n_coils);
}

void hw_sim_set_currents(struct hw_sim *sim, const double current_a[])
{
	memcpy(sim->current_a, current_a, sizeof(double) * (size_t)sim->rig->n_coils);
	memcpy(sim->setpoint_a, current_a, sizeof(double) * (size_t)sim->rig->n_coils);
}

/* ---- the configuration table (params.h): every key once, with its default (NAN: must
 * be given), range and unit; the files under config/ and docs/user-guide.md follow it */
#define SIM(key, field, def, min, max, unit) \
	PARAM_ENTRY("sim/" key, struct sim_config, field, def, min, max, unit)
static const struct param_desc sim_desc[] = {
	SIM("rate_hz", rate_hz, 10000, 100, 1e6, "Hz"),
	SIM("seed", seed, 1, 0, 2147483647, "1"),
	SIM("noise_scale", noise_scale, 1, 0, 1000, "1"),
	PARAM_LIST_ENTRY("sim/deviation/sensor_offset_m", struct sim_config, sensor_offset_m,
			 n_sensor_offset_m, 0, -1e-3, 1e-3, "m"),
	PARAM_LIST_ENTRY("sim/deviation/sensor_gain", struct sim_config, sensor_gain,
			 n_sensor_gain, 1, 0.8, 1.2, "1"),
};

const struct param_table hw_sim_param_table = {"sim", sim_desc, MAGLEV_ARRAY_SIZE(sim_desc)};
