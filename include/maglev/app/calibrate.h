/* calibrate.h - the calibration's experiments on a running bench (issue 18): the landed
 * readings, a lift-off, a multisine on the hold's currents, a landing; then the estimators
 * of calib.h. The bench's own controller holds throughout, within every limit the cycle
 * keeps (the excitation is clamped to each coil's limit and ends with its lease); an abort
 * or a fault ends in the bench's controlled landing.
 */
#ifndef MAGLEV_APP_CALIBRATE_H
#define MAGLEV_APP_CALIBRATE_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "maglev/app/bench.h"
#include "maglev/app/command.h"
#include "maglev/calib.h"
#include "maglev/loop.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What the experiments do and for how long (loop time). */
struct calib_plan {
	double landed_s;         /* readings on the pads, coils off */
	double hold_settle_s;    /* after the lift-off reached hold */
	double excite_settle_s;  /* after the excitation started, before the window */
	double window_s;         /* the lock-in's window: each frequency a whole number of
				  * periods in it (f0_hz and df_hz multiples of 1 / window_s) */
	double f0_hz, df_hz;     /* coil j excited at f0_hz + j df_hz */
	double amp_fraction;     /* each coil's amplitude, of its current limit */
	bool currents_commanded; /* the lock-in takes the setpoints, not the measured currents:
				  * for a backend that measures them less often than every cycle
				  * (the CAN rig: AMP_STATUS every tenth exchange); default false */
	/* the static holds at displaced poses (the stiffness): +step then -step on each axis
	 * in turn, from the hold's pose; each settles, then its currents and readings are
	 * averaged. Both steps 0: none (the stiffness is not identified). */
	double pose_step_trans_m;  /* along x, y, z */
	double pose_step_rot_rad;  /* about roll, pitch, yaw */
	double pose_settle_s, pose_average_s;
};

/* The defaults: 0.5 s landed, 1 s of hold, 0.5 s of settling, a 4 s window, 40 Hz up in
 * 1 Hz steps, 10 % of each limit; then twelve holds at 0.3 mm and 6 mrad either way of the
 * hold, each 0.3 s of settling and 0.4 s averaged: about 19 s of rig time with the
 * lift-off and landing. */
void calib_plan_default(struct calib_plan *p);
/* 0 when the plan suits a rig of n_coils whose readings come at readings_rate_hz (the
 * loop's rate, or over CAN its exchanges'; each frequency a whole number of periods, at
 * least one, in the window and below a quarter of the readings' rate;
 * window 1 to 20 s; amplitude within CTL_EXCITE_MAX_FRACTION; the pose steps 20 um to
 * 0.5 mm and 0.5 to 10 mrad, or both 0, each hold's settling and averaging 0.1 to 5 s);
 * else MAGLEV_EINVAL and why. (calibrate_run also refuses steps beyond the workspace.) */
int calib_plan_check(const struct calib_plan *p, int n_coils, double readings_rate_hz,
		     char *err, size_t errlen);

/* How the experiments see the loop: next() advances to a later cycle and gives its
 * snapshot (stepping: loop_cycle() then loop_snapshot(); a running loop: the next one
 * published), 0 or an error code; progress (optional) says what is under way, and how
 * far (0 .. 1) the whole run is. */
struct calib_io {
	void *ctx;
	int (*next)(void *ctx, struct maglev_snapshot *s);
	void (*progress)(void *ctx, const char *phase, double fraction);
	volatile const sig_atomic_t *abort; /* optional: nonzero ends the run in a landing */
};

/* The run's figures beside the fit. */
struct calib_report {
	double rig_time_s;       /* loop time from the first reading to landed */
	double excite_start_s;   /* loop time from the cycle the tool read at the excitation's
				  * post to its first cycle: the tool's lag behind the loop and
				  * the loop's taking it */
	long window_samples;     /* the lock-in window's cycles */
	long window_stale;       /* of them, with readings not their own (gap_stale): left out
				  * of the readings' lock-in */
	double current_max_abs_a; /* the largest current in any cycle of the run */
	uint64_t clamped;        /* cycles a current was clamped (the backend's count) */
};

/* Run the plan on bench b (its loop stepped or running through io, posting through cmd),
 * starting landed and idle; then fit. 0, or an error code with why in err (the platform
 * landed, or landing, whatever went wrong). */
int calibrate_run(struct bench *b, struct bench_cmd *cmd, const struct calib_plan *plan,
		  const struct calib_io *io, struct calib_fit *fit, struct calib_report *rep,
		  char *err, size_t errlen);

/* A simulated rig's hidden truth drawn at random within issue 18's ranges (coils +-15 %,
 * magnets +-5 %, mass +-10 %, centre of mass +-0.5 mm, sensor offsets +-20 um, and gains
 * +-3 % when gains is set), the same for the same seed: the tests' and the campaign's rigs
 * (sim/deviation/ of cfg, and its noise seed). */
void calib_random_deviation(struct bench_config *cfg, uint64_t seed, bool gains);

/* What a calibration was made against, as a 64-bit hash (FNV-1a): the rig the URDF
 * describes (every coil, magnet, sensor and pad, the platform's mass and inertia) and the
 * rig/, controller/ and ctl_model/ parameters (the rig's electrics, sensors and limits; the
 * controller and its model). Never sim/ (the simulated rig's hidden truth), can/ or loop/. */
uint64_t calib_description_hash(const struct bench_config *cfg);

/* The calibration file (YAML, docs/calibration.md): the fit's values and sigmas under
 * calibration/ (a value not identified is null), the description's hash, the date (UTC,
 * ISO 8601), the backend and the run's figures. 0, or MAGLEV_EIO. */
int calib_write_yaml(FILE *f, const struct calib_fit *fit, const struct calib_report *rep,
		     uint64_t description_hash, const char *backend, const char *date_utc);

/* Read a calibration file into c for a bench of description hash expect_hash with
 * n_coils coils and n_sensors sensors. Refused, with the reason naming the key, and c
 * left not loaded: another description's file, a file that is not a calibration (a
 * missing key, another format), a list of the wrong length, a value that is not a number
 * or null, NaN or infinite, or out of its range (scales 0.25 .. 4, centre of mass within
 * 2 mm, gains 0.8 .. 1.2, offsets within 1 mm). Start-up only. */
int calib_file_load(const char *path, uint64_t expect_hash, int n_coils, int n_sensors,
		    struct calib_correction *c, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
