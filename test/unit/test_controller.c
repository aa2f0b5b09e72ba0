/* test_controller.c - closed loop on the simulated rig (paper model, sensor noise), stepped
 * cycle by cycle without the real-time thread: lift-off, hold, the unstable theta mode,
 * a goal step, current limits, landing, bad goals and plant errors. */
#include <stdlib.h>
#include <string.h>

#include "maglev/field_poly.h"
#include "maglev/hw_sim.h"
#include "maglev/loop.h"
#include "maglev/params.h"
#include "testlib.h"


struct rig_bench {
	struct bench b;          /* the assembly (bench.h): rig, model, simulated rig, loop */
	struct hw_fault fault;   /* between the loop and the simulated rig */
	struct ctl_command cmd;
	struct maglev_snapshot snap;
	double max_current_ratio; /* max over cycles of |i| / limit */
	double rate_hz;
};

static struct rig_bench B;

/* The package's rig on the simulated backend with this plant (and the controller designed
 * on the model of the same kind: the paper's, or the field model's linearisation at the
 * nominal pose and its W(q)), off by these factors, behind a fault-injecting backend. */
static void tb_open_plant(const char *plant, double stiffness_scale, double force_scale)
{
	static struct bench_config cfg;
	char err[256];

	memset(&B, 0, sizeof(B));
	test_bench_config(&cfg, plant);
	cfg.plant.stiffness_scale = stiffness_scale;
	cfg.plant.force_scale = force_scale;
	cfg.wrap_hw = test_fault_wrap;
	cfg.wrap_ctx = &B.fault;
	B.rate_hz = cfg.loop.rate_hz;
	int rc = bench_open(&B.b, &cfg, err, sizeof(err));
	if (rc)
		fprintf(stderr, "bench_open: %s\n", err);
	CHECK(rc == 0);
}

static void tb_open(double stiffness_scale, double force_scale)
{
	tb_open_plant("paper", stiffness_scale, force_scale);
}

static void tb_close(void)
{
	bench_close(&B.b);
}

static void run_s(double seconds)
{
	long n = lround(seconds * B.rate_hz);

	for (long k = 0; k < n; k++) {
		loop_cycle(B.b.loop);
		CHECK(loop_snapshot(B.b.loop, &B.snap));
		for (int j = 0; j < B.snap.n_coils; j++) {
			double r = fabs(B.snap.current_a[j]) / B.b.model.lin.limit_a[j];
			if (r > B.max_current_ratio)
				B.max_current_ratio = r;
		}
	}
}

static void request(int req)
{
	B.cmd.request_seq++;
	B.cmd.request = req;
	loop_post(B.b.loop, &B.cmd);
}

static void goal(const double g[AX_COUNT])
{
	B.cmd.goal_seq++;
	memcpy(B.cmd.goal, g, sizeof(B.cmd.goal));
	loop_post(B.b.loop, &B.cmd);
}

static double truth(int ax)
{
	double q[AX_COUNT], v[AX_COUNT];

	plant_state(&B.b.plant, q, v);
	return q[ax];
}

static void levitate(void)
{
	request(CTL_REQ_LEVITATE);
	run_s(1.5);
}

TEST(lifts_off_and_holds_the_nominal_pose)
{
	tb_open(1.0, 1.0);
	CHECK(loop_snapshot(B.b.loop, &B.snap));
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(truth(AX_Z) < -1.4e-3); /* resting on the pads */
	levitate();
	CHECK(B.snap.mode == CTL_HOLD);
	run_s(0.5);
	for (int ax = 0; ax < 3; ax++)
		CHECK_NEAR(truth(ax), 0.0, 2e-6);
	for (int ax = 3; ax < AX_COUNT; ax++)
		CHECK_NEAR(truth(ax), 0.0, 2e-5);
	CHECK(B.snap.faults == 0);
	CHECK(B.max_current_ratio <= 1.0);
	tb_close();
}

TEST(stabilises_the_unstable_theta_mode)
{
	double q[AX_COUNT], v[AX_COUNT];

	tb_open(1.0, 1.0);
	levitate();
	plant_state(&B.b.plant, q, v);
	q[AX_THETA] += 2e-3; /* kick theta by 2 mrad, which grows at 30 /s open loop */
	v[AX_THETA] += 0.05;
	plant_set_state(&B.b.plant, q, v);
	run_s(1.0);
	CHECK_NEAR(truth(AX_THETA), 0.0, 1e-5);
	CHECK(B.snap.mode == CTL_HOLD);
	tb_close();
}

TEST(reaches_a_half_millimetre_x_goal_within_one_second)
{
	double g[AX_COUNT] = {0.5e-3, 0, 0, 0, 0, 0};

	tb_open(1.0, 1.0);
	levitate();
	goal(g);
	run_s(1.0);
	CHECK_NEAR(truth(AX_X), 0.5e-3, 5e-6);
	CHECK_NEAR(B.snap.pose[AX_X], 0.5e-3, 5e-6);
	CHECK_NEAR(truth(AX_Y), 0.0, 5e-6);
	CHECK(B.snap.goals_accepted == 1);
	tb_close();
}

TEST(rejects_bad_goals_in_the_core_too)
{
	double g[AX_COUNT] = {NAN, 0, 0, 0, 0, 0};
	double x0;

	tb_open(1.0, 1.0);
	levitate();
	x0 = truth(AX_X);
	goal(g);
	run_s(0.2);
	g[AX_X] = 2e-3; /* outside the +-1 mm workspace */
	goal(g);
	run_s(0.2);
	CHECK(B.snap.goals_rejected == 2);
	CHECK(B.snap.goals_accepted == 0);
	CHECK_NEAR(truth(AX_X), x0, 1e-6);
	tb_close();
}

TEST(currents_never_exceed_limits)
{
	double q[AX_COUNT] = {0.9e-3, -0.9e-3, 0.8e-3, 0.015, -0.015, 0.015};
	double v[AX_COUNT] = {0.05, -0.05, 0.05, 1, -1, 1};

	tb_open(1.0, 1.0);
	levitate();
	plant_set_state(&B.b.plant, q, v); /* a violent disturbance */
	run_s(0.5);
	CHECK(B.max_current_ratio <= 1.0);
	CHECK(B.max_current_ratio > 0.99); /* the test did drive the limits */
	tb_close();
}

TEST(lands_gently_and_switches_off)
{
	double q[AX_COUNT], v[AX_COUNT], v_touch = 0.0;
	bool touched = false;
	double land_z;

	tb_open(1.0, 1.0);
	land_z = model_landed_z_m(&B.b.cfg.rig);
	levitate();
	request(CTL_REQ_LAND);
	for (long k = 0; k < lround(3.0 * B.rate_hz); k++) { /* 3 s */
		loop_cycle(B.b.loop);
		plant_state(&B.b.plant, q, v);
		if (!touched && q[AX_Z] <= land_z) {
			touched = true;
			v_touch = v[AX_Z];
		}
	}
	CHECK(loop_snapshot(B.b.loop, &B.snap));
	CHECK(touched);
	CHECK(fabs(v_touch) < 1e-3); /* the limit is 5 mm/s; the descent peaks at 2 mm/s */
	printf("touchdown speed %.3g m/s\n", fabs(v_touch));
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(B.snap.current_max_abs_a == 0.0);
	CHECK(truth(AX_Z) < land_z);
	tb_close();
}

TEST(holds_with_plant_off_by_20_percent)
{
	const double scales[4][2] = {{1.2, 1.0}, {0.8, 1.0}, {1.0, 1.2}, {1.0, 0.8}};

	for (int s = 0; s < 4; s++) {
		double g[AX_COUNT] = {0, 0.3e-3, 0, 0, 0, 0.005};
		tb_open(scales[s][0], scales[s][1]);
		levitate();
		goal(g);
		run_s(1.5);
		CHECK(B.snap.mode == CTL_HOLD);
		CHECK(B.snap.faults == 0);
		CHECK_NEAR(truth(AX_Y), 0.3e-3, 5e-6);
		CHECK_NEAR(truth(AX_THETA), 0.005, 2e-5);
		tb_close();
	}
}

/* The largest jump of the reference between two cycles while a goal preempts a move. */
TEST(a_new_goal_preempts_without_a_jump)
{
	double g1[AX_COUNT] = {0.8e-3, 0, 0, 0, 0, 0}, g2[AX_COUNT] = {-0.5e-3, 0, 0, 0, 0, 0};
	double prev = 0.0, max_step = 0.0, max_v = 0.0;
	struct ctl_config ctl;

	tb_open(1.0, 1.0);
	test_load_ctl(&ctl, NULL);
	levitate();
	goal(g1);
	for (long k = 0; k < lround(1.5 * B.rate_hz); k++) {
		if (k == lround(0.03 * B.rate_hz))
			goal(g2); /* mid-move (30 ms into a 0.8 mm move of ~80 ms), at speed */
		loop_cycle(B.b.loop);
		CHECK(loop_snapshot(B.b.loop, &B.snap));
		double step = fabs(B.snap.ref[AX_X] - prev);
		if (k > 0 && step > max_step)
			max_step = step;
		if (fabs(B.snap.vel[AX_X]) > max_v)
			max_v = fabs(B.snap.vel[AX_X]);
		prev = B.snap.ref[AX_X];
	}
	printf("largest reference step %.3g m, peak speed %.3g m/s\n", max_step, max_v);
	/* at most the speed limit times one period: no jump at the preemption */
	CHECK(max_step <= ctl.speed_trans_m_s / B.rate_hz * 1.01);
	CHECK(max_v > 1e-3); /* it was moving fast when preempted */
	CHECK_NEAR(truth(AX_X), -0.5e-3, 5e-6);
	tb_close();
}

TEST(losing_the_pose_lands_on_what_is_left)
{
	tb_open(1.0, 1.0);
	levitate();
	B.fault.hide_mask = 0x07; /* three sensors: five readings cannot determine six axes */
	run_s(0.05);
	CHECK(B.snap.faults & CTL_FAULT_SENSOR);
	CHECK(B.snap.mode == CTL_LANDING);
	CHECK(B.snap.est_degraded); /* a landing on the five readings and the model */
	CHECK(B.snap.ref[AX_Z] < -1e-5); /* descending, closed loop */
	B.fault.hide_mask = 0; /* readings return: the landing still finishes */
	run_s(2.0);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(B.snap.current_max_abs_a == 0.0);
	CHECK(truth(AX_Z) < model_landed_z_m(&B.b.cfg.rig));
	CHECK(B.max_current_ratio <= 1.0);
	/* latched: no lift-off until reset */
	request(CTL_REQ_LEVITATE);
	run_s(0.5);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(B.snap.requests_refused == 1);
	request(CTL_REQ_RESET);
	run_s(0.01);
	CHECK(B.snap.faults == 0);
	levitate();
	CHECK(B.snap.mode == CTL_HOLD);
	tb_close();
}

/* On the field plant (three unstable modes with solid magnets), sensors lost in hold: the
 * degraded estimate (the readings left, the model for the rest) lands the platform,
 * touchdown under the 5 mm/s limit, no current over its limit. Returns the touchdown speed and tilt. */
static void lose_sensors_on_the_field_plant(uint32_t mask, double z_goal, double *v_touch,
					    double *tilt, bool silent)
{
	double q[AX_COUNT], v[AX_COUNT], land_z;
	bool touched = false;

	tb_open_plant("field", 1.0, 1.0);
	land_z = model_landed_z_m(&B.b.cfg.rig);
	levitate();
	double g[AX_COUNT] = {0, 0, z_goal, 0, 0, 0};
	goal(g);
	run_s(0.5);
	CHECK(B.snap.mode == CTL_HOLD);
	if (silent)
		hw_sim_set_silent(&B.b.sim, mask); /* they stop renewing: the backend times them out */
	else
		B.fault.hide_mask = mask;       /* reported invalid at once */
	*v_touch = 0.0;
	*tilt = 0.0;
	for (long k = 0; k < lround(3.0 * B.rate_hz); k++) {
		loop_cycle(B.b.loop);
		CHECK(loop_snapshot(B.b.loop, &B.snap));
		plant_state(&B.b.plant, q, v);
		for (int a = AX_PSI; a <= AX_THETA && !touched; a++)
			*tilt = fmax(*tilt, fabs(q[a]));
		if (!touched && q[AX_Z] <= land_z) {
			touched = true;
			*v_touch = fabs(v[AX_Z]);
		}
		/* what the controller sent, before hw_write() would clamp it */
		for (int j = 0; j < B.b.cfg.rig.n_coils; j++)
			CHECK(fabs(B.snap.current_a[j]) <= B.b.model.lin.limit_a[j]);
		if (mask != 0xFF && k < lround(0.01 * B.rate_hz) && B.snap.mode == CTL_LANDING &&
		    !silent)
			CHECK(B.snap.est_degraded); /* landing on what is left, not ramping out */
	}
	CHECK(touched);
	CHECK(B.snap.faults & CTL_FAULT_SENSOR);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(B.snap.clamped == 0); /* nothing ever reached the backend over a limit */
	CHECK(truth(AX_Z) < land_z);
	tb_close();
}

TEST(field_plant_three_vertical_sensors_lost_lands_gently)
{
	double v_touch, tilt;

	/* the four vertical sensors see Z, psi and phi: with one left, psi and phi (unstable
	 * at 17 /s) are the model's during the descent (quick: 8 mm/s at the most, about
	 * 0.3 s from 1 mm up, in which the model's error grows e^5 times), and tilt by a few
	 * to 20 mrad before the pads take the platform: measured 2.4 and 20.8 mrad with solid
	 * magnets, 3.9 and 12.5 mrad with the dipole line (2026-12-21). The touchdown speed
	 * is the limit that matters; the tilt's bound says the platform is not tumbling */
	for (int k = 0; k < 2; k++) {
		double z = k ? 1e-3 : 0.0;
		lose_sensors_on_the_field_plant(0x07, z, &v_touch, &tilt, false);
		printf("three vertical sensors lost %.0f mm up: touchdown %.3g m/s, largest tilt "
		       "%.3g rad\n",
		       z * 1e3, v_touch, tilt);
		CHECK(v_touch < 5e-3);
		CHECK(tilt < 0.03);
	}
}

/* With no reading left nothing unstable can be held: the currents ramp out open loop and
 * the platform ends on its pads with the coils off and no current over its limit (what
 * the helper checks), but the touchdown is not gentle. The figures are printed
 * (docs/control.md): this test does not claim the 5 mm/s there. */
TEST(field_plant_every_sensor_lost_ends_on_the_pads)
{
	for (int k = 0; k < 2; k++) {
		double v_touch, tilt, z = k ? 1e-3 : 0.0;
		lose_sensors_on_the_field_plant(0xFF, z, &v_touch, &tilt, false);
		printf("every sensor lost %.0f mm up: touchdown %.3g m/s, largest tilt %.3g rad\n",
		       z * 1e3, v_touch, tilt);
	}
}

TEST(one_lost_sensor_is_tolerated)
{
	tb_open(1.0, 1.0);
	levitate();
	B.fault.hide_mask = 0x10; /* one of the two X sensors */
	double g[AX_COUNT] = {0.3e-3, 0, 0, 0, 0, 0};
	goal(g);
	run_s(1.0);
	CHECK(B.snap.mode == CTL_HOLD);
	CHECK(B.snap.faults == 0);
	CHECK(B.snap.est_used_mask == 0xEF);
	CHECK_NEAR(truth(AX_X), 0.3e-3, 5e-6);
	tb_close();
}

TEST(estop_lands_and_reset_allows_a_new_lift_off)
{
	tb_open(1.0, 1.0);
	levitate();
	request(CTL_REQ_ESTOP);
	run_s(2.0);
	CHECK(B.snap.faults == CTL_FAULT_ESTOP);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(truth(AX_Z) < model_landed_z_m(&B.b.cfg.rig));
	request(CTL_REQ_RESET);
	run_s(0.01);
	levitate();
	CHECK(B.snap.mode == CTL_HOLD);
	CHECK(B.snap.faults == 0);
	tb_close();
}

TEST(an_estop_during_lift_off_ramps_out_from_where_it_was)
{
	double max_ratio_after = 0.0;

	tb_open(1.0, 1.0);
	request(CTL_REQ_LEVITATE);
	run_s(0.1); /* in the current ramp */
	CHECK(B.snap.mode == CTL_LIFTOFF);
	double i_at_estop = B.snap.current_max_abs_a;
	request(CTL_REQ_ESTOP);
	for (int k = 0; k < 2000; k++) {
		loop_cycle(B.b.loop);
		CHECK(loop_snapshot(B.b.loop, &B.snap));
		if (B.snap.current_max_abs_a > max_ratio_after)
			max_ratio_after = B.snap.current_max_abs_a;
	}
	CHECK(B.snap.mode == CTL_IDLE);
	/* the currents never came back to full strength on the way out */
	CHECK(max_ratio_after < i_at_estop + 0.3);
	CHECK(max_ratio_after < 0.9);
	tb_close();
}

TEST(a_backend_failure_latches_a_fault_and_lands)
{
	tb_open(1.0, 1.0);
	levitate();
	B.fault.fail_reads = true;
	run_s(0.01);
	CHECK(B.snap.faults & CTL_FAULT_BACKEND);
	CHECK(B.snap.mode == CTL_LANDING);
	B.fault.fail_reads = false;
	run_s(2.0);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(truth(AX_Z) < model_landed_z_m(&B.b.cfg.rig));
	tb_close();
}

/* The first-principles plant (all 14 x 14 pairs, rigid body, three unstable modes with
 * solid magnets) with the controller designed on its linearisation: lift-off, hold, a
 * goal, a landing. */
TEST(holds_and_moves_the_field_plant)
{
	double g[AX_COUNT] = {0.3e-3, 0, 0.2e-3, 0, 0, 0.005};

	tb_open_plant("field", 1.0, 1.0);
	levitate();
	run_s(0.5);
	printf("field plant in hold: x %.3g y %.3g z %.3g m, psi %.3g phi %.3g theta %.3g rad\n",
	       truth(AX_X), truth(AX_Y), truth(AX_Z), truth(AX_PSI), truth(AX_PHI),
	       truth(AX_THETA));
	CHECK(B.snap.mode == CTL_HOLD);
	CHECK(B.snap.faults == 0);
	for (int ax = 0; ax < 3; ax++)
		CHECK_NEAR(truth(ax), 0.0, 5e-6);
	for (int ax = 3; ax < AX_COUNT; ax++)
		CHECK_NEAR(truth(ax), 0.0, 5e-5);
	goal(g);
	run_s(1.0);
	CHECK_NEAR(truth(AX_X), 0.3e-3, 5e-6);
	CHECK_NEAR(truth(AX_Z), 0.2e-3, 5e-6);
	CHECK_NEAR(truth(AX_THETA), 0.005, 5e-5);
	request(CTL_REQ_LAND); /* 1.75 mm at up to 2 mm/s, a dwell and the ramp-out */
	run_s(2.5);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(truth(AX_Z) < model_landed_z_m(&B.b.cfg.rig));
	CHECK(B.max_current_ratio <= 1.0);
	CHECK(B.b.plant.field->table_misses == 0);
	tb_close();
}

/* W(q) is evaluated again only when the pose has moved more than CTL_WMAP_REUSE_* from
 * where it was last (controller.c, wmap_at): over such a step, on the field model's own
 * polynomial at random poses of its box, W changes by less than a tenth of the fit's RMS
 * error against the field tables (so the reuse costs less accuracy than the polynomial
 * itself). */
TEST(reusing_w_over_a_micrometre_costs_less_than_the_fit_itself)
{
	tb_open_plant("field", 1.0, 1.0);
	struct field_poly *fp = ctl_model_wmap(&B.b.model);
	CHECK(fp != NULL);
	double worst = 0.0, scale = 0.0;
	srand(5);
	for (int n = 0; n < 2000; n++) {
		double q[AX_COUNT], q2[AX_COUNT], W[AX_COUNT][MAGLEV_MAX_COILS], W2[AX_COUNT][MAGLEV_MAX_COILS];
		for (int a = 0; a < AX_COUNT; a++) {
			const double u = 2.0 * rand() / RAND_MAX - 1.0, v = 2.0 * rand() / RAND_MAX - 1.0;
			q[a] = 0.5 * (fp->lo[a] + fp->hi[a]) + 0.45 * (fp->hi[a] - fp->lo[a]) * u;
			q2[a] = q[a] + v * (a < 3 ? CTL_WMAP_REUSE_TRANS_M : CTL_WMAP_REUSE_ROT_RAD);
		}
		CHECK(field_poly_matrix(fp, q, W) && field_poly_matrix(fp, q2, W2));
		double d2 = 0.0, w2 = 0.0;
		for (int a = 0; a < AX_COUNT; a++)
			for (int j = 0; j < B.b.cfg.rig.n_coils; j++) {
				d2 += (W2[a][j] - W[a][j]) * (W2[a][j] - W[a][j]);
				w2 += W[a][j] * W[a][j];
			}
		worst = fmax(worst, sqrt(d2 / w2));
		scale = fmax(scale, sqrt(w2));
	}
	printf("W over a reuse step: at most %.2e relative (the fit's RMS error %.2e)\n", worst,
	       fp->fit.rms_rel);
	CHECK(worst < 0.1 * fp->fit.rms_rel);
	tb_close();
}

/* The package's rig, its paper model and controller configuration, for ctl_init() alone. */
static void load_for_init(struct ctl_config *ctl, double *rate)
{
	char err[256];

	test_load_rig(&B.b.cfg.rig);
	test_load_ctl(ctl, rate);
	CHECK(model_paper_build(&B.b.cfg.rig, &B.b.model.lin, err, sizeof(err)) == 0);
}

/* The gains come from the bandwidths (a triple pole) unless a parameter overrides them. */
TEST(gains_are_derived_or_overridden_per_axis)
{
	static struct controller c;
	struct ctl_config ctl;
	double rate;
	char err[256];

	load_for_init(&ctl, &rate);
	ctl.kp_override[AX_Z] = 12345.0;
	ctl.kd_override[AX_THETA] = 77.0;
	ctl.ki_override[AX_PSI] = 9.0e5;
	CHECK(ctl_init(&c, &ctl, &B.b.cfg.rig, &B.b.model.lin, 1.0 / rate, err, sizeof(err)) == 0);
	double w = 2.0 * MAGLEV_PI * ctl.bandwidth_trans_hz;
	CHECK_NEAR(c.pid.kp[AX_X], 3.0 * w * w, 1e-9);
	CHECK_NEAR(c.pid.kd[AX_X], 3.0 * w, 1e-12);
	CHECK_NEAR(c.pid.ki[AX_X], w * w * w, 1e-6);
	CHECK_NEAR(c.pid.kp[AX_Z], 12345.0, 0.0);
	CHECK_NEAR(c.pid.kd[AX_Z], 3.0 * w, 1e-12); /* the others of that axis stay derived */
	CHECK_NEAR(c.pid.kd[AX_THETA], 77.0, 0.0);
	CHECK_NEAR(c.pid.ki[AX_PSI], 9.0e5, 0.0);
	/* an override that stands for a loop too fast for the loop rate is refused */
	ctl.kd_override[AX_Y] = 3.0 * 2.0 * MAGLEV_PI * 0.075 * rate; /* a rate/13 triple pole */
	CHECK(ctl_init(&c, &ctl, &B.b.cfg.rig, &B.b.model.lin, 1.0 / rate, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "gains/*_y") != NULL);
	/* and the parameters exist under their documented names */
	CHECK(strcmp(ctl_param_table.desc[0].key, "controller/bandwidth_trans_hz") == 0);
	bool found = false;
	for (size_t k = 0; k < ctl_param_table.n; k++)
		found = found || strcmp(ctl_param_table.desc[k].key, "controller/gains/kp_yaw") == 0;
	CHECK(found);
}

/* The paper plant (theta unstable), every sensor lost in hold: the open-loop ramp-out must
 * leave the platform on its pads, level and where it was (the review found a ramp long
 * enough for theta to throw it off). */
TEST(paper_plant_every_sensor_lost_stays_on_the_pads)
{
	double q[AX_COUNT], v[AX_COUNT], v_touch = 0.0;
	bool touched = false;

	tb_open(1.0, 1.0);
	double land_z = model_landed_z_m(&B.b.cfg.rig);
	levitate();
	B.fault.hide_mask = 0xFF;
	for (long k = 0; k < lround(3.0 * B.rate_hz); k++) {
		loop_cycle(B.b.loop);
		plant_state(&B.b.plant, q, v);
		if (!touched && q[AX_Z] <= land_z) {
			touched = true;
			v_touch = fabs(v[AX_Z]);
		}
	}
	CHECK(loop_snapshot(B.b.loop, &B.snap));
	printf("paper plant, every sensor lost: touchdown %.3g m/s; at rest x %.3g y %.3g m, "
	       "psi %.3g phi %.3g theta %.3g rad\n",
	       v_touch, q[AX_X], q[AX_Y], q[AX_PSI], q[AX_PHI], q[AX_THETA]);
	CHECK(touched);
	CHECK(B.snap.mode == CTL_IDLE);
	CHECK(q[AX_Z] < land_z);
	CHECK(fabs(q[AX_X]) < 1e-3 && fabs(q[AX_Y]) < 1e-3);
	for (int a = AX_PSI; a <= AX_THETA; a++)
		CHECK(fabs(q[a]) < 0.02);
	tb_close();
}

/* Every landing reference reaches the pads below the touchdown limit, from any height;
 * a configuration that would not is refused at start-up. */
TEST(landing_references_reach_the_pads_below_the_touchdown_limit)
{
	static struct controller c;
	struct ctl_config ctl;
	double rate;
	char err[256];

	load_for_init(&ctl, &rate);
	CHECK(ctl_init(&c, &ctl, &B.b.cfg.rig, &B.b.model.lin, 1.0 / rate, err, sizeof(err)) == 0);
	double v_normal = ctl_landing_contact_speed(&c, &c.landing_lim, ctl.workspace_trans_m);
	double v_lost = ctl_landing_contact_speed(&c, &c.lost_landing_lim, ctl.workspace_trans_m);
	printf("landing references reach the pads at up to %.3g m/s (normal), %.3g m/s (on a "
	       "degraded pose); limit %.3g m/s\n",
	       v_normal, v_lost, ctl.touchdown_speed_max_m_s);
	CHECK(v_normal > 0.0 && v_normal <= ctl.touchdown_speed_max_m_s);
	CHECK(v_lost > 0.0 && v_lost <= ctl.touchdown_speed_max_m_s);
	ctl.touchdown_speed_max_m_s = 0.5 * v_lost;
	CHECK(ctl_init(&c, &ctl, &B.b.cfg.rig, &B.b.model.lin, 1.0 / rate, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "touchdown_speed_max_m_s") != NULL);
}

/* Sensors that go silent (their readings stop being renewed) are timed out by the backend
 * after rig/sensor/silent_after_s and left out: one is tolerated, three vertical ones
 * land the field plant on the degraded estimate. */
TEST(silent_sensors_are_detected_and_left_out)
{
	double v_touch, tilt;

	tb_open(1.0, 1.0);
	levitate();
	hw_sim_set_silent(&B.b.sim, 0x10); /* one of the two X sensors */
	double g[AX_COUNT] = {0.3e-3, 0, 0, 0, 0, 0};
	goal(g);
	run_s(0.005);
	CHECK(B.snap.est_used_mask == 0xEF); /* out after 1 ms */
	run_s(1.0);
	CHECK(B.snap.mode == CTL_HOLD);
	CHECK(B.snap.faults == 0);
	CHECK(B.snap.est_used_mask == 0xEF);
	CHECK_NEAR(truth(AX_X), 0.3e-3, 5e-6);
	hw_sim_set_silent(&B.b.sim, 0); /* it speaks again: used again */
	run_s(0.01);
	CHECK(B.snap.est_used_mask == 0xFF);
	tb_close();

	lose_sensors_on_the_field_plant(0x07, 0.0, &v_touch, &tilt, true);
	printf("three vertical sensors silent: touchdown %.3g m/s, largest tilt %.3g rad\n",
	       v_touch, tilt);
	CHECK(v_touch < 5e-3);
	CHECK(tilt < 0.02);
}

/* Goal validation from outside (the node's): the reasons name what is wrong. */
TEST(goals_from_outside_are_checked_with_a_reason)
{
	struct ctl_config cfg;
	double rate, q[AX_COUNT];
	char why[200];
	const double one[4] = {0, 0, 0, 1}, longq[4] = {0, 0, 0, 2}, p0[3] = {0, 0, 0};
	const double nanp[3] = {NAN, 0, 0}, far[3] = {5e-3, 0, 0}, ok[3] = {5e-4, -2e-4, 1e-4};
	const double yaw2[4] = {0, 0, sin(MAGLEV_PI / 180.0), cos(MAGLEV_PI / 180.0)};

	test_load_ctl(&cfg, &rate);
	CHECK(ctl_goal_pose_check(nanp, one, 0.01, why, sizeof(why)) == MAGLEV_EINVAL);
	CHECK(strstr(why, "position has a NaN or infinite value") != NULL);
	CHECK(ctl_goal_pose_check(p0, longq, 0.01, why, sizeof(why)) == MAGLEV_EINVAL);
	CHECK(strstr(why, "quaternion has length 2, not 1") != NULL);
	CHECK(ctl_goal_from_pose(&cfg, far, one, q, why, sizeof(why)) == MAGLEV_ERANGE);
	CHECK(strstr(why, "outside the workspace: x = 5 mm (limit +-1 mm)") != NULL);
	CHECK(ctl_goal_from_pose(&cfg, p0, yaw2, q, why, sizeof(why)) == MAGLEV_ERANGE);
	CHECK(strstr(why, "deg (limit +-1 deg)") != NULL); /* 2 degrees of yaw */
	CHECK(ctl_goal_from_pose(&cfg, ok, one, q, why, sizeof(why)) == 0);
	CHECK(q[AX_X] == 5e-4 && q[AX_Y] == -2e-4 && q[AX_Z] == 1e-4 && q[AX_THETA] == 0.0);
}

/* ctl_tune keeps the integral action ki x int(e) of every axis (bumpless), and scales the
 * gains as the triple pole's (kp ~ w^2, kd ~ w, ki ~ w^3). */
TEST(tuning_keeps_the_integral_action)
{
	static struct rig rig;
	static struct lin_model lin;
	static struct controller c;
	struct ctl_config cfg;
	struct ctl_tuning t;
	char err[256];
	double rate;

	test_load_rig(&rig);
	test_load_ctl(&cfg, &rate);
	CHECK(model_paper_build(&rig, &lin, err, sizeof(err)) == 0);
	CHECK(ctl_init(&c, &cfg, &rig, &lin, 1.0 / rate, err, sizeof(err)) == 0);
	double action[AX_COUNT], kp0[AX_COUNT], kd0[AX_COUNT];
	for (int a = 0; a < AX_COUNT; a++) {
		c.pid.integ[a] = 0.1 * c.pid.int_limit[a] * (a % 2 ? -1 : 1);
		action[a] = c.pid.ki[a] * c.pid.integ[a];
		kp0[a] = c.pid.kp[a];
		kd0[a] = c.pid.kd[a];
	}
	ctl_tuning_from_config(&cfg, &t);
	t.value[CTL_TUNE_BANDWIDTH_TRANS] *= 2.0;
	t.value[CTL_TUNE_BANDWIDTH_ROT] *= 1.5;
	ctl_tune(&c, &t);
	for (int a = 0; a < AX_COUNT; a++) {
		const double f = a < 3 ? 2.0 : 1.5;
		CHECK_NEAR(c.pid.ki[a] * c.pid.integ[a], action[a], 1e-12 * fabs(action[a]));
		CHECK_NEAR(c.pid.kp[a], kp0[a] * f * f, 1e-9 * kp0[a]);
		CHECK_NEAR(c.pid.kd[a], kd0[a] * f, 1e-9 * kd0[a]);
		CHECK(fabs(c.pid.integ[a]) <= c.pid.int_limit[a]);
	}
	/* out of bounds: ignored, nothing changes */
	double kp1 = c.pid.kp[0];
	t.value[CTL_TUNE_BANDWIDTH_TRANS] = 1000.0;
	ctl_tune(&c, &t);
	CHECK(c.pid.kp[0] == kp1);
}

/* The envelope on the estimated state, with estimates made up for the purpose (the
 * controller alone, stepped with a perfect estimate that follows the reference): a pose
 * beyond the workspace by more than the margin, or a speed beyond the envelope's, for
 * longer than envelope_persist_s latches FAULT_ENVELOPE and lands; a one-cycle spike does
 * not. And a goal that brings a foot within pad_clearance_m of its pad is rejected. */
TEST(envelope_faults_on_the_estimate_and_goals_near_the_pads)
{
	static struct controller c;
	struct ctl_config cfg;
	struct rig rig;
	struct lin_model lin;
	struct ctl_command cmd = {0};
	struct est_state est = {0};
	struct hw_command out;
	double rate_hz, t = 0.0;
	char err[256];

	test_load_rig(&rig);
	test_load_ctl(&cfg, &rate_hz);
	CHECK(model_paper_build(&rig, &lin, err, sizeof(err)) == 0);
	CHECK(ctl_init(&c, &cfg, &rig, &lin, 1.0 / rate_hz, err, sizeof(err)) == 0);
	const double dt = 1.0 / rate_hz;
	const int persist = (int)lround(cfg.envelope_persist_s * rate_hz);
	est.valid = true;
	est.q[AX_Z] = model_landed_z_m(&rig);
#define STEP()                                                       \
	do {                                                         \
		ctl_step(&c, t, &est, &cmd, true, &out);             \
		t += dt;                                             \
	} while (0)
	STEP();
	cmd.request_seq = 1;
	cmd.request = CTL_REQ_LEVITATE;
	for (int k = 0; k < lround(2.0 * rate_hz) && c.mode != CTL_HOLD; k++) {
		STEP();
		memcpy(est.q, c.ref, sizeof(est.q)); /* a perfect estimate */
		memcpy(est.v, c.ref_v, sizeof(est.v));
	}
	CHECK(c.mode == CTL_HOLD && c.faults == 0);
	/* to the workspace's edge in X (the tracking limit, 0.5 mm, stays out of the way) */
	cmd.goal_seq = 1;
	cmd.goal[AX_X] = cfg.workspace_trans_m;
	for (int k = 0; k < lround(0.5 * rate_hz); k++) {
		STEP();
		memcpy(est.q, c.ref, sizeof(est.q));
		memcpy(est.v, c.ref_v, sizeof(est.v));
	}
	CHECK(c.mode == CTL_HOLD && c.faults == 0 && c.ref[AX_X] == cfg.workspace_trans_m);
	/* a speed spike of one cycle, then a pose beyond the margin for the persistence: no fault */
	est.v[AX_Z] = 2.0 * cfg.envelope_speed_trans_m_s;
	STEP();
	est.v[AX_Z] = 0.0;
	for (int k = 0; k < 5; k++)
		STEP();
	est.q[AX_X] = cfg.workspace_trans_m + 1.5 * cfg.envelope_margin_trans_m;
	for (int k = 0; k < persist; k++)
		STEP();
	CHECK(c.faults == 0 && c.mode == CTL_HOLD);
	/* longer: the fault, and a landing */
	STEP();
	STEP();
	CHECK(c.faults == CTL_FAULT_ENVELOPE && c.envelope_axis == (1u << AX_X));
	STEP();
	CHECK(c.mode == CTL_LANDING);

	/* the pads: flat at the workspace's bottom is fine, tilted there a corner touches */
	CHECK(ctl_init(&c, &cfg, &rig, &lin, dt, err, sizeof(err)) == 0);
	const double low_flat[AX_COUNT] = {0, 0, -cfg.workspace_trans_m, 0, 0, 0};
	const double low_tilted[AX_COUNT] = {0, 0, -cfg.workspace_trans_m, cfg.workspace_rot_rad,
					     cfg.workspace_rot_rad, 0}; /* about x and y */
	int pad = -1;
	double g1 = model_pad_gap_min_m(&rig, low_flat, &pad);
	double g2 = model_pad_gap_min_m(&rig, low_tilted, &pad);
	/* by hand: the feet 28 mm below the platform's origin, 20 mm out in x and y, over pads
	 * 29.5 mm down: 0.5 mm flat; tilted 1 degree about x and y a corner drops
	 * 2 x 20 mm x sin(1 degree) = 0.70 mm (and the feet's height shifts by 28 mm (1 - cos)) */
	CHECK_NEAR(g1, 0.5e-3, 1e-9);
	CHECK(g2 < -0.18e-3 && g2 > -0.22e-3);
	cmd = (struct ctl_command){0};
	est = (struct est_state){0};
	t = 0.0;
	est.valid = true;
	est.q[AX_Z] = model_landed_z_m(&rig);
	cmd.goal_seq = 3;
	memcpy(cmd.goal, low_tilted, sizeof(cmd.goal));
	STEP();
	CHECK(c.goals_rejected == 1 && c.goals_near_pads == 1);
	cmd.goal_seq = 4;
	memcpy(cmd.goal, low_flat, sizeof(cmd.goal));
	STEP();
	CHECK(c.goals_accepted == 1 && c.goals_rejected == 1);
#undef STEP
	fprintf(stderr, "feet over their pads: %.3f mm low and flat, %.3f mm low and tilted\n",
		g1 * 1e3, g2 * 1e3);
}

static const struct test_case cases[] = {
	{"reusing_w_over_a_micrometre_costs_less_than_the_fit_itself",
	 test_reusing_w_over_a_micrometre_costs_less_than_the_fit_itself},
	{"envelope_faults_on_the_estimate_and_goals_near_the_pads",
	 test_envelope_faults_on_the_estimate_and_goals_near_the_pads},
	{"tuning_keeps_the_integral_action", test_tuning_keeps_the_integral_action},
	{"goals_from_outside_are_checked_with_a_reason",
	 test_goals_from_outside_are_checked_with_a_reason},
	{"silent_sensors_are_detected_and_left_out", test_silent_sensors_are_detected_and_left_out},
	{"landing_references_reach_the_pads_below_the_touchdown_limit",
	 test_landing_references_reach_the_pads_below_the_touchdown_limit},
	{"paper_plant_every_sensor_lost_stays_on_the_pads",
	 test_paper_plant_every_sensor_lost_stays_on_the_pads},
	{"gains_are_derived_or_overridden_per_axis", test_gains_are_derived_or_overridden_per_axis},
	{"lifts_off_and_holds_the_nominal_pose", test_lifts_off_and_holds_the_nominal_pose},
	{"stabilises_the_unstable_theta_mode", test_stabilises_the_unstable_theta_mode},
	{"reaches_a_half_millimetre_x_goal_within_one_second",
	 test_reaches_a_half_millimetre_x_goal_within_one_second},
	{"rejects_bad_goals_in_the_core_too", test_rejects_bad_goals_in_the_core_too},
	{"currents_never_exceed_limits", test_currents_never_exceed_limits},
	{"lands_gently_and_switches_off", test_lands_gently_and_switches_off},
	{"holds_with_plant_off_by_20_percent", test_holds_with_plant_off_by_20_percent},
	{"a_new_goal_preempts_without_a_jump", test_a_new_goal_preempts_without_a_jump},
	{"losing_the_pose_lands_on_what_is_left", test_losing_the_pose_lands_on_what_is_left},
	{"field_plant_three_vertical_sensors_lost_lands_gently",
	 test_field_plant_three_vertical_sensors_lost_lands_gently},
	{"field_plant_every_sensor_lost_ends_on_the_pads",
	 test_field_plant_every_sensor_lost_ends_on_the_pads},
	{"one_lost_sensor_is_tolerated", test_one_lost_sensor_is_tolerated},
	{"estop_lands_and_reset_allows_a_new_lift_off",
	 test_estop_lands_and_reset_allows_a_new_lift_off},
	{"an_estop_during_lift_off_ramps_out_from_where_it_was",
	 test_an_estop_during_lift_off_ramps_out_from_where_it_was},
	{"a_backend_failure_latches_a_fault_and_lands",
	 test_a_backend_failure_latches_a_fault_and_lands},
	{"holds_and_moves_the_field_plant", test_holds_and_moves_the_field_plant},
};
TEST_MAIN(cases)
