/* ctl_external.c - the external controller's plug-in (see ctl_external.h). */
#include "maglev/ctl_external.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

_Static_assert(sizeof(struct ctl_external_cmd) <= MBOX_MAX_BYTES, "command too large");

static int ext_init(void *state, const struct ctl_plugin_model *m,
		    const struct param_source *params, char *err, size_t errlen)
{
	struct ctl_external *x = state;
	double d = 0.05;
	if (params && params->get(params->ctx, "external/deadline_s", &d) == 0 &&
	    !(d >= 2.0 * m->dt_s && d <= 1.0))
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "external/deadline_s: %g s is not within [%g, 1] s (two periods "
				   "of the loop at least)",
				   d, 2.0 * m->dt_s);
	memset(x, 0, sizeof(*x));
	mbox_init(&x->box, sizeof(struct ctl_external_cmd));
	x->n_coils = m->lin->n_coils;
	x->deadline_s = d;
	return 0;
}

static void ext_start(void *state, const struct ctl_plugin_inputs *in)
{
	struct ctl_external *x = state;
	struct ctl_external_cmd c;
	x->have = false;
	x->start_t_s = in->t_s;
	/* what was posted before the start is old, however long it waited: only commands
	 * posted from now on are applied (one being posted right now is taken next cycle) */
	if (mbox_try_read(&x->box, &c))
		x->seen = c.seq;
}

static int ext_step(void *state, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	struct ctl_external *x = state;
	struct ctl_external_cmd c;

	if (mbox_try_read(&x->box, &c) && c.seq != x->seen) {
		x->seen = c.seq;
		x->cmd = c;
		x->have = true;
		x->fresh_t_s = in->t_s;
	}
	const double since = in->t_s - (x->have ? x->fresh_t_s : x->start_t_s);
	if (since > x->deadline_s + 1e-12)
		return CTL_PLUGIN_RC_STALE;
	if (!x->have) { /* no command yet: what the bench's own asks */
		out->kind = CTL_PLUGIN_WRENCH;
		memcpy(out->wrench, in->wrench_bench, sizeof(out->wrench));
		return 0;
	}
	out->kind = x->cmd.kind;
	memcpy(out->wrench, x->cmd.wrench, sizeof(out->wrench));
	memcpy(out->current_a, x->cmd.current_a, sizeof(out->current_a));
	return 0;
}

static void ext_stop(void *state)
{
	(void)state;
}

static const struct ctl_plugin_ops ext_ops = {
	.abi = CTL_PLUGIN_ABI,
	.name = CTL_EXTERNAL_NAME,
	.state_size = sizeof(struct ctl_external),
	.init = ext_init,
	.start = ext_start,
	.step = ext_step,
	.stop = ext_stop,
};

const struct ctl_plugin_ops *ctl_external_ops(void)
{
	return &ext_ops;
}

static bool finite_all(const double *v, int n)
{
	for (int k = 0; k < n; k++)
		if (!isfinite(v[k]))
			return false;
	return true;
}

int ctl_external_post(struct ctl_external *x, struct ctl_external_cmd *cmd, char *err,
		      size_t errlen)
{
	if (cmd->kind == CTL_PLUGIN_WRENCH) {
		if (!finite_all(cmd->wrench, AX_COUNT))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "a wrench with a NaN or an infinity");
		memset(cmd->current_a, 0, sizeof(cmd->current_a));
	} else if (cmd->kind == CTL_PLUGIN_CURRENTS) {
		if (cmd->n_coils != x->n_coils)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%d currents for a rig of %d coils", cmd->n_coils,
					   x->n_coils);
		if (!finite_all(cmd->current_a, x->n_coils))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "currents with a NaN or an infinity");
		memset(cmd->wrench, 0, sizeof(cmd->wrench));
	} else {
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "a command of no known kind");
	}
	cmd->seq = ++x->posted ? x->posted : ++x->posted;
	mbox_write(&x->box, cmd);
	return 0;
}
