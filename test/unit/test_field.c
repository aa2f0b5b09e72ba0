/* test_field.c - coil fields and magnet forces from first principles: elliptic integrals,
 * the loop field against Biot-Savart, the solenoid on its axis against the corrected eq.
 * (7), div B = curl B = 0, Earnshaw, and the levitating pair against the weight. */
#include <string.h>

#include "maglev/field.h"
#include "maglev/linalg.h"
#include "testlib.h"

TEST(elliptic_integrals)
{
	double K, E;

	field_ellip_ke(0.0, &K, &E);
	CHECK_NEAR(K, MAGLEV_PI / 2, 1e-15);
	CHECK_NEAR(E, MAGLEV_PI / 2, 1e-15);
	field_ellip_ke(0.5, &K, &E); /* reference values, parameter m = k^2 = 0.5 */
	CHECK_NEAR(K, 1.8540746773013719, 1e-14);
	CHECK_NEAR(E, 1.3506438810476755, 1e-14);
	field_ellip_ke(0.99, &K, &E);
	CHECK_NEAR(K, 3.6956373629898747, 1e-13);
	CHECK_NEAR(E, 1.0159935450252240, 1e-13);
}

/* Biot-Savart by brute force: the loop cut into n straight elements. */
static void biot_savart(double a, double I, const double p[3], int n, double b[3])
{
	memset(b, 0, 3 * sizeof(double));
	for (int k = 0; k < n; k++) {
		double t0 = 2 * MAGLEV_PI * k / n, t1 = 2 * MAGLEV_PI * (k + 1) / n;
		double tm = 0.5 * (t0 + t1);
		double dl[3] = {a * (cos(t1) - cos(t0)), a * (sin(t1) - sin(t0)), 0};
		double r[3] = {p[0] - a * cos(tm), p[1] - a * sin(tm), p[2]};
		double rn = la_norm3(r), c[3];
		la_cross(dl, r, c);
		for (int i = 0; i < 3; i++)
			b[i] += FIELD_MU0 * I / (4 * MAGLEV_PI) * c[i] / (rn * rn * rn);
	}
}

TEST(loop_field_matches_biot_savart)
{
	const double a = 0.01, I = 2.0;
	const double pts[][3] = {{0.003, 0, 0.002}, {0.015, 0, -0.004}, {0.002, 0.002, 0.009},
				 {1e-8, 0, 0.005}, {0, 0, 0}, {0.0099, 0, 0.0005}};

	for (size_t k = 0; k < sizeof(pts) / sizeof(pts[0]); k++) {
		double bs[3], br, bz;
		const double *p = pts[k];
		double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
		biot_savart(a, I, p, 200000, bs);
		field_loop(a, I, rho, p[2], &br, &bz);
		double scale = la_norm3(bs);
		CHECK_NEAR(bz, bs[2], 1e-6 * scale);
		double brho_bs = rho > 0 ? (bs[0] * p[0] + bs[1] * p[1]) / rho : 0.0;
		CHECK_NEAR(br, brho_bs, 1e-6 * scale);
	}
	/* the centre of the loop: mu0 I / 2a */
	double br, bz;
	field_loop(a, I, 0.0, 0.0, &br, &bz);
	CHECK_NEAR(bz, FIELD_MU0 * I / (2 * a), 1e-15);
	CHECK_NEAR(br, 0.0, 0.0);
}

/* The on-axis field of a thick solenoid by brute force: the thin solenoid of radius r
 * gives mu0 n I / 2 ((z + l/2) / sqrt((z + l/2)^2 + r^2) - (z - l/2) / sqrt(...)), here
 * summed over the radius by the midpoint rule (no logarithm, no Gauss-Legendre). */
static double axis_bz_brute(double r1, double r2, double l, double turns, double I, double z)
{
	const int n = 20000;
	const double dr = (r2 - r1) / n, per_m2 = turns * I / ((r2 - r1) * l); /* A/m^2 */
	double s = 0.0;
	for (int k = 0; k < n; k++) {
		const double r = r1 + (k + 0.5) * dr, up = z + 0.5 * l, dn = z - 0.5 * l;
		s += 0.5 * FIELD_MU0 * per_m2 * dr *
		     (up / sqrt(up * up + r * r) - dn / sqrt(dn * dn + r * r));
	}
	return s;
}

TEST(solenoid_on_axis_matches_corrected_eq_7)
{
	struct field_coil lev, cen;
	const double zs[] = {-0.015, 0.0, 0.010, 0.030, -0.050};

	/* the paper's levitating and centering coils */
	CHECK(field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 8, 24) == 0);
	CHECK(field_coil_init(&cen, 0.008, 0.018, 0.010, 1000, 8, 12) == 0);
	for (size_t k = 0; k < sizeof(zs) / sizeof(zs[0]); k++) {
		double p[3] = {0, 0, zs[k]}, b[3];
		field_coil_b(&lev, 1.0, p, b);
		double ref = field_coil_axis_bz_eq7(&lev, 1.0, zs[k]);
		CHECK_NEAR(b[2], ref, 1e-7 * fabs(ref));
		CHECK_NEAR(b[0], 0.0, 0.0);
		p[2] = 0.5 * zs[k] + 0.009; /* a centering magnet sits 9 mm from its coil */
		field_coil_b(&cen, 1.0, p, b);
		ref = field_coil_axis_bz_eq7(&cen, 1.0, p[2]);
		CHECK_NEAR(b[2], ref, 1e-7 * fabs(ref));
	}
	/* eq. (7) itself against the brute-force sum of thin solenoids, inside and outside */
	for (size_t k = 0; k < sizeof(zs) / sizeof(zs[0]); k++) {
		const double ref = axis_bz_brute(0.0075, 0.015, 0.040, 960, 1.0, zs[k]);
		CHECK_NEAR(field_coil_axis_bz_eq7(&lev, 1.0, zs[k]), ref, 1e-8 * fabs(ref));
		const double rc = axis_bz_brute(0.004, 0.009, 0.010, 1000, 1.0, zs[k] + 0.009);
		CHECK_NEAR(field_coil_axis_bz_eq7(&cen, 1.0, zs[k] + 0.009), rc, 1e-8 * fabs(rc));
	}
	/* the corrected eq. (7) is symmetric in z; the misprinted one (l + 2z twice) is not */
	CHECK_NEAR(field_coil_axis_bz_eq7(&lev, 1.0, 0.012),
		   field_coil_axis_bz_eq7(&lev, 1.0, -0.012), 1e-15);
}

TEST(div_b_and_curl_b_vanish_off_the_winding)
{
	struct field_coil lev;
	const double pts[][3] = {{0.002, 0.001, -0.015}, {0.004, -0.003, 0.0},
				 {0.02, 0.01, 0.03}, {0.0, 0.005, 0.025}};

	CHECK(field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 8, 24) == 0);
	for (size_t k = 0; k < sizeof(pts) / sizeof(pts[0]); k++) {
		double b[3], G[3][3], norm = 0.0;
		field_coil_grad(&lev, 1.0, pts[k], 0.0, b, G);
		for (int i = 0; i < 3; i++)
			for (int j = 0; j < 3; j++)
				norm += G[i][j] * G[i][j];
		norm = sqrt(norm);
		CHECK(norm > 0.0);
		CHECK_NEAR(G[0][0] + G[1][1] + G[2][2], 0.0, 1e-6 * norm);
		CHECK_NEAR(G[0][1], G[1][0], 1e-6 * norm);
		CHECK_NEAR(G[0][2], G[2][0], 1e-6 * norm);
		CHECK_NEAR(G[1][2], G[2][1], 1e-6 * norm);
	}
}

/* Translational stiffness K_ij = -dF_i/dx_j of a magnet (axis +z) at p in coil c. */
static void stiffness(const struct field_coil *c, const struct field_magnet *mg,
		      const double p[3], double K[3][3])
{
	const double u[3] = {0, 0, 1}, h = 2e-5;

	for (int j = 0; j < 3; j++) {
		double pp[3], pm[3], fp[3], fm[3], tp[3], tm[3];
		memcpy(pp, p, sizeof(pp));
		memcpy(pm, p, sizeof(pm));
		pp[j] += h;
		pm[j] -= h;
		field_magnet_wrench(c, 1.0, mg, pp, u, fp, tp);
		field_magnet_wrench(c, 1.0, mg, pm, u, fm, tm);
		for (int i = 0; i < 3; i++)
			K[i][j] = -(fp[i] - fm[i]) / (2 * h);
	}
}

TEST(earnshaw_one_pair_has_zero_trace_and_radial_is_minus_half_axial)
{
	struct field_coil lev;
	struct field_magnet dip, layers;
	double p[3] = {0, 0, -0.015}, K[3][3];

	CHECK(field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 8, 24) == 0);
	CHECK(field_magnet_init(&dip, 0.010, 0.010, 1.15, 1) == 0);
	CHECK(field_magnet_init(&layers, 0.010, 0.010, 1.15, 8) == 0);
	const struct field_magnet *mags[2] = {&dip, &layers};
	for (int k = 0; k < 2; k++) {
		stiffness(&lev, mags[k], p, K);
		double ka = K[2][2];
		CHECK(ka > 0.0); /* restoring along the axis inside the bore (the paper's push) */
		CHECK_NEAR(K[0][0] + K[1][1] + K[2][2], 0.0, 1e-4 * fabs(ka));
		CHECK_NEAR(K[0][0], -0.5 * ka, 1e-4 * fabs(ka));
		CHECK_NEAR(K[1][1], -0.5 * ka, 1e-4 * fabs(ka));
		printf("levitating pair, %d layer(s): K_axial %.2f N/m, K_radial %.2f N/m per A "
		       "(Table 3 at 0.9 A: %.1f and %.1f)\n",
		       mags[k]->n_layers, ka, K[0][0], 57.1 / 0.9, -16.5 / 0.9);
	}
	/* off the axis too (any point off the winding) */
	double q[3] = {0.001, -0.0007, -0.014};
	stiffness(&lev, &dip, q, K);
	CHECK_NEAR(K[0][0] + K[1][1] + K[2][2], 0.0, 1e-4 * fabs(K[2][2]));
}

/* The levitating pair at the paper's operating point (0.9 A, magnet 15 mm below the coil
 * centre; 10 mm magnet, 960 turns as in config/rig.yaml) with the magnet as a line of 8
 * dipoles, the plant's former default (issue 15's independent program, run with this
 * approximation, reproduced the project to 0.1 %: K_la 63.7 N/m per ampere, 57.3 N/m at
 * 0.9 A, against Table 3's 57.1: the near-match is the approximation's). Off the axis, the
 * radial force is Earnshaw's: F_x = +K_la/2 dx, pushing out. The force is linear in the
 * current. */
TEST(levitating_pair_as_a_dipole_line)
{
	struct field_coil lev;
	struct field_magnet mg;
	const double p[3] = {0, 0, -0.015}, u[3] = {0, 0, 1};
	double f[3], t[3], K[3][3];

	CHECK(field_coil_init(&lev, 0.015, 0.030, 0.040, 960, 8, 24) == 0);
	CHECK(field_magnet_init(&mg, 0.010, 0.010, 1.15, 8) == 0);
	field_magnet_wrench(&lev, 0.9, &mg, p, u, f, t);
	stiffness(&lev, &mg, p, K);
	double ka = 0.9 * K[2][2], kr = 0.9 * K[0][0]; /* stiffness() is per ampere */
	double weight = 0.22 * 9.80665;
	printf("dipole line, at 0.9 A: K_axial %.3f N/m (%.3f N/m/A; Table 3 K_la 57.1), "
	       "K_radial %.2f N/m (Table 3 K_lr -16.5), force %.4f N = %.3f N/A (Table 3 K_lai "
	       "0.79); four lift %.3f N = %.3f x the weight\n",
	       ka, K[2][2], kr, f[2], f[2] / 0.9, 4 * f[2], 4 * f[2] / weight);
	CHECK_NEAR(K[2][2], 63.7, 0.05);
	CHECK_NEAR(ka, 57.3, 0.05);
	CHECK_NEAR(kr, -0.5 * ka, 1e-4 * ka);
	/* 0.1 mm off the axis: the radial force pushes out, as K_la / 2 says (to the
	 * curvature of the field over 0.1 mm, 1e-3) */
	const double dx = 1e-4, q[3] = {dx, 0, -0.015};
	double fq[3];
	field_magnet_wrench(&lev, 0.9, &mg, q, u, fq, t);
	printf("0.1 mm off the axis: F_x %.4e N, K_la / 2 dx %.4e N\n", fq[0], 0.5 * ka * dx);
	CHECK_NEAR(fq[0], 0.5 * ka * dx, 1e-3 * 0.5 * ka * dx);
	CHECK(fabs(fq[1]) < 1e-6 * fabs(fq[0]));
	/* the force is linear in the current */
	double f2[3];
	field_magnet_wrench(&lev, 1.8, &mg, p, u, f2, t);
	CHECK_NEAR(f2[2], 2 * f[2], 1e-9 * f[2]);
}

/* The winding's quadrature converges: the field and gradient with nr x nz nodes against
 * 16 x 32 nodes, at the magnets' places (the own magnet of a centering coil, 9 mm on the
 * axis; one 1 mm off the outer surface, the nearest a neighbour comes), with 6 x 16 well
 * converged for this 10 mm coil (the rig's for it; the 40 mm levitating coil gets 6 x 64:
 * test_magnet's rig_coil_quadrature_converges_for_solid_magnets). */
TEST(winding_quadrature_converges)
{
	const int nr[4] = {2, 3, 6, 10}, nz[4] = {4, 8, 16, 24};
	const double pts[2][3] = {{0.0, 0.0, 0.009}, {0.010, 0.0, 0.002}};
	struct field_coil ref, c;
	double b_ref[3], G_ref[3][3], b[3], G[3][3];

	CHECK(field_coil_init(&ref, 0.008, 0.018, 0.010, 1000, 16, 32) == 0);
	for (int p = 0; p < 2; p++) {
		double prev = INFINITY;
		field_coil_grad(&ref, 1.0, pts[p], 0.0, b_ref, G_ref);
		double scale = la_norm3(b_ref);
		for (int q = 0; q < 4; q++) {
			CHECK(field_coil_init(&c, 0.008, 0.018, 0.010, 1000, nr[q], nz[q]) == 0);
			field_coil_grad(&c, 1.0, pts[p], 0.0, b, G);
			double e = 0.0, eg = 0.0, gscale = 0.0;
			for (int i = 0; i < 3; i++)
				for (int j = 0; j < 3; j++)
					gscale = fmax(gscale, fabs(G_ref[i][j]));
			for (int i = 0; i < 3; i++) {
				e = fmax(e, fabs(b[i] - b_ref[i]) / scale);
				for (int j = 0; j < 3; j++)
					eg = fmax(eg, fabs(G[i][j] - G_ref[i][j]) / gscale);
			}
			printf("point %d, %2d x %2d nodes: relative error of B %.2e, of grad B %.2e\n",
			       p, nr[q], nz[q], e, eg);
			CHECK(e < prev || e < 1e-12); /* each refinement helps */
			prev = e;
			if (nr[q] == 6) { /* the rig's for this coil; the forces come from grad B */
				CHECK(e < (p == 0 ? 1e-7 : 1e-3));
				CHECK(eg < (p == 0 ? 1e-6 : 1e-2));
			}
		}
	}
}

TEST(a_point_on_a_filament_gives_no_nan)
{
	double br, bz, b[3];
	struct field_coil c;

	field_loop(0.005, 1.0, 0.005, 0.0, &br, &bz);
	CHECK(br == 0.0 && bz == 0.0);
	field_loop(0.005, 1.0, 0.005 + 1e-6, 0.0, &br, &bz); /* 1 um off: finite and large */
	CHECK(isfinite(br) && isfinite(bz) && fabs(bz) > 0.1);
	/* a solenoid's quadrature node, hit exactly */
	CHECK(field_coil_init(&c, 0.008, 0.018, 0.010, 1000, 6, 16) == 0);
	double p[3] = {c.r_m[2], 0.0, c.z_m[5]};
	field_coil_b(&c, 1.0, p, b);
	CHECK(isfinite(b[0]) && isfinite(b[1]) && isfinite(b[2]));
}

static const struct test_case cases[] = {
	{"winding_quadrature_converges", test_winding_quadrature_converges},
	{"a_point_on_a_filament_gives_no_nan", test_a_point_on_a_filament_gives_no_nan},
	{"elliptic_integrals", test_elliptic_integrals},
	{"loop_field_matches_biot_savart", test_loop_field_matches_biot_savart},
	{"solenoid_on_axis_matches_corrected_eq_7", test_solenoid_on_axis_matches_corrected_eq_7},
	{"div_b_and_curl_b_vanish_off_the_winding", test_div_b_and_curl_b_vanish_off_the_winding},
	{"earnshaw_one_pair_has_zero_trace_and_radial_is_minus_half_axial",
	 test_earnshaw_one_pair_has_zero_trace_and_radial_is_minus_half_axial},
	{"levitating_pair_as_a_dipole_line", test_levitating_pair_as_a_dipole_line},
};
TEST_MAIN(cases)
