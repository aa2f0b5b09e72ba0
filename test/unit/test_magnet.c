/* test_magnet.c - the solid-cylinder magnet (field.h, FIELD_MAGNET_SOLID: magnetic charges
 * on its end faces) against references that are not the code itself (issue 15):
 * - on the axis of a current loop, the flux of the loop's field through each face, from
 *   the loop's vector potential integrated by brute force (no elliptic integral, no face
 *   quadrature);
 * - off the axis and tilted, a volume integration of the Amperian form, force
 *   integral (M . grad) B dV and torque integral r x (M . grad) B + M x B dV;
 * - far away, the dipole and its first correction in closed form;
 * - its own quadrature, refined until nothing changes; Earnshaw;
 * - the field at the coils' centres (the thick solenoid's closed form) and the levitating
 *   pair's axial stiffness against the independent program. */
#include <string.h>

#include "maglev/field.h"
#include "maglev/field_rig.h"
#include "maglev/linalg.h"
#include "testlib.h"

/* the rig's pairs (config/rig.yaml, Tables 1-2): coil inner and outer diameter, length,
 * turns; magnet diameter and length; remanence */
#define BR_T 1.15
static const double lev_coil[4] = {0.015, 0.030, 0.040, 960}, lev_mag[2] = {0.010, 0.010};
static const double cen_coil[4] = {0.008, 0.018, 0.010, 1000}, cen_mag[2] = {0.004, 0.004};

/* A_phi (T m) of a loop of radius a carrying I at (rho, z), by the trapezoidal rule over
 * the loop's angle (periodic and smooth off the wire: exponentially convergent):
 * A_phi = mu0 I a / (4 pi) int_0^2pi cos t dt / sqrt(rho^2 + a^2 + z^2 - 2 a rho cos t). */
static double loop_a_phi(double a, double I, double rho, double z)
{
	const int n = 20000;
	double s = 0.0;
	for (int k = 0; k < n; k++) {
		const double t = 2.0 * MAGLEV_PI * k / n;
		s += cos(t) / sqrt(rho * rho + a * a + z * z - 2.0 * a * rho * cos(t));
	}
	return FIELD_MU0 * I * a / (4.0 * MAGLEV_PI) * s * (2.0 * MAGLEV_PI / n);
}

TEST(solid_on_the_axis_of_a_loop_is_the_flux_through_its_faces)
{
	/* a coil of one quadrature node is a loop of N turns at its mean radius, z = 0 */
	const double a = 0.015, N = 100, I = 1.0, R = 0.005, L = 0.010;
	struct field_coil loop;
	struct field_magnet fine, dflt;
	CHECK(field_coil_init(&loop, 2 * a - 1e-4, 2 * a + 1e-4, 1e-4, N, 1, 1) == 0);
	CHECK_NEAR(loop.r_m[0], a, 1e-15);
	CHECK(field_magnet_init_solid(&fine, 2 * R, L, BR_T, 16, 6) == 0);
	CHECK(field_magnet_init_model(&dflt, FIELD_MAGNET_SOLID, 2 * R, L, BR_T, 5) == 0);
	const double u[3] = {0, 0, 1}, sigma = BR_T / FIELD_MU0;
	/* inside the loop's plane, just past it, far past it, and flipped */
	const double zs[4] = {0.0, 0.004, 0.012, 0.040};
	for (int k = 0; k < 4; k++) {
		const double z = zs[k], p[3] = {0, 0, z};
		/* F_z = sigma (Phi(z + L/2) - Phi(z - L/2)), Phi = 2 pi R A_phi(R, z) */
		const double ref = sigma * 2.0 * MAGLEV_PI * R *
				   (loop_a_phi(a, N * I, R, z + 0.5 * L) -
				    loop_a_phi(a, N * I, R, z - 0.5 * L));
		double f[3], t[3], fd[3], td[3];
		field_magnet_wrench(&loop, I, &fine, p, u, f, t);
		field_magnet_wrench(&loop, I, &dflt, p, u, fd, td);
		printf("loop, magnet at z = %5.1f mm: F_z %.10f N (flux %.10f N), default "
		       "quadrature %.3g off\n",
		       1e3 * z, f[2], ref, fd[2] / ref - 1.0);
		if (z == 0.0) {
			/* centred in the loop's plane: no axial force by symmetry, and the
			 * quadrature gives that to round-off */
			CHECK(fabs(ref) < 1e-12 && fabs(f[2]) < 1e-12);
			continue;
		}
		CHECK_NEAR(f[2], ref, 1e-9 * fabs(ref));
		CHECK_NEAR(fd[2], ref, 1e-6 * fabs(ref));
		CHECK(fabs(f[0]) < 1e-12 * fabs(ref) && fabs(f[1]) < 1e-12 * fabs(ref));
		CHECK(la_norm3(t) < 1e-12 * fabs(ref) * L);
		/* a magnet the other way round is pushed the other way */
		const double um[3] = {0, 0, -1};
		field_magnet_wrench(&loop, I, &fine, p, um, fd, td);
		CHECK_NEAR(fd[2], -ref, 1e-9 * fabs(ref));
	}
}

/* The Amperian form by volume: Gauss-Legendre in the radius and the length, trapezoidal
 * in the angle, with grad B by central differences (field_coil_grad). */
static void volume_wrench(const struct field_coil *c, double R, double L, const double p[3],
			  const double u[3], double F[3], double T[3])
{
	enum { NR = 16, NT = 48, NZ = 24 };
	struct field_coil gl; /* for its Gauss-Legendre nodes on [-1, 1] */
	double xr[NR], wr[NR], xz[NZ], wz[NZ];
	CHECK(field_coil_init(&gl, 0.0, 2.0, 2.0, 1.0, NR, NZ) == 0);
	for (int i = 0; i < NR; i++) { /* r_m on [0, 1], weights summing to 1 */
		xr[i] = gl.r_m[i];
		wr[i] = gl.wr[i];
	}
	for (int i = 0; i < NZ; i++) { /* z_m on [-1, 1], weights summing to 1 */
		xz[i] = gl.z_m[i];
		wz[i] = gl.wz[i];
	}
	double e1[3], e2[3], t0[3] = {1, 0, 0};
	la_cross(u, t0, e1);
	const double n1 = la_norm3(e1);
	for (int k = 0; k < 3; k++)
		e1[k] /= n1;
	la_cross(u, e1, e2);
	const double M = BR_T / FIELD_MU0;
	memset(F, 0, 3 * sizeof(double));
	memset(T, 0, 3 * sizeof(double));
	for (int i = 0; i < NR; i++)
		for (int j = 0; j < NT; j++)
			for (int l = 0; l < NZ; l++) {
				const double r = R * xr[i], th = 2.0 * MAGLEV_PI * (j + 0.5) / NT;
				const double s = 0.5 * L * xz[l];
				/* dV = r dr dtheta ds: weights R wr, 2 pi / NT, L wz */
				const double dV = r * R * wr[i] * (2.0 * MAGLEV_PI / NT) * L * wz[l];
				double arm[3], x[3], b[3], G[3][3], dF[3], dT[3], mb[3], m[3];
				for (int k = 0; k < 3; k++) {
					arm[k] = s * u[k] + r * cos(th) * e1[k] + r * sin(th) * e2[k];
					x[k] = p[k] + arm[k];
					m[k] = M * u[k] * dV;
				}
				field_coil_grad(c, 1.0, x, 1e-6, b, G);
				for (int k = 0; k < 3; k++) /* (m . grad) B */
					dF[k] = G[k][0] * m[0] + G[k][1] * m[1] + G[k][2] * m[2];
				la_cross(arm, dF, dT);
				la_cross(m, b, mb);
				for (int k = 0; k < 3; k++) {
					F[k] += dF[k];
					T[k] += dT[k] + mb[k];
				}
			}
}

TEST(solid_matches_a_volume_integration_off_the_axis_and_tilted)
{
	struct field_coil lev, cen;
	struct field_magnet sl, sc;
	CHECK(field_coil_init(&lev, lev_coil[0], lev_coil[1], lev_coil[2], lev_coil[3], 8, 24) ==
	      0);
	CHECK(field_coil_init(&cen, cen_coil[0], cen_coil[1], cen_coil[2], cen_coil[3], 8, 16) ==
	      0);
	CHECK(field_magnet_init_solid(&sl, lev_mag[0], lev_mag[1], BR_T, 10, 30) == 0);
	CHECK(field_magnet_init_solid(&sc, cen_mag[0], cen_mag[1], BR_T, 10, 30) == 0);
	/* the levitating magnet 15 mm below its coil's centre, moved 1.2 mm across and tilted
	 * by 0.05 rad; the centering one 9 mm out on its axis, moved and tilted likewise */
	double ul[3] = {0.04, -0.03, 1.0}, uc[3] = {-0.02, 0.05, 1.0};
	const double nl = la_norm3(ul), nc = la_norm3(uc);
	for (int k = 0; k < 3; k++) {
		ul[k] /= nl;
		uc[k] /= nc;
	}
	const double pl[3] = {0.0010, -0.0007, -0.0150}, pc[3] = {-0.0006, 0.0008, 0.0090};
	const struct {
		const struct field_coil *c;
		const struct field_magnet *m;
		const double *p, *u, *dim;
		const char *name;
	} cases[2] = {{&lev, &sl, pl, ul, lev_mag, "levitating"},
		      {&cen, &sc, pc, uc, cen_mag, "centering"}};
	for (int k = 0; k < 2; k++) {
		double F[3], T[3], Fv[3], Tv[3];
		field_magnet_wrench(cases[k].c, 1.0, cases[k].m, cases[k].p, cases[k].u, F, T);
		volume_wrench(cases[k].c, 0.5 * cases[k].dim[0], cases[k].dim[1], cases[k].p,
			      cases[k].u, Fv, Tv);
		const double fs = la_norm3(Fv), ts = la_norm3(Tv);
		printf("%s pair off the axis, tilted: faces F (%.8f %.8f %.8f) N, T (%.6e %.6e "
		       "%.6e) N m\n                              volume F (%.8f %.8f %.8f) N, T "
		       "(%.6e %.6e %.6e) N m\n",
		       cases[k].name, F[0], F[1], F[2], T[0], T[1], T[2], Fv[0], Fv[1], Fv[2],
		       Tv[0], Tv[1], Tv[2]);
		/* both components across the axis matter here (a few % of the axial one) */
		CHECK(fabs(Fv[0]) > 0.01 * fs && fabs(Fv[1]) > 0.01 * fs && ts > 0.0);
		for (int i = 0; i < 3; i++) {
			CHECK_NEAR(F[i], Fv[i], 1e-6 * fs);
			CHECK_NEAR(T[i], Tv[i], 1e-5 * ts);
		}
	}
}

/* d^n/dz^n of (a^2 + z^2)^(-3/2), n = 1 and 3 (the loop's axial field over mu0 I a^2 / 2) */
static double axis_d1(double a, double z)
{
	const double s = a * a + z * z;
	return -3.0 * z * pow(s, -2.5);
}

static double axis_d3(double a, double z)
{
	const double s = a * a + z * z;
	return 45.0 * z * pow(s, -3.5) - 105.0 * z * z * z * pow(s, -4.5);
}

/* On the axis, with Phi(z) = pi R^2 (B_z - R^2 B_z'' / 8 + ...) (div B = 0, axisymmetry),
 * F_z = m (B_z' + (L^2/24 - R^2/8) B_z''' + O(size^4 B_z^(5))): the dipole, and its first
 * correction, which for a magnet as long as it is wide is 2e-3 of the force at 10 lengths
 * from a loop 1.5 lengths in radius (so the dipole alone is not within 1e-3 there), and
 * falls about as 1/d^2. */
TEST(solid_tends_to_the_dipole_and_its_first_correction_far_away)
{
	const double a = 0.015, N = 100, R = 0.5 * lev_mag[0], L = lev_mag[1];
	struct field_coil loop;
	struct field_magnet solid, dipole;
	CHECK(field_coil_init(&loop, 2 * a - 1e-4, 2 * a + 1e-4, 1e-4, N, 1, 1) == 0);
	CHECK(field_magnet_init_model(&solid, FIELD_MAGNET_SOLID, 2 * R, L, BR_T, 5) == 0);
	CHECK(field_magnet_init(&dipole, 2 * R, L, BR_T, 1) == 0);
	const double u[3] = {0, 0, 1}, C = FIELD_MU0 * N * a * a / 2.0;
	double off[2] = {0}, rest[2] = {0};
	for (int k = 0; k < 2; k++) {
		const double z = (k ? 20.0 : 10.0) * L, p[3] = {0, 0, z};
		double fs[3], fd[3], t[3];
		field_magnet_wrench(&loop, 1.0, &solid, p, u, fs, t);
		field_magnet_wrench(&loop, 1.0, &dipole, p, u, fd, t);
		const double m = solid.moment_am2;
		const double f_dip = m * C * axis_d1(a, z);
		const double f_corr = f_dip + m * C * (L * L / 24 - R * R / 8) * axis_d3(a, z);
		off[k] = fs[2] / fd[2] - 1.0;
		rest[k] = fs[2] / f_corr - 1.0;
		printf("at %2.0f lengths: solid/dipole - 1 = %.4e (closed form %.4e); solid against "
		       "dipole + first correction %.2e\n",
		       z / L, off[k], f_corr / f_dip - 1.0, fs[2] / f_corr - 1.0);
		CHECK_NEAR(fd[2], f_dip, 1e-9 * fabs(f_dip)); /* the dipole's own closed form */
		CHECK_NEAR(fs[2], f_corr, (k ? 5e-6 : 5e-5) * fabs(f_dip));
		CHECK_NEAR(off[k], f_corr / f_dip - 1.0, 0.02 * fabs(off[k]));
	}
	CHECK(fabs(off[0]) < 3e-3);
	/* the correction falls about as 1/d^2 (3.8 from 10 to 20 lengths: the loop's own
	 * size, 1.5 lengths, is felt too), what is left as 1/d^4 */
	CHECK(off[0] / off[1] > 3.5);
	CHECK(rest[0] / rest[1] > 12.0);
	/* and far off the axis, where no closed form is at hand: the dipole, to the same
	 * order */
	const double p[3] = {0.07, -0.05, 0.06}, ut[3] = {0.6, 0.0, 0.8};
	double fs[3], fd[3], ts[3], td[3];
	field_magnet_wrench(&loop, 1.0, &solid, p, ut, fs, ts);
	field_magnet_wrench(&loop, 1.0, &dipole, p, ut, fd, td);
	const double d = la_norm3(p) / L;
	for (int i = 0; i < 3; i++) {
		CHECK_NEAR(fs[i], fd[i], 5.0 / (d * d) * la_norm3(fd));
		CHECK_NEAR(ts[i], td[i], 5.0 / (d * d) * la_norm3(td));
	}
}

/* -dF/dp by central differences: the pair's stiffness matrix (per ampere). */
static void stiffness(const struct field_coil *c, const struct field_magnet *mg,
		      const double p[3], const double u[3], double K[3][3])
{
	const double h = 1e-5;
	for (int j = 0; j < 3; j++) {
		double pp[3], pm[3], fp[3], fm[3], t[3];
		memcpy(pp, p, sizeof(pp));
		memcpy(pm, p, sizeof(pm));
		pp[j] += h;
		pm[j] -= h;
		field_magnet_wrench(c, 1.0, mg, pp, u, fp, t);
		field_magnet_wrench(c, 1.0, mg, pm, u, fm, t);
		for (int i = 0; i < 3; i++)
			K[i][j] = -(fp[i] - fm[i]) / (2 * h);
	}
}

/* Refining the faces' quadrature: the default (5 radial nodes, 15 angles) is within 1e-4
 * of 16 x 48 in force and stiffness, and each refinement from it changes less than 1e-4. */
TEST(solid_face_quadrature_converges)
{
	struct field_coil lev, cen;
	CHECK(field_coil_init(&lev, lev_coil[0], lev_coil[1], lev_coil[2], lev_coil[3],
			      FIELD_RIG_COIL_NR, field_rig_coil_nz(lev_coil[2])) == 0);
	CHECK(field_coil_init(&cen, cen_coil[0], cen_coil[1], cen_coil[2], cen_coil[3],
			      FIELD_RIG_COIL_NR, field_rig_coil_nz(cen_coil[2])) == 0);
	const double ut[3] = {0.0499375, 0.0, 0.9987523};
	const struct {
		const struct field_coil *c;
		const double *mag, p[3];
	} cases[2] = {{&lev, lev_mag, {0.0012, -0.0005, -0.0150}},
		      {&cen, cen_mag, {0.0008, 0.0004, 0.0090}}};
	for (int k = 0; k < 2; k++) {
		struct field_magnet ref;
		double Fr[3], Tr[3], Kr[3][3];
		CHECK(field_magnet_init_solid(&ref, cases[k].mag[0], cases[k].mag[1], BR_T, 16,
					      48) == 0);
		field_magnet_wrench(cases[k].c, 1.0, &ref, cases[k].p, ut, Fr, Tr);
		stiffness(cases[k].c, &ref, cases[k].p, ut, Kr);
		const double fs = la_norm3(Fr), ks = fabs(Kr[2][2]);
		double prev_f = NAN;
		for (int n = 2; n <= 8; n++) {
			struct field_magnet mg;
			double F[3], T[3], K[3][3];
			CHECK(field_magnet_init_model(&mg, FIELD_MAGNET_SOLID, cases[k].mag[0],
						      cases[k].mag[1], BR_T, n) == 0);
			field_magnet_wrench(cases[k].c, 1.0, &mg, cases[k].p, ut, F, T);
			stiffness(cases[k].c, &mg, cases[k].p, ut, K);
			double df = 0, dk = 0;
			for (int i = 0; i < 3; i++) {
				df = fmax(df, fabs(F[i] - Fr[i]) / fs);
				for (int j = 0; j < 3; j++)
					dk = fmax(dk, fabs(K[i][j] - Kr[i][j]) / ks);
			}
			printf("%s, %d x %2d nodes per face: force %.2e, stiffness %.2e off 16 x "
			       "48\n",
			       k ? "centering" : "levitating", n, FIELD_SOLID_ANGLES_PER_R * n, df,
			       dk);
			if (n >= 5) {
				CHECK(df < 1e-4 && dk < 1e-4);
				CHECK(fabs(F[2] - prev_f) < 1e-4 * fs);
			}
			prev_f = F[2];
		}
	}
}

/* A coil as k equal sub-coils end to end (each nr x nz nodes): k nz nodes along it, as many
 * as needed. Force on mg at p (the coil's frame). */
static void split_coil_force(const double *coil, int k, int nr, int nz,
			     const struct field_magnet *mg, const double p[3], const double u[3],
			     double f[3])
{
	struct field_coil c;
	CHECK(field_coil_init(&c, coil[0], coil[1], coil[2] / k, coil[3] / k, nr, nz) == 0);
	f[0] = f[1] = f[2] = 0.0;
	for (int s = 0; s < k; s++) {
		const double zc = -0.5 * coil[2] + (s + 0.5) * coil[2] / k;
		const double q[3] = {p[0], p[1], p[2] - zc};
		double fs[3], t[3];
		field_magnet_wrench(&c, 1.0, mg, q, u, fs, t);
		for (int i = 0; i < 3; i++)
			f[i] += fs[i];
	}
}

static void split_coil_stiffness(const double *coil, int k, int nr, int nz,
				 const struct field_magnet *mg, const double p[3],
				 const double u[3], double K[3][3])
{
	const double h = 1e-5;
	for (int j = 0; j < 3; j++) {
		double pp[3], pm[3], fp[3], fm[3];
		memcpy(pp, p, sizeof(pp));
		memcpy(pm, p, sizeof(pm));
		pp[j] += h;
		pm[j] -= h;
		split_coil_force(coil, k, nr, nz, mg, pp, u, fp);
		split_coil_force(coil, k, nr, nz, mg, pm, u, fm);
		for (int i = 0; i < 3; i++)
			K[i][j] = -(fp[i] - fm[i]) / (2 * h);
	}
}

/* The coils' own quadrature, refined along and across the winding: against 16 x 128 nodes
 * (four sub-coils of 16 x 32), the rig's (FIELD_RIG_COIL_NR x field_rig_coil_nz) is within
 * 1e-4 of the solid pairs' stiffness scale at their places (on the axis, and the
 * levitating one 1.2 mm across and tilted, where a face's edge comes within 1.3 mm of the
 * winding), and 6 x 16, the rig's until a review found it, is not (0.9 % low on the
 * levitating stiffness): the point of this test. */
TEST(rig_coil_quadrature_converges_for_solid_magnets)
{
	const double ut[3] = {0.0499375, 0.0, 0.9987523}, uz[3] = {0, 0, 1}, ucm[3] = {0, 0, -1};
	const struct {
		const double *coil, *mag, p[3], *u;
		const char *name;
	} cases[3] = {{lev_coil, lev_mag, {0, 0, -0.015}, uz, "levitating, on the axis"},
		      {lev_coil, lev_mag, {0.0012, -0.0005, -0.015}, ut, "levitating, across"},
		      {cen_coil, cen_mag, {0, 0, 0.009}, ucm, "centering, on the axis"}};
	for (int k = 0; k < 3; k++) {
		struct field_magnet mg;
		CHECK(field_magnet_init_model(&mg, FIELD_MAGNET_SOLID, cases[k].mag[0],
					      cases[k].mag[1], BR_T, 5) == 0);
		double Kf[3][3], Kr[3][3], Kc[3][3], Ff[3], Fr[3];
		const double *c = cases[k].coil, *p = cases[k].p, *u = cases[k].u;
		split_coil_stiffness(c, 4, 16, 32, &mg, p, u, Kf); /* 16 x 128 */
		const int nz = field_rig_coil_nz(c[2]);
		split_coil_stiffness(c, 1, FIELD_RIG_COIL_NR, nz, &mg, p, u, Kr);
		split_coil_stiffness(c, 1, 6, 16, &mg, p, u, Kc);
		split_coil_force(c, 4, 16, 32, &mg, p, u, Ff);
		split_coil_force(c, 1, FIELD_RIG_COIL_NR, nz, &mg, p, u, Fr);
		const double ks = fabs(Kf[0][0]) + fabs(Kf[1][1]) + fabs(Kf[2][2]);
		double worst = 0, worst16 = 0;
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++) {
				worst = fmax(worst, fabs(Kr[i][j] - Kf[i][j]) / ks);
				worst16 = fmax(worst16, fabs(Kc[i][j] - Kf[i][j]) / ks);
			}
		printf("%s: K_zz %.4f (16 x 128), %.4f (%d x %d), %.4f (6 x 16) N/m/A; stiffness "
		       "%.1e and %.1e of its scale off; F_z %.6f, %.6f N/A\n",
		       cases[k].name, Kf[2][2], Kr[2][2], FIELD_RIG_COIL_NR, nz,
		       Kc[2][2], worst, worst16, Ff[2], Fr[2]);
		for (int i = 0; i < 3; i++)
			CHECK_NEAR(Fr[i], Ff[i], 1e-4 * la_norm3(Ff));
		CHECK(worst < 1e-4);
		if (c == lev_coil) /* the centering coil is short: 16 nodes were enough there */
			CHECK(worst16 > 2e-3);
	}
}

TEST(solid_pair_obeys_earnshaw)
{
	struct field_coil lev;
	struct field_magnet mg;
	CHECK(field_coil_init(&lev, lev_coil[0], lev_coil[1], lev_coil[2], lev_coil[3], 8, 24) ==
	      0);
	CHECK(field_magnet_init_model(&mg, FIELD_MAGNET_SOLID, lev_mag[0], lev_mag[1], BR_T, 5) ==
	      0);
	const double u[3] = {0, 0, 1};
	const double pts[3][3] = {{0, 0, -0.015}, {0.0011, -0.0006, -0.014}, {0, 0, -0.030}};
	for (int k = 0; k < 3; k++) {
		double K[3][3];
		stiffness(&lev, &mg, pts[k], u, K);
		const double scale = fabs(K[0][0]) + fabs(K[1][1]) + fabs(K[2][2]);
		printf("Earnshaw at (%.4f %.4f %.4f): trace %.3e of %.3f N/m/A\n", pts[k][0],
		       pts[k][1], pts[k][2], K[0][0] + K[1][1] + K[2][2], scale);
		CHECK(fabs(K[0][0] + K[1][1] + K[2][2]) < 1e-5 * scale);
		if (k != 1) { /* on the axis: radial = -axial / 2 */
			CHECK_NEAR(K[0][0], -0.5 * K[2][2], 1e-5 * scale);
			CHECK_NEAR(K[1][1], -0.5 * K[2][2], 1e-5 * scale);
		}
	}
}

/* The thick solenoid's centre field, B = mu0 N I / (2 (r2 - r1)) ln((r2 + sqrt(r2^2 +
 * (l/2)^2)) / (r1 + sqrt(r1^2 + (l/2)^2))): 77.63 mT/A for the centering coils (1000
 * turns), 26.25 mT/A for the levitating ones (960 turns), as the issue pins them. */
TEST(coil_centre_field_is_the_thick_solenoid_closed_form)
{
	const double *coils[2] = {cen_coil, lev_coil}, pinned_t[2] = {0.07763, 0.02625};
	for (int k = 0; k < 2; k++) {
		const double r1 = 0.5 * coils[k][0], r2 = 0.5 * coils[k][1], hl = 0.5 * coils[k][2];
		const double N = coils[k][3];
		const double closed = FIELD_MU0 * N / (2.0 * (r2 - r1)) *
				      log((r2 + sqrt(r2 * r2 + hl * hl)) / (r1 + sqrt(r1 * r1 + hl * hl)));
		struct field_coil c;
		CHECK(field_coil_init(&c, coils[k][0], coils[k][1], coils[k][2], N, 16, 32) == 0);
		const double p[3] = {0, 0, 0};
		double b[3];
		field_coil_b(&c, 1.0, p, b);
		printf("coil centre: %.5f mT/A (closed form %.5f, pinned %.2f)\n", 1e3 * b[2],
		       1e3 * closed, 1e3 * pinned_t[k]);
		CHECK_NEAR(b[2], closed, 1e-7 * closed);
		CHECK_NEAR(closed, pinned_t[k], 5e-6); /* the figures, to their digits */
	}
}

/* The separate program, from the same geometry with a solid cylinder: K_la about
 * 76.7 N/m per ampere and about 53.4 N/m for the centering pair at 1 A (the dipole line
 * gives 63.7 and 50.8). */
TEST(solid_pair_stiffness_matches_the_independent_program)
{
	struct field_coil lev, cen;
	struct field_magnet ml, mc;
	/* the coils as the rig models them (FIELD_RIG_COIL_NR x NZ) */
	CHECK(field_coil_init(&lev, lev_coil[0], lev_coil[1], lev_coil[2], lev_coil[3],
			      FIELD_RIG_COIL_NR, field_rig_coil_nz(lev_coil[2])) == 0);
	CHECK(field_coil_init(&cen, cen_coil[0], cen_coil[1], cen_coil[2], cen_coil[3],
			      FIELD_RIG_COIL_NR, field_rig_coil_nz(cen_coil[2])) == 0);
	CHECK(field_magnet_init_model(&ml, FIELD_MAGNET_SOLID, lev_mag[0], lev_mag[1], BR_T, 5) ==
	      0);
	CHECK(field_magnet_init_model(&mc, FIELD_MAGNET_SOLID, cen_mag[0], cen_mag[1], BR_T, 5) ==
	      0);
	/* each magnet facing its coil as in the rig, where the pair restores along the axis */
	const double u[3] = {0, 0, 1}, uc[3] = {0, 0, -1}, pl[3] = {0, 0, -0.015},
		     pc[3] = {0, 0, 0.009};
	double Kl[3][3], Kc[3][3];
	stiffness(&lev, &ml, pl, u, Kl);
	stiffness(&cen, &mc, pc, uc, Kc);
	printf("solid: K_la %.3f N/m/A (independent program: about 76.7), centering axial %.3f "
	       "N/m at 1 A (about 53.4)\n",
	       Kl[2][2], Kc[2][2]);
	CHECK_NEAR(Kl[2][2], 76.7, 0.1);
	CHECK_NEAR(Kc[2][2], 53.4, 0.1);
}

TEST(solid_magnet_refuses_bad_dimensions_and_quadratures)
{
	struct field_magnet mg;
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, BR_T, 0, 12) == MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, BR_T, 4, 2) == MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, BR_T, FIELD_MAX_QUAD + 1, 12) ==
	      MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, BR_T, 4, FIELD_MAX_FACE_ANGLES + 1) ==
	      MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, NAN, 0.01, BR_T, 4, 12) == MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, 0.01, INFINITY, BR_T, 4, 12) == MAGLEV_EINVAL);
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, -1.0, 4, 12) == MAGLEV_EINVAL);
	CHECK(field_magnet_init_model(&mg, FIELD_MAGNET_MODEL_COUNT, 0.01, 0.01, BR_T, 4) ==
	      MAGLEV_EINVAL);
	CHECK(field_magnet_init_model(&mg, FIELD_MAGNET_SOLID, 0.01, 0.01, BR_T,
				      FIELD_MAX_FACE_ANGLES / FIELD_SOLID_ANGLES_PER_R + 1) ==
	      MAGLEV_EINVAL);
	CHECK(strcmp(field_magnet_model_name(FIELD_MAGNET_SOLID), "solid") == 0);
	CHECK(strcmp(field_magnet_model_name(FIELD_MAGNET_DIPOLE_LINE), "dipole_line") == 0);
	CHECK(strcmp(field_magnet_model_name(FIELD_MAGNET_MODEL_COUNT), "?") == 0);
	/* the faces' weights sum to sigma pi R^2 */
	CHECK(field_magnet_init_solid(&mg, 0.01, 0.01, BR_T, 7, 21) == 0);
	double q = 0;
	for (int i = 0; i < mg.n_face_r; i++)
		q += mg.face_q_am[i] * mg.n_face_t;
	CHECK_NEAR(q, BR_T / FIELD_MU0 * MAGLEV_PI * 25e-6, 1e-12 * q);
}

static const struct test_case cases[] = {
	{"solid_on_the_axis_of_a_loop_is_the_flux_through_its_faces", test_solid_on_the_axis_of_a_loop_is_the_flux_through_its_faces},
	{"solid_matches_a_volume_integration_off_the_axis_and_tilted", test_solid_matches_a_volume_integration_off_the_axis_and_tilted},
	{"solid_tends_to_the_dipole_and_its_first_correction_far_away", test_solid_tends_to_the_dipole_and_its_first_correction_far_away},
	{"solid_face_quadrature_converges", test_solid_face_quadrature_converges},
	{"rig_coil_quadrature_converges_for_solid_magnets",
	 test_rig_coil_quadrature_converges_for_solid_magnets},
	{"solid_pair_obeys_earnshaw", test_solid_pair_obeys_earnshaw},
	{"coil_centre_field_is_the_thick_solenoid_closed_form", test_coil_centre_field_is_the_thick_solenoid_closed_form},
	{"solid_pair_stiffness_matches_the_independent_program", test_solid_pair_stiffness_matches_the_independent_program},
	{"solid_magnet_refuses_bad_dimensions_and_quadratures", test_solid_magnet_refuses_bad_dimensions_and_quadratures},
};
TEST_MAIN(cases)
