/* health.c - levels, reasons and figures for diagnostics (see health.h). */
#include "maglev/app/health.h"

#include "maglev/app/command.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* ---- building a status -------------------------------------------------------------- */

static void begin(struct health_status *out)
{
	out->level = HEALTH_OK;
	out->message[0] = '\0';
	out->n = 0;
}

static void summary(struct health_status *out, int level, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void summary(struct health_status *out, int level, const char *fmt, ...)
{
	va_list ap;

	out->level = level;
	va_start(ap, fmt);
	vsnprintf(out->message, sizeof(out->message), fmt, ap);
	va_end(ap);
}

static void add(struct health_status *out, const char *key, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
static void add(struct health_status *out, const char *key, const char *fmt, ...)
{
	va_list ap;

	if (out->n >= HEALTH_MAX_VALUES)
		return;
	struct health_value *v = &out->values[out->n++];
	snprintf(v->key, sizeof(v->key), "%s", key);
	va_start(ap, fmt);
	vsnprintf(v->value, sizeof(v->value), fmt, ap);
	va_end(ap);
}

/* A key made of a name and a suffix ("coil_A setpoint (A)"). */
static void addn(struct health_status *out, const char *name, const char *suffix,
		 const char *fmt, double value)
{
	char key[HEALTH_KEY_MAX];

	snprintf(key, sizeof(key), "%s%s", name, suffix);
	add(out, key, fmt, value);
}

static void add_u64(struct health_status *out, const char *key, uint64_t v)
{
	add(out, key, "%llu", (unsigned long long)v);
}

static void add_num(struct health_status *out, const char *key, double v)
{
	add(out, key, "%g", v);
}

/* "a, b, c": name appended to a list. */
static void list_add(char *list, size_t len, const char *name)
{
	size_t n = strlen(list);

	snprintf(list + n, len - n, "%s%s", n ? ", " : "", name);
}

/* The difference of a counter over the period (the whole count when there is no before). */
static uint64_t since(uint64_t now, uint64_t before, bool have_before)
{
	return have_before ? now - before : now;
}

void health_fault_names(uint32_t f, char *buf, size_t len)
{
	static const struct {
		uint32_t bit;
		const char *name;
	} names[] = {
		{CTL_FAULT_SENSOR, "sensor"},     {CTL_FAULT_BACKEND, "backend"},
		{CTL_FAULT_ESTOP, "estop"},       {CTL_FAULT_TRACKING, "tracking"},
		{CTL_FAULT_ENVELOPE, "envelope"}, {CTL_FAULT_OVERTEMP, "coil-overtemperature"},
	};
	buf[0] = '\0';
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(names); k++)
		if (f & names[k].bit) {
			size_t n = strlen(buf);
			snprintf(buf + n, len - n, "%s%s", n ? " " : "", names[k].name);
		}
	if (!buf[0])
		snprintf(buf, len, "none");
}

void health_backend_fault_names(uint32_t f, char *buf, size_t len)
{
	char list[200] = "";

	for (int b = 0; b < HW_FAULT_BITS; b++)
		if (f & (1u << b))
			list_add(list, sizeof(list), hw_fault_name(b));
	if (list[0])
		snprintf(buf, len, " (backend: %s)", list);
	else
		buf[0] = '\0';
}

void health_status_line(const struct maglev_snapshot *s, const char *ns, char *buf, size_t len)
{
	double et2 = 0.0, er2 = 0.0; /* the translational and rotational errors, squared */
	char faults[120], backend[240];

	for (int a = 0; a < 3; a++) {
		et2 += s->err[AX_X + a] * s->err[AX_X + a];
		er2 += s->err[AX_PSI + a] * s->err[AX_PSI + a];
	}
	health_fault_names(s->faults, faults, sizeof(faults));
	health_backend_fault_names(s->hw_faults, backend, sizeof(backend));
	snprintf(buf, len,
		 "%.64s t=%7.1fs mode=%-8s err=%7.2f um %7.2f urad  z=%+8.4f mm  "
		 "imax=%.3f A  loop=%6.1f Hz overruns=%llu faults=%s%s",
		 ns && ns[0] ? ns : "maglev", s->t_s, ctl_mode_name(s->mode), sqrt(et2) * 1e6, sqrt(er2) * 1e6,
		 s->pose[AX_Z] * 1e3, s->current_max_abs_a, s->loop_rate_hz,
		 (unsigned long long)s->overruns, faults, backend);
}

bool health_names_should_retake(bool by_other, double last_s, double now_s)
{
	return !by_other || last_s == 0.0 || now_s - last_s >= HEALTH_NAMES_HOLD_S;
}

bool health_names_in_error(uint64_t count, double taken_at_s, double now_s)
{
	return count > 0 && now_s - taken_at_s < HEALTH_NAMES_HOLD_S;
}

bool health_names_seen(struct health_names *g, struct health_names_round *r, int id,
		       const char *name, const char *owner, const char *me, double now_s,
		       char *log, size_t loglen)
{
	char what[2 * 67 + 16];

	if (loglen)
		log[0] = '\0';
	if (strcmp(owner, me) == 0 || id < 0 || id >= HEALTH_NAMES_MAX)
		return false;
	const char *more_n = strlen(name) > 64 ? "..." : "", *more_o = strlen(owner) > 64 ? "..." : "";
	if (owner[0])
		snprintf(what, sizeof(what), "%.64s%s (taken by %.64s%s)", name, more_n, owner, more_o);
	else
		snprintf(what, sizeof(what), "%.64s%s (unregistered)", name, more_n);
	list_add(r->taken, sizeof(r->taken), what);
	r->n++;
	if (!health_names_should_retake(owner[0] != '\0', g->retaken_at_s[id], now_s))
		return false;
	g->retaken_at_s[id] = now_s;
	if (owner[0])
		snprintf(log, loglen, "the service %s is registered by %s: registering it again", name,
			 owner);
	else
		snprintf(log, loglen, "the service %s is no longer registered: registering it again",
			 name);
	return true;
}

void health_names_commit(struct health_names *g, const struct health_names_round *r,
			 double now_s)
{
	if (r->n == 0)
		return;
	snprintf(g->taken, sizeof(g->taken), "%s", r->taken);
	g->taken_at_s = now_s;
	g->count += (uint64_t)r->n;
}

void health_names_status(const struct health_names *g, double now_s, struct health_status *out)
{
	begin(out);
	add_u64(out, "services taken and registered again", g->count);
	if (health_names_in_error(g->count, g->taken_at_s, now_s)) {
		static const char pre[] = "another node registered the bench's service ",
				  post[] = "; registered again";
		const int room = (int)(sizeof(out->message) - sizeof(pre) - sizeof(post) + 1);
		const int n = (int)strlen(g->taken);
		summary(out, HEALTH_ERROR, "%s%.*s%s%s", pre, n > room ? room - 3 : n, g->taken,
			n > room ? "..." : "", post);
	}
	else
		summary(out, HEALTH_OK, "every service of the bench is its own");
}

/* ---- one period's readings ------------------------------------------------------------ */

bool health_period_take(struct health_period *p, const struct bench *b)
{
	struct maglev_snapshot s;

	if (!bench_snapshot(b->loop, &s))
		return false;
	p->have_prev = p->s.cycle > 0;
	p->prev = p->s;
	p->s = s;
	p->can_prev = p->can;
	if (b->can)
		hw_socketcan_stats(b->can, &p->can);
	return true;
}

void health_input_of(struct health_input *in, const struct health_period *p,
		     const struct bench *b, const struct recorder_stats *rec,
		     const struct sim_faults *injected, uint64_t node_goals_rejected)
{
	memset(in, 0, sizeof(*in));
	in->bench = b;
	in->s = &p->s;
	in->prev = p->have_prev ? &p->prev : NULL;
	in->can = b->can ? &p->can : NULL;
	in->can_prev = b->can && p->have_prev ? &p->can_prev : NULL;
	in->rec = rec;
	in->injected = b->sim_open ? injected : NULL;
	in->node_goals_rejected = node_goals_rejected;
	in->plugin_time_p99_s = NAN;
}

/* ---- the five parts ------------------------------------------------------------------ */

void health_loop(const struct health_input *in, struct health_status *out)
{
	const struct maglev_snapshot *s = in->s, *p = in->prev;
	const double want = in->bench->cfg.loop.rate_hz;
	const uint64_t cycles = since(s->cycle, p ? p->cycle : 0, p);
	const uint64_t over = since(s->overruns, p ? p->overruns : 0, p);
	const double over_frac = cycles ? (double)over / (double)cycles : 0.0;

	begin(out);
	if (s->loop_rate_hz < 0.9 * want)
		summary(out, HEALTH_ERROR, "loop at %.0f Hz, configured %.0f Hz", s->loop_rate_hz,
			want);
	else if (over_frac > 0.10)
		summary(out, HEALTH_ERROR, "%.1f %% of the cycles overran in the last period",
			100 * over_frac);
	else if (over_frac > 0.01)
		summary(out, HEALTH_WARN, "%.1f %% of the cycles overran in the last period",
			100 * over_frac);
	else if (!s->rt_sched && in->bench->cfg.loop.rt_priority > 0)
		summary(out, HEALTH_WARN,
			"no real-time scheduling (SCHED_FIFO not granted: see the user guide)");
	else if (s->loop_rate_hz < 0.99 * want)
		summary(out, HEALTH_WARN, "loop at %.1f Hz, configured %.0f Hz", s->loop_rate_hz,
			want);
	else
		summary(out, HEALTH_OK, "loop at %.0f Hz", s->loop_rate_hz);
	add_num(out, "rate (Hz)", s->loop_rate_hz);
	add_num(out, "configured rate (Hz)", want);
	add_u64(out, "cycles", s->cycle);
	add_u64(out, "overruns", s->overruns);
	add_u64(out, "overruns in the last period", over);
	add_num(out, "wake-up latency, largest (us)", 1e6 * s->wake_latency_max_s);
	add_num(out, "cycle compute time, largest (us)", 1e6 * s->cycle_time_max_s);
	add_num(out, "cycle compute time, largest (% of the period)",
		100.0 * s->cycle_time_max_s * want);
	add(out, "real-time scheduling", "%s", s->rt_sched ? "SCHED_FIFO" : "normal");
	add(out, "memory locked", "%s", s->mlocked ? "yes" : "no");
	const struct recorder_stats *r = in->rec;
	add(out, "recording", "%s", r && r->active ? r->path : "no");
	if (!r || !r->active)
		return;
	add_u64(out, "recorded samples", r->written);
	add_u64(out, "recorder: samples dropped", r->dropped);
	add_u64(out, "recorder: samples lost to write errors", r->write_errors);
	add_u64(out, "recorder: samples past the size limit", r->over_limit);
	if (out->level != HEALTH_OK)
		return;
	if (r->write_errors)
		summary(out, HEALTH_WARN, "the recorder cannot write (a full disk?): %llu samples lost",
			(unsigned long long)r->write_errors);
	else if (r->over_limit)
		summary(out, HEALTH_WARN, "the recording reached ~record_max_mb: %llu samples not written",
			(unsigned long long)r->over_limit);
	else if (r->dropped)
		summary(out, HEALTH_WARN, "the recorder dropped %llu samples",
			(unsigned long long)r->dropped);
}

void health_backend(const struct health_input *in, struct health_status *out)
{
	const struct bench *b = in->bench;
	const struct maglev_snapshot *s = in->s, *p = in->prev;
	const uint64_t clamped = since(s->clamped, p ? p->clamped : 0, p);

	begin(out);
	add(out, "backend", "%s", b->cfg.backend);
	add_u64(out, "setpoints clamped to the limits", s->clamped);
	if (!in->can) {
		const char *plant = plant_kind_name(b->cfg.plant.kind);
		const struct sim_faults none = {0}, *f = in->injected ? in->injected : &none;
		add(out, "plant", "%s", plant);
		add(out, "silent sensors (injected)", "%u", f->silent_mask);
		add(out, "stuck sensors (injected)", "%u", f->stuck_mask);
		add(out, "noisy sensors (injected)", "%u", f->noisy_mask);
		add_num(out, "sensor sample loss (injected)", f->sample_loss);
		add(out, "amplifier faults (injected)", "%u",
		    f->amp_overtemp_mask | f->amp_overcurrent_mask);
		if (clamped)
			summary(out, HEALTH_WARN,
				"setpoints clamped to the coil limits in the last period");
		else
			summary(out, HEALTH_OK, "simulated rig (%s plant)", plant);
		return;
	}
	const struct hw_socketcan_stats none = {0};
	const struct hw_socketcan_stats *c = in->can;
	const struct hw_socketcan_stats *cp = in->can_prev ? in->can_prev : &none;
	uint64_t rej = 0, rej_prev = 0, errf = 0, errf_prev = 0;
	char key[HEALTH_KEY_MAX];
	for (int k = 1; k < CAN_E_COUNT; k++) {
		rej += c->rejected[k];
		rej_prev += cp->rejected[k];
		snprintf(key, sizeof(key), "frames refused: %s", can_error_name(k));
		add_u64(out, key, c->rejected[k]);
	}
	for (int k = 0; k < CANSOCK_ERR_CLASSES; k++) {
		errf += c->error_frames[k];
		errf_prev += cp->error_frames[k];
		snprintf(key, sizeof(key), "error frames: %s", cansock_err_class_name(k));
		add_u64(out, key, c->error_frames[k]);
	}
	const uint64_t ex = c->exchanges - cp->exchanges, missed = c->gap_missed - cp->gap_missed;
	add_num(out, "bus load (% of the bit rate, computed)", 100.0 * c->bus_load);
	add_u64(out, "exchanges", c->exchanges);
	add_u64(out, "frames received", c->frames_rx);
	add_u64(out, "frames sent", c->frames_tx);
	add_u64(out, "frames not sent (queue full)", c->tx_dropped);
	add_u64(out, "gap groups taken", c->gap_groups);
	add_u64(out, "exchanges without a gap group", c->gap_missed);
	add_u64(out, "socket recoveries", c->recoveries);
	char names[240];
	health_backend_fault_names(c->faults, names, sizeof(names));
	if (c->faults)
		summary(out, HEALTH_ERROR, "latched%s: call /maglev/reset", names);
	else if (ex && missed > ex / 100)
		summary(out, HEALTH_WARN,
			"%llu of %llu exchanges without gap readings in the last period",
			(unsigned long long)missed, (unsigned long long)ex);
	else if (rej > rej_prev || errf > errf_prev)
		summary(out, HEALTH_WARN,
			"%llu frames refused and %llu error frames in the last period",
			(unsigned long long)(rej - rej_prev), (unsigned long long)(errf - errf_prev));
	else if (clamped)
		summary(out, HEALTH_WARN, "setpoints clamped to the coil limits in the last period");
	else
		summary(out, HEALTH_OK, "CAN link up");
}

void health_coils(const struct health_input *in, struct health_status *out)
{
	const struct bench *b = in->bench;
	const struct maglev_snapshot *s = in->s;
	char near[HEALTH_MESSAGE_MAX] = "", faulted[HEALTH_MESSAGE_MAX] = "";

	begin(out);
	for (int j = 0; j < s->n_coils && j < b->cfg.rig.n_coils; j++) {
		const char *n = b->cfg.rig.coil[j].name;
		const double lim = b->model.lin.limit_a[j];
		addn(out, n, " setpoint (A)", "%g", s->current_a[j]);
		addn(out, n, " measured (A)", "%g", s->current_meas_a[j]);
		addn(out, n, " limit (A)", "%g", lim);
		if (fabs(s->current_a[j]) > 0.9 * lim)
			list_add(near, sizeof(near), n);
		addn(out, n, " winding temperature (C, estimated)", "%.1f", s->coil_temp_c[j]);
		if (isfinite(s->coil_temp_truth_c[j]))
			addn(out, n, " winding temperature (C, simulated truth)", "%.1f",
			     s->coil_temp_truth_c[j]);
		if (in->can) {
			addn(out, n, " temperature (C)", "%g", in->can->temperature_c[j]);
			if (in->can->amp_faults[j]) {
				addn(out, n, " amplifier fault flags", "%.0f",
				     (double)in->can->amp_faults[j]);
				list_add(faulted, sizeof(faulted), n);
			}
		}
	}
	add_num(out, "largest |current| (A)", s->current_max_abs_a);
	add(out, "allocation saturated", "%s", s->saturated ? "yes" : "no");
	int hot = 0;
	for (int j = 1; j < s->n_coils && j < b->cfg.rig.n_coils; j++)
		if (s->coil_temp_c[j] > s->coil_temp_c[hot])
			hot = j;
	const char *hot_name = b->cfg.rig.n_coils > 0 ? b->cfg.rig.coil[hot].name : "?";
	const int ot = s->overtemp_coil;
	add(out, "hottest winding", "%s, %.1f C (the bench lands when one is predicted above "
	    "%.0f C; the prediction now: %.1f C)",
	    hot_name, s->coil_temp_c[hot], s->coil_temp_land_c, s->coil_temp_pred_max_c);
	if (faulted[0])
		summary(out, HEALTH_ERROR, "amplifier fault: %s", faulted);
	else if (s->faults & CTL_FAULT_OVERTEMP)
		summary(out, HEALTH_ERROR,
			"coil over-temperature: %s was predicted above %.0f C, the bench landed "
			"(a lift-off waits until every coil is below %.0f C)",
			ot >= 0 && ot < b->cfg.rig.n_coils ? b->cfg.rig.coil[ot].name : "?",
			s->coil_temp_land_c, s->coil_temp_liftoff_c);
	else if (s->saturated)
		summary(out, HEALTH_WARN, "the wrench asked for needs more current than the limits "
					  "allow (allocation saturated)");
	else if (near[0])
		summary(out, HEALTH_WARN, "above 90 %% of the limit: %s", near);
	else if (!(s->coil_temp_c[hot] < s->coil_temp_liftoff_c))
		summary(out, HEALTH_WARN, "%s is hot: %.1f C (the bench lands above %.0f C)",
			hot_name, s->coil_temp_c[hot], s->coil_temp_land_c);
	else
		summary(out, HEALTH_OK, "%s",
			s->current_max_abs_a > 0 ? "currents within limits" : "coils off");
}

void health_sensors(const struct health_input *in, struct health_status *out)
{
	const struct bench *b = in->bench;
	const struct maglev_snapshot *s = in->s;
	char missing[HEALTH_MESSAGE_MAX] = "";
	int used = 0;

	begin(out);
	for (int k = 0; k < s->n_sensors && k < b->cfg.rig.n_sensors; k++) {
		const char *n = b->cfg.rig.sensor[k].name;
		const bool valid = s->gap_valid_mask & (1u << k), inuse = s->est_used_mask & (1u << k);
		const bool excluded = s->est_excluded_mask & (1u << k);
		char key[HEALTH_KEY_MAX];
		addn(out, n, " gap (mm)", "%g", 1e3 * s->gap_m[k]);
		snprintf(key, sizeof(key), "%s state", n);
		add(out, key, "%s",
		    excluded ? "excluded: frozen or inconsistent with the others"
		    : valid  ? (inuse ? "used" : "valid, left out")
			     : "no reading");
		used += inuse;
		if (!inuse)
			list_add(missing, sizeof(missing), n);
	}
	add(out, "sensors used", "%d", used);
	add_u64(out, "solutions outside the physical range (refused)", s->est_rejected_solutions);
	if (s->faults & CTL_FAULT_SENSOR)
		summary(out, HEALTH_ERROR,
			"the readings left do not determine the pose (no reading: %s); sensor fault "
			"latched",
			missing[0] ? missing : "none now");
	else if (!s->est_valid)
		summary(out, HEALTH_ERROR, "no valid pose estimate (left out: %s)", missing);
	else if (missing[0])
		summary(out, HEALTH_WARN, "left out: %s (%d of %d used)", missing, used,
			(int)s->n_sensors);
	else
		summary(out, HEALTH_OK, "all %d sensors used", (int)s->n_sensors);
}

void health_controller(const struct health_input *in, struct health_status *out)
{
	const struct maglev_snapshot *s = in->s;
	char faults[120], hw[240];

	begin(out);
	health_fault_names(s->faults, faults, sizeof(faults));
	health_backend_fault_names(s->hw_faults, hw, sizeof(hw));
	add(out, "mode", "%s", ctl_mode_name(s->mode));
	add(out, "latched faults", "%s%s", faults, hw);
	add_u64(out, "goals accepted", s->goals_accepted);
	add_u64(out, "goals rejected", s->goals_rejected + in->node_goals_rejected);
	add_u64(out, "requests refused", s->requests_refused);
	for (int a = 0; a < AX_COUNT; a++) {
		char key[HEALTH_KEY_MAX];
		snprintf(key, sizeof(key), "error %s (%s)", maglev_axis_name(a), a < 3 ? "um" : "urad");
		add_num(out, key, 1e6 * s->err[a]);
	}
	char released[64] = "";
	for (int a = 0; a < AX_COUNT; a++)
		if (s->released_mask & (1u << a)) {
			const size_t n = strlen(released);
			snprintf(released + n, sizeof(released) - n, "%s%s", n ? " " : "",
				 maglev_axis_name(a));
		}
	add(out, "released axes", "%s", released[0] ? released : "none");
	add_num(out, "release lease left (s)", s->release_left_s);
	add_u64(out, "release leases run out", s->releases_expired);
	if (s->plugin_name[0]) { /* a plug-in's: who holds, and what the bench had to do */
		add(out, "controller plug-in", "%s", s->plugin_name);
		add(out, "plug-in state", "%s", s->plugin_running ? "holding"
					       : s->plugin_stopped ? ctl_plugin_stop_name(s->plugin_stopped)
								 : "waiting for hold");
		add_u64(out, "plug-in cycles", s->plugin_cycles);
		add_u64(out, "plug-in cycles held to its authority", s->plugin_limited);
		add_u64(out, "plug-in cycles clamped", s->plugin_clamped);
		add_u64(out, "plug-in cycles late", s->plugin_late);
		add_u64(out, "plug-in take-overs", s->plugin_takeovers);
		/* its cost: the part of each cycle its call took in its thread (one called in
		 * the cycle, the external controller's mailbox read, has none and is not
		 * timed) */
		if (s->plugin_in_cycle) {
			add(out, "plug-in call time", "not timed: called in the loop's cycle");
		} else {
			add_num(out, "plug-in call time worst (us)", 1e6 * s->plugin_time_max_s);
			add_num(out, "plug-in call time p99, last second (us)",
				1e6 * in->plugin_time_p99_s);
		}
	}
	if (s->faults)
		summary(out, HEALTH_ERROR, "latched fault: %s%s; call /maglev/reset", faults, hw);
	else if (s->est_degraded)
		summary(out, HEALTH_WARN, "landing on a degraded pose estimate");
	else if (s->released_mask)
		summary(out, HEALTH_WARN,
			"released to the magnets alone (free vibration): %s, for %.1f s more of "
			"its lease; the other axes held",
			released, s->release_left_s);
	else if (s->plugin_stopped)
		summary(out, HEALTH_WARN, "the bench took over from the plug-in %s (%s) and holds",
			s->plugin_name, ctl_plugin_stop_name(s->plugin_stopped));
	else
		summary(out, HEALTH_OK, "%s", s->mode == CTL_IDLE ? "landed, coils off"
								: ctl_mode_name(s->mode));
}

void health_calibration(const struct health_input *in, struct health_status *out)
{
	const struct calib_correction *c = &in->bench->cfg.calib;

	begin(out);
	if (!c->loaded) {
		summary(out, HEALTH_OK, "none: the description's model (maglev_calibrate makes one)");
		add(out, "file", "none");
		return;
	}
	double com = 0.0;
	for (int i = 0; i < 3; i++)
		com = fmax(com, fabs(c->com_offset_m[i]));
	summary(out, c->beyond_validated || c->excite_clamped ? HEALTH_WARN : HEALTH_OK,
		"%.160s of %s: coil scales corrected by up to %.1f %%, sensor offsets by up to "
		"%.1f um, the stiffness by %+.1f %%%s%s",
		c->path, c->date, 100.0 * c->largest_scale_correction, 1e6 * c->largest_offset_m,
		100.0 * (c->stiffness_scale - 1.0),
		c->beyond_validated ? "; made beyond the validated range (its values may be "
				      "biased beyond their sigmas)" : "",
		c->excite_clamped ? "; its excitation was clamped at a limit" : "");
	add(out, "file", "%.200s", c->path);
	add(out, "date", "%s", c->date);
	add(out, "description hash", "%016llx", (unsigned long long)c->description_hash);
	add(out, "within the validated range", "%s", c->beyond_validated ? "no" : "yes");
	add(out, "excitation clamped (cycles)", "%llu", (unsigned long long)c->excite_clamped);
	add_num(out, "largest coil scale correction (%)", 100.0 * c->largest_scale_correction);
	add_num(out, "largest sensor offset (um)", 1e6 * c->largest_offset_m);
	add(out, "stiffness scale", "%.4f", c->stiffness_scale);
	add(out, "centre of mass (um)", "%.1f %.1f %.1f (the weight's torque in the controller's "
					 "model)", 1e6 * c->com_offset_m[0], 1e6 * c->com_offset_m[1],
	    1e6 * c->com_offset_m[2]);
	const struct rig *rig = &in->bench->cfg.rig;
	for (int j = 0; j < rig->n_coils; j++)
		addn(out, rig->coil[j].name, " scale", "%.4f", c->coil_accel_scale[j]);
	for (int k = 0; k < rig->n_sensors; k++) {
		addn(out, rig->sensor[k].name, " gain", "%.4f", c->sensor_gain[k]);
		addn(out, rig->sensor[k].name, " offset (um)", "%.2f", 1e6 * c->sensor_offset_m[k]);
	}
}
