/* Internal state of the native DrivingManoeuvre FMU (cv_model, see ../common/cosim.h): the time of the outputs.
 * Every output is a closed-form function of the absolute time (manoeuvre.c), as in the pythonfmu FMU. */
#ifndef DM_MODEL_H
#define DM_MODEL_H

typedef struct {
    double t_s; /* time of the current outputs: the start time, then t + h of the last step */
} cv_model;

#endif
