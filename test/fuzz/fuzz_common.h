/* fuzz_common.h - what every libFuzzer target of the package shares. */
#ifndef MAGLEV_FUZZ_COMMON_H
#define MAGLEV_FUZZ_COMMON_H

#include <stdlib.h>

/* A failed invariant is a finding: abort, so libFuzzer keeps the input. */
#define REQUIRE(c)                                                                         \
	do {                                                                               \
		if (!(c))                                                                  \
			abort();                                                           \
	} while (0)

#endif
