/* test_plant.c - the plant on its own (plant.h), without the simulated rig around it:
 * unpowered, both plants let the platform fall as a damped point mass does, in closed form;
 * it opens resting on its pads, which then carry the weight. */
#include <stddef.h>
#include <string.h>

#include "maglev/ctl_model.h"
#include "maglev/hw_sim.h"
#include "maglev/plant.h"
#include "testlib.h"

static struct rig rig;


static void falls_like_a_damped_mass(int kind)
{
	static struct plant p;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double q[AX_COUNT] = {0}, v[AX_COUNT] = {0}, zero[MAGLEV_MAX_COILS] = {0};

	test_load_rig(&rig);
	test_load_sim(&sc, &pc);
	pc.kind = kind;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	plant_set_state(&p, q, v);
	const double dt = 1e-4, t_end = 0.012; /* 0.7 mm down: above the pads (1.5 mm) */
	for (int k = 0; k < (int)lround(t_end / dt); k++)
		plant_step(&p, zero, dt);
	plant_state(&p, q, v);
	const double g = rig.params.gravity_m_s2;
	const double beta = rig.params.damping_trans_n_s_per_m / rig.body.mass_kg;
	printf("%s plant, unpowered for %.0f ms: z %.6f mm (closed form %.6f mm)\n",
	       plant_kind_name(kind), t_end * 1e3, q[AX_Z] * 1e3, test_fallen_z(g, beta, t_end) * 1e3);
	CHECK(q[AX_Z] < -0.5e-3 && q[AX_Z] > model_landed_z_m(&rig));
	CHECK_NEAR(q[AX_Z], test_fallen_z(g, beta, t_end), 1e-9);
	CHECK_NEAR(v[AX_Z], -g / beta * (1.0 - exp(-beta * t_end)), 1e-8);
	for (int a = 0; a < AX_COUNT; a++)
		if (a != AX_Z)
			CHECK_NEAR(q[a], 0.0, 1e-12);
	plant_close(&p);
}

TEST(unpowered_paper_plant_falls_as_a_damped_mass)
{
	falls_like_a_damped_mass(PLANT_PAPER);
}

TEST(unpowered_field_plant_falls_as_a_damped_mass)
{
	falls_like_a_damped_mass(PLANT_FIELD);
}

TEST(it_opens_resting_on_its_pads_which_carry_the_weight)
{
	static struct plant p;
	struct sim_config sc;
	struct plant_config pc;
	char err[256];
	double q[AX_COUNT], v[AX_COUNT], w[AX_COUNT];

	test_load_rig(&rig);
	test_load_sim(&sc, &pc);
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	plant_state(&p, q, v);
	CHECK(q[AX_Z] < model_landed_z_m(&rig));
	CHECK_NEAR(q[AX_Z], plant_rest_z_m(&rig), 0.0);
	model_contact_wrench(&rig, q, v, w);
	CHECK_NEAR(w[AX_Z], rig.body.mass_kg * rig.params.gravity_m_s2,
		   1e-9 * rig.body.mass_kg * rig.params.gravity_m_s2);
	plant_close(&p);
	/* an unknown kind is refused, naming the parameter */
	pc.kind = 7;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == MAGLEV_ENOTSUP);
	CHECK(strstr(err, "sim/plant") != NULL);
	CHECK(plant_set_model_error(&p, 1.0, 1.0) == MAGLEV_EINVAL);
}

/* The controller's model takes the field plant's linearisation (bench_open) instead of
 * computing it again: the two are the same to the bit, and a model whose magnets differ
 * from the plant's builds its own. */
TEST(the_controllers_model_shares_the_plants_linearisation_only_when_it_is_its_own)
{
	static struct plant p;
	static struct ctl_model fresh, shared, other;
	struct sim_config sc;
	struct plant_config pc;
	struct ctl_model_config mc = {0};
	char err[256];

	test_load_rig(&rig);
	test_load_sim(&sc, &pc);
	pc.kind = PLANT_FIELD;
	CHECK(plant_open(&p, &rig, &pc, err, sizeof(err)) == 0);
	mc.kind = CTL_MODEL_FIELD;
	mc.field_degree = 0;
	mc.field_magnet = pc.field_magnet;
	mc.field_magnet_layers = pc.field_magnet_layers;
	mc.field_magnet_face_nodes = pc.field_magnet_face_nodes;
	CHECK(ctl_model_build(&fresh, &rig, &mc, p.field, NULL, err, sizeof(err)) == 0);
	CHECK(ctl_model_build(&shared, &rig, &mc, p.field, &p.lin, err, sizeof(err)) == 0);
	/* every field (the struct's padding after n_coils aside) */
	CHECK(fresh.lin.n_coils == shared.lin.n_coils);
	CHECK(memcmp(fresh.lin.inertia, shared.lin.inertia,
		     sizeof(fresh.lin) - offsetof(struct lin_model, inertia)) == 0);
	/* other magnets: tables and linearisation of its own, whatever is offered (its bias
	 * is the dipole line's, not the plant's solid magnets') */
	mc.field_magnet = FIELD_MAGNET_DIPOLE_LINE;
	CHECK(ctl_model_build(&other, &rig, &mc, p.field, &p.lin, err, sizeof(err)) == 0);
	int g = test_coil(&rig, "coil_levitating_G");
	CHECK(fabs(other.lin.bias_a[g] - p.lin.bias_a[g]) > 1e-3); /* 0.780 A against 0.762 A */
	ctl_model_free(&fresh);
	ctl_model_free(&shared);
	ctl_model_free(&other);
	plant_close(&p);
}

static const struct test_case cases[] = {
	{"unpowered_paper_plant_falls_as_a_damped_mass",
	 test_unpowered_paper_plant_falls_as_a_damped_mass},
	{"unpowered_field_plant_falls_as_a_damped_mass",
	 test_unpowered_field_plant_falls_as_a_damped_mass},
	{"it_opens_resting_on_its_pads_which_carry_the_weight",
	 test_it_opens_resting_on_its_pads_which_carry_the_weight},
	{"the_controllers_model_shares_the_plants_linearisation_only_when_it_is_its_own",
	 test_the_controllers_model_shares_the_plants_linearisation_only_when_it_is_its_own},
};
TEST_MAIN(cases)
