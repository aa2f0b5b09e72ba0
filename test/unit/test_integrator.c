/* test_integrator.c - the plant's RK4 integration, driven through the simulated rig, against closed-form solutions of
 * the paper's linear model: free vibration of Z with the paper's damping, and the growth
 * of the unstable theta mode. */
#include <string.h>

#include "maglev/hw_sim.h"
#include "testlib.h"

static struct rig rig;
static struct plant plant;
static struct hw_sim sim;

/* Hold the bias currents (the paper's operating point) for `seconds` of loop time. */
static void run_open_loop(double period_s, double seconds)
{
	struct hw_command cmd;
	struct hw_sample s;
	long n = lround(seconds / period_s);

	cmd.n_coils = rig.n_coils;
	cmd.enable = true;
	memcpy(cmd.current_a, plant.lin.bias_a, sizeof(cmd.current_a));
	hw_sim_set_currents(&sim, plant.lin.bias_a); /* no amplifier transient */
	for (long k = 0; k < n; k++) {
		CHECK(hw_read(&sim.hw, &s) == 0);
		CHECK(hw_write(&sim.hw, &cmd) == 0);
	}
}

static void open_sim(double rate_hz, double period_s)
{
	struct sim_config cfg;
	struct plant_config pc;
	char err[256];

	test_load_rig(&rig);
	test_load_sim(&cfg, &pc);
	cfg.rate_hz = rate_hz;
	cfg.noise_scale = 0.0;
	CHECK(plant_open(&plant, &rig, &pc, err, sizeof(err)) == 0);
	CHECK(hw_sim_open(&sim, &plant, &cfg, period_s, err, sizeof(err)) == 0);
}

/* z(t) of m z'' + c z' + k z = 0 from z0 at rest. */
static double damped(double m, double c, double k, double z0, double t)
{
	double wn = sqrt(k / m), zeta = c / (2 * sqrt(k * m));
	double wd = wn * sqrt(1 - zeta * zeta);

	return z0 * exp(-zeta * wn * t) * (cos(wd * t) + zeta * wn / wd * sin(wd * t));
}

static double z_error_after(double rate_hz, double t_end)
{
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0};
	const double z0 = 0.5e-3;

	open_sim(rate_hz, 1e-3);
	q[AX_Z] = z0;
	plant_set_state(&plant, q, v);
	run_open_loop(1e-3, t_end);
	plant_state(&plant, q, v);
	return q[AX_Z] - damped(0.22, 0.66, plant.lin.K[AX_Z][AX_Z], z0, t_end);
}

TEST(free_vibration_of_z_matches_the_closed_form)
{
	double e = z_error_after(10000, 2.0);

	CHECK(fabs(e) < 1e-12);
	/* theta started at exactly zero and the model is decoupled: it stays there */
	double q[AX_COUNT], v[AX_COUNT];
	plant_state(&plant, q, v);
	CHECK_NEAR(q[AX_THETA], 0.0, 1e-15);
}

TEST(rk4_converges_at_fourth_order)
{
	double e1 = fabs(z_error_after(1000, 1.0));
	double e2 = fabs(z_error_after(2000, 1.0));

	/* halving the step divides the error by 2^4 = 16 (allow 12..20) */
	CHECK(e2 > 0.0);
	CHECK(e1 / e2 > 12.0 && e1 / e2 < 20.0);
}

TEST(theta_grows_at_the_model_rate)
{
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0};
	const double th0 = 1e-6;

	open_sim(10000, 1e-3);
	q[AX_THETA] = th0;
	plant_set_state(&plant, q, v);
	run_open_loop(1e-3, 0.2);
	plant_state(&plant, q, v);
	/* I theta'' + c theta' - k theta = 0: theta = sum of two exponentials */
	double I = plant.lin.inertia[AX_THETA], c = plant.lin.damping[AX_THETA];
	double k = -plant.lin.K[AX_THETA][AX_THETA];
	double disc = sqrt(c * c + 4 * I * k);
	double r1 = (-c + disc) / (2 * I), r2 = (-c - disc) / (2 * I);
	double A = th0 * r2 / (r2 - r1), Bc = th0 - A;
	double expect = A * exp(r1 * 0.2) + Bc * exp(r2 * 0.2);
	CHECK(expect > 100 * th0);
	CHECK_NEAR(q[AX_THETA] / expect, 1.0, 1e-9);
}

static const struct test_case cases[] = {
	{"free_vibration_of_z_matches_the_closed_form",
	 test_free_vibration_of_z_matches_the_closed_form},
	{"rk4_converges_at_fourth_order", test_rk4_converges_at_fourth_order},
	{"theta_grows_at_the_model_rate", test_theta_grows_at_the_model_rate},
};
TEST_MAIN(cases)
