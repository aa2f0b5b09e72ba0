/* test_rig.c - the rig description from the URDF, and bad URDFs refused with a reason. */
#include <math.h>
#include <string.h>

#include "maglev/params.h"
#include "maglev/rig_urdf.h"
#include "testlib.h"

static struct rig_frame frames[RIG_URDF_MAX_FRAMES];
static int n_frames;
static struct rig_body body;
static struct rig_params params;
static struct rig rig;
static char err[256];

static void load(void)
{
	char path[512];
	struct rig good;

	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", MAGLEV_SOURCE_DIR);
	CHECK(rig_urdf_parse_file(path, frames, RIG_URDF_MAX_FRAMES, &n_frames, &body, err,
				  sizeof(err)) == 0);
	test_load_rig(&good);
	params = good.params;
}

static int find(const char *name)
{
	for (int i = 0; i < n_frames; i++)
		if (strcmp(frames[i].name, name) == 0)
			return i;
	return -1;
}

static void drop(const char *name)
{
	int i = find(name);

	CHECK(i >= 0);
	frames[i] = frames[--n_frames];
}

static bool build_fails_with(const char *text)
{
	int rc = rig_build(&rig, frames, n_frames, &body, &params, err, sizeof(err));

	if (rc == 0 || !strstr(err, text)) {
		fprintf(stderr, "expected an error with '%s', got rc %d '%s'\n", text, rc, err);
		return false;
	}
	return rig.n_coils == 0; /* nothing half-built is left */
}

TEST(the_package_urdf_builds_the_paper_rig)
{
	load();
	CHECK(rig_build(&rig, frames, n_frames, &body, &params, err, sizeof(err)) == 0);
	CHECK(rig.n_coils == 14);
	CHECK(rig.n_sensors == 8);
	CHECK(rig.n_pads == 4);
	CHECK_NEAR(rig.body.mass_kg, 0.22, 0);
	CHECK_NEAR(rig.body.inertia_kg_m2[2][2], 3.24e-4, 1e-15);
	int kinds[RIG_KIND_COUNT] = {0};
	for (int j = 0; j < rig.n_coils; j++)
		kinds[rig.coil[j].kind]++;
	CHECK(kinds[RIG_CENTERING] == 8 && kinds[RIG_STABILIZING] == 2 &&
	      kinds[RIG_LEVITATING] == 4);
}

TEST(a_missing_magnet_is_named)
{
	load();
	drop("magnet_centering_Cp");
	CHECK(build_fails_with("coil_centering_Cp: no paired magnet"));
}

TEST(a_missing_coil_is_named)
{
	load();
	drop("coil_levitating_H");
	CHECK(build_fails_with("magnet_levitating_H: no paired coil"));
}

TEST(a_non_finite_position_is_refused)
{
	load();
	frames[find("coil_stabilizing_E")].pos_m[1] = NAN;
	CHECK(build_fails_with("coil_stabilizing_E: pose is not finite"));
}

TEST(a_sensor_without_an_axis_is_refused)
{
	load();
	memset(frames[find("gap_sensor_3")].R, 0, sizeof(frames[0].R));
	CHECK(build_fails_with("gap_sensor_3"));
}

TEST(too_few_or_unobserving_sensors_are_refused)
{
	load();
	drop("gap_sensor_5");
	drop("gap_sensor_6"); /* nothing sees X any more, six sensors remain */
	CHECK(build_fails_with("no gap sensor sees axis x"));
	load();
	drop("gap_sensor_1");
	drop("gap_sensor_2");
	drop("gap_sensor_3");
	CHECK(build_fails_with("at least 6"));
}

TEST(bad_inertia_is_refused)
{
	load();
	body.mass_kg = NAN;
	CHECK(build_fails_with("mass"));
	load();
	body.inertia_kg_m2[1][1] = -1e-4;
	CHECK(build_fails_with("positive definite"));
}

TEST(bad_urdf_text_is_refused)
{
	struct rig_body b;
	int n;

	CHECK(rig_urdf_parse("this is not xml", frames, RIG_URDF_MAX_FRAMES, &n, &b, err,
			     sizeof(err)) != 0);
	CHECK(rig_urdf_parse("<robot name='r'><link name='maglev_base'/></robot>", frames,
			     RIG_URDF_MAX_FRAMES, &n, &b, err, sizeof(err)) != 0);
	CHECK(strstr(err, "maglev_platform") != NULL);
	CHECK(rig_urdf_parse("<robot name='r'><link name='maglev_base'/>"
			     "<link name='maglev_platform'><inertial><mass value='0.2'/>"
			     "<inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
			     "<joint name='j' type='fixed'><parent link='maglev_base'/>"
			     "<child link='maglev_platform'/></joint></robot>",
			     frames, RIG_URDF_MAX_FRAMES, &n, &b, err, sizeof(err)) != 0);
	CHECK(strstr(err, "floating") != NULL);
}

/* urdfdom 3.0 takes parts of the text it cannot parse as a printf format (ros/urdfdom#243);
 * this material name wrote through a stray pointer in the fuzzer (a SEGV). Refused first. */
TEST(a_percent_sign_is_refused_before_urdfdom_sees_it)
{
	struct rig_body b;
	int n;

	CHECK(rig_urdf_parse("<robot name='r'>\n<material name='alum%nium'>"
			     "<color rgba='0.7 0.7 0.0.4 1'/></material>\n</robot>",
			     frames, RIG_URDF_MAX_FRAMES, &n, &b, err, sizeof(err)) != 0);
	CHECK(strstr(err, "'%' (line 2)") != NULL);
	CHECK(strstr(err, "printf format") != NULL);
	/* the same '%' spelt as a character reference, which TinyXML would decode */
	CHECK(rig_urdf_parse("<robot name='r'><material name='alum&#37;nium'>"
			     "<color rgba='0.7 0.7 0.0.4 1'/></material></robot>",
			     frames, RIG_URDF_MAX_FRAMES, &n, &b, err, sizeof(err)) != 0);
	CHECK(strstr(err, "numeric character reference ('&#') (line 1)") != NULL);
	CHECK(rig_urdf_parse("<robot name='r'><material name='a&#x25;n'/></robot>", frames,
			     RIG_URDF_MAX_FRAMES, &n, &b, err, sizeof(err)) != 0);
	CHECK(strstr(err, "printf format") != NULL);
}

/* The paper's printed windings (config/paper_windings.yaml over the package's config) are
 * refused, and each of the three reasons alone, with numbers worked out here by hand from
 * the geometry: 1000 turns of 0.5 mm wire are 196.3 mm^2 of copper in a (18 - 8) / 2 x 10 =
 * 50 mm^2 window; a wire that fills 0.7 of it is 20.07 ohm at 20 C, 28.75 ohm at 130 C,
 * and with Wheeler's 7.46 mH, 2 A needs 57.5 V + 7.5 V (0 to 2 A in rig.yaml's 2 ms) from
 * the 24 V supply. (The third, the 1 A centering bias, is test_winding's: it needs the field.) */
TEST(the_papers_printed_windings_are_refused_with_each_reason)
{
	static struct params_store st;
	struct param_source src;
	char path[512];

	load();
	CHECK(params_store_load_package(&st, MAGLEV_SOURCE_DIR, err, sizeof(err)) == 0);
	snprintf(path, sizeof(path), "%s/config/paper_windings.yaml", MAGLEV_SOURCE_DIR);
	CHECK(params_store_load_yaml(&st, path, "", err, sizeof(err)) == 0);
	src = params_store_source(&st);
	CHECK(params_load(&rig_param_table, &params, &src, err, sizeof(err)) == 0);
	CHECK(params.operating_point == RIG_OP_CONFIGURED);
	CHECK(build_fails_with("rig/centering/wire_d_m: 1000 turns of 0.500 mm wire need 196.3 "
			       "mm^2 of copper, 3.93 of the 50.0 mm^2 window"));
	CHECK(strstr(err, "cannot be wound") != NULL);
	/* a wire that fits, on the paper's 24 V and 2 A */
	for (int k = 0; k < RIG_KIND_COUNT; k++)
		params.kind[k].wire_d_m = 0.0;
	const double a_cu = 0.7 * 0.005 * 0.010 / 1000, r20 = 1.72e-8 * 1000 * MAGLEV_PI * 0.013 / a_cu;
	const double r_hot = r20 * (1 + 0.00393 * 110);
	const double L = 31.6e-6 * 1000.0 * 1000 * 0.0065 * 0.0065 /
			 (6 * 0.0065 + 9 * 0.010 + 10 * 0.005);
	char want[256];
	snprintf(want, sizeof(want),
		 "rig/amplifier/supply_v: 24 V cannot drive the centering coils to their 2 A limit: "
		 "%.3g V through the winding hot (%.2f ohm at 130 C) and %.3g V for L di/dt "
		 "(%.2f mH",
		 2 * r_hot, r_hot, 2 * L / params.amp_rise_time_s, 1e3 * L);
	CHECK(build_fails_with(want));
	CHECK_NEAR(r_hot, 28.75, 0.005);
	/* the supply that suffices builds it, its windings the hand-computed ones */
	params.amp_supply_v = 2 * r_hot + 2 * L / params.amp_rise_time_s + 0.01;
	CHECK(rig_build(&rig, frames, n_frames, &body, &params, err, sizeof(err)) == 0);
	CHECK_NEAR(rig.winding[RIG_CENTERING].r20_ohm, r20, 1e-9 * r20);
	CHECK_NEAR(rig.winding[RIG_CENTERING].inductance_h, L, 1e-12);
	CHECK_NEAR(rig.winding[RIG_CENTERING].wire_d_m, sqrt(4 * a_cu / MAGLEV_PI), 1e-12);
	/* a wire that fits though not derived: its own R (0.2 mm: 0.031 mm^2 a turn) */
	params.kind[RIG_CENTERING].wire_d_m = 0.2e-3;
	params.amp_supply_v = 1000.0;
	CHECK(rig_build(&rig, frames, n_frames, &body, &params, err, sizeof(err)) == 0);
	const double r02 = 1.72e-8 * 1000 * MAGLEV_PI * 0.013 / (0.25 * MAGLEV_PI * 0.04e-6);
	CHECK_NEAR(rig.winding[RIG_CENTERING].r20_ohm, r02, 1e-9 * r02);
	params.kind[RIG_CENTERING].wire_d_m = NAN;
	CHECK(build_fails_with("rig/centering/wire_d_m"));
}

static const struct test_case cases[] = {
	{"the_papers_printed_windings_are_refused_with_each_reason",
	 test_the_papers_printed_windings_are_refused_with_each_reason},
	{"the_package_urdf_builds_the_paper_rig", test_the_package_urdf_builds_the_paper_rig},
	{"a_missing_magnet_is_named", test_a_missing_magnet_is_named},
	{"a_missing_coil_is_named", test_a_missing_coil_is_named},
	{"a_non_finite_position_is_refused", test_a_non_finite_position_is_refused},
	{"a_sensor_without_an_axis_is_refused", test_a_sensor_without_an_axis_is_refused},
	{"too_few_or_unobserving_sensors_are_refused",
	 test_too_few_or_unobserving_sensors_are_refused},
	{"bad_inertia_is_refused", test_bad_inertia_is_refused},
	{"bad_urdf_text_is_refused", test_bad_urdf_text_is_refused},
	{"a_percent_sign_is_refused_before_urdfdom_sees_it",
	 test_a_percent_sign_is_refused_before_urdfdom_sees_it},
};
TEST_MAIN(cases)
