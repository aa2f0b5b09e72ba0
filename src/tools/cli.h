/* cli.h - what the package's command-line programs (src/tools/, bench/) share, so that they
 * follow the conventions users expect: getopt_long with the positional arguments kept in
 * their order, --help (the usage on standard output, exit 0), --version ("PROG (maglev_bench)
 * VERSION", exit 0), a bad option (the usage on standard error, exit 2), decimal numbers and
 * whole counts from the command line, an output directory made with its parents, and the
 * arguments roslaunch appends (__name:=x, __log:=y, remappings) skipped.
 *
 * Static inline functions in a header: a program needs no other source file to use them.
 * Start-up only (they print, and exit on a usage error). The includer defines
 * _POSIX_C_SOURCE or _GNU_SOURCE first (mkdir, stat).
 */
#ifndef MAGLEV_TOOLS_CLI_H
#define MAGLEV_TOOLS_CLI_H

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#ifndef MAGLEV_VERSION
#error "MAGLEV_VERSION (package.xml's version) is set by CMakeLists.txt for every target"
#endif

/* What cli_next() returns besides an option's val: a positional argument (in optarg). */
#define CLI_ARG 1
/* The val of --version; a program's own long options without a short letter start at
 * CLI_OPT. */
#define CLI_VERSION 0x100
#define CLI_OPT 0x101
/* The two entries every program's option table ends with (before its {0}). */
#define CLI_STD_OPTIONS {"help", no_argument, NULL, 'h'}, {"version", no_argument, NULL, CLI_VERSION}

struct cli {
	const char *prog;             /* the program's name: --version and messages */
	void (*usage)(FILE *f);       /* the whole usage text: synopsis, arguments, options */
	const struct option *options; /* getopt_long's table, with CLI_STD_OPTIONS, then {0} */
	bool skip_ros_args;           /* skip arguments containing ":=" (roslaunch's) */
	bool rest;                    /* after "--": positional arguments only */
};

/* A decimal number, the whole text: a sign, digits, one point, an exponent; no hex, inf or
 * nan (what strtod would also take). */
static inline bool cli_is_decimal(const char *s)
{
	const char *p = s;
	bool digits = false;

	if (*p == '+' || *p == '-')
		p++;
	for (; *p >= '0' && *p <= '9'; p++)
		digits = true;
	if (*p == '.')
		for (p++; *p >= '0' && *p <= '9'; p++)
			digits = true;
	if (digits && (*p == 'e' || *p == 'E')) {
		p++;
		if (*p == '+' || *p == '-')
			p++;
		if (!(*p >= '0' && *p <= '9'))
			return false;
		while (*p >= '0' && *p <= '9')
			p++;
	}
	return digits && *p == '\0';
}

/* A command-line number: decimal only (cli_is_decimal), finite; else exits 2 naming the
 * option (bench_number() of bench_common.c is this). */
static inline double cli_number(const char *option, const char *text)
{
	double v = cli_is_decimal(text) ? strtod(text, NULL) : NAN;

	if (!isfinite(v)) {
		fprintf(stderr, "%s: '%.40s' is not a finite decimal number\n", option, text);
		exit(2);
	}
	return v;
}

/* A command-line count: a whole decimal number (1e5 is one) from min to max; else exits 2
 * naming the option. */
static inline long cli_count(const char *option, const char *text, long min, long max)
{
	double v = cli_is_decimal(text) ? strtod(text, NULL) : NAN;

	if (!(v == floor(v) && v >= (double)min && v <= (double)max)) {
		fprintf(stderr, "%s: '%.40s' is not a whole number from %ld to %ld\n", option, text,
			min, max);
		exit(2);
	}
	return (long)v;
}

/* A usage error the option table cannot see (a bad value of a named choice, an argument too
 * many): "PROG: WHY", the usage on standard error, exit 2. */
static inline void cli_usage_error(const struct cli *c, const char *fmt, ...)
	__attribute__((format(printf, 2, 3), noreturn));
static inline void cli_usage_error(const struct cli *c, const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "%s: ", c->prog);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputs("\n\n", stderr);
	c->usage(stderr);
	exit(2);
}

/* The next option or positional argument of argv (start with optind 1, as getopt_long does).
 * Returns an option's val (its argument in optarg), CLI_ARG with a positional argument in
 * optarg, in the order given, or -1 when all are taken. A negative number ("-20", "-0.5")
 * is a positional argument, not an option; after "--" every argument is one. --help prints
 * the usage to standard output and exits 0, --version "PROG (maglev_bench) VERSION" and
 * exits 0; an unknown option, a missing or unwanted argument (getopt_long names it) prints
 * the usage to standard error and exits 2. With skip_ros_args, an argument containing ":="
 * where an option or positional argument would be is skipped (an option's value is not). */
static inline int cli_next(struct cli *c, int argc, char **argv)
{
	for (;;) {
		if (optind >= argc)
			return -1;
		char *a = argv[optind];
		if (c->skip_ros_args && strstr(a, ":=")) {
			optind++;
			continue;
		}
		if (!c->rest && strcmp(a, "--") == 0) {
			c->rest = true;
			optind++;
			continue;
		}
		if (c->rest || (a[0] == '-' && cli_is_decimal(a))) {
			optind++;
			optarg = a;
			return CLI_ARG;
		}
		/* "-": positional arguments in order, as CLI_ARG (1) */
		const int o = getopt_long(argc, argv, "-h", c->options, NULL);
		switch (o) {
		case 'h':
			c->usage(stdout);
			exit(0);
		case CLI_VERSION:
			printf("%s (maglev_bench) %s\n", c->prog, MAGLEV_VERSION);
			exit(0);
		case '?':
		case ':':
			fputc('\n', stderr);
			c->usage(stderr);
			exit(2);
		default:
			return o;
		}
	}
}

/* Make dir and every missing parent (as mkdir -p, mode 0777 less the umask). 0, or -1 with
 * errno set and the path that could not be made in failed. */
static inline int cli_mkdir_p(const char *dir, char *failed, size_t failed_len)
{
	char p[4096];
	struct stat st;
	const size_t n = strlen(dir);

	snprintf(failed, failed_len, "%s", dir);
	if (n == 0) {
		errno = ENOENT;
		return -1;
	}
	if (n >= sizeof(p)) {
		errno = ENAMETOOLONG;
		return -1;
	}
	memcpy(p, dir, n + 1);
	for (char *s = p + 1;; s++) {
		if (*s != '/' && *s != '\0')
			continue;
		const char end = *s;
		*s = '\0';
		if (stat(p, &st) != 0) {
			if (mkdir(p, 0777) != 0 &&
			    !(errno == EEXIST && stat(p, &st) == 0 && S_ISDIR(st.st_mode))) {
				snprintf(failed, failed_len, "%s", p);
				return -1;
			}
		} else if (!S_ISDIR(st.st_mode)) {
			errno = ENOTDIR;
			snprintf(failed, failed_len, "%s", p);
			return -1;
		}
		*s = end;
		if (end == '\0')
			return 0;
	}
}

/* An output directory the program writes into: made with its parents when missing; exits 1
 * saying which path could not be made and why. */
static inline void cli_output_dir(const struct cli *c, const char *option, const char *dir)
{
	char failed[4096];

	if (cli_mkdir_p(dir, failed, sizeof(failed)) == 0)
		return;
	const int e = errno;
	if (strcmp(failed, dir) == 0)
		fprintf(stderr, "%s: %s %s: cannot create the directory: %s\n", c->prog, option,
			dir, strerror(e));
	else
		fprintf(stderr, "%s: %s %s: cannot create the directory %s: %s\n", c->prog, option,
			dir, failed, strerror(e));
	exit(1);
}

#endif
