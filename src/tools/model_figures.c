/* model_figures.c - maglev_model's files: the paper's force curves (Figs. 5-8) and the
 * free-vibration experiment (Fig. 10), each as CSV (SI units, a header row) and as a PNG
 * drawn by gnuplot (Debian: gnuplot-nox) from a script written next to it. */
#define _POSIX_C_SOURCE 200809L
#include "model_figures.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "maglev/field.h"
#include "maglev/field_rig.h"
#include "maglev/freevib.h"
#include "maglev/linalg.h"

#define MU0 (4e-7 * MAGLEV_PI)

/* The PNG of name.csv: columns 2.. against column 1 (scaled by xscale for the axis). */
static int plot(const char *dir, const char *name, const char *title, const char *xlabel,
		double xscale, const char *ylabel, int ncols, const char *extra)
{
	char path[1200], cmd[2600];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s.gp", dir, name);
	f = fopen(path, "w");
	if (!f)
		return -1;
	fprintf(f, "# %s.png from %s.csv (written by maglev_model)\n", name, name);
	fprintf(f, "set datafile separator ','\nset terminal pngcairo size 960,600 noenhanced\n");
	fprintf(f, "set output '%s/%s.png'\nset title \"%s\"\n", dir, name, title);
	fprintf(f, "set xlabel \"%s\"\nset ylabel \"%s\"\nset grid\nset key outside right\n",
		xlabel, ylabel);
	if (extra)
		fprintf(f, "%s\n", extra);
	fprintf(f, "plot for [i=2:%d] '%s/%s.csv' using ($1*%g):i with lines lw 2 "
		   "title columnhead(i)\n",
		ncols, dir, name, xscale);
	fclose(f);
	snprintf(cmd, sizeof(cmd), "gnuplot '%s' 2>&1", path);
	if (system(cmd) != 0) {
		fprintf(stderr, "maglev_model: gnuplot failed on %s (is gnuplot-nox installed?)\n",
			path);
		return -1;
	}
	return 0;
}

int model_plot(const char *dir, const char *name, const char *title, const char *xlabel,
	       double xscale, const char *ylabel, int ncols, const char *extra)
{
	return plot(dir, name, title, xlabel, xscale, ylabel, ncols, extra);
}

static FILE *open_csv(const char *dir, const char *name)
{
	char path[1200];

	snprintf(path, sizeof(path), "%s/%s.csv", dir, name);
	FILE *f = fopen(path, "w");
	if (!f)
		fprintf(stderr, "maglev_model: cannot write %s\n", path);
	return f;
}

/* The magnets of Figs. 6-8: the plant's model (sim/field_magnet) and its nodes or layers. */
static enum field_magnet_model fig_model = FIELD_MAGNET_SOLID;
static int fig_nodes = 5;

static int init_magnet(struct field_magnet *mg, double d_m, double l_m, double br_t)
{
	return field_magnet_init_model(mg, fig_model, d_m, l_m, br_t, fig_nodes);
}

/* Axial (or radial, x) force on a magnet at (x, 0, z) of the coil's frame, axis +z. */
static double pair_force(const struct field_coil *c, double current_a,
			 const struct field_magnet *mg, double x_m, double z_m, int component)
{
	double p[3] = {x_m, 0.0, z_m}, u[3] = {0.0, 0.0, 1.0}, f[3], t[3];

	field_magnet_wrench(c, current_a, mg, p, u, f, t);
	return f[component];
}

/* Fig. 5: a solenoid of constant volume (the centering coil's) and 800 turns, a dipole of
 * 0.0309 A m^2 on the axis at z = 0.5 l .. 1.1 l from its centre, 1 A: F_z against D for
 * d = 4, 8, 12 mm. */
static int fig5(const char *dir)
{
	const double ds[3] = {0.004, 0.008, 0.012}, zl[4] = {0.5, 0.7, 0.9, 1.1};
	const double v0 = (0.018 * 0.018 - 0.008 * 0.008) * 0.010; /* (D^2 - d^2) l, m^3 */
	struct field_magnet mg = {.moment_am2 = 0.0309, .n_layers = 1};
	FILE *f = open_csv(dir, "fig5_axial_force_vs_solenoid");

	if (!f)
		return -1;
	fprintf(f, "D_m");
	for (int i = 0; i < 3; i++)
		for (int k = 0; k < 4; k++)
			fprintf(f, ",F_z_N d=%.0fmm z=%.1fl", ds[i] * 1e3, zl[k]);
	fprintf(f, "\n");
	for (double D = 0.014; D <= 0.0301; D += 0.0005) {
		fprintf(f, "%.4f", D);
		for (int i = 0; i < 3; i++) {
			struct field_coil c;
			double l = v0 / (D * D - ds[i] * ds[i]);
			if (field_coil_init(&c, ds[i], D, l, 800, FIELD_RIG_COIL_NR, field_rig_coil_nz(l))) {
				fclose(f);
				return -1;
			}
			for (int k = 0; k < 4; k++)
				fprintf(f, ",%.6g", pair_force(&c, 1.0, &mg, 0.0, zl[k] * l, 2));
		}
		fprintf(f, "\n");
	}
	fclose(f);
	return plot(dir, "fig5_axial_force_vs_solenoid",
		    "Fig. 5: axial force, constant solenoid volume, N = 800, m_z = 0.0309 A m^2, 1 A",
		    "outer diameter D (mm)", 1e3, "F_z (N)", 13, NULL);
}

/* Figs. 6 and 7: axial force along the axis against the magnet centre's z, (a) for magnet
 * lengths, (b) for currents. */
static int axial_curves(const char *dir, const char *name, const char *title, double d_in,
			double d_out, double len, double turns, double mag_d, double br,
			const double *lengths, int n_len, double len_b, const double *currents,
			int n_cur, double z_lo, double z_hi, double polarity)
{
	struct field_coil c;
	struct field_magnet mg[8];
	char csv[256], ttl[256];

	if (field_coil_init(&c, d_in, d_out, len, turns, FIELD_RIG_COIL_NR, field_rig_coil_nz(len)))
		return -1;
	for (int part = 0; part < 2; part++) {
		int n = part == 0 ? n_len : n_cur;
		snprintf(csv, sizeof(csv), "%s_%s", name, part == 0 ? "a_lengths" : "b_currents");
		FILE *f = open_csv(dir, csv);
		if (!f)
			return -1;
		fprintf(f, "z_m");
		for (int i = 0; i < n; i++) {
			double lm = part == 0 ? lengths[i] : len_b;
			if (init_magnet(&mg[i], mag_d, lm, br)) {
				fclose(f);
				return -1;
			}
			if (part == 0)
				fprintf(f, ",F_z_N l_m=%.0fmm", lm * 1e3);
			else
				fprintf(f, ",F_z_N i=%.2fA", currents[i]);
		}
		fprintf(f, "\n");
		for (double z = z_lo; z <= z_hi + 1e-12; z += 2.5e-4) {
			fprintf(f, "%.5f", z);
			for (int i = 0; i < n; i++)
				fprintf(f, ",%.6g",
					pair_force(&c, polarity * (part == 0 ? 1.0 : currents[i]),
						   &mg[i], 0.0, z, 2));
			fprintf(f, "\n");
		}
		fclose(f);
		snprintf(ttl, sizeof(ttl), "%s (%s)", title,
			 part == 0 ? "a: magnet lengths, 1 A" : "b: currents");
		if (plot(dir, csv, ttl, "magnet centre z from the coil centre (mm)", 1e3, "F_z (N)",
			 n + 1, NULL))
			return -1;
	}
	return 0;
}

/* Fig. 8: radial force on the levitating magnet inside the air core against the radial
 * offset, (a) for z positions at 1 A, (b) for currents at z = -15 mm. */
static int fig8(const char *dir, const struct rig_kind_params *lev, double br)
{
	const double zs[4] = {-0.010, -0.015, -0.020, -0.025}, is[4] = {0.5, 1.0, 1.5, 2.0};
	struct field_coil c;
	struct field_magnet mg;

	if (field_coil_init(&c, lev->coil_inner_d_m, lev->coil_outer_d_m, lev->coil_length_m,
			    1000, FIELD_RIG_COIL_NR, field_rig_coil_nz(lev->coil_length_m)) ||
	    init_magnet(&mg, lev->magnet_d_m, lev->magnet_length_m, br))
		return -1;
	for (int part = 0; part < 2; part++) {
		const char *name = part == 0 ? "fig8_radial_force_a_z" : "fig8_radial_force_b_currents";
		FILE *f = open_csv(dir, name);
		if (!f)
			return -1;
		fprintf(f, "r_m");
		for (int i = 0; i < 4; i++) {
			if (part == 0)
				fprintf(f, ",F_r_N z=%.0fmm", zs[i] * 1e3);
			else
				fprintf(f, ",F_r_N i=%.1fA", is[i]);
		}
		fprintf(f, "\n");
		for (double r = 0.0; r <= 0.002 + 1e-12; r += 5e-5) {
			fprintf(f, "%.5f", r);
			for (int i = 0; i < 4; i++)
				fprintf(f, ",%.6g",
					pair_force(&c, part == 0 ? 1.0 : is[i], &mg, r,
						   part == 0 ? zs[i] : -0.015, 0));
			fprintf(f, "\n");
		}
		fclose(f);
		if (plot(dir, name,
			 part == 0 ? "Fig. 8 (a): radial force inside the levitating coil, 1 A"
				   : "Fig. 8 (b): radial force inside the levitating coil, z = -15 mm",
			 "radial offset (mm)", 1e3, "F_r (N, outward > 0)", 5, NULL))
			return -1;
	}
	return 0;
}

int model_write_force_figures(const char *dir, const struct rig *rig,
			      enum field_magnet_model model, int n)
{
	fig_model = model;
	fig_nodes = n;
	/* the directory goes into gnuplot scripts and a shell command between quotes */
	if (strchr(dir, '\'') || strchr(dir, '"') || strchr(dir, '\\')) {
		fprintf(stderr, "maglev_model: --out %s: no quotes or backslashes, please\n", dir);
		return -1;
	}
	const struct rig_kind_params *cen = &rig->params.kind[RIG_CENTERING];
	const struct rig_kind_params *lev = &rig->params.kind[RIG_LEVITATING];
	const double cen_len[6] = {0.001, 0.002, 0.003, 0.004, 0.005, 0.006};
	const double lev_len[5] = {0.002, 0.004, 0.006, 0.008, 0.010};
	const double cur[4] = {0.5, 1.0, 1.5, 2.0};
	double br = rig->params.magnet_br_t;

	if (fig5(dir))
		return -1;
	/* the paper's figures use N = 1000 for both coils; each magnet faces its coil as in
	 * the rig, where both pairs push (polarity: the current's sign against the magnet's
	 * +z magnetisation) */
	if (axial_curves(dir, "fig6_centering_force",
			 "Fig. 6: centering coil 18/8/10 mm, N = 1000, magnet 4 mm diameter",
			 cen->coil_inner_d_m, cen->coil_outer_d_m, cen->coil_length_m, 1000,
			 cen->magnet_d_m, br, cen_len, 6, cen->magnet_length_m, cur, 4, 0.0, 0.025,
			 -1.0))
		return -1;
	if (axial_curves(dir, "fig7_levitating_force",
			 "Fig. 7: levitating coil 30/15/40 mm, N = 1000, magnet 10 mm diameter",
			 lev->coil_inner_d_m, lev->coil_outer_d_m, lev->coil_length_m, 1000,
			 lev->magnet_d_m, br, lev_len, 5, lev->magnet_length_m, cur, 4, -0.045, 0.0,
			 1.0))
		return -1;
	return fig8(dir, lev, br);
}

/* ---- Fig. 10: free vibration with only the unstable modes under feedback -------------- */

int model_free_vibration(const char *dir, const char *name, struct hw_sim *sim,
			 const struct rig *rig, int axis, double amplitude,
			 struct model_freevib *out)
{
	const struct lin_model *m = &sim->plant->lin;
	double lam[AX_COUNT], V[AX_COUNT][AX_COUNT], P[MAGLEV_MAX_COILS * AX_COUNT];
	double sq[AX_COUNT], B[AX_COUNT * MAGLEV_MAX_COILS];
	const double period = sim->period_s, t_end = 4.0;
	const int n = (int)(t_end / period + 0.5);

	memset(out, 0, sizeof(*out));
	model_mode_eigenvalues(m, lam, V);
	for (int a = 0; a < AX_COUNT; a++)
		sq[a] = sqrt(m->inertia[a]);
	for (int a = 0; a < AX_COUNT; a++)
		for (int j = 0; j < rig->n_coils; j++)
			B[a * rig->n_coils + j] = m->B[a][j];
	if (la_pinv_right(AX_COUNT, rig->n_coils, B, P))
		return -1;
	for (int i = 0; i < AX_COUNT; i++)
		if (lam[i] < 0)
			out->unstable_mask |= 1u << i;
	/* the released axis must lie in the stable modes: the dominant mode of that axis */
	int mode = 0;
	for (int i = 1; i < AX_COUNT; i++)
		if (fabs(V[axis][i]) > fabs(V[axis][mode]))
			mode = i;
	out->mode_lambda = lam[mode];
	if (lam[mode] <= 0) {
		out->released_unstable = true;
		return 0;
	}
	out->model_f_hz = sqrt(lam[mode]) / (2 * MAGLEV_PI);

	/* start: hold at the origin with the bias, displaced along the released mode so that
	 * the axis is off by the amplitude */
	double q[AX_COUNT], v[AX_COUNT] = {0}, shape[AX_COUNT];
	for (int a = 0; a < AX_COUNT; a++)
		shape[a] = V[a][mode] / sq[a];
	for (int a = 0; a < AX_COUNT; a++)
		q[a] = amplitude * shape[a] / shape[axis];
	plant_set_state(sim->plant, q, v);
	hw_sim_set_currents(sim, m->bias_a);

	char path[1200];
	snprintf(path, sizeof(path), "%s/%s.csv", dir, name);
	FILE *f = fopen(path, "w");
	double *t_s = malloc(sizeof(double) * (size_t)n), *x = malloc(sizeof(double) * (size_t)n);
	if (!f || !t_s || !x) {
		if (f)
			fclose(f);
		free(t_s);
		free(x);
		return -1;
	}
	fprintf(f, "t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad\n");
	/* modal PD on the unstable modes only: each one placed at 8 Hz, damping ratio 0.7 */
	const double wc = 2 * MAGLEV_PI * 8.0, zc = 0.7;
	for (int k = 0; k < n; k++) {
		double eta[AX_COUNT] = {0}, deta[AX_COUNT] = {0}, force[AX_COUNT] = {0};
		struct hw_command cmd = {.n_coils = rig->n_coils, .enable = true};
		plant_state(sim->plant, q, v);
		t_s[k] = k * period;
		x[k] = q[axis];
		fprintf(f, "%.5f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t_s[k], q[0], q[1], q[2], q[3],
			q[4], q[5]);
		for (int i = 0; i < AX_COUNT; i++) {
			if (lam[i] >= 0)
				continue;
			for (int a = 0; a < AX_COUNT; a++) {
				eta[i] += V[a][i] * sq[a] * q[a];
				deta[i] += V[a][i] * sq[a] * v[a];
			}
			double u = -(wc * wc - lam[i]) * eta[i] - 2 * zc * wc * deta[i];
			for (int a = 0; a < AX_COUNT; a++)
				force[a] += sq[a] * V[a][i] * u;
		}
		for (int j = 0; j < rig->n_coils; j++) {
			double di = 0.0;
			for (int a = 0; a < AX_COUNT; a++)
				di += P[j * AX_COUNT + a] * force[a];
			cmd.current_a[j] = m->bias_a[j] + di;
		}
		hw_write(&sim->hw, &cmd);
	}
	fclose(f);
	struct freevib_result r;
	int rc = freevib_estimate(t_s, x, (size_t)n, m->inertia[axis], 0.0, &r); /* no noise */
	free(t_s);
	free(x);
	if (rc)
		return -1;
	out->f_hz = r.f_natural_hz;
	out->zeta = r.zeta;
	out->damping = r.damping;
	out->decrement = r.decrement;
	char title[256];
	snprintf(title, sizeof(title),
		 "Fig. 10: free vibration of %s (%s); log decrement: %.3f Hz, zeta %.4f",
		 maglev_axis_name(axis), name, r.f_natural_hz, r.zeta);
	/* every pose column against time */
	return plot(dir, name, title, "t (s)", 1.0, "m or rad", 7, "set key autotitle columnhead");
}
