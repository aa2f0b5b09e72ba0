/* test_lat_hist.c - the 1 us histogram of durations (lat_hist.h), against a brute force:
 * the same durations sorted, their percentiles and maximum taken directly. Also written
 * from one thread while another takes windows (and under ThreadSanitizer): every sample
 * is in exactly one window. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/lat_hist.h"
#include "testlib.h"

static int cmp_i64(const void *a, const void *b)
{
	const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
	return (x > y) - (x < y);
}

/* The p-th percentile by rank (the smallest value with at least ceil(p n) at or below). */
static int64_t by_rank(const int64_t *sorted, size_t n, double p)
{
	size_t k = (size_t)ceil(p * (double)n);
	return sorted[(k ? k : 1) - 1];
}

/* Random windows of random durations (some beyond the last bin): each window's counts,
 * p50, p99 and max against the sorted samples. p50/p99 are the upper edge of their
 * sample's 1 us bin: within (0, 1] us above the true percentile. */
TEST(windows_match_the_sorted_samples)
{
	struct lat_hist *h = lat_hist_create();
	static struct lat_window w;
	static int64_t x[20000];
	uint64_t total = 0;
	int64_t total_max = 0;
	srand(7);
	CHECK(h != NULL);
	for (int win = 0; win < 20; win++) {
		const size_t n = (size_t)(1 + rand() % 20000);
		for (size_t k = 0; k < n; k++) {
			/* mostly tens of us, a tail to 2 ms, a few negative (clock steps) */
			const int r = rand() % 1000;
			x[k] = r < 990 ? 2000 + rand() % 60000 : r < 998 ? rand() % 2000000 : -5;
			lat_hist_add(h, x[k]);
			if (x[k] > total_max)
				total_max = x[k];
		}
		total += n;
		lat_hist_take(h, &w);
		for (size_t k = 0; k < n; k++)
			x[k] = x[k] < 0 ? 0 : x[k];
		qsort(x, n, sizeof(x[0]), cmp_i64);
		CHECK(w.samples == n && w.samples_total == total);
		uint64_t sum = 0;
		for (uint32_t k = 0; k < w.n_bins; k++)
			sum += w.counts[k];
		CHECK(sum == n);
		CHECK(w.n_bins == (uint32_t)fmin(LAT_HIST_BINS, (double)(x[n - 1] / 1000 + 1)));
		/* the counts, bin by bin */
		size_t at = 0;
		for (uint32_t b = 0; b + 1 < w.n_bins; b++) {
			uint32_t c = 0;
			while (at < n && x[at] < (int64_t)(b + 1) * 1000)
				at++, c++;
			CHECK(w.counts[b] == c);
		}
		CHECK_NEAR(w.max_s, 1e-9 * (double)x[n - 1], 1e-12);
		CHECK_NEAR(w.max_total_s, 1e-9 * (double)total_max, 1e-12);
		const double ps[2] = {0.5, 0.99};
		const double got[2] = {w.p50_s, w.p99_s};
		for (int i = 0; i < 2; i++) {
			const double truth = 1e-9 * (double)by_rank(x, n, ps[i]);
			if (truth >= (LAT_HIST_BINS - 1) * LAT_HIST_BIN_S) {
				CHECK_NEAR(got[i], w.max_s, 1e-12); /* past the bins: the max */
			} else {
				CHECK(got[i] > truth && got[i] <= truth + LAT_HIST_BIN_S + 1e-12);
			}
		}
	}
	lat_hist_take(h, &w); /* nothing since */
	CHECK(w.samples == 0 && w.n_bins == 0 && isnan(w.p99_s) && w.max_s == 0.0);
	lat_hist_destroy(h);
}

static struct lat_hist *shared;
static atomic_bool writing;
static const uint64_t n_written = 2000000;

static void *writer(void *arg)
{
	(void)arg;
	for (uint64_t k = 0; k < n_written; k++)
		lat_hist_add(shared, (int64_t)(k % 1500) * 1000 + 500);
	atomic_store(&writing, false);
	return NULL;
}

/* Windows taken while a thread writes partition its samples: none lost, none twice; no
 * window's max is below its highest bin. */
TEST(windows_taken_while_writing_partition_the_samples)
{
	static struct lat_window w;
	pthread_t t;
	uint64_t seen = 0;
	shared = lat_hist_create();
	CHECK(shared != NULL);
	atomic_store(&writing, true);
	CHECK(pthread_create(&t, NULL, writer, NULL) == 0);
	int windows = 0;
	while (atomic_load(&writing) || windows == 0) {
		lat_hist_take(shared, &w);
		seen += w.samples;
		if (w.n_bins)
			CHECK(w.max_s >= (double)(w.n_bins - 1) * LAT_HIST_BIN_S);
		windows++;
	}
	pthread_join(t, NULL);
	lat_hist_take(shared, &w);
	seen += w.samples;
	CHECK(seen == n_written && w.samples_total == n_written);
	CHECK_NEAR(w.max_total_s, 1499.5e-6, 1e-12);
	printf("%d windows\n", windows);
	lat_hist_destroy(shared);
}

static const struct test_case cases[] = {
	{"windows_match_the_sorted_samples", test_windows_match_the_sorted_samples},
	{"windows_taken_while_writing_partition_the_samples",
	 test_windows_taken_while_writing_partition_the_samples},
};

TEST_MAIN(cases)
