/* test_deviation.c - the simulated rig's hidden truth (sim/deviation/, plant.h and
 * hw_sim.h): each deviation against a law it must obey, independent of how it is coded.
 *
 *   a coil's field scale    the force is linear in a coil's field: scaling it is the
 *                           nominal rig with that coil's current scaled (same trajectory)
 *   magnets' remanence      the force is linear in each magnet's too: a common scale is
 *                           every current scaled; one magnet's adds up pair by pair
 *   the mass                an unpowered platform falls as the heavier damped mass, and
 *                           rests lower on its pads by the extra weight over their stiffness
 *   the centre of mass      rigid-body mechanics: at rest, the origin's acceleration and the
 *                           angular acceleration from the wrench about the origin, moved to
 *                           the offset centre of mass; unpowered, no rotation at all
 *   the sensors             each reads nominal + gain (gap - nominal) + offset
 *   the controller          never sees any of it: its model is the description's
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "maglev/ctl_model.h"
#include "maglev/hw_sim.h"
#include "maglev/linalg.h"
#include "maglev/plant.h"
#include "testlib.h"

static struct rig rig;

/* The package's sim/ configuration of plant kind, the field plant with its tables at
 * every stage (exact linearity: the polynomial is a fit, refitted to each rig). */
static void config(struct sim_config *sc, struct plant_config *pc, int kind)
{
	test_load_rig(&rig);
	test_load_sim(sc, pc);
	pc->kind = kind;
	pc->field_degree = 0;
}

/* Steps of dt from the nominal pose at rest, currents i held; the pose at the end. */
static void run(struct plant *p, const double i[], int steps, double dt, double q[AX_COUNT])
{
	double q0[AX_COUNT] = {0}, v0[AX_COUNT] = {0}, v[AX_COUNT];
	plant_set_state(p, q0, v0);
	for (int k = 0; k < steps; k++)
		plant_step(p, i, dt);
	plant_state(p, q, v);
}

static void coil_scale_is_its_current_scaled(int kind)
{
	static struct plant nominal, deviated;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double i[MAGLEV_MAX_COILS], is[MAGLEV_MAX_COILS], qn[AX_COUNT], qd[AX_COUNT];

	config(&sc, &pc, kind);
	CHECK(plant_open(&nominal, &rig, &pc, err, sizeof(err)) == 0);
	const int c = test_coil(&rig, "coil_centering_A"), g = test_coil(&rig, "coil_levitating_G");
	pc.dev.coil_force_scale[c] = 1.13;
	pc.dev.coil_force_scale[g] = 0.91;
	pc.dev.n_coil_force_scale = rig.n_coils;
	CHECK(plant_open(&deviated, &rig, &pc, err, sizeof(err)) == 0);
	CHECK(deviated.deviated);
	/* the bias, and 0.3 A more in the centering coil: it moves */
	for (int j = 0; j < rig.n_coils; j++)
		i[j] = is[j] = nominal.lin.bias_a[j];
	i[c] += 0.3;
	is[c] = 1.13 * i[c];
	is[g] = 0.91 * i[g];
	run(&deviated, i, 200, 1e-4, qd);
	run(&nominal, is, 200, 1e-4, qn);
	printf("%s plant, 20 ms: deviated x %.6f um, nominal with the currents scaled %.6f um\n",
	       plant_kind_name(kind), qd[AX_X] * 1e6, qn[AX_X] * 1e6);
	CHECK(fabs(qd[AX_X]) > 1e-6 || fabs(qd[AX_Y]) > 1e-6);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(qd[a], qn[a], 1e-12 + 1e-9 * fabs(qn[a]));
	/* and it differs from the nominal rig with the same currents */
	run(&nominal, i, 200, 1e-4, qn);
	double diff = 0.0;
	for (int a = 0; a < AX_COUNT; a++)
		diff += fabs(qd[a] - qn[a]);
	CHECK(diff > 1e-7);
	plant_close(&nominal);
	plant_close(&deviated);
}

TEST(a_coils_field_scale_is_its_current_scaled_field_plant)
{
	coil_scale_is_its_current_scaled(PLANT_FIELD);
}

TEST(a_coils_field_scale_is_its_current_scaled_paper_plant)
{
	coil_scale_is_its_current_scaled(PLANT_PAPER);
}

TEST(a_magnets_remanence_scales_the_forces_on_it_alone)
{
	static struct plant nominal, deviated;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double i[MAGLEV_MAX_COILS], is[MAGLEV_MAX_COILS], qn[AX_COUNT], qd[AX_COUNT];

	config(&sc, &pc, PLANT_FIELD);
	CHECK(plant_open(&nominal, &rig, &pc, err, sizeof(err)) == 0);
	/* a common scale b of every magnet: every current scaled by b */
	for (int j = 0; j < rig.n_coils; j++)
		pc.dev.magnet_br_scale[j] = 1.04;
	pc.dev.n_magnet_br_scale = rig.n_coils;
	CHECK(plant_open(&deviated, &rig, &pc, err, sizeof(err)) == 0);
	for (int j = 0; j < rig.n_coils; j++) {
		i[j] = nominal.lin.bias_a[j] + 0.05 * (j % 3);
		is[j] = 1.04 * i[j];
	}
	run(&deviated, i, 100, 1e-4, qd);
	run(&nominal, is, 100, 1e-4, qn);
	for (int a = 0; a < AX_COUNT; a++)
		CHECK_NEAR(qd[a], qn[a], 1e-12 + 1e-9 * fabs(qn[a]));
	/* one magnet's at a time: the wrench per ampere is the sum over the magnets of each
	 * one's share times its scale, at a pose off the nominal one */
	static double W[AX_COUNT][MAGLEV_MAX_COILS], Wj[AX_COUNT][MAGLEV_MAX_COILS],
		sum[AX_COUNT][MAGLEV_MAX_COILS];
	const double pose[AX_COUNT] = {2e-4, -1e-4, 3e-4, 4e-3, -2e-3, 5e-3};
	double b[MAGLEV_MAX_COILS], e[MAGLEV_MAX_COILS];
	memset(sum, 0, sizeof(sum));
	for (int j = 0; j < rig.n_coils; j++)
		b[j] = 0.95 + 0.1 * j / (rig.n_coils - 1);
	for (int j = 0; j < rig.n_coils; j++) {
		for (int k = 0; k < rig.n_coils; k++)
			e[k] = k == j;
		field_rig_set_scales(nominal.field, NULL, e);
		field_rig_wrench_matrix_fast(nominal.field, pose, Wj);
		for (int a = 0; a < AX_COUNT; a++)
			for (int c = 0; c < rig.n_coils; c++)
				sum[a][c] += b[j] * Wj[a][c];
	}
	field_rig_set_scales(nominal.field, NULL, b);
	field_rig_wrench_matrix_fast(nominal.field, pose, W);
	double worst = 0.0, norm = 0.0;
	for (int a = 0; a < AX_COUNT; a++)
		for (int c = 0; c < rig.n_coils; c++) {
			worst = fmax(worst, fabs(W[a][c] - sum[a][c]));
			norm = fmax(norm, fabs(W[a][c]));
		}
	CHECK(worst <= 1e-12 * norm);
	/* the direct (exact) evaluation takes the same scales */
	static double Wd[AX_COUNT][MAGLEV_MAX_COILS];
	field_rig_wrench_matrix(nominal.field, pose, Wd);
	const int g = test_coil(&rig, "coil_levitating_G");
	CHECK_NEAR(Wd[AX_Z][g], W[AX_Z][g], 2e-3 * fabs(W[AX_Z][g]));
	field_rig_set_scales(nominal.field, NULL, NULL);
	CHECK(!nominal.field->deviated);
	plant_close(&nominal);
	plant_close(&deviated);
}


static void mass_scale_case(int kind)
{
	static struct plant p;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double q[AX_COUNT], v[AX_COUNT], zero[MAGLEV_MAX_COILS] = {0};

	config(&sc, &pc, kind);
	pc.dev.mass_scale = 1.3;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	/* at rest on the pads, 0.3 m g lower than the description by their stiffness */
	plant_state(&p, q, v);
	const double g = rig.params.gravity_m_s2, m = 1.3 * rig.body.mass_kg;
	CHECK_NEAR(q[AX_Z] - plant_rest_z_m(&rig),
		   -0.3 * rig.body.mass_kg * g / (rig.n_pads * rig.params.pad_stiffness_n_per_m),
		   1e-15);
	run(&p, zero, 120, 1e-4, q);
	const double beta = rig.params.damping_trans_n_s_per_m / m;
	CHECK_NEAR(q[AX_Z], test_fallen_z(g, beta, 0.012), 1e-9);
	/* (the nominal mass falls measurably differently: beta is 30 % larger) */
	CHECK(fabs(test_fallen_z(g, beta * 1.3, 0.012) - q[AX_Z]) > 1e-8);
	plant_close(&p);
}

TEST(a_heavier_platform_falls_as_the_heavier_damped_mass_field_plant)
{
	mass_scale_case(PLANT_FIELD);
}

TEST(a_heavier_platform_falls_as_the_heavier_damped_mass_paper_plant)
{
	mass_scale_case(PLANT_PAPER);
}

TEST(an_offset_centre_of_mass_moves_as_a_rigid_body_does)
{
	static struct plant p;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double q[AX_COUNT], v[AX_COUNT], i[MAGLEV_MAX_COILS], zero[MAGLEV_MAX_COILS] = {0};
	const double r[3] = {3e-4, -2e-4, 1e-4};

	config(&sc, &pc, PLANT_FIELD);
	pc.dev.mass_scale = 0.9;
	memcpy(pc.dev.com_offset_m, r, sizeof(r));
	pc.dev.n_com_offset_m = 3;
	/* the weight alone, uniform, without the damping (which acts at the origin): the body
	 * falls without turning, wherever its centre */
	const double c_trans = rig.params.damping_trans_n_s_per_m;
	const double c_rot = rig.params.damping_rot_n_m_s;
	rig.params.damping_trans_n_s_per_m = rig.params.damping_rot_n_m_s = 0.0;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	run(&p, zero, 50, 1e-4, q);
	for (int a = AX_PSI; a < AX_COUNT; a++)
		CHECK_NEAR(q[a], 0.0, 1e-15);
	CHECK_NEAR(q[AX_X], 0.0, 1e-15);
	CHECK_NEAR(q[AX_Z], -0.5 * rig.params.gravity_m_s2 * 0.005 * 0.005, 1e-12);
	plant_close(&p);
	rig.params.damping_trans_n_s_per_m = c_trans;
	rig.params.damping_rot_n_m_s = c_rot;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	/* powered at rest at the nominal pose: the wrench about the origin (F, t_O) moved to
	 * the centre of mass C = R r: the body turns at alpha = I^-1 (t_O - r x F) and its
	 * origin accelerates at a_C - alpha x r, a_C = F / m - g z (at rest: no w x w x r) */
	for (int j = 0; j < rig.n_coils; j++)
		i[j] = p.lin.bias_a[j] + 0.2 * ((j % 4) - 1.5);
	double F[3], tO[3], R[3][3], pose0[AX_COUNT] = {0}, rxF[3], tC[3], alpha[3], axr[3];
	la_pose_rotation(pose0, R);
	field_rig_wrench_fast(p.field, pose0, R, i, F, tO);
	la_cross(r, F, rxF);
	const double m = 0.9 * rig.body.mass_kg;
	for (int k = 0; k < 3; k++)
		tC[k] = tO[k] - rxF[k];
	for (int k = 0; k < 3; k++) /* principal axes along the platform's (rig_build) */
		alpha[k] = tC[k] / (0.9 * rig.body.inertia_kg_m2[k][k]);
	la_cross(alpha, r, axr);
	const double dt = 1e-7;
	run(&p, i, 1, dt, q);
	plant_state(&p, q, v);
	for (int k = 0; k < 3; k++) {
		const double a_origin = F[k] / m - (k == 2 ? rig.params.gravity_m_s2 : 0.0) - axr[k];
		CHECK_NEAR(v[k] / dt, a_origin, 1e-4 * fabs(a_origin) + 1e-6);
		CHECK_NEAR(v[3 + k] / dt, alpha[k], 1e-4 * fabs(alpha[k]) + 1e-4);
	}
	/* the offset is felt: r x F against the torque about the origin */
	CHECK(la_norm3(rxF) > 1e-2 * la_norm3(tO));
	/* the paper plant's linear model has no such term: refused, with the reason */
	pc.kind = PLANT_PAPER;
	plant_close(&p);
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == MAGLEV_ENOTSUP);
	CHECK(strstr(err, "sim/deviation/com_offset_m") != NULL);
	plant_close(&p);
}

TEST(each_sensor_reads_its_offset_and_gain)
{
	static struct plant p;
	static struct hw_sim sim;
	struct sim_config sc;
	struct plant_config pc;
	struct hw_sample s;
	char err[256];

	config(&sc, &pc, PLANT_PAPER);
	sc.noise_scale = 0.0;
	for (int k = 0; k < rig.n_sensors; k++) {
		sc.sensor_offset_m[k] = (k - 3.5) * 4e-6;
		sc.sensor_gain[k] = 1.0 + (k % 3 - 1) * 0.02;
	}
	sc.n_sensor_offset_m = sc.n_sensor_gain = rig.n_sensors;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	const double pose[AX_COUNT] = {1e-4, -2e-4, 3e-4, 2e-3, -1e-3, 4e-3}, v0[AX_COUNT] = {0};
	plant_set_state(&p, pose, v0);
	CHECK(hw_sim_open(&sim, &p, &sc, 1e-3, err, sizeof(err)) == 0);
	CHECK(hw_read(&sim.hw, &s) == 0);
	const double res = rig.params.sensor_resolution_m;
	for (int k = 0; k < rig.n_sensors; k++) {
		const struct rig_sensor *rs = &rig.sensor[k];
		/* the gap by the geometry: the beam from the face along its axis meets the
		 * target's plane (rig.h) */
		const double gap = rig_sensor_gap_m(rs, pose);
		const double want = rs->nominal_gap_m + sc.sensor_gain[k] * (gap - rs->nominal_gap_m) +
				    sc.sensor_offset_m[k];
		CHECK_NEAR(s.gap_m[k], want, 0.5 * res + 1e-15);
	}
	hw_close(&sim.hw);
	/* one value too few: refused, naming it */
	sc.n_sensor_gain = rig.n_sensors - 1;
	CHECK(hw_sim_open(&sim, &p, &sc, 1e-3, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "sim/deviation/sensor_gain") != NULL);
	plant_close(&p);
}

TEST(lists_that_do_not_suit_the_rig_are_refused)
{
	static struct plant p;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];

	config(&sc, &pc, PLANT_FIELD);
	pc.dev.n_coil_force_scale = 13;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "coil_force_scale: 13 values for the rig's 14 coils") != NULL);
	pc.dev.n_coil_force_scale = 0;
	pc.dev.n_magnet_br_scale = 2;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "magnet_br_scale") != NULL);
	pc.dev.n_magnet_br_scale = 0;
	pc.dev.n_com_offset_m = 2;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "com_offset_m") != NULL);
	/* from the YAML text, through the table: ranges per element */
	static struct params_store st;
	struct param_source src = params_store_source(&st);
	static const char bad_range[] = "sim:\n  deviation:\n    mass_scale: 1.1\n"
					"    coil_force_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1.7]\n";
	params_store_init(&st);
	CHECK(params_store_load_yaml_text(&st, bad_range, sizeof(bad_range) - 1, "", err,
					  sizeof(err)) == 0);
	CHECK(params_load(&plant_param_table, &pc, &src, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "sim/deviation/coil_force_scale[13]: 1.7 is outside 0.5 .. 1.5") != NULL);
	static const char bad_kind[] = "sim:\n  deviation:\n    sensor_gain: 1.02\n";
	params_store_init(&st);
	CHECK(params_store_load_yaml_text(&st, bad_kind, sizeof(bad_kind) - 1, "", err,
					  sizeof(err)) == 0);
	CHECK(params_load(&hw_sim_param_table, &sc, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "sim/deviation/sensor_gain: must be a list") != NULL);
}

/* The controller's model is the description's, whatever the plant hides: offered the
 * deviated plant's tables and linearisation, it builds its own, equal to the bit to the
 * model an undeviated plant's give (test_plant: that one is the model's own). */
TEST(the_controllers_model_never_sees_the_deviations)
{
	static struct plant nominal, deviated;
	static struct ctl_model mn, md;
	struct sim_config sc;
	struct plant_config pc;
	struct ctl_model_config mc = {0};
	char err[256];

	config(&sc, &pc, PLANT_FIELD);
	CHECK(plant_open(&nominal, &rig, &pc, err, sizeof(err)) == 0);
	pc.dev.coil_force_scale[0] = 1.1;
	pc.dev.n_coil_force_scale = rig.n_coils;
	pc.dev.mass_scale = 1.05;
	CHECK(plant_open(&deviated, &rig, &pc, err, sizeof(err)) == 0);
	mc.kind = CTL_MODEL_FIELD;
	mc.field_degree = 0;
	mc.field_magnet = pc.field_magnet;
	mc.field_magnet_layers = pc.field_magnet_layers;
	mc.field_magnet_face_nodes = pc.field_magnet_face_nodes;
	CHECK(ctl_model_build(&mn, &rig, &mc, nominal.field, &nominal.lin, err, sizeof(err)) == 0);
	CHECK(ctl_model_build(&md, &rig, &mc, deviated.field, &deviated.lin, err, sizeof(err)) ==
	      0);
	CHECK(memcmp(mn.lin.inertia, md.lin.inertia,
		     sizeof(mn.lin) - offsetof(struct lin_model, inertia)) == 0);
	/* while the plant's own differs: its coil 0 pulls 10 % harder, its mass 5 % more */
	CHECK_NEAR(deviated.lin.inertia[AX_X], 1.05 * mn.lin.inertia[AX_X], 1e-15);
	int worst_axis = 0;
	for (int a = 1; a < AX_COUNT; a++)
		if (fabs(nominal.lin.B[a][0]) > fabs(nominal.lin.B[worst_axis][0]))
			worst_axis = a;
	CHECK_NEAR(deviated.lin.B[worst_axis][0], 1.1 * nominal.lin.B[worst_axis][0],
		   1e-3 * fabs(nominal.lin.B[worst_axis][0]));
	ctl_model_free(&mn);
	ctl_model_free(&md);
	plant_close(&nominal);
	plant_close(&deviated);
}

static const struct test_case cases[] = {
	{"a_coils_field_scale_is_its_current_scaled_field_plant",
	 test_a_coils_field_scale_is_its_current_scaled_field_plant},
	{"a_coils_field_scale_is_its_current_scaled_paper_plant",
	 test_a_coils_field_scale_is_its_current_scaled_paper_plant},
	{"a_magnets_remanence_scales_the_forces_on_it_alone",
	 test_a_magnets_remanence_scales_the_forces_on_it_alone},
	{"a_heavier_platform_falls_as_the_heavier_damped_mass_field_plant",
	 test_a_heavier_platform_falls_as_the_heavier_damped_mass_field_plant},
	{"a_heavier_platform_falls_as_the_heavier_damped_mass_paper_plant",
	 test_a_heavier_platform_falls_as_the_heavier_damped_mass_paper_plant},
	{"an_offset_centre_of_mass_moves_as_a_rigid_body_does",
	 test_an_offset_centre_of_mass_moves_as_a_rigid_body_does},
	{"each_sensor_reads_its_offset_and_gain", test_each_sensor_reads_its_offset_and_gain},
	{"lists_that_do_not_suit_the_rig_are_refused",
	 test_lists_that_do_not_suit_the_rig_are_refused},
	{"the_controllers_model_never_sees_the_deviations",
	 test_the_controllers_model_never_sees_the_deviations},
};
TEST_MAIN(cases)
