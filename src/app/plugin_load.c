/* plugin_load.c - a plug-in checked, then loaded (see plugin_load.h). */
#define _GNU_SOURCE /* (fnmatch, dlopen flags) */
#include "maglev/app/plugin_load.h"

#include <dlfcn.h>
#include <elf.h>
#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "maglev/rt_forbidden.h"

/* Whether name matches one of rt_forbidden.h's patterns. */
static bool forbidden(const char *name)
{
	const char *p = MAGLEV_RT_FORBIDDEN;
	char pat[64];

	while (*p) {
		const size_t n = strcspn(p, " ");
		if (n > 0 && n < sizeof(pat)) {
			memcpy(pat, p, n);
			pat[n] = '\0';
			if (fnmatch(pat, name, 0) == 0)
				return true;
		}
		p += n;
		p += strspn(p, " ");
	}
	return false;
}

/* The whole file, at most 64 MB (a controller is a few kB). */
static unsigned char *slurp(const char *path, size_t *len, char *err, size_t errlen)
{
	FILE *f = fopen(path, "rb");
	if (!f) {
		maglev_errf(err, errlen, MAGLEV_ENOENT, "cannot read the plug-in %s", path);
		return NULL;
	}
	unsigned char *buf = NULL;
	long n = -1;
	if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && n <= (64L << 20) &&
	    fseek(f, 0, SEEK_SET) == 0 && (buf = malloc(n > 0 ? (size_t)n : 1)) &&
	    fread(buf, 1, (size_t)n, f) == (size_t)n) {
		fclose(f);
		*len = (size_t)n;
		return buf;
	}
	free(buf);
	fclose(f);
	maglev_errf(err, errlen, MAGLEV_EINVAL, "cannot read the plug-in %s (%s)", path,
		    n > (64L << 20) ? "larger than 64 MB" : "a read failed");
	return NULL;
}

/* a range [off, off + size) inside the file */
static bool inside(size_t len, uint64_t off, uint64_t size)
{
	return off <= len && size <= len - off;
}

int plugin_forbidden_imports(const char *path, char *names, size_t len, char *err,
			     size_t errlen)
{
	size_t n = 0;
	unsigned char *f = slurp(path, &n, err, errlen);
	int rc = 0;

	if (len)
		names[0] = '\0';
	if (!f)
		return MAGLEV_EINVAL;
	const Elf64_Ehdr *eh = (const Elf64_Ehdr *)f;
	const unsigned char want_data = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? ELFDATA2LSB
										  : ELFDATA2MSB;
	if (n < sizeof(*eh) || memcmp(eh->e_ident, ELFMAG, SELFMAG) != 0 ||
	    eh->e_ident[EI_CLASS] != ELFCLASS64 || eh->e_ident[EI_DATA] != want_data ||
	    eh->e_type != ET_DYN || eh->e_shentsize != sizeof(Elf64_Shdr) ||
	    !inside(n, eh->e_shoff, (uint64_t)eh->e_shnum * sizeof(Elf64_Shdr))) {
		rc = maglev_errf(err, errlen, MAGLEV_EINVAL,
				 "%s is not a shared object of this machine (64-bit ELF, ET_DYN)", path);
		goto out;
	}
	const Elf64_Shdr *sh = (const Elf64_Shdr *)(f + eh->e_shoff);
	int found = 0;
	for (int k = 0; k < eh->e_shnum; k++) {
		if (sh[k].sh_type != SHT_DYNSYM)
			continue;
		found = 1;
		if (sh[k].sh_link >= eh->e_shnum || sh[k].sh_entsize != sizeof(Elf64_Sym) ||
		    !inside(n, sh[k].sh_offset, sh[k].sh_size) ||
		    !inside(n, sh[sh[k].sh_link].sh_offset, sh[sh[k].sh_link].sh_size)) {
			rc = maglev_errf(err, errlen, MAGLEV_EINVAL,
					 "%s: a malformed dynamic symbol table", path);
			goto out;
		}
		const Elf64_Sym *sym = (const Elf64_Sym *)(f + sh[k].sh_offset);
		const char *str = (const char *)(f + sh[sh[k].sh_link].sh_offset);
		const uint64_t str_len = sh[sh[k].sh_link].sh_size;
		for (uint64_t i = 0; i < sh[k].sh_size / sizeof(Elf64_Sym); i++) {
			if (sym[i].st_shndx != SHN_UNDEF || sym[i].st_name == 0)
				continue;
			if (sym[i].st_name >= str_len ||
			    !memchr(str + sym[i].st_name, '\0', str_len - sym[i].st_name)) {
				rc = maglev_errf(err, errlen, MAGLEV_EINVAL,
						 "%s: a symbol's name outside its string table", path);
				goto out;
			}
			const char *name = str + sym[i].st_name;
			if (forbidden(name)) {
				const size_t used = strlen(names);
				snprintf(names + used, len - used, "%s%s", used ? ", " : "", name);
			}
		}
	}
	if (!found)
		rc = maglev_errf(err, errlen, MAGLEV_EINVAL, "%s has no dynamic symbol table", path);
out:
	free(f);
	return rc;
}

int plugin_resolve(const char *name, char *out, size_t outlen, char *err, size_t errlen)
{
	const size_t n = strlen(name);

	if (n == 0 || n >= PLUGIN_PATH_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "a plug-in name of %zu characters (1 to %d)", n, PLUGIN_PATH_MAX - 1);
	if (strchr(name, '/')) {
		snprintf(out, outlen, "%s", name);
		return 0;
	}
	if (strspn(name, "abcdefghijklmnopqrstuvwxyz0123456789_") != n)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "'%.64s' is neither a path nor a plug-in's name ([a-z0-9_])", name);
	char exe[PLUGIN_PATH_MAX];
	const ssize_t k = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
	if (k <= 0)
		return maglev_errf(err, errlen, MAGLEV_ESYS, "cannot find the running program");
	exe[k] = '\0';
	char *slash = strrchr(exe, '/');
	if (slash)
		*slash = '\0';
	if ((size_t)snprintf(out, outlen, "%s/maglev_%s.so", exe, name) >= outlen)
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "the plug-in's path is too long");
	return 0;
}

int plugin_load(struct plugin_lib *lib, const char *path, char *err, size_t errlen)
{
	char bad[512];

	memset(lib, 0, sizeof(*lib));
	if (strlen(path) >= sizeof(lib->path))
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "a plug-in path of %zu characters "
				   "(at most %d)", strlen(path), PLUGIN_PATH_MAX - 1);
	int rc = plugin_forbidden_imports(path, bad, sizeof(bad), err, errlen);
	if (rc)
		return rc;
	if (bad[0])
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the plug-in %s imports what the real-time cycle forbids (allocation, "
				   "locks, blocking or I/O): %s", path, bad);
	void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
	if (!h)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "cannot load the plug-in: %s",
				   dlerror());
	ctl_plugin_entry_fn entry;
	*(void **)&entry = dlsym(h, CTL_PLUGIN_ENTRY); /* (POSIX's way to a function pointer) */
	if (!entry) {
		dlclose(h);
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "the plug-in %s has no %s()", path,
				   CTL_PLUGIN_ENTRY);
	}
	const struct ctl_plugin_ops *ops = entry();
	rc = ctl_plugin_check(ops, err, errlen);
	if (rc) {
		dlclose(h);
		return rc;
	}
	lib->handle = h;
	lib->ops = ops;
	snprintf(lib->path, sizeof(lib->path), "%s", path);
	return 0;
}

void plugin_unload(struct plugin_lib *lib)
{
	if (lib->handle)
		dlclose(lib->handle);
	memset(lib, 0, sizeof(*lib));
}
