/* alloc.c - minimum-norm current allocation within limits (see alloc.h). */
#include "maglev/alloc.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

int alloc_init(struct alloc *al, const struct lin_model *m)
{
	double Bp[AX_COUNT * MAGLEV_MAX_COILS];
	double P[MAGLEV_MAX_COILS * AX_COUNT];
	int n = m->n_coils;
	int rc;

	memset(al, 0, sizeof(*al));
	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < n; j++)
			Bp[a * n + j] = m->B[a][j];
	rc = la_pinv_right(AX_COUNT, n, Bp, P);
	if (rc)
		return rc;
	al->n_coils = n;
	for (int j = 0; j < n; j++) {
		for (int a = 0; a < AX_COUNT; a++)
			al->P[j][a] = P[j * AX_COUNT + a];
		al->bias_a[j] = m->bias_a[j];
		al->limit_a[j] = m->limit_a[j];
	}
	return 0;
}

bool alloc_currents(const struct alloc *al, const double w[AX_COUNT], double gain,
		    double current_a[])
{
	bool clamped = false;
	bool finite = isfinite(gain);

	for (int a = 0; a < AX_COUNT; a++)
		finite = finite && isfinite(w[a]);
	for (int j = 0; j < al->n_coils; j++) {
		double i = al->bias_a[j];
		for (int a = 0; a < AX_COUNT; a++)
			i += al->P[j][a] * w[a];
		i *= gain;
		if (!finite || !isfinite(i)) {
			i = 0.0;
			clamped = true;
		} else if (i > al->limit_a[j]) {
			i = al->limit_a[j];
			clamped = true;
		} else if (i < -al->limit_a[j]) {
			i = -al->limit_a[j];
			clamped = true;
		}
		current_a[j] = i;
	}
	return clamped;
}
