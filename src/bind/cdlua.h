/*
 * cdlua.h — shared helpers of the Lua bindings: option tables, argument
 * errors that name the function, the parameter, the value and what is allowed,
 * and the registry names of camdyn's userdata types.
 */
#ifndef CD_LUA_H
#define CD_LUA_H

#include <stdio.h>

#include <lauxlib.h>
#include <lua.h>

#include "cd_base.h"

#define CD_LAW_MT "camdyn.Law"
#define CD_CAM_MT "camdyn.Cam"
#define CD_TRAIN_MT "camdyn.Train"
#define CD_HISTORY_MT "camdyn.History"
#define CD_COMPLIANT_MT "camdyn.Compliant"

/* Raises "fname: message". fmt is a lua_pushfstring format: %s %d %f %p %c
 * %% only, no width or precision (tests/lint/check_fstring.py checks). */
int cdL_error(lua_State *L, const char *fname, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The text of an error value a user's callback raised (at idx): the string
 * (or number) itself, else "an error value of type table" pushed on the
 * stack: never NULL, which "%s" would print as "(null)". */
static inline const char *cdL_errtext(lua_State *L, int idx) {
  int t = lua_type(L, idx);
  if (t == LUA_TSTRING || t == LUA_TNUMBER) return lua_tostring(L, idx);
  return lua_pushfstring(L, "an error value of type %s", lua_typename(L, t));
}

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

/* ------------------------------------------------------------- lifetimes
 * Every camdyn userdata that owns a kernel object starts with a cdL_handle.
 * Its __gc and __close close it, once (calling them again does nothing): Lua
 * code can no longer use it (a clear error names the function), and the
 * kernel object is freed as soon as nothing borrows it -- a child built on it
 * (a train on its cam, a history on its train) or a run in progress. A child
 * keeps its parent's userdata alive through a user value and gives its
 * borrow back when its own kernel object is freed, so no order of finalizers,
 * and no finalizer that resurrects an object, can free a parent first.
 * Bindings fetch the kernel object after their last allocating call (an
 * allocation may run the collector, and a finalizer may close the object). */
typedef struct cdL_handle {
  void *obj;                   /* the kernel object; NULL before it is made and once freed */
  void (*destroy)(void *obj);  /* frees obj */
  struct cdL_handle *parent;   /* the handle obj borrows from, or NULL */
  int borrows;                 /* children and runs using obj */
  int closed;                  /* __gc or __close has run */
} cdL_handle;

/* Marks the registered type tname as a handle type (its openers call it). */
void cdL_handle_type(lua_State *L, const char *tname);
/* The handle (open or closed) at idx if it is of any handle type, else NULL. */
cdL_handle *cdL_tohandle(lua_State *L, int idx);
/* Pushes a new, empty handle userdata of type tname with nuv user values. */
cdL_handle *cdL_handle_new(lua_State *L, const char *tname, int nuv, void (*destroy)(void *));
/* Gives h its kernel object, which borrows from parent (NULL: none); the
 * caller keeps the parent's userdata alive through a user value of h. */
void cdL_handle_set(cdL_handle *h, void *obj, cdL_handle *parent);
/* The kernel object of an open handle of type tname at idx, or an argument
 * error ("<what> is closed"). */
void *cdL_handle_check(lua_State *L, int idx, const char *tname, const char *what);
/* The handle at idx if it is an open one of type tname, else NULL. */
cdL_handle *cdL_handle_test(lua_State *L, int idx, const char *tname);
/* __gc and __close: closes h; frees its object if nothing borrows it. */
void cdL_handle_close(cdL_handle *h);
/* Pushes a to-be-closed guard: handles held through it (cdL_guard_hold)
 * are given back when the calling C function returns or raises an error. */
int cdL_guard_new(lua_State *L);
/* Holds the handle userdata at idx (open or not) until the guard closes. */
void cdL_guard_hold(lua_State *L, int guard, int idx);

/* ------------------------------------------------------------- files */

/* Pushes a deep copy of the table at idx (raw, cycles and shared subtables
 * kept, non-table values shared): the options an immutable object keeps and
 * hands out as params(), so no caller's change shows anywhere else. `what`
 * names them in the error for tables nested over 64 deep. */
void cdL_push_copy(lua_State *L, int idx, const char *what);

/* Writes a file's contents to fp; returns 0, or non-zero with errno set. */
typedef int (*cdL_writer)(FILE *fp, void *ud);

/* Writes path atomically: into a temporary file created exclusively (mkstemp:
 * O_CREAT | O_EXCL, which never follows a planted link) in path's directory,
 * flushed and synced, then renamed over path. Readers see the old file or all
 * of the new one; on any failure the temporary file is removed, path is left
 * as it was, errno says why and msg (if not NULL) receives "cannot write
 * 'path': <the system's reason>". Returns 0 or -1. Shared by every writer
 * (cam:write_profile, h:csv, the Lua side's files, the REPL's history).
 * What path names decides how (cdL_write_target): a symbolic link is written
 * through to the regular file it names (the link stays a link); a FIFO or a
 * character device is written in place (never replaced); a directory, block
 * device, socket or dangling link is refused. */
int cdL_write_atomic(const char *path, cdL_writer write, void *ud, char *msg, size_t msglen);
enum { CDL_TARGET_FILE = 0, CDL_TARGET_IN_PLACE = 1 };
/* Where a writer writes path: CDL_TARGET_FILE with *target the regular file
 * (or new name) to replace atomically (malloc'd, the caller frees it; through
 * a symbolic link, the file it names), CDL_TARGET_IN_PLACE for a FIFO or a
 * character device (*target NULL), or -1 with msg saying why not. */
int cdL_write_target(const char *path, char **target, char *msg, size_t msglen);
/* The temporary file cdL_write_atomic uses: created exclusively beside path
 * (its name in tmp, n >= strlen(path) + 16), with the mode path has or fopen
 * would give. Returns its descriptor, or -1 with errno set. */
int cdL_tempfile(const char *path, char *tmp, size_t n);

/* A file name argument: a non-empty string without NUL bytes (fopen would
 * stop at one and write another file), else an error naming fname. */
const char *cdL_checkpath(lua_State *L, int idx, const char *fname);

/* ------------------------------------------------------------- internals
 * camdyn's private table: what the bindings and the lua/ files share (the
 * types' metatables, interrupt, run_batch, write_atomic, raise, ...) and no
 * user should meet in `pairs(camdyn)`. It lives in the registry under
 * CD_INTERNAL, never in the camdyn table; every lua/ file receives it as its
 * second argument (`local camdyn, internal = ...`), and tests reach it as
 * debug.getregistry()["camdyn.internal"]. Names carry no underscore. */
#define CD_INTERNAL "camdyn.internal"
/* Pushes the private table, made on first use (so C code may register
 * before or after cd_luaopen_camdyn). */
void cdL_push_internal(lua_State *L);
/* Pops the value on top of the stack into internal[name]:
 *   lua_pushcfunction(L, l_fail_allocations);
 *   cdL_set_internal(L, "fail_allocations"); */
void cdL_set_internal(lua_State *L, const char *name);

/* Type openers (each leaves nothing on the stack) and the camdyn table. */
void cdL_open_law(lua_State *L, int camdyn);
void cdL_open_cam(lua_State *L, int camdyn);
void cdL_open_train(lua_State *L, int camdyn);
void cdL_open_history(lua_State *L, int camdyn);
void cdL_open_compliant(lua_State *L, int camdyn);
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
/* The model of an open compliant train at idx, or NULL. */
const struct cd_model *cdL_tocompliant(lua_State *L, int idx);
/* Pushes an empty history userdata that keeps the model at model_idx alive;
 * cdL_set_history gives it the kernel history it then owns. */
void cdL_new_history(lua_State *L, int model_idx);
/* model:run{...} for the model at index 1 (any type), options at 2; with
 * kinematic_options, a speed-driven run takes rtol, atol and method too. */
int cdL_run_model(lua_State *L, const char *fn, int kinematic_options);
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
void cdL_read_run_model(lua_State *L, int idx, const char *fname, struct cd_run_def *r, cdL_torque_cb *cb,
                        int speed_integrates);

int cd_luaopen_camdyn(lua_State *L);

#endif
