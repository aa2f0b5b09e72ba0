/* rig.h - the rig description: where the coils, magnets, gap sensors and landing pads are
 * (from the URDF only) and what they are made of (from the rig parameters only).
 *
 * The ROS node (or a tool) turns the URDF into a list of named frames, struct rig_frame,
 * each with its pose in maglev_base (base-fixed parts) or maglev_platform (platform-fixed
 * parts); rig_build() recognises the parts by their link names:
 *   coil_<kind>_<id>     on the base,     origin = coil centre, +z = coil axis
 *   magnet_<kind>_<id>   on the platform, origin = magnet centre, +z = magnetisation
 *   gap_sensor_<n>       on the base,     origin = sensor face, +z = measuring axis
 *   gap_target_<n>       on the platform, origin = target surface point, +z = its normal
 *   landing_pad_<n>      on the base,     origin = pad contact surface
 *   landing_foot_<n>     on the platform, origin = the platform point above that pad
 * with kind one of centering, stabilizing, levitating. A coil and a magnet pair by id.
 * No position is written anywhere else: this is the only way positions enter the core.
 * Start-up only.
 */
#ifndef MAGLEV_RIG_H
#define MAGLEV_RIG_H

#include "maglev/common.h"
#include "maglev/winding.h"
#include "maglev/params.h"

enum rig_coil_kind {
	RIG_CENTERING = 0,
	RIG_STABILIZING,
	RIG_LEVITATING,
	RIG_KIND_COUNT
};

enum rig_parent {
	RIG_ON_BASE = 0,
	RIG_ON_PLATFORM
};

/* One named frame from the URDF, expressed in its parent body (base or platform). */
struct rig_frame {
	char name[MAGLEV_NAME_LEN];
	enum rig_parent parent;
	double pos_m[3];
	double R[3][3]; /* columns are the frame's axes in the parent body */
};

/* The rigid platform's inertial properties, from the URDF's maglev_platform link. */
struct rig_body {
	double mass_kg;
	double com_m[3];
	double inertia_kg_m2[3][3]; /* about the centre of mass, in platform axes */
};

/* What a coil/magnet pair of one kind is made of (rig parameters). The paper_* constants
 * are Table 3's spring and force constants, used only by the `paper` plant model. */
struct rig_kind_params {
	double turns;
	double coil_outer_d_m, coil_inner_d_m, coil_length_m;
	double wire_d_m;               /* bare copper diameter; 0: the wire that fills the window
					* (rig/winding/fill_factor). rig_build() derives R, L and
					* the heat from it (rig.winding[kind]) */
	double magnet_d_m, magnet_length_m;
	double current_limit_a;
	double bias_current_a;         /* < 0: solve for weight balance (levitating coils) */
	double paper_k_axial_n_per_m;  /* restoring stiffness along the coil axis */
	double paper_k_radial_n_per_m; /* destabilising stiffness across the axis */
	double paper_k_force_n_per_a;  /* force per ampere along the coil axis */
};

/* Where the field model's bias currents come from (rig/operating_point). */
enum rig_operating_point {
	RIG_OP_LEAST_DISSIPATION = 0, /* the currents that carry the weight (every wrench row
				       * balanced) with the least I^2 R: model.h */
	RIG_OP_CONFIGURED = 1,        /* each kind's bias_current_a (-1: solved for the weight) */
};

struct rig_params {
	struct rig_kind_params kind[RIG_KIND_COUNT];
	double magnet_br_t;
	double damping_trans_n_s_per_m;
	double damping_rot_n_m_s;
	double gravity_m_s2;
	double sensor_range_min_m, sensor_range_max_m;
	double sensor_noise_m;      /* standard deviation of each gap reading */
	double sensor_resolution_m; /* quantisation step of a reading (0: none) */
	double sensor_rate_hz;      /* sampling rate of the gap sensors */
	double sensor_latency_s;    /* from sampling to the reading reaching the loop */
	double sensor_silent_after_s; /* a reading older than this is not fresh: excluded */
	double amp_bandwidth_hz;    /* current loop of the coil amplifiers */
	double amp_supply_v;        /* their supply: bounds L di/dt + R i */
	double amp_rise_time_s;     /* a step from 0 to the current limit, with the winding
				     * hot: the supply must give L I_max / rise + R_hot I_max */
	int operating_point;        /* enum rig_operating_point: the field model's bias */
	double pad_stiffness_n_per_m, pad_damping_n_s_per_m, pad_friction;
	struct winding_params winding; /* rig/winding/: fill factor, insulation, cooling */
};

struct rig_coil {
	char name[MAGLEV_NAME_LEN];
	enum rig_coil_kind kind;
	double pos_m[3];  /* coil centre in maglev_base */
	double axis[3];   /* unit coil axis in maglev_base */
	double magnet_pos_m[3]; /* paired magnet centre in maglev_platform */
	double magnet_axis[3];  /* its unit magnetisation in maglev_platform */
};

struct rig_sensor {
	char name[MAGLEV_NAME_LEN];
	double pos_m[3];          /* sensor face in maglev_base */
	double axis[3];           /* unit measuring axis in maglev_base */
	double target_m[3];       /* target surface point in maglev_platform */
	double target_normal[3];  /* unit target normal in maglev_platform */
	double nominal_gap_m;     /* gap at the nominal pose (all zero) */
};

struct rig_pad {
	double pad_m[3];  /* contact surface in maglev_base */
	double foot_m[3]; /* platform point above it, in maglev_platform */
};

struct rig {
	int n_coils;
	struct rig_coil coil[MAGLEV_MAX_COILS];
	int n_sensors;
	struct rig_sensor sensor[MAGLEV_MAX_SENSORS];
	int n_pads;
	struct rig_pad pad[MAGLEV_MAX_PADS];
	struct rig_body body;
	struct rig_params params;
	struct winding winding[RIG_KIND_COUNT]; /* each kind's, from its turns, window and wire */
};

/* Build the rig from URDF frames, the platform's inertia and the parameters. Checks every
 * input: finite numbers, unit axes, paired coils and magnets, at least 6 sensors whose
 * geometry determines all six axes, positive mass and a positive-definite inertia. On error
 * writes a reason naming the offending part into err (errlen bytes) and leaves *rig zeroed.
 * Start-up only. */
int rig_build(struct rig *rig, const struct rig_frame *frames, int n_frames,
	      const struct rig_body *body, const struct rig_params *params, char *err,
	      size_t errlen);

const char *rig_kind_name(enum rig_coil_kind kind);


/* Gap reading of sensor s with the platform at pose (exact: the sensor's beam meets the
 * target's plane as the platform has moved it). RT-safe. */
double rig_sensor_gap_m(const struct rig_sensor *s, const double pose[AX_COUNT]);
/* The same with the platform's rotation R already computed from pose (the simulated
 * sensors sample all of them at one pose). */
double rig_sensor_gap_rot_m(const struct rig_sensor *s, const double pose[AX_COUNT],
			    const double R[3][3]);

/* The angular velocity (base frame) a unit rate of each angle gives at pose: w[k] for
 * psi, phi, theta (R = Rz(theta) Ry(phi) Rx(psi): d(R v)/d angle_k = w[k] x (R v)).
 * RT-safe. */
void rig_angle_axes(const double pose[AX_COUNT], double w[3][3]);
/* The gap of sensor s and its row d gap / d pose, exactly (analytic), with R and w of
 * pose already computed (la_pose_rotation, rig_angle_axes: once for every sensor). NAN
 * where the beam runs along the target's plane. RT-safe. */
double rig_sensor_gap_jac(const struct rig_sensor *s, const double pose[AX_COUNT],
			  const double R[3][3], const double w[3][3], double row[AX_COUNT]);

/* d gap / d pose of sensor s at pose (forward differences: the reference the analytic
 * row is tested against). RT-safe. */
void rig_sensor_jacobian(const struct rig_sensor *s, const double pose[AX_COUNT],
			 double row[AX_COUNT]);

/* The rig/ parameters (struct rig_params): keys, defaults, ranges, units. */
extern const struct param_table rig_param_table;

#endif
