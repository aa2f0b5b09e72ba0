/* lat_hist.h - a histogram of durations with 1 us bins, written by one real-time thread
 * (every cycle: a wake-up latency, a plug-in's time) and read by one other thread as
 * windows: each take gives what was added since the one before (its counts, p50, p99, the
 * largest), so the reader publishes a window at its own rate without the writer stopping.
 *
 * Counts are relaxed atomic 64-bit words: the writer is the only one to store them, the
 * reader keeps the counts it saw last. A duration of LAT_HIST_BINS us or more goes to the
 * last bin (and is still the window's largest, exactly).
 */
#ifndef MAGLEV_LAT_HIST_H
#define MAGLEV_LAT_HIST_H

#include <stdint.h>

#include "maglev/common.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LAT_HIST_BINS 1024      /* bin k: [k, k+1) us; the last: 1023 us and up */
#define LAT_HIST_BIN_S 1e-6

/* One window, as the reader takes it. */
struct lat_window {
	uint64_t samples;           /* added in the window */
	uint64_t samples_total;     /* since the start */
	double p50_s, p99_s;        /* the upper edge of the bin holding the median / the 99th
				     * percentile (so: at most 1 us above the true one); NAN
				     * without samples; from the last bin: the window's max */
	double max_s;               /* the largest in the window (0 without samples) */
	double max_total_s;         /* the largest since the start */
	uint32_t n_bins;            /* counts[0 .. n_bins-1] hold every sample (the rest 0) */
	uint32_t counts[LAT_HIST_BINS];
};

struct lat_hist;

/* Allocate / free (start-up, shutdown). NULL when out of memory. */
struct lat_hist *lat_hist_create(void);
void lat_hist_destroy(struct lat_hist *h);

/* Add one duration, ns (negative counts as 0). The one writer thread. RT: wait-free. */
void lat_hist_add(struct lat_hist *h, int64_t ns);

/* The window since the last take (the first: since the start) into w. The one reader
 * thread. Not RT (a pass over the bins). */
void lat_hist_take(struct lat_hist *h, struct lat_window *w);

/* The percentile bin of counts (n samples): the upper edge in s of the bin where the
 * cumulative count first reaches ceil(frac * n). NAN for n == 0. Any thread. */
double lat_hist_percentile_s(const uint32_t counts[], uint32_t n_bins, uint64_t n, double frac);

#ifdef __cplusplus
}
#endif

#endif
