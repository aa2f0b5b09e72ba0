/* node_params.h - the ROS node's own settings (its private parameters, ~name) as a
 * parameter table like the core's: each with its default, range and unit, checked at
 * start-up (params_load: the error names the key). The node's strings (frames, backend,
 * record paths) are read by the node itself. */
#ifndef MAGLEV_APP_NODE_PARAMS_H
#define MAGLEV_APP_NODE_PARAMS_H

#include "maglev/params.h"

#ifdef __cplusplus
extern "C" {
#endif

struct node_params {
	double tf_rate_hz;                 /* the platform's tf frame */
	double state_rate_hz;              /* ~state (MaglevState) */
	double quaternion_tolerance;       /* | |q| - 1 | beyond this: a goal is rejected */
	double status_period_s;            /* the printed status line (~print_status) */
	bool print_status;
	bool auto_levitate;                /* lift off once the loop runs */
	double move_tolerance_trans_m;     /* MoveTo's defaults */
	double move_tolerance_rot_rad;
	double move_time_limit_s;
	double move_settle_s;
	double goal_tf_timeout_s;          /* a stamped goal waits this long for its transform */
	double diagnostic_period_s;
	double record_max_mb;              /* a recording's size limit */
	double record_buffer_s;            /* the recorder's ring, at the loop rate */
	double marker_rate_hz;             /* 0: no markers */
	double marker_force_scale_m_per_n; /* the coil-force arrows' length per newton */
};

/* Keys relative to the node's private namespace ("tf_rate_hz" is ~tf_rate_hz). */
extern const struct param_table node_param_table;

/* The checks that involve two of them (the settling time below the time limit); MAGLEV_EINVAL
 * and why in err. */
int node_params_check(const struct node_params *p, char *err, size_t errlen);

/* A frame prefix (~frame_prefix) of len bytes: "" or ASCII letters, digits, _ and / that
 * end in / and neither begin with / nor hold "//" (bench_a/, lab/bench_a/): a tf frame id
 * with it is a tf2 name, and robot_state_publisher's tf_prefix (the prefix without its
 * last /) gives the same frames. MAGLEV_EINVAL and why in err. */
int node_params_frame_prefix_check(const char *prefix, size_t len, char *err, size_t errlen);

/* The only directory recordings are written to: set (~record_dir; NULL when not set), or
 * else $ROS_HOME/maglev/records (ros_home NULL or "": home/.ros, home NULL or "": /tmp).
 * It must be an absolute path of at most NODE_RECORD_DIR_MAX characters: 0 and the
 * directory in out, or MAGLEV_EINVAL and why in err. */
#define NODE_RECORD_DIR_MAX 200
/* Where the coils' temperatures are kept across restarts (heat_memory.h): set (~coil_temp_file;
 * NULL when not set: "auto"). "auto": on a real rig (real_rig: any backend but the
 * simulated one, whose rig starts afresh with the server) $ROS_HOME/maglev/coil-temperatures-
 * NS.txt, NS the node's namespace with '/' as '_' (ros_home and home as above); on the
 * simulated rig "" (none). "": none. Else an absolute path of at most NODE_RECORD_DIR_MAX
 * characters. 0 and the path (or "") in out, or MAGLEV_EINVAL and why in err. */
int node_params_heat_file(const char *set, bool real_rig, const char *ns, const char *ros_home,
			  const char *home, char *out, size_t outlen, char *err, size_t errlen);
int node_params_record_dir(const char *set, const char *ros_home, const char *home,
			   char *out, size_t outlen, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
