/*
 * tav_logic_parts.h - what tav_logic.c and tav_me.c share inside the FMU (no FMI layer sees
 * it): the Model Exchange state layout and the outputs of the flight at the importer's state
 * (tav_me.c), and the copy of a flight's values into the variables, their geography, the log
 * of a stop and the values of the Model Exchange variables (tav_logic.c).
 */
#ifndef TAV_LOGIC_PARTS_H
#define TAV_LOGIC_PARTS_H

#include <stddef.h>

#include "tav_logic.h"

/* tav_me.c */
void tav_x_to_y(const TavFlight* f, const double* x, double* y);
void tav_y_to_x(const TavFlight* f, const double* y, double* x);
void tav_me_outputs(TavLogic* L);

/* tav_logic.c */
int tav_copy_outputs(TavLogic* L, char* err, size_t size);
void tav_fill_geographic(TavLogic* L);
void tav_log_stop_or_warning(TavLogic* L);
double tav_extension_value(TavLogic* L, unsigned vr);

#endif
