/* bench.c - one assembly of the bench (see bench.h). */
#define _POSIX_C_SOURCE 200809L /* clock_gettime, nanosleep */
#include "maglev/app/bench.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "maglev/rig_urdf.h"

/* ---- the backends, by name -------------------------------------------------------- */

/* The plant, then the simulated rig around it. */
static int open_sim(struct bench *b, char *err, size_t errlen)
{
	int rc = plant_open(&b->plant, &b->cfg.rig, &b->cfg.plant, err, errlen);
	if (rc)
		return rc;
	b->plant_open = true;
	rc = hw_sim_open(&b->sim, &b->plant, &b->cfg.sim, 1.0 / b->cfg.loop.rate_hz, err, errlen);
	if (rc)
		return rc; /* (bench_close() closes the plant) */
	b->sim_open = true;
	b->hw = &b->sim.hw;
	return 0;
}

static int open_socketcan(struct bench *b, char *err, size_t errlen)
{
	if (b->cfg.rig.n_sensors != CAN_GAPS)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "the protocol carries %d gap sensors, the URDF has %d",
				   CAN_GAPS, b->cfg.rig.n_sensors);
	/* the limits the controller's model allocates within are the amplifiers' too */
	int rc = hw_socketcan_open(&b->can, &b->cfg.can, b->cfg.rig.n_coils, b->model.lin.limit_a,
				   1.0 / b->cfg.loop.rate_hz, err, errlen);
	if (rc)
		return rc;
	b->hw = hw_socketcan_hw(b->can);
	return 0;
}

static const struct bench_backend {
	const char *name;
	int (*open)(struct bench *b, char *err, size_t errlen);
	bool needs_sim_config, needs_can_config; /* sim/, can/ */
} backends[] = {
	{"sim", open_sim, true, false},
	{"socketcan", open_socketcan, false, true},
};

static const struct bench_backend *backend_of(const char *name)
{
	for (size_t k = 0; k < MAGLEV_ARRAY_SIZE(backends); k++)
		if (strcmp(name, backends[k].name) == 0)
			return &backends[k];
	return NULL;
}

const char *bench_backend_names(void)
{
	return "sim, socketcan";
}

int bench_backend_check(const char *name, char *err, size_t errlen)
{
	if (backend_of(name))
		return 0;
	return maglev_errf(err, errlen, MAGLEV_EINVAL, "'%.32s' is not a backend (%s)", name,
			   bench_backend_names());
}

/* ---- configuration ------------------------------------------------------------------ */

static int load_params(struct bench_config *cfg, const struct param_source *src,
		       const char *backend, struct rig_params *rp, char *err, size_t errlen)
{
	const struct bench_backend *be = backend_of(backend);
	int rc;

	if (!be)
		return bench_backend_check(backend, err, errlen);
	if (backend != cfg->backend) /* (a reload passes cfg's own) */
		snprintf(cfg->backend, sizeof(cfg->backend), "%s", be->name);
	if ((rc = params_load(&rig_param_table, rp, src, err, errlen)) ||
	    (rc = params_load(&ctl_param_table, &cfg->ctl, src, err, errlen)) ||
	    (rc = params_load(&loop_param_table, &cfg->loop, src, err, errlen)) ||
	    (rc = params_load(&ctl_model_param_table, &cfg->model, src, err, errlen)))
		return rc;
	if (be->needs_can_config)
		return hw_socketcan_load_config(&cfg->can, src, err, errlen);
	if (!be->needs_sim_config)
		return 0;
	if ((rc = params_load(&hw_sim_param_table, &cfg->sim, src, err, errlen)))
		return rc;
	return params_load(&plant_param_table, &cfg->plant, src, err, errlen);
}

int bench_config_load_params(struct bench_config *cfg, const struct param_source *src,
			     const char *backend, char *err, size_t errlen)
{
	struct rig_params rp;
	return load_params(cfg, src, backend, &rp, err, errlen);
}

/* The rig of the URDF's frames with the loaded rig/ parameters. */
static int build_rig(struct bench_config *cfg, const struct rig_frame *frames, int n,
		     const struct rig_body *body, const struct rig_params *rp, char *err,
		     size_t errlen)
{
	char why[256] = "";
	int rc = rig_build(&cfg->rig, frames, n, body, rp, why, sizeof(why));
	return rc ? maglev_errf(err, errlen, rc, "rig: %s", why) : 0;
}

static struct rig_frame frames[RIG_URDF_MAX_FRAMES]; /* start-up only, one thread */

/* The parameters, then the rig of the URDF: text (urdf_path NULL) or a file. */
static int load_config(struct bench_config *cfg, const char *urdf_xml, const char *frame_prefix,
		       const char *urdf_path, const struct param_source *src,
		       const char *backend, char *err, size_t errlen)
{
	struct rig_params rp;
	struct rig_body body;
	int n = 0, rc;
	char why[256] = "";

	memset(cfg, 0, sizeof(*cfg));
	if ((rc = load_params(cfg, src, backend, &rp, err, errlen)))
		return rc;
	rc = urdf_path ? rig_urdf_parse_file(urdf_path, frames, RIG_URDF_MAX_FRAMES, &n, &body,
					     why, sizeof(why))
		       : rig_urdf_parse_prefixed(urdf_xml, frame_prefix ? frame_prefix : "",
						 frames, RIG_URDF_MAX_FRAMES, &n, &body, why,
						 sizeof(why));
	if (rc)
		return maglev_errf(err, errlen, rc, "%s: %s",
				   urdf_path ? urdf_path : "robot_description", why);
	return build_rig(cfg, frames, n, &body, &rp, err, errlen);
}

int bench_config_load(struct bench_config *cfg, const char *urdf_xml, const char *frame_prefix,
		      const struct param_source *src, const char *backend, char *err,
		      size_t errlen)
{
	return load_config(cfg, urdf_xml, frame_prefix, NULL, src, backend, err, errlen);
}

int bench_config_load_file(struct bench_config *cfg, const char *urdf_path,
			   const struct param_source *src, const char *backend, char *err,
			   size_t errlen)
{
	return load_config(cfg, NULL, NULL, urdf_path, src, backend, err, errlen);
}

/* ---- the assembly ------------------------------------------------------------------- */

/* ---- plug-ins (see bench.h) ---- */

static void plugin_free(struct bench_plugin *p)
{
	if (!p->ops)
		return;
	if (p->abandoned) { /* its thread is still inside its code: left loaded, with its state */
		memset(p, 0, sizeof(*p));
		return;
	}
	plugin_unload(&p->lib); /* (nothing calls its code any more) */
	free(p->state);
	memset(p, 0, sizeof(*p));
}

/* Into the loop: the external controller's in the cycle (its calls read a mailbox, and
 * cannot block or spin), every other in a thread of its own (ctl_runner.h). */
static int add_to_loop(struct maglev_loop *lp, const struct ctl_plugin_ops *ops, void *state,
		       char *err, size_t errlen)
{
	return ops == ctl_external_ops() ? loop_plugin_add_in_cycle(lp, ops, state, err, errlen)
					 : loop_plugin_add(lp, ops, state, err, errlen);
}

int bench_plugin_find(const struct bench *b, const char *name)
{
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++)
		if (b->plugins[k].ops && strcmp(b->plugins[k].ops->name, name) == 0)
			return k;
	return -1;
}

int bench_plugin_load(struct bench *b, const char *name, const struct param_source *params,
		      bool allow_path, char *err, size_t errlen)
{
	char why[600], path[PLUGIN_PATH_MAX];
	int k = 0, rc;

	if (!allow_path && strchr(name, '/'))
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "'%.64s': a plug-in is loaded here by its name only (the "
				   "package's, or external); one of your own by path is named in "
				   "the launch (controller_plugin:=PATH)", name);
	if ((rc = plugin_resolve(name, path, sizeof(path), why, sizeof(why))))
		return maglev_errf(err, errlen, rc, "controller plug-in: %s", why);
	while (k < LOOP_PLUGINS_MAX && b->plugins[k].ops)
		k++;
	if (k == LOOP_PLUGINS_MAX)
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "%d plug-ins are loaded, the most there may be: unload one",
				   LOOP_PLUGINS_MAX);
	struct bench_plugin *p = &b->plugins[k];
	const struct ctl_plugin_ops *ops;
	if (strcmp(path, CTL_EXTERNAL_NAME) == 0) {
		ops = ctl_external_ops();
	} else {
		if ((rc = plugin_load(&p->lib, path, why, sizeof(why))))
			return maglev_errf(err, errlen, rc, "controller plug-in: %s", why);
		ops = p->lib.ops;
	}
	if (bench_plugin_find(b, ops->name) >= 0) {
		plugin_unload(&p->lib);
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "a controller plug-in named %s is loaded already", ops->name);
	}
	const size_t size = (ops->state_size + 63) / 64 * 64;
	if (!(p->state = aligned_alloc(64, size ? size : 64))) {
		plugin_unload(&p->lib);
		return maglev_errf(err, errlen, MAGLEV_ESYS, "controller plug-in %s: no memory",
				   ops->name);
	}
	memset(p->state, 0, size ? size : 64);
	const struct ctl_plugin_model m = {&b->cfg.rig, &b->model.lin, 1.0 / b->cfg.loop.rate_hz,
					   b->cfg.ctl.bandwidth_trans_hz,
					   b->cfg.ctl.bandwidth_rot_hz,
					   b->cfg.ctl.integral_limit_trans_m_s2,
					   b->cfg.ctl.integral_limit_rot_rad_s2};
	why[0] = '\0';
	if (ops->init(p->state, &m, params, why, sizeof(why))) {
		free(p->state);
		plugin_unload(&p->lib);
		memset(p, 0, sizeof(*p));
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "controller plug-in %s: %s", ops->name,
				   why[0] ? why : "its init refused, without a reason");
	}
	p->slot = -1;
	if (b->loop && (p->slot = add_to_loop(b->loop, ops, p->state, why, sizeof(why))) < 0) {
		rc = p->slot;
		free(p->state);
		plugin_unload(&p->lib);
		memset(p, 0, sizeof(*p));
		return maglev_errf(err, errlen, rc, "controller plug-in %s: %s", ops->name, why);
	}
	p->ops = ops;
	return k;
}

/* After a loop stopped: the plug-ins whose threads it had to leave inside their code. */
static void plugins_note_abandoned(struct bench *b)
{
	uint32_t seq;
	loop_plugin_select(b->loop, -1, &seq); /* (its thread stopped: at once) */
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++) {
		struct bench_plugin *p = &b->plugins[k];
		bool abandoned = false;
		if (!p->ops || p->slot < 0)
			continue;
		loop_plugin_remove(b->loop, p->slot, &abandoned);
		p->abandoned = p->abandoned || abandoned;
		p->slot = -1;
	}
}

int bench_plugin_switch(struct bench *b, const char *name, double timeout_s, char *err,
			size_t errlen)
{
	const bool own = name[0] == '\0' || strcmp(name, BENCH_PLUGIN_BUILTIN) == 0;
	const int k = own ? -1 : bench_plugin_find(b, name);
	if (!own && k < 0)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "no controller plug-in '%.64s' is loaded (load it first)", name);
	if (!b->loop)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "the bench has no loop");
	uint32_t seq;
	int rc = loop_plugin_select(b->loop, own ? -1 : b->plugins[k].slot, &seq);
	if (rc == MAGLEV_EBUSY)
		return maglev_errf(err, errlen, rc,
				   "the controller plug-in %s was given up inside its code (it "
				   "blocked), whose thread still runs: it is not started again",
				   name);
	if (rc)
		return maglev_errf(err, errlen, rc, "controller plug-in %s: not in the loop", name);
	struct timespec t0, t;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	for (;;) {
		int active;
		if (loop_plugin_selected(b->loop, seq, &active))
			return 0;
		clock_gettime(CLOCK_MONOTONIC, &t);
		if ((double)(t.tv_sec - t0.tv_sec) + 1e-9 * (double)(t.tv_nsec - t0.tv_nsec) >
		    timeout_s)
			return maglev_errf(err, errlen, MAGLEV_ETIMEDOUT,
					   "the loop did not take the switch to %s within %.1f s: it "
					   "is posted and may still be taken (controller/list says)",
					   own ? BENCH_PLUGIN_BUILTIN : name, timeout_s);
		const struct timespec ms = {0, 1000000};
		nanosleep(&ms, NULL);
	}
}

int bench_plugin_unload(struct bench *b, const char *name, char *err, size_t errlen)
{
	const int k = bench_plugin_find(b, name);
	if (k < 0)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "no controller plug-in '%.64s' is loaded", name);
	struct bench_plugin *p = &b->plugins[k];
	if (p->slot >= 0 && b->loop) {
		bool abandoned = false;
		const int rc = loop_plugin_posted(b->loop) == p->slot
				       ? MAGLEV_EBUSY
				       : loop_plugin_remove(b->loop, p->slot, &abandoned);
		if (rc == MAGLEV_EBUSY)
			return maglev_errf(err, errlen, rc,
					   "the controller plug-in %s is the one selected: switch to "
					   "another first", name);
		p->abandoned = p->abandoned || abandoned;
		p->slot = -1;
	}
	if (b->plugin_first == k)
		b->plugin_first = -1;
	plugin_free(p);
	return 0;
}

bool bench_plugin_given_up(const struct bench *b, int k)
{
	const struct bench_plugin *p = &b->plugins[k];
	return p->ops && (p->abandoned || (b->loop && p->slot >= 0 &&
					    loop_plugin_given_up(b->loop, p->slot)));
}

struct ctl_external *bench_external(struct bench *b)
{
	const int k = bench_plugin_find(b, CTL_EXTERNAL_NAME);
	return k >= 0 && b->plugins[k].ops == ctl_external_ops() ? b->plugins[k].state : NULL;
}

int bench_open(struct bench *b, const struct bench_config *cfg, char *err, size_t errlen)
{
	const struct bench_backend *be = backend_of(cfg->backend);
	char why[256] = "";
	int rc;

	memset(b, 0, sizeof(*b));
	b->cfg = *cfg;
	b->plugin_first = -1;
	if (!be)
		return bench_backend_check(cfg->backend, err, errlen);
	if (!(cfg->loop.rate_hz > 0.0))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "loop/rate_hz: must be > 0");
	/* the simulated rig first when it is the backend: a field plant's tables serve the
	 * controller's model too (the same rig and layering; about 1 s saved) */
	if (be->open == open_sim && (rc = open_sim(b, why, sizeof(why)))) {
		bench_close(b);
		return maglev_errf(err, errlen, rc, "sim backend: %s", why);
	}
	/* the field plant's tables, and its linearisation at the nominal pose (field_rig_
	 * linearise(tables, 0, 1e-6), the call the model would make), serve the model when its
	 * magnets are modelled alike */
	const bool field_plant = b->plant_open && b->plant.kind == PLANT_FIELD;
	/* a calibration's coil scales: the model's own tables, scaled */
	b->cfg.model.calibrated = b->cfg.calib.loaded;
	for (int j = 0; j < MAGLEV_MAX_COILS; j++)
		b->cfg.model.coil_scale[j] = b->cfg.calib.loaded ? b->cfg.calib.coil_accel_scale[j] : 1.0;
	b->cfg.model.stiffness_scale = b->cfg.calib.loaded ? b->cfg.calib.stiffness_scale : 1.0;
	for (int i = 0; i < 3; i++)
		b->cfg.model.com_offset_m[i] = b->cfg.calib.loaded ? b->cfg.calib.com_offset_m[i] : 0.0;
	if ((rc = ctl_model_build(&b->model, &b->cfg.rig, &b->cfg.model,
				  b->plant_open ? b->plant.field : NULL,
				  field_plant ? &b->plant.lin : NULL, why, sizeof(why)))) {
		bench_close(b);
		return maglev_errf(err, errlen, rc, "model: %s", why);
	}
	/* the operating point's heat: every bias must settle below the insulation class (the
	 * paper's model, at the paper's biases, needs the cooling of config/paper_cooling.yaml,
	 * which bench_store_plant() and the launch files load with it) */
	char heat[320] = "";
	if ((rc = model_bias_heat_check(&b->cfg.rig, &b->model.lin, heat, sizeof(heat)))) {
		const bool paper = b->model.kind == CTL_MODEL_PAPER;
		const bool configured = b->cfg.rig.params.operating_point != RIG_OP_LEAST_DISSIPATION;
		bench_close(b);
		return maglev_errf(err, errlen, rc, "model: %s%s", heat,
				   paper ? " (the paper's model runs at the paper's biases: they need "
					   "forced cooling, which config/paper_cooling.yaml gives the "
					   "simulated rig; a real one only if it has it)"
				   : configured ? " (rig/operating_point: least_dissipation carries the "
						  "weight with the least heat)"
						: "");
	}
	if (be->open != open_sim && (rc = be->open(b, why, sizeof(why)))) {
		bench_close(b);
		return maglev_errf(err, errlen, rc, "%s backend: %s", be->name, why);
	}
	if (b->plant_open && b->plant.kind != b->model.kind)
		snprintf(b->note, sizeof(b->note),
			 "the simulated plant is '%s' but the controller is designed on the '%s' "
			 "model (ctl_model/model): set both (the launch argument plant, the tools' "
			 "--plant) unless that is the study",
			 plant_kind_name(b->plant.kind), ctl_model_kind_name(b->model.kind));
	/* a bias that settles below the class but above the landing threshold is accepted, yet
	 * every long enough hold ends in an over-temperature landing: say so */
	{
		const struct winding_params *wp = &b->cfg.rig.params.winding;
		const double land_c = wp->insulation_max_c - b->cfg.ctl.coil_temp_margin_k;
		double hot_c = -1e300, t, p;
		int hot = -1;
		for (int j = 0; j < b->cfg.rig.n_coils; j++)
			if (!winding_steady_state(&b->cfg.rig.winding[b->cfg.rig.coil[j].kind], wp,
						  b->model.lin.bias_a[j], &t, &p) &&
			    t > hot_c)
				hot_c = t, hot = j;
		const size_t at = strlen(b->note);
		if (hot >= 0 && hot_c >= land_c)
			snprintf(b->note + at, sizeof(b->note) - at,
				 "%s%s's %.3f A bias settles at %.1f C, above the landing threshold "
				 "%.1f C (the insulation's %.0f C less controller/coil_temp_margin_k): "
				 "a long hold will land for over-temperature",
				 at ? "; " : "", b->cfg.rig.coil[hot].name, b->model.lin.bias_a[hot],
				 hot_c, land_c, wp->insulation_max_c);
	}

	if (cfg->wrap_hw && !(b->hw = cfg->wrap_hw(b->hw, cfg->wrap_ctx))) {
		bench_close(b);
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "bench: wrap_hw gave no backend");
	}
	if (cfg->plugin_path[0]) {
		if ((rc = bench_plugin_load(b, cfg->plugin_path, cfg->plugin_params, true, err,
					    errlen)) < 0) {
			bench_close(b);
			return rc;
		}
		b->plugin_first = rc;
	}
	if ((rc = bench_restart_loop(b, err, errlen))) {
		bench_close(b);
		return rc;
	}
	return 0;
}

int bench_store_plant(struct params_store *st, const char *dir, const char *plant, char *err,
		      size_t errlen)
{
	if (strcmp(plant, "paper") && strcmp(plant, "field"))
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "'%.32s' is not a plant (paper or field)",
				   plant);
	if (params_store_set(st, "sim/plant", plant) || params_store_set(st, "ctl_model/model", plant))
		return maglev_errf(err, errlen, MAGLEV_ERANGE, "the parameter store is full");
	if (strcmp(plant, "paper"))
		return 0;
	char path[1024];
	snprintf(path, sizeof(path), "%s/config/paper_cooling.yaml", dir);
	return params_store_load_yaml(st, path, "", err, errlen);
}

int bench_restart_loop(struct bench *b, char *err, size_t errlen)
{
	if (b->loop) {
		loop_stop(b->loop);
		plugins_note_abandoned(b);
		loop_destroy(b->loop);
	}
	b->loop = NULL;
	const struct bench_plugin *first = b->plugin_first >= 0 ? &b->plugins[b->plugin_first] : NULL;
	if (first && first->abandoned)
		return maglev_errf(err, errlen, MAGLEV_EBUSY,
				   "the controller plug-in %s was given up inside its code, whose "
				   "thread still runs: not started again", first->ops->name);
	struct loop_parts parts = {
		.hw = b->hw,
		.rig = &b->cfg.rig,
		.lin = &b->model.lin,
		.ctl = b->cfg.ctl,
		.wmap = ctl_model_wmap(&b->model),
		.rec = b->cfg.rec,
		.gap_gain = b->cfg.calib.loaded ? b->cfg.calib.sensor_gain : NULL,
		.gap_offset_m = b->cfg.calib.loaded ? b->cfg.calib.sensor_offset_m : NULL,
	};
	int rc = loop_create(&b->loop, &parts, &b->cfg.loop, err, errlen);
	for (int k = 0; rc == 0 && k < LOOP_PLUGINS_MAX; k++) {
		struct bench_plugin *p = &b->plugins[k];
		if (!p->ops || p->abandoned)
			continue;
		char why[160];
		if ((p->slot = add_to_loop(b->loop, p->ops, p->state, why, sizeof(why))) < 0)
			rc = maglev_errf(err, errlen, p->slot, "controller plug-in %s: %s",
					 p->ops->name, why);
	}
	uint32_t seq;
	if (rc == 0 && first)
		rc = loop_plugin_select(b->loop, first->slot, &seq);
	return rc;
}

void bench_close(struct bench *b)
{
	if (b->loop) {
		loop_stop(b->loop); /* stops the thread; the backend is stopped safely */
		plugins_note_abandoned(b);
		loop_destroy(b->loop);
		b->loop = NULL;
	}
	if (b->can) {
		hw_socketcan_destroy(b->can);
		b->can = NULL;
	}
	if (b->sim_open) {
		hw_close(&b->sim.hw);
		b->sim_open = false;
	}
	if (b->plant_open) {
		plant_close(&b->plant);
		b->plant_open = false;
	}
	b->hw = NULL;
	ctl_model_free(&b->model);
	for (int k = 0; k < LOOP_PLUGINS_MAX; k++)
		plugin_free(&b->plugins[k]); /* (after the loop: nothing calls their code) */
}

struct hw_sim *bench_sim(struct bench *b)
{
	return b->sim_open ? &b->sim : NULL;
}

struct plant *bench_plant(struct bench *b)
{
	return b->plant_open ? &b->plant : NULL;
}

int bench_sim_faults(struct bench *b, const struct sim_faults *f, char *err, size_t errlen)
{
	if (!b->sim_open)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "faults can be injected into the simulated rig only (backend %s)",
				   b->cfg.backend[0] ? b->cfg.backend : "none");
	return hw_sim_post_faults(&b->sim, f, err, errlen);
}

int bench_start(struct bench *b, char *err, size_t errlen, char *warn, size_t warnlen)
{
	const int rc = loop_start(b->loop);
	if (warnlen)
		warn[0] = '\0';
	if (rc == MAGLEV_EINVAL)
		return maglev_errf(err, errlen, rc,
				   "loop/cpu: CPU %d is not a CPU of this machine the loop may run on",
				   b->cfg.loop.cpu);
	if (rc)
		return maglev_errf(err, errlen, rc, "loop: could not start its thread");
	bool rt = false, locked = false;
	loop_realtime(b->loop, &rt, &locked);
	const bool no_rt = !rt && b->cfg.loop.rt_priority > 0;
	const bool no_lock = !locked && b->cfg.loop.lock_memory;
	snprintf(warn, warnlen, "%s%s%s",
		 no_rt ? "real-time scheduling (SCHED_FIFO) was not granted: the loop runs with "
			 "normal priority (see README.md, Real-time)"
		       : "",
		 no_rt && no_lock ? "; " : "",
		 no_lock ? "mlockall failed: the loop's memory may be paged out" : "");
	return 0;
}

void bench_config_error(const char *err, const char *ns, char *out, size_t outlen)
{
	const bool param = strncmp(err, "robot_description", 17) != 0 && strncmp(err, "rig: ", 5) != 0;
	if (param)
		snprintf(out, outlen, "parameter %s/%s", ns, err);
	else
		snprintf(out, outlen, "%s", err);
}

bool bench_describe(const struct bench *b, int i, char *buf, size_t len)
{
	const struct field_poly *fp = b->plant_open ? b->plant.poly : NULL;

	if (fp && i-- == 0) {
		snprintf(buf, len,
			 "field plant forces as degree-%d pose polynomials, fitted to the tables: RMS "
			 "error %.2g, largest %.3g N/A, %.3g N at the bias currents",
			 fp->degree, fp->fit.rms_rel, fp->fit.max_force_n_per_a, fp->fit.max_wrench_n);
		return true;
	}
	if (b->can && i-- == 0) {
		snprintf(buf, len, "socketcan backend on %s, %s layout, bus load %.1f %%",
			 b->cfg.can.interface, can_layout_name(b->cfg.can.layout),
			 100.0 * hw_socketcan_bus_load(b->can));
		return true;
	}
	return false;
}

void bench_summary(const struct bench *b, char *buf, size_t len)
{
	snprintf(buf, len, "%d coils, %d gap sensors, loop %.0f Hz, backend %s%s%s, controller model %s",
		 b->cfg.rig.n_coils, b->cfg.rig.n_sensors, b->cfg.loop.rate_hz, b->cfg.backend,
		 b->plant_open ? ", plant " : "", b->plant_open ? plant_kind_name(b->plant.kind) : "",
		 ctl_model_kind_name(b->model.kind));
	const size_t at = strlen(buf);
	const struct bench_plugin *p = b->plugin_first >= 0 ? &b->plugins[b->plugin_first] : NULL;
	if (p && at < len)
		snprintf(buf + at, len - at, ", the hold the plug-in %s's (%s)", p->ops->name,
			 p->lib.path[0] ? p->lib.path : "the bench's topic-driven one");
}
