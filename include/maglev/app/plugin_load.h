/* plugin_load.h - a controller plug-in (ctl_plugin.h) loaded from a shared object, checked
 * before any of its code runs: an ELF file of this machine's kind, importing nothing the
 * cycle forbids (rt_forbidden.h: the names are read from its dynamic symbol table, before
 * dlopen() would run its constructors); then its entry point, its interface version, its
 * ops (ctl_plugin_check). Start-up and service threads only, never the cycle.
 */
#ifndef MAGLEV_APP_PLUGIN_LOAD_H
#define MAGLEV_APP_PLUGIN_LOAD_H

#include <stddef.h>

#include "maglev/ctl_plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PLUGIN_PATH_MAX 256

struct plugin_lib {
	void *handle;                      /* dlopen()'s */
	const struct ctl_plugin_ops *ops;
	char path[PLUGIN_PATH_MAX];
};

/* The symbols path's ELF file imports (undefined in its dynamic symbol table) that
 * rt_forbidden.h names, as "malloc, free" into names ("" when none). 0, or a negative code
 * and why in err: not readable, not an ELF shared object of this machine's class and byte
 * order, a malformed table. */
int plugin_forbidden_imports(const char *path, char *names, size_t len, char *err,
			     size_t errlen);

/* The shared object a user's name means: a path (with a '/') as it is; a bare name
 * ("example_pid") is the package's plug-in maglev_<name>.so beside the running program
 * (where the build puts the node, the tools and the plug-ins); "external" stays itself
 * (the bench's own topic-driven plug-in, ctl_external.h). 0 and the path in out, or
 * MAGLEV_ERANGE / MAGLEV_EINVAL and why. */
int plugin_resolve(const char *name, char *out, size_t outlen, char *err, size_t errlen);

/* Check path (plugin_forbidden_imports: refused with the names), load it (RTLD_NOW: every
 * symbol resolved now), take its entry point CTL_PLUGIN_ENTRY and check its ops. 0 and lib
 * filled; or a negative code, why in err, and nothing left loaded. */
int plugin_load(struct plugin_lib *lib, const char *path, char *err, size_t errlen);
void plugin_unload(struct plugin_lib *lib);

#ifdef __cplusplus
}
#endif

#endif
