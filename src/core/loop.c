/* loop.c - the real-time loop (see loop.h). */
#define _GNU_SOURCE
#include "maglev/loop.h"
#include "maglev/ctl_runner.h"
#include "maglev/lat_hist.h"
#include "maglev/thermal.h"
#include "maglev/rec_ring.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/mman.h>
#include <time.h>

#include "maglev/mbox.h"

struct maglev_loop {
	struct loop_parts parts;
	struct loop_config cfg;
	double period_s;
	int64_t period_ns;
	struct estimator est;
	struct thermal_est thermal;    /* the coils' temperatures (thermal.h) */
	double missed_s;               /* periods the thread missed since the last cycle */
	struct controller ctl;
	struct ctl_command cmd;        /* latest command seen by the cycle */
	double accel_pred[AX_COUNT];
	struct hw_sample sample;
	uint64_t prev_sample_seq;      /* the sample's seq the cycle before */
	bool gap_stale;                /* this cycle's readings are not new (snapshot's) */
	struct hw_command hwcmd;
	struct maglev_snapshot snap;
	uint64_t cycle;
	bool backend_ok, write_ok;
	/* timing, written by the loop thread only */
	uint64_t overruns;
	double wake_latency_max_s, cycle_time_max_s, rate_hz;
	double wake_latency_s, last_cycle_time_s; /* of this cycle, of the one before */
	struct rec_sample rec;
	uint64_t latency_hist[LOOP_LATENCY_BINS];
	uint64_t rate_cycles;
	int64_t rate_t0_ns;
	bool rt_sched, mlocked;
	/* hand-over */
	struct mbox state_box;
	struct mbox cmd_box;
	struct mbox tune_box;          /* struct ctl_tuning, from loop_tune() */
	uint32_t tune_seq;             /* the last tuning applied */
	pthread_t thread;
	atomic_bool running;
	bool thread_started;
	/* the plug-ins the controller may be switched to (loop_plugin_add), each with its
	 * thread while the loop's runs; the cycle switches on a selection's mailbox */
	struct plugin_slot {
		const struct ctl_plugin_ops *ops; /* NULL: a free slot */
		void *state;
		struct ctl_runner *runner;        /* NULL: none yet, or called in the cycle */
		bool in_cycle;                    /* the bench's own, called in the cycle */
		bool abandoned;                   /* its thread was left inside its code */
	} slot[LOOP_PLUGINS_MAX];
	struct mbox select_box;        /* struct plugin_select, from loop_plugin_select() */
	uint32_t select_seen;          /* the cycle's: the last selection applied */
	int active;                    /* the cycle's: the slot selected, -1 the bench's own */
	_Atomic uint32_t select_applied; /* for the poster: select_seen ... */
	_Atomic int active_pub;          /* ... and active, once applied */
	uint32_t select_posted;        /* the poster's: its last selection, and the slot */
	int posted_slot;
	bool plugin_abandoned;
	/* durations in 1 us bins (lat_hist.h): the thread's wake-up latency, and the time a
	 * plug-in's call took in its thread; the largest since the last switch */
	struct lat_hist *wake_hist, *plugin_hist;
	double plugin_time_max_s;
};

struct plugin_select {
	uint32_t seq;
	int32_t slot;
};

_Static_assert(sizeof(struct maglev_snapshot) <= MBOX_MAX_BYTES, "snapshot too large");
_Static_assert(sizeof(struct ctl_command) <= MBOX_MAX_BYTES, "command too large");

static void fill_snapshot(struct maglev_loop *lp, double t_s);
static void apply_select(struct maglev_loop *lp, int slot, uint32_t seq);

static int64_t now_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

int loop_create(struct maglev_loop **out, const struct loop_parts *parts,
		const struct loop_config *cfg, char *err, size_t errlen)
{
	struct maglev_loop *lp;
	int rc;

	*out = NULL;
	if (!(cfg->rate_hz >= 1.0 && cfg->rate_hz <= 20000.0)) {
		snprintf(err, errlen, "loop/rate_hz: must be within 1 .. 20000 Hz");
		return MAGLEV_ERANGE;
	}
	lp = calloc(1, sizeof(*lp));
	if (!lp) {
		snprintf(err, errlen, "loop: out of memory");
		return MAGLEV_ESYS;
	}
	lp->parts = *parts;
	lp->cfg = *cfg;
	lp->period_s = 1.0 / cfg->rate_hz;
	lp->period_ns = (int64_t)llround(1e9 / cfg->rate_hz);
	rc = est_init(&lp->est, parts->rig, lp->period_s, parts->ctl.observer_bandwidth_hz);
	if (!rc)
		est_set_sensor_correction(&lp->est, parts->gap_gain, parts->gap_offset_m);
	if (rc) {
		snprintf(err, errlen, "controller/observer_bandwidth_hz: invalid");
		goto out_free;
	}
	thermal_init(&lp->thermal, parts->rig);
	rc = ctl_init(&lp->ctl, &parts->ctl, parts->rig, parts->lin, lp->period_s, err, errlen);
	if (!rc && parts->wmap)
		ctl_set_wrench_map(&lp->ctl, parts->wmap);
	if (rc)
		goto out_free;
	mbox_init(&lp->state_box, sizeof(struct maglev_snapshot));
	mbox_init(&lp->cmd_box, sizeof(struct ctl_command));
	mbox_init(&lp->tune_box, sizeof(struct ctl_tuning));
	mbox_init(&lp->select_box, sizeof(struct plugin_select));
	atomic_init(&lp->running, false);
	atomic_init(&lp->select_applied, 0);
	atomic_init(&lp->active_pub, -1);
	lp->active = -1;
	lp->posted_slot = -1;
	lp->wake_hist = lat_hist_create();
	lp->plugin_hist = lat_hist_create();
	if (!lp->wake_hist || !lp->plugin_hist) {
		snprintf(err, errlen, "loop: out of memory");
		rc = MAGLEV_ESYS;
		goto out_free;
	}
	lp->backend_ok = true;
	lp->write_ok = true;
	lp->hwcmd.n_coils = parts->lin->n_coils;
	/* a first snapshot, so the node has a state before the thread starts */
	if (hw_read(lp->parts.hw, &lp->sample) != 0)
		lp->backend_ok = false;
	est_step(&lp->est, &lp->sample, NULL);
	fill_snapshot(lp, 0.0);
	mbox_write(&lp->state_box, &lp->snap);
	*out = lp;
	return 0;

out_free:
	lat_hist_destroy(lp->wake_hist);
	lat_hist_destroy(lp->plugin_hist);
	free(lp);
	return rc;
}

void loop_destroy(struct maglev_loop *lp)
{
	if (!lp)
		return;
	loop_stop(lp);
	lat_hist_destroy(lp->wake_hist);
	lat_hist_destroy(lp->plugin_hist);
	free(lp);
}

/* What the model expects the platform to do over the coming period, for the observer:
 * the coils' and the weight's wrench, and the pads' while it rests on them. RT-safe. */
static void predict(struct maglev_loop *lp)
{
	const struct est_state *e = &lp->est.out;
	double w[AX_COUNT], wc[AX_COUNT];
	const double zero[MAGLEV_MAX_COILS] = {0};

	model_wrench(lp->parts.lin, e->q, e->v, lp->hwcmd.enable ? lp->hwcmd.current_a : zero,
		     w);
	model_contact_wrench(lp->parts.rig, e->q, e->v, wc);
	for (int a = 0; a < AX_COUNT; a++)
		lp->accel_pred[a] = (w[a] + wc[a]) / lp->parts.lin->inertia[a];
}

/* This cycle's sample for the recorder, from the snapshot just filled. RT-safe. */
static void record(struct maglev_loop *lp)
{
	const struct maglev_snapshot *s = &lp->snap;
	struct rec_sample *r = &lp->rec;

	r->cycle = s->cycle;
	r->t_s = s->t_s;
	r->mode = s->mode;
	r->faults = s->faults;
	r->hw_faults = s->hw_faults;
	r->gap_valid_mask = s->gap_valid_mask;
	r->est_used_mask = s->est_used_mask;
	r->flags = (s->saturated ? REC_SATURATED : 0u) | (s->est_valid ? REC_EST_VALID : 0u) |
		   (s->est_degraded ? REC_EST_DEGRADED : 0u) |
		   (lp->hwcmd.enable ? REC_ENABLED : 0u) |
		   (s->gap_stale ? REC_GAPS_STALE : 0u) | (s->exciting ? REC_EXCITING : 0u);
	r->wake_latency_s = lp->wake_latency_s;
	r->prev_cycle_time_s = lp->last_cycle_time_s;
	r->overruns = lp->overruns;
	r->released_mask = s->released_mask;
	memcpy(r->gap_m, s->gap_m, sizeof(r->gap_m));
	memcpy(r->pose, s->pose, sizeof(r->pose));
	memcpy(r->vel, s->vel, sizeof(r->vel));
	memcpy(r->ref, s->ref, sizeof(r->ref));
	memcpy(r->goal, s->goal, sizeof(r->goal));
	memcpy(r->truth_pose, s->truth_pose, sizeof(r->truth_pose));
	memcpy(r->current_a, s->current_a, sizeof(r->current_a));
	memcpy(r->current_meas_a, s->current_meas_a, sizeof(r->current_meas_a));
	memcpy(r->coil_temp_c, s->coil_temp_c, sizeof(r->coil_temp_c));
	memcpy(r->coil_temp_truth_c, s->coil_temp_truth_c, sizeof(r->coil_temp_truth_c));
	rec_ring_push(lp->parts.rec, r);
}

static void fill_snapshot(struct maglev_loop *lp, double t_s)
{
	struct maglev_snapshot *s = &lp->snap;
	const struct controller *c = &lp->ctl;

	s->cycle = lp->cycle;
	s->t_s = t_s;
	s->mode = (int32_t)c->mode;
	s->faults = c->faults;
	s->hw_faults = lp->sample.faults;
	s->n_coils = lp->parts.lin->n_coils;
	s->n_sensors = lp->sample.n_sensors;
	s->est_valid = lp->est.out.valid;
	s->est_degraded = lp->est.out.degraded;
	s->saturated = c->saturated;
	memcpy(s->pose, lp->est.out.q, sizeof(s->pose));
	memcpy(s->vel, lp->est.out.v, sizeof(s->vel));
	memcpy(s->ref, c->ref, sizeof(s->ref));
	memcpy(s->goal, c->goal, sizeof(s->goal));
	memcpy(s->err, c->err, sizeof(s->err));
	for (int a = 0; a < AX_COUNT; a++)
		s->truth_pose[a] = lp->sample.truth_valid ? lp->sample.truth_q[a] : NAN;
	s->current_max_abs_a = 0.0;
	for (int j = 0; j < s->n_coils; j++) {
		s->current_a[j] = lp->hwcmd.enable ? lp->hwcmd.current_a[j] : 0.0;
		if (fabs(s->current_a[j]) > s->current_max_abs_a)
			s->current_max_abs_a = fabs(s->current_a[j]);
	}
	memcpy(s->current_meas_a, lp->sample.current_a, sizeof(s->current_meas_a));
	memcpy(s->coil_temp_c, lp->thermal.temp_c, sizeof(s->coil_temp_c));
	for (int j = 0; j < s->n_coils; j++)
		s->coil_temp_truth_c[j] = lp->sample.truth_valid ? lp->sample.truth_coil_temp_c[j]
								 : NAN;
	s->coil_temp_pred_max_c = c->coil_temp_pred_c;
	s->coil_temp_hottest = c->coil_temp_coil;
	s->coil_temp_land_c = ctl_coil_temp_land_c(c);
	s->coil_temp_liftoff_c = ctl_coil_temp_liftoff_c(c);
	s->overtemp_coil = c->overtemp_coil;
	memcpy(s->gap_m, lp->sample.gap_m, sizeof(s->gap_m));
	s->gap_valid_mask = lp->sample.gap_valid_mask;
	s->gap_stale = lp->gap_stale;
	s->est_used_mask = lp->est.out.used_mask;
	s->est_excluded_mask = lp->est.out.excluded_mask;
	s->est_rejected_solutions = lp->est.out.rejected_solutions;
	s->goals_accepted = c->goals_accepted;
	s->goals_rejected = c->goals_rejected;
	s->requests_refused = c->requests_refused;
	s->overruns = lp->overruns;
	s->clamped = lp->parts.hw->clamped_count;
	s->loop_rate_hz = lp->rate_hz;
	s->wake_latency_max_s = lp->wake_latency_max_s;
	memcpy(s->wake_latency_hist, lp->latency_hist, sizeof(s->wake_latency_hist));
	s->cycle_time_max_s = lp->cycle_time_max_s;
	s->rt_sched = lp->rt_sched;
	s->mlocked = lp->mlocked;
	s->tuning_seq = lp->tune_seq;
	s->released_mask = c->released;
	memcpy(s->wrench_cmd, c->wrench_cmd, sizeof(s->wrench_cmd));
	s->release_seq = c->last_release_seq;
	s->release_left_s = c->released ? c->release_until_s - t_s : 0.0;
	s->releases_expired = c->releases_expired;
	s->releases_refused = c->releases_refused;
	s->exciting = c->exciting;
	s->excite_seq = c->last_excite_seq;
	s->excites_refused = c->excites_refused;
	s->excite_clamped = c->excite_clamped;
	if (c->plugin) { /* (the bench's copy of its name: ctl_plugin_use) */
		memcpy(s->plugin_name, c->plugin_name, sizeof(s->plugin_name));
	} else {
		s->plugin_name[0] = '\0';
	}
	s->plugin_running = c->plugin_running;
	s->plugin_stopped = c->plugin_stopped;
	s->plugin_cycles = c->plugin_cycles;
	s->plugin_clamped = c->plugin_clamped;
	s->plugin_takeovers = c->plugin_takeovers;
	s->plugin_limited = c->plugin_limited;
	s->plugin_late = c->plugin_late;
	s->plugin_slot = lp->active;
	s->plugin_select_seq = lp->select_seen;
	s->plugin_in_cycle = lp->active >= 0 && lp->slot[lp->active].in_cycle;
	s->plugin_time_max_s = lp->plugin_time_max_s;
	ctl_tuning_from_config(&c->cfg, &s->tuning);
}

/* RT: every cycle. */
void loop_cycle(struct maglev_loop *lp)
{
	double t_s = (double)lp->cycle * lp->period_s;
	struct ctl_command cmd;

	/* the backend is healthy this cycle if this read and the last write succeeded and it
	 * reports no fault; a fault makes the controller land, on what the sensors still say */
	const bool read_ok = hw_read(lp->parts.hw, &lp->sample) == 0;
	lp->gap_stale = (lp->cycle > 0 && lp->sample.seq == lp->prev_sample_seq) ||
			lp->sample.late_exchanges > 0;
	lp->prev_sample_seq = lp->sample.seq;
	lp->backend_ok = read_ok && lp->write_ok && lp->sample.faults == 0;
	if (read_ok)
		est_step(&lp->est, &lp->sample, lp->accel_pred);
	/* the coils' heat over the last period, at the currents measured (without a reading,
	 * those last commanded) */
	thermal_step(&lp->thermal, read_ok ? lp->sample.current_a : lp->hwcmd.current_a,
		     lp->period_s + lp->missed_s); /* (periods the thread missed heat too) */
	lp->missed_s = 0.0;
	{
		int hot = 0;
		const double pred = thermal_predicted_max_c(&lp->thermal,
							    lp->ctl.cfg.coil_temp_horizon_s, &hot);
		ctl_coil_temps(&lp->ctl, thermal_max_c(&lp->thermal), pred, hot);
	}
	if (mbox_try_read(&lp->cmd_box, &cmd)) {
		/* a reset request also gives excluded readings another chance (the sensor was
		 * seen to); a faulty one is found again within milliseconds */
		if (cmd.request == CTL_REQ_RESET && cmd.request_seq != lp->cmd.request_seq)
			est_clear_excluded(&lp->est);
		lp->cmd = cmd;
	}
	struct ctl_tuning tune;
	if (mbox_try_read(&lp->tune_box, &tune) && tune.seq != lp->tune_seq) {
		ctl_tune(&lp->ctl, &tune); /* ignored when out of bounds: the seq says applied */
		lp->tune_seq = tune.seq;
	}
	struct plugin_select sel;
	if (mbox_try_read(&lp->select_box, &sel) && sel.seq != lp->select_seen)
		apply_select(lp, sel.slot, sel.seq);
	ctl_plugin_sense(&lp->ctl, &lp->sample, lp->thermal.temp_c);
	ctl_step(&lp->ctl, t_s, &lp->est.out, &lp->cmd, lp->backend_ok, &lp->hwcmd);
	if (lp->ctl.plugin_took_ns >= 0) {
		lat_hist_add(lp->plugin_hist, lp->ctl.plugin_took_ns);
		const double took_s = 1e-9 * (double)lp->ctl.plugin_took_ns;
		if (took_s > lp->plugin_time_max_s)
			lp->plugin_time_max_s = took_s;
	}
	predict(lp);
	/* the snapshot describes time t_s: taken before the write advances a simulated rig */
	fill_snapshot(lp, t_s);
	if (lp->parts.rec && rec_ring_enabled(lp->parts.rec))
		record(lp);
	lp->write_ok = hw_write(lp->parts.hw, &lp->hwcmd) == 0;
	lp->snap.clamped = lp->parts.hw->clamped_count;
	lp->cycle++;
	mbox_write(&lp->state_box, &lp->snap);
}

int loop_tune(struct maglev_loop *lp, const struct ctl_tuning *t, char *err, size_t errlen)
{
	int rc = ctl_tuning_check(t, lp->period_s, err, errlen);
	if (rc)
		return rc;
	mbox_write(&lp->tune_box, t);
	return 0;
}

int loop_latency_bin(int64_t latency_ns)
{
	int bin = 0;
	int64_t us = latency_ns / 1000;

	/* bin 0: below 1 us; then one bin per power of two */
	while (us > 0 && bin < LOOP_LATENCY_BINS - 1) {
		us >>= 1;
		bin++;
	}
	return bin;
}

static void *loop_thread(void *arg)
{
	struct maglev_loop *lp = arg;
	struct timespec next;
	int64_t next_ns;

	lp->rate_t0_ns = now_ns();
	next_ns = lp->rate_t0_ns;
	while (atomic_load_explicit(&lp->running, memory_order_acquire)) {
		next_ns += lp->period_ns;
		next.tv_sec = (time_t)(next_ns / 1000000000LL);
		next.tv_nsec = (long)(next_ns % 1000000000LL);
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR)
			;
		int64_t woke = now_ns();
		double lat = (double)(woke - next_ns) * 1e-9;
		if (lat > lp->wake_latency_max_s)
			lp->wake_latency_max_s = lat;
		lp->latency_hist[loop_latency_bin(woke - next_ns)]++;
		lat_hist_add(lp->wake_hist, woke - next_ns);
		lp->wake_latency_s = lat;
		loop_cycle(lp);
		int64_t done = now_ns();
		double ct = (double)(done - woke) * 1e-9;
		lp->last_cycle_time_s = ct;
		if (ct > lp->cycle_time_max_s)
			lp->cycle_time_max_s = ct;
		if (done > next_ns + lp->period_ns) {
			/* missed at least one deadline: count them and resynchronise */
			int64_t missed = (done - next_ns) / lp->period_ns;
			lp->overruns += (uint64_t)missed;
			lp->missed_s += (double)missed * lp->period_s;
			next_ns += missed * lp->period_ns;
		}
		lp->rate_cycles++;
		if (done - lp->rate_t0_ns >= 1000000000LL) {
			lp->rate_hz = (double)lp->rate_cycles * 1e9 / (double)(done - lp->rate_t0_ns);
			lp->rate_cycles = 0;
			lp->rate_t0_ns = done;
		}
	}
	hw_safe_stop(lp->parts.hw);
	return NULL;
}

int loop_seed_coil_temps(struct maglev_loop *lp, const double temp_c[])
{
	if (lp->thread_started || lp->cycle != 0)
		return MAGLEV_EINVAL;
	for (int j = 0; j < lp->thermal.n_coils; j++)
		if (!isfinite(temp_c[j]))
			return MAGLEV_EINVAL;
	for (int j = 0; j < lp->thermal.n_coils; j++)
		lp->thermal.temp_c[j] = temp_c[j];
	fill_snapshot(lp, 0.0); /* the first snapshot shows them */
	mbox_write(&lp->state_box, &lp->snap);
	return 0;
}

static int start_plugin_runner(struct maglev_loop *lp);
static void stop_plugin_runner(struct maglev_loop *lp);
static int plugin_priority(const struct maglev_loop *lp);

int loop_start(struct maglev_loop *lp)
{
	pthread_attr_t attr;
	struct sched_param sp;
	int rc;

	if (lp->thread_started)
		return MAGLEV_EBUSY;
	if ((rc = start_plugin_runner(lp)))
		return rc;
	if (lp->cfg.lock_memory)
		lp->mlocked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
	/* pinned: to a CPU of the machine, which may be outside the process's own mask (an
	 * isolcpus CPU is); one the kernel refuses (no such CPU, outside the cpuset) is a
	 * configuration error, not a silent fallback to running anywhere */
	cpu_set_t cpus;
	const bool pin = lp->cfg.cpu >= 0;
	if (pin) {
		const long cpu = (long)lp->cfg.cpu;
		if (cpu >= CPU_SETSIZE || cpu >= sysconf(_SC_NPROCESSORS_CONF)) {
			stop_plugin_runner(lp);
			return MAGLEV_EINVAL;
		}
		CPU_ZERO(&cpus);
		CPU_SET((int)cpu, &cpus);
	}
	atomic_store(&lp->running, true);
	rc = -1;
	if (lp->cfg.rt_priority > 0) {
		pthread_attr_init(&attr);
		if (pin)
			pthread_attr_setaffinity_np(&attr, sizeof(cpus), &cpus);
		pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
		pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
		memset(&sp, 0, sizeof(sp));
		sp.sched_priority = lp->cfg.rt_priority;
		pthread_attr_setschedparam(&attr, &sp);
		/* set before the thread exists: it reads the flag into its snapshots */
		lp->rt_sched = true;
		rc = pthread_create(&lp->thread, &attr, loop_thread, lp);
		pthread_attr_destroy(&attr);
	}
	if (rc == EINVAL && pin) {
		lp->rt_sched = false;
		atomic_store(&lp->running, false);
		stop_plugin_runner(lp);
		return MAGLEV_EINVAL;
	}
	if (rc != 0) {
		lp->rt_sched = false;
		pthread_attr_init(&attr);
		if (pin)
			pthread_attr_setaffinity_np(&attr, sizeof(cpus), &cpus);
		rc = pthread_create(&lp->thread, &attr, loop_thread, lp);
		pthread_attr_destroy(&attr);
	}
	if (rc != 0) {
		atomic_store(&lp->running, false);
		stop_plugin_runner(lp);
		return rc == EINVAL && pin ? MAGLEV_EINVAL : MAGLEV_ESYS;
	}
	pthread_setname_np(lp->thread, "maglev_loop");
	lp->thread_started = true;
	/* the plug-ins' threads were made one FIFO priority below the one asked for: without
	 * it for the loop, a plug-in that spins must not run above the loop */
	for (int k = 0; k < LOOP_PLUGINS_MAX && !lp->rt_sched; k++)
		if (lp->slot[k].runner)
			ctl_runner_demote(lp->slot[k].runner);
	return 0;
}

/* A plug-in's thread runs one priority below the loop's (normal scheduling when the loop
 * has none). */
static int plugin_priority(const struct maglev_loop *lp)
{
	return lp->cfg.rt_priority > 1 ? lp->cfg.rt_priority - 1 : 0;
}

/* Every plug-in's thread, before the loop's starts; the selected one's to the controller. */
static int start_plugin_runner(struct maglev_loop *lp)
{
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++) {
		struct plugin_slot *sl = &lp->slot[k];
		if (!sl->ops || sl->runner || sl->abandoned || sl->in_cycle)
			continue;
		if (ctl_runner_create(&sl->runner, sl->ops, sl->state, plugin_priority(lp), NULL,
				      0)) {
			stop_plugin_runner(lp);
			return MAGLEV_ESYS;
		}
	}
	if (lp->active >= 0)
		ctl_plugin_use_runner(&lp->ctl, lp->slot[lp->active].runner);
	return 0;
}

/* After the loop's last cycle: the selected plug-in's stop() in its thread, then every
 * thread ended (one that never came back from its code is left, and marked). */
static void stop_plugin_runner(struct maglev_loop *lp)
{
	if (lp->ctl.plugin_runner && lp->ctl.plugin_running) /* stopped in hold */
		ctl_runner_stop(lp->ctl.plugin_runner);
	else if (lp->ctl.plugin && lp->ctl.plugin_running) /* one called in the cycle: here,
							      * the loop's thread joined */
		lp->ctl.plugin->stop(lp->ctl.plugin_state);
	lp->ctl.plugin_running = false;
	ctl_plugin_use_runner(&lp->ctl, NULL);
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++) {
		struct plugin_slot *sl = &lp->slot[k];
		if (!sl->runner)
			continue;
		if (ctl_runner_destroy(sl->runner))
			sl->abandoned = true;
		sl->runner = NULL;
		lp->plugin_abandoned = lp->plugin_abandoned || sl->abandoned;
	}
}

bool loop_plugin_abandoned(const struct maglev_loop *lp)
{
	return lp->plugin_abandoned;
}

void loop_stop(struct maglev_loop *lp)
{
	if (!lp->thread_started)
		return;
	atomic_store(&lp->running, false);
	pthread_join(lp->thread, NULL);
	lp->thread_started = false;
	stop_plugin_runner(lp); /* (after the loop's last cycle) */
}

void loop_post(struct maglev_loop *lp, const struct ctl_command *cmd)
{
	mbox_write(&lp->cmd_box, cmd);
}

bool loop_snapshot(struct maglev_loop *lp, struct maglev_snapshot *out)
{
	return mbox_try_read(&lp->state_box, out);
}

/* The cycle's side of selection seq: the controller's plug-in is slot's (-1: none), from
 * this cycle on; the one it had is stopped. A slot given up is not taken. Published for
 * the poster (loop_plugin_selected) once applied. RT. */
static void apply_select(struct maglev_loop *lp, int slot, uint32_t seq)
{
	struct plugin_slot *sl = slot >= 0 && slot < LOOP_PLUGINS_MAX ? &lp->slot[slot] : NULL;
	if (sl && (!sl->ops || sl->abandoned || (sl->runner && ctl_runner_abandoned(sl->runner))))
		sl = NULL;
	ctl_plugin_use(&lp->ctl, sl ? sl->ops : NULL, sl ? sl->state : NULL);
	ctl_plugin_use_runner(&lp->ctl, sl ? sl->runner : NULL);
	lp->active = sl ? slot : -1;
	lp->plugin_time_max_s = 0.0;
	lp->select_seen = seq;
	atomic_store_explicit(&lp->active_pub, lp->active, memory_order_relaxed);
	atomic_store_explicit(&lp->select_applied, seq, memory_order_release);
}

static int plugin_add(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state,
		      bool in_cycle, char *err, size_t errlen)
{
	char why[160];
	if (ctl_plugin_check(ops, why, sizeof(why)))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "%s", why);
	int k = 0;
	while (k < LOOP_PLUGINS_MAX && lp->slot[k].ops)
		k++;
	if (k == LOOP_PLUGINS_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "%d plug-ins are loaded already, the most there may be: unload one",
				   LOOP_PLUGINS_MAX);
	struct plugin_slot *sl = &lp->slot[k];
	struct ctl_runner *runner = NULL;
	if (lp->thread_started && !in_cycle) { /* (else at loop_start) */
		if (ctl_runner_create(&runner, ops, state, plugin_priority(lp), why, sizeof(why)))
			return maglev_errf(err, errlen, MAGLEV_ESYS, "%s", why);
		if (!lp->rt_sched)
			ctl_runner_demote(runner);
	}
	sl->state = state;
	sl->runner = runner;
	sl->in_cycle = in_cycle;
	sl->abandoned = false;
	sl->ops = ops; /* (the cycle reads a slot only once selected, after the mailbox) */
	return k;
}

int loop_plugin_add(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state,
		    char *err, size_t errlen)
{
	return plugin_add(lp, ops, state, false, err, errlen);
}

int loop_plugin_add_in_cycle(struct maglev_loop *lp, const struct ctl_plugin_ops *ops,
			     void *state, char *err, size_t errlen)
{
	return plugin_add(lp, ops, state, true, err, errlen);
}

static bool slot_given_up(const struct plugin_slot *sl)
{
	return sl->abandoned || (sl->runner && ctl_runner_abandoned(sl->runner));
}

int loop_plugin_select(struct maglev_loop *lp, int slot, uint32_t *seq)
{
	if (slot < -1 || slot >= LOOP_PLUGINS_MAX || (slot >= 0 && !lp->slot[slot].ops))
		return MAGLEV_EINVAL;
	if (slot >= 0 && slot_given_up(&lp->slot[slot]))
		return MAGLEV_EBUSY;
	const uint32_t next = lp->select_posted + 1 ? lp->select_posted + 1 : 1;
	lp->select_posted = next;
	lp->posted_slot = slot;
	*seq = next;
	if (!lp->thread_started) { /* between cycles: at once */
		apply_select(lp, slot, next);
		fill_snapshot(lp, (double)lp->cycle * lp->period_s);
		mbox_write(&lp->state_box, &lp->snap);
		return 0;
	}
	const struct plugin_select sel = {next, slot};
	mbox_write(&lp->select_box, &sel);
	return 0;
}

bool loop_plugin_selected(struct maglev_loop *lp, uint32_t seq, int *active)
{
	if (atomic_load_explicit(&lp->select_applied, memory_order_acquire) != seq)
		return false;
	*active = atomic_load_explicit(&lp->active_pub, memory_order_relaxed);
	return true;
}

bool loop_plugin_given_up(const struct maglev_loop *lp, int slot)
{
	return slot >= 0 && slot < LOOP_PLUGINS_MAX && lp->slot[slot].ops &&
	       slot_given_up(&lp->slot[slot]);
}

int loop_plugin_posted(const struct maglev_loop *lp)
{
	return lp->posted_slot;
}

int loop_plugin_remove(struct maglev_loop *lp, int slot, bool *abandoned)
{
	*abandoned = false;
	if (slot < 0 || slot >= LOOP_PLUGINS_MAX || !lp->slot[slot].ops)
		return MAGLEV_EINVAL;
	/* neither selected nor perhaps still in use: the last selection applied, elsewhere */
	if (lp->posted_slot == slot ||
	    atomic_load_explicit(&lp->select_applied, memory_order_acquire) != lp->select_posted ||
	    atomic_load_explicit(&lp->active_pub, memory_order_relaxed) == slot)
		return MAGLEV_EBUSY;
	struct plugin_slot *sl = &lp->slot[slot];
	if (sl->runner && ctl_runner_destroy(sl->runner))
		sl->abandoned = true;
	*abandoned = sl->abandoned;
	lp->plugin_abandoned = lp->plugin_abandoned || sl->abandoned;
	memset(sl, 0, sizeof(*sl));
	return 0;
}

int loop_use_plugin(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state)
{
	uint32_t seq;
	if (lp->thread_started)
		return MAGLEV_EBUSY;
	if (lp->plugin_abandoned) /* its old thread may still be inside the old code */
		return MAGLEV_EBUSY;
	if (!ops)
		return loop_plugin_select(lp, -1, &seq);
	const int k = loop_plugin_add(lp, ops, state, NULL, 0);
	return k < 0 ? k : loop_plugin_select(lp, k, &seq);
}

int loop_latency_take(struct maglev_loop *lp, int which, struct lat_window *w)
{
	if (which == LOOP_LATENCY_WAKE)
		lat_hist_take(lp->wake_hist, w);
	else if (which == LOOP_LATENCY_PLUGIN)
		lat_hist_take(lp->plugin_hist, w);
	else
		return MAGLEV_EINVAL;
	return 0;
}

double loop_landing_time_max_s(const struct maglev_loop *lp)
{
	return ctl_landing_time_max_s(&lp->ctl); /* (of the configuration, fixed at ctl_init) */
}

double loop_period_s(const struct maglev_loop *lp)
{
	return lp->period_s;
}

void loop_realtime(const struct maglev_loop *lp, bool *rt_sched, bool *mlocked)
{
	*rt_sched = lp->rt_sched;
	*mlocked = lp->mlocked;
}

/* ---- the configuration table (params.h): every key once, with its default (NAN: must
 * be given), range and unit; the files under config/ and docs/user-guide.md follow it */
#define LOOP(key, field, def, min, max, unit) \
	PARAM_ENTRY("loop/" key, struct loop_config, field, def, min, max, unit)
static const struct param_desc loop_desc[] = {
	LOOP("rate_hz", rate_hz, 2000, 500, 10000, "Hz"),
	LOOP("rt_priority", rt_priority, 80, 0, 99, "SCHED_FIFO priority, 0: none"),
	LOOP("lock_memory", lock_memory, 1, 0, 1, "bool"),     /* (types: from the fields) */
	LOOP("cpu", cpu, -1, -1, 1023, "CPU index, -1: not pinned"),
};

const struct param_table loop_param_table = {"loop", loop_desc, MAGLEV_ARRAY_SIZE(loop_desc)};
