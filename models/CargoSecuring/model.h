/* Internal state of the native CargoSecuring FMU (cv_model, see ../common/cosim.h): the cargo state, the
 * nominal ropes (a function of the fixed parameters, set at initialization) and the exact discrete matrices of
 * the equivalent-stiffness model per step size. Physics in cargo_vertical.c, FMI glue in ../common. */
#ifndef CS_MODEL_H
#define CS_MODEL_H

#include "cargo_vertical.h"

#define CS_CACHE_SIZE 16

typedef struct {
    double h;
    double coeff[8]; /* Ad11 Ad12 Ad21 Ad22 Bd11 Bd12 Bd21 Bd22 */
} cs_cache_entry;

typedef struct {
    double z, v; /* cargo displacement m, velocity m/s (perturbation, + up) */
    cs_ropes ropes;
    double strength_N;
    cs_cache_entry cache[CS_CACHE_SIZE];
    int n_cache;
} cv_model;

#endif
