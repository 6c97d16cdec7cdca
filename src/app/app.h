/* app.h — the camdyn program: main.c (the command line, running code),
 * interrupt.c (the Ctrl-C rules), repl.c (the interactive loop), history.c
 * (the history file) and the line editor (lineedit.h). */
#ifndef CD_APP_H
#define CD_APP_H

#include <lua.h>

/* ------------------------------------------------------------ main.c */

/* Runs the function on the stack (with nargs arguments) like lua.c's docall:
 * a message handler adds a traceback and Ctrl-C may stop it. Returns a Lua
 * status. */
int cd_app_docall(lua_State *L, int nargs, int nres);

/* lua_pcall for the program's own calls into Lua between the user's entries
 * (printing, error formatting, the lessons' hook): Ctrl-C may stop them too,
 * as it may cd_app_docall's. Outside both, Ctrl-C stops nothing. */
int cd_app_pcall(lua_State *L, int nargs, int nres);

/* Pushes the loaded module `name` (camdyn, camdyn.repl), through the
 * registry, loading it from package.preload the first time: never through
 * the globals `require` or `camdyn`, which a user's script may have replaced
 * (with a loop nothing could stop). Raises if it is not there: call it
 * inside a protected call. */
void cd_app_push_module(lua_State *L, const char *name);

/* Prints an error message left on the stack by cd_app_docall. */
void cd_app_report(lua_State *L, const char *progname);

/* ------------------------------------------------------------ interrupt.c */

/* Before any user code: a hook on the main thread that every coroutine
 * inherits, through which Ctrl-C stops Lua code in any thread. */
void cd_sigint_init(lua_State *L);

/* Around a call that Ctrl-C may stop (nested calls count): the first catches
 * SIGINT (unless the REPL already does), the last lowers the flag. */
void cd_sigint_enter(void);
void cd_sigint_leave(void);

/* The REPL catches SIGINT for the rest of the program's life: a Ctrl-C
 * between entries or while the program closes never ends the session. */
void cd_sigint_session(void);

/* Around reading a line: a Ctrl-C then cancels the line (the line editor
 * asks cd_prompt_interrupted) instead of stopping code. */
void cd_prompt_begin(void);
void cd_prompt_end(void);
int cd_prompt_interrupted(void);
/* A Ctrl-C the line editor took itself (a pending signal it accepted). */
void cd_prompt_interrupt(void);

/* ------------------------------------------------------------ repl.c */

/* The interactive loop; returns at the end of input (Ctrl-D). */
void cd_repl(lua_State *L);

/* ------------------------------------------------------------ history.c */

#define CD_HISTORY_KEEP 2000   /* entries kept, in the file and in the line editor */

/* Opens the history file ($XDG_STATE_HOME/camdyn/history) and hands its
 * entries to the line editor. */
void cd_history_open(void);

/* An entry the user ran: to the line editor's history and to the file. */
void cd_history_add(const char *entry);

#endif
