/* model_figures.h - the files maglev_model writes (see model_figures.c). */
#ifndef MAGLEV_MODEL_FIGURES_H
#define MAGLEV_MODEL_FIGURES_H

#include "maglev/field.h"
#include "maglev/hw_sim.h"
#include "maglev/rig.h"

/* Figs. 5-8 as CSV + PNG into dir, the magnets of Figs. 6-8 as model with n (its layers or
 * face nodes: field_magnet_init_model; Fig. 5 is the paper's point dipole). 0 or -1 (a
 * message on stderr). */
int model_write_force_figures(const char *dir, const struct rig *rig,
			      enum field_magnet_model model, int n);

/* dir/name.png from dir/name.csv (columns 2..ncols against column 1 times xscale), by
 * gnuplot from the script dir/name.gp; -1 when gnuplot fails or is missing. */
int model_plot(const char *dir, const char *name, const char *title, const char *xlabel,
	       double xscale, const char *ylabel, int ncols, const char *extra);

struct model_freevib {
	unsigned unstable_mask;  /* modes (ascending eigenvalue) put under feedback */
	bool released_unstable;  /* the axis's dominant mode is unstable: nothing to release */
	double mode_lambda;      /* that mode's eigenvalue (1/s^2) */
	double model_f_hz;       /* its natural frequency from the model */
	double f_hz, zeta, damping, decrement; /* from the log decrement of the run */
};

/* Fig. 10 on the simulated rig sim (any plant): the unstable modes of sim->plant->lin under
 * modal feedback from the true state, the platform released from `amplitude` (m or rad)
 * on `axis` along that axis's dominant mode, 4 s recorded into dir/name.csv (+ .png), and
 * the frequency and damping estimated by logarithmic decrement. */
int model_free_vibration(const char *dir, const char *name, struct hw_sim *sim,
			 const struct rig *rig, int axis, double amplitude,
			 struct model_freevib *out);

#endif
