/* maglev_model.c - the rig's model side by side with the paper (issue 3): Table 3's
 * constants computed from the coil and magnet geometry, the coefficients of (48)-(53),
 * each mode's frequency or growth rate, the weight balance and the Earnshaw check, for the
 * paper model and the first-principles field model; with --out, the paper's force curves
 * (Figs. 5-8) and its free-vibration experiment (Fig. 10) on both simulated plants, as CSV
 * and PNG (gnuplot), with the frequencies and damping by logarithmic decrement.
 *
 *   maglev_model [SOURCE_DIR] [--out DIR]    (maglev_model --help: every option)
 *
 * SOURCE_DIR (default: the current directory) holds urdf/ and config/; DIR is made, with
 * its parents, when missing.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "maglev/field_rig.h"
#include "maglev/params.h"
#include "maglev/rig_urdf.h"
#include "maglev/winding.h"
#include "cli.h"
#include "model_figures.h"

static struct rig rig;
/* the field model twice: each magnet as a line of dipoles (the paper's method) and as a
 * solid cylinder (issue 15) */
static struct field_rig fr, frs;
static struct lin_model pm, fm, fms;
static struct sim_config simcfg;
static struct plant_config plantcfg;

static int load(const char *dir, char *err, size_t errlen)
{
	static struct rig_frame frames[RIG_URDF_MAX_FRAMES];
	static struct params_store st;
	struct rig_params rp;
	struct rig_body body;
	struct param_source src;
	char path[1024];
	int n, rc;

	snprintf(path, sizeof(path), "%s/urdf/maglev.urdf", dir);
	rc = rig_urdf_parse_file(path, frames, RIG_URDF_MAX_FRAMES, &n, &body, err, errlen);
	if (rc)
		return rc;
	rc = params_store_load_package(&st, dir, err, errlen);
	if (rc)
		return rc;
	src = params_store_source(&st);
	rc = params_load(&rig_param_table, &rp, &src, err, errlen);
	if (!rc)
		rc = params_load(&hw_sim_param_table, &simcfg, &src, err, errlen);
	if (!rc)
		rc = params_load(&plant_param_table, &plantcfg, &src, err, errlen);
	if (rc)
		return rc;
	return rig_build(&rig, frames, n, &body, &rp, err, errlen);
}

/* One coil-magnet pair of a kind at its nominal relative position and current: force
 * along the axis per ampere, axial and radial stiffness (restoring positive). */
static void pair_constants(const struct field_rig *f, enum rig_coil_kind kind, double current_a,
			   double *k_force, double *k_axial, double *k_radial)
{
	int j = 0;
	while (j < rig.n_coils && rig.coil[j].kind != kind)
		j++;
	const struct rig_coil *c = &rig.coil[j];
	const double(*Rc)[3] = f->coil_R[j];
	double d[3], p[3], u[3], t[3];
	for (int i = 0; i < 3; i++)
		d[i] = c->magnet_pos_m[i] - c->pos_m[i];
	for (int i = 0; i < 3; i++) {
		p[i] = Rc[0][i] * d[0] + Rc[1][i] * d[1] + Rc[2][i] * d[2];
		u[i] = Rc[0][i] * c->magnet_axis[0] + Rc[1][i] * c->magnet_axis[1] +
		       Rc[2][i] * c->magnet_axis[2];
	}
	double fz[3];
	field_magnet_wrench(&f->coil[kind], 1.0, &f->magnet[kind], p, u, fz, t);
	*k_force = fz[2];
	const double h = 2e-5;
	double fp[3], fm_[3];
	for (int ax = 0; ax < 2; ax++) {
		double pp[3] = {p[0], p[1], p[2]}, pm_[3] = {p[0], p[1], p[2]};
		int i = ax == 0 ? 2 : 0;
		pp[i] += h;
		pm_[i] -= h;
		field_magnet_wrench(&f->coil[kind], current_a, &f->magnet[kind], pp, u, fp, t);
		field_magnet_wrench(&f->coil[kind], current_a, &f->magnet[kind], pm_, u, fm_, t);
		double k = -(fp[i] - fm_[i]) / (2 * h);
		if (ax == 0)
			*k_axial = k;
		else
			*k_radial = -k; /* the paper's K_r destabilises: report its sign that way */
	}
}

static void modes(const char *name, const struct lin_model *m)
{
	double lam[AX_COUNT], V[AX_COUNT][AX_COUNT];

	model_mode_eigenvalues(m, lam, V);
	printf("\n%s model: modes (largest component of each shape)\n", name);
	for (int i = 0; i < AX_COUNT; i++) {
		int big = 0;
		for (int k = 1; k < AX_COUNT; k++)
			if (fabs(V[k][i]) > fabs(V[big][i]))
				big = k;
		if (lam[i] < 0)
			printf("  %-6s unstable, grows at %8.3f /s\n", maglev_axis_name(big),
			       sqrt(-lam[i]));
		else
			printf("  %-6s vibrates at     %8.3f Hz\n", maglev_axis_name(big),
			       sqrt(lam[i]) / (2 * MAGLEV_PI));
	}
}

/* Fig. 10 on one plant: release each of `axes` from its amplitude and compare. */
static int free_vibration(const char *out, int plant, const int *axes, int n_axes)
{
	static struct plant pl;
	static struct hw_sim sim;
	char err[256], name[64];
	struct sim_config sc = simcfg;
	struct plant_config pc = plantcfg;
	const char *pname = plant_kind_name(plant);

	pc.kind = plant;
	sc.noise_scale = 0.0;
	if (plant_open(&pl, &rig, &pc, err, sizeof(err))) {
		fprintf(stderr, "maglev_model: %s plant: %s\n", pname, err);
		return -1;
	}
	if (hw_sim_open(&sim, &pl, &sc, 1e-3, err, sizeof(err))) {
		fprintf(stderr, "maglev_model: %s plant: %s\n", pname, err);
		plant_close(&pl);
		return -1;
	}
	printf("\nFree vibration (Fig. 10), %s plant: the unstable modes under feedback, the "
	       "axis released\n", pname);
	for (int i = 0; i < n_axes; i++) {
		int a = axes[i];
		double amp = a < 3 ? 0.5e-3 : 0.005; /* 0.5 mm or 5 mrad */
		struct model_freevib r;
		snprintf(name, sizeof(name), "fig10_%s_%s", pname, maglev_axis_name(a));
		if (model_free_vibration(out, name, &sim, &rig, a, amp, &r)) {
			fprintf(stderr, "maglev_model: free vibration of %s failed\n",
				maglev_axis_name(a));
			hw_close(&sim.hw);
			plant_close(&pl);
			return -1;
		}
		if (r.released_unstable) {
			printf("  %-6s cannot vibrate freely: its mode is unstable (grows at %.2f /s), "
			       "so it is under feedback too\n",
			       maglev_axis_name(a), sqrt(-r.mode_lambda));
			continue;
		}
		const struct lin_model *m = &pl.lin;
		double f_diag = m->K[a][a] > 0 ? sqrt(m->K[a][a] / m->inertia[a]) / (2 * MAGLEV_PI)
					       : NAN;
		printf("  %-6s from %g %s, by log decrement (%.4f per period): f %.4f Hz, zeta "
		       "%.4f, damping %.4g %s\n",
		       maglev_axis_name(a), amp, a < 3 ? "m" : "rad", r.decrement, r.f_hz, r.zeta,
		       r.damping, a < 3 ? "N s/m" : "N m s");
		printf("         model: mode %.4f Hz (sqrt(K/I) of the axis %.4f Hz), damping %.4g "
		       "configured: f %+.2f %%, damping %+.2f %%  -> %s.csv/.png\n",
		       r.model_f_hz, f_diag, m->damping[a],
		       100.0 * (r.f_hz / r.model_f_hz - 1.0), 100.0 * (r.damping / m->damping[a] - 1.0),
		       name);
	}
	hw_close(&sim.hw);
	plant_close(&pl);
	return 0;
}

/* Each kind's winding from its turns and window (winding.h), and the dissipation and
 * steady-state temperatures at an operating point's currents. */
static void heat_at(const char *name, const double bias_a[], const struct winding w[])
{
	double total20 = 0.0, total = 0.0;
	int runaway = 0;
	printf("\n%s: each coil's current, dissipation at 20 C and in its steady state, and its "
	       "steady-state temperature\n", name);
	for (int j = 0; j < rig.n_coils; j++) {
		const struct winding *wk = &w[rig.coil[j].kind];
		const double p20 = bias_a[j] * bias_a[j] * wk->r20_ohm;
		double t, pw;
		total20 += p20;
		if (winding_steady_state(wk, &rig.params.winding, bias_a[j], &t, &pw)) {
			printf("  %-22s %+7.4f A  %8.3f W at 20 C, rising without bound: a thermal "
			       "runaway, no steady state\n",
			       rig.coil[j].name, bias_a[j], p20);
			runaway++;
			continue;
		}
		total += pw;
		printf("  %-22s %+7.4f A  %8.3f W at 20 C  %8.3f W at %5.1f C%s\n", rig.coil[j].name,
		       bias_a[j], p20, pw, t,
		       t > rig.params.winding.insulation_max_c ? "  above the insulation class"
							       : "");
	}
	if (runaway)
		printf("  total %.2f W at 20 C, rising without bound (%d coil(s) run away)\n",
		       total20, runaway);
	else
		printf("  total %.2f W at 20 C, %.2f W in the steady state\n", total20, total);
}

static int windings_and_heat(const double q0[AX_COUNT], int bench_op)
{
	const struct rig_params *p = &rig.params;
	const struct winding_params *wp = &p->winding;
	struct winding w[RIG_KIND_COUNT];
	char err[256];

	printf("\nWindings from turns and window (fill factor %.2f, copper at 20 C; cooling %.0f "
	       "W/m^2/K to %.0f C ambient; insulation %.0f C)\n",
	       wp->fill_factor, wp->heat_transfer_w_per_m2_k, wp->ambient_c, wp->insulation_max_c);
	printf("  %-12s %6s %9s %8s %5s %8s %8s %8s %9s %9s %9s\n", "kind", "turns", "window",
	       "wire", "fill", "R20", "R hot", "L", "C_th", "R_th", "supply");
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct rig_kind_params *kp = &p->kind[k];
		w[k] = rig.winding[k];
		const double fill = winding_fill_of_wire(kp->turns, w[k].wire_d_m, kp->coil_inner_d_m,
							 kp->coil_outer_d_m, kp->coil_length_m);
		const double r_hot = winding_resistance_ohm(&w[k], wp->insulation_max_c);
		/* what the amplifier needs at the limit (rig.c refuses less) */
		const double v = kp->current_limit_a * (r_hot + w[k].inductance_h / p->amp_rise_time_s);
		printf("  %-12s %6.0f %6.1f mm2 %5.3f mm %5.2f %6.2f O %6.2f O %5.2f mH %5.2f J/K "
		       "%5.1f K/W %5.1f V at %.1f A (%s)\n",
		       rig_kind_name((enum rig_coil_kind)k), kp->turns, 1e6 * w[k].window_m2,
		       1e3 * w[k].wire_d_m, fill, w[k].r20_ohm, r_hot, 1e3 * w[k].inductance_h,
		       w[k].heat_capacity_j_per_k, w[k].r_th_k_per_w, v, kp->current_limit_a,
		       kp->wire_d_m > 0 ? "configured wire" : "wire that fills the window");
	}
	printf("  the paper's 0.5 mm wire (config/paper_windings.yaml) fills ");
	for (int k = 0; k < RIG_KIND_COUNT; k++) {
		const struct rig_kind_params *kp = &p->kind[k];
		const double f = winding_fill_of_wire(kp->turns, 0.5e-3, kp->coil_inner_d_m,
						      kp->coil_outer_d_m, kp->coil_length_m);
		printf("%s%.2f of the %s window%s", k ? ", " : "", f,
		       rig_kind_name((enum rig_coil_kind)k),
		       f > WINDING_FILL_MAX ? " (cannot be wound)" : "");
	}
	printf("\n");
	printf("  (supply: the limit through R hot, at the insulation class, and L di/dt for 0 to "
	       "the limit in %.2f ms; the amplifiers have %.0f V)\n",
	       1e3 * p->amp_rise_time_s, p->amp_supply_v);

	/* the paper's operating point (the solid model's: centering coils at their bias,
	 * levitating ones solved) and the least-dissipation one */
	static struct lin_model ld;
	double r[MAGLEV_MAX_COILS], bias[MAGLEV_MAX_COILS];
	for (int j = 0; j < rig.n_coils; j++)
		r[j] = w[rig.coil[j].kind].r20_ohm;
	heat_at("The paper's operating point (centering coils at their bias, solid magnets)",
		fms.bias_a, w);
	char heat[320];
	if (bench_op != RIG_OP_LEAST_DISSIPATION &&
	    model_bias_heat_check(&rig, &fms, heat, sizeof(heat)))
		printf("  rig/operating_point is configured (this one): the bench refuses it at "
		       "start-up, %s\n", heat);
	if (model_least_dissipation_bias(&rig, &fms, r, bias, err, sizeof(err)) ||
	    field_rig_linearise_at(&frs, q0, 1e-6, bias, &ld, err, sizeof(err))) {
		fprintf(stderr, "maglev_model: least dissipation: %s\n", err);
		return -1;
	}
	heat_at(bench_op == RIG_OP_LEAST_DISSIPATION
			? "The least dissipation that carries the weight (every wrench row balanced): "
			  "the bench's operating point (rig/operating_point: least_dissipation)"
			: "The least dissipation that carries the weight (every wrench row balanced; "
			  "the bench's operating point is the paper's, rig/operating_point: "
			  "configured)",
		bias, w);
	printf("  weight residual %.2e N, %.2e N m\n",
	       sqrt(ld.bias_residual_w[0] * ld.bias_residual_w[0] +
		    ld.bias_residual_w[1] * ld.bias_residual_w[1] +
		    ld.bias_residual_w[2] * ld.bias_residual_w[2]),
	       sqrt(ld.bias_residual_w[3] * ld.bias_residual_w[3] +
		    ld.bias_residual_w[4] * ld.bias_residual_w[4] +
		    ld.bias_residual_w[5] * ld.bias_residual_w[5]));
	modes("least-dissipation operating point (solid magnets),", &ld);
	return 0;
}

static void usage(FILE *f)
{
	fprintf(f,
		"usage: maglev_model [SOURCE_DIR] [--out DIR]\n"
		"\n"
		"The rig's model side by side with the paper: Table 3's constants from the coil and\n"
		"magnet geometry, the coefficients of (48)-(53), each mode's frequency or growth rate,\n"
		"the weight balance and the Earnshaw check, for the paper and the field model.\n"
		"\n"
		"  SOURCE_DIR   the package: urdf/maglev.urdf and config/ (default: .)\n"
		"  --out DIR    also write the force curves (Figs. 5-8) and the free-vibration\n"
		"               experiment (Fig. 10) on both simulated plants into DIR as CSV and\n"
		"               PNG (gnuplot), with frequency and damping by logarithmic decrement;\n"
		"               DIR is made, with its parents, when missing (default: none, the\n"
		"               printed report only)\n"
		"  -h, --help   print this text and exit\n"
		"  --version    print the version and exit\n"
		"\n"
		"Exit status: 0 done; 1 the rig or its configuration does not load, or a file cannot\n"
		"be written; 2 a usage error.\n");
}

int main(int argc, char **argv)
{
	enum { OPT_OUT = CLI_OPT };
	static const struct option options[] = {
		{"out", required_argument, NULL, OPT_OUT},
		CLI_STD_OPTIONS,
		{0},
	};
	struct cli cli = {.prog = "maglev_model", .usage = usage, .options = options};
	const char *dir = ".", *out = NULL;
	char err[256];
	double q0[AX_COUNT] = {0};
	int n_args = 0;

	for (int o; (o = cli_next(&cli, argc, argv)) != -1;) {
		if (o == OPT_OUT)
			out = optarg;
		else if (o == CLI_ARG && n_args++ == 0)
			dir = optarg;
		else
			cli_usage_error(&cli, "one SOURCE_DIR only ('%s' is a second)", optarg);
	}
	if (out) /* before the report: a directory that cannot be made fails at once */
		cli_output_dir(&cli, "--out", out);

	if (load(dir, err, sizeof(err)))
		goto fail;
	/* the side-by-side report is at the paper's operating point (centering coils at their
	 * configured bias, levitating ones solved); the bench's own comes after the windings */
	const int bench_op = rig.params.operating_point;
	rig.params.operating_point = RIG_OP_CONFIGURED;
	if (model_paper_build(&rig, &pm, err, sizeof(err)) ||
	    field_rig_init(&fr, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_DIPOLE_LINE, plantcfg.field_magnet_layers,
			   err, sizeof(err)) ||
	    field_rig_linearise(&fr, q0, 1e-6, &fm, err, sizeof(err)) ||
	    field_rig_init(&frs, &rig, FIELD_RIG_COIL_NR, FIELD_RIG_COIL_NZ, FIELD_MAGNET_SOLID, plantcfg.field_magnet_face_nodes,
			   err, sizeof(err)) ||
	    field_rig_linearise(&frs, q0, 1e-6, &fms, err, sizeof(err))) {
fail:
		fprintf(stderr, "maglev_model: %s\n", err);
		return 1;
	}
	rig.params.operating_point = bench_op;
	const struct rig_params *p = &rig.params;
	double cf, ca, cr, lf, la, lr, scf, sca, scr, slf, sla, slr;
	pair_constants(&fr, RIG_CENTERING, p->kind[RIG_CENTERING].bias_current_a, &cf, &ca, &cr);
	pair_constants(&fr, RIG_LEVITATING, 0.9, &lf, &la, &lr);
	pair_constants(&frs, RIG_CENTERING, p->kind[RIG_CENTERING].bias_current_a, &scf, &sca,
		       &scr);
	pair_constants(&frs, RIG_LEVITATING, 0.9, &slf, &sla, &slr);
	printf("Magnet model of the simulated rig's field plant (sim/field_magnet): %s\n\n",
	       field_magnet_model_name((enum field_magnet_model)plantcfg.field_magnet));
	printf("Table 3 constants: paper (config/rig.yaml) vs one coil-magnet pair of the field "
	       "model,\neach magnet a line of %d dipoles or a solid cylinder (%d x %d nodes per "
	       "face)\n",
	       plantcfg.field_magnet_layers, frs.magnet[0].n_face_r, frs.magnet[0].n_face_t);
	printf("  %-44s %10s %12s %10s\n", "", "paper", "dipole_line", "solid");
	const struct {
		const char *what;
		double paper, field, solid;
	} rows[] = {
		{"K_ca  centering axial stiffness (N/m, 1 A)",
		 p->kind[RIG_CENTERING].paper_k_axial_n_per_m, ca, sca},
		{"K_cr  centering radial, destabilising (N/m)",
		 p->kind[RIG_CENTERING].paper_k_radial_n_per_m, cr, scr},
		{"K_la  levitating axial stiffness (N/m, 0.9 A)",
		 p->kind[RIG_LEVITATING].paper_k_axial_n_per_m, la, sla},
		{"K_lr  levitating radial, destabilising (N/m)",
		 p->kind[RIG_LEVITATING].paper_k_radial_n_per_m, lr, slr},
		{"K_cai centering force constant (N/A)",
		 p->kind[RIG_CENTERING].paper_k_force_n_per_a, cf, scf},
		{"K_lai levitating force constant (N/A)",
		 p->kind[RIG_LEVITATING].paper_k_force_n_per_a, lf, slf},
	};
	for (size_t r = 0; r < sizeof(rows) / sizeof(rows[0]); r++)
		printf("  %-44s %10.3f %12.3f %10.3f\n", rows[r].what, rows[r].paper, rows[r].field,
		       rows[r].solid);
	printf("  (a pair obeys Earnshaw when radial = axial / 2: dipole_line %.4f vs %.4f, "
	       "%.4f vs %.4f; solid %.4f vs %.4f, %.4f vs %.4f)\n",
	       cr, ca / 2, lr, la / 2, scr, sca / 2, slr, sla / 2);

	printf("\nCoefficients of (48)-(53): stiffness / inertia (1/s^2), paper model vs field "
	       "model (diagonal; its magnets as dipole lines, and solid)\n");
	const double printed[AX_COUNT] = {118.2, 118.2, 672.7, 400.0, 392.7, -936.7};
	for (int a = 0; a < AX_COUNT; a++)
		printf("  %-6s printed %8.1f   paper model %8.1f   field model %8.1f   solid %8.1f\n",
		       maglev_axis_name(a), printed[a], pm.K[a][a] / pm.inertia[a],
		       fm.K[a][a] / fm.inertia[a], fms.K[a][a] / fms.inertia[a]);
	modes("paper", &pm);
	modes("field", &fm);
	modes("field, solid magnets, at the paper's operating point (centering coils at 1 A),", &fms);

	int g = 0;
	while (g < rig.n_coils && rig.coil[g].kind != RIG_LEVITATING)
		g++;
	double weight = rig.body.mass_kg * p->gravity_m_s2;
	printf("\nWeight balance (weight %.4f N)\n", weight);
	printf("  levitating bias: paper model %.4f A, field model %.4f A, solid magnets %.4f A "
	       "(the paper: 0.9 A)\n",
	       pm.bias_a[g], fm.bias_a[g], fms.bias_a[g]);
	double lift_paper = 0, lift_field = 0;
	for (int j = 0; j < rig.n_coils; j++)
		if (rig.coil[j].kind == RIG_LEVITATING) {
			lift_paper += pm.B[AX_Z][j] * 0.9;
			lift_field += fm.B[AX_Z][j] * 0.9;
		}
	printf("  lift of the levitating coils at 0.9 A: paper %.4f N (%.3f x), field %.4f N "
	       "(%.3f x)\n",
	       lift_paper, lift_paper / weight, lift_field, lift_field / weight);
	printf("\nEarnshaw: sum of the translational stiffnesses (N/m)\n");
	printf("  paper model %10.4f   field model %12.3e   solid magnets %12.3e (zero for any "
	       "static magnetic field)\n",
	       pm.K[0][0] + pm.K[1][1] + pm.K[2][2], fm.K[0][0] + fm.K[1][1] + fm.K[2][2],
	       fms.K[0][0] + fms.K[1][1] + fms.K[2][2]);
	if (windings_and_heat(q0, bench_op))
		return 1;
	if (!out)
		return 0;

	const enum field_magnet_model fig_model = (enum field_magnet_model)plantcfg.field_magnet;
	if (model_write_force_figures(out, &rig, fig_model,
				      fig_model == FIELD_MAGNET_SOLID ? plantcfg.field_magnet_face_nodes
								      : plantcfg.field_magnet_layers))
		return 1;
	printf("\nForce curves (Figs. 5-8): %s/fig{5,6,7,8}_*.csv and .png (Figs. 6-8 with %s "
	       "magnets)\n",
	       out, field_magnet_model_name(fig_model));
	/* the paper's experiment: Z and psi released, theta (its only unstable mode) held; the
	 * field plant at the bench's operating point (least dissipation: the levitating pairs
	 * alone) rings in Z, psi and phi, and X and Y are unstable there */
	const int paper_axes[2] = {AX_Z, AX_PSI};
	const int field_axes[5] = {AX_Z, AX_PSI, AX_PHI, AX_X, AX_Y};
	if (free_vibration(out, PLANT_PAPER, paper_axes, 2) ||
	    free_vibration(out, PLANT_FIELD, field_axes, 5))
		return 1;
	return 0;
}
