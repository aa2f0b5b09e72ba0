/* test_sim.c - the simulated rig's electrics and sensors: the coils' resistance and
 * inductance from their winding, amplifiers with a bandwidth and a supply limit (less the
 * back-EMF of the moving magnets), gap sensors
 * with quantisation and latency. */
#include <string.h>

#include "maglev/hw_sim.h"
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
	const struct rig_kind_params *lev = &rig.params.kind[RIG_LEVITATING];
	/* 960 turns of 0.45 mm copper on a 22.5 mm mean diameter */
	double r = 1.72e-8 * 960 * MAGLEV_PI * 0.0225 / (MAGLEV_PI * 0.225e-3 * 0.225e-3);
	CHECK_NEAR(rig_coil_resistance_ohm(lev), r, 1e-9 * r);
	CHECK_NEAR(rig_coil_resistance_ohm(lev), 7.34, 0.01);
	/* Wheeler: 31.6e-6 N^2 a^2 / (6a + 9b + 10c), a = 11.25 mm, b = 40 mm, c = 7.5 mm */
	CHECK_NEAR(rig_coil_inductance_h(lev),
		   31.6e-6 * 960.0 * 960 * 0.01125 * 0.01125 / (6 * 0.01125 + 9 * 0.04 + 10 * 0.0075),
		   1e-12);
	CHECK(rig_coil_inductance_h(lev) > 5e-3 && rig_coil_inductance_h(lev) < 10e-3);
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
	/* a large step: slew-limited by the 24 V supply across L and R. One 0.1 ms substep
	 * (a loop period of 0.1 ms): the first-order loop alone would make 1.43 A of it, the
	 * supply allows the RL response to 24 V, (24/R - i)(1 - exp(-R dt/L)) = 0.33 A. */
	char err[256];
	CHECK(open_sim_period(1e-4, 1e-4, err, sizeof(err)) == 0);
	CHECK(sim.substeps == 1);
	double L = rig_coil_inductance_h(&rig.params.kind[RIG_LEVITATING]);
	double R = rig_coil_resistance_ohm(&rig.params.kind[RIG_LEVITATING]);
	sp[g] = 2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], 24.0 / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
	CHECK(i[g] < 0.4);
	for (int k = 0; k < 100; k++)
		write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], 2.0, 1e-6);
	CHECK_NEAR(i[coil("coil_centering_A")], 0.0, 0.0);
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
	double L = rig_coil_inductance_h(&rig.params.kind[RIG_LEVITATING]);
	double R = rig_coil_resistance_ohm(&rig.params.kind[RIG_LEVITATING]);
	plant_state(&plant, q, v);
	v[AX_Z] = 0.5;
	plant_set_state(&plant, q, v);
	double emf = plant.lin.B[AX_Z][g] * 0.5; /* V: N/A x m/s */
	CHECK(fabs(emf) > 0.2);
	sp[g] = 2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], (24.0 - emf) / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
	/* the other way: the same headroom lost or gained with the sign of the motion */
	CHECK(open_sim_period(1e-4, 1e-4, err, sizeof(err)) == 0);
	v[AX_Z] = -0.5;
	plant_set_state(&plant, q, v);
	sp[g] = -2.0;
	write_once(sp);
	hw_sim_currents(&sim, i);
	CHECK_NEAR(i[g], (-24.0 + emf) / R * (1 - exp(-R * 1e-4 / L)), 1e-12);
}

/* The field plant's magnets are thin dipole layers or single dipoles, by a parameter: the
 * same rig then needs a (slightly) different levitating current for its weight. */
TEST(field_plant_magnets_as_layers_or_dipoles)
{
	static struct plant p1, p8;
	struct sim_config cfg;
	struct plant_config pc;
	char err[256];

	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	pc.kind = PLANT_FIELD;
	pc.field_magnet_layers = 1;
	CHECK(plant_open(&p1, &rig, &pc, err, sizeof(err)) == 0);
	pc.field_magnet_layers = 8;
	CHECK(plant_open(&p8, &rig, &pc, err, sizeof(err)) == 0);
	int g = coil("coil_levitating_G");
	printf("levitating bias: dipoles %.5f A, 8 layers %.5f A\n", p1.lin.bias_a[g],
	       p8.lin.bias_a[g]);
	CHECK(p1.field->magnet[RIG_LEVITATING].n_layers == 1);
	CHECK(p8.field->magnet[RIG_LEVITATING].n_layers == 8);
	CHECK(fabs(p1.lin.bias_a[g] - p8.lin.bias_a[g]) > 1e-4);
	CHECK(fabs(p1.lin.bias_a[g] - p8.lin.bias_a[g]) < 0.05 * fabs(p8.lin.bias_a[g]));
	plant_close(&p1);
	plant_close(&p8);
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
	{"field_plant_magnets_as_layers_or_dipoles", test_field_plant_magnets_as_layers_or_dipoles},
	{"back_emf_of_the_moving_platform_takes_supply_headroom",
	 test_back_emf_of_the_moving_platform_takes_supply_headroom},
	{"amplifiers_follow_with_their_bandwidth_and_slew_limit",
	 test_amplifiers_follow_with_their_bandwidth_and_slew_limit},
	{"gap_readings_are_quantised_and_late", test_gap_readings_are_quantised_and_late},
	{"sensors_faster_than_the_integration_and_too_much_latency",
	 test_sensors_faster_than_the_integration_and_too_much_latency},
};
TEST_MAIN(cases)
