/* node_params.c - the node's own settings (see node_params.h). */
#include "maglev/app/node_params.h"

#include <stdio.h>
#include <string.h>

#define N(key, field, def, min, max, unit) \
	PARAM_ENTRY(key, struct node_params, field, def, min, max, unit)
#define B(key, field, def) PARAM_ENTRY(key, struct node_params, field, def, 0, 1, "bool")
static const struct param_desc node_desc[] = {
	N("tf_rate_hz", tf_rate_hz, 100, 0.01, 1000, "Hz"),
	N("state_rate_hz", state_rate_hz, 50, 0.01, 1000, "Hz"),
	N("quaternion_tolerance", quaternion_tolerance, 0.01, 1e-9, 0.4999, "1"),
	N("status_period_s", status_period_s, 1.0, 0.01, 1e6, "s"),
	B("print_status", print_status, 0),
	B("auto_levitate", auto_levitate, 1),
	N("move_tolerance_trans_m", move_tolerance_trans_m, 2e-6, 1e-12, 1e-3, "m"),
	N("move_tolerance_rot_rad", move_tolerance_rot_rad, 2e-5, 1e-12, 0.02, "rad"),
	N("move_time_limit_s", move_time_limit_s, 5.0, 1e-3, 3600, "s"),
	N("move_settle_s", move_settle_s, 0.05, 0, 3600, "s, below the time limit"),
	N("goal_tf_timeout_s", goal_tf_timeout_s, 0.05, 0, 1, "s"),
	N("diagnostic_period_s", diagnostic_period_s, 1.0, 0.1, 60, "s"),
	N("record_max_mb", record_max_mb, 4000, 1, 1e6, "MB"),
	N("record_buffer_s", record_buffer_s, 2.0, 0.1, 10, "s"),
	N("marker_rate_hz", marker_rate_hz, 10, 0, 100, "Hz, 0: no markers"),
	N("marker_force_scale_m_per_n", marker_force_scale_m_per_n, 0.01, 1e-6, 1, "m/N"),
};

const struct param_table node_param_table = {"node", node_desc, MAGLEV_ARRAY_SIZE(node_desc)};

int node_params_check(const struct node_params *p, char *err, size_t errlen)
{
	if (!(p->move_settle_s < p->move_time_limit_s))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "move_settle_s: %g s must be below move_time_limit_s (%g s)",
				   p->move_settle_s, p->move_time_limit_s);
	return 0;
}

int node_params_frame_prefix_check(const char *prefix, size_t len, char *err, size_t errlen)
{
	static const char *const rule = "letters, digits, _ and /, ending in / and not beginning "
					"with one (e.g. bench_a/)";
	bool doubled = false;
	for (size_t k = 0; k < len; k++) {
		const unsigned char ch = (unsigned char)prefix[k];
		if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
		      ch == '_' || ch == '/'))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "frame_prefix: a character that is none of %s", rule);
		doubled = doubled || (ch == '/' && k > 0 && prefix[k - 1] == '/');
	}
	if (len > 0 && (prefix[0] == '/' || prefix[len - 1] != '/' || doubled))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "frame_prefix: '%.*s' is not %s",
				   (int)(len > 64 ? 64 : len), prefix, rule);
	if (len > 64)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "frame_prefix: %zu characters, 64 at most", len);
	return 0;
}

int node_params_heat_file(const char *set, bool real_rig, const char *ns, const char *ros_home,
			  const char *home, char *out, size_t outlen, char *err, size_t errlen)
{
	int n;

	if (!set)
		set = "auto";
	if (!strcmp(set, "auto")) {
		if (!real_rig) {
			out[0] = '\0';
			return 0;
		}
		char name[64];
		size_t k = 0;
		for (const char *c = ns ? ns : ""; *c && k + 1 < sizeof(name); c++)
			if ((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
			    (*c >= '0' && *c <= '9') || *c == '_' || *c == '/')
				if (k || *c != '/')
					name[k++] = *c == '/' ? '_' : *c;
		name[k] = '\0';
		if (ros_home && *ros_home)
			n = snprintf(out, outlen, "%s/maglev/coil-temperatures-%s.txt", ros_home,
				     k ? name : "root");
		else
			n = snprintf(out, outlen, "%s/.ros/maglev/coil-temperatures-%s.txt",
				     home && *home ? home : "/tmp", k ? name : "root");
	} else if (!set[0]) {
		out[0] = '\0';
		return 0;
	} else {
		n = snprintf(out, outlen, "%s", set);
	}
	if (n <= 0 || out[0] != '/' || n > NODE_RECORD_DIR_MAX || (size_t)n >= outlen)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "coil_temp_file: must be auto, \"\" (none) or an absolute path (of "
				   "at most %d characters)",
				   NODE_RECORD_DIR_MAX);
	return 0;
}

int node_params_record_dir(const char *set, const char *ros_home, const char *home,
			   char *out, size_t outlen, char *err, size_t errlen)
{
	int n;

	if (set)
		n = snprintf(out, outlen, "%s", set);
	else if (ros_home && *ros_home)
		n = snprintf(out, outlen, "%s/maglev/records", ros_home);
	else
		n = snprintf(out, outlen, "%s/.ros/maglev/records", home && *home ? home : "/tmp");
	if (n <= 0 || out[0] != '/' || n > NODE_RECORD_DIR_MAX || (size_t)n >= outlen)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "record_dir: must be an absolute path (of at most %d characters)",
				   NODE_RECORD_DIR_MAX);
	return 0;
}
