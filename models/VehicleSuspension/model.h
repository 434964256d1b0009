/* Internal state of the native VehicleSuspension FMU (cv_model, see ../common/cosim.h): the plant state and the
 * exact discrete matrices per step size. Physics in quarter_vehicle.h, FMI glue in ../common/fmi2.c, fmi3.c. */
#ifndef VS_MODEL_H
#define VS_MODEL_H

#include "quarter_vehicle.h"

#define VS_CACHE_SIZE 8 /* step sizes whose (Ad, Bd) are kept: a master's grid uses one or two */

typedef struct {
    double h;
    double Ad[VS_NX * VS_NX];
    double Bd[VS_NX * VS_NU];
} vs_cache_entry;

typedef struct {
    double x[VS_NX]; /* [z1 m, z1' m/s, z2 m, z2' m/s] about the static equilibrium */
    vs_cache_entry cache[VS_CACHE_SIZE];
    int n_cache, next_cache;
} cv_model;

#endif
