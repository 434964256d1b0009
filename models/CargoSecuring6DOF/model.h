/* Internal state of the native CargoSecuring6DOF FMU (cv_model, see ../common/cosim.h): the constants of the
 * force model (a function of the parameters, set at initialization), the static equilibrium, the whole flat state
 * of cargo_cosim.physics.cargo6dof_model (15 + 3 n floats). Plain data, so an FMU state (get/set/serialize) is a
 * byte copy of all of it; the work area of a force evaluation (c6_eval, no state) is inst->derived. Physics in
 * cargo6dof.c, FMI glue in ../common. */
#ifndef C6_MODEL_H
#define C6_MODEL_H

#include "cargo6dof.h"

typedef struct {
    c6_model fm;                       /* constants of the force evaluation (cargo6dof_forces.ForceModel) */
    double x[C6_MAX_STATE];            /* the flat state (cargo6dof_params.state_names) */
    double equilibrium[C6_MAX_STATE];  /* the static equilibrium (Cargo6Dof.initial_state) */
} cv_model;

#endif
