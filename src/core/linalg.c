/* linalg.c - small dense linear algebra for the core (see linalg.h). */
#include "maglev/linalg.h"

#include <math.h>
#include <string.h>

void la_cross(const double a[3], const double b[3], double out[3])
{
	double r[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
		       a[0] * b[1] - a[1] * b[0]};
	memcpy(out, r, sizeof(r));
}

double la_dot3(const double a[3], const double b[3])
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double la_norm3(const double a[3])
{
	return sqrt(la_dot3(a, a));
}

void la_pose_rotation(const double pose[AX_COUNT], double R[3][3])
{
	double cx = cos(pose[AX_PSI]), sx = sin(pose[AX_PSI]);
	double cy = cos(pose[AX_PHI]), sy = sin(pose[AX_PHI]);
	double cz = cos(pose[AX_THETA]), sz = sin(pose[AX_THETA]);

	/* Rz * Ry * Rx */
	R[0][0] = cz * cy;
	R[0][1] = cz * sy * sx - sz * cx;
	R[0][2] = cz * sy * cx + sz * sx;
	R[1][0] = sz * cy;
	R[1][1] = sz * sy * sx + cz * cx;
	R[1][2] = sz * sy * cx - cz * sx;
	R[2][0] = -sy;
	R[2][1] = cy * sx;
	R[2][2] = cy * cx;
}

void la_pose_apply(const double pose[AX_COUNT], const double p_body[3], double p_world[3])
{
	double R[3][3];
	double out[3];

	la_pose_rotation(pose, R);
	for (int i = 0; i < 3; i++)
		out[i] = pose[i] + R[i][0] * p_body[0] + R[i][1] * p_body[1] + R[i][2] * p_body[2];
	memcpy(p_world, out, sizeof(out));
}

void la_pose_to_quat(const double pose[AX_COUNT], double q[4])
{
	double hx = 0.5 * pose[AX_PSI], hy = 0.5 * pose[AX_PHI], hz = 0.5 * pose[AX_THETA];
	double cx = cos(hx), sx = sin(hx), cy = cos(hy), sy = sin(hy), cz = cos(hz), sz = sin(hz);

	/* q = qz * qy * qx */
	q[0] = cz * cy * sx - sz * sy * cx;
	q[1] = cz * sy * cx + sz * cy * sx;
	q[2] = sz * cy * cx - cz * sy * sx;
	q[3] = cz * cy * cx + sz * sy * sx;
}

void la_quat_to_angles(const double q_in[4], double *psi, double *phi, double *theta)
{
	double n = sqrt(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] +
			q_in[3] * q_in[3]);
	double x = q_in[0] / n, y = q_in[1] / n, z = q_in[2] / n, w = q_in[3] / n;
	double s = 2.0 * (w * y - z * x);

	if (s > 1.0)
		s = 1.0;
	if (s < -1.0)
		s = -1.0;
	*psi = atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
	*phi = asin(s);
	*theta = atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

int la_cholesky(int n, const double *A, double *L)
{
	for (int i = 0; i < n; i++) {
		for (int j = 0; j <= i; j++) {
			double s = A[i * n + j];
			for (int k = 0; k < j; k++)
				s -= L[i * n + k] * L[j * n + k];
			if (i == j) {
				if (!(s > 0.0))
					return MAGLEV_ESINGULAR;
				L[i * n + i] = sqrt(s);
			} else {
				L[i * n + j] = s / L[j * n + j];
			}
		}
	}
	return 0;
}

void la_chol_solve(int n, const double *L, const double *b, double *x)
{
	double y[LA_CHOL_MAX_N];

	for (int i = 0; i < n; i++) {
		double s = b[i];
		for (int k = 0; k < i; k++)
			s -= L[i * n + k] * y[k];
		y[i] = s / L[i * n + i];
	}
	for (int i = n - 1; i >= 0; i--) {
		double s = y[i];
		for (int k = i + 1; k < n; k++)
			s -= L[k * n + i] * x[k];
		x[i] = s / L[i * n + i];
	}
}

int la_solve_spd(int n, const double *A, const double *b, double *x)
{
	double L[LA_MAX_N * LA_MAX_N];

	if (n <= 0 || n > LA_MAX_N)
		return MAGLEV_EINVAL;
	int rc = la_cholesky(n, A, L);
	if (rc)
		return rc;
	la_chol_solve(n, L, b, x);
	return 0;
}

int la_pinv_right(int m, int n, const double *B, double *P)
{
	double G[LA_MAX_N * LA_MAX_N], L[LA_MAX_N * LA_MAX_N];
	double e[LA_MAX_N], col[LA_MAX_N];

	if (m <= 0 || n < m || n > LA_MAX_N)
		return MAGLEV_EINVAL;
	for (int i = 0; i < m; i++) /* (symmetric: each product once) */
		for (int j = i; j < m; j++) {
			double s = 0.0;
			for (int k = 0; k < n; k++)
				s += B[i * n + k] * B[j * n + k];
			G[i * m + j] = G[j * m + i] = s;
		}
	/* B B^T factored once; column j of its inverse, then P = B^T * that inverse */
	int rc = la_cholesky(m, G, L);
	if (rc)
		return rc;
	for (int j = 0; j < m; j++) {
		for (int i = 0; i < m; i++)
			e[i] = (i == j) ? 1.0 : 0.0;
		la_chol_solve(m, L, e, col);
		for (int k = 0; k < n; k++) {
			double s = 0.0;
			for (int i = 0; i < m; i++)
				s += B[i * n + k] * col[i];
			P[k * m + j] = s;
		}
	}
	return 0;
}

int la_lstsq(int m, int n, const double *H, const double *y, const double *w, double *x)
{
	double N[LA_MAX_N * LA_MAX_N];
	double r[LA_MAX_N];

	if (n <= 0 || n > LA_MAX_N || m < n)
		return MAGLEV_EINVAL;
	for (int i = 0; i < n; i++) {
		for (int j = 0; j < n; j++) {
			double s = 0.0;
			for (int k = 0; k < m; k++)
				s += (w ? w[k] : 1.0) * H[k * n + i] * H[k * n + j];
			N[i * n + j] = s;
		}
		double s = 0.0;
		for (int k = 0; k < m; k++)
			s += (w ? w[k] : 1.0) * H[k * n + i] * y[k];
		r[i] = s;
	}
	return la_solve_spd(n, N, r, x);
}
