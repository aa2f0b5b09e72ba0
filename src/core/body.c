/* body.c - rigid-body dynamics of the platform (see body.h). */
#include "maglev/body.h"

#include <math.h>
#include <string.h>

#include "maglev/linalg.h"

int body_init(struct body *b, double mass_kg, const double I[3][3])
{
	double A[9];

	memset(b, 0, sizeof(*b));
	if (!(mass_kg > 0.0))
		return MAGLEV_EINVAL;
	b->mass_kg = mass_kg;
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++) {
			b->I[i][j] = I[i][j];
			A[i * 3 + j] = I[i][j];
		}
	for (int j = 0; j < 3; j++) {
		double e[3] = {0}, x[3];
		e[j] = 1.0;
		if (la_solve_spd(3, A, e, x))
			return MAGLEV_ESINGULAR;
		for (int i = 0; i < 3; i++)
			b->I_inv[i][j] = x[i];
	}
	return 0;
}

static void quat_matrix(const double q[4], double R[3][3])
{
	double x = q[0], y = q[1], z = q[2], w = q[3];

	R[0][0] = 1 - 2 * (y * y + z * z);
	R[0][1] = 2 * (x * y - z * w);
	R[0][2] = 2 * (x * z + y * w);
	R[1][0] = 2 * (x * y + z * w);
	R[1][1] = 1 - 2 * (x * x + z * z);
	R[1][2] = 2 * (y * z - x * w);
	R[2][0] = 2 * (x * z - y * w);
	R[2][1] = 2 * (y * z + x * w);
	R[2][2] = 1 - 2 * (x * x + y * y);
}

static void mat_vec(const double M[3][3], const double v[3], double out[3])
{
	for (int i = 0; i < 3; i++)
		out[i] = M[i][0] * v[0] + M[i][1] * v[1] + M[i][2] * v[2];
}

static void mat_t_vec(const double M[3][3], const double v[3], double out[3])
{
	for (int i = 0; i < 3; i++)
		out[i] = M[0][i] * v[0] + M[1][i] * v[1] + M[2][i] * v[2];
}

void body_rotate(const struct body_state *s, const double v_body[3], double v_world[3])
{
	double R[3][3];

	quat_matrix(s->q, R);
	mat_vec(R, v_body, v_world);
}

/* d/dt of the state under force f and torque tau (both in maglev_base). */
static void deriv(const struct body *b, const struct body_state *s, const double f[3],
		  const double tau[3], struct body_state *d)
{
	double R[3][3], tau_b[3], Iw[3], wxIw[3], rhs[3];
	const double *w = s->w_rad_s, *q = s->q;

	quat_matrix(q, R);
	for (int i = 0; i < 3; i++) {
		d->p_m[i] = s->v_m_s[i];
		d->v_m_s[i] = f[i] / b->mass_kg;
	}
	/* Euler: I dw/dt = tau_body - w x (I w) */
	mat_t_vec(R, tau, tau_b);
	mat_vec(b->I, w, Iw);
	la_cross(w, Iw, wxIw);
	for (int i = 0; i < 3; i++)
		rhs[i] = tau_b[i] - wxIw[i];
	mat_vec(b->I_inv, rhs, d->w_rad_s);
	/* dq/dt = q (x) (w, 0) / 2 */
	d->q[0] = 0.5 * (q[3] * w[0] + q[1] * w[2] - q[2] * w[1]);
	d->q[1] = 0.5 * (q[3] * w[1] + q[2] * w[0] - q[0] * w[2]);
	d->q[2] = 0.5 * (q[3] * w[2] + q[0] * w[1] - q[1] * w[0]);
	d->q[3] = -0.5 * (q[0] * w[0] + q[1] * w[1] + q[2] * w[2]);
}

static void axpy(const struct body_state *s, double h, const struct body_state *d,
		 struct body_state *out)
{
	for (int i = 0; i < 3; i++) {
		out->p_m[i] = s->p_m[i] + h * d->p_m[i];
		out->v_m_s[i] = s->v_m_s[i] + h * d->v_m_s[i];
		out->w_rad_s[i] = s->w_rad_s[i] + h * d->w_rad_s[i];
	}
	for (int i = 0; i < 4; i++)
		out->q[i] = s->q[i] + h * d->q[i];
}

static void eval(const struct body *b, const struct body_state *s, body_wrench_fn fn, void *ctx,
		 struct body_state *d)
{
	double f[3], tau[3];

	fn(ctx, s, f, tau);
	deriv(b, s, f, tau, d);
}

void body_step(const struct body *b, struct body_state *s, double dt, body_wrench_fn fn,
	       void *ctx)
{
	struct body_state k1, k2, k3, k4, t;

	eval(b, s, fn, ctx, &k1);
	axpy(s, 0.5 * dt, &k1, &t);
	eval(b, &t, fn, ctx, &k2);
	axpy(s, 0.5 * dt, &k2, &t);
	eval(b, &t, fn, ctx, &k3);
	axpy(s, dt, &k3, &t);
	eval(b, &t, fn, ctx, &k4);
	for (int i = 0; i < 3; i++) {
		s->p_m[i] += dt / 6 * (k1.p_m[i] + 2 * k2.p_m[i] + 2 * k3.p_m[i] + k4.p_m[i]);
		s->v_m_s[i] += dt / 6 * (k1.v_m_s[i] + 2 * k2.v_m_s[i] + 2 * k3.v_m_s[i] + k4.v_m_s[i]);
		s->w_rad_s[i] +=
			dt / 6 * (k1.w_rad_s[i] + 2 * k2.w_rad_s[i] + 2 * k3.w_rad_s[i] + k4.w_rad_s[i]);
	}
	double n = 0.0;
	for (int i = 0; i < 4; i++) {
		s->q[i] += dt / 6 * (k1.q[i] + 2 * k2.q[i] + 2 * k3.q[i] + k4.q[i]);
		n += s->q[i] * s->q[i];
	}
	n = sqrt(n);
	for (int i = 0; i < 4; i++)
		s->q[i] /= n;
}

double body_kinetic_energy(const struct body *b, const struct body_state *s)
{
	double Iw[3];

	mat_vec(b->I, s->w_rad_s, Iw);
	return 0.5 * b->mass_kg * la_dot3(s->v_m_s, s->v_m_s) + 0.5 * la_dot3(s->w_rad_s, Iw);
}

void body_angular_momentum(const struct body *b, const struct body_state *s, double L[3])
{
	double Iw[3];

	mat_vec(b->I, s->w_rad_s, Iw);
	body_rotate(s, Iw, L);
}

void body_to_pose(const struct body_state *s, double pose[AX_COUNT], double rate[AX_COUNT])
{
	double ww[3];

	for (int i = 0; i < 3; i++)
		pose[i] = s->p_m[i];
	la_quat_to_angles(s->q, &pose[AX_PSI], &pose[AX_PHI], &pose[AX_THETA]);
	if (rate) {
		body_rotate(s, s->w_rad_s, ww);
		for (int i = 0; i < 3; i++) {
			rate[i] = s->v_m_s[i];
			rate[3 + i] = ww[i];
		}
	}
}

void body_from_pose(struct body_state *s, const double pose[AX_COUNT],
		    const double rate[AX_COUNT])
{
	double R[3][3];
	const double zero[AX_COUNT] = {0};

	if (!rate)
		rate = zero;
	for (int i = 0; i < 3; i++) {
		s->p_m[i] = pose[i];
		s->v_m_s[i] = rate[i];
	}
	la_pose_to_quat(pose, s->q);
	quat_matrix(s->q, R);
	mat_t_vec(R, &rate[3], s->w_rad_s);
}
