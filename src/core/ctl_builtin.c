/* ctl_builtin.c - the bench's own feedback law as a plug-in (see ctl_builtin.h). */
#include "maglev/ctl_builtin.h"

#include <math.h>
#include <string.h>

void ctl_builtin_set_axis(struct ctl_builtin *b, int a, double bw_hz, double int_accel)
{
	const double w = 2.0 * MAGLEV_PI * bw_hz;
	b->kp[a] = 3.0 * w * w;
	b->kd[a] = 3.0 * w;
	b->ki[a] = w * w * w;
	b->int_limit[a] = int_accel / b->ki[a];
}

static int builtin_init(void *state, const struct ctl_plugin_model *m,
			const struct param_source *params, char *err, size_t errlen)
{
	struct ctl_builtin *b = state;
	(void)params, (void)err, (void)errlen;
	memset(b, 0, sizeof(*b));
	for (int a = 0; a < AX_COUNT; a++) {
		const bool trans = a < 3;
		ctl_builtin_set_axis(b, a, trans ? m->bandwidth_trans_hz : m->bandwidth_rot_hz,
				     trans ? m->integral_limit_trans_m_s2
					   : m->integral_limit_rot_rad_s2);
		b->inertia[a] = m->lin->inertia[a];
		b->damping[a] = m->lin->damping[a];
	}
	return 0;
}

/* Bumpless: the integral that makes the first output the bench's wrench this cycle (the
 * step adds this cycle's error first). */
static void builtin_start(void *state, const struct ctl_plugin_inputs *in)
{
	struct ctl_builtin *b = state;
	for (int a = 0; a < AX_COUNT; a++) {
		const double e = in->q[a] - in->ref[a], ev = in->v[a] - in->ref_v[a];
		const double acc = (in->wrench_bench[a] + in->bias_wrench[a] -
				    b->damping[a] * in->v[a]) / b->inertia[a];
		double integ = (in->ref_a[a] - b->kd[a] * ev - b->kp[a] * e - acc) / b->ki[a];
		integ = fmax(-b->int_limit[a], fmin(b->int_limit[a], integ));
		b->integ[a] = (in->released_mask & (1u << a)) ? 0.0
				: integ - (in->integrate ? e * in->dt_s : 0.0);
	}
}

static int builtin_step(void *state, const struct ctl_plugin_inputs *in,
			struct ctl_plugin_output *out)
{
	struct ctl_builtin *b = state;
	out->kind = CTL_PLUGIN_WRENCH;
	for (int a = 0; a < AX_COUNT; a++) {
		const double e = in->q[a] - in->ref[a], ev = in->v[a] - in->ref_v[a];
		if (in->integrate) {
			b->integ[a] += e * in->dt_s;
			if (b->integ[a] > b->int_limit[a])
				b->integ[a] = b->int_limit[a];
			if (b->integ[a] < -b->int_limit[a])
				b->integ[a] = -b->int_limit[a];
		}
		const double acc = in->ref_a[a] - b->kd[a] * ev - b->kp[a] * e - b->ki[a] * b->integ[a];
		out->wrench[a] = b->inertia[a] * acc + b->damping[a] * in->v[a] - in->bias_wrench[a];
		if (in->released_mask & (1u << a)) { /* the magnets alone: the bias's wrench */
			out->wrench[a] = 0.0;
			b->integ[a] = 0.0;
		}
	}
	return 0;
}

static void builtin_stop(void *state)
{
	(void)state;
}

static const struct ctl_plugin_ops builtin_ops = {
	.abi = CTL_PLUGIN_ABI,
	.name = CTL_BUILTIN_NAME,
	.state_size = sizeof(struct ctl_builtin),
	.init = builtin_init,
	.start = builtin_start,
	.step = builtin_step,
	.stop = builtin_stop,
};

const struct ctl_plugin_ops *ctl_builtin_ops(void)
{
	return &builtin_ops;
}
