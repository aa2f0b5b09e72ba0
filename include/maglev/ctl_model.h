/* ctl_model.h - the model a controller is designed on, built from the rig description and
 * the controller's own configuration (the ctl_model/ parameters), with no simulator:
 *
 *   paper  the paper's linear model (model_paper_build; PAPER_NOTES.md)
 *   field  the field model's linearisation at the nominal pose (field_rig_linearise) and,
 *          with field_degree > 0, its wrench map W(q) as pose polynomials fitted to the
 *          same tables (field_poly_build_rig), which the controller uses for its bias
 *          wrench and allocation across the workspace (ctl_set_wrench_map)
 *
 * On the real rig this is the only model there is; on the simulated rig the plant is built
 * separately (by the simulated backend, hw_sim.h) and may differ from it on purpose
 * (sim/plant, sim/stiffness_scale, ...). A
 * calibration changes the rig description or these parameters, never the simulator.
 */
#ifndef MAGLEV_CTL_MODEL_H
#define MAGLEV_CTL_MODEL_H

#include "maglev/field_poly.h"
#include "maglev/field_rig.h"
#include "maglev/model.h"
#include "maglev/params.h"
#include "maglev/rig.h"

enum ctl_model_kind {
	CTL_MODEL_PAPER = 0,
	CTL_MODEL_FIELD = 1,
};

struct ctl_model_config {
	int kind;                   /* enum ctl_model_kind: ctl_model/model, "paper" or "field" */
	int field_degree;           /* W(q)'s degree; 0: the linearisation alone */
	int field_magnet;           /* enum field_magnet_model: "dipole_line" or "solid" */
	int field_magnet_layers;    /* dipole_line: layers of a coil's own magnet (1: a dipole) */
	int field_magnet_face_nodes; /* solid: radial nodes of each face (field.h) */
	double field_box_trans_m;   /* W(q)'s box: +-trans in X, Y, Z (from below the pads) */
	double field_box_rot_rad;   /* +-rot on the angles */
	/* a calibration's coil scales (app/calibrate.h; not a table's): coil j's field times
	 * coil_scale[j] in the tables, the linearisation and W(q) (the paper model: its B and
	 * stiffness, the biases solved again); calibrated false: the description's */
	bool calibrated;
	double coil_scale[MAGLEV_MAX_COILS];
	/* and its stiffness scale s: the stiffness at the bias, the linearisation's K, times
	 * s; the (s - 1) K beyond the field's as lin.K_extra (about the nominal pose), which
	 * the controller adds to W(q)'s bias wrench (calibrated false or s 1: none) */
	double stiffness_scale;
	/* and its centre of mass (maglev_platform, m): the weight's torque about the origin,
	 * r x m g at the nominal pose, in lin.gravity_w (and bias_residual_w), which the
	 * controller's bias wrench carries (the biases are not solved again: the allocation
	 * adds the torque's currents every cycle) */
	double com_offset_m[3];
};

struct ctl_model {
	int kind;
	struct lin_model lin;
	struct field_poly wmap;     /* valid when has_wmap */
	bool has_wmap;
	struct field_rig *own_field; /* the tables built here (NULL when shared or paper) */
};

/* The ctl_model/ parameters (struct ctl_model_config; ctl_model/model a name, default
 * field). */
extern const struct param_table ctl_model_param_table;

/* The kind's name ("paper", "field"), "?" for another value. */
const char *ctl_model_kind_name(int kind);

/* Build the model of rig. tables, when not NULL, is a field model of the same rig with
 * cfg's magnets that is already built (the simulated plant's: about 1 s saved), and
 * tables_lin, when not NULL, its field_rig_linearise() at the nominal pose with h 1e-6
 * (the plant's: 0.8 s more); both must outlive the build only (the model keeps no pointer
 * to them) and are ignored when the magnets differ. Start-up only; ctl_model_free()
 * releases it. */
int ctl_model_build(struct ctl_model *m, const struct rig *rig,
		    const struct ctl_model_config *cfg, struct field_rig *tables,
		    const struct lin_model *tables_lin, char *err, size_t errlen);
/* W(q) for ctl_set_wrench_map / loop_parts.wmap, or NULL (paper, or field_degree 0). */
struct field_poly *ctl_model_wmap(struct ctl_model *m);
void ctl_model_free(struct ctl_model *m);

#endif
