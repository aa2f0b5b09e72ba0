/* plant.h - the simulated rig's physics: the platform's rigid-body motion under the coils'
 * currents, the weight, damping and the landing pads, integrated one step at a time with
 * the currents held over the step (RK4). Two plants:
 *
 *   paper  the paper's linear model (48)-(53), Table 3 (PAPER_NOTES.md)
 *   field  first principles: the forces of all 14 x 14 coil-magnet pairs from the field
 *          model's tables (field_rig.h), or from pose polynomials fitted to them
 *          (field_poly.h) inside a box, on a rigid body (body.h); docs/physics.md
 *
 * It knows nothing of sensors, amplifiers or a loop: the simulated backend (hw_sim.h) drives
 * one between its amplifiers and its gap sensors; tools and tests read and place its state
 * (plant_state, plant_set_state) and its model (lin, field, poly) directly. The
 * plant may differ from the model the controller is designed on (ctl_model.h) on purpose:
 * sim/deviation/ is the rig's hidden truth (struct plant_deviation; the controller, the
 * estimator and the calibration never read it), and sim/stiffness_scale and
 * sim/force_scale are two older, coarser model errors on top of it.
 */
#ifndef MAGLEV_PLANT_H
#define MAGLEV_PLANT_H

#include <stdint.h>

#include "maglev/body.h"
#include "maglev/field_poly.h"
#include "maglev/field_rig.h"
#include "maglev/model.h"
#include "maglev/params.h"
#include "maglev/rig.h"

enum plant_kind {
	PLANT_PAPER = 0, /* the paper's linear model (48)-(53), Table 3 */
	PLANT_FIELD = 1, /* first principles: fields of all 14 x 14 pairs, rigid body */
};

/* How the simulated rig differs from its description (sim/deviation/, all zero deviation
 * by default): the rig's hidden truth. A list given must have one value per coil (coil
 * and magnet scales, n_coils of each) or three (the centre of mass). */
struct plant_deviation {
	double coil_force_scale[MAGLEV_MAX_COILS]; /* each coil's field on every magnet */
	int n_coil_force_scale;                    /* how many were given (0: all 1) */
	double magnet_br_scale[MAGLEV_MAX_COILS];  /* each magnet's remanence (magnet j is
						    * coil j's pair) */
	int n_magnet_br_scale;
	double mass_scale;                         /* the mass; the inertia with it */
	double com_offset_m[3];                    /* the centre of mass in maglev_platform
						    * (the description puts it at the origin) */
	int n_com_offset_m;
};

/* The sim/ parameters that choose and shape the plant (plant_param_table). */
struct plant_config {
	int kind;                /* enum plant_kind: sim/plant, "paper" or "field" */
	double stiffness_scale;  /* plant stiffness relative to the controller's model (field
				  * plant: (scale - 1) of the nominal stiffness added) */
	double force_scale;      /* plant force constants (field plant: all magnetic forces,
				  * so its stiffness too) */
	/* field plant: the forces' pose polynomial (field_poly.h) and its box, +-trans in X, Y
	 * and up in Z (down to 0.3 mm below the landed height), +-rot on the angles */
	int field_degree;        /* 0: the tables at every RK4 stage (slow, for reference) */
	int field_magnet;        /* enum field_magnet_model: sim/field_magnet, "dipole_line" or
				  * "solid" */
	int field_magnet_layers; /* dipole_line: layers of a coil's own magnet (1: a dipole) */
	int field_magnet_face_nodes; /* solid: radial nodes of each face (field.h) */
	double field_box_trans_m;
	double field_box_rot_rad;
	struct plant_deviation dev;  /* sim/deviation/ */
};

/* How the deviations and the two older model errors combine: every magnetic force of the
 * pair (coil c, magnet j) is force_scale * coil_force_scale[c] * magnet_br_scale[j] times
 * the description's; stiffness_scale adds (scale - 1) of the (deviated) rig's stiffness at
 * its bias. The paper plant, whose pairs are each coil's own, scales coil c's force by
 * force_scale * coil_force_scale[c] * magnet_br_scale[c] and its stiffness by
 * stiffness_scale * coil_force_scale[c] * magnet_br_scale[c]; it takes no centre-of-mass
 * offset (its model has no such term). */

struct plant {
	const struct rig *rig;      /* the description (what plant_open() was given) */
	struct rig truth;           /* the simulated rig: the description with sim/deviation/'s
				     * mass, inertia (the field tables' rig when deviated: a
				     * plant is not moved once open) */
	bool deviated;              /* any sim/deviation/ */
	double com_offset_m[3];     /* the centre of mass in maglev_platform */
	int kind;                   /* enum plant_kind */
	struct lin_model lin;       /* paper plant: the simulated rig (possibly perturbed);
				     * field plant: its linearisation at the nominal pose */
	struct field_rig *field;    /* field plant only (allocated at open) */
	struct field_poly *poly;    /* field plant with field_degree > 0 */
	int poly_rebind_every, poly_step; /* steps between binds of the currents */
	double poly_dt_s;           /* the step poly_rebind_every was computed for */
	uint64_t poly_misses;       /* RK4 stages outside the box (evaluated with the tables) */
	double field_scale;         /* force_scale: every magnetic force */
	double field_stiffness_extra; /* stiffness_scale - 1, of the nominal stiffness */
	struct body body;
	struct body_state bs;
	double q[AX_COUNT], v[AX_COUNT]; /* the platform's pose and velocity */
	const double *current_a;    /* the currents of the step in progress (plant_step's) */
};

/* The sim/ parameters of struct plant_config. */
extern const struct param_table plant_param_table;

/* The kind's name ("paper", "field"), "?" for another value. */
const char *plant_kind_name(int kind);

/* The platform's height resting on its pads, compressed by its weight, m (negative: below
 * the nominal pose). (A deviated plant rests at plant_rest_z_m(&plant->truth).) */
double plant_rest_z_m(const struct rig *rig);

/* Whether d deviates from the description at all; 0 when its lists suit rig (one value
 * per coil, three for the centre of mass), else MAGLEV_EINVAL and why in err. */
bool plant_deviation_any(const struct plant_deviation *d);
int plant_deviation_check(const struct plant_deviation *d, const struct rig *rig, int kind,
			  char *err, size_t errlen);

/* Build the plant of rig (which it keeps a pointer to), the platform resting on its pads,
 * compressed by its weight, at rest. On error nothing is left allocated. Start-up only. */
int plant_open(struct plant *p, const struct rig *rig, const struct plant_config *cfg,
	       char *err, size_t errlen);
/* Release what plant_open() allocated. Idempotent. */
void plant_close(struct plant *p);

/* Advance the platform by dt_s with the coils' currents current_a[] held. RT-safe. The
 * field plant's polynomial binds the currents every nearbyint(1 ms / dt_s) steps (at
 * least every step). */
void plant_step(struct plant *p, const double current_a[], double dt_s);

/* The back-EMF of coil j at the platform's present velocity, V: B_j . (pose rates), the
 * same constant as its force (the mechanical power the coil's force does is i e). */
double plant_coil_emf_v(const struct plant *p, int coil);

/* The platform's pose and velocity (the simulated truth). */
void plant_state(const struct plant *p, double q[AX_COUNT], double v[AX_COUNT]);

/* Place the platform (tests, tools). */
void plant_set_state(struct plant *p, const double q[AX_COUNT], const double v[AX_COUNT]);

/* Field plant: change its deliberate model errors (as sim/stiffness_scale, force_scale)
 * without building it again. MAGLEV_EINVAL for the paper plant, a force_scale not above 0
 * or a stiffness_scale not finite. Start-up only (between runs). */
int plant_set_model_error(struct plant *p, double stiffness_scale, double force_scale);

#endif
