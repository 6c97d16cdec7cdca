/* app.h — the camdyn program: shared between main.c and repl.c. */
#ifndef CD_APP_H
#define CD_APP_H

#include <lua.h>

/* Runs the function on the stack (with nargs arguments) like lua.c's docall:
 * a message handler adds a traceback, Ctrl-C interrupts Lua code through a
 * hook and the kernel through its flag. Returns a Lua status. */
int cd_app_docall(lua_State *L, int nargs, int nres);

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
