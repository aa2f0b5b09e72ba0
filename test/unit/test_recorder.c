/* The full-rate recorder: ring semantics, the file, and the loop recording every cycle. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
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
static struct lin_model lin;
static struct hw_sim sim;

static void tmp_path(char *buf, size_t n, const char *what)
{
	snprintf(buf, n, "/tmp/maglev_test_rec_%d_%s.rec", (int)getpid(), what);
}

/* A file's header and samples; the sample count in *n. */
static struct rec_sample *read_file(const char *path, struct rec_header *h, size_t *n)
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
	struct rec_header h;
	struct rec_stats st;
	char err[256], path[128];
	pthread_t t;

	test_load_rig(&rig);
	tmp_path(path, sizeof(path), "thread");
	/* a ring that holds all of it: no drop whatever the writer's scheduling (TSan, load) */
	CHECK(rec_create(&rec, 32768, err, sizeof(err)) == 0);
	rec_header_init(&h, &rig, 10000.0);
	CHECK(rec_start(rec, path, &h, err, sizeof(err)) == 0);
	CHECK(rec_start(rec, path, &h, err, sizeof(err)) == MAGLEV_EBUSY);
	struct producer pr = {rec_ring_of(rec), 20000};
	CHECK(pthread_create(&t, NULL, produce, &pr) == 0);
	pthread_join(t, NULL);
	CHECK(rec_stop(rec, &st) == 0);
	CHECK(!st.active);
	CHECK(st.dropped == 0 && st.write_errors == 0);
	CHECK(st.written == 20000 && st.first_cycle == 0 && st.last_cycle == 19999);
	struct rec_header hf;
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
	rec_ring_push(rec_ring_of(rec), &late);
	rec_get_stats(rec, &st);
	CHECK(st.written == 20000 && st.dropped == 0);
	rec_destroy(rec);
	unlink(path);
}

TEST(start_refuses_a_path_it_cannot_create)
{
	struct recorder *rec;
	struct rec_header h;
	char err[256];

	test_load_rig(&rig);
	CHECK(rec_create(&rec, 16, err, sizeof(err)) == 0);
	rec_header_init(&h, &rig, 2000.0);
	CHECK(rec_start(rec, "/nonexistent-dir/x.rec", &h, err, sizeof(err)) == MAGLEV_ESYS);
	CHECK(strstr(err, "cannot create /nonexistent-dir/x.rec") != NULL);
	CHECK(!rec_ring_enabled(rec_ring_of(rec)));
	/* never over an existing file */
	char path[128];
	tmp_path(path, sizeof(path), "exists");
	FILE *f = fopen(path, "w");
	CHECK(f != NULL);
	if (f) {
		fputs("keep me", f);
		fclose(f);
	}
	CHECK(rec_start(rec, path, &h, err, sizeof(err)) == MAGLEV_ESYS);
	CHECK(strstr(err, "File exists") != NULL);
	f = fopen(path, "r");
	char buf[16] = "";
	CHECK(f && fgets(buf, sizeof(buf), f) && strcmp(buf, "keep me") == 0);
	if (f)
		fclose(f);
	unlink(path);
	rec_destroy(rec);
	CHECK(rec_create(&rec, 1ull << 20, err, sizeof(err)) == MAGLEV_ERANGE);
}

/* The loop stepped by hand with a recorder: one sample per cycle, consecutive, with the
 * snapshot's values. */
TEST(the_loop_records_every_cycle)
{
	struct maglev_loop *lp;
	struct recorder *rec;
	struct rec_header h;
	struct rec_stats st;
	struct ctl_command cmd = {0};
	struct maglev_snapshot snap;
	char err[256], path[128];

	CHECK(rec_create(&rec, 8192, err, sizeof(err)) == 0);
	CHECK(test_paper_loop(&rig, &lin, &sim, 0.0, 1.0, 1, rec_ring_of(rec), -1, &lp, err,
			      sizeof(err)) == 0);
	const double rate = 1.0 / loop_period_s(lp);
	for (int k = 0; k < 100; k++) /* not recording yet */
		loop_cycle(lp);
	tmp_path(path, sizeof(path), "loop");
	rec_header_init(&h, &rig, rate);
	CHECK(rec_start(rec, path, &h, err, sizeof(err)) == 0);
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	loop_post(lp, &cmd);
	const int cycles = 4000;
	for (int k = 0; k < cycles; k++)
		loop_cycle(lp);
	CHECK(loop_snapshot(lp, &snap));
	CHECK(rec_stop(rec, &st) == 0);
	loop_cycle(lp); /* after the stop: not recorded */
	CHECK(st.written == (uint64_t)cycles && st.dropped == 0);
	CHECK(st.first_cycle == 100 && st.last_cycle == (uint64_t)(100 + cycles - 1));
	struct rec_header hf;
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
		CHECK((e->flags & REC_EST_VALID) && (e->flags & REC_ENABLED));
		/* the first recorded cycle took the lift-off request; the last one holds */
		CHECK(s[0].mode == CTL_LIFTOFF);
		CHECK(e->mode == CTL_HOLD);
		CHECK(fabs(hf.rate_hz - rate) < 1e-9);
	}
	free(s);
	loop_destroy(lp);
	rec_destroy(rec);
	hw_close(&sim.hw);
	unlink(path);
}

static const struct test_case cases[] = {
	{"ring_is_fifo_counts_drops_and_pushes_only_when_enabled",
	 test_ring_is_fifo_counts_drops_and_pushes_only_when_enabled},
	{"writer_thread_keeps_every_sample_of_a_producer_thread",
	 test_writer_thread_keeps_every_sample_of_a_producer_thread},
	{"start_refuses_a_path_it_cannot_create", test_start_refuses_a_path_it_cannot_create},
	{"the_loop_records_every_cycle", test_the_loop_records_every_cycle},
};
TEST_MAIN(cases)
