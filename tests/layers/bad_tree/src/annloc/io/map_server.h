// io may use world.
#include "annloc/world/grid.h"
