/* plugin_load.c - a plug-in checked, then loaded (see plugin_load.h). */
#define _GNU_SOURCE /* (fnmatch, dlopen flags) */
#include "maglev/app/plugin_load.h"
#include "maglev/ctl_external.h"

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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

/* The libraries a plug-in may be linked against: the C library, the maths library, the
 * dynamic loader, libgcc's helpers, and the sanitizers' runtimes (test builds). Anything
 * else may call what the cycle forbids, and its constructors would run at dlopen. */
static bool needed_allowed(const char *lib)
{
	static const char *const ok[] = {"libc.so.6", "libm.so.6", "ld-linux-x86-64.so.2",
					 "ld-linux-aarch64.so.1", "libgcc_s.so.1", "libasan.so.*",
					 "libubsan.so.*", "libtsan.so.*"};
	for (size_t k = 0; k < sizeof(ok) / sizeof(ok[0]); k++)
		if (fnmatch(ok[k], lib, 0) == 0)
			return true;
	return false;
}

/* The whole file of fd, a regular file of at most 64 MB (a controller is a few kB). */
static unsigned char *slurp(int fd, const char *path, size_t *len, char *err, size_t errlen)
{
	struct stat st;
	if (fstat(fd, &st) || !S_ISREG(st.st_mode) || st.st_size > (64L << 20)) {
		maglev_errf(err, errlen, MAGLEV_EINVAL, "the plug-in %s is not a regular file of at "
			    "most 64 MB", path);
		return NULL;
	}
	unsigned char *buf = malloc(st.st_size > 0 ? (size_t)st.st_size : 1);
	size_t got = 0;
	while (buf && got < (size_t)st.st_size) {
		const ssize_t n = pread(fd, buf + got, (size_t)st.st_size - got, (off_t)got);
		if (n <= 0)
			break;
		got += (size_t)n;
	}
	if (!buf || got != (size_t)st.st_size) {
		free(buf);
		maglev_errf(err, errlen, MAGLEV_EINVAL, "cannot read the plug-in %s", path);
		return NULL;
	}
	*len = got;
	return buf;
}

/* a range [off, off + size) inside the file */
static bool inside(size_t len, uint64_t off, uint64_t size)
{
	return off <= len && size <= len - off;
}

/* The file offset of virtual address va, size bytes, through the loadable segments. */
static bool va_to_off(const Elf64_Phdr *ph, int n, size_t len, uint64_t va, uint64_t size,
		      uint64_t *off)
{
	for (int k = 0; k < n; k++)
		if (ph[k].p_type == PT_LOAD && va >= ph[k].p_vaddr &&
		    va - ph[k].p_vaddr <= ph[k].p_filesz && size <= ph[k].p_filesz - (va - ph[k].p_vaddr)) {
			*off = ph[k].p_offset + (va - ph[k].p_vaddr);
			return inside(len, *off, size);
		}
	return false;
}

static void list_add(char *names, size_t len, const char *name)
{
	const size_t n = strlen(name), used = strlen(names);
	for (const char *p = names; *p;) { /* once each */
		const size_t k = strcspn(p, ",");
		if (k == n && memcmp(p, name, n) == 0)
			return;
		p += k;
		p += strspn(p, ", ");
	}
	snprintf(names + used, len - used, "%s%s", used ? ", " : "", name);
}

/* What the dynamic loader will bind in the file f: every symbol a relocation refers to
 * that the object does not define, against rt_forbidden.h; and the libraries it needs.
 * (The loader reads the dynamic segment, not the section headers: so does this.) */
static int check_elf(const unsigned char *f, size_t n, const char *path, char *names,
		     size_t len, char *err, size_t errlen)
{
	const Elf64_Ehdr *eh = (const Elf64_Ehdr *)f;
	const unsigned char want_data = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? ELFDATA2LSB
										  : ELFDATA2MSB;
#if defined(__x86_64__)
	const int want_machine = EM_X86_64;
#elif defined(__aarch64__)
	const int want_machine = EM_AARCH64;
#else
	const int want_machine = -1;
#endif
	if (n < sizeof(*eh) || memcmp(eh->e_ident, ELFMAG, SELFMAG) != 0 ||
	    eh->e_ident[EI_CLASS] != ELFCLASS64 || eh->e_ident[EI_DATA] != want_data ||
	    eh->e_type != ET_DYN || (want_machine >= 0 && eh->e_machine != want_machine) ||
	    eh->e_phentsize != sizeof(Elf64_Phdr) || eh->e_phoff % 8 ||
	    !inside(n, eh->e_phoff, (uint64_t)eh->e_phnum * sizeof(Elf64_Phdr)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "%s is not a shared object of this machine (64-bit ELF, ET_DYN)",
				   path);
	const Elf64_Phdr *ph = (const Elf64_Phdr *)(f + eh->e_phoff);
	const Elf64_Dyn *dyn = NULL;
	uint64_t n_dyn = 0;
	for (int k = 0; k < eh->e_phnum; k++) {
		if (ph[k].p_type == PT_TLS) /* a thread-local block is allocated on first use */
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s has thread-local variables, which allocate in the "
					   "cycle's thread on their first use", path);
		/* the loader maps what its segments name whatever the file's length: a file cut
		 * short loads, and its missing bytes read as zeros, or fault when touched */
		if (ph[k].p_type == PT_LOAD && !inside(n, ph[k].p_offset, ph[k].p_filesz))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s is cut short: its segments need %llu bytes, the file "
					   "has %zu", path,
					   (unsigned long long)(ph[k].p_offset + ph[k].p_filesz), n);
		if (ph[k].p_type == PT_DYNAMIC) {
			if (!inside(n, ph[k].p_offset, ph[k].p_filesz) || ph[k].p_offset % 8)
				break;
			dyn = (const Elf64_Dyn *)(f + ph[k].p_offset);
			n_dyn = ph[k].p_filesz / sizeof(Elf64_Dyn);
		}
	}
	if (!dyn)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s has no dynamic segment", path);
	uint64_t strtab = 0, strsz = 0, symtab = 0, syment = sizeof(Elf64_Sym);
	uint64_t rel[2] = {0, 0}, relsz[2] = {0, 0}, relent = sizeof(Elf64_Rela), pltrel = DT_RELA;
	for (uint64_t k = 0; k < n_dyn && dyn[k].d_tag != DT_NULL; k++) {
		const uint64_t v = dyn[k].d_un.d_val;
		switch (dyn[k].d_tag) {
		case DT_STRTAB: strtab = v; break;
		case DT_STRSZ: strsz = v; break;
		case DT_SYMTAB: symtab = v; break;
		case DT_SYMENT: syment = v; break;
		case DT_RELA: rel[0] = v; break;
		case DT_RELASZ: relsz[0] = v; break;
		case DT_RELAENT: relent = v; break;
		case DT_JMPREL: rel[1] = v; break;
		case DT_PLTRELSZ: relsz[1] = v; break;
		case DT_PLTREL: pltrel = v; break;
		case DT_REL: case DT_RELSZ: case DT_RELR:
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "%s has relocations of a kind this check does not read", path);
		default: break;
		}
	}
	uint64_t str_off = 0;
	if (!strtab || !strsz || !va_to_off(ph, eh->e_phnum, n, strtab, strsz, &str_off) ||
	    syment != sizeof(Elf64_Sym) || relent != sizeof(Elf64_Rela) || pltrel != DT_RELA)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: a malformed dynamic segment", path);
	const char *str = (const char *)(f + str_off);
	/* a name at offset o of the string table, or NULL */
#define NAME_AT(o) ((o) < strsz && memchr(str + (o), '\0', strsz - (o)) ? str + (o) : NULL)
	for (uint64_t k = 0; k < n_dyn && dyn[k].d_tag != DT_NULL; k++) {
		if (dyn[k].d_tag != DT_NEEDED)
			continue;
		const char *lib = NAME_AT(dyn[k].d_un.d_val);
		if (!lib)
			return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: a malformed library name",
					   path);
		if (!needed_allowed(lib))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "the plug-in %s needs the library %.64s, which may call what "
					   "the real-time cycle forbids (it may need libc and libm only)",
					   path, lib);
	}
	for (int t = 0; t < 2; t++) {
		uint64_t off = 0;
		if (!relsz[t])
			continue;
		if (!rel[t] || relsz[t] % sizeof(Elf64_Rela) ||
		    !va_to_off(ph, eh->e_phnum, n, rel[t], relsz[t], &off) || off % 8)
			return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s: malformed relocations", path);
		const Elf64_Rela *r = (const Elf64_Rela *)(f + off);
		for (uint64_t i = 0; i < relsz[t] / sizeof(Elf64_Rela); i++) {
			const uint64_t idx = ELF64_R_SYM(r[i].r_info);
			uint64_t soff = 0;
			if (idx == 0)
				continue;
			if (!symtab || idx > UINT64_MAX / sizeof(Elf64_Sym) ||
			    !va_to_off(ph, eh->e_phnum, n, symtab + idx * sizeof(Elf64_Sym),
				       sizeof(Elf64_Sym), &soff) || soff % 8)
				return maglev_errf(err, errlen, MAGLEV_EINVAL,
						   "%s: a relocation's symbol outside the file", path);
			const Elf64_Sym *sym = (const Elf64_Sym *)(f + soff);
			if (sym->st_shndx != SHN_UNDEF)
				continue;
			const char *name = NAME_AT(sym->st_name);
			if (!name)
				return maglev_errf(err, errlen, MAGLEV_EINVAL,
						   "%s: a symbol's name outside its string table", path);
			if (forbidden(name))
				list_add(names, len, name);
		}
	}
#undef NAME_AT
	return 0;
}

/* path opened (its descriptor in *fd, the caller's to close) and checked: 0, the
 * forbidden imports in names; or a negative code, why, and *fd -1. */
static int open_checked(const char *path, int *fd, char *names, size_t len, char *err,
			size_t errlen)
{
	if (len)
		names[0] = '\0';
	*fd = open(path, O_RDONLY | O_CLOEXEC | O_NONBLOCK);
	if (*fd < 0)
		return maglev_errf(err, errlen, MAGLEV_ENOENT, "cannot read the plug-in %s", path);
	size_t n = 0;
	unsigned char *f = slurp(*fd, path, &n, err, errlen);
	const int rc = f ? check_elf(f, n, path, names, len, err, errlen) : MAGLEV_EINVAL;
	free(f);
	if (rc) {
		close(*fd);
		*fd = -1;
	}
	return rc;
}

int plugin_forbidden_imports(const char *path, char *names, size_t len, char *err,
			     size_t errlen)
{
	int fd;
	const int rc = open_checked(path, &fd, names, len, err, errlen);
	if (fd >= 0)
		close(fd);
	return rc;
}

int plugin_resolve(const char *name, char *out, size_t outlen, char *err, size_t errlen)
{
	const size_t n = strlen(name);

	if (n == 0 || n >= PLUGIN_PATH_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "a plug-in name of %zu characters (1 to %d)", n, PLUGIN_PATH_MAX - 1);
	if (strchr(name, '/') || strcmp(name, CTL_EXTERNAL_NAME) == 0) {
		snprintf(out, outlen, "%s", name); /* (the external one is the bench's own) */
		return 0;
	}
	if (strspn(name, "abcdefghijklmnopqrstuvwxyz0123456789_") != n)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "'%.64s' is neither a path nor a plug-in's name ([a-z0-9_])", name);
	char exe[PLUGIN_PATH_MAX];
	const ssize_t k = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
	if (k <= 0 || k == (ssize_t)sizeof(exe) - 1) /* (none, or perhaps cut short) */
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
	char bad[512] = "";

	memset(lib, 0, sizeof(*lib));
	if (strlen(path) >= sizeof(lib->path))
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "a plug-in path of %zu characters "
				   "(at most %d)", strlen(path), PLUGIN_PATH_MAX - 1);
	if (!strchr(path, '/')) /* (dlopen would search the library path for it) */
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the plug-in '%.64s' is not a path (plugin_resolve() makes one)", path);
	/* one open file, checked and then loaded: what is loaded is what was checked, even if
	 * the path is replaced in between */
	int fd;
	int rc = open_checked(path, &fd, bad, sizeof(bad), err, errlen);
	if (rc)
		return rc;
	if (bad[0])
		rc = maglev_errf(err, errlen, MAGLEV_EINVAL,
				 "the plug-in %s imports what the real-time cycle forbids (allocation, "
				 "locks, blocking or I/O): %s", path, bad);
	void *h = NULL;
	if (!rc) {
		char fd_path[64];
		snprintf(fd_path, sizeof(fd_path), "/proc/self/fd/%d", fd);
		if (!(h = dlopen(fd_path, RTLD_NOW | RTLD_LOCAL)))
			rc = maglev_errf(err, errlen, MAGLEV_EINVAL, "cannot load the plug-in %s: %s",
					 path, dlerror());
	}
	close(fd);
	if (rc)
		return rc;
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
