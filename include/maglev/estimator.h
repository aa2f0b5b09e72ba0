/* estimator.h - the platform's pose and velocity from the gap sensors.
 *
 * Each cycle: a Gauss-Newton solve of the exact sensor geometry (rig_sensor_gap_m) over the
 * valid readings, in the least-squares sense when there are more than six, started from the
 * previous solution; then a model-aided alpha-beta observer per axis that predicts with the
 * acceleration the model expects from the applied currents and corrects with the measured
 * pose, so the velocity is available without differentiating noise.
 *
 * When the valid readings no longer determine the pose (fewer than six, or a geometry
 * that leaves a direction unseen) the estimate is not valid, but a degraded one goes on:
 * the prediction corrected by what the remaining readings do see (a regularised solve,
 * the prediction as the prior), so that the controller can still land the platform.
 */
#ifndef MAGLEV_ESTIMATOR_H
#define MAGLEV_ESTIMATOR_H

#include "maglev/hw_io.h"
#include "maglev/rig.h"

struct est_state {
	bool valid;                   /* the valid readings determine all six axes */
	bool degraded;                /* not valid, but a best estimate: the readings left
				       * (fewer than six, or not determining the pose) blended
				       * with the model's prediction; none: the prediction */
	int n_used;                   /* readings used this cycle */
	uint32_t used_mask;
	double q_meas[AX_COUNT];      /* pose solved from this cycle's readings */
	double q[AX_COUNT];           /* filtered pose */
	double v[AX_COUNT];           /* filtered velocity */
	double residual_rms_m;        /* RMS of the gap residuals at the solution */
	uint64_t invalid_cycles;      /* cycles without a valid solution */
	uint32_t excluded_mask;       /* readings left out as frozen (see struct estimator) */
	uint64_t rejected_solutions;  /* solves outside the platform's physical range */
};

struct estimator {
	const struct rig *rig;
	double dt_s;
	double alpha, beta;
	bool started;
	bool restart;               /* readings were lost: restart from the next measurement */
	struct est_state out;
	/* Frozen readings (a stuck sensor): the same value in EST_FROZEN_SAMPLES fresh samples
	 * in a row is left out (out.excluded_mask) until est_clear_excluded(); checked only
	 * when the noise is at least twice the resolution (then a live reading repeats with
	 * probability < 0.03 per sample). A reading that is wrong but alive (a knocked sensor,
	 * an offset) is not found: with 8 readings for 6 axes the residual has two dimensions
	 * and several sensors' errors look alike in it (docs/reliability.md). A solve outside
	 * the platform's physical range (EST_MAX_TRANS_M, EST_MAX_ROT_RAD) is never taken: the
	 * cycle counts as one without a pose. */
	bool frozen_check;
	/* a calibration's gap sensors (est_set_sensor_correction): each reading taken as
	 * nominal + (reading - nominal - offset) / gain before the solve */
	bool corrected;
	double gap_gain[MAGLEV_MAX_SENSORS], gap_offset_m[MAGLEV_MAX_SENSORS];
	uint64_t last_seq;
	double last_gap_m[MAGLEV_MAX_SENSORS];
	int same_count[MAGLEV_MAX_SENSORS];
};

#define EST_FROZEN_SAMPLES 20
#define EST_MAX_TRANS_M 5e-3  /* beyond the stops (1-2 mm of travel) by far */
#define EST_MAX_ROT_RAD 0.1

/* dt_s: loop period; bw_hz: observer bandwidth. Start-up only. */
int est_init(struct estimator *e, const struct rig *rig, double dt_s, double bw_hz);

/* Correct each gap reading by a calibration's gain and offset (a sensor reads nominal +
 * gain (gap - nominal) + offset); NULL: none. Start-up only. */
void est_set_sensor_correction(struct estimator *e, const double gain[],
			       const double offset_m[]);

/* Forget the filter state; the next valid sample restarts it. RT-safe. */
void est_reset(struct estimator *e);
/* Use every reading again (after a reset request: the sensor was seen to). RT-safe. */
void est_clear_excluded(struct estimator *e);

/* One cycle. accel_pred: generalised acceleration the model predicts over the last period
 * (NULL for none). RT: every cycle. */
void est_step(struct estimator *e, const struct hw_sample *s, const double accel_pred[AX_COUNT]);

/* Solve the pose from gap readings (mask of valid readings) by Gauss-Newton from q_start.
 * Returns the number of readings used, or a negative code when they do not determine the
 * pose. RT-safe. */
int est_solve_pose(const struct rig *rig, const double gap_m[], uint32_t mask,
		   const double q_start[AX_COUNT], double q_out[AX_COUNT], double *rms_m);

/* The degraded correction: dq minimising the residuals of the valid readings at q_pred plus
 * a prior that keeps dq small (its scale: 1 um, 20 urad), linearised at
 * q_pred. Returns the readings used (0: dq = 0). RT-safe. */
int est_degraded_update(const struct rig *rig, const double gap_m[], uint32_t mask,
			const double q_pred[AX_COUNT], double dq[AX_COUNT]);

#endif
