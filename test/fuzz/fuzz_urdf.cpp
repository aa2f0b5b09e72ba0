// fuzz_urdf.cpp - libFuzzer target for the URDF to rig conversion: any text as the robot
// description (rig_urdf_parse with urdfdom), then rig_build with the package's parameters.
// Checked: a refused description says why; an accepted rig has finite positions, unit
// axes, its coils and sensors within the array sizes, at least 6 sensors, a positive mass
// and a symmetric inertia with a positive diagonal. A crash, a sanitizer report or a
// failed check is a finding.
//
//   build/clang/fuzz_urdf [-max_total_time=S] -max_len=65536 NEW_CORPUS_DIR test/fuzz/corpus/urdf
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

extern "C" {
#include "maglev/params.h"
#include "maglev/rig.h"
#include "maglev/rig_urdf.h"
}

#include "fuzz_common.h"

static struct rig_params g_params;

extern "C" int LLVMFuzzerInitialize(int *, char ***)
{
	static struct params_store st;
	char err[256];
	if (params_store_load_package(&st, MAGLEV_SOURCE_DIR, err, sizeof(err)))
		std::abort();
	struct param_source src = params_store_source(&st);
	if (params_load(&rig_param_table, &g_params, &src, err, sizeof(err)))
		std::abort();
	return 0;
}

static bool unit(const double v[3])
{
	return std::fabs(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) - 1.0) < 1e-6;
}

static bool finite3(const double v[3])
{
	return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static struct rig_frame frames[RIG_URDF_MAX_FRAMES];
	static struct rig rig;
	struct rig_body body;
	char err[256] = "";
	int n = 0;
	const std::string xml(reinterpret_cast<const char *>(data), size);

	std::memset(&body, 0, sizeof(body));
	if (rig_urdf_parse(xml.c_str(), frames, RIG_URDF_MAX_FRAMES, &n, &body, err,
			   sizeof(err))) {
		REQUIRE(err[0] != '\0');
		return 0;
	}
	REQUIRE(n >= 0 && n <= RIG_URDF_MAX_FRAMES);
	if (rig_build(&rig, frames, n, &body, &g_params, err, sizeof(err))) {
		REQUIRE(err[0] != '\0');
		return 0;
	}
	REQUIRE(rig.n_coils > 0 && rig.n_coils <= MAGLEV_MAX_COILS);
	REQUIRE(rig.n_sensors >= 6 && rig.n_sensors <= MAGLEV_MAX_SENSORS);
	for (int j = 0; j < rig.n_coils; j++) {
		const struct rig_coil &c = rig.coil[j];
		REQUIRE(finite3(c.pos_m) && finite3(c.magnet_pos_m) && unit(c.axis) &&
			unit(c.magnet_axis));
	}
	for (int k = 0; k < rig.n_sensors; k++) {
		const struct rig_sensor &s = rig.sensor[k];
		REQUIRE(finite3(s.pos_m) && finite3(s.target_m) && unit(s.axis) &&
			unit(s.target_normal) && std::isfinite(s.nominal_gap_m));
	}
	REQUIRE(std::isfinite(rig.body.mass_kg) && rig.body.mass_kg > 0.0);
	for (int i = 0; i < 3; i++) {
		REQUIRE(rig.body.inertia_kg_m2[i][i] > 0.0);
		for (int k = 0; k < 3; k++)
			REQUIRE(std::isfinite(rig.body.inertia_kg_m2[i][k]) &&
				std::fabs(rig.body.inertia_kg_m2[i][k] - rig.body.inertia_kg_m2[k][i]) <=
					1e-12 * std::fabs(rig.body.inertia_kg_m2[i][i]));
	}
	return 0;
}
