/* estimator.c - pose and velocity from the gap sensors (see estimator.h). */
#include "maglev/estimator.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

#define EST_ITERATIONS 3

int est_init(struct estimator *e, const struct rig *rig, double dt_s, double bw_hz)
{
	double th;

	memset(e, 0, sizeof(*e));
	if (!(dt_s > 0.0) || !(bw_hz > 0.0) || !isfinite(bw_hz))
		return MAGLEV_EINVAL;
	e->rig = rig;
	e->dt_s = dt_s;
	/* critically damped alpha-beta filter with discount th = exp(-w dt) */
	th = exp(-2.0 * MAGLEV_PI * bw_hz * dt_s);
	e->alpha = 1.0 - th * th;
	e->beta = (1.0 - th) * (1.0 - th);
	return 0;
}

void est_reset(struct estimator *e)
{
	e->started = false;
	memset(&e->out, 0, sizeof(e->out));
}

int est_solve_pose(const struct rig *rig, const double gap_m[], uint32_t mask,
		   const double q_start[AX_COUNT], double q_out[AX_COUNT], double *rms_m)
{
	double q[AX_COUNT];
	double H[MAGLEV_MAX_SENSORS * AX_COUNT], r[MAGLEV_MAX_SENSORS], dq[AX_COUNT];
	int idx[MAGLEV_MAX_SENSORS];
	int m = 0;
	double ss = 0.0;

	for (int k = 0; k < rig->n_sensors; k++)
		if (mask & (1u << k))
			idx[m++] = k;
	if (m < AX_COUNT)
		return MAGLEV_ERANGE;
	memcpy(q, q_start, sizeof(q));
	for (int it = 0; it < EST_ITERATIONS; it++) {
		for (int i = 0; i < m; i++) {
			const struct rig_sensor *s = &rig->sensor[idx[i]];
			r[i] = gap_m[idx[i]] - rig_sensor_gap_m(s, q);
			rig_sensor_jacobian(s, q, &H[i * AX_COUNT]);
		}
		int rc = la_lstsq(m, AX_COUNT, H, r, NULL, dq);
		if (rc)
			return rc;
		for (int a = 0; a < AX_COUNT; a++)
			q[a] += dq[a];
	}
	for (int i = 0; i < m; i++) {
		double res = gap_m[idx[i]] - rig_sensor_gap_m(&rig->sensor[idx[i]], q);
		ss += res * res;
	}
	for (int a = 0; a < AX_COUNT; a++)
		if (!isfinite(q[a]))
			return MAGLEV_ERANGE;
	memcpy(q_out, q, sizeof(q));
	if (rms_m)
		*rms_m = sqrt(ss / m);
	return m;
}

void est_step(struct estimator *e, const struct hw_sample *s, const double accel_pred[AX_COUNT])
{
	struct est_state *o = &e->out;
	double qm[AX_COUNT];
	double dt = e->dt_s;
	int n;

	n = est_solve_pose(e->rig, s->gap_m, s->gap_valid_mask, o->q_meas, qm, &o->residual_rms_m);
	if (n < 0) {
		/* No pose this cycle: dead-reckon with the model so that the velocity does not
		 * jump when readings return; the filter restarts from the next measurement. */
		o->valid = false;
		o->n_used = 0;
		o->used_mask = 0;
		o->invalid_cycles++;
		if (e->started) {
			for (int a = 0; a < AX_COUNT; a++) {
				double acc = accel_pred ? accel_pred[a] : 0.0;
				o->q[a] += o->v[a] * dt + 0.5 * acc * dt * dt;
				o->v[a] += acc * dt;
			}
			e->restart = true;
		}
		return;
	}
	o->valid = true;
	o->n_used = n;
	o->used_mask = s->gap_valid_mask;
	memcpy(o->q_meas, qm, sizeof(qm));
	if (!e->started || e->restart) {
		/* first sample, or back after a dropout: take the measured pose, keep the
		 * (dead-reckoned) velocity */
		if (!e->started)
			memset(o->v, 0, sizeof(o->v));
		memcpy(o->q, qm, sizeof(qm));
		e->started = true;
		e->restart = false;
		return;
	}
	for (int a = 0; a < AX_COUNT; a++) {
		double acc = accel_pred ? accel_pred[a] : 0.0;
		double qp = o->q[a] + o->v[a] * dt + 0.5 * acc * dt * dt;
		double vp = o->v[a] + acc * dt;
		double res = qm[a] - qp;
		o->q[a] = qp + e->alpha * res;
		o->v[a] = vp + e->beta / dt * res;
	}
}
