/* ctl_runner.c - a plug-in in a thread of its own, with a deadline (see ctl_runner.h).
 *
 * One request at a time, by two sequence numbers: the cycle writes the request (kind,
 * inputs) only while the worker is idle (done == req), then advances req (release) and
 * wakes it; the worker writes the output, then advances done (release) and wakes the
 * cycle. So each side reads what the other wrote only after the acquire that published
 * it, and never while the other writes it. */
#define _GNU_SOURCE /* pthread_setname_np */
#include "maglev/ctl_runner.h"

#include <errno.h>
#include <math.h>
#include <linux/futex.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

/* what a request asks, in this order: stop (a stop that waited for a busy worker), start,
 * step; or quit */
enum { REQ_STOP = 1, REQ_START = 2, REQ_STEP = 4, REQ_QUIT = 8 };

struct ctl_runner {
	const struct ctl_plugin_ops *ops;
	void *state;
	pthread_t thread;
	_Atomic uint32_t req, done;  /* sequence numbers; idle when equal */
	int kind;                    /* of the request req (written while idle) */
	struct ctl_plugin_inputs in;
	struct ctl_plugin_output out;
	int rc;
	/* the cycle's side only */
	atomic_bool stuck;           /* given up on (ctl_runner_abandon); read by others */
	bool stop_pending;           /* a stop() asked while it was busy: with the next request */
};

static void futex_wait(_Atomic uint32_t *addr, uint32_t val, const struct timespec *rel)
{
	syscall(SYS_futex, (uint32_t *)addr, FUTEX_WAIT_PRIVATE, val, rel, NULL, 0);
}

static void futex_wake(_Atomic uint32_t *addr)
{
	syscall(SYS_futex, (uint32_t *)addr, FUTEX_WAKE_PRIVATE, 1, NULL, NULL, 0);
}

static void *worker(void *arg)
{
	struct ctl_runner *r = arg;
	/* req's value at creation, not when this thread first runs: a request posted before
	 * then (a plug-in selected at once after it was added while the loop ran, on a slow
	 * machine) would otherwise be taken as seen, never answered, and the plug-in given up
	 * as late without one call */
	uint32_t seen = 0;

	for (;;) {
		uint32_t now;
		while ((now = atomic_load_explicit(&r->req, memory_order_acquire)) == seen)
			futex_wait(&r->req, seen, NULL);
		seen = now;
		const int kind = r->kind;
		if (kind & REQ_STOP)
			r->ops->stop(r->state);
		if (kind & REQ_QUIT)
			break;
		if (kind & REQ_START)
			r->ops->start(r->state, &r->in);
		if (kind & REQ_STEP) {
			memset(&r->out, 0, sizeof(r->out));
			r->rc = r->ops->step(r->state, &r->in, &r->out);
		}
		atomic_store_explicit(&r->done, seen, memory_order_release);
		futex_wake(&r->done);
	}
	atomic_store_explicit(&r->done, seen, memory_order_release);
	return NULL;
}

int ctl_runner_create(struct ctl_runner **out, const struct ctl_plugin_ops *ops, void *state,
		      int rt_priority, char *err, size_t errlen)
{
	struct ctl_runner *r = calloc(1, sizeof(*r));
	pthread_attr_t attr;
	int rc = -1;

	*out = NULL;
	if (!r)
		return maglev_errf(err, errlen, MAGLEV_ESYS, "plug-in runner: no memory");
	r->ops = ops;
	r->state = state;
	atomic_init(&r->stuck, false);
	if (rt_priority > 0) {
		struct sched_param sp = {.sched_priority = rt_priority};
		pthread_attr_init(&attr);
		pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
		pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
		pthread_attr_setschedparam(&attr, &sp);
		rc = pthread_create(&r->thread, &attr, worker, r);
		pthread_attr_destroy(&attr);
	}
	if (rc != 0) /* (no real-time scheduling granted: the normal one) */
		rc = pthread_create(&r->thread, NULL, worker, r);
	if (rc != 0) {
		free(r);
		return maglev_errf(err, errlen, MAGLEV_ESYS, "plug-in runner: no thread");
	}
	pthread_setname_np(r->thread, "maglev_plugin");
	*out = r;
	return 0;
}

static bool idle(struct ctl_runner *r)
{
	return atomic_load_explicit(&r->done, memory_order_acquire) ==
	       atomic_load_explicit(&r->req, memory_order_relaxed);
}

static uint32_t post(struct ctl_runner *r, int kind)
{
	r->kind = kind;
	const uint32_t seq = atomic_load_explicit(&r->req, memory_order_relaxed) + 1;
	atomic_store_explicit(&r->req, seq, memory_order_release);
	futex_wake(&r->req);
	return seq;
}

int ctl_runner_step(struct ctl_runner *r, bool start, const struct ctl_plugin_inputs *in,
		    struct ctl_plugin_output *out, int *rc, double deadline_s, int64_t *took_ns)
{
	struct timespec t0, t;

	if (atomic_load_explicit(&r->stuck, memory_order_relaxed) || !idle(r))
		return CTL_RUNNER_BUSY; /* still inside an earlier call: nothing posted */
	r->in = *in;
	const int kind = (r->stop_pending ? REQ_STOP : 0) | (start ? REQ_START : 0) | REQ_STEP;
	r->stop_pending = false;
	const uint32_t seq = post(r, kind);
	clock_gettime(CLOCK_MONOTONIC, &t0);
	for (;;) {
		const uint32_t d = atomic_load_explicit(&r->done, memory_order_acquire);
		if (d == seq) {
			*out = r->out;
			*rc = r->rc;
			clock_gettime(CLOCK_MONOTONIC, &t);
			*took_ns = (int64_t)(t.tv_sec - t0.tv_sec) * 1000000000LL +
				   (t.tv_nsec - t0.tv_nsec);
			return CTL_RUNNER_DONE;
		}
		clock_gettime(CLOCK_MONOTONIC, &t);
		const double left = deadline_s - ((double)(t.tv_sec - t0.tv_sec) +
						  1e-9 * (double)(t.tv_nsec - t0.tv_nsec));
		if (left <= 0.0) {
			*took_ns = (int64_t)llround(deadline_s * 1e9);
			return CTL_RUNNER_LATE;
		}
		const struct timespec rel = {(time_t)left, (long)((left - (double)(time_t)left) * 1e9)};
		futex_wait(&r->done, d, &rel);
	}
}

void ctl_runner_stop(struct ctl_runner *r)
{
	if (atomic_load_explicit(&r->stuck, memory_order_relaxed))
		return;
	if (idle(r))
		post(r, REQ_STOP);
	else /* inside a call: the stop goes with the next request, before it */
		r->stop_pending = true;
}

void ctl_runner_abandon(struct ctl_runner *r)
{
	if (atomic_load_explicit(&r->stuck, memory_order_relaxed))
		return;
	atomic_store_explicit(&r->stuck, true, memory_order_relaxed);
	/* whatever it does from now on, it does at the lowest priority there is */
	struct sched_param sp = {.sched_priority = 0};
	pthread_setschedparam(r->thread, SCHED_IDLE, &sp);
}

bool ctl_runner_abandoned(const struct ctl_runner *r)
{
	return atomic_load_explicit(&((struct ctl_runner *)r)->stuck, memory_order_relaxed);
}

void ctl_runner_demote(struct ctl_runner *r)
{
	struct sched_param sp = {.sched_priority = 0};
	pthread_setschedparam(r->thread, SCHED_OTHER, &sp);
}

bool ctl_runner_destroy(struct ctl_runner *r)
{
	if (!r)
		return false;
	/* a last chance: a call that was only late (its thread starved on a loaded machine)
	 * may finish within 0.5 s */
	for (int k = 0; k < 500 && !idle(r); k++) {
		struct timespec ms = {0, 1000000};
		nanosleep(&ms, NULL);
	}
	if (!idle(r)) {
		pthread_detach(r->thread); /* inside the plug-in for good: left, with r */
		return true;
	}
	post(r, (r->stop_pending ? REQ_STOP : 0) | REQ_QUIT);
	pthread_join(r->thread, NULL);
	free(r);
	return false;
}
