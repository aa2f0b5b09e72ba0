/* test_params.c - configuration from YAML: the package's files load; a missing, non-
 * numeric or out-of-range value is refused with its key named. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "maglev/controller.h"
#include "maglev/ctl_model.h"
#include "maglev/hw_sim.h"
#include "maglev/hw_socketcan.h"
#include "maglev/loop.h"
#include "maglev/params.h"
#include "testlib.h"

static struct params_store st;
static char err[256];

static void load_package_files(void)
{
	CHECK(params_store_load_package(&st, MAGLEV_SOURCE_DIR, err, sizeof(err)) == 0);
}

/* One home per parameter: a key in two of the concern files is refused, naming both. */
TEST(a_parameter_in_two_files_is_refused_naming_both)
{
	char dir[128], path[256];
	static struct params_store dup;

	snprintf(dir, sizeof(dir), "/tmp/maglev_test_params_%d", (int)getpid());
	snprintf(path, sizeof(path), "%s/config", dir);
	CHECK(mkdir(dir, 0700) == 0 && mkdir(path, 0700) == 0);
	for (int f = 0; f < PARAMS_PACKAGE_FILES; f++) {
		snprintf(path, sizeof(path), "%s/config/%s", dir, params_package_files[f]);
		FILE *fp = fopen(path, "w");
		CHECK(fp != NULL);
		if (!fp)
			return;
		/* every file its own key; limits.yaml repeats rig.yaml's */
		if (f == 2)
			fprintf(fp, "rig:\n  centering:\n    current_limit_a: 3.0\n");
		else if (f == 0)
			fprintf(fp, "rig:\n  centering:\n    current_limit_a: 2.0\n");
		else
			fprintf(fp, "key_%d: 1\n", f);
		fclose(fp);
	}
	CHECK(params_store_load_package(&dup, dir, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strstr(err, "config/limits.yaml: rig/centering/current_limit_a is also in "
			  "config/rig.yaml") != NULL);
	for (int f = 0; f < PARAMS_PACKAGE_FILES; f++) {
		snprintf(path, sizeof(path), "%s/config/%s", dir, params_package_files[f]);
		unlink(path);
	}
	snprintf(path, sizeof(path), "%s/config", dir);
	rmdir(path);
	rmdir(dir);
}

TEST(the_package_files_load)
{
	struct rig_params rp;
	struct ctl_config cc;
	struct sim_config sc;
	struct plant_config pc;
	struct ctl_model_config mc;
	struct loop_config lc;
	char plant[32];

	load_package_files();
	struct param_source src = params_store_source(&st);
	CHECK(params_load(&rig_param_table, &rp, &src, err, sizeof(err)) == 0);
	CHECK(params_load(&ctl_param_table, &cc, &src, err, sizeof(err)) == 0);
	CHECK(params_load(&hw_sim_param_table, &sc, &src, err, sizeof(err)) == 0);
	CHECK(params_load(&plant_param_table, &pc, &src, err, sizeof(err)) == 0);
	CHECK(params_load(&ctl_model_param_table, &mc, &src, err, sizeof(err)) == 0);
	CHECK(params_load(&loop_param_table, &lc, &src, err, sizeof(err)) == 0);
	CHECK_NEAR(rp.kind[RIG_LEVITATING].paper_k_force_n_per_a, 0.79, 0);
	CHECK_NEAR(rp.kind[RIG_CENTERING].turns, 1000, 0);
	CHECK_NEAR(cc.workspace_trans_m, 1e-3, 0);
	CHECK_NEAR(lc.rate_hz, 2000, 0);
	CHECK_NEAR(lc.lock_memory, 1.0, 0);
	CHECK_NEAR(lc.cpu, -1.0, 0);
	CHECK(src.get_str(src.ctx, "sim/plant", plant, sizeof(plant)) == 0);
	CHECK(strcmp(plant, "field") == 0);
	CHECK(pc.kind == PLANT_FIELD && mc.kind == CTL_MODEL_FIELD);
	CHECK(pc.field_degree == 4 && pc.field_magnet_layers == 8 && sc.seed == 1);
}

/* A name parameter (PARAM_ENUM): one of its names, its default when absent; another name,
 * a number or a missing required one is an error that names the key and lists the names;
 * a failed load leaves the field as it was. */
TEST(a_name_parameter_takes_only_its_names)
{
	static const char *const colours[] = {"red", "green", "blue", NULL};
	struct paint {
		double alpha;
		int colour;
	} p = {0.5, 7};
	const struct param_desc with_default[] = {
		PARAM_ENUM_ENTRY("paint/colour", struct paint, colour, 1, colours, "a colour"),
	};
	const struct param_desc required[] = {
		PARAM_ENUM_ENTRY("paint/colour", struct paint, colour, NAN, colours, "a colour"),
	};
	const struct param_table t = {"paint", with_default, 1}, r = {"paint", required, 1};
	static struct params_store s;
	params_store_init(&s);
	struct param_source src = params_store_source(&s);

	CHECK(with_default[0].min == 0 && with_default[0].max == 2);
	CHECK(params_load(&t, &p, &src, err, sizeof(err)) == 0);
	CHECK(p.colour == 1 && p.alpha == 0.5);
	CHECK(strcmp(params_enum_name(&with_default[0], p.colour), "green") == 0);
	CHECK(strcmp(params_enum_name(&with_default[0], 3), "?") == 0);
	CHECK(params_load(&r, &p, &src, err, sizeof(err)) == MAGLEV_ENOENT);
	CHECK(strcmp(err, "paint/colour: missing (red, green or blue)") == 0);
	CHECK(params_store_set(&s, "paint/colour", "blue") == 0);
	CHECK(params_load(&r, &p, &src, err, sizeof(err)) == 0);
	CHECK(p.colour == 2);
	CHECK(params_store_set(&s, "paint/colour", "Blue") == 0);
	CHECK(params_load(&t, &p, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "paint/colour: 'Blue' is not a colour (red, green or blue)") == 0);
	CHECK(p.colour == 2);
	CHECK(params_store_set(&s, "paint/colour", "2") == 0); /* an index is not a name */
	CHECK(params_load(&t, &p, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(p.colour == 2);
	/* the package's three, by the names users write */
	CHECK(params_store_set(&s, "sim/plant", "wooden") == 0);
	struct plant_config pc;
	CHECK(params_load(&plant_param_table, &pc, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "sim/plant: 'wooden' is not a plant (paper or field)") == 0);
	CHECK(params_store_set(&s, "sim/plant", "paper") == 0);
	CHECK(params_load(&plant_param_table, &pc, &src, err, sizeof(err)) == 0);
	CHECK(pc.kind == PLANT_PAPER);
	CHECK(params_store_set(&s, "ctl_model/model", "paper") == 0);
	struct ctl_model_config mc;
	CHECK(params_load(&ctl_model_param_table, &mc, &src, err, sizeof(err)) == 0);
	CHECK(mc.kind == CTL_MODEL_PAPER);
	CHECK(params_store_set(&s, "can/layout", "classic") == 0);
	struct hw_socketcan_config cc;
	CHECK(hw_socketcan_load_config(&cc, &src, err, sizeof(err)) == 0);
	CHECK(cc.layout == CAN_LAYOUT_CLASSIC);
	CHECK(params_store_set(&s, "can/layout", "FD") == 0);
	CHECK(hw_socketcan_load_config(&cc, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "can/layout: 'FD' is not a layout (classic or fd)") == 0);
}

static bool rig_load_fails_with(const char *text)
{
	struct rig_params rp;
	struct param_source src = params_store_source(&st);
	int rc = params_load(&rig_param_table, &rp, &src, err, sizeof(err));

	if (rc == 0 || !strstr(err, text)) {
		fprintf(stderr, "expected '%s', got %d '%s'\n", text, rc, err);
		return false;
	}
	return true;
}

TEST(bad_values_are_named)
{
	load_package_files();
	CHECK(params_store_set(&st, "rig/levitating/current_limit_a", "-2") == 0);
	CHECK(rig_load_fails_with("rig/levitating/current_limit_a: -2 is outside"));
	load_package_files();
	CHECK(params_store_set(&st, "rig/centering/turns", "many") == 0);
	CHECK(rig_load_fails_with("rig/centering/turns: not a number"));
	load_package_files();
	CHECK(params_store_set(&st, "rig/magnet_br_t", "nan") == 0);
	CHECK(rig_load_fails_with("rig/magnet_br_t: must be finite"));
}

TEST(a_missing_required_value_is_named)
{
	char path[512];

	params_store_init(&st);
	snprintf(path, sizeof(path), "%s/config/controller.yaml", MAGLEV_SOURCE_DIR);
	CHECK(params_store_load_yaml(&st, path, "", err, sizeof(err)) == 0);
	CHECK(rig_load_fails_with("rig/centering/turns: missing"));
}

TEST(malformed_yaml_is_refused)
{
	const char *bad[] = {
		"rig: [1, [2], 3]\n",           /* a list in a list */
		"rig: [1, {a: 2}]\n",           /* a mapping in a list */
		"[1, 2]\n",                     /* a list, not a mapping */
		"? [1]\n: 2\n",                /* a list as a key */
		"a[0]: 1\n",                    /* a list element's key written by hand */
		"rig:\n  a: 1\n b: :\n",        /* syntax */
		"- 1\n- 2\n",                   /* not a mapping */
		"a: &x 1\nb: *x\n",             /* alias */
		"a/b: 1\n",                     /* '/' in a key */
		"rig:\n  a: 1\n  a: 2\n",       /* a key twice: the second would win unseen */
		"rig:\n  a: [1, 2]\nrig:\n  a: 3\n", /* the same, across two mappings */
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		params_store_init(&st);
		err[0] = '\0';
		CHECK(params_store_load_yaml_text(&st, bad[i], strlen(bad[i]), "", err,
						  sizeof(err)) != 0);
		CHECK(strncmp(err, "YAML", 4) == 0);
	}
	params_store_init(&st);
	CHECK(params_store_load_yaml(&st, "/nonexistent/x.yaml", "", err, sizeof(err)) != 0);
}

TEST(nested_keys_become_paths)
{
	const char *y = "a:\n  b:\n    c: 1.5\n  d: 2\ne: 3\n";
	double v;

	params_store_init(&st);
	CHECK(params_store_load_yaml_text(&st, y, strlen(y), "", err, sizeof(err)) == 0);
	struct param_source src = params_store_source(&st);
	CHECK(src.get(src.ctx, "a/b/c", &v) == 0 && v == 1.5);
	CHECK(src.get(src.ctx, "a/d", &v) == 0 && v == 2);
	CHECK(src.get(src.ctx, "e", &v) == 0 && v == 3);
	CHECK(src.get(src.ctx, "a/b", &v) == MAGLEV_ENOENT);
}

/* Lists: in YAML (block or flow), from a tool's --set text, and through a table entry that
 * checks each element and says which one is wrong. */
TEST(lists_load_and_each_element_is_checked)
{
	struct gains {
		double k[4];
		int n_k;
		double x;
	} g;
	const struct param_desc d[] = {
		PARAM_LIST_ENTRY("a/k", struct gains, k, n_k, 2.0, 0, 10, "1/s"),
		PARAM_ENTRY("a/x", struct gains, x, 1.0, 0, 10, "m"),
	};
	const struct param_table t = {"a", d, 2};
	const char *y = "a:\n  k: [1, 2.5, 3]\n  m:\n    - 4\n    - 5\n  e: []\n";
	double v[8];
	int n;

	CHECK(d[0].count == 4 && d[1].count == 0);
	params_store_init(&st);
	CHECK(params_store_load_yaml_text(&st, y, strlen(y), "", err, sizeof(err)) == 0);
	struct param_source src = params_store_source(&st);
	CHECK(src.get_list(src.ctx, "a/k", v, 8, &n) == 0 && n == 3 && v[0] == 1 && v[1] == 2.5 &&
	      v[2] == 3);
	CHECK(src.get_list(src.ctx, "a/m", v, 8, &n) == 0 && n == 2 && v[1] == 5);
	CHECK(src.get_list(src.ctx, "a/e", v, 8, &n) == 0 && n == 0);
	CHECK(src.get_list(src.ctx, "a/k", v, 2, &n) == MAGLEV_ERANGE);
	CHECK(src.get_list(src.ctx, "a/none", v, 8, &n) == MAGLEV_ENOENT);
	CHECK(params_store_list_len(&st, "a/k") == 3);
	/* a list is not a number, and a number not a list */
	CHECK(src.get(src.ctx, "a/k", v) == MAGLEV_EINVAL);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == 0);
	CHECK(g.n_k == 3 && g.k[0] == 1 && g.k[2] == 3 && g.k[3] == 2.0 && g.x == 1.0);
	CHECK(params_store_set(&st, "a/x", "[1]") == 0); /* (set: a scalar whatever its text) */
	CHECK(params_store_set_text(&st, "a/x", "[1, 2]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "a/x: not a number (a list)") == 0);
	CHECK(params_store_set(&st, "a/x", "3") == 0);
	CHECK(params_store_set(&st, "a/k", "3") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "a/k: must be a list of at most 4 numbers, e.g. [1, 2]") == 0);
	/* --set's flow lists */
	CHECK(params_store_set_text(&st, "a/k", "[0,2e-5, 7 ,1]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == 0);
	CHECK(g.n_k == 4 && g.k[1] == 2e-5 && g.k[2] == 7);
	CHECK(params_store_set_text(&st, "a/k", "[]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == 0);
	CHECK(g.n_k == 0 && g.k[0] == 2.0 && g.k[3] == 2.0); /* all their default */
	const char *malformed[] = {"[1,,2]", "[1", "[[1]]", "[1,]", "[,1]", "[ ]x", "[1, {2}]"};
	for (size_t i = 0; i < MAGLEV_ARRAY_SIZE(malformed); i++)
		CHECK(params_store_set_text(&st, "a/k", malformed[i]) == MAGLEV_EINVAL);
	/* each element: its index in the message */
	CHECK(params_store_set_text(&st, "a/k", "[1, 11, 2]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strcmp(err, "a/k[1]: 11 is outside 0 .. 10 1/s") == 0);
	CHECK(params_store_set_text(&st, "a/k", "[1, 2, x]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "a/k[2]: not a number") == 0);
	CHECK(params_store_set_text(&st, "a/k", "[1, nan]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_EINVAL);
	CHECK(strcmp(err, "a/k[1]: must be finite") == 0);
	CHECK(params_store_set_text(&st, "a/k", "[1, 2, 3, 4, 5]") == 0);
	CHECK(params_load(&t, &g, &src, err, sizeof(err)) == MAGLEV_ERANGE);
	CHECK(strcmp(err, "a/k: more than 4 values") == 0);
	/* a source without lists (the plug-ins' own): a value there is not taken for absent */
	struct param_source scalar_only = {&st, src.get, src.get_str, NULL};
	CHECK(params_store_set(&st, "a/k", "3") == 0);
	CHECK(params_load(&t, &g, &scalar_only, err, sizeof(err)) == MAGLEV_EINVAL);
}

static const struct test_case cases[] = {
	{"a_parameter_in_two_files_is_refused_naming_both",
	 test_a_parameter_in_two_files_is_refused_naming_both},
	{"the_package_files_load", test_the_package_files_load},
	{"a_name_parameter_takes_only_its_names", test_a_name_parameter_takes_only_its_names},
	{"bad_values_are_named", test_bad_values_are_named},
	{"a_missing_required_value_is_named", test_a_missing_required_value_is_named},
	{"malformed_yaml_is_refused", test_malformed_yaml_is_refused},
	{"nested_keys_become_paths", test_nested_keys_become_paths},
	{"lists_load_and_each_element_is_checked", test_lists_load_and_each_element_is_checked},
};
TEST_MAIN(cases)
