/* hw.c - the backend-independent part of the hardware interface (see hw.h). */
#include "maglev/hw.h"

#include <math.h>
#include <string.h>

void hw_init(struct hw *hw, const struct hw_ops *ops, int n_coils, const double limit_a[])
{
	memset(hw, 0, sizeof(*hw));
	hw->ops = ops;
	hw->n_coils = n_coils;
	for (int j = 0; j < n_coils && j < MAGLEV_MAX_COILS; j++)
		hw->limit_a[j] = limit_a[j];
}

/* RT: every cycle. (late_exchanges 0 unless the backend says otherwise: it is a field
 * only a bus's backend fills, and out is the caller's sample of the cycle before.) */
int hw_read(struct hw *hw, struct hw_sample *out)
{
	out->late_exchanges = 0;
	return hw->ops->read(hw, out);
}

/* RT: every cycle. Non-finite setpoints become zero, others are clamped to the limit; a
 * command for the wrong number of coils is refused and the backend is stopped safely. */
int hw_write(struct hw *hw, const struct hw_command *cmd)
{
	struct hw_command safe;

	if (cmd->n_coils != hw->n_coils) {
		hw->ops->safe_stop(hw);
		return MAGLEV_EINVAL;
	}
	safe.n_coils = cmd->n_coils;
	safe.enable = cmd->enable;
	for (int j = 0; j < cmd->n_coils; j++) {
		double i = cmd->current_a[j];
		double lim = hw->limit_a[j];
		if (!cmd->enable) {
			i = 0.0;
		} else if (!isfinite(i)) {
			i = 0.0;
			hw->clamped_count++;
		} else if (i > lim) {
			i = lim;
			hw->clamped_count++;
		} else if (i < -lim) {
			i = -lim;
			hw->clamped_count++;
		}
		safe.current_a[j] = i;
	}
	return hw->ops->write(hw, &safe);
}

void hw_safe_stop(struct hw *hw)
{
	hw->ops->safe_stop(hw);
}

void hw_close(struct hw *hw)
{
	if (hw->ops && hw->ops->close)
		hw->ops->close(hw);
}

const char *hw_fault_name(int bit)
{
	static const char *const names[HW_FAULT_BITS] = {
		"sensor timeout", "amplifier heartbeat timeout", "amplifier fault", "bus fault",
		"link down"};
	return bit >= 0 && bit < HW_FAULT_BITS ? names[bit] : "?";
}
