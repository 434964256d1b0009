/* Internal state of the native RoadProfile FMU (cv_model, see ../common/cosim.h): the time of the outputs and
 * the noise road's segment. The harmonic road's tables are derived data (inst->derived, model.c). */
#ifndef RP_MODEL_H
#define RP_MODEL_H

#include "road.h"

typedef struct {
    double t_s;
    rp_noise noise; /* profile 2 */
} cv_model;

#endif
