/* estimator.c - pose and velocity from the gap sensors (see estimator.h). */
#include "maglev/estimator.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

/* Gauss-Newton from the last pose: until a step is below EST_STEP_* on every axis (one
 * iteration per cycle while the platform moves less than that in a period), at most
 * EST_ITERATIONS_MAX (from far: a start, a reading back after a dropout) */
#define EST_ITERATIONS_MAX 6
#define EST_STEP_TRANS_M 1e-6
#define EST_STEP_ROT_RAD 2e-5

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
	const double noise = rig->params.sensor_noise_m, res = rig->params.sensor_resolution_m;
	e->frozen_check = noise > 0.0 && noise >= 2.0 * res;
	return 0;
}

void est_reset(struct estimator *e)
{
	const uint32_t excluded = e->out.excluded_mask;
	e->started = false;
	memset(&e->out, 0, sizeof(e->out));
	e->out.excluded_mask = excluded;
}

void est_clear_excluded(struct estimator *e)
{
	e->out.excluded_mask = 0;
	memset(e->same_count, 0, sizeof(e->same_count));
}

/* Frozen readings: count repeats of each valid reading over fresh samples. RT-safe. */
static void est_check_frozen(struct estimator *e, const struct hw_sample *s)
{
	if (!e->frozen_check || s->seq == e->last_seq)
		return;
	e->last_seq = s->seq;
	for (int k = 0; k < s->n_sensors && k < MAGLEV_MAX_SENSORS; k++) {
		if ((s->gap_valid_mask & (1u << k)) && s->gap_m[k] == e->last_gap_m[k]) {
			if (++e->same_count[k] >= EST_FROZEN_SAMPLES - 1)
				e->out.excluded_mask |= 1u << k;
		} else {
			e->same_count[k] = 0;
		}
		e->last_gap_m[k] = s->gap_m[k];
	}
}

static bool est_in_range(const double q[AX_COUNT])
{
	for (int a = 0; a < AX_COUNT; a++)
		if (!(fabs(q[a]) <= (a < 3 ? EST_MAX_TRANS_M : EST_MAX_ROT_RAD)))
			return false;
	return true;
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
	for (int it = 0; it < EST_ITERATIONS_MAX; it++) {
		/* the rotation and its axes once per iteration, the rows exact (analytic) */
		double R[3][3], w[3][3], N[AX_COUNT * AX_COUNT] = {0}, g[AX_COUNT] = {0};
		la_pose_rotation(q, R);
		rig_angle_axes(q, w);
		for (int i = 0; i < m; i++) {
			const struct rig_sensor *s = &rig->sensor[idx[i]];
			double *h = &H[i * AX_COUNT];
			r[i] = gap_m[idx[i]] - rig_sensor_gap_jac(s, q, R, w, h);
			/* the normal equations H'H dq = H'r (upper triangle; 6 unknowns from 6 to
			 * 8 rows: the squared condition stays far within double's) */
			for (int u = 0; u < AX_COUNT; u++) {
				g[u] += h[u] * r[i];
				for (int v = u; v < AX_COUNT; v++)
					N[u * AX_COUNT + v] += h[u] * h[v];
			}
		}
		for (int u = 0; u < AX_COUNT; u++)
			for (int v = 0; v < u; v++)
				N[u * AX_COUNT + v] = N[v * AX_COUNT + u];
		if (la_solve_spd(AX_COUNT, N, g, dq))
			return MAGLEV_ERANGE;
		double step = 0.0;
		for (int a = 0; a < AX_COUNT; a++) {
			q[a] += dq[a];
			step = fmax(step, fabs(dq[a]) / (a < 3 ? EST_STEP_TRANS_M : EST_STEP_ROT_RAD));
		}
		/* converged: Gauss-Newton's next step would be of the order of this one squared
		 * over the geometry's scale (below 1e-11 m from a step under 1 um: what the
		 * platform moves in one cycle) */
		if (!isfinite(step))
			return MAGLEV_ERANGE;
		if (step <= 1.0)
			break;
	}
	/* the residuals at the solution, to first order in the last step (exact to the
	 * step's square) */
	for (int i = 0; i < m; i++) {
		double res = r[i];
		for (int a = 0; a < AX_COUNT; a++)
			res -= H[i * AX_COUNT + a] * dq[a];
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

/* Prior of the degraded solve: the scale of the prediction's error per cycle (1 um, and
 * 20 urad, 1 um at the 50 mm lever). Against the readings' 0.2 um the directions the
 * readings see follow them (the prior weighs 1/25 of one reading), those they do not stay
 * where the model predicts. */
#define EST_PRIOR_TRANS_M 1e-6
#define EST_PRIOR_ROT_RAD 2e-5

int est_degraded_update(const struct rig *rig, const double gap_m[], uint32_t mask,
			const double q_pred[AX_COUNT], double dq[AX_COUNT])
{
	double N[AX_COUNT * AX_COUNT] = {0}, g[AX_COUNT] = {0};
	double sigma = rig->params.sensor_noise_m > 0.0 ? rig->params.sensor_noise_m : 1e-7;
	double R[3][3], w[3][3];
	int m = 0;

	memset(dq, 0, sizeof(double) * AX_COUNT);
	la_pose_rotation(q_pred, R);
	rig_angle_axes(q_pred, w);
	for (int k = 0; k < rig->n_sensors; k++) {
		if (!(mask & (1u << k)) || !isfinite(gap_m[k]))
			continue;
		double row[AX_COUNT];
		const double r = gap_m[k] - rig_sensor_gap_jac(&rig->sensor[k], q_pred, R, w, row);
		if (!isfinite(r))
			continue;
		for (int i = 0; i < AX_COUNT; i++) {
			g[i] += row[i] * r;
			for (int j = 0; j < AX_COUNT; j++)
				N[i * AX_COUNT + j] += row[i] * row[j];
		}
		m++;
	}
	if (m == 0)
		return 0;
	for (int a = 0; a < AX_COUNT; a++) {
		double p = a < 3 ? EST_PRIOR_TRANS_M : EST_PRIOR_ROT_RAD;
		N[a * AX_COUNT + a] += (sigma / p) * (sigma / p);
	}
	if (la_solve_spd(AX_COUNT, N, g, dq)) {
		memset(dq, 0, sizeof(double) * AX_COUNT);
		return 0;
	}
	return m;
}

void est_set_sensor_correction(struct estimator *e, const double gain[],
			       const double offset_m[])
{
	e->corrected = gain && offset_m;
	for (int k = 0; k < MAGLEV_MAX_SENSORS; k++) {
		e->gap_gain[k] = e->corrected && k < e->rig->n_sensors ? gain[k] : 1.0;
		e->gap_offset_m[k] = e->corrected && k < e->rig->n_sensors ? offset_m[k] : 0.0;
	}
}

void est_step(struct estimator *e, const struct hw_sample *s, const double accel_pred[AX_COUNT])
{
	struct est_state *o = &e->out;
	double qm[AX_COUNT], corr[MAGLEV_MAX_SENSORS];
	double dt = e->dt_s;
	int n;

	est_check_frozen(e, s);
	const double *gap = s->gap_m;
	if (e->corrected) {
		for (int k = 0; k < e->rig->n_sensors; k++) {
			const double nom = e->rig->sensor[k].nominal_gap_m;
			corr[k] = nom + (s->gap_m[k] - nom - e->gap_offset_m[k]) / e->gap_gain[k];
		}
		gap = corr;
	}
	const uint32_t mask = s->gap_valid_mask & ~o->excluded_mask;
	n = est_solve_pose(e->rig, gap, mask, o->q_meas, qm, &o->residual_rms_m);
	if (n >= 0 && !est_in_range(qm)) {
		o->rejected_solutions++;
		n = MAGLEV_ERANGE;
	}
	const uint32_t used = mask;
	if (n < 0) {
		/* No pose this cycle: predict with the model and correct with what the readings
		 * left still see, so that the velocity does not jump when readings return (the
		 * filter restarts from the next full measurement) and a landing has a pose. */
		o->valid = false;
		o->invalid_cycles++;
		o->degraded = false;
		o->n_used = 0;
		o->used_mask = 0;
		if (e->started) {
			double qp[AX_COUNT], vp[AX_COUNT], dq[AX_COUNT];
			for (int a = 0; a < AX_COUNT; a++) {
				double acc = accel_pred ? accel_pred[a] : 0.0;
				qp[a] = o->q[a] + o->v[a] * dt + 0.5 * acc * dt * dt;
				vp[a] = o->v[a] + acc * dt;
			}
			int m = est_degraded_update(e->rig, gap, used, qp, dq);
			double qn[AX_COUNT];
			for (int a = 0; a < AX_COUNT; a++)
				qn[a] = qp[a] + e->alpha * dq[a];
			if (!est_in_range(qn)) {
				/* the prediction has left the physical range: it says nothing any
				 * more; keep the last pose, no velocity, and start again from the
				 * next full measurement (never report such a pose) */
				memset(o->v, 0, sizeof(o->v));
				e->started = false;
				return;
			}
			for (int a = 0; a < AX_COUNT; a++) {
				o->q[a] = qn[a];
				o->v[a] = vp[a] + e->beta / dt * dq[a];
			}
			/* degraded only while some reading is used: on the prediction alone the
			 * controller ramps out instead */
			if (m > 0) {
				o->degraded = true;
				o->n_used = m;
				o->used_mask = used;
			}
			e->restart = true;
		}
		return;
	}
	o->degraded = false;
	o->valid = true;
	o->n_used = n;
	o->used_mask = used;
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
