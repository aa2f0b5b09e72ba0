/* linalg.h - the small dense linear algebra the core needs: 3-vectors, rotations of the
 * platform pose, and Cholesky solves and pseudo-inverses of matrices up to 16 x 16.
 *
 * Matrices are row-major arrays of double with the row stride given explicitly. Nothing
 * allocates; every function may run in the real-time cycle unless it says otherwise.
 */
#ifndef MAGLEV_LINALG_H
#define MAGLEV_LINALG_H

#include "maglev/common.h"

#define LA_MAX_N 16

void la_cross(const double a[3], const double b[3], double out[3]);
double la_dot3(const double a[3], const double b[3]);
double la_norm3(const double a[3]);

/* R = Rz(theta) Ry(phi) Rx(psi) from pose[AX_PSI..AX_THETA] (PAPER_NOTES.md). RT-safe. */
void la_pose_rotation(const double pose[AX_COUNT], double R[3][3]);

/* World (maglev_base) position of a point given in the platform frame. RT-safe. */
void la_pose_apply(const double pose[AX_COUNT], const double p_body[3], double p_world[3]);

/* Quaternion (x, y, z, w) of the pose's rotation, and back. The inverse takes any
 * non-zero quaternion and normalises it. RT-safe. */
void la_pose_to_quat(const double pose[AX_COUNT], double q_xyzw[4]);
void la_quat_to_angles(const double q_xyzw[4], double *psi_rad, double *phi_rad,
		       double *theta_rad);

/* The Cholesky factor L (lower, row-major n x n, n <= LA_CHOL_MAX_N) of symmetric
 * positive-definite A, MAGLEV_ESINGULAR when it is not; and x from L L^T x = b (x may not be
 * b). RT-safe: the caller gives the storage. */
#define LA_CHOL_MAX_N 40
int la_cholesky(int n, const double *A, double *L);
void la_chol_solve(int n, const double *L, const double *b, double *x);

/* Solve A x = b for symmetric positive-definite A (n x n, stride n) by Cholesky.
 * Returns MAGLEV_ESINGULAR when A is not positive definite. RT-safe (n <= LA_MAX_N). */
int la_solve_spd(int n, const double *A, const double *b, double *x);

/* Right pseudo-inverse P = B^T (B B^T)^-1 of a full-row-rank B (m x n, m <= n <= LA_MAX_N);
 * P is n x m. Start-up only (not needed in the cycle, but RT-safe). */
int la_pinv_right(int m, int n, const double *B, double *P);

/* Least-squares solution of H x = y (H is m x n, m >= n) through the normal equations.
 * Optional weights w[m] (NULL for 1). RT-safe. */
int la_lstsq(int m, int n, const double *H, const double *y, const double *w, double *x);

#endif
