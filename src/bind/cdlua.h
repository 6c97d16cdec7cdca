/*
 * cdlua.h — shared helpers of the Lua bindings: option tables, argument
 * errors that name the function, the parameter, the value and what is allowed,
 * and the registry names of camdyn's userdata types.
 */
#ifndef CD_LUA_H
#define CD_LUA_H

#include <lauxlib.h>
#include <lua.h>

#include "cd_base.h"

#define CD_LAW_MT "camdyn.Law"
#define CD_CAM_MT "camdyn.Cam"
#define CD_TRAIN_MT "camdyn.Train"
#define CD_HISTORY_MT "camdyn.History"

/* Raises "fname: message". */
int cdL_error(lua_State *L, const char *fname, const char *fmt, ...);

/* Refuses string keys of the table at idx that are not in allowed (NULL-
 * terminated); integer keys are left to the caller. */
void cdL_check_keys(lua_State *L, int idx, const char *fname, const char *prefix,
                    const char *const allowed[]);

/* A number field: absent -> def (or an error when required); present but not
 * a finite number -> an error naming the field. */
double cdL_opt_number(lua_State *L, int idx, const char *fname, const char *field, double def,
                      int required);

/* Registers a metatable with __index = methods, plus the given metamethods. */
void cdL_new_type(lua_State *L, const char *tname, const luaL_Reg *methods, const luaL_Reg *meta);

/* Type openers (each leaves nothing on the stack) and the camdyn table. */
void cdL_open_law(lua_State *L, int camdyn);
void cdL_open_cam(lua_State *L, int camdyn);
void cdL_open_train(lua_State *L, int camdyn);
void cdL_open_history(lua_State *L, int camdyn);
void cdL_open_sweep(lua_State *L, int camdyn);


/* Shared by modules. */
struct cd_law;
struct cd_cam;
struct cd_train;
struct cd_history;
const struct cd_law *cdL_checklaw(lua_State *L, int idx);
struct cd_law *cdL_tolaw(lua_State *L, int idx);
const struct cd_cam *cdL_checkcam(lua_State *L, int idx);
const struct cd_train *cdL_checktrain(lua_State *L, int idx);
/* Any model userdata (a train, a compliant train), or NULL. */
struct cd_model;
const struct cd_model *cdL_tomodel(lua_State *L, int idx);
/* Pushes an empty history userdata that keeps the model at model_idx alive;
 * cdL_set_history gives it the kernel history it then owns. */
void cdL_new_history(lua_State *L, int model_idx);
void cdL_set_history(lua_State *L, int idx, struct cd_history *h);

/* A Lua torque function called by the kernel (train:run{torque = f}). */
typedef struct cdL_torque_cb {
  lua_State *L;
  int fidx;     /* the function's stack index, 0 if none */
  int errref;   /* registry reference to the first error message */
} cdL_torque_cb;
double cdL_lua_torque(void *ud, double t, double phi, double omega, int *failed);

struct cd_run_def;
void cdL_read_run(lua_State *L, int idx, const char *fname, struct cd_run_def *r, cdL_torque_cb *cb);

int cd_luaopen_camdyn(lua_State *L);

#endif
