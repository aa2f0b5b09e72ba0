/* calib.h - identifying the rig against its description (issue 18): the estimators of the
 * calibration, from what its experiments measured. Pure functions on the data, no
 * allocation; app/calibrate.h runs the experiments and writes the file.
 *
 * What is identified, and from what:
 *
 *   coil_accel_scale[c]  each coil's current-to-acceleration scale relative to the
 *                        description's, a_c: the rig's column c of M^-1 W at the nominal pose
 *                        is a_c times the description's (coil_force_scale / mass_scale with
 *                        the magnets as described). From a multisine added to the hold's
 *                        currents, one frequency per coil: at each frequency the pose's and
 *                        every coil's current's phasors (a lock-in), and the rigid body's
 *                        equation -w^2 Q = sum_j a_j (b_j(r) I_j - k_j(r) Q) - d(r) jw Q
 *                        (b_j: the description's wrench per ampere at the pose the hold
 *                        is at, k_j: its stiffness at the bias, d: the damping, each moved
 *                        to the centre of mass r; the currents as they act,
 *                        calib_current_response),
 *                        fitted for a and r by least squares (a linear given r; r and the
 *                        readings' delay against the currents by Gauss-Newton).
 *   com_offset_m         the centre of mass in maglev_platform, from the same fit: an offset
 *                        centre turns a coil's force into a rotation about it.
 *   sensor_gain[k]       each gap sensor's slope: relative gains from the rigid platform's
 *                        geometry (8 sensors, 6 axes: their readings must agree), each
 *                        group's common gain from the dynamics and the weight.
 *   stiffness_scale      the rig's stiffness at the bias against the calibrated model's (K at
 *                        the hold's currents, each coil's part scaled with it): the paper
 *                        measured 5 Hz where its model said 4.2 Hz, a stiffness 42 % off.
 *                        From static holds at poses displaced both ways along each axis
 *                        (the currents that hold each pose: sum_j a_j (b_j dI_j - k_j dQ)
 *                        balances the extra spring (s - 1) K dQ), the pairs' differences so
 *                        that the columns' curvature cancels; and in the tones' dynamics.
 *   sensor_offset_m[k]   each one's error at its nominal gap, from its reading landed on the
 *                        pads (the mechanical reference): reading - nominal - gain x the
 *                        travel from the nominal gap to the landed one, so it is as good as
 *                        the gain times that travel (the vertical sensors travel the lift).
 *
 * Each value carries its standard deviation (_sigma), from the fit's residual; a value
 * whose sigma exceeds its limit (CALIB_*_SIGMA_MAX) is not identified and not reported:
 * docs/calibration.md says which combinations closed-loop data cannot separate.
 */
#ifndef MAGLEV_CALIB_H
#define MAGLEV_CALIB_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "maglev/common.h"
#include "maglev/model.h"
#include "maglev/rig.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A lock-in: each signal's complex amplitude at each frequency, x(t) ~ mean +
 * Re{X e^(j w (t - t0))}, fitted by least squares to the samples added (the mean and every
 * frequency's cosine and sine together). Over uniformly spaced samples spanning a whole
 * number of every frequency's periods that is the plain lock-in (the others and the mean
 * do not leak into a frequency). With samples missing the least squares still keep the
 * mean and the other frequencies out (what is neither, the noise, still comes in as
 * noise); a plain lock-in over the samples left would take each missing sample's share
 * of them. */
#define CALIB_MAX_SIG (MAGLEV_MAX_SENSORS + MAGLEV_MAX_COILS)
#define CALIB_LOCKIN_BASIS (1 + 2 * MAGLEV_MAX_COILS) /* 1, then cos and sin of each */
struct calib_lockin {
	int n_freq, n_sig;
	double t0_s;
	double w_rad_s[MAGLEV_MAX_COILS];
	long n;
	double sum_x[CALIB_MAX_SIG];
	double xc[MAGLEV_MAX_COILS][CALIB_MAX_SIG], xs[MAGLEV_MAX_COILS][CALIB_MAX_SIG];
	double gram[CALIB_LOCKIN_BASIS][CALIB_LOCKIN_BASIS]; /* sum of the basis' products */
};

void calib_lockin_init(struct calib_lockin *l, int n_freq, const double f_hz[], int n_sig,
		       double t0_s);
void calib_lockin_add(struct calib_lockin *l, double t_s, const double x[]);
/* Signal sig's phasor at frequency k (the mean taken out); NaN before the samples determine
 * every frequency (fewer than 1 + 2 n_freq, or the frequencies not apart). */
void calib_lockin_phasor(const struct calib_lockin *l, int k, int sig, double *re,
			 double *im);

/* One excitation frequency's measurement: coil `coil` excited at f_hz; the raw gap
 * readings' phasors and every coil's measured current's. */
struct calib_tone {
	int coil;
	double f_hz;
	double gap_re[MAGLEV_MAX_SENSORS], gap_im[MAGLEV_MAX_SENSORS];
	double i_re[MAGLEV_MAX_COILS], i_im[MAGLEV_MAX_COILS];
};

/* A static hold at a pose displaced from the hold's: the goal's displacement along one
 * axis (the holds come in pairs, +delta then -delta, on the same axis), and the mean
 * currents and raw readings once it has settled. */
struct calib_pose_hold {
	int axis;
	double delta;                            /* m or rad, from the hold's pose */
	double current_a[MAGLEV_MAX_COILS];
	double gap_m[MAGLEV_MAX_SENSORS];
};

/* Everything the experiments measured. */
#define CALIB_MAX_TONES MAGLEV_MAX_COILS
#define CALIB_MAX_POSE_HOLDS (2 * AX_COUNT)
struct calib_data {
	int n_tones;
	struct calib_tone tone[CALIB_MAX_TONES];
	int n_pose_holds;                        /* even: pairs (0: the stiffness not fitted) */
	struct calib_pose_hold pose_hold[CALIB_MAX_POSE_HOLDS];
	double hold_current_a[MAGLEV_MAX_COILS]; /* the mean currents in the hold, excitation off */
	double hold_gap_m[MAGLEV_MAX_SENSORS];   /* and the mean raw readings there */
	double landed_gap_m[MAGLEV_MAX_SENSORS]; /* the mean raw readings landed, coils off */
	long landed_samples;
	double landed_pose[AX_COUNT];            /* where the description rests the platform */
	double noise_m;                          /* one reading's noise (the description's) */
	double period_s;                         /* the loop's: each setpoint held over it (0: the
						  * currents' phasors taken as they act) */
	bool currents_commanded;                 /* the tones' current phasors are the setpoints',
						  * not the measured currents' (calib_current_response) */
	double delay0_s;                         /* the readings' delay to start the fit from */
};

/* What the fit found. A value not identified is NAN (its sigma too). Each sigma is the
 * fit's statistical one combined with a floor for what the description cannot model (the
 * magnets' own deviations, which reshape each coil's column: the floors are what the
 * simulated rigs of test_calib and the campaign showed, docs/calibration.md). */
#define CALIB_ACCEL_SIGMA_MAX 0.02      /* of 1 */
#define CALIB_ACCEL_FLOOR 0.005
#define CALIB_COM_SIGMA_MAX_M 50e-6
#define CALIB_COM_FLOOR_M 20e-6
#define CALIB_GAIN_SIGMA_MAX 0.005      /* of 1 */
#define CALIB_GAIN_FLOOR 0.003          /* the across group's common gain (from the columns
					 * that mix the groups) */
#define CALIB_GAIN_FLOOR_VERTICAL 0.001 /* the vertical group's (from the weight) */
#define CALIB_OFFSET_SIGMA_MAX_M 2e-6   /* (the bound: a vertical sensor's offset is
					 * its gain's sigma times the 1.5 mm lift, 1.5 um) */
#define CALIB_LANDED_FLOOR_M 0.3e-6     /* the description's landed pose: the pads' give
					 * under the true mass and its centre */
#define CALIB_GAIN_PRIOR 0.03           /* a gain not identified: 1, within 3 % */
#define CALIB_STIFFNESS_SIGMA_MAX 0.05  /* of 1 */
#define CALIB_STIFFNESS_FLOOR 0.01
struct calib_fit {
	int n_coils, n_sensors;
	double coil_accel_scale[MAGLEV_MAX_COILS], coil_accel_scale_sigma[MAGLEV_MAX_COILS];
	double com_offset_m[3], com_offset_m_sigma[3];
	double sensor_gain[MAGLEV_MAX_SENSORS], sensor_gain_sigma[MAGLEV_MAX_SENSORS];
	double sensor_offset_m[MAGLEV_MAX_SENSORS], sensor_offset_m_sigma[MAGLEV_MAX_SENSORS];
	double stiffness_scale, stiffness_scale_sigma;
	double delay_s;                 /* the readings' delay after the currents, fitted */
	double group_scale[2];          /* the vertical and the across sensors' common gains */
	double residual_rms_m_s2;       /* the dynamic fit's, in the metric below */
	double redundancy_rms_m;        /* the readings' disagreement with a rigid platform */
	int iterations;
	bool beyond_validated;          /* a scale outside CALIB_VALIDATED_SCALE_* (or their
					 * mean, or the stiffness, outside theirs): the rig
					 * differs from its description more than the simulated
					 * rigs the floors were measured on (values may be biased
					 * beyond their sigmas) */
	uint64_t excite_clamped;        /* cycles the excitation was clamped at a limit */
};

/* The scales the floors were measured on: issue 18's ranges (coils +-15 %, mass +-10 %),
 * each coil's, and their mean (the campaign's rigs: 0.875 to 1.077; a rig whose coils are
 * all 23 % weak put the centre of mass's z 70 um off against a sigma of 21 um) */
#define CALIB_VALIDATED_SCALE_MIN 0.75
#define CALIB_VALIDATED_SCALE_MAX 1.33
#define CALIB_VALIDATED_MEAN_MIN 0.85
#define CALIB_VALIDATED_MEAN_MAX 1.18
/* and the stiffness scale: the campaigns at 1 and 1.5, single rigs from 0.3 to 4.5 */
#define CALIB_VALIDATED_STIFFNESS_MIN 0.5
#define CALIB_VALIDATED_STIFFNESS_MAX 2.0

/* The rigid body's acceleration (m/s^2 and rad/s^2: the pose's second derivative, at
 * small angles) from a wrench about the platform origin (N, N m, in maglev_base) with the
 * centre of mass at r (maglev_platform, at the nominal pose) and the description's mass and
 * principal inertia (m: lin's). */
void calib_accel_of_wrench(const struct lin_model *m, const double r_m[3],
			   const double wrench[AX_COUNT], double acc[AX_COUNT]);

/* The metric the fit and the scales use: an acceleration's rotational parts times the
 * radius of gyration about that axis (sqrt(I / m)), so that every part is in m/s^2. */
void calib_metric(const struct lin_model *m, double w[AX_COUNT]);

/* The fit, in two stages.
 *  1. The sensors' relative gains from geometry alone: a rigid platform moves 6 axes, its
 *     8 sensors read 2 combinations more, which their gains must make agree at every tone
 *     (within each group of sensors that share axes: docs/calibration.md).
 *  2. coil_accel_scale, com_offset_m, the delay, each group's common gain and (with pose
 *     holds) the stiffness scale from the tones' dynamics, the hold's statics (the weight:
 *     the only absolute force) and the pose holds' statics, on the description's linear
 *     model m (B, K_coil at the bias, damping, inertia: the controller's). Then the
 *     offsets from the landed readings and the gains.
 * 0, or MAGLEV_EINVAL (a coil never excited, sensors not in two groups of 4) /
 * MAGLEV_ESINGULAR with why in err. */
int calib_fit(const struct rig *rig, const struct lin_model *m, const struct calib_data *d,
	      struct calib_fit *out, char *err, size_t errlen);

/* A calibration as the bench uses it (app/calibrate.h reads it from its file): what was
 * not identified is the description's (scale and gain 1, offset 0). */
struct calib_correction {
	bool loaded;
	char path[256];
	char date[32];
	uint64_t description_hash;
	double coil_accel_scale[MAGLEV_MAX_COILS];
	double com_offset_m[3];
	double sensor_gain[MAGLEV_MAX_SENSORS];
	double sensor_offset_m[MAGLEV_MAX_SENSORS];
	double stiffness_scale;            /* the model's stiffness at the bias times this */
	double largest_scale_correction;   /* max |scale - 1| */
	double largest_offset_m;           /* max |offset| */
	bool beyond_validated;             /* the file says within_validated_range: false */
	uint64_t excite_clamped;           /* its excitation_clamped_cycles */
};

/* What a current's phasor at f_hz becomes as the current that acts: the setpoint is held
 * over each period_s, the amplifier follows it first-order at its bandwidth, and the force
 * follows the current between the loop's samples. Of a measured current (commanded false:
 * the reading at the end of the period, stamped with the next cycle's time) the ratio of
 * the acting current's fundamental, H(jw) ZOH(jw), to the readings' sequence's,
 * H_d(e^(jwT)): about sinc(w T / 2) e^(jwT/2) for a fast amplifier, 0.08 % less at 40 Hz
 * with the package's 2 kHz loop and 2 kHz amplifier, which a current-to-acceleration fit
 * would otherwise read as the vertical sensors' gain (0.1 % too low on the nominal rig).
 * Of a setpoint (commanded true: the loop's command, stamped with its cycle's time; for a
 * backend whose measured currents come less often than every cycle, as the CAN rig's
 * AMP_STATUS, every tenth exchange) H(jw) ZOH(jw). */
void calib_current_response(double f_hz, double period_s, double amp_bandwidth_hz,
			    bool commanded, double *re, double *im);

/* The truth of coil_accel_scale (tests, the campaign): the least-squares scale, in
 * calib_metric, that maps the description's acceleration column of each coil at the
 * nominal pose (nominal's B, mass and inertia) onto the rig's (truth's B, mass and
 * inertia), both with the rig's centre of mass r_m: with the magnets as described exactly
 * coil_force_scale / mass_scale, as the issue says. (The centre of mass is identified and
 * reported on its own; docs/calibration.md.) */
void calib_accel_scale_truth(const struct lin_model *nominal, const struct lin_model *truth,
			     const double r_m[3], double scale[MAGLEV_MAX_COILS]);

#ifdef __cplusplus
}
#endif

#endif
