/* maglev_rec2csv.c - a recording of the full-rate recorder (recorder.h) as CSV.
 *
 *   maglev_rec2csv [--force] FILE.rec [OUT.csv]   (OUT.csv: - or absent for standard output)
 *
 * One row per cycle, named columns with their units (REP 103 axes: x y z in m, roll
 * pitch yaw in rad, of the platform in maglev_base). On standard error: the number of
 * samples, the cycles they cover, the gaps (cycles without a sample), and a torn last
 * sample (a recording cut short), if any. OUT.csv is never the recording itself, and an
 * existing one is replaced only with --force. Exit status 1 on a file that is not a
 * recording of this version or cannot be opened (named), 2 on a usage error.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "maglev/controller.h"
#include "maglev/rec_ring.h"
#include "maglev/recorder.h"
#include "cli.h"

static const char *const axes[AX_COUNT] = {"x_m", "y_m", "z_m", "roll_rad", "pitch_rad",
					    "yaw_rad"};

static const char *g_in = "";

static void die(const char *what)
{
	fprintf(stderr, "maglev_rec2csv: %s: %s\n", g_in, what);
	exit(1);
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_rec2csv [--force] FILE.rec [OUT.csv]\n"
		"\n"
		"A recording of the full-rate recorder as CSV: one row per cycle, named columns with\n"
		"their units. On standard error: the samples, the cycles they cover, the gaps, and a\n"
		"torn last sample, if any.\n"
		"\n"
		"  FILE.rec     the recording\n"
		"  OUT.csv      the CSV; - or absent: standard output (default: standard output).\n"
		"               Never the recording itself (by inode)\n"
		"  --force      replace an existing OUT.csv (default: refuse it)\n"
		"  -h, --help   print this text and exit\n"
		"  --version    print the version and exit\n"
		"\n"
		"Exit status: 0 converted; 1 FILE.rec is not a recording of this version or cannot\n"
		"be opened, or OUT.csv cannot be written; 2 a usage error, or OUT.csv exists or is\n"
		"the recording.\n");
}

static void put6(FILE *o, const double *v)
{
	for (int a = 0; a < AX_COUNT; a++)
		fprintf(o, ",%.9g", v[a]);
}

int main(int argc, char **argv)
{
	enum { OPT_FORCE = CLI_OPT };
	static const struct option options[] = {
		{"force", no_argument, NULL, OPT_FORCE},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_rec2csv", .usage = usage, .options = options};
	bool force = false;
	const char *args[2] = {NULL, NULL};
	int n_args = 0;

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		if (o == OPT_FORCE)
			force = true;
		else if (n_args < 2)
			args[n_args++] = optarg;
		else
			cli_usage_error(&cli, "too many arguments ('%s')", optarg);
	}
	if (n_args < 1)
		cli_usage_error(&cli, "no recording given");
	g_in = args[0];
	const char *out_path = args[1] && strcmp(args[1], "-") ? args[1] : NULL;
	FILE *in = fopen(g_in, "rb");
	if (!in) {
		fprintf(stderr, "maglev_rec2csv: cannot open %s: %s\n", g_in, strerror(errno));
		return 1;
	}
	struct stat st_in, st_out;
	if (fstat(fileno(in), &st_in) != 0 || !S_ISREG(st_in.st_mode))
		die("not a plain file");
	struct recorder_header h;
	if (fread(&h, sizeof(h), 1, in) != 1)
		die("too short for a recording's header");
	if (memcmp(h.magic, REC_MAGIC, sizeof(h.magic)) != 0)
		die("not a maglev_bench recording (no MGLVREC magic)");
	if (h.version != REC_VERSION || h.header_bytes != sizeof(h) ||
	    h.sample_bytes != sizeof(struct rec_sample) || h.max_coils != MAGLEV_MAX_COILS ||
	    h.max_sensors != MAGLEV_MAX_SENSORS) {
		char why[160];
		snprintf(why, sizeof(why),
			 "a recording of another version or build (this tool reads version %d, "
			 "the file is %u; header %u and sample %u bytes, here %zu and %zu)",
			 REC_VERSION, h.version, h.header_bytes, h.sample_bytes, sizeof(h),
			 sizeof(struct rec_sample));
		die(why);
	}
	if (h.n_coils > MAGLEV_MAX_COILS || h.n_sensors > MAGLEV_MAX_SENSORS)
		die("the header's coil or sensor count is out of range");
	for (uint32_t j = 0; j < h.n_coils; j++)
		h.coil_names[j][REC_NAME_LEN - 1] = '\0';
	for (uint32_t k = 0; k < h.n_sensors; k++)
		h.sensor_names[k][REC_NAME_LEN - 1] = '\0';
	FILE *o = stdout;
	if (!out_path && fstat(STDOUT_FILENO, &st_out) == 0 && st_out.st_dev == st_in.st_dev &&
	    st_out.st_ino == st_in.st_ino) {
		fprintf(stderr, "maglev_rec2csv: standard output is the recording itself\n");
		return 2;
	}
	if (out_path) {
		/* never the recording itself (by inode: a link or another spelling of it) */
		if (stat(out_path, &st_out) == 0) {
			if (st_out.st_dev == st_in.st_dev && st_out.st_ino == st_in.st_ino) {
				fprintf(stderr, "maglev_rec2csv: %s is the recording itself: give another "
						"output file\n", out_path);
				return 2;
			}
			if (!force) {
				fprintf(stderr, "maglev_rec2csv: %s exists: --force replaces it\n",
					out_path);
				return 2;
			}
		}
		int fd = open(out_path, O_WRONLY | O_CREAT | O_TRUNC | (force ? 0 : O_EXCL), 0644);
		o = fd >= 0 ? fdopen(fd, "w") : NULL;
		if (!o) {
			fprintf(stderr, "maglev_rec2csv: cannot create %s: %s\n", out_path,
				strerror(errno));
			return 1;
		}
	}

	fprintf(o, "cycle,t_s,mode,faults,hw_faults,saturated,estimate_valid,estimate_degraded,"
		   "enabled,gaps_stale,gap_valid_mask,estimate_used_mask,wake_latency_s,prev_cycle_time_s,"
		   "overruns");
	for (uint32_t k = 0; k < h.n_sensors; k++)
		fprintf(o, ",%s_m", h.sensor_names[k]); /* gap_sensor_<n>_m (rig.c) */
	const char *const groups[] = {"pose", "vel", "ref", "goal", "truth"};
	for (int g = 0; g < 5; g++)
		for (int a = 0; a < AX_COUNT; a++) {
			if (g == 1) /* velocities: m/s, rad/s */
				fprintf(o, ",vel_%.*s_s", (int)strlen(axes[a]), axes[a]);
			else
				fprintf(o, ",%s_%s", groups[g], axes[a]);
		}
	for (uint32_t j = 0; j < h.n_coils; j++)
		fprintf(o, ",current_%s_a", h.coil_names[j]);
	for (uint32_t j = 0; j < h.n_coils; j++)
		fprintf(o, ",measured_%s_a", h.coil_names[j]);
	for (uint32_t j = 0; j < h.n_coils; j++)
		fprintf(o, ",temperature_%s_c", h.coil_names[j]);
	for (uint32_t j = 0; j < h.n_coils; j++)
		fprintf(o, ",truth_temperature_%s_c", h.coil_names[j]);
	fputc('\n', o);

	struct rec_sample s;
	uint64_t n = 0, first = 0, last = 0, gaps = 0;
	while (fread(&s, sizeof(s), 1, in) == 1) {
		if (n == 0)
			first = s.cycle;
		else if (s.cycle != last + 1)
			gaps += s.cycle > last ? s.cycle - last - 1 : 1;
		last = s.cycle;
		n++;
		fprintf(o, "%llu,%.9g,%s,%u,%u,%d,%d,%d,%d,%d,%u,%u,%.9g,%.9g,%llu",
			(unsigned long long)s.cycle, s.t_s, ctl_mode_name(s.mode), s.faults,
			s.hw_faults, !!(s.flags & REC_SATURATED), !!(s.flags & REC_EST_VALID),
			!!(s.flags & REC_EST_DEGRADED), !!(s.flags & REC_ENABLED),
			!!(s.flags & REC_GAPS_STALE), s.gap_valid_mask,
			s.est_used_mask, s.wake_latency_s, s.prev_cycle_time_s,
			(unsigned long long)s.overruns);
		for (uint32_t k = 0; k < h.n_sensors; k++)
			fprintf(o, ",%.9g", s.gap_m[k]);
		put6(o, s.pose);
		put6(o, s.vel);
		put6(o, s.ref);
		put6(o, s.goal);
		put6(o, s.truth_pose);
		for (uint32_t j = 0; j < h.n_coils; j++)
			fprintf(o, ",%.9g", s.current_a[j]);
		for (uint32_t j = 0; j < h.n_coils; j++)
			fprintf(o, ",%.9g", s.current_meas_a[j]);
		for (uint32_t j = 0; j < h.n_coils; j++)
			fprintf(o, ",%.9g", s.coil_temp_c[j]);
		for (uint32_t j = 0; j < h.n_coils; j++)
			fprintf(o, ",%.9g", s.coil_temp_truth_c[j]);
		fputc('\n', o);
	}
	/* what is left after the last whole sample: a recording cut short */
	const long tail = (long)((st_in.st_size - (off_t)sizeof(h)) % (off_t)sizeof(s));
	if ((o != stdout && fclose(o) != 0) || (o == stdout && (fflush(o) != 0 || ferror(o)))) {
		fprintf(stderr, "maglev_rec2csv: cannot write %s: %s\n",
			out_path ? out_path : "standard output", strerror(errno));
		return 1;
	}
	fprintf(stderr,
		"maglev_rec2csv: %llu samples at %.0f Hz, cycles %llu .. %llu, %llu cycles "
		"without a sample\n",
		(unsigned long long)n, h.rate_hz, (unsigned long long)first,
		(unsigned long long)last, (unsigned long long)gaps);
	if (tail > 0)
		fprintf(stderr, "maglev_rec2csv: %s: the last sample is truncated (%ld of %zu "
				"bytes): left out\n", g_in, tail, sizeof(s));
	return 0;
}
