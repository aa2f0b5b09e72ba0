/* lat_hist.c - durations in 1 us bins, taken as windows (see lat_hist.h). */
#include "maglev/lat_hist.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

struct lat_hist {
	_Atomic uint64_t bin[LAT_HIST_BINS];
	_Atomic int64_t max_ns;        /* since the start */
	_Atomic int64_t window_max_ns; /* since the last take: the reader exchanges it for 0 */
	/* the reader's side */
	uint64_t seen[LAT_HIST_BINS];
};

struct lat_hist *lat_hist_create(void)
{
	struct lat_hist *h = calloc(1, sizeof(*h));
	if (!h)
		return NULL;
	for (int k = 0; k < LAT_HIST_BINS; k++)
		atomic_init(&h->bin[k], 0);
	atomic_init(&h->max_ns, 0);
	atomic_init(&h->window_max_ns, 0);
	return h;
}

void lat_hist_destroy(struct lat_hist *h)
{
	free(h);
}

void lat_hist_add(struct lat_hist *h, int64_t ns)
{
	if (ns < 0)
		ns = 0;
	int64_t k = ns / 1000;
	if (k >= LAT_HIST_BINS)
		k = LAT_HIST_BINS - 1;
	/* the one writer: a load and a store, no read-modify-write */
	const uint64_t c = atomic_load_explicit(&h->bin[k], memory_order_relaxed);
	atomic_store_explicit(&h->bin[k], c + 1, memory_order_relaxed);
	if (ns > atomic_load_explicit(&h->max_ns, memory_order_relaxed))
		atomic_store_explicit(&h->max_ns, ns, memory_order_relaxed);
	/* (the reader may exchange it meanwhile: a compare-exchange keeps the larger) */
	int64_t m = atomic_load_explicit(&h->window_max_ns, memory_order_relaxed);
	while (ns > m && !atomic_compare_exchange_weak_explicit(&h->window_max_ns, &m, ns,
								 memory_order_relaxed,
								 memory_order_relaxed))
		;
}

double lat_hist_percentile_s(const uint32_t counts[], uint32_t n_bins, uint64_t n, double frac)
{
	if (n == 0)
		return NAN;
	uint64_t need = (uint64_t)ceil(frac * (double)n), sum = 0;
	if (need < 1)
		need = 1;
	for (uint32_t k = 0; k < n_bins; k++) {
		sum += counts[k];
		if (sum >= need)
			return (double)(k + 1) * LAT_HIST_BIN_S;
	}
	return (double)n_bins * LAT_HIST_BIN_S;
}

void lat_hist_take(struct lat_hist *h, struct lat_window *w)
{
	/* the window's max first: a sample added after this counts in the next window's
	 * bins and max alike, or (added between the two reads) in this window's bins and the
	 * next one's max; the highest bin below corrects this window's */
	const int64_t wmax = atomic_exchange_explicit(&h->window_max_ns, 0, memory_order_relaxed);
	uint64_t n = 0;
	uint32_t top = 0;
	for (int k = 0; k < LAT_HIST_BINS; k++) {
		const uint64_t c = atomic_load_explicit(&h->bin[k], memory_order_relaxed);
		const uint64_t d = c - h->seen[k];
		h->seen[k] = c;
		w->counts[k] = d > UINT32_MAX ? UINT32_MAX : (uint32_t)d;
		n += d;
		if (d)
			top = (uint32_t)k + 1;
	}
	w->samples = n;
	w->samples_total = 0;
	for (int k = 0; k < LAT_HIST_BINS; k++)
		w->samples_total += h->seen[k];
	w->n_bins = top;
	double max_s = 1e-9 * (double)wmax;
	if (top && max_s < (double)(top - 1) * LAT_HIST_BIN_S)
		max_s = (double)(top - 1) * LAT_HIST_BIN_S; /* (its bin's lower edge) */
	w->max_s = n ? max_s : 0.0;
	w->max_total_s = 1e-9 * (double)atomic_load_explicit(&h->max_ns, memory_order_relaxed);
	w->p50_s = lat_hist_percentile_s(w->counts, top, n, 0.50);
	w->p99_s = lat_hist_percentile_s(w->counts, top, n, 0.99);
	/* past the last bin the edges say nothing: the window's largest is the bound */
	if (top == LAT_HIST_BINS) {
		const double edge = (double)LAT_HIST_BINS * LAT_HIST_BIN_S;
		if (w->p50_s >= edge)
			w->p50_s = w->max_s;
		if (w->p99_s >= edge)
			w->p99_s = w->max_s;
	}
}
