/* hw_sim.h - the simulated rig backend: a plant model integrated in lock-step with the
 * control loop, with simulated gap sensors and ideal current amplifiers.
 *
 * Every hw_write() applies the setpoints and advances the plant by one loop period (zero-
 * order hold) in substeps at the simulation rate, with RK4; hw_read() returns the gap
 * readings at the new time. Simulated time therefore advances by exactly one period per
 * cycle, whatever the host's scheduling. The plant is chosen by sim_config.plant; only the
 * `paper` model (PAPER_NOTES.md) exists in this version, and the swap to a field model
 * touches nothing outside this backend.
 */
#ifndef MAGLEV_HW_SIM_H
#define MAGLEV_HW_SIM_H

#include "maglev/hw.h"
#include "maglev/model.h"
#include "maglev/rig.h"

enum sim_plant {
	SIM_PLANT_PAPER = 0,
};

struct sim_config {
	double rate_hz;          /* integration rate (substeps of the loop period) */
	double seed;             /* sensor-noise generator seed */
	double noise_scale;      /* multiplies rig/sensor/noise_m */
	double stiffness_scale;  /* plant stiffness relative to the model the controller knows */
	double force_scale;      /* plant force constants relative to that model */
	double plant;            /* enum sim_plant */
};

struct hw_sim {
	struct hw hw;
	const struct rig *rig;
	struct lin_model plant;     /* the simulated rig (possibly perturbed) */
	double period_s;
	int substeps;
	double t_s;
	uint64_t seq;
	double q[AX_COUNT], v[AX_COUNT];
	double current_a[MAGLEV_MAX_COILS];
	double noise_m;
	uint64_t rng;
	bool spare_valid;
	double spare;
};

/* Set up the simulated rig, resting on its pads, for a loop of period loop_period_s.
 * Start-up only. */
int hw_sim_open(struct hw_sim *sim, const struct rig *rig, const struct sim_config *cfg,
		double loop_period_s, char *err, size_t errlen);

/* The simulated platform's true pose and velocity (for tests and the bench's ground truth). */
void hw_sim_truth(const struct hw_sim *sim, double q[AX_COUNT], double v[AX_COUNT]);

/* Place the simulated platform (tests). */
void hw_sim_set_state(struct hw_sim *sim, const double q[AX_COUNT], const double v[AX_COUNT]);

#endif
