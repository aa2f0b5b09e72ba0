/* fuzz_goal.c - libFuzzer target for goal validation (ctl_goal_pose_check, ctl_goal_from_pose:
 * what the node runs on every PoseStamped and MoveTo goal, before and after tf2): any
 * position, quaternion and tolerance, as raw doubles (NaN, infinities, denormals, huge
 * values included). Checked: a refusal says why; an accepted goal is finite, inside the
 * workspace by the cycle's own ctl_goal_check(), from a finite position; a non-finite
 * input is never accepted. A crash, a sanitizer report or a failed check is a finding.
 *
 *   build/clang/fuzz_goal [-max_total_time=S] NEW_CORPUS_DIR test/fuzz/corpus/goal
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_common.h"
#include "maglev/controller.h"
#include "maglev/params.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int no_value(void *ctx, const char *key, double *out)
{
	(void)ctx;
	(void)key;
	(void)out;
	return MAGLEV_ENOENT;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct ctl_config cfg;
	static int have_cfg;
	double v[8] = {0};
	char why[200];

	if (!have_cfg) { /* the parameter table's defaults: +-1 mm, +-1 degree */
		struct param_source src = {NULL, no_value, NULL, NULL};
		REQUIRE(params_load(&ctl_param_table, &cfg, &src, why, sizeof(why)) == 0);
		have_cfg = 1;
	}
	memcpy(v, data, size < sizeof(v) ? size : sizeof(v));
	const double *p = v, *quat = v + 3;
	const double tol = fabs(v[7]) < 0.5 ? fabs(v[7]) : 0.01; /* the node's range */
	int finite = 1;
	for (int k = 0; k < 7; k++)
		finite = finite && isfinite(v[k]);

	why[0] = '\0';
	if (ctl_goal_pose_check(p, quat, tol, why, sizeof(why)) != 0) {
		REQUIRE(why[0] != '\0');
		return 0;
	}
	REQUIRE(finite);
	double q[AX_COUNT];
	why[0] = '\0';
	if (ctl_goal_from_pose(&cfg, p, quat, q, why, sizeof(why)) != 0) {
		REQUIRE(why[0] != '\0');
		return 0;
	}
	for (int a = 0; a < AX_COUNT; a++)
		REQUIRE(isfinite(q[a]));
	REQUIRE(ctl_goal_check(&cfg, q, NULL) == 0);
	REQUIRE(q[AX_X] == p[0] && q[AX_Y] == p[1] && q[AX_Z] == p[2]);
	return 0;
}
