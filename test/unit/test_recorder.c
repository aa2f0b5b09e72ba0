/* The full-rate recorder: ring semantics, the file, the loop recording every cycle, the
 * record directory's confinement, the size limit and a full disk. */
#define _GNU_SOURCE
#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "maglev/loop.h"
#include "maglev/model.h"
#include "maglev/rec_ring.h"
#include "maglev/recorder.h"
#include "testlib.h"

static struct rig rig;
static struct bench tb; /* the_loop_records_every_cycle's */

static int remove_entry(const char *path, const struct stat *sb, int flag, struct FTW *ftw)
{
	(void)sb;
	(void)flag;
	(void)ftw;
	return remove(path);
}

static char rec_dir_name[64];

static void remove_rec_dir(void)
{
	nftw(rec_dir_name, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* The test's record directory, new for each test process (mkdtemp) and removed with all
 * it holds when the process exits: a name made of the pid alone met directories left by
 * earlier runs once pids wrapped (32768 on these machines), with their subdirectories. */
static const char *rec_dir(void)
{
	if (!rec_dir_name[0]) {
		snprintf(rec_dir_name, sizeof(rec_dir_name), "/tmp/maglev_test_rec_XXXXXX");
		if (!mkdtemp(rec_dir_name)) {
			perror("mkdtemp");
			abort();
		}
		atexit(remove_rec_dir);
	}
	return rec_dir_name;
}

static void tmp_path(char *buf, size_t n, const char *what)
{
	snprintf(buf, n, "%s/%s.rec", rec_dir(), what);
}

static int link_file(const char *from, const char *to)
{
	return link(from, to);
}

static const char *leaf_of(const char *path)
{
	return strrchr(path, '/') + 1;
}

#define BIG (1ull << 40) /* no size limit to speak of */

/* A file's header and samples; the sample count in *n. */
static struct rec_sample *read_file(const char *path, struct recorder_header *h, size_t *n)
{
	FILE *f = fopen(path, "rb");
	CHECK(f != NULL);
	if (!f)
		return NULL;
	CHECK(fread(h, sizeof(*h), 1, f) == 1);
	fseek(f, 0, SEEK_END);
	long bytes = ftell(f) - (long)sizeof(*h);
	fseek(f, (long)sizeof(*h), SEEK_SET);
	CHECK(bytes >= 0 && bytes % (long)sizeof(struct rec_sample) == 0);
	*n = (size_t)bytes / sizeof(struct rec_sample);
	struct rec_sample *s = calloc(*n + 1, sizeof(*s));
	CHECK(fread(s, sizeof(*s), *n, f) == *n);
	fclose(f);
	return s;
}

TEST(ring_is_fifo_counts_drops_and_pushes_only_when_enabled)
{
	static struct rec_sample slots[4];
	struct rec_ring r;
	struct rec_sample s = {0};
	const struct rec_sample *p;

	CHECK(rec_ring_init(&r, slots, 3) == MAGLEV_EINVAL); /* not a power of two */
	CHECK(rec_ring_init(&r, slots, 4) == 0);
	rec_ring_push(&r, &s); /* disabled: nothing */
	CHECK(rec_ring_peek(&r, &p) == 0);
	atomic_store(&r.enabled, true);
	for (int k = 0; k < 6; k++) {
		s.cycle = (uint64_t)k;
		rec_ring_push(&r, &s);
	}
	CHECK(atomic_load(&r.dropped) == 2); /* 4 slots: cycles 4 and 5 found it full */
	CHECK(rec_ring_peek(&r, &p) == 4);
	CHECK(p[0].cycle == 0 && p[3].cycle == 3);
	rec_ring_release(&r, 3);
	s.cycle = 6;
	rec_ring_push(&r, &s);
	s.cycle = 7;
	rec_ring_push(&r, &s);
	/* slots 3, then 0 .. 1 after the wrap: peek gives the contiguous run up to the end */
	CHECK(rec_ring_peek(&r, &p) == 1 && p[0].cycle == 3);
	rec_ring_release(&r, 1);
	CHECK(rec_ring_peek(&r, &p) == 2 && p[0].cycle == 6 && p[1].cycle == 7);
	rec_ring_release(&r, 2);
	CHECK(rec_ring_peek(&r, &p) == 0);
}

struct producer {
	struct rec_ring *ring;
	uint64_t n;
};

static void *produce(void *arg)
{
	struct producer *pr = arg;
	struct rec_sample s;
	const struct timespec nap = {0, 20000};

	memset(&s, 0, sizeof(s));
	for (uint64_t k = 0; k < pr->n; k++) {
		s.cycle = k;
		s.t_s = (double)k * 1e-4;
		s.pose[AX_Z] = (double)k;
		rec_ring_push(pr->ring, &s);
		if (k % 16 == 0)
			nanosleep(&nap, NULL); /* about 10 kHz in bursts */
	}
	return NULL;
}

/* A producer thread at loop-like rates while the writer drains: every sample in the file,
 * in order, none dropped. Also run under TSan. */
TEST(writer_thread_keeps_every_sample_of_a_producer_thread)
{
	struct recorder *rec;
	struct recorder_header h;
	struct recorder_stats st;
	char err[256], path[128];
	pthread_t t;

	test_load_rig(&rig);
	tmp_path(path, sizeof(path), "thread");
	/* a ring that holds all of it: no drop whatever the writer's scheduling (TSan, load) */
	CHECK(recorder_create(&rec, 32768, err, sizeof(err)) == 0);
	recorder_header_init(&h, &rig, 10000.0);
	CHECK(recorder_start(rec, rec_dir(), leaf_of(path), BIG, &h, err, sizeof(err)) == 0);
	CHECK(recorder_start(rec, rec_dir(), leaf_of(path), BIG, &h, err, sizeof(err)) == MAGLEV_EBUSY);
	struct producer pr = {recorder_ring(rec), 20000};
	CHECK(pthread_create(&t, NULL, produce, &pr) == 0);
	pthread_join(t, NULL);
	CHECK(recorder_stop(rec, &st) == 0);
	CHECK(!st.active);
	CHECK(st.dropped == 0 && st.write_errors == 0);
	CHECK(st.written == 20000 && st.first_cycle == 0 && st.last_cycle == 19999);
	struct recorder_header hf;
	size_t n = 0;
	struct rec_sample *s = read_file(path, &hf, &n);
	CHECK(n == 20000);
	CHECK(memcmp(hf.magic, REC_MAGIC, 8) == 0 && hf.n_coils == 14 && hf.n_sensors == 8);
	CHECK(strcmp(hf.coil_names[0], rig.coil[0].name) == 0);
	bool in_order = true;
	for (size_t k = 0; k < n && s; k++)
		in_order = in_order && s[k].cycle == k && s[k].pose[AX_Z] == (double)k;
	CHECK(in_order);
	free(s);
	/* pushes after the stop go nowhere */
	struct rec_sample late = {0};
	rec_ring_push(recorder_ring(rec), &late);
	recorder_get_stats(rec, &st);
	CHECK(st.written == 20000 && st.dropped == 0);
	recorder_destroy(rec);
	unlink(path);
}

TEST(start_refuses_a_path_it_cannot_create)
{
	struct recorder *rec;
	struct recorder_header h;
	char err[256];

	test_load_rig(&rig);
	CHECK(recorder_create(&rec, 16, err, sizeof(err)) == 0);
	recorder_header_init(&h, &rig, 2000.0);
	CHECK(recorder_start(rec, rec_dir(), "nonexistent-dir/x.rec", BIG, &h, err, sizeof(err)) ==
	      MAGLEV_EINVAL);
	CHECK(strstr(err, "nonexistent-dir is not a directory") != NULL);
	CHECK(!rec_ring_enabled(recorder_ring(rec)));
	/* never over an existing file */
	char path[128];
	tmp_path(path, sizeof(path), "exists");
	FILE *f = fopen(path, "w");
	CHECK(f != NULL);
	if (f) {
		fputs("keep me", f);
		fclose(f);
	}
	CHECK(recorder_start(rec, rec_dir(), leaf_of(path), BIG, &h, err, sizeof(err)) == MAGLEV_ESYS);
	CHECK(strstr(err, "File exists") != NULL);
	f = fopen(path, "r");
	char buf[16] = "";
	CHECK(f && fgets(buf, sizeof(buf), f) && strcmp(buf, "keep me") == 0);
	if (f)
		fclose(f);
	unlink(path);
	recorder_destroy(rec);
	CHECK(recorder_create(&rec, 1ull << 20, err, sizeof(err)) == MAGLEV_ERANGE);
}

/* The loop stepped by hand with a recorder: one sample per cycle, consecutive, with the
 * snapshot's values. */
TEST(the_loop_records_every_cycle)
{
	struct maglev_loop *lp;
	struct recorder *rec;
	struct recorder_header h;
	struct recorder_stats st;
	struct ctl_command cmd = {0};
	struct maglev_snapshot snap;
	char err[256], path[128];

	CHECK(recorder_create(&rec, 8192, err, sizeof(err)) == 0);
	CHECK(test_paper_bench(&tb, 0.0, 1.0, recorder_ring(rec), -1, err, sizeof(err)) == 0);
	lp = tb.loop;
	const double rate = 1.0 / loop_period_s(lp);
	for (int k = 0; k < 100; k++) /* not recording yet */
		loop_cycle(lp);
	tmp_path(path, sizeof(path), "loop");
	recorder_header_init(&h, &tb.cfg.rig, rate);
	CHECK(recorder_start(rec, rec_dir(), path, BIG, &h, err, sizeof(err)) == 0); /* absolute, inside */
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	const int cycles = 4000;
	for (int k = 0; k < cycles; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &snap));
	CHECK(recorder_stop(rec, &st) == 0);
	loop_cycle(lp); /* after the stop: not recorded */
	CHECK(st.written == (uint64_t)cycles && st.dropped == 0);
	CHECK(st.first_cycle == 100 && st.last_cycle == (uint64_t)(100 + cycles - 1));
	struct recorder_header hf;
	size_t n = 0;
	struct rec_sample *s = read_file(path, &hf, &n);
	CHECK(n == (size_t)cycles && s != NULL);
	if (s && n == (size_t)cycles) {
		bool consecutive = true;
		for (size_t k = 0; k < n; k++)
			consecutive = consecutive && s[k].cycle == 100 + k;
		CHECK(consecutive);
		const struct rec_sample *e = &s[n - 1];
		CHECK(e->cycle == snap.cycle && e->mode == snap.mode);
		CHECK(e->pose[AX_Z] == snap.pose[AX_Z] && e->current_a[3] == snap.current_a[3]);
		CHECK(e->truth_pose[AX_Z] == snap.truth_pose[AX_Z]);
		/* the windings' temperatures: the estimate and the simulated truth, each coil */
		for (int j = 0; j < snap.n_coils; j++)
			CHECK(e->coil_temp_c[j] == snap.coil_temp_c[j] &&
			      e->coil_temp_truth_c[j] == snap.coil_temp_truth_c[j] &&
			      isfinite(e->coil_temp_truth_c[j]));
		CHECK((e->flags & REC_EST_VALID) && (e->flags & REC_ENABLED));
		/* the first recorded cycle took the lift-off request; the last one holds */
		CHECK(s[0].mode == CTL_LIFTOFF);
		CHECK(e->mode == CTL_HOLD);
		CHECK(fabs(hf.rate_hz - rate) < 1e-9);
	}
	free(s);
	bench_close(&tb);
	recorder_destroy(rec);
	unlink(path);
}

/* What a client may name: only new plain files inside the record directory. Nothing is
 * created outside it, through a symlink, or over a file. */
TEST(names_outside_the_record_directory_are_refused)
{
	struct recorder *rec;
	struct recorder_header h;
	char err[256], p[256];
	struct stat sb;

	test_load_rig(&rig);
	CHECK(recorder_create(&rec, 16, err, sizeof(err)) == 0);
	recorder_header_init(&h, &rig, 2000.0);
	/* a first start creates the directory; a subdirectory and symlinks beside it */
	CHECK(recorder_start(rec, rec_dir(), "first.rec", BIG, &h, err, sizeof(err)) == 0);
	recorder_stop(rec, NULL);
	snprintf(p, sizeof(p), "%s/sub", rec_dir());
	CHECK(mkdir(p, 0755) == 0);
	snprintf(p, sizeof(p), "%s/to_etc", rec_dir());
	CHECK(symlink("/etc", p) == 0);
	snprintf(p, sizeof(p), "%s/link.rec", rec_dir());
	CHECK(symlink("/tmp/maglev_test_rec_target_never", p) == 0);
	static const char *const refused[] = {
		"/etc/maglev_test_never",      /* absolute, outside */
		"../maglev_test_never.rec",    /* up and out */
		"sub/../../maglev_test_never", /* the same, deeper */
		"to_etc/maglev_test_never",    /* through a symlinked directory */
		"link.rec",                    /* a symlink as the file: O_EXCL refuses it */
		"first.rec",                   /* an existing file */
		"",                            /* no name */
		"sub/",                        /* a directory */
		"./x.rec",                     /* '.' */
	};
	for (size_t k = 0; k < sizeof(refused) / sizeof(refused[0]); k++) {
		err[0] = '\0';
		int rc = recorder_start(rec, rec_dir(), refused[k], BIG, &h, err, sizeof(err));
		if (rc == 0) {
			fprintf(stderr, "'%s' was accepted\n", refused[k]);
			recorder_stop(rec, NULL);
		}
		CHECK(rc != 0 && err[0] != '\0');
		CHECK(!rec_ring_enabled(recorder_ring(rec)));
	}
	CHECK(stat("/etc/maglev_test_never", &sb) != 0);
	CHECK(stat("/tmp/maglev_test_never.rec", &sb) != 0);
	CHECK(stat("/tmp/maglev_test_rec_target_never", &sb) != 0);
	/* a subdirectory that is a real one is fine, and so is an absolute name inside */
	CHECK(recorder_start(rec, rec_dir(), "sub/ok.rec", BIG, &h, err, sizeof(err)) == 0);
	struct recorder_stats st;
	recorder_stop(rec, &st);
	snprintf(p, sizeof(p), "%s/sub/ok.rec", rec_dir());
	CHECK(strcmp(st.path, p) == 0);
	CHECK(recorder_start(rec, "relative/dir", "x.rec", BIG, &h, err, sizeof(err)) == MAGLEV_EINVAL);
	/* the directory itself: no '..' (a symlink in it would take the files elsewhere) */
	snprintf(p, sizeof(p), "%s/sub/..", rec_dir());
	CHECK(recorder_start(rec, p, "x.rec", BIG, &h, err, sizeof(err)) == MAGLEV_EINVAL);
	snprintf(p, sizeof(p), "/%s", rec_dir());
	CHECK(recorder_start(rec, p, "x.rec", BIG, &h, err, sizeof(err)) == MAGLEV_EINVAL);
	recorder_destroy(rec);
	unlink(p);
	snprintf(p, sizeof(p), "%s/first.rec", rec_dir());
	unlink(p);
	snprintf(p, sizeof(p), "%s/to_etc", rec_dir());
	unlink(p);
	snprintf(p, sizeof(p), "%s/link.rec", rec_dir());
	unlink(p);
	snprintf(p, sizeof(p), "%s/sub", rec_dir());
	rmdir(p);
}

static void push_n(struct recorder *rec, int n)
{
	struct rec_sample s = {0};
	for (int k = 0; k < n; k++) {
		s.cycle = (uint64_t)k;
		rec_ring_push(recorder_ring(rec), &s); /* (the ring holds them all: none dropped) */
	}
}

/* The size limit: the file stops at it, the rest is counted; and a disk that fills (here
 * a file-size limit, RLIMIT_FSIZE: write() then returns short, as on a full disk): the
 * file holds only whole samples, the count says how many, the rest are write errors. */
TEST(size_limit_and_full_disk_are_counted_truthfully)
{
	struct recorder *rec;
	struct recorder_header h;
	struct recorder_stats st;
	struct stat sb;
	char err[256], path[128];

	test_load_rig(&rig);
	CHECK(recorder_create(&rec, 1024, err, sizeof(err)) == 0);
	recorder_header_init(&h, &rig, 2000.0);
	tmp_path(path, sizeof(path), "limit");
	CHECK(recorder_start(rec, rec_dir(), "limit.rec", sizeof(h) + 100 * sizeof(struct rec_sample),
			&h, err, sizeof(err)) == 0);
	push_n(rec, 500);
	recorder_stop(rec, &st);
	CHECK(st.written == 100 && st.over_limit == 400 && st.write_errors == 0);
	CHECK(stat(path, &sb) == 0 && (uint64_t)sb.st_size == sizeof(h) + 100 * sizeof(struct rec_sample));
	unlink(path);

	/* a "disk" with room for the header and 37.5 samples */
	struct rlimit old, lim;
	getrlimit(RLIMIT_FSIZE, &old);
	signal(SIGXFSZ, SIG_IGN);
	lim = old;
	lim.rlim_cur = sizeof(h) + 75 * sizeof(struct rec_sample) / 2;
	tmp_path(path, sizeof(path), "full");
	CHECK(recorder_start(rec, rec_dir(), "full.rec", BIG, &h, err, sizeof(err)) == 0);
	CHECK(setrlimit(RLIMIT_FSIZE, &lim) == 0);
	push_n(rec, 300);
	int rc = recorder_stop(rec, &st);
	setrlimit(RLIMIT_FSIZE, &old);
	(void)rc;
	CHECK(stat(path, &sb) == 0);
	uint64_t in_file = ((uint64_t)sb.st_size - sizeof(h)) / sizeof(struct rec_sample);
	CHECK(((uint64_t)sb.st_size - sizeof(h)) % sizeof(struct rec_sample) == 0);
	CHECK(st.written == in_file);
	CHECK(in_file == 37);
	CHECK(st.write_errors == 300 - 37);
	fprintf(stderr, "full disk: %llu samples in the file, %llu write errors\n",
		(unsigned long long)st.written, (unsigned long long)st.write_errors);
	unlink(path);
	recorder_destroy(rec);
	rmdir(rec_dir());
}

/* maglev_rec2csv never loses a recording: not over itself (by another name too), not over
 * an existing file without --force; it names a file it cannot open and says when the last
 * sample is torn. */
static int run(const char *args)
{
	char cmd[1024];
	snprintf(cmd, sizeof(cmd), "%s/maglev_rec2csv >/dev/null %s 2>%s/err.txt", MAGLEV_BINARY_DIR,
		 args, rec_dir());
	int rc = system(cmd);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static bool err_has(const char *what)
{
	char p[128], buf[2048] = "";
	snprintf(p, sizeof(p), "%s/err.txt", rec_dir());
	FILE *f = fopen(p, "r");
	size_t n = f ? fread(buf, 1, sizeof(buf) - 1, f) : 0;
	buf[n] = '\0';
	if (f)
		fclose(f);
	if (!strstr(buf, what))
		fprintf(stderr, "expected '%s' in: %s\n", what, buf);
	return strstr(buf, what) != NULL;
}

TEST(rec2csv_refuses_what_would_lose_data)
{
	struct recorder *rec;
	struct recorder_header h;
	struct stat a, b;
	char err[256], path[128], args[600], csv[160], link[160];

	test_load_rig(&rig);
	CHECK(recorder_create(&rec, 64, err, sizeof(err)) == 0);
	recorder_header_init(&h, &rig, 2000.0);
	CHECK(recorder_start(rec, rec_dir(), "conv.rec", BIG, &h, err, sizeof(err)) == 0);
	push_n(rec, 20);
	recorder_stop(rec, NULL);
	recorder_destroy(rec);
	tmp_path(path, sizeof(path), "conv");
	snprintf(csv, sizeof(csv), "%s/conv.csv", rec_dir());
	snprintf(link, sizeof(link), "%s/conv_link.rec", rec_dir());
	CHECK(link_file(path, link) == 0);
	CHECK(stat(path, &a) == 0);
	/* the recording as its own output, by its name and by a hard link: refused, intact */
	snprintf(args, sizeof(args), "%s %s", path, path);
	CHECK(run(args) == 2 && err_has("is the recording itself"));
	snprintf(args, sizeof(args), "--force %s %s", path, link);
	CHECK(run(args) == 2 && err_has("is the recording itself"));
	CHECK(stat(path, &b) == 0 && b.st_size == a.st_size);
	/* a CSV, then the same again: refused without --force, replaced with it */
	snprintf(args, sizeof(args), "%s %s", path, csv);
	CHECK(run(args) == 0 && err_has("20 samples"));
	CHECK(run(args) == 2 && err_has("exists: --force replaces it"));
	snprintf(args, sizeof(args), "--force %s %s", path, csv);
	CHECK(run(args) == 0);
	/* a file it cannot open is named */
	snprintf(args, sizeof(args), "%s/none.rec %s/none.csv", rec_dir(), rec_dir());
	CHECK(run(args) == 1 && err_has("cannot open") && err_has("none.rec"));
	/* standard output onto the recording, or onto a full device: refused, or an error */
	snprintf(args, sizeof(args), "%s - 1<>%s", path, path);
	CHECK(run(args) == 2 && err_has("standard output is the recording itself"));
	CHECK(stat(path, &b) == 0 && b.st_size == a.st_size);
	snprintf(args, sizeof(args), "%s - >/dev/full", path);
	CHECK(run(args) == 1 && err_has("cannot write standard output"));
	/* a torn last sample: said, and left out */
	CHECK(truncate(path, a.st_size - 100) == 0);
	snprintf(args, sizeof(args), "--force %s %s", path, csv);
	CHECK(run(args) == 0 && err_has("19 samples") && err_has("the last sample is truncated"));
	unlink(path);
	unlink(link);
	unlink(csv);
	snprintf(path, sizeof(path), "%s/err.txt", rec_dir());
	unlink(path);
	rmdir(rec_dir());
}

static const struct test_case cases[] = {
	{"ring_is_fifo_counts_drops_and_pushes_only_when_enabled",
	 test_ring_is_fifo_counts_drops_and_pushes_only_when_enabled},
	{"writer_thread_keeps_every_sample_of_a_producer_thread",
	 test_writer_thread_keeps_every_sample_of_a_producer_thread},
	{"start_refuses_a_path_it_cannot_create", test_start_refuses_a_path_it_cannot_create},
	{"the_loop_records_every_cycle", test_the_loop_records_every_cycle},
	{"names_outside_the_record_directory_are_refused",
	 test_names_outside_the_record_directory_are_refused},
	{"size_limit_and_full_disk_are_counted_truthfully",
	 test_size_limit_and_full_disk_are_counted_truthfully},
	{"rec2csv_refuses_what_would_lose_data", test_rec2csv_refuses_what_would_lose_data},
};
TEST_MAIN(cases)
