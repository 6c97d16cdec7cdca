/* test_oom.c — allocation-failure injection (issue 13): a Lua state whose
 * allocator fails the k-th allocation (and, sticky, every one after it: Lua
 * retries a failed allocation once after an emergency collection), and the
 * kernel's hook (cd_alloc.h) failing its k-th. The driver, tests/fuzz/oom.lua,
 * runs each scenario for k = 1, 2, ... until it succeeds: every failure must
 * be a clean "out of memory" / "not enough memory" error, nothing may crash
 * or leak (ASan + LSan in make asan), and camdyn must work afterwards.
 *
 *   test_oom tests/fuzz/oom.lua [--full]
 *
 * Lua sees oom.run(which, k, sticky, f) -> ok, result-or-error, allocations,
 * failures, with which "lua" or "kernel": f is called under lua_pcall with
 * the counter armed, and disarmed before anything is pushed. */
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cd_alloc.h"
#include "cdlua.h"

static int lua_armed, lua_sticky;
static long lua_fail_at, lua_count, lua_failed;

/* Only growing allocations fail: Lua assumes a shrinking one never does. */
static void *oom_alloc(void *ud, void *ptr, size_t osize, size_t nsize) {
  (void)ud;
  if (nsize == 0) {
    free(ptr);
    return NULL;
  }
  if (lua_armed && (ptr == NULL || nsize > osize)) {
    long k = ++lua_count;
    if (k == lua_fail_at || (lua_sticky && k > lua_fail_at)) {
      lua_failed++;
      return NULL;
    }
  }
  return realloc(ptr, nsize);
}

static int l_run(lua_State *L) {
  const char *which = luaL_checkstring(L, 1);
  lua_Integer k = luaL_checkinteger(L, 2);
  int sticky = lua_toboolean(L, 3);
  luaL_checktype(L, 4, LUA_TFUNCTION);
  int kernel = strcmp(which, "kernel") == 0;
  if (!kernel && strcmp(which, "lua") != 0) return luaL_error(L, "oom.run: which must be \"lua\" or \"kernel\"");
  lua_settop(L, 4);
  luaL_checkstack(L, 8, NULL);   /* before arming: the results need room */
  if (kernel) {
    cd_alloc_fail_at((long)k, sticky);
  } else {
    lua_count = lua_failed = 0;
    lua_fail_at = (long)k;
    lua_sticky = sticky;
    lua_armed = 1;
  }
  int st = lua_pcall(L, 0, 1, 0);
  long count, failed;
  if (kernel) {
    count = cd_alloc_count();
    failed = cd_alloc_failed();
    cd_alloc_fail_at(0, 0);
  } else {
    lua_armed = 0;
    count = lua_count;
    failed = lua_failed;
  }
  lua_pushboolean(L, st == LUA_OK);
  lua_insert(L, -2);
  lua_pushinteger(L, count);
  lua_pushinteger(L, failed);
  return 4;
}

static int pmain(lua_State *L) {
  int argc = (int)lua_tointeger(L, 1);
  char **argv = lua_touserdata(L, 2);
  luaL_openlibs(L);
  luaL_requiref(L, "camdyn", cd_luaopen_camdyn, 1);
  lua_pop(L, 1);
  lua_newtable(L);
  lua_pushcfunction(L, l_run);
  lua_setfield(L, -2, "run");
  lua_setglobal(L, "oom");
  lua_createtable(L, argc, 0);
  for (int i = 0; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i);
  }
  lua_setglobal(L, "arg");
  if (luaL_loadfile(L, argv[0]) != LUA_OK) return lua_error(L);
  lua_call(L, 0, 0);
  return 0;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: test_oom script.lua [args]\n");
    return 2;
  }
  lua_State *L = lua_newstate(oom_alloc, NULL);
  if (!L) return 2;
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc - 1);
  lua_pushlightuserdata(L, argv + 1);
  int st = lua_pcall(L, 2, 0, 0);
  if (st != LUA_OK) fprintf(stderr, "test_oom: %s\n", lua_tostring(L, -1));
  lua_close(L);
  return st == LUA_OK ? 0 : 1;
}
