/* app.h — the camdyn program: shared between main.c and repl.c. */
#ifndef CD_APP_H
#define CD_APP_H

#include <lua.h>

/* Runs the function on the stack (with nargs arguments) like lua.c's docall:
 * a message handler adds a traceback, Ctrl-C interrupts Lua code through a
 * hook and the kernel through its flag. Returns a Lua status. */
int cd_app_docall(lua_State *L, int nargs, int nres);

/* lua_pcall for the program's own calls into Lua between the user's entries
 * (printing, error formatting, the lessons' hook): Ctrl-C may stop them too,
 * as it may cd_app_docall's. Outside both the hook never raises. */
int cd_app_pcall(lua_State *L, int nargs, int nres);

/* Pushes the loaded module `name` (camdyn, camdyn.repl), through the
 * registry, loading it from package.preload the first time: never through
 * the globals `require` or `camdyn`, which a user's script may have replaced
 * (with a loop nothing could stop). Raises if it is not there: call it
 * inside a protected call. */
void cd_app_push_module(lua_State *L, const char *name);

/* The SIGINT handler while code runs: raises the kernel's interrupt flag and
 * sets a hook that stops Lua code at a safe point (async-signal-safe). */
void cd_app_sigint(int sig);

/* Lowers the interrupt flag and removes cd_app_sigint's hook if it is set. */
void cd_app_interrupt_done(lua_State *L);

/* Prints an error message left on the stack by cd_app_docall. */
void cd_app_report(lua_State *L, const char *progname);

/* The interactive loop; returns when the user types Ctrl-D. */
void cd_repl(lua_State *L);

#endif
