/* The generated variable table's companion: start values of every parameter and input. */
#ifndef USER_BEHAVIOUR_VARIABLES_H
#define USER_BEHAVIOUR_VARIABLES_H

#include "config.h"

void set_start_values(ModelData *m);

#endif
