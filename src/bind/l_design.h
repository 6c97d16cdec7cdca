/* l_design.h — the design side's bindings (issue 23) that open with the
 * cams (cdL_open_cam calls them), so that no other opener changes. */
#ifndef L_DESIGN_H
#define L_DESIGN_H

#include <lua.h>

/* internal.optimize (l_optimize.c) */
void cdL_open_optimize(lua_State *L);

#endif
