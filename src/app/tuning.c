/* tuning.c - the controller's tuning from dynamic_reconfigure (see tuning.h). */
#include "maglev/app/tuning.h"

#include "maglev/common.h"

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
