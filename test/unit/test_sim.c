/* test_sim.c - the simulated rig's electrics and sensors: the coils' resistance and
 * inductance from their winding, amplifiers with a bandwidth and a supply limit (less the
 * back-EMF of the moving magnets), gap sensors
 * with quantisation and latency. */
#include <string.h>

#include "maglev/hw_sim.h"
#include "maglev/field_rig.h"
#include "maglev/linalg.h"
#include "testlib.h"

static struct rig rig;
static struct plant plant;
static struct hw_sim sim;

static int open_sim_period(double latency_s, double period_s, char *err, size_t errlen)
{
	struct sim_config cfg;
	struct plant_config pc;

	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	cfg.noise_scale = 0.0;
	rig.params.sensor_latency_s = latency_s;
	int rc = plant_open(&plant, &rig, &pc, err, errlen);
	return rc ? rc : hw_sim_open(&sim, &plant, &cfg, period_s, err, errlen);
}

static void open_sim(double latency_s)
{
	char err[256];

	CHECK(open_sim_period(latency_s, 1e-3, err, sizeof(err)) == 0);
}

static int coil(const char *name)
{
	return test_coil(&rig, name);
}

TEST(winding_resistance_and_inductance)
{
	open_sim(1e-4);
	const struct winding *lev = &rig.winding[RIG_LEVITATING];
	const double fill = rig.params.winding.fill_factor;
	/* 960 turns on a 22.5 mm mean diameter, each turn fill x (7.5 mm x 40 mm) / 960 of
	 * copper (config/rig.yaml: the wire that fills the window) */
	double a_cu = fill * 0.0075 * 0.040 / 960;
	double r = 1.72e-8 * 960 * MAGLEV_PI * 0.0225 / a_cu;
	CHECK_NEAR(lev->r20_ohm, r, 1e-9 * r);
	CHECK_NEAR(lev->r20_ohm, 5.34, 0.01);
	/* Wheeler: 31.6e-6 N^2 a^2 / (6a + 9b + 10c), a = 11.25 mm, b = 40 mm, c = 7.5 mm */
	const double L = 31.6e-6 * 960.0 * 960 * 0.01125 * 0.01125 /
			 (6 * 0.01125 + 9 * 0.04 + 10 * 0.0075);
	CHECK_NEAR(lev->inductance_h, L, 1e-12);
	CHECK(L > 5e-3 && L < 10e-3);
	/* the centering coils: 1000 turns in (18 - 8) / 2 x 10 mm, 13 mm mean diameter */
	const double rc = 1.72e-8 * 1000 * MAGLEV_PI * 0.013 / (fill * 0.005 * 0.010 / 1000);
	CHECK_NEAR(rig.winding[RIG_CENTERING].r20_ohm, rc, 1e-9 * rc);
	/* (that the amplifiers use these, at the winding's temperature: the slew tests below) */
}

static void write_once(const double setpoint_a[])
{
	struct hw_command cmd;

	cmd.n_coils = rig.n_coils;
	cmd.enable = true;
	memcpy(cmd.current_a, setpoint_a, sizeof(cmd.current_a));
	CHECK(hw_write(&sim.hw, &cmd) == 0);
}

TEST(amplifiers_follow_with_their_bandwidth_and_slew_limit)
{
	double sp[MAGLEV_MAX_COILS] = {0}, i[MAGLEV_MAX_COILS];

	open_sim(1e-4);
	int g = coil("coil_levitating_G");
	CHECK(g != coil("coil_centering_A"));
	/* a small step: first order, time constant 1 / (2 pi 2 kHz) = 80 us: done in 1 ms */
	sp[g] = 0.01;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], 0.01 * (1 - exp(-2 * MAGLEV_PI * 2000 * 1e-3)), 1e-9);
	/* a large step: slew-limited by the supply (72 V) across L and R. One 0.1 ms substep
	 * (a loop period of 0.1 ms): the first-order loop alone would make 1.43 A of it, the
	 * supply allows the RL response to 72 V, (72/R - i)(1 - exp(-R dt/L)) = 0.95 A. */
	char err[256];
	CHECK(open_sim_period(1e-4, 1e-4, err, sizeof(err)) == 0);
	CHECK(sim.substeps == 1);
	double L = rig.winding[RIG_LEVITATING].inductance_h;
	/* the winding's R at its temperature: the rig starts at rig/winding/start_c */
	double R = rig.winding[RIG_LEVITATING].r20_ohm *
		   (1 + 0.00393 * (rig.params.winding.start_c - 20.0));
	const double vs = rig.params.amp_supply_v;
	sp[g] = 2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], vs / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
	CHECK(i[g] < 1.0);
	for (int k = 0; k < 100; k++)
		write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], 2.0, 1e-6);
	CHECK_NEAR(i[coil("coil_centering_A")], 0.0, 0.0);
}

/* Coil c's flux linkage per ampere of its own current... by reciprocity, the flux of every
 * magnet through coil c: lambda = sum over magnets of integral M . B_c dV (B_c the coil's
 * field per ampere, M = Br / mu0 along the magnet's axis), each magnet a solid cylinder
 * integrated over its volume (Gauss-Legendre in r and along the axis, trapezoidal in the
 * angle), the platform at height z. */
static double flux_linkage(const struct field_rig *fr, int c, double z)
{
	enum { NR = 8, NT = 24, NZ = 8 };
	struct field_coil gl; /* Gauss-Legendre nodes on [0, 1] and [-1/2, 1/2] */
	CHECK(field_coil_init(&gl, 0.0, 2.0, 1.0, 1.0, NR, NZ) == 0);
	const struct rig_coil *cc = &rig.coil[c];
	const double(*Rc)[3] = fr->coil_R[c];
	double lambda = 0.0;
	for (int j = 0; j < rig.n_coils; j++) {
		const struct rig_coil *mj = &rig.coil[j];
		const struct rig_kind_params *kp = &rig.params.kind[mj->kind];
		const double R = 0.5 * kp->magnet_d_m, L = kp->magnet_length_m;
		const double M = rig.params.magnet_br_t / FIELD_MU0;
		const double *u = mj->magnet_axis;
		double e1[3], e2[3], t[3] = {1, 0, 0};
		if (fabs(u[0]) > 0.9) {
			t[0] = 0;
			t[1] = 1;
		}
		la_cross(u, t, e1);
		const double n1 = la_norm3(e1);
		for (int k = 0; k < 3; k++)
			e1[k] /= n1;
		la_cross(u, e1, e2);
		for (int a = 0; a < NR; a++)
			for (int b = 0; b < NT; b++)
				for (int l = 0; l < NZ; l++) {
					const double r = R * gl.r_m[a], th = 2 * MAGLEV_PI * (b + 0.5) / NT;
					const double s = L * gl.z_m[l];
					const double dV = r * R * gl.wr[a] * (2 * MAGLEV_PI / NT) * L * gl.wz[l];
					double x[3], d[3], pl[3], B[3];
					for (int k = 0; k < 3; k++)
						x[k] = mj->magnet_pos_m[k] + s * u[k] + r * cos(th) * e1[k] +
						       r * sin(th) * e2[k];
					x[2] += z;
					for (int k = 0; k < 3; k++)
						d[k] = x[k] - cc->pos_m[k];
					for (int k = 0; k < 3; k++)
						pl[k] = Rc[0][k] * d[0] + Rc[1][k] * d[1] + Rc[2][k] * d[2];
					field_coil_b(&fr->coil[cc->kind], 1.0, pl, B);
					/* u . B in the coil's frame: u rotated there */
					double ub = 0;
					for (int k = 0; k < 3; k++)
						ub += (Rc[0][k] * u[0] + Rc[1][k] * u[1] + Rc[2][k] * u[2]) *
						      B[k];
					lambda += M * ub * dV;
				}
	}
	return lambda;
}

/* The moving magnets induce a voltage in the coils that takes (or gives) supply headroom:
 * with the platform rising at 0.5 m/s (far beyond its travel; the rig's own speeds make
 * millivolts) the levitating coil's first-substep slew changes by e / R. */
TEST(back_emf_of_the_moving_platform_takes_supply_headroom)
{
	char err[256];
	double sp[MAGLEV_MAX_COILS] = {0}, i[MAGLEV_MAX_COILS], q[AX_COUNT], v[AX_COUNT] = {0};

	CHECK(open_sim_period(1e-4, 1e-4, err, sizeof(err)) == 0);
	int g = coil("coil_levitating_G");
	double L = rig.winding[RIG_LEVITATING].inductance_h;
	/* the winding's R at its temperature: the rig starts at rig/winding/start_c */
	double R = rig.winding[RIG_LEVITATING].r20_ohm *
		   (1 + 0.00393 * (rig.params.winding.start_c - 20.0));
	const double vs = rig.params.amp_supply_v;
	plant_state(&plant, q, v);
	v[AX_Z] = 0.5;
	plant_set_state(&plant, q, v);
	double emf = plant.lin.B[AX_Z][g] * 0.5; /* V: N/A x m/s */
	CHECK(fabs(emf) > 0.2);
	sp[g] = 2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], (vs - emf) / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
	/* the other way: the same headroom lost or gained with the sign of the motion */
	CHECK(open_sim_period(1e-4, 1e-4, err, sizeof(err)) == 0);
	v[AX_Z] = -0.5;
	plant_set_state(&plant, q, v);
	sp[g] = -2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], (-vs + emf) / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
}

/* The field plant's magnets are what sim/field_magnet says: a line of 1 or 8 dipoles, or
 * a solid cylinder. Each plant carries the weight with its own levitating bias, and the
 * biases go as the inverse of the levitating pair's force constant with that magnet (one
 * coil and its magnet, 15 mm below its centre, computed on its own): the rig uses the
 * magnets configured, and nothing else changes between the models. */
TEST(field_plant_magnets_as_layers_dipoles_or_solid)
{
	static struct plant pl[3];
	struct sim_config cfg;
	struct plant_config pc;
	char err[256];
	const int model[3] = {FIELD_MAGNET_DIPOLE_LINE, FIELD_MAGNET_DIPOLE_LINE,
			      FIELD_MAGNET_SOLID};
	const int layers[3] = {1, 8, 8};
	double bias[3], kf[3];

	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	pc.kind = PLANT_FIELD;
	int g = coil("coil_levitating_G");
	const struct rig_kind_params *kp = &rig.params.kind[RIG_LEVITATING];
	struct field_coil lev;
	CHECK(field_coil_init(&lev, kp->coil_inner_d_m, kp->coil_outer_d_m, kp->coil_length_m,
			      kp->turns, FIELD_RIG_COIL_NR, field_rig_coil_nz(kp->coil_length_m)) == 0);
	for (int k = 0; k < 3; k++) {
		pc.field_magnet = model[k];
		pc.field_magnet_layers = layers[k];
		pc.field_magnet_face_nodes = 5;
		CHECK(plant_open(&pl[k], &rig, &pc, err, sizeof(err)) == 0);
		const struct field_magnet *mg = &pl[k].field->magnet[RIG_LEVITATING];
		CHECK((int)mg->model == model[k]);
		CHECK(model[k] == FIELD_MAGNET_SOLID ? mg->n_face_r == 5 : mg->n_layers == layers[k]);
		bias[k] = pl[k].lin.bias_a[g];
		const double p[3] = {0, 0, -0.015}, u[3] = {0, 0, 1};
		double f[3], t[3];
		field_magnet_wrench(&lev, 1.0, mg, p, u, f, t);
		kf[k] = f[2];
		CHECK_NEAR(pl[k].lin.bias_residual_w[AX_Z], 0.0, 1e-12);
		printf("%s (%d): levitating bias %.5f A, pair force constant %.5f N/A\n",
		       field_magnet_model_name((enum field_magnet_model)model[k]), layers[k],
		       bias[k], kf[k]);
	}
	for (int k = 0; k < 3; k++) {
		const double want = kf[1] / kf[k]; /* against the 8 layers */
		CHECK_NEAR(bias[k] / bias[1], want, 1e-3 * want);
		plant_close(&pl[k]);
	}
	CHECK(fabs(bias[2] / bias[1] - 1.0) > 0.01); /* the solid magnet differs by 2 % */
}

/* The field plant's back-EMF is the magnets' flux through the coil changing as they move:
 * with the platform rising at 0.5 m/s, e = d lambda / dt = (d lambda / dz) v, lambda from
 * the test's own volume integration over every magnet (reciprocity makes the same number
 * the force per ampere, which the plant's B holds). */
TEST(field_plant_back_emf_is_the_change_of_the_magnets_flux)
{
	static struct plant fp;
	struct sim_config cfg;
	struct plant_config pc;
	char err[256];
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0};

	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	pc.kind = PLANT_FIELD; /* config/sim.yaml's magnets: solid */
	CHECK(plant_open(&fp, &rig, &pc, err, sizeof(err)) == 0);
	v[AX_Z] = 0.5;
	plant_set_state(&fp, q, v);
	const int g = coil("coil_levitating_G"), a = coil("coil_centering_A");
	const int coils[2] = {g, a};
	for (int k = 0; k < 2; k++) {
		const int c = coils[k];
		const double h = 1e-4;
		const double dl_dz =
			(flux_linkage(fp.field, c, h) - flux_linkage(fp.field, c, -h)) / (2 * h);
		const double e = plant_coil_emf_v(&fp, c);
		printf("%s: back-EMF %.6f V at 0.5 m/s; d lambda / dz x v %.6f V (flux of the "
		       "magnets)\n",
		       rig.coil[c].name, e, dl_dz * 0.5);
		CHECK(fabs(dl_dz) > 5e-4); /* G: 0.71 Wb/m; A, across Z: 1.2e-3 */
		CHECK_NEAR(e, dl_dz * 0.5, 2e-4 * fabs(dl_dz * 0.5));
	}
	plant_close(&fp);
}

TEST(gap_readings_are_quantised_and_late)
{
	double sp[MAGLEV_MAX_COILS] = {0}, q[AX_COUNT] = {0}, v[AX_COUNT] = {0};
	struct hw_sample s;
	double res = rig.params.sensor_resolution_m;

	open_sim(2.5e-3);
	res = rig.params.sensor_resolution_m;
	CHECK(res > 0.0);
	/* at the nominal pose (every gap 2 mm), held there by the bias currents */
	memcpy(sp, plant.lin.bias_a, sizeof(sp));
	hw_sim_set_currents(&sim, sp);
	plant_set_state(&plant, q, v);
	write_once(sp);
	write_once(sp);
	write_once(sp);
	CHECK(hw_read(&sim.hw, &s) == 0);
	CHECK_NEAR(s.gap_m[0], 0.002, res);
	for (int k = 0; k < rig.n_sensors; k++)
		CHECK_NEAR(s.gap_m[k] / res, nearbyint(s.gap_m[k] / res), 1e-6);
	q[AX_Z] = 0.3e-3; /* move up: the vertical gaps grow at once, the readings 2.5 ms later */
	plant_set_state(&plant, q, v);
	/* (the paper model's stiffness pulls it back by ~1 um in 3 ms: tolerance below) */
	double t_move = sim.t_s;
	write_once(sp);
	write_once(sp);
	CHECK(hw_read(&sim.hw, &s) == 0);
	CHECK(s.t_s <= sim.t_s - 2.5e-3 + 1e-9);
	CHECK_NEAR(s.gap_m[0], 0.002, res); /* 2 ms after the move: not yet */
	write_once(sp);
	CHECK(hw_read(&sim.hw, &s) == 0);
	CHECK(s.t_s > t_move);
	CHECK_NEAR(s.gap_m[0], 0.0023, 2e-6); /* 3 ms after: there */
}

TEST(sensors_faster_than_the_integration_and_too_much_latency)
{
	struct sim_config cfg;
	struct plant_config pc;
	char err[256];
	double sp[MAGLEV_MAX_COILS] = {0};

	/* 10 kHz sensors on a 2 kHz integration: still 10 samples per 1 ms, none lost */
	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	cfg.rate_hz = 2000;
	CHECK(plant_open(&plant, &rig, &pc, err, sizeof(err)) == 0);
	CHECK(hw_sim_open(&sim, &plant, &cfg, 1e-3, err, sizeof(err)) == 0);
	for (int k = 0; k < 5; k++)
		write_once(sp);
	CHECK_NEAR(sim.next_sample_s, 5e-3 + 1e-4, 1e-9);
	CHECK(sim.ring_count == 51);
	hw_close(&sim.hw);
	/* more latency than the simulated sensors can hold in flight: refused, named */
	CHECK(open_sim_period(0.0099, 1e-3, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strstr(err, "rig/sensor/latency_s") != NULL);
}

static const struct test_case cases[] = {
	{"winding_resistance_and_inductance", test_winding_resistance_and_inductance},
	{"field_plant_magnets_as_layers_dipoles_or_solid",
	 test_field_plant_magnets_as_layers_dipoles_or_solid},
	{"back_emf_of_the_moving_platform_takes_supply_headroom",
	 test_back_emf_of_the_moving_platform_takes_supply_headroom},
	{"amplifiers_follow_with_their_bandwidth_and_slew_limit",
	 test_amplifiers_follow_with_their_bandwidth_and_slew_limit},
	{"field_plant_back_emf_is_the_change_of_the_magnets_flux",
	 test_field_plant_back_emf_is_the_change_of_the_magnets_flux},
	{"gap_readings_are_quantised_and_late", test_gap_readings_are_quantised_and_late},
	{"sensors_faster_than_the_integration_and_too_much_latency",
	 test_sensors_faster_than_the_integration_and_too_much_latency},
};
TEST_MAIN(cases)
