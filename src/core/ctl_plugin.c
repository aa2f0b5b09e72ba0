/* ctl_plugin.c - a plug-in controller's ops checked before use (see ctl_plugin.h). */
#include "maglev/ctl_plugin.h"

#include <string.h>

int ctl_plugin_check(const struct ctl_plugin_ops *ops, char *err, size_t errlen)
{
	if (!ops)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "the plug-in gave no ops");
	if (ops->abi != CTL_PLUGIN_ABI)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the plug-in was built for interface version %u, the bench has %d "
				   "(rebuild it against this bench's ctl_plugin.h)",
				   (unsigned)ops->abi, CTL_PLUGIN_ABI);
	const char *n = ops->name;
	const char *end = n ? memchr(n, '\0', 32) : NULL;
	const size_t len = end ? (size_t)(end - n) : 32;
	if (len == 0 || len >= 32 || strspn(n, "abcdefghijklmnopqrstuvwxyz0123456789_") != len)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the plug-in's name must be 1-31 of [a-z0-9_]");
	if (!ops->init || !ops->start || !ops->step || !ops->stop)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the plug-in %s lacks one of init, start, step, stop", n);
	if (ops->state_size > CTL_PLUGIN_STATE_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "the plug-in %s asks for %zu bytes of state, at most %d", n,
				   ops->state_size, CTL_PLUGIN_STATE_MAX);
	return 0;
}
