/* hw_sim.h - the simulated rig backend: a plant (plant.h) integrated in lock-step with the
 * control loop, with simulated gap sensors and coil amplifiers.
 *
 * Every hw_write() hands the setpoints to simulated amplifiers and advances the plant by
 * one loop period in substeps at the simulation rate (plant_step). The amplifiers are current
 * sources with a first-order current loop of the configured bandwidth, slew-limited by
 * their supply voltage across each coil's inductance and resistance (from its winding).
 * The gap sensors sample at their own rate, with Gaussian noise and quantisation, and
 * reach the loop after their latency; hw_read() returns the newest reading that has. Simulated time therefore advances by exactly one period per
 * cycle, whatever the host's scheduling. The caller builds the plant (plant_open: `paper`
 * or `field`) and gives it; the backend drives it and never looks at which it is. The
 * truth (the plant's pose) goes out in every sample (hw_sample.truth_*).
 */
#ifndef MAGLEV_HW_SIM_H
#define MAGLEV_HW_SIM_H

#include "maglev/hw.h"
#include "maglev/mbox.h"
#include "maglev/params.h"
#include "maglev/plant.h"
#include "maglev/rig.h"

/* The simulator's own sim/ parameters (the plant's are plant_param_table's). */
struct sim_config {
	double rate_hz;          /* integration rate (substeps of the loop period) */
	int seed;                /* sensor-noise generator seed */
	double noise_scale;      /* multiplies rig/sensor/noise_m */
	/* the gap sensors' hidden truth (sim/deviation/, one value per sensor or none): each
	 * reads nominal + gain (gap - nominal) + offset, nominal its gap at the nominal pose
	 * (the offset is its error there, the gain its slope's) */
	double sensor_offset_m[MAGLEV_MAX_SENSORS];
	int n_sensor_offset_m;
	double sensor_gain[MAGLEV_MAX_SENSORS];
	int n_sensor_gain;
};

/* Faults the simulated rig can be given: in process, what maglev_rig_emulator's options
 * do on the CAN path (fault injection: /maglev/sim/inject_fault, the fault campaign). */
struct sim_faults {
	uint32_t silent_mask;          /* these sensors stop renewing their readings */
	uint32_t stuck_mask;           /* these sensors' readings freeze, still fresh and valid */
	uint32_t noisy_mask;           /* these sensors' noise x noise_factor */
	double noise_factor;           /* >= 0 */
	uint32_t offset_mask;          /* these sensors read offset_m too far (knocked, drifting) */
	double offset_m;               /* |offset_m| <= 1 mm */
	double sample_loss;            /* 0..1: each sensor sample is lost (not delivered: the
					* previous one stays, ageing) with this probability */
	double readings_late;          /* 0..0.5: each cycle's readings are, with this
					* probability, the cycle before's, not fresh (the sample's
					* seq stays): a bus's rig that answered after the cycle
					* read. In process only (not /maglev/sim/inject_fault) */
	uint32_t amp_overtemp_mask;    /* these coils' amplifiers report over-temperature */
	uint32_t amp_overcurrent_mask; /* these report over-current and switch their coil off */
};

struct hw_sim {
	struct hw hw;
	const struct rig *rig;      /* the plant's */
	struct plant *plant;        /* the caller's: it outlives the backend */
	double period_s;
	int substeps;
	double t_s;
	uint64_t seq;
	double current_a[MAGLEV_MAX_COILS];     /* in the coils */
	double setpoint_a[MAGLEV_MAX_COILS];    /* at the amplifiers */
	double temp_c[MAGLEV_MAX_COILS];        /* each winding's: the rig's thermal truth (its R
						 * and L: rig->winding[kind]) */
	double amp_alpha;                       /* 1 - exp(-w dt) of a substep */
	double noise_m;
	double sensor_offset_m[MAGLEV_MAX_SENSORS], sensor_gain[MAGLEV_MAX_SENSORS];
	/* sensor samples in flight: a ring, newest at head */
#define HW_SIM_RING 64
	struct {
		double t_s;
		double gap_m[MAGLEV_MAX_SENSORS];
		double sampled_s[MAGLEV_MAX_SENSORS]; /* when each value was really measured */
		uint32_t valid_mask;
	} ring[HW_SIM_RING];
	struct sim_faults faults;   /* everything injected (hw_sim_set_faults) */
	/* fault injection from another thread (hw_sim_post_faults): posted by one thread,
	 * applied by the cycle's hw_read() before it samples */
	struct mbox fault_box;      /* struct hw_sim_fault_post */
	uint32_t fault_seq_applied; /* the cycle's: the last applied */
	uint32_t fault_version_seen; /* the cycle's: mbox_version() at its last copy */
	struct hw_sim_fault_post {
		uint32_t seq;
		struct sim_faults f;
	} fault_posted;             /* the poster's: the last posted */
	double stuck_gap_m[MAGLEV_MAX_SENSORS]; /* a stuck sensor's frozen reading */
	uint64_t samples_lost;      /* sensor samples the injected loss took away */
	struct hw_sample last_read; /* the last read's readings (readings_late) */
	bool have_read;
	int ring_head, ring_count;
	double next_sample_s, sample_period_s;
	uint64_t rng;
	bool spare_valid;
	double spare;
};

/* Set up the simulated rig around plant (opened, kept by the caller until hw_close()), for
 * a loop of period loop_period_s. The sensors take their first sample of the plant as it
 * is. Start-up only. */
int hw_sim_open(struct hw_sim *sim, struct plant *plant, const struct sim_config *cfg,
		double loop_period_s, char *err, size_t errlen);

/* The currents in the simulated coils (what the amplifiers delivered). */
void hw_sim_currents(const struct hw_sim *sim, double current_a[]);

/* The windings' temperatures (the truth: the lumped heat equation of winding.h stepped
 * every substep at the coil's current; R rises with it, which the amplifiers see). */
void hw_sim_coil_temps(const struct hw_sim *sim, double temp_c[]);

/* Set the coils' currents and the amplifiers' setpoints at once (tests). */
void hw_sim_set_currents(struct hw_sim *sim, const double current_a[]);

/* Fault injection: the sensors in mask stop renewing their readings (they keep the last
 * value, as a sensor whose frames no longer arrive); after rig/sensor/silent_after_s the
 * backend reports them not fresh, so invalid. 0 restores them. */
void hw_sim_set_silent(struct hw_sim *sim, uint32_t mask);

/* Fault injection: replace what is injected by f (all zero: nothing). A stuck sensor
 * freezes at its reading of the moment; an amplifier fault is reported as HW_FAULT_AMP
 * while injected. RT-safe; the thread that drives the rig only (others post). */
void hw_sim_set_faults(struct hw_sim *sim, const struct sim_faults *f);
/* Fault injection from any one thread while the loop runs: replaces what is injected by f,
 * applied by the next cycle (its hw_read()). MAGLEV_EINVAL and why in err when f is not
 * within the rig (hw_sim_faults_check); nothing changes then. */
int hw_sim_post_faults(struct hw_sim *sim, const struct sim_faults *f, char *err,
		       size_t errlen);
/* The same, changing only the silent sensors of what was posted last (0 restores them). */
int hw_sim_post_silence(struct hw_sim *sim, uint32_t mask);

/* 0 when f is within what the simulated rig has (its sensors and coils, a loss in 0..1, a
 * finite noise factor in 0..1000); otherwise MAGLEV_EINVAL and why in err. */
int hw_sim_faults_check(const struct hw_sim *sim, const struct sim_faults *f, char *err,
			size_t errlen);

/* The simulator's sim/ parameters (struct sim_config). */
extern const struct param_table hw_sim_param_table;

#endif
