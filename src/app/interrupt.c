/*
 * interrupt.c — the Ctrl-C rules, in one place.
 *
 * - While code runs (a script, an entry, the REPL's own printing): SIGINT
 *   raises the kernel's interrupt flag, which long kernel loops poll, and
 *   Lua code stops at a safe point with "interrupted!", in any thread.
 * - While a line is read: SIGINT cancels the line (the line editor asks
 *   cd_prompt_interrupted and ends it).
 * - Anywhere else in a REPL session (between entries, after Ctrl-D) it
 *   stops nothing and never ends the program. A script without the REPL
 *   keeps the default action outside its calls, as lua5.4 does.
 *
 * Lua code is stopped as lua.c stops it: the signal handler only sets a hook
 * and the hook raises the error. A hook belongs to one Lua thread, and a
 * thread inherits the hook of the thread that creates it (lua_newthread), so
 * the main thread carries a hook on calls from the start, before user code,
 * and every coroutine gets it. In a coroutine that hook turns itself into a
 * count hook that polls the flag every POLL_COUNT instructions; on the main
 * thread it stays a call hook (a check of two flags a call) and the signal
 * handler sets lua.c's every-instruction hook there. Each thread raises once
 * for a Ctrl-C, as lua.c's one-shot hook does (code that catches the error
 * goes on); a thread's extra space (lua_getextraspace, copied to the threads
 * it creates) records the Ctrl-C it raised for. The user's `coroutine.resume`
 * and `coroutine.wrap` stay the standard library's.
 */
#include <errno.h>
#include <signal.h>
#include <string.h>

#include <lauxlib.h>
#include <lua.h>

#include "app.h"
#include "cd_base.h"

#define POLL_COUNT 1000   /* instructions between two looks at the flag, in a coroutine */
#define BASE_MASK LUA_MASKCALL
#define STOP_MASK (LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT)

static lua_State *main_thread = NULL;
static volatile sig_atomic_t depth = 0;       /* calls under way that Ctrl-C may stop */
static volatile sig_atomic_t signalled = 0;   /* 0, or the number of a SIGINT not yet spent */
static volatile sig_atomic_t sigints = 0;     /* SIGINTs that came while code ran, counted */
static volatile sig_atomic_t at_prompt = 0;   /* a line is being read */
static volatile sig_atomic_t prompt_hit = 0;  /* ... and a Ctrl-C cancelled it */
static int session = 0;                       /* the REPL holds SIGINT for good */
static struct sigaction saved_action;         /* a script's own SIGINT action, outside calls */

/* ------------------------------------------------------------ the hook */

_Static_assert(LUA_EXTRASPACE >= sizeof(int), "a thread's extra space holds the Ctrl-C it raised for");

static int *raised_for(lua_State *L) { return (int *)lua_getextraspace(L); }

/* Raises only for a Ctrl-C, inside a call that may be stopped, while the
 * kernel's flag is still up: a sweep that stopped cleanly lowered it, and
 * internal.interrupt (the tests' flag, raised from Lua) is the kernel's
 * business, not a reason to stop Lua code. */
static void poll_hook(lua_State *L, lua_Debug *ar) {
  (void)ar;
  if (L == main_thread) {
    if (lua_gethookmask(L) != BASE_MASK) lua_sethook(L, poll_hook, BASE_MASK, 0);
  } else if (!(lua_gethookmask(L) & LUA_MASKCOUNT)) {   /* a coroutine's first call */
    lua_sethook(L, poll_hook, BASE_MASK | LUA_MASKCOUNT, POLL_COUNT);
  }
  if (!signalled) return;
  if (!cd_interrupt_pending()) {
    signalled = 0;
    return;
  }
  if (depth > 0 && *raised_for(L) != signalled) {
    *raised_for(L) = signalled;
    luaL_error(L, "interrupted!");
  }
}

void cd_sigint_init(lua_State *L) {
  main_thread = L;
  *raised_for(L) = 0;
  lua_sethook(L, poll_hook, BASE_MASK, 0);
}

/* ------------------------------------------------------------ the signal */

/* Async-signal-safe: flags, the kernel's lock-free atomic, lua_sethook (as
 * lua.c); errno kept. */
static void on_sigint(int sig) {
  (void)sig;
  int saved = errno;
  if (at_prompt) {
    prompt_hit = 1;
  } else {
    cd_interrupt_request();
    sigints = sigints % 1000000 + 1;
    signalled = sigints;
    if (main_thread) lua_sethook(main_thread, poll_hook, STOP_MASK, 1);
  }
  errno = saved;
}

/* No SA_RESTART: a read waiting for a line must return. */
static void catch_sigint(struct sigaction *old) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, old);
}

void cd_sigint_session(void) {
  session = 1;
  catch_sigint(NULL);
}

/* The hook back on the main thread if something cleared it (debug.sethook()
 * with no arguments); a hook the user set is left alone. */
static void keep_hook(void) {
  if (main_thread && lua_gethook(main_thread) == NULL) lua_sethook(main_thread, poll_hook, BASE_MASK, 0);
}

void cd_sigint_enter(void) {
  if (depth == 0) {
    cd_interrupt_clear();
    signalled = 0;
    keep_hook();
    if (!session) catch_sigint(&saved_action);
  }
  depth++;
}

void cd_sigint_leave(void) {
  if (--depth > 0) return;
  if (!session) sigaction(SIGINT, &saved_action, NULL);
  signalled = 0;
  cd_interrupt_clear();
  if (main_thread && lua_gethook(main_thread) == poll_hook) lua_sethook(main_thread, poll_hook, BASE_MASK, 0);
}

/* ------------------------------------------------------------ the prompt */

void cd_prompt_begin(void) {
  cd_interrupt_clear();   /* a Ctrl-C that came after the last call is spent */
  signalled = 0;
  prompt_hit = 0;
  at_prompt = 1;
}

void cd_prompt_end(void) { at_prompt = 0; }

int cd_prompt_interrupted(void) { return prompt_hit; }

void cd_prompt_interrupt(void) { prompt_hit = 1; }
