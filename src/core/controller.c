/* controller.c - modes, six-axis feedback and allocation (see controller.h). */
#include "maglev/controller.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/ctl_runner.h"
#include "maglev/field_poly.h"
#include "maglev/linalg.h"

enum {
	PHASE_RAMP = 0, /* lift-off: currents ramping in; landing: ramping out */
	PHASE_MOVE,     /* lift-off: rising; landing: descending */
	PHASE_DWELL,    /* landing: resting on the pads before the ramp-out */
	PHASE_DROP,     /* landing without a pose: currents ramped out open loop */
};

static const char *const mode_names[] = {"idle", "liftoff", "hold", "landing"};

const char *ctl_mode_name(int mode)
{
	return (mode >= 0 && mode < (int)MAGLEV_ARRAY_SIZE(mode_names)) ? mode_names[mode]
									 : "unknown";
}


/* Gains, integral limits and move limits from c->cfg: the triple pole at each axis's
 * bandwidth unless a gain is overridden. RT-safe (ctl_tune calls it in the cycle). */
static void set_gains(struct controller *c)
{
	const struct ctl_config *cfg = &c->cfg;

	for (int a = 0; a < AX_COUNT; a++) {
		bool trans = a < 3;
		double w = 2.0 * MAGLEV_PI * (trans ? cfg->bandwidth_trans_hz : cfg->bandwidth_rot_hz);
		c->pid.kp[a] = cfg->kp_override[a] > 0.0 ? cfg->kp_override[a] : 3.0 * w * w;
		c->pid.kd[a] = cfg->kd_override[a] > 0.0 ? cfg->kd_override[a] : 3.0 * w;
		c->pid.ki[a] = cfg->ki_override[a] > 0.0 ? cfg->ki_override[a] : w * w * w;
		c->pid.int_limit[a] =
			(trans ? cfg->integral_limit_trans_m_s2 : cfg->integral_limit_rot_rad_s2) /
			c->pid.ki[a];
		c->lim.speed[a] = trans ? cfg->speed_trans_m_s : cfg->speed_rot_rad_s;
		c->lim.accel[a] = trans ? cfg->accel_trans_m_s2 : cfg->accel_rot_rad_s2;
		c->lim.jerk[a] = trans ? cfg->jerk_trans_m_s3 : cfg->jerk_rot_rad_s3;
		/* the lift-off's limits are the moves' in a larger box (take_request) */
		c->liftoff_lim.speed[a] = c->lim.speed[a];
		c->liftoff_lim.accel[a] = c->lim.accel[a];
		c->liftoff_lim.jerk[a] = c->lim.jerk[a];
	}
}

/* The workspace as a box: where the reference may go in hold. Start-up only. */
static void set_box(struct traj_limits *lim, const struct ctl_config *cfg)
{
	for (int a = 0; a < AX_COUNT; a++) {
		double w = a < 3 ? cfg->workspace_trans_m : cfg->workspace_rot_rad;
		lim->pos_min[a] = -w;
		lim->pos_max[a] = w;
	}
}

/* lim's box grown to take in other's and the height z_m. RT-safe. */
static void widen_box(struct traj_limits *lim, const struct traj_limits *other, double z_m)
{
	for (int a = 0; a < AX_COUNT; a++) {
		lim->pos_min[a] = fmin(lim->pos_min[a], other->pos_min[a]);
		lim->pos_max[a] = fmax(lim->pos_max[a], other->pos_max[a]);
	}
	lim->pos_min[AX_Z] = fmin(lim->pos_min[AX_Z], z_m);
	lim->pos_max[AX_Z] = fmax(lim->pos_max[AX_Z], z_m);
}

/* The safe bounds of what may be tuned while running: a bandwidth high enough to hold the
 * unstable modes with margin and at most 1/20 of the loop rate (as at start-up), move
 * limits up to twice the defaults, tracking limits no looser than 1 mm / 20 mrad. */
const struct ctl_tuning_bound ctl_tuning_bounds[CTL_TUNING_COUNT] = {
	{"bandwidth_trans_hz", 5.0, 40.0, "Hz"},
	{"bandwidth_rot_hz", 5.0, 40.0, "Hz"},
	{"speed_trans_m_s", 1e-4, 0.05, "m/s"},
	{"speed_rot_rad_s", 1e-3, 1.0, "rad/s"},
	{"accel_trans_m_s2", 0.01, 2.0, "m/s^2"},
	{"accel_rot_rad_s2", 0.1, 40.0, "rad/s^2"},
	{"jerk_trans_m_s3", 1.0, 200.0, "m/s^3"},
	{"jerk_rot_rad_s3", 10.0, 4000.0, "rad/s^3"},
	{"max_error_trans_m", 1e-5, 1e-3, "m"},
	{"max_error_rot_rad", 1e-4, 0.02, "rad"},
};

void ctl_tuning_from_config(const struct ctl_config *cfg, struct ctl_tuning *t)
{
	const double v[CTL_TUNING_COUNT] = {
		cfg->bandwidth_trans_hz, cfg->bandwidth_rot_hz, cfg->speed_trans_m_s,
		cfg->speed_rot_rad_s,    cfg->accel_trans_m_s2, cfg->accel_rot_rad_s2,
		cfg->jerk_trans_m_s3,    cfg->jerk_rot_rad_s3,  cfg->max_error_trans_m,
		cfg->max_error_rot_rad,
	};
	memcpy(t->value, v, sizeof(t->value));
}

int ctl_tuning_check(const struct ctl_tuning *t, double dt_s, char *err, size_t errlen)
{
	for (int k = 0; k < CTL_TUNING_COUNT; k++) {
		const struct ctl_tuning_bound *b = &ctl_tuning_bounds[k];
		double hi = b->max;
		if (k <= CTL_TUNE_BANDWIDTH_ROT && 0.05 / dt_s < hi)
			hi = 0.05 / dt_s; /* 1/20 of the loop rate */
		if (!(t->value[k] >= b->min && t->value[k] <= hi)) {
			if (err)
				snprintf(err, errlen, "%s = %g %s: outside the safe range %g .. %g %s",
					 b->name, t->value[k], b->unit, b->min, hi, b->unit);
			return MAGLEV_ERANGE;
		}
	}
	return 0;
}

void ctl_tune(struct controller *c, const struct ctl_tuning *t)
{
	double ki_old[AX_COUNT];
	struct ctl_config *cfg = &c->cfg;

	if (ctl_tuning_check(t, c->dt_s, NULL, 0))
		return; /* the caller checked; never apply what is out of bounds */
	memcpy(ki_old, c->pid.ki, sizeof(ki_old));
	cfg->bandwidth_trans_hz = t->value[CTL_TUNE_BANDWIDTH_TRANS];
	cfg->bandwidth_rot_hz = t->value[CTL_TUNE_BANDWIDTH_ROT];
	cfg->speed_trans_m_s = t->value[CTL_TUNE_SPEED_TRANS];
	cfg->speed_rot_rad_s = t->value[CTL_TUNE_SPEED_ROT];
	cfg->accel_trans_m_s2 = t->value[CTL_TUNE_ACCEL_TRANS];
	cfg->accel_rot_rad_s2 = t->value[CTL_TUNE_ACCEL_ROT];
	cfg->jerk_trans_m_s3 = t->value[CTL_TUNE_JERK_TRANS];
	cfg->jerk_rot_rad_s3 = t->value[CTL_TUNE_JERK_ROT];
	cfg->max_error_trans_m = t->value[CTL_TUNE_MAX_ERROR_TRANS];
	cfg->max_error_rot_rad = t->value[CTL_TUNE_MAX_ERROR_ROT];
	set_gains(c);
	/* bumpless: the integral action ki * int(e) is what it was */
	for (int a = 0; a < AX_COUNT; a++)
		c->pid.integ[a] *= ki_old[a] / c->pid.ki[a];
}



int ctl_init(struct controller *c, const struct ctl_config *cfg, const struct rig *rig,
	     const struct lin_model *lin, double dt_s, char *err, size_t errlen)
{
	int rc;

	memset(c, 0, sizeof(*c));
	if (!(dt_s > 0.0)) {
		snprintf(err, errlen, "controller: loop period must be > 0");
		return MAGLEV_EINVAL;
	}
	/* The loop delays the current by up to a period and the observer lags; keep the
	 * bandwidth well below the loop rate. */
	if (cfg->bandwidth_trans_hz * dt_s > 0.05 || cfg->bandwidth_rot_hz * dt_s > 0.05) {
		snprintf(err, errlen,
			 "controller/bandwidth_*_hz: must be below 1/20 of the loop rate (%.0f Hz)",
			 0.05 / dt_s);
		return MAGLEV_ERANGE;
	}
	c->cfg = *cfg;
	c->lin = lin;
	c->rig = rig;
	c->dt_s = dt_s;
	rc = alloc_init(&c->alloc, lin, 0);
	c->alloc_linear = true;
	if (rc) {
		snprintf(err, errlen, "controller: the coils cannot produce every wrench");
		return rc;
	}
	c->landed_z_m = model_landed_z_m(rig);
	c->lim.min_duration_s = 0.05;
	set_box(&c->lim, cfg);
	c->liftoff_lim = c->lim;
	set_gains(c);
	for (int a = 0; a < AX_COUNT; a++) { /* the law's model: decoupled axes */
		c->pid.inertia[a] = lin->inertia[a];
		c->pid.damping[a] = lin->damping[a];
	}
	for (int a = 0; a < AX_COUNT; a++) {
		/* overridden gains obey the same bound as the bandwidths: the triple pole's
		 * bandwidth each gain would stand for */
		double w_eq = fmax(c->pid.kd[a] / 3.0,
				   fmax(sqrt(c->pid.kp[a] / 3.0), cbrt(c->pid.ki[a])));
		if (w_eq / (2.0 * MAGLEV_PI) * dt_s > 0.05)
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "controller/gains/*_%s: gains of a %.0f Hz loop, above 1/20 "
					   "of the loop rate (%.0f Hz)",
					   maglev_axis_name(a), w_eq / (2.0 * MAGLEV_PI), 0.05 / dt_s);
	}
	c->landing_lim = c->lim;
	c->landing_lim.speed[AX_Z] = cfg->landing_speed_m_s;
	c->landing_lim.min_duration_s = 0.1;
	/* the landing goes below the workspace, to its target in the pads */
	widen_box(&c->landing_lim, &c->lim, c->landed_z_m - cfg->landing_press_m);
	c->lost_landing_lim = c->landing_lim;
	c->lost_landing_lim.speed[AX_Z] = cfg->landing_lost_speed_m_s;
	/* The landing reference must reach the pads slower than the touchdown limit, from any
	 * height it can start at (the nearer, the faster it arrives: shorter moves are not
	 * slower in proportion), for both kinds of landing. Start-up only. */
	for (int kind = 0; kind < 2; kind++) {
		const struct traj_limits *lim = kind ? &c->lost_landing_lim : &c->landing_lim;
		double v_contact = ctl_landing_contact_speed(c, lim, cfg->workspace_trans_m);
		if (!(v_contact <= cfg->touchdown_speed_max_m_s))
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "controller/%s: the landing reaches the pads at up to "
					   "%.3g m/s, above touchdown_speed_max_m_s (%.3g m/s)",
					   kind ? "landing_lost_speed_m_s" : "landing_speed_m_s",
					   v_contact, cfg->touchdown_speed_max_m_s);
	}
	/* an over-temperature lands on a prediction coil_temp_horizon_s ahead: the horizon
	 * must cover the longest landing, or a coil heating at today's rate passes the class
	 * before the currents are off */
	const double t_land = ctl_landing_time_max_s(c);
	if (!(cfg->coil_temp_horizon_s >= t_land))
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "controller/coil_temp_horizon_s: %.3g s is shorter than the longest "
				   "landing, %.3g s (from the workspace's corner at landing_speed_m_s, "
				   "landed_dwell_s and the ramp-out, liftoff_ramp_s): an over-"
				   "temperature must land within its prediction",
				   cfg->coil_temp_horizon_s, t_land);
	/* the coils cool towards the ambient: a lift-off threshold at or below it could never
	 * be reached again after a landing */
	{
		const struct winding_params *wp = &rig->params.winding;
		const double liftoff = wp->insulation_max_c - 2.0 * cfg->coil_temp_margin_k;
		if (!(liftoff > wp->ambient_c))
			return maglev_errf(err, errlen, MAGLEV_ERANGE,
					   "controller/coil_temp_margin_k: %.3g K puts the lift-off "
					   "threshold (the insulation's %.1f C less twice the margin) at "
					   "%.1f C, not above the ambient %.1f C: the coils never cool "
					   "below it, so the bench could never lift off again",
					   cfg->coil_temp_margin_k, wp->insulation_max_c, liftoff,
					   wp->ambient_c);
	}
	/* the envelope's speed must leave room for the moves' own (and their tracking) */
	if (!(cfg->envelope_speed_trans_m_s >= 1.5 * cfg->speed_trans_m_s &&
	      cfg->envelope_speed_rot_rad_s >= 1.5 * cfg->speed_rot_rad_s))
		return maglev_errf(err, errlen, MAGLEV_ERANGE,
				   "controller/envelope_speed_*: must be at least 1.5 x the move "
				   "speed (speed_trans_m_s %.3g m/s, speed_rot_rad_s %.3g rad/s)",
				   cfg->speed_trans_m_s, cfg->speed_rot_rad_s);
	c->mode = CTL_IDLE;
	traj_hold(&c->traj, 0.0, c->goal);
	return 0;
}

double ctl_landing_contact_speed(const struct controller *c, const struct traj_limits *lim,
				 double z_top_m)
{
	double worst = 0.0, target[AX_COUNT] = {0}, zero[AX_COUNT] = {0};

	target[AX_Z] = c->landed_z_m - c->cfg.landing_press_m;
	for (int h = 1; h <= 40; h++) {
		double start[AX_COUNT] = {0}, p[AX_COUNT], v[AX_COUNT], a[AX_COUNT];
		struct traj tr;
		struct traj_limits l = *lim;
		start[AX_Z] = c->landed_z_m + (z_top_m - c->landed_z_m) * h / 40.0;
		widen_box(&l, lim, start[AX_Z]);
		traj_hold(&tr, 0.0, start);
		traj_start(&tr, 0.0, start, zero, zero, target, &l);
		for (int k = 0; k <= 4000; k++) { /* the first sample at or below the pads */
			traj_sample(&tr, tr.duration_s * k / 4000.0, p, v, a);
			if (p[AX_Z] <= c->landed_z_m) {
				worst = fmax(worst, fabs(v[AX_Z]));
				break;
			}
		}
	}
	return worst;
}

double ctl_landing_time_max_s(const struct controller *c)
{
	/* from the workspace's corner (every axis at its end) to the landed pose, then the
	 * dwell and the ramp-out */
	double start[AX_COUNT], target[AX_COUNT] = {0}, zero[AX_COUNT] = {0};
	struct traj tr;
	struct traj_limits l = c->landing_lim;
	for (int a = 0; a < AX_COUNT; a++)
		start[a] = a < 3 ? c->cfg.workspace_trans_m : c->cfg.workspace_rot_rad;
	target[AX_Z] = c->landed_z_m - c->cfg.landing_press_m;
	widen_box(&l, &c->landing_lim, start[AX_Z]);
	traj_hold(&tr, 0.0, start);
	traj_start(&tr, 0.0, start, zero, zero, target, &l);
	return tr.duration_s + c->cfg.landed_dwell_s + c->cfg.liftoff_ramp_s;
}

void ctl_set_wrench_map(struct controller *c, struct field_poly *wmap)
{
	c->wmap = wmap;
	c->wmap_valid = false;
}

/* W(q) at the estimated pose into W, and the allocator's P for it: evaluated again only
 * when the pose has left the reuse box around the last evaluation (in hold: hardly ever;
 * in a move: every few cycles). False outside the map's box (or no map, or a singular
 * W). RT-safe. */
static bool wmap_at(struct controller *c, const double q[AX_COUNT],
		    double W[AX_COUNT][MAGLEV_MAX_COILS])
{
	if (!c->wmap)
		return false;
	bool near = c->wmap_valid;
	for (int a = 0; near && a < AX_COUNT; a++)
		near = fabs(q[a] - c->wmap_q[a]) <=
		       (a < 3 ? CTL_WMAP_REUSE_TRANS_M : CTL_WMAP_REUSE_ROT_RAD);
	if (near) {
		memcpy(W, c->wmap_W, sizeof(c->wmap_W));
		return true;
	}
	c->wmap_valid = false;
	c->wmap_evals++;
	if (!field_poly_matrix(c->wmap, q, W) || alloc_update(&c->alloc, W) != 0)
		return false;
	memcpy(c->wmap_W, W, sizeof(c->wmap_W));
	memcpy(c->wmap_q, q, sizeof(c->wmap_q));
	c->wmap_valid = true;
	return true;
}

static void enter(struct controller *c, enum ctl_mode mode, int phase, double t_s)
{
	c->mode = mode;
	c->phase = phase;
	c->t_phase_s = t_s;
}

/* A new move starts from where the reference is at t_s, so it continues without a jump. */
static void move_to(struct controller *c, double t_s, const double goal[AX_COUNT],
		    const struct traj_limits *lim)
{
	struct traj_limits l = *lim;

	traj_sample(&c->traj, t_s, c->ref, c->ref_v, c->ref_a);
	/* a released axis is where the magnets have taken it, not at its old reference: the
	 * move (a landing after a fault, say) starts there */
	for (int a = 0; a < AX_COUNT; a++)
		if ((c->released & (1u << a)) && c->est_now && c->est_now->valid) {
			c->ref[a] = c->est_now->q[a];
			c->ref_v[a] = c->est_now->v[a];
			c->ref_a[a] = 0.0;
		}
	traj_start(&c->traj, t_s, c->ref, c->ref_v, c->ref_a, goal, &l);
}

static void start_landing_with(struct controller *c, double t_s,
			       const struct traj_limits *lim)
{
	double target[AX_COUNT] = {0};
	struct traj_limits l = *lim;

	if (c->mode == CTL_IDLE || c->mode == CTL_LANDING)
		return;
	target[AX_Z] = c->landed_z_m - c->cfg.landing_press_m;
	/* from anywhere a lift-off or a hold can be */
	widen_box(&l, &c->liftoff_lim, target[AX_Z]);
	move_to(c, t_s, target, &l);
	memset(c->pid.integ, 0, sizeof(c->pid.integ));
	enter(c, CTL_LANDING, PHASE_MOVE, t_s);
}

static void start_landing(struct controller *c, double t_s)
{
	start_landing_with(c, t_s, &c->landing_lim);
}

static void take_request(struct controller *c, double t_s, const struct est_state *est,
			 const struct ctl_command *cmd)
{
	if (cmd->request_seq == c->last_request_seq)
		return;
	c->last_request_seq = cmd->request_seq;
	switch (cmd->request) {
	case CTL_REQ_LEVITATE:
		if (c->faults || !est->valid || c->mode != CTL_IDLE ||
		    !(c->coil_temp_now_c < ctl_coil_temp_liftoff_c(c))) {
			c->requests_refused++;
			break;
		}
		memcpy(c->ref, est->q, sizeof(c->ref));
		traj_hold(&c->traj, t_s, c->ref);
		/* the lift-off rises from the landed pose, below the workspace */
		c->liftoff_lim = c->lim;
		for (int a = 0; a < AX_COUNT; a++) {
			c->liftoff_lim.pos_min[a] = fmin(c->lim.pos_min[a], est->q[a]);
			c->liftoff_lim.pos_max[a] = fmax(c->lim.pos_max[a], est->q[a]);
		}
		memset(c->pid.integ, 0, sizeof(c->pid.integ));
		c->gain = 0.0;
		enter(c, CTL_LIFTOFF, PHASE_RAMP, t_s);
		break;
	case CTL_REQ_LAND:
		if (c->mode == CTL_IDLE || c->mode == CTL_LANDING)
			c->requests_refused++;
		else
			start_landing(c, t_s);
		break;
	case CTL_REQ_ESTOP:
		c->faults |= CTL_FAULT_ESTOP;
		break;
	case CTL_REQ_RESET:
		/* Clearing a fault resets integrators and holds the reference where it is. */
		c->faults = 0;
		memset(c->pid.integ, 0, sizeof(c->pid.integ));
		break;
	default:
		c->requests_refused++;
		break;
	}
}

static void take_goal(struct controller *c, double t_s, const struct ctl_command *cmd)
{
	if (cmd->goal_seq == c->last_goal_seq)
		return;
	c->last_goal_seq = cmd->goal_seq;
	if (ctl_goal_check(&c->cfg, cmd->goal, NULL) != 0) {
		c->goals_rejected++;
		return;
	}
	if (c->released) { /* free vibration: no goal moves the held axes meanwhile, nor sets
			    * where a released axis is taken back to (MoveTo refuses it too) */
		c->goals_rejected++;
		return;
	}
	if (!(model_pad_gap_min_m(c->rig, cmd->goal, NULL) >= c->cfg.pad_clearance_m)) {
		c->goals_rejected++; /* (the node says why: Bench::resolve_goal) */
		c->goals_near_pads++;
		return;
	}
	c->goals_accepted++;
	/* the goal it has already (within 1e-9 m or rad): the move goes on */
	bool same = true;
	for (int a = 0; a < AX_COUNT; a++)
		same = same && fabs(cmd->goal[a] - c->goal[a]) <= 1e-9;
	if (same) {
		c->goals_repeated++;
		return;
	}
	memcpy(c->goal, cmd->goal, sizeof(c->goal));
	if (c->mode == CTL_HOLD)
		move_to(c, t_s, c->goal, &c->lim);
	else if (c->mode == CTL_LIFTOFF && c->phase == PHASE_MOVE)
		move_to(c, t_s, c->goal, &c->liftoff_lim);
}

static double smoothstep(double x)
{
	if (x <= 0.0)
		return 0.0;
	if (x >= 1.0)
		return 1.0;
	return x * x * (3.0 - 2.0 * x);
}

/* Advance the mode machine and the gain ramp; may change the reference. */
static void update_mode(struct controller *c, double t_s, const struct est_state *est)
{
	double dt = t_s - c->t_phase_s;

	switch (c->mode) {
	case CTL_IDLE:
		c->gain = 0.0;
		break;
	case CTL_LIFTOFF:
		if (c->phase == PHASE_RAMP) {
			c->gain = smoothstep(dt / c->cfg.liftoff_ramp_s);
			if (dt >= c->cfg.liftoff_ramp_s) {
				c->gain = 1.0;
				move_to(c, t_s, c->goal, &c->liftoff_lim);
				enter(c, CTL_LIFTOFF, PHASE_MOVE, t_s);
			}
		} else if (traj_done(&c->traj, t_s)) {
			enter(c, CTL_HOLD, 0, t_s);
		}
		break;
	case CTL_HOLD:
		break;
	case CTL_LANDING:
		if (c->phase == PHASE_MOVE && traj_done(&c->traj, t_s)) {
			enter(c, CTL_LANDING, PHASE_DWELL, t_s);
		} else if (c->phase == PHASE_DWELL && dt >= c->cfg.landed_dwell_s) {
			c->gain_ramp_from = c->gain; /* < 1 if the lift-off was interrupted */
			enter(c, CTL_LANDING, PHASE_RAMP, t_s);
		} else if (c->phase == PHASE_RAMP) {
			c->gain = c->gain_ramp_from * (1.0 - smoothstep(dt / c->cfg.liftoff_ramp_s));
			if (dt >= c->cfg.liftoff_ramp_s) {
				c->gain = 0.0;
				memcpy(c->ref, est->q, sizeof(c->ref));
				traj_hold(&c->traj, t_s, c->ref);
				enter(c, CTL_IDLE, 0, t_s);
			}
		}
		break;
	}
}

/* The envelope on the estimated state, every cycle in hold (also on released axes) and
 * while rising: the pose within the box (the workspace; the lift-off's while rising) plus
 * the margin, the speed within the envelope's. Beyond either latches an envelope fault;
 * the next cycle lands. RT-safe. */
static void check_envelope(struct controller *c, const struct est_state *est)
{
	const struct traj_limits *box;
	uint32_t out = 0;

	if (c->mode == CTL_HOLD)
		box = &c->lim;
	else if (c->mode == CTL_LIFTOFF && c->phase == PHASE_MOVE)
		box = &c->liftoff_lim;
	else
		box = NULL;
	for (int a = 0; box && est->valid && a < AX_COUNT; a++) {
		bool trans = a < 3;
		double m = trans ? c->cfg.envelope_margin_trans_m : c->cfg.envelope_margin_rot_rad;
		double vmax = trans ? c->cfg.envelope_speed_trans_m_s : c->cfg.envelope_speed_rot_rad_s;
		if (!(est->q[a] >= box->pos_min[a] - m && est->q[a] <= box->pos_max[a] + m &&
		      fabs(est->v[a]) <= vmax))
			out |= 1u << a;
	}
	/* outside for longer than envelope_persist_s: one stale or late reading makes the
	 * observer's velocity jump for a cycle, the platform does not */
	c->envelope_out_s = out ? c->envelope_out_s + c->dt_s : 0.0;
	if (out && c->envelope_out_s > c->cfg.envelope_persist_s + 1e-12) {
		if (!(c->faults & CTL_FAULT_ENVELOPE))
			c->envelope_axis = out;
		c->faults |= CTL_FAULT_ENVELOPE;
	}
}

void ctl_coil_temps(struct controller *c, double hottest_now_c, double predicted_c, int coil)
{
	c->coil_temp_now_c = hottest_now_c;
	c->coil_temp_pred_c = predicted_c;
	c->coil_temp_coil = coil;
}

double ctl_coil_temp_land_c(const struct controller *c)
{
	return c->rig->params.winding.insulation_max_c - c->cfg.coil_temp_margin_k;
}

double ctl_coil_temp_liftoff_c(const struct controller *c)
{
	return c->rig->params.winding.insulation_max_c - 2.0 * c->cfg.coil_temp_margin_k;
}

static bool integrating(const struct controller *c)
{
	if (c->saturated)
		return false;
	return c->mode == CTL_HOLD || (c->mode == CTL_LIFTOFF && c->phase == PHASE_MOVE);
}

/* The mode logic of one step: the command's request, goal and release, the faults of this
 * cycle, the mode machine. Returns the axes released for this cycle's feedback, or -1 when
 * the mode's output is already in out (idle: coils off; a drop: the open-loop ramp-out)
 * and there is no feedback to compute. RT-safe. */
static int64_t step_mode(struct controller *c, double t_s, const struct est_state *est,
			 const struct ctl_command *cmd, bool backend_ok, struct hw_command *out)
{
	const struct lin_model *m = c->lin;

	c->est_now = est; /* for the moves planned in this step (move_to) */
	take_request(c, t_s, est, cmd);
	take_goal(c, t_s, cmd);
	if (!backend_ok)
		c->faults |= CTL_FAULT_BACKEND;
	/* a dropout of the pose shorter than the grace coasts on the observer's prediction
	 * (lost samples); a longer one is a sensor fault */
	c->invalid_s = (!est->valid && c->mode != CTL_IDLE) ? c->invalid_s + c->dt_s : 0.0;
	if (!est->valid && c->mode != CTL_IDLE && c->invalid_s > c->cfg.sensor_grace_s + 1e-12) {
		c->faults |= CTL_FAULT_SENSOR;
		if (est->degraded) {
			/* a pose from what is left and the model: land on it, quickly (a landing
			 * already under way goes on) */
			start_landing_with(c, t_s, &c->lost_landing_lim);
		} else if (c->mode != CTL_LANDING || c->phase != PHASE_DROP) {
			enter(c, CTL_LANDING, PHASE_DROP, t_s);
		}
	}
	/* a coil about to pass its insulation class: land (the prediction covers a landing's
	 * heat at today's rate), and stay down until reset */
	if (!(c->coil_temp_pred_c <= ctl_coil_temp_land_c(c))) { /* (a NaN latches too) */
		if (!(c->faults & CTL_FAULT_OVERTEMP))
			c->overtemp_coil = c->coil_temp_coil;
		c->faults |= CTL_FAULT_OVERTEMP;
	}
	if (c->faults && (c->mode == CTL_LIFTOFF || c->mode == CTL_HOLD))
		start_landing(c, t_s);
	update_mode(c, t_s, est);
	/* the free-vibration release: taken in hold only, forgotten on leaving it (a landing
	 * keeps its own trajectory; the next lift-off starts with every axis held) */
	uint32_t release_req = c->released;
	if (cmd->release_seq != c->last_release_seq) {
		c->last_release_seq = cmd->release_seq;
		const uint32_t mask = cmd->release_mask & ((1u << AX_COUNT) - 1);
		const double lease_s = cmd->release_for_s;
		if (!mask) {
			release_req = 0;
		} else if (cmd->release_renew && mask != c->released) {
			c->releases_refused++; /* (the lease ran out, or another release came) */
		} else if (lease_s > 0.0 && lease_s <= CTL_RELEASE_MAX_S) { /* (a NaN fails) */
			release_req = mask;
			c->release_until_s = t_s + lease_s;
		} else {
			c->releases_refused++;
		}
	}
	/* the lease ran out: held again, by the bench (a client that died frees nothing for
	 * longer than its lease) */
	if (release_req && !(t_s < c->release_until_s)) {
		release_req = 0;
		c->releases_expired++;
	}
	if (c->mode != CTL_HOLD) {
		c->released = 0;
		release_req = 0;
	}

	out->n_coils = m->n_coils;
	if (c->mode == CTL_IDLE || c->mode == CTL_LANDING) /* (a landing's feedback sets it) */
		memset(c->wrench_cmd, 0, sizeof(c->wrench_cmd));
	if (c->mode == CTL_IDLE) {
		out->enable = false;
		memset(out->current_a, 0, sizeof(out->current_a));
		memset(c->current_a, 0, sizeof(c->current_a));
		memset(c->err, 0, sizeof(c->err));
		memset(c->ref_v, 0, sizeof(c->ref_v));
		memset(c->ref_a, 0, sizeof(c->ref_a));
		if (est->valid)
			memcpy(c->ref, est->q, sizeof(c->ref));
		c->saturated = false;
		return -1;
	}
	if (c->mode == CTL_LANDING && c->phase == PHASE_DROP) {
		/* Without any reading there is nothing to stabilise with (a landing on the
		 * model alone tilts the platform by a tenth of a radian before it lands): ramp
		 * the last currents out, which lowers it nearly level onto its pads, and finish
		 * that even if readings come back. */
		double g_prev = c->gain;
		c->gain -= c->dt_s / c->cfg.lost_ramp_s;
		if (c->gain < 0.0)
			c->gain = 0.0;
		double f = g_prev > 0.0 ? c->gain / g_prev : 0.0;
		for (int j = 0; j < m->n_coils; j++)
			out->current_a[j] = c->current_a[j] * f;
		memcpy(c->current_a, out->current_a, sizeof(c->current_a));
		out->enable = c->gain > 0.0;
		if (c->gain == 0.0)
			enter(c, CTL_IDLE, 0, t_s);
		return -1;
	}
	return release_req; /* (in hold: the early returns are other modes) */
}

static void step_plugin(struct controller *c, const double B[AX_COUNT][MAGLEV_MAX_COILS],
			uint32_t released);

/* The feedback of one step: the reference, the bias currents' wrench and the
 * current-to-wrench map at the present pose, each axis's PID acceleration as the wrench
 * that gives it (c->wrench), and the envelope's and the tracking's checks. released: the
 * axes the magnets alone hold this cycle. RT-safe. */
static void step_feedback(struct controller *c, double t_s, const struct est_state *est,
			  uint32_t released)
{
	const struct lin_model *m = c->lin;

	/* released axes (holding only); one coming back re-engages on a move from where it
	 * is, the others' reference as it was */
	if (c->released & ~released) {
		double p[AX_COUNT], v[AX_COUNT], a0[AX_COUNT] = {0};
		traj_sample(&c->traj, t_s, p, v, a0);
		for (int a = 0; a < AX_COUNT; a++)
			if (c->released & (1u << a)) {
				p[a] = est->q[a];
				v[a] = est->v[a];
				a0[a] = 0.0;
			}
		traj_start(&c->traj, t_s, p, v, a0, c->goal, &c->lim);
	}
	c->released = released;
	traj_sample(&c->traj, t_s, c->ref, c->ref_v, c->ref_a);
	double W[AX_COUNT][MAGLEV_MAX_COILS], wbias[AX_COUNT];
	const bool at_pose = wmap_at(c, est->q, W);
	if (at_pose) {
		c->alloc_linear = false;
		for (int a = 0; a < AX_COUNT; a++) {
			wbias[a] = m->gravity_w[a]; /* (the weight; with a calibrated centre of
						     * mass its torque too: ctl_model.h) */
			for (int j = 0; j < m->n_coils; j++)
				wbias[a] += W[a][j] * m->bias_a[j];
			/* a calibrated stiffness beyond the field's (ctl_model.h) */
			for (int b = 0; b < AX_COUNT; b++)
				wbias[a] -= m->K_extra[a][b] * est->q[b];
		}
	} else {
		if (c->wmap) {
			c->wmap_misses++;
			/* back to the linear model's P, once (it does not change) */
			if (!c->alloc_linear)
				c->alloc_linear = alloc_update(&c->alloc, m->B) == 0;
			c->wmap_valid = false; /* (the allocator's P is the linear model's now) */
		}
		for (int a = 0; a < AX_COUNT; a++) {
			wbias[a] = m->bias_residual_w[a];
			for (int b = 0; b < AX_COUNT; b++)
				wbias[a] -= m->K[a][b] * est->q[b];
		}
	}
	/* the bench's own law, through the plug-in interface (ctl_builtin.h): this cycle's
	 * inputs, which a plug-in's step then shares */
	struct ctl_plugin_inputs *in = &c->plugin_in;
	in->t_s = t_s;
	in->dt_s = c->dt_s;
	memcpy(in->q, est->q, sizeof(in->q));
	memcpy(in->v, est->v, sizeof(in->v));
	memcpy(in->ref, c->ref, sizeof(in->ref));
	memcpy(in->ref_v, c->ref_v, sizeof(in->ref_v));
	memcpy(in->ref_a, c->ref_a, sizeof(in->ref_a));
	memcpy(in->bias_wrench, wbias, sizeof(in->bias_wrench));
	in->released_mask = released;
	in->mode = (int32_t)c->mode;
	in->integrate = integrating(c);
	for (int a = 0; a < AX_COUNT; a++)
		c->err[a] = est->q[a] - c->ref[a];
	struct ctl_plugin_output own;
	ctl_builtin_ops()->step(&c->pid, in, &own); /* (it never gives up) */
	memcpy(c->wrench, own.wrench, sizeof(c->wrench));
	step_plugin(c, at_pose ? (const double(*)[MAGLEV_MAX_COILS])W : m->B, released);
	c->wrench_at_pose = at_pose;
	memcpy(c->wrench_bias, wbias, sizeof(c->wrench_bias));
	check_envelope(c, est);
	/* the tracking limit on the held axes; a released one is the envelope's alone (the
	 * workspace plus its margin, for its persistence: check_envelope), so that a ring
	 * started near the workspace's edge does not latch at once on the sensors' noise */
	if (c->mode == CTL_HOLD) {
		for (int a = 0; a < AX_COUNT; a++) {
			const double lim = a < 3 ? c->cfg.max_error_trans_m : c->cfg.max_error_rot_rad;
			if (!(released & (1u << a)) && fabs(c->err[a]) > lim)
				c->faults |= CTL_FAULT_TRACKING;
		}
	}
}

/* ---- a plug-in's feedback in hold (ctl_plugin.h) ---- */

static const char *const plugin_stop_names[] = {"not taken over", "non-finite output", "gave up",
						"diverged", "late", "held to its authority",
						"an output of no known kind",
						"its commands stopped coming in time"};

const char *ctl_plugin_stop_name(int why)
{
	return (why >= 0 && why < (int)MAGLEV_ARRAY_SIZE(plugin_stop_names))
		       ? plugin_stop_names[why]
		       : "unknown";
}

static void plugin_call_stop(struct controller *c);

void ctl_plugin_use(struct controller *c, const struct ctl_plugin_ops *ops, void *state)
{
	if (c->plugin_running) /* (where its code runs: its runner's thread, or here) */
		plugin_call_stop(c);
	c->plugin = NULL;
	if (ops) {
		c->plugin_ops = *ops;
		const char *end = memchr(ops->name, '\0', sizeof(c->plugin_name));
		const size_t n = end ? (size_t)(end - ops->name) : sizeof(c->plugin_name) - 1;
		memcpy(c->plugin_name, ops->name, n);
		c->plugin_name[n] = '\0';
		c->plugin_ops.name = c->plugin_name;
		c->plugin = &c->plugin_ops;
		/* the inputs that do not change: the coils and their limits */
		c->plugin_in.n_coils = c->lin->n_coils;
		memcpy(c->plugin_in.current_limit_a, c->lin->limit_a,
		       sizeof(c->plugin_in.current_limit_a));
	}
	c->plugin_state = state;
	c->plugin_running = false;
	c->plugin_stopped = CTL_PLUGIN_OK;
	/* (a new one, or the same started again, owes nothing to the one before) */
	c->plugin_limited_s = 0.0;
	c->plugin_late_s = 0.0;
}

void ctl_plugin_sense(struct controller *c, const struct hw_sample *sample,
		      const double coil_temp_c[])
{
	struct ctl_plugin_inputs *in = &c->plugin_in;

	if (!c->plugin)
		return;
	in->n_sensors = sample->n_sensors;
	memcpy(in->gap_m, sample->gap_m, sizeof(in->gap_m));
	in->gap_valid_mask = sample->gap_valid_mask;
	memcpy(in->current_a, sample->current_a, sizeof(in->current_a));
	memcpy(in->coil_temp_c, coil_temp_c, sizeof(double) * (size_t)c->lin->n_coils);
}

void ctl_plugin_use_runner(struct controller *c, struct ctl_runner *runner)
{
	c->plugin_runner = runner;
}

/* The plug-in's stop(), where its code runs. */
static void plugin_call_stop(struct controller *c)
{
	if (c->plugin_runner)
		ctl_runner_stop(c->plugin_runner);
	else
		c->plugin->stop(c->plugin_state);
}

static void plugin_stop(struct controller *c, int why)
{
	if (c->plugin_running)
		plugin_call_stop(c);
	c->plugin_running = false;
	c->plugin_stopped = why;
	c->plugin_takeovers++;
}

static bool all_finite(const double *x, int n)
{
	for (int k = 0; k < n; k++)
		if (!isfinite(x[k]))
			return false;
	return true;
}

/* In hold with a plug-in that runs: its output replaces the bench's own this cycle
 * (c->wrench, or the currents), unless the bench takes over. The bench's own was computed
 * first (step_feedback), so a take-over in this very cycle is bumpless. RT-safe. */
static void step_plugin(struct controller *c, const double B[AX_COUNT][MAGLEV_MAX_COILS],
			uint32_t released)
{
	const struct lin_model *m = c->lin;
	struct ctl_plugin_inputs *in = &c->plugin_in;

	c->plugin_currents = false;
	if (!c->plugin || c->plugin_stopped || c->mode != CTL_HOLD) {
		if (c->plugin_running) { /* leaving hold: it is started again in the next */
			plugin_call_stop(c);
			c->plugin_running = false;
		}
		return;
	}
	/* diverging: the bench takes over before the tracking fault would land it */
	for (int a = 0; a < AX_COUNT; a++) {
		const double lim = a < 3 ? c->cfg.max_error_trans_m : c->cfg.max_error_rot_rad;
		if (!(released & (1u << a)) && !(fabs(c->err[a]) <= 0.5 * lim)) {
			plugin_stop(c, CTL_PLUGIN_DIVERGED);
			return;
		}
	}
	/* (the cycle's part of in: step_feedback's, for the bench's own law) */
	memcpy(in->wrench_bench, c->wrench, sizeof(in->wrench_bench));
	struct ctl_plugin_output o;
	int rc = 0;
	memset(&o, 0, sizeof(o));
	if (c->plugin_runner) { /* in its thread, waited for until the deadline */
		const int got = ctl_runner_step(c->plugin_runner, !c->plugin_running, in, &o, &rc,
						c->cfg.plugin_deadline_fraction * c->dt_s,
						&c->plugin_took_ns);
		if (got != CTL_RUNNER_BUSY)
			c->plugin_running = true; /* (its start was posted, in time or not) */
		if (got != CTL_RUNNER_DONE) { /* this cycle is the bench's own */
			c->plugin_late++;
			c->plugin_late_s += c->dt_s;
			if (c->plugin_late_s > c->cfg.plugin_late_persist_s + 1e-12) {
				plugin_stop(c, CTL_PLUGIN_LATE);
				ctl_runner_abandon(c->plugin_runner); /* it blocks or spins */
			}
			return;
		}
		c->plugin_late_s = 0.0;
	} else {
		if (!c->plugin_running)
			c->plugin->start(c->plugin_state, in);
		c->plugin_running = true;
		rc = c->plugin->step(c->plugin_state, in, &o);
	}
	if (rc != 0) {
		plugin_stop(c, rc == CTL_PLUGIN_RC_STALE ? CTL_PLUGIN_STALE : CTL_PLUGIN_GAVE_UP);
		return;
	}
	if (o.kind != CTL_PLUGIN_WRENCH && o.kind != CTL_PLUGIN_CURRENTS) {
		plugin_stop(c, CTL_PLUGIN_BAD_KIND);
		return;
	}
	/* currents act on every axis: with axes left to the magnets, the cycle is the bench's
	 * own (a wrench leaves them alone) */
	if (o.kind == CTL_PLUGIN_CURRENTS && released)
		return;
	if (o.kind == CTL_PLUGIN_WRENCH ? !all_finite(o.wrench, AX_COUNT)
					: !all_finite(o.current_a, m->n_coils)) {
		plugin_stop(c, CTL_PLUGIN_NONFINITE);
		return;
	}
	c->plugin_cycles++;
	/* its difference from the bench's own law this cycle, as a wrench */
	double dw[AX_COUNT], ib[MAGLEV_MAX_COILS], di[MAGLEV_MAX_COILS];
	if (o.kind == CTL_PLUGIN_WRENCH) {
		for (int a = 0; a < AX_COUNT; a++)
			dw[a] = (released & (1u << a)) ? 0.0 : o.wrench[a] - c->wrench[a];
	} else {
		bool clamped = false;
		for (int j = 0; j < m->n_coils; j++) {
			const double lim = m->limit_a[j];
			if (o.current_a[j] > lim || o.current_a[j] < -lim) {
				o.current_a[j] = o.current_a[j] > lim ? lim : -lim;
				clamped = true;
			}
		}
		c->plugin_clamped += clamped;
		c->saturated = alloc_currents(&c->alloc, c->wrench, c->gain, ib); /* the bench's */
		for (int j = 0; j < m->n_coils; j++)
			di[j] = o.current_a[j] - ib[j];
		for (int a = 0; a < AX_COUNT; a++) {
			dw[a] = 0.0;
			for (int j = 0; j < m->n_coils; j++)
				dw[a] += B[a][j] * di[j];
		}
	}
	/* its authority: the difference scaled down until every axis's acceleration fits */
	double scale = 1.0;
	for (int a = 0; a < AX_COUNT; a++) {
		const double lim = m->inertia[a] * (a < 3 ? c->cfg.plugin_authority_trans_m_s2
						       : c->cfg.plugin_authority_rot_rad_s2);
		if (fabs(dw[a]) > lim)
			scale = fmin(scale, lim / fabs(dw[a]));
	}
	if (scale < 1.0) {
		c->plugin_limited++;
		c->plugin_limited_s += c->dt_s;
	} else {
		c->plugin_limited_s = 0.0;
	}
	if (o.kind == CTL_PLUGIN_WRENCH) {
		for (int a = 0; a < AX_COUNT; a++)
			c->wrench[a] += scale * dw[a];
	} else { /* between the bench's and its own, each within its limit */
		for (int j = 0; j < m->n_coils; j++)
			c->plugin_current_a[j] = ib[j] + scale * di[j];
		c->plugin_currents = true;
	}
	if (c->plugin_limited_s > c->cfg.plugin_limited_persist_s + 1e-12)
		plugin_stop(c, CTL_PLUGIN_LIMITED); /* (from the next cycle: this one is bounded) */
}

/* The allocation of one step: c->wrench as coil currents within their limits, scaled by
 * the lift-off's and landing's gain (alloc.c, on the map step_feedback() set); or a
 * plug-in's currents, clamped to their limits already. RT-safe. */
static void step_allocate(struct controller *c, struct hw_command *out)
{
	if (c->plugin_currents) { /* (c->saturated: the bench's own allocation's) */
		for (int j = 0; j < c->lin->n_coils; j++)
			out->current_a[j] = c->plugin_current_a[j];
	} else {
		c->saturated = alloc_currents(&c->alloc, c->wrench, c->gain, out->current_a);
	}
	memcpy(c->current_a, out->current_a, sizeof(c->current_a));
	out->enable = true;
	/* what these currents ask of the magnets, on the model step_feedback used: the bias
	 * currents' wrench (gravity taken out) and the map applied to the rest; on W(q) that
	 * is W(q) i, the air-core coils' wrench being linear in their currents */
	const struct lin_model *m = c->lin;
	const double(*M)[MAGLEV_MAX_COILS] = c->wrench_at_pose
						     ? (const double(*)[MAGLEV_MAX_COILS])c->wmap_W
						     : m->B;
	for (int a = 0; a < AX_COUNT; a++) {
		double w = c->wrench_bias[a] - m->gravity_w[a];
		for (int j = 0; j < m->n_coils; j++)
			w += M[a][j] * (out->current_a[j] - m->bias_a[j]);
		c->wrench_cmd[a] = w;
	}
}

/* The excitation: taken in hold with every axis held by the bench's own law, checked
 * whole (one bad value refuses it all), ended by its lease or by leaving hold. */
static void take_excite(struct controller *c, double t_s, const struct ctl_command *cmd,
			uint32_t released)
{
	if (cmd->excite_seq != c->last_excite_seq) {
		c->last_excite_seq = cmd->excite_seq;
		const double lease_s = cmd->excite_for_s;
		bool ok = c->mode == CTL_HOLD && !released && !c->plugin_running &&
			  lease_s >= 0.0 && lease_s <= CTL_EXCITE_MAX_S; /* (a NaN fails) */
		for (int j = 0; ok && j < c->lin->n_coils; j++) {
			const double a = cmd->excite_amp_a[j], f = cmd->excite_freq_hz[j];
			ok = a >= 0.0 && a <= CTL_EXCITE_MAX_FRACTION * c->lin->limit_a[j] &&
			     f >= 0.0 && f <= 0.25 / c->dt_s;
		}
		if (lease_s == 0.0) {
			c->exciting = false; /* (an end is always taken) */
		} else if (!ok) {
			c->excites_refused++;
		} else {
			c->exciting = true;
			c->excite_t0_s = t_s;
			c->excite_until_s = t_s + lease_s;
			for (int j = 0; j < c->lin->n_coils; j++) {
				c->excite_amp_a[j] = cmd->excite_amp_a[j];
				c->excite_w_rad_s[j] = 2.0 * MAGLEV_PI * cmd->excite_freq_hz[j];
			}
		}
	}
	if (c->mode != CTL_HOLD || released || c->plugin_running || !(t_s < c->excite_until_s))
		c->exciting = false;
}

/* The excitation added to this cycle's currents, each sum within its coil's limit. */
static void add_excite(struct controller *c, double t_s, struct hw_command *out)
{
	bool clamped = false;
	const double tau = t_s - c->excite_t0_s;
	for (int j = 0; j < c->lin->n_coils; j++) {
		if (c->excite_amp_a[j] == 0.0)
			continue;
		const double L = c->lin->limit_a[j];
		double i = out->current_a[j] + c->excite_amp_a[j] * sin(c->excite_w_rad_s[j] * tau);
		if (i > L || i < -L) {
			i = i > L ? L : -L;
			clamped = true;
		}
		out->current_a[j] = i;
	}
	c->excite_clamped += clamped;
	memcpy(c->current_a, out->current_a, sizeof(c->current_a));
}

void ctl_step(struct controller *c, double t_s, const struct est_state *est,
	      const struct ctl_command *cmd, bool backend_ok, struct hw_command *out)
{
	c->plugin_took_ns = -1; /* (set when a runner's call is made this cycle) */
	const int64_t released = step_mode(c, t_s, est, cmd, backend_ok, out);
	take_excite(c, t_s, cmd, released < 0 ? 0 : (uint32_t)released);
	if (released < 0)
		return; /* idle or dropping: the output is the mode's */
	step_feedback(c, t_s, est, (uint32_t)released);
	step_allocate(c, out);
	if (c->exciting)
		add_excite(c, t_s, out);
}

/* ---- the configuration table (params.h): every key once, with its default (NAN: must
 * be given), range and unit; the files under config/ and docs/user-guide.md follow it */
#define CTL(key, field, def, min, max, unit) \
	PARAM_ENTRY("controller/" key, struct ctl_config, field, def, min, max, unit)
static const struct param_desc ctl_desc[] = {
	CTL("bandwidth_trans_hz", bandwidth_trans_hz, 15, 0.1, 500, "Hz"),
	CTL("bandwidth_rot_hz", bandwidth_rot_hz, 15, 0.1, 500, "Hz"),
	CTL("observer_bandwidth_hz", observer_bandwidth_hz, 120, 1, 5000, "Hz"),
	CTL("workspace_trans_m", workspace_trans_m, 1e-3, 1e-6, 5e-3, "m"),
	CTL("workspace_rot_rad", workspace_rot_rad, 0.017453292519943295, 1e-6, 0.1, "rad"),
	CTL("speed_trans_m_s", speed_trans_m_s, 0.025, 1e-6, 1, "m/s"),
	CTL("speed_rot_rad_s", speed_rot_rad_s, 0.5, 1e-6, 10, "rad/s"),
	CTL("accel_trans_m_s2", accel_trans_m_s2, 1.0, 1e-6, 50, "m/s^2"),
	CTL("accel_rot_rad_s2", accel_rot_rad_s2, 20, 1e-6, 1000, "rad/s^2"),
	CTL("jerk_trans_m_s3", jerk_trans_m_s3, 100, 1e-3, 1e5, "m/s^3"),
	CTL("jerk_rot_rad_s3", jerk_rot_rad_s3, 2000, 1e-3, 1e6, "rad/s^3"),
	CTL("liftoff_ramp_s", liftoff_ramp_s, 0.3, 0.01, 10, "s"),
	CTL("landing_speed_m_s", landing_speed_m_s, 0.002, 1e-5, 0.005, "m/s"),
	CTL("landing_lost_speed_m_s", landing_lost_speed_m_s, 0.006, 1e-5, 0.01,
	    "m/s, peak; touchdown is slower"),
	CTL("lost_ramp_s", lost_ramp_s, 0.5, 0.01, 10, "s"),
	CTL("sensor_grace_s", sensor_grace_s, 0.002, 0, 0.02, "s"),
	CTL("landing_press_m", landing_press_m, 5e-5, 0, 1e-3, "m"),
	CTL("landed_dwell_s", landed_dwell_s, 0.1, 0, 10, "s"),
	CTL("touchdown_speed_max_m_s", touchdown_speed_max_m_s, 0.005, 1e-4, 0.05, "m/s"),
	CTL("max_error_trans_m", max_error_trans_m, 5e-4, 1e-6, 1e-2, "m"),
	CTL("max_error_rot_rad", max_error_rot_rad, 0.01, 1e-6, 0.2, "rad"),
	CTL("envelope_margin_trans_m", envelope_margin_trans_m, 2e-4, 1e-6, 1e-3, "m"),
	CTL("envelope_margin_rot_rad", envelope_margin_rot_rad, 3.5e-3, 1e-5, 0.02, "rad"),
	CTL("envelope_speed_trans_m_s", envelope_speed_trans_m_s, 0.1, 1e-4, 1, "m/s"),
	CTL("envelope_speed_rot_rad_s", envelope_speed_rot_rad_s, 2.0, 1e-3, 20, "rad/s"),
	CTL("pad_clearance_m", pad_clearance_m, 1e-4, 0, 1e-3, "m"),
	CTL("envelope_persist_s", envelope_persist_s, 0.004, 0, 0.02, "s"),
	CTL("coil_temp_margin_k", coil_temp_margin_k, 10, 1, 50, "K"),
	CTL("coil_temp_horizon_s", coil_temp_horizon_s, 3, 0, 30, "s"),
	CTL("integral_limit_trans_m_s2", integral_limit_trans_m_s2, 3, 0, 100, "m/s^2"),
	CTL("integral_limit_rot_rad_s2", integral_limit_rot_rad_s2, 100, 0, 1e4, "rad/s^2"),
	CTL("plugin_authority_trans_m_s2", plugin_authority_trans_m_s2, 2, 0, 100, "m/s^2"),
	CTL("plugin_authority_rot_rad_s2", plugin_authority_rot_rad_s2, 40, 0, 1e4, "rad/s^2"),
	CTL("plugin_limited_persist_s", plugin_limited_persist_s, 0.05, 0, 1, "s"),
	CTL("plugin_deadline_fraction", plugin_deadline_fraction, 0.4, 0.05, 0.9, "1"),
	CTL("plugin_late_persist_s", plugin_late_persist_s, 0.01, 0, 1, "s"),
	/* gains overriding the derived ones, per axis (0: derived from the bandwidth) */
#define GAINS(ax, i)                                                                     \
	CTL("gains/kp_" ax, kp_override[i], 0, 0, 1e9, "1/s^2 (acceleration per error)"),  \
	CTL("gains/kd_" ax, kd_override[i], 0, 0, 1e6, "1/s"),                              \
	CTL("gains/ki_" ax, ki_override[i], 0, 0, 1e12, "1/s^3")
	GAINS("x", 0), GAINS("y", 1), GAINS("z", 2), GAINS("roll", 3), GAINS("pitch", 4),
	GAINS("yaw", 5),
#undef GAINS
};

const struct param_table ctl_param_table = {"controller", ctl_desc, MAGLEV_ARRAY_SIZE(ctl_desc)};
