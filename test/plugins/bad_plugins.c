/* bad_plugins.c - shared objects the plug-in loader must refuse, one per BAD_* macro (the
 * build compiles this file once for each): one that allocates, one that sleeps, one built
 * for another interface version, one without the entry point, one whose ops lack a step,
 * one with a thread-local variable, one linked against a library that allocates. */
#define _DEFAULT_SOURCE /* usleep */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "maglev/ctl_plugin.h"

static int init(void *st, const struct ctl_plugin_model *m, const struct param_source *p,
		char *err, size_t errlen)
{
	(void)st, (void)m, (void)p, (void)err, (void)errlen;
#if defined(BAD_MALLOC)
	static void *volatile scratch; /* (volatile: the compiler keeps the pair) */
	scratch = malloc(64); /* the import the loader refuses */
	free(scratch);
#endif
	return 0;
}

static void start(void *st, const struct ctl_plugin_inputs *in)
{
	(void)st, (void)in;
}

#if defined(BAD_TLS)
static __thread int calls; /* allocated by glibc at its first use in a dlopen'ed object */
#endif
#if defined(BAD_NEEDED)
void *helper_scratch(void);
#endif

static int step(void *st, const struct ctl_plugin_inputs *in, struct ctl_plugin_output *out)
{
	(void)st;
#if defined(BAD_TLS)
	calls++;
#endif
#if defined(BAD_NEEDED)
	if (in->t_s < 0.0)
		(void)helper_scratch();
#endif
#if defined(BAD_SLEEP)
	usleep(1000); /* blocks the cycle: refused at load */
#endif
	out->kind = CTL_PLUGIN_WRENCH;
	for (int a = 0; a < AX_COUNT; a++)
		out->wrench[a] = -in->bias_wrench[a];
	return 0;
}

static void stop(void *st)
{
	(void)st;
}

static const struct ctl_plugin_ops ops = {
#if defined(BAD_ABI)
	.abi = CTL_PLUGIN_ABI + 98,
#else
	.abi = CTL_PLUGIN_ABI,
#endif
	.name = "bad",
	.state_size = 16,
	.init = init,
	.start = start,
#if !defined(BAD_NO_STEP)
	.step = step,
#else
	.step = NULL, /* (step stays, unused: see below) */
#endif
	.stop = stop,
};

#if !defined(BAD_NO_ENTRY)
CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *maglev_controller_plugin(void);
CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *maglev_controller_plugin(void)
{
	(void)step;
	return &ops;
}
#else
CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *another_name(void);
CTL_PLUGIN_EXPORT const struct ctl_plugin_ops *another_name(void)
{
	(void)step;
	return &ops;
}
#endif
