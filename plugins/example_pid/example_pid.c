/* example_pid.c - a controller of one's own, to copy: a PID per axis on the decoupled
 * model (each axis a mass M_a with damping D_a, the coils' wrench on top of the bias
 * currents' own), tuned as a triple pole at a bandwidth per axis group:
 *
 *   a = ref_a - kd (v - ref_v) - kp (q - ref) - ki int(q - ref),  kp = 3 w^2, kd = 3 w, ki = w^3
 *   wrench = M a + D v - bias_wrench
 *
 * Parameters (below "example_pid/"): bandwidth_trans_hz, bandwidth_rot_hz (default: the
 * bench's own). The interface and its contract: include/maglev/ctl_plugin.h,
 * docs/controllers.md. Built into the bench's tests, and as a shared object
 * (maglev_example_pid.so) for loading. */
#include <math.h>
#include <stdio.h>

#include "maglev/ctl_plugin.h"

struct pid {
	double kp[AX_COUNT], kd[AX_COUNT], ki[AX_COUNT];
	double integ[AX_COUNT], integ_max[AX_COUNT];
	double inertia[AX_COUNT], damping[AX_COUNT];
};

static int pid_init(void *state, const struct ctl_plugin_model *m,
		    const struct param_source *params, char *err, size_t errlen)
{
	struct pid *p = state;
	double bw[2] = {m->bandwidth_trans_hz, m->bandwidth_rot_hz};
	const char *keys[2] = {"example_pid/bandwidth_trans_hz", "example_pid/bandwidth_rot_hz"};

	for (int k = 0; k < 2 && params; k++) {
		double v;
		if (params->get(params->ctx, keys[k], &v) == 0) {
			/* the bench's rule: below 1/20 of the loop rate */
			if (!(v > 0.0 && v * m->dt_s <= 0.05)) {
				snprintf(err, errlen, "%s: %g Hz is not in (0, %g]", keys[k], v,
					 0.05 / m->dt_s);
				return -1;
			}
			bw[k] = v;
		}
	}
	for (int a = 0; a < AX_COUNT; a++) {
		const double w = 2.0 * MAGLEV_PI * bw[a < 3 ? 0 : 1];
		p->kp[a] = 3.0 * w * w;
		p->kd[a] = 3.0 * w;
		p->ki[a] = w * w * w;
		p->inertia[a] = m->lin->inertia[a];
		p->damping[a] = m->lin->damping[a];
		/* the integral's share of the acceleration at most 1 g (or 1 g / 10 mm on the
		 * rotations): enough for a model's offsets */
		p->integ_max[a] = (a < 3 ? 9.81 : 981.0) / p->ki[a];
		p->integ[a] = 0.0;
	}
	return 0;
}

static void pid_start(void *state, const struct ctl_plugin_inputs *in)
{
	struct pid *p = state;
	/* bumpless: the integral that makes its first output the wrench the bench's own law
	 * asks this cycle (in->wrench_bench), whatever offset the bench's integral carried;
	 * the step adds this cycle's error to it first */
	for (int a = 0; a < AX_COUNT; a++) {
		const double e = in->q[a] - in->ref[a], ev = in->v[a] - in->ref_v[a];
		const double acc = (in->wrench_bench[a] + in->bias_wrench[a] -
				    p->damping[a] * in->v[a]) / p->inertia[a];
		const double integ = (in->ref_a[a] - p->kd[a] * ev - p->kp[a] * e - acc) / p->ki[a];
		p->integ[a] = fmax(-p->integ_max[a], fmin(p->integ_max[a], integ)) - e * in->dt_s;
		if (in->released_mask & (1u << a))
			p->integ[a] = 0.0;
	}
}

static int pid_step(void *state, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	struct pid *p = state;

	out->kind = CTL_PLUGIN_WRENCH;
	for (int a = 0; a < AX_COUNT; a++) {
		const double e = in->q[a] - in->ref[a], ev = in->v[a] - in->ref_v[a];
		p->integ[a] = fmax(-p->integ_max[a], fmin(p->integ_max[a], p->integ[a] + e * in->dt_s));
		const double acc = in->ref_a[a] - p->kd[a] * ev - p->kp[a] * e - p->ki[a] * p->integ[a];
		out->wrench[a] = p->inertia[a] * acc + p->damping[a] * in->v[a] - in->bias_wrench[a];
	}
	return 0;
}

static void pid_stop(void *state)
{
	(void)state;
}

static const struct ctl_plugin_ops pid_ops = {
	.abi = CTL_PLUGIN_ABI,
	.name = "example_pid",
	.state_size = sizeof(struct pid),
	.init = pid_init,
	.start = pid_start,
	.step = pid_step,
	.stop = pid_stop,
};

CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *maglev_controller_plugin(void);
CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *maglev_controller_plugin(void)
{
	return &pid_ops;
}
