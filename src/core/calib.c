/* calib.c - the calibration's estimators (see calib.h). Not RT: the tool's, after (or
 * between) its experiments; nothing allocated. */
#include "maglev/calib.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/linalg.h"

_Static_assert(CALIB_LOCKIN_BASIS <= LA_CHOL_MAX_N,
	       "the lock-in's normal equations fit la_cholesky");

void calib_lockin_init(struct calib_lockin *l, int n_freq, const double f_hz[], int n_sig,
		       double t0_s)
{
	memset(l, 0, sizeof(*l));
	l->n_freq = n_freq < 0 ? 0 : n_freq > MAGLEV_MAX_COILS ? MAGLEV_MAX_COILS : n_freq;
	l->n_sig = n_sig < 0 ? 0 : n_sig > CALIB_MAX_SIG ? CALIB_MAX_SIG : n_sig;
	l->t0_s = t0_s;
	for (int k = 0; k < l->n_freq; k++)
		l->w_rad_s[k] = 2.0 * MAGLEV_PI * f_hz[k];
}

void calib_lockin_add(struct calib_lockin *l, double t_s, const double x[])
{
	const double tau = t_s - l->t0_s;
	double phi[CALIB_LOCKIN_BASIS];
	const int nb = 1 + 2 * l->n_freq;
	phi[0] = 1.0;
	for (int s = 0; s < l->n_sig; s++)
		l->sum_x[s] += x[s];
	for (int k = 0; k < l->n_freq; k++) {
		const double c = cos(l->w_rad_s[k] * tau), sn = sin(l->w_rad_s[k] * tau);
		phi[1 + 2 * k] = c;
		phi[2 + 2 * k] = sn;
		for (int s = 0; s < l->n_sig; s++) {
			l->xc[k][s] += x[s] * c;
			l->xs[k][s] += x[s] * sn;
		}
	}
	for (int i = 0; i < nb; i++)
		for (int j = 0; j <= i; j++)
			l->gram[i][j] += phi[i] * phi[j];
	l->n++;
}

void calib_lockin_phasor(const struct calib_lockin *l, int k, int sig, double *re, double *im)
{
	*re = *im = NAN;
	const int nb = 1 + 2 * l->n_freq;
	if (l->n < nb || k < 0 || k >= l->n_freq || sig < 0 || sig >= l->n_sig)
		return;
	/* the normal equations: gram c = (sum x, sum x cos_0, sum x sin_0, ...) */
	double G[CALIB_LOCKIN_BASIS * CALIB_LOCKIN_BASIS] = {0};
	double L[CALIB_LOCKIN_BASIS * CALIB_LOCKIN_BASIS];
	double b[CALIB_LOCKIN_BASIS], c[CALIB_LOCKIN_BASIS];
	for (int i = 0; i < nb; i++)
		for (int j = 0; j <= i; j++)
			G[i * nb + j] = G[j * nb + i] = l->gram[i][j];
	if (la_cholesky(nb, G, L))
		return;
	/* (a pivot that is only rounding residue: two columns the same, or aliased) */
	for (int i = 0; i < nb; i++)
		if (!(L[i * nb + i] * L[i * nb + i] > 1e-9 * l->gram[i][i]))
			return;
	b[0] = l->sum_x[sig];
	for (int f = 0; f < l->n_freq; f++) {
		b[1 + 2 * f] = l->xc[f][sig];
		b[2 + 2 * f] = l->xs[f][sig];
	}
	la_chol_solve(nb, L, b, c);
	/* x = mean + a cos + b sin = mean + Re{(a - j b) e^(j w t)} */
	*re = c[1 + 2 * k];
	*im = -c[2 + 2 * k];
}

void calib_accel_of_wrench(const struct lin_model *m, const double r_m[3],
			   const double wrench[AX_COUNT], double acc[AX_COUNT])
{
	double rxf[3], alpha[3], axr[3];
	la_cross(r_m, wrench, rxf);
	/* about the centre of mass C = O + r: t_C = t_O - r x F; the origin's acceleration at
	 * rest a_O = a_C - alpha x r */
	for (int k = 0; k < 3; k++)
		alpha[k] = (wrench[3 + k] - rxf[k]) / m->inertia[3 + k];
	la_cross(alpha, r_m, axr);
	for (int k = 0; k < 3; k++) {
		acc[k] = wrench[k] / m->inertia[k] - axr[k];
		acc[3 + k] = alpha[k];
	}
}

/* (a + jb) / (c + jd) */
static void cdiv(double a, double b, double c, double d, double *re, double *im)
{
	const double den = c * c + d * d;
	*re = (a * c + b * d) / den;
	*im = (b * c - a * d) / den;
}

void calib_current_response(double f_hz, double period_s, double amp_bandwidth_hz,
			    bool commanded, double *re, double *im)
{
	*re = 1.0;
	*im = 0.0;
	if (!(period_s > 0.0) || !(f_hz > 0.0) || !(amp_bandwidth_hz > 0.0))
		return;
	const double w = 2.0 * MAGLEV_PI * f_hz, wa = 2.0 * MAGLEV_PI * amp_bandwidth_hz;
	const double x = w * period_s, a = exp(-wa * period_s);
	/* H(jw) = 1 / (1 + jw / wa); ZOH = (1 - e^(-jx)) / (jx) */
	double hr, hi, zr, zi;
	cdiv(1.0, 0.0, 1.0, w / wa, &hr, &hi);
	cdiv(1.0 - cos(x), sin(x), 0.0, x, &zr, &zi);
	const double cr = hr * zr - hi * zi, ci = hr * zi + hi * zr;
	if (commanded) {
		*re = cr;
		*im = ci;
		return;
	}
	/* H_d = (1 - a) e^(-jx) / (1 - a e^(-jx)): the reading at the period's end */
	double dr, di;
	cdiv((1.0 - a) * cos(x), -(1.0 - a) * sin(x), 1.0 - a * cos(x), a * sin(x), &dr, &di);
	cdiv(cr, ci, dr, di, re, im);
}

void calib_metric(const struct lin_model *m, double w[AX_COUNT])
{
	for (int k = 0; k < 3; k++) {
		w[k] = 1.0;
		w[3 + k] = sqrt(m->inertia[3 + k] / m->inertia[k]);
	}
}

/* ---- small dense helpers */
#define FIT_MAX_P (MAGLEV_MAX_COILS + 7) /* a, r, the delay, two groups' inverse gains, the
						* stiffness scale */
_Static_assert(FIT_MAX_P <= LA_CHOL_MAX_N, "the fit's normal equations fit la_cholesky");
#define FIT_MAX_ROWS \
	(MAGLEV_MAX_COILS * 2 * AX_COUNT + AX_COUNT + CALIB_MAX_POSE_HOLDS / 2 * AX_COUNT)

/* Eigen-decomposition of the symmetric n x n A (n <= MAGLEV_MAX_SENSORS) by Jacobi
 * rotations: eigenvalues in lam, eigenvectors in the columns of V. */
static void sym_eig(int n, const double *A_in, double *lam, double *V)
{
	double A[MAGLEV_MAX_SENSORS * MAGLEV_MAX_SENSORS];
	memcpy(A, A_in, sizeof(double) * (size_t)(n * n));
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++)
			V[i * n + j] = i == j;
	for (int sweep = 0; sweep < 100; sweep++) {
		double off = 0.0;
		for (int p = 0; p < n; p++)
			for (int q = p + 1; q < n; q++)
				off += A[p * n + q] * A[p * n + q];
		if (off < 1e-300)
			break;
		for (int p = 0; p < n; p++)
			for (int q = p + 1; q < n; q++) {
				if (A[p * n + q] == 0.0)
					continue;
				const double th = 0.5 * atan2(2.0 * A[p * n + q], A[q * n + q] - A[p * n + p]);
				const double c = cos(th), s = sin(th);
				for (int k = 0; k < n; k++) { /* A <- A G */
					const double akp = A[k * n + p], akq = A[k * n + q];
					A[k * n + p] = c * akp - s * akq;
					A[k * n + q] = s * akp + c * akq;
				}
				for (int k = 0; k < n; k++) { /* A <- G^T A */
					const double apk = A[p * n + k], aqk = A[q * n + k];
					A[p * n + k] = c * apk - s * aqk;
					A[q * n + k] = s * apk + c * aqk;
				}
				for (int k = 0; k < n; k++) {
					const double vkp = V[k * n + p], vkq = V[k * n + q];
					V[k * n + p] = c * vkp - s * vkq;
					V[k * n + q] = s * vkp + c * vkq;
				}
			}
	}
	for (int i = 0; i < n; i++)
		lam[i] = A[i * n + i];
}

/* ---- the sensors' groups: sensors whose rows of d gap / d pose share an axis, joined */
struct groups {
	int n;                          /* 1 or 2 */
	int of[MAGLEV_MAX_SENSORS];     /* each sensor's group */
	uint32_t axes[2];               /* the axes each group's sensors see (bit AX_*) */
	int n_members[2];
};

static int popcount6(uint32_t m)
{
	int n = 0;
	for (int a = 0; a < AX_COUNT; a++)
		n += (m >> a) & 1u;
	return n;
}

static int find_groups(const double *J, int ns, struct groups *g, char *err, size_t errlen)
{
	uint32_t seen[MAGLEV_MAX_SENSORS];
	/* an axis a sensor reads at under 0.1 % of its main one (a target a few um off its
	 * plane's centre) does not join groups: the coupling it leaves is below the noise */
	for (int k = 0; k < ns; k++) {
		double big = 0.0;
		for (int a = 0; a < 3; a++) /* (its main axis is a translation: m per m) */
			big = fmax(big, fabs(J[k * AX_COUNT + a]));
		seen[k] = 0;
		for (int a = 0; a < AX_COUNT; a++)
			if (fabs(J[k * AX_COUNT + a]) > 1e-3 * big)
				seen[k] |= 1u << a;
	}
	memset(g, 0, sizeof(*g));
	for (int k = 0; k < ns; k++)
		g->of[k] = -1;
	for (int k = 0; k < ns; k++) {
		if (g->of[k] >= 0)
			continue;
		if (g->n == 2)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "calibration: the sensors fall in more than two groups");
		uint32_t axes = seen[k];
		g->of[k] = g->n;
		for (bool grew = true; grew;) { /* join every sensor that shares an axis */
			grew = false;
			for (int i = 0; i < ns; i++)
				if (g->of[i] < 0 && (seen[i] & axes)) {
					g->of[i] = g->n;
					axes |= seen[i];
					grew = true;
				}
		}
		g->axes[g->n++] = axes;
	}
	for (int k = 0; k < ns; k++)
		g->n_members[g->of[k]]++;
	for (int i = 0; i < g->n; i++)
		if (g->n_members[i] <= popcount6(g->axes[i]))
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "calibration: a group of %d sensors sees %d axes: none to spare "
					   "for their gains",
					   g->n_members[i], popcount6(g->axes[i]));
	return 0;
}

/* Stage 1: within group gi, the inverse gains (mean 1) that make the tones' readings those
 * of a rigid platform: the part of diag(R) gamma outside the group's geometry (its rows of
 * d gap / d pose) is nothing, for every tone's real and imaginary parts. */
static int relative_gains(const double *J, int ns, const struct groups *g, int gi,
			  const struct calib_data *d, double *gamma, double *gamma_sigma,
			  double *rms_m)
{
	int idx[MAGLEV_MAX_SENSORS], m = 0, axes[AX_COUNT], k_ax = 0;
	for (int k = 0; k < ns; k++)
		if (g->of[k] == gi)
			idx[m++] = k;
	for (int a = 0; a < AX_COUNT; a++)
		if (g->axes[gi] & (1u << a))
			axes[k_ax++] = a;
	/* P = I - Jg (Jg^T Jg)^-1 Jg^T, m x m */
	double JtJ[AX_COUNT * AX_COUNT], P[MAGLEV_MAX_SENSORS * MAGLEV_MAX_SENSORS];
	for (int i = 0; i < k_ax; i++)
		for (int j = 0; j < k_ax; j++) {
			double s = 0.0;
			for (int r = 0; r < m; r++)
				s += J[idx[r] * AX_COUNT + axes[i]] * J[idx[r] * AX_COUNT + axes[j]];
			JtJ[i * k_ax + j] = s;
		}
	for (int c = 0; c < m; c++) {
		double rhs[AX_COUNT], x[AX_COUNT];
		for (int i = 0; i < k_ax; i++)
			rhs[i] = J[idx[c] * AX_COUNT + axes[i]];
		if (la_solve_spd(k_ax, JtJ, rhs, x))
			return MAGLEV_ESINGULAR;
		for (int r = 0; r < m; r++) {
			double s = 0.0;
			for (int i = 0; i < k_ax; i++)
				s += J[idx[r] * AX_COUNT + axes[i]] * x[i];
			P[r * m + c] = (r == c) - s;
		}
	}
	/* N = sum over tones and parts of (P diag(R))^T (P diag(R)) */
	double N[MAGLEV_MAX_SENSORS * MAGLEV_MAX_SENSORS] = {0};
	int rows = 0;
	for (int t = 0; t < d->n_tones; t++)
		for (int part = 0; part < 2; part++) {
			const double *R = part ? d->tone[t].gap_im : d->tone[t].gap_re;
			double A[MAGLEV_MAX_SENSORS * MAGLEV_MAX_SENSORS];
			for (int r = 0; r < m; r++)
				for (int c = 0; c < m; c++)
					A[r * m + c] = P[r * m + c] * R[idx[c]];
			for (int i = 0; i < m; i++)
				for (int j = 0; j < m; j++) {
					double s = 0.0;
					for (int r = 0; r < m; r++)
						s += A[r * m + i] * A[r * m + j];
					N[i * m + j] += s;
				}
			rows += m - k_ax; /* (the independent rows of P) */
		}
	double lam[MAGLEV_MAX_SENSORS], V[MAGLEV_MAX_SENSORS * MAGLEV_MAX_SENSORS];
	sym_eig(m, N, lam, V);
	int lo = 0;
	for (int i = 1; i < m; i++)
		if (lam[i] < lam[lo])
			lo = i;
	double mean = 0.0;
	for (int r = 0; r < m; r++)
		mean += V[r * m + lo] / m;
	if (!(fabs(mean) > 0.0))
		return MAGLEV_ESINGULAR;
	/* the spread of the null vector: sigma^2 sum over the others of v v^T / lambda, the
	 * noise's variance the smallest eigenvalue over its degrees of freedom */
	const double var = fmax(lam[lo], 0.0) / fmax(1.0, (double)(rows - (m - 1)));
	for (int r = 0; r < m; r++) {
		gamma[idx[r]] = V[r * m + lo] / mean;
		double v = 0.0;
		for (int i = 0; i < m; i++)
			if (i != lo)
				v += V[r * m + i] * V[r * m + i] / lam[i];
		gamma_sigma[idx[r]] = sqrt(var * v) / fabs(mean);
	}
	*rms_m = sqrt(fmax(lam[lo], 0.0) / fmax(1.0, (double)rows));
	return 0;
}

/* ---- stage 2: theta = a[n_coils], r[3], delay, u[n_groups] (each group's inverse gain),
 * and with pose holds s (the stiffness scale) */
struct fit_ctx {
	const struct lin_model *m;
	const struct calib_data *d;
	const double *J;                /* n_sensors x 6 at the nominal pose */
	const struct groups *g;
	const double *gamma;            /* stage 1's relative inverse gains */
	double travel[MAGLEV_MAX_SENSORS]; /* landed gap - nominal gap, described */
	int n_coils, n_sensors, n_p, n_rows;
	bool has_s;                     /* the stiffness scale is fitted (pose holds) */
	double metric[AX_COUNT];
};

/* The pose the corrected readings x (n_sensors, each: a gap change) say. */
static void pose_of_gaps(const struct fit_ctx *f, const double *x, double q[AX_COUNT])
{
	if (la_lstsq(f->n_sensors, AX_COUNT, f->J, x, NULL, q))
		for (int a = 0; a < AX_COUNT; a++)
			q[a] = NAN;
}

/* The pose raw readings (gap_m) say, each sensor's inverse gain ig applied: gap - nominal =
 * (reading - landed) / gain + travel (the offsets cancel against the landed readings). */
static void pose_of_readings(const struct fit_ctx *f, const double *gap_m, const double *ig,
			     double q[AX_COUNT])
{
	double x[MAGLEV_MAX_SENSORS];
	for (int k = 0; k < f->n_sensors; k++)
		x[k] = (gap_m[k] - f->d->landed_gap_m[k]) * ig[k] + f->travel[k];
	pose_of_gaps(f, x, q);
}

/* Each coil's wrench per ampere at pose q, b_j(q) = B_j - (K_coil_j / bias_j) q (K_coil_j
 * is bias_j times its column's slope; a coil without bias has no K_coil to take it from). */
static void columns_at(const struct lin_model *m, const double q[AX_COUNT],
		       double Bq[AX_COUNT][MAGLEV_MAX_COILS])
{
	for (int j = 0; j < m->n_coils; j++)
		for (int k = 0; k < AX_COUNT; k++) {
			double slope_q = 0.0;
			for (int b = 0; b < AX_COUNT && m->bias_a[j] != 0.0; b++)
				slope_q += m->K_coil[j][k][b] * q[b] / m->bias_a[j];
			Bq[k][j] = m->B[k][j] - slope_q;
		}
}

/* The wrench that the coils at currents i_a, through the scaled columns at pose q, the
 * stiffness beyond the field's ((s - 1) of the field's at the hold's currents, kh_j of coil
 * j's bias each; about the nominal pose, as the controller's model takes it: ctl_model.h)
 * and the weight at the centre r leave unbalanced: zero in a static hold. */
static void static_wrench(const struct lin_model *m, const double *a, double s,
			  const double *kh, const double r[3], const double q[AX_COUNT],
			  const double *i_a, double w[AX_COUNT])
{
	double Bq[AX_COUNT][MAGLEV_MAX_COILS];
	columns_at(m, q, Bq);
	for (int k = 0; k < AX_COUNT; k++) {
		w[k] = m->gravity_w[k]; /* the weight, about the origin; r moves it below */
		for (int j = 0; j < m->n_coils; j++) {
			double kq = 0.0;
			for (int b = 0; b < AX_COUNT && s != 1.0; b++)
				kq += m->K_coil[j][k][b] * q[b];
			w[k] += a[j] * (Bq[k][j] * i_a[j] - (s - 1.0) * kh[j] * kq);
		}
	}
	double fg[3] = {0.0, 0.0, m->gravity_w[AX_Z]}, rxf[3];
	la_cross(r, fg, rxf);
	for (int k = 0; k < 3; k++)
		w[3 + k] += rxf[k];
}

static void residuals(const struct fit_ctx *f, const double *theta, double *res)
{
	const struct lin_model *m = f->m;
	const struct calib_data *d = f->d;
	const int nc = f->n_coils, ns = f->n_sensors;
	const double *a = theta, *r = theta + nc, delay = theta[nc + 3], *u = theta + nc + 4;
	const double s_k = f->has_s ? theta[nc + 4 + f->g->n] : 1.0;
	double ig[MAGLEV_MAX_SENSORS]; /* each sensor's inverse gain */
	int row = 0;

	for (int k = 0; k < ns; k++)
		ig[k] = f->gamma[k] * u[f->g->of[k]];
	/* the hold's pose, as the corrected readings say (gap - nominal = (hold - landed) /
	 * gain + travel): the tones and the statics are both taken there, up to 20 um and
	 * 400 urad off the nominal pose when the sensors have offsets. Each coil's wrench per
	 * ampere there (columns_at): both the dynamics and the weight are read through the
	 * same columns. (With the description's B_j at the nominal pose in the dynamics, the
	 * scales take the columns' change over the 11 um to the hold, and the statics'
	 * stiffness term counted it twice: 0.13 % on the vertical sensors' gain.) */
	double qh[AX_COUNT], Bh[AX_COUNT][MAGLEV_MAX_COILS], kh[MAGLEV_MAX_COILS];
	pose_of_readings(f, d->hold_gap_m, ig, qh);
	columns_at(m, qh, Bh);
	/* each coil's stiffness at the hold's current, of its K_coil (a pair's stiffness is
	 * linear in its current: K_coil is at the model's bias) */
	for (int j = 0; j < nc; j++)
		kh[j] = m->bias_a[j] != 0.0 ? d->hold_current_a[j] / m->bias_a[j] : 0.0;
	for (int t = 0; t < d->n_tones; t++) {
		const struct calib_tone *tn = &d->tone[t];
		const double w = 2.0 * MAGLEV_PI * tn->f_hz;
		double xr[MAGLEV_MAX_SENSORS], xi[MAGLEV_MAX_SENSORS], q0r[AX_COUNT], q0i[AX_COUNT];
		for (int k = 0; k < ns; k++) {
			xr[k] = tn->gap_re[k] * ig[k];
			xi[k] = tn->gap_im[k] * ig[k];
		}
		pose_of_gaps(f, xr, q0r);
		pose_of_gaps(f, xi, q0i);
		/* the readings came delay after the currents: the pose now is Q e^(j w delay) */
		const double c = cos(w * delay), s = sin(w * delay);
		double qr[AX_COUNT], qi[AX_COUNT];
		for (int k = 0; k < AX_COUNT; k++) {
			qr[k] = q0r[k] * c - q0i[k] * s;
			qi[k] = q0r[k] * s + q0i[k] * c;
		}
		double model_r[AX_COUNT] = {0}, model_i[AX_COUNT] = {0};
		for (int j = 0; j < nc; j++) {
			/* coil j's wrench: B_j I_j - K_j Q, its stiffness that of the hold's current
			 * times the stiffness scale */
			double wr[AX_COUNT], wi[AX_COUNT], ar[AX_COUNT], ai[AX_COUNT];
			const double ks = kh[j] * s_k;
			for (int k = 0; k < AX_COUNT; k++) {
				double kr = 0.0, ki = 0.0;
				for (int b = 0; b < AX_COUNT; b++) {
					kr += m->K_coil[j][k][b] * qr[b];
					ki += m->K_coil[j][k][b] * qi[b];
				}
				wr[k] = Bh[k][j] * tn->i_re[j] - ks * kr;
				wi[k] = Bh[k][j] * tn->i_im[j] - ks * ki;
			}
			calib_accel_of_wrench(m, r, wr, ar);
			calib_accel_of_wrench(m, r, wi, ai);
			for (int k = 0; k < AX_COUNT; k++) {
				model_r[k] += a[j] * ar[k];
				model_i[k] += a[j] * ai[k];
			}
		}
		/* the lift about the centre as it turns: the coils' forces act about r rotated
		 * with the platform, R r = r + dtheta x r, so the lift (the weight's, -gravity_w
		 * in the description's mass, as the scales are) adds -(dtheta x r) x F_lift to
		 * the torque about the centre: a pendulum's stiffness, m g r_z on roll and
		 * pitch, that no coil's scale makes (0.5 % of the field's rotational stiffness
		 * with the centre 0.5 mm off; it does not explain the centre's z bias on rigs
		 * whose every scale is 0.77: docs/calibration.md) */
		{
			const double lift[3] = {0.0, 0.0, -m->gravity_w[AX_Z]};
			double tr[AX_COUNT] = {0}, ti[AX_COUNT] = {0}, gr[AX_COUNT], gi[AX_COUNT];
			double dr3[3], di3[3], x[3];
			la_cross(&qr[3], r, dr3);
			la_cross(&qi[3], r, di3);
			la_cross(dr3, lift, x);
			for (int k = 0; k < 3; k++)
				tr[3 + k] = -x[k];
			la_cross(di3, lift, x);
			for (int k = 0; k < 3; k++)
				ti[3 + k] = -x[k];
			calib_accel_of_wrench(m, r, tr, gr);
			calib_accel_of_wrench(m, r, ti, gi);
			for (int k = 0; k < AX_COUNT; k++) {
				model_r[k] += gr[k];
				model_i[k] += gi[k];
			}
		}
		/* the damping's wrench, -D jw Q, unscaled (the rig's damping is not the coils') */
		double dr[AX_COUNT], di[AX_COUNT], adr[AX_COUNT], adi[AX_COUNT];
		for (int k = 0; k < AX_COUNT; k++) {
			dr[k] = m->damping[k] * w * qi[k];
			di[k] = -m->damping[k] * w * qr[k];
		}
		calib_accel_of_wrench(m, r, dr, adr);
		calib_accel_of_wrench(m, r, di, adi);
		for (int k = 0; k < AX_COUNT; k++) {
			/* measured: -w^2 Q */
			res[row++] = f->metric[k] * (model_r[k] + adr[k] + w * w * qr[k]);
			res[row++] = f->metric[k] * (model_i[k] + adi[k] + w * w * qi[k]);
		}
	}
	/* the hold's statics: the coils carry the weight (the only absolute force), each
	 * through its column at the hold's pose (the force is linear in the current) */
	double wsum[AX_COUNT], acc[AX_COUNT];
	static_wrench(m, a, s_k, kh, r, qh, d->hold_current_a, wsum);
	calib_accel_of_wrench(m, r, wsum, acc);
	for (int k = 0; k < AX_COUNT; k++)
		res[row++] = f->metric[k] * acc[k];
	/* the pose holds' statics, a pair's difference: each pose's through its own columns,
	 * so that what the columns' linear change leaves (their curvature, even in the
	 * displacement) cancels between +delta and -delta, and the weight with it */
	for (int p = 0; p + 1 < d->n_pose_holds; p += 2) {
		double qp[AX_COUNT], qm[AX_COUNT], wp[AX_COUNT], wm[AX_COUNT], dw[AX_COUNT];
		pose_of_readings(f, d->pose_hold[p].gap_m, ig, qp);
		pose_of_readings(f, d->pose_hold[p + 1].gap_m, ig, qm);
		static_wrench(m, a, s_k, kh, r, qp, d->pose_hold[p].current_a, wp);
		static_wrench(m, a, s_k, kh, r, qm, d->pose_hold[p + 1].current_a, wm);
		for (int k = 0; k < AX_COUNT; k++)
			dw[k] = wp[k] - wm[k];
		calib_accel_of_wrench(m, r, dw, acc);
		for (int k = 0; k < AX_COUNT; k++)
			res[row++] = f->metric[k] * acc[k];
	}
}

static double sumsq(const double *x, int n)
{
	double s = 0.0;
	for (int i = 0; i < n; i++)
		s += x[i] * x[i];
	return s;
}

/* The Jacobian of the residuals at theta by central differences. */
static void jacobian(const struct fit_ctx *f, const double *theta, double *J)
{
	static double rp[FIT_MAX_ROWS], rm[FIT_MAX_ROWS];
	double th[FIT_MAX_P];
	memcpy(th, theta, sizeof(double) * (size_t)f->n_p);
	for (int p = 0; p < f->n_p; p++) {
		const double h = p < f->n_coils ? 1e-6 : p < f->n_coils + 4 ? 1e-7 : 1e-6;
		th[p] = theta[p] + h;
		residuals(f, th, rp);
		th[p] = theta[p] - h;
		residuals(f, th, rm);
		th[p] = theta[p];
		for (int i = 0; i < f->n_rows; i++)
			J[i * f->n_p + p] = (rp[i] - rm[i]) / (2.0 * h);
	}
}

static void normal(const struct fit_ctx *f, const double *J, const double *res, double *N,
		   double *g)
{
	for (int p = 0; p < f->n_p; p++) {
		double s = 0.0;
		for (int i = 0; i < f->n_rows; i++)
			s += J[i * f->n_p + p] * res[i];
		g[p] = -s;
		for (int q = 0; q <= p; q++) {
			double t = 0.0;
			for (int i = 0; i < f->n_rows; i++)
				t += J[i * f->n_p + p] * J[i * f->n_p + q];
			N[p * f->n_p + q] = N[q * f->n_p + p] = t;
		}
	}
}

int calib_fit(const struct rig *rig, const struct lin_model *m, const struct calib_data *raw,
	      struct calib_fit *out, char *err, size_t errlen)
{
	/* the currents' phasors as the currents that act (calib_current_response): read as
	 * they are, the fit would take the hold's 0.08 % between them at 40 Hz for the
	 * vertical sensors' common gain, 0.1 % too low on the nominal rig */
	static struct calib_data acting;
	const struct calib_data *d = &acting;
	if (raw->n_tones < 0 || raw->n_tones > CALIB_MAX_TONES)
		return maglev_errf(err, errlen, MAGLEV_EINVAL, "calibration: %d tones (at most %d)",
				   raw->n_tones, CALIB_MAX_TONES);
	acting = *raw;
	for (int t = 0; t < acting.n_tones; t++) {
		struct calib_tone *tn = &acting.tone[t];
		double cr, ci;
		calib_current_response(tn->f_hz, raw->period_s, rig->params.amp_bandwidth_hz,
				       raw->currents_commanded, &cr, &ci);
		for (int j = 0; j < m->n_coils; j++) {
			const double ir = tn->i_re[j], ii = tn->i_im[j];
			tn->i_re[j] = ir * cr - ii * ci;
			tn->i_im[j] = ir * ci + ii * cr;
		}
	}
	static double Jr[FIT_MAX_ROWS * FIT_MAX_P], res[FIT_MAX_ROWS], trial[FIT_MAX_ROWS];
	double Js[MAGLEV_MAX_SENSORS * AX_COUNT], gamma[MAGLEV_MAX_SENSORS];
	double gamma_sigma[MAGLEV_MAX_SENSORS];
	const double q0[AX_COUNT] = {0};
	struct groups g;
	struct fit_ctx f = {.m = m, .d = d, .J = Js, .g = &g, .gamma = gamma,
			    .n_coils = m->n_coils, .n_sensors = rig->n_sensors};
	int rc;

	memset(out, 0, sizeof(*out));
	out->n_coils = f.n_coils;
	out->n_sensors = f.n_sensors;
	for (int j = 0; j < f.n_coils; j++) {
		bool seen = false;
		for (int t = 0; t < d->n_tones; t++)
			seen = seen || d->tone[t].coil == j;
		if (!seen)
			return maglev_errf(err, errlen, MAGLEV_EINVAL,
					   "calibration: coil %d was never excited", j);
	}
	for (int k = 0; k < f.n_sensors; k++) {
		rig_sensor_jacobian(&rig->sensor[k], q0, &Js[k * AX_COUNT]);
		f.travel[k] = rig_sensor_gap_m(&rig->sensor[k], d->landed_pose) -
			      rig->sensor[k].nominal_gap_m;
	}
	if ((rc = find_groups(Js, f.n_sensors, &g, err, errlen)))
		return rc;
	/* 1. relative gains, from geometry alone */
	double rms = 0.0;
	for (int gi = 0; gi < g.n; gi++) {
		double r1;
		if ((rc = relative_gains(Js, f.n_sensors, &g, gi, d, gamma, gamma_sigma, &r1)))
			return maglev_errf(err, errlen, rc,
					   "calibration: the tones do not determine the sensors' gains");
		rms = fmax(rms, r1);
	}
	out->redundancy_rms_m = rms;
	/* 2. the dynamics and the statics */
	if (d->n_pose_holds < 0 || d->n_pose_holds > CALIB_MAX_POSE_HOLDS || d->n_pose_holds % 2)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration: %d pose holds (pairs, at most %d)", d->n_pose_holds,
				   CALIB_MAX_POSE_HOLDS);
	f.has_s = d->n_pose_holds > 0;
	f.n_p = f.n_coils + 4 + g.n + (f.has_s ? 1 : 0);
	f.n_rows = 2 * AX_COUNT * d->n_tones + AX_COUNT + AX_COUNT * (d->n_pose_holds / 2);
	if (f.n_rows > FIT_MAX_ROWS || f.n_rows < 2 * f.n_p)
		return maglev_errf(err, errlen, MAGLEV_EINVAL,
				   "calibration: %d tones for %d unknowns", d->n_tones, f.n_p);
	calib_metric(m, f.metric);
	double theta[FIT_MAX_P] = {0}, N[FIT_MAX_P * FIT_MAX_P], L[FIT_MAX_P * FIT_MAX_P];
	double grad[FIT_MAX_P], step[FIT_MAX_P];
	for (int j = 0; j < f.n_coils; j++)
		theta[j] = 1.0;
	theta[f.n_coils + 3] = d->delay0_s;
	for (int gi = 0; gi < g.n; gi++)
		theta[f.n_coils + 4 + gi] = 1.0;
	if (f.has_s)
		theta[f.n_coils + 4 + g.n] = 1.0;
	double lambda = 1e-6, cost;
	residuals(&f, theta, res);
	cost = sumsq(res, f.n_rows);
	int it;
	for (it = 0; it < 50; it++) {
		jacobian(&f, theta, Jr);
		normal(&f, Jr, res, N, grad);
		bool improved = false;
		for (int tries = 0; tries < 20 && !improved; tries++) {
			double Nd[FIT_MAX_P * FIT_MAX_P], th[FIT_MAX_P];
			memcpy(Nd, N, sizeof(double) * (size_t)(f.n_p * f.n_p));
			for (int p = 0; p < f.n_p; p++)
				Nd[p * f.n_p + p] *= 1.0 + lambda;
			if (la_cholesky(f.n_p, Nd, L)) {
				lambda *= 10.0;
				continue;
			}
			la_chol_solve(f.n_p, L, grad, step);
			for (int p = 0; p < f.n_p; p++)
				th[p] = theta[p] + step[p];
			residuals(&f, th, trial);
			const double c = sumsq(trial, f.n_rows);
			if (c <= cost) {
				improved = true;
				const double drop = cost - c;
				memcpy(theta, th, sizeof(th));
				memcpy(res, trial, sizeof(double) * (size_t)f.n_rows);
				cost = c;
				lambda = fmax(lambda * 0.1, 1e-12);
				if (drop <= 1e-12 * cost)
					it = 1000 + it; /* converged (after it + 1 iterations) */
			} else {
				lambda *= 10.0;
			}
		}
		if (!improved)
			break;
	}
	out->iterations = it >= 1000 ? it - 1000 : it; /* (the loop's it++ counts the last) */
	/* the covariance, from the residual's variance: sigma^2 (J^T J)^-1 */
	jacobian(&f, theta, Jr);
	normal(&f, Jr, res, N, grad);
	if (la_cholesky(f.n_p, N, L))
		return maglev_errf(err, errlen, MAGLEV_ESINGULAR,
				   "calibration: the excitation does not determine every unknown");
	const double var = cost / (double)(f.n_rows - f.n_p);
	double sigma[FIT_MAX_P];
	for (int p = 0; p < f.n_p; p++) {
		double e[FIT_MAX_P] = {0}, x[FIT_MAX_P];
		e[p] = 1.0;
		la_chol_solve(f.n_p, L, e, x);
		sigma[p] = sqrt(var * x[p]);
	}
	const int nc = f.n_coils;
	for (int j = 0; j < nc; j++) {
		const double sg = hypot(sigma[j], CALIB_ACCEL_FLOOR);
		const bool ok = sg <= CALIB_ACCEL_SIGMA_MAX;
		out->coil_accel_scale[j] = ok ? theta[j] : NAN;
		out->coil_accel_scale_sigma[j] = ok ? sg : NAN;
	}
	for (int k = 0; k < 3; k++) {
		const double sg = hypot(sigma[nc + k], CALIB_COM_FLOOR_M);
		const bool ok = sg <= CALIB_COM_SIGMA_MAX_M;
		out->com_offset_m[k] = ok ? theta[nc + k] : NAN;
		out->com_offset_m_sigma[k] = ok ? sg : NAN;
	}
	double mean = 0.0;
	for (int j = 0; j < nc; j++) {
		out->beyond_validated = out->beyond_validated ||
					!(theta[j] >= CALIB_VALIDATED_SCALE_MIN &&
					  theta[j] <= CALIB_VALIDATED_SCALE_MAX);
		mean += theta[j] / nc;
	}
	out->beyond_validated = out->beyond_validated ||
				!(mean >= CALIB_VALIDATED_MEAN_MIN && mean <= CALIB_VALIDATED_MEAN_MAX);
	out->delay_s = theta[nc + 3];
	out->stiffness_scale = out->stiffness_scale_sigma = NAN;
	if (f.has_s) {
		const double sg = hypot(sigma[nc + 4 + g.n], CALIB_STIFFNESS_FLOOR);
		if (sg <= CALIB_STIFFNESS_SIGMA_MAX) {
			out->stiffness_scale = theta[nc + 4 + g.n];
			out->stiffness_scale_sigma = sg;
		}
		out->beyond_validated = out->beyond_validated ||
					!(theta[nc + 4 + g.n] >= CALIB_VALIDATED_STIFFNESS_MIN &&
					  theta[nc + 4 + g.n] <= CALIB_VALIDATED_STIFFNESS_MAX);
	}
	out->residual_rms_m_s2 = sqrt(cost / (double)f.n_rows);
	/* the gains (1 / (gamma u)) and the offsets: landed reading - nominal - gain x travel */
	for (int k = 0; k < f.n_sensors; k++) {
		const int gi = g.of[k];
		const double u = theta[nc + 4 + gi], su = sigma[nc + 4 + gi];
		const double gain = 1.0 / (gamma[k] * u);
		const double floor = (g.axes[gi] & (1u << AX_Z)) ? CALIB_GAIN_FLOOR_VERTICAL
							       : CALIB_GAIN_FLOOR;
		const double rel = hypot(hypot(gamma_sigma[k] / gamma[k], su / u), floor);
		const bool ok = rel <= CALIB_GAIN_SIGMA_MAX;
		out->sensor_gain[k] = ok ? gain : NAN;
		out->sensor_gain_sigma[k] = ok ? rel * gain : NAN;
		/* the offset: with the gain found, or 1 within CALIB_GAIN_PRIOR when it is not
		 * (a sensor that hardly travels landing needs no gain) */
		const double g_used = ok ? gain : 1.0, g_sigma = ok ? rel * gain : CALIB_GAIN_PRIOR;
		const double sn = d->noise_m / sqrt((double)(d->landed_samples > 0 ? d->landed_samples : 1));
		const double so = hypot(hypot(sn, g_sigma * f.travel[k]), CALIB_LANDED_FLOOR_M);
		const double o = d->landed_gap_m[k] - rig->sensor[k].nominal_gap_m - g_used * f.travel[k];
		const bool ok_o = so <= CALIB_OFFSET_SIGMA_MAX_M;
		out->sensor_offset_m[k] = ok_o ? o : NAN;
		out->sensor_offset_m_sigma[k] = ok_o ? so : NAN;
	}
	for (int gi = 0; gi < g.n; gi++)
		out->group_scale[gi] = 1.0 / theta[nc + 4 + gi];
	return 0;
}

void calib_accel_scale_truth(const struct lin_model *nominal, const struct lin_model *truth,
			     const double r_m[3], double scale[MAGLEV_MAX_COILS])
{
	double w[AX_COUNT];
	calib_metric(nominal, w);
	for (int j = 0; j < nominal->n_coils; j++) {
		double wn[AX_COUNT], wt[AX_COUNT], an[AX_COUNT], at[AX_COUNT];
		for (int k = 0; k < AX_COUNT; k++) {
			wn[k] = nominal->B[k][j];
			wt[k] = truth->B[k][j];
		}
		/* both columns with the true centre of mass: the description's mass and inertia,
		 * the rig's own (so that with the magnets as described the scale is exactly
		 * coil_force_scale / mass_scale) */
		calib_accel_of_wrench(nominal, r_m, wn, an);
		calib_accel_of_wrench(truth, r_m, wt, at);
		double num = 0.0, den = 0.0;
		for (int k = 0; k < AX_COUNT; k++) {
			num += w[k] * w[k] * an[k] * at[k];
			den += w[k] * w[k] * an[k] * an[k];
		}
		scale[j] = num / den;
	}
}
