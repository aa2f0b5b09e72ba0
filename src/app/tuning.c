/* tuning.c - the controller's tuning from dynamic_reconfigure (see tuning.h). */
#include "maglev/app/tuning.h"

#include <stdio.h>

#include "maglev/app/bench.h"
#include "maglev/app/command.h"
#include "maglev/common.h"
#include "maglev/loop.h"

uint32_t tuning_untunable(const struct ctl_tuning *shown, const struct ctl_tuning *configured)
{
	uint32_t mask = 0;

	for (int k = 0; k < CTL_TUNING_COUNT; k++)
		if (shown->value[k] != configured->value[k])
			mask |= 1u << k;
	return mask;
}

int tuning_request(struct ctl_tuning *t, const struct ctl_tuning *configured,
		   uint32_t untunable, double dt_s)
{
	for (int k = 0; k < CTL_TUNING_COUNT; k++)
		if (untunable & (1u << k))
			t->value[k] = configured->value[k];
	if (untunable && ctl_tuning_check(t, dt_s, NULL, 0))
		return MAGLEV_ERANGE;
	return 0;
}

uint32_t tuning_begin(struct tuning_session *ts, const struct ctl_tuning *shown,
		      const struct ctl_tuning *configured)
{
	ts->started = true;
	ts->untunable = tuning_untunable(shown, configured);
	return ts->untunable;
}

void tuning_untunable_note(const struct ctl_tuning *configured, int k, char *buf, size_t len)
{
	snprintf(buf, len,
		 "controller/%s = %g is outside what dynamic_reconfigure may set (%g .. %g); it "
		 "stays as configured and cannot be tuned",
		 ctl_tuning_bounds[k].name, configured->value[k], ctl_tuning_bounds[k].min,
		 ctl_tuning_bounds[k].max);
}

int tuning_apply(struct tuning_session *ts, struct bench *b, struct ctl_tuning *t,
		 const struct req_clock *clk, struct ctl_tuning *now, char *msg, size_t len)
{
	struct maglev_snapshot s;
	char err[256] = "";

	*now = *t; /* (without a state from the loop: what the client asked, shown back) */
	if (!bench_snapshot(b->loop, &s))
		return maglev_errf(msg, len, MAGLEV_EINVAL, "controller tuning: no state from the loop");
	*now = s.tuning;
	t->seq = ++ts->seq;
	if (tuning_request(t, &s.tuning, ts->untunable, 1.0 / b->cfg.loop.rate_hz))
		return maglev_errf(msg, len, MAGLEV_ERANGE,
				   "controller tuning refused: a value configured outside the "
				   "tunable range cannot be tuned (see the warning at start-up)");
	int rc = loop_tune(b->loop, t, err, sizeof(err));
	if (rc)
		return maglev_errf(msg, len, MAGLEV_ERANGE,
				   "controller tuning refused, the values before stay: %s", err);
	const double end_s = clk->now_s(clk->ctx) + REQ_TAKE_TIMEOUT_S;
	while (!(bench_snapshot(b->loop, &s) && s.tuning_seq == t->seq)) {
		if (clk->now_s(clk->ctx) >= end_s) {
			*now = *t;
			return maglev_errf(msg, len, MAGLEV_ETIMEDOUT,
					   "controller tuning: the loop did not take it within %.1f s",
					   REQ_TAKE_TIMEOUT_S);
		}
		clk->sleep_s(clk->ctx, REQ_POLL_S);
	}
	*now = s.tuning;
	const double *v = s.tuning.value;
	snprintf(msg, len,
		 "controller tuned: bandwidth %.3g / %.3g Hz, speed %.3g m/s %.3g rad/s, tracking "
		 "limit %.3g m %.3g rad",
		 v[CTL_TUNE_BANDWIDTH_TRANS], v[CTL_TUNE_BANDWIDTH_ROT], v[CTL_TUNE_SPEED_TRANS],
		 v[CTL_TUNE_SPEED_ROT], v[CTL_TUNE_MAX_ERROR_TRANS], v[CTL_TUNE_MAX_ERROR_ROT]);
	return 0;
}
