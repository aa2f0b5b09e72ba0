/* fuzz_params.c - libFuzzer target for parameter loading: any text as a YAML parameter
 * file (params_store_load_yaml_text), then every configuration table loaded from it
 * (params_load: rig, controller, ctl_model, sim, loop, can, and the node's own, whose
 * flags are bools). Checked: a refused file or table says why (a
 * non-empty message); an accepted table holds only finite values within each parameter's
 * range. A crash, a sanitizer report or a failed check is a finding.
 *
 *   build/clang/fuzz_params [-max_total_time=S] NEW_CORPUS_DIR test/fuzz/corpus/params
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/app/node_params.h"
#include "maglev/controller.h"
#include "maglev/ctl_model.h"
#include "maglev/hw_sim.h"
#include "maglev/hw_socketcan.h"
#include "maglev/loop.h"
#include "maglev/params.h"
#include "maglev/rig.h"

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_table(const struct param_table *t, void *obj, size_t obj_size,
			struct param_source *src)
{
	char err[256] = "";

	memset(obj, 0, obj_size);
	if (params_load(t, obj, src, err, sizeof(err)) != 0) {
		REQUIRE(err[0] != '\0');
		return;
	}
	for (size_t k = 0; k < t->n; k++) {
		const struct param_desc *d = &t->desc[k];
		const size_t field = d->type == PARAM_BOOL ? sizeof(bool)
				     : d->type == PARAM_INT || d->type == PARAM_ENUM ? sizeof(int)
							    : sizeof(double);
		REQUIRE(d->offset + field <= obj_size);
		const double v = params_value(d, obj);
		REQUIRE(isfinite(v) && v >= d->min && v <= d->max);
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct params_store st;
	static struct rig_params rp;
	static struct ctl_config cc;
	static struct sim_config sc;
	static struct plant_config pc;
	static struct loop_config lc;
	static struct ctl_model_config mc;
	static struct hw_socketcan_config can;
	static struct node_params np;
	char err[256] = "";

	params_store_init(&st);
	if (params_store_load_yaml_text(&st, (const char *)data, size, "", err, sizeof(err))) {
		REQUIRE(err[0] != '\0');
		return 0;
	}
	struct param_source src = params_store_source(&st);
	check_table(&rig_param_table, &rp, sizeof(rp), &src);
	check_table(&ctl_param_table, &cc, sizeof(cc), &src);
	check_table(&hw_sim_param_table, &sc, sizeof(sc), &src);
	check_table(&plant_param_table, &pc, sizeof(pc), &src);
	check_table(&loop_param_table, &lc, sizeof(lc), &src);
	check_table(&ctl_model_param_table, &mc, sizeof(mc), &src);
	check_table(&hw_socketcan_param_table, &can, sizeof(can), &src);
	check_table(&node_param_table, &np, sizeof(np), &src);
	return 0;
}
