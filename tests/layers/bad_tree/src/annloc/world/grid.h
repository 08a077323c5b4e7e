// A core layer reaching up into io: the check must reject it.
#include "annloc/io/map_server.h"
