/* cdlua.c — helpers shared by the binding files. */
/* realpath (XSI in glibc's headers) */
#define _XOPEN_SOURCE 700
#include "cdlua.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int cdL_error(lua_State *L, const char *fname, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  lua_pushfstring(L, "%s: ", fname);
  lua_pushvfstring(L, fmt, ap);
  va_end(ap);
  lua_concat(L, 2);
  return lua_error(L);
}

void cdL_check_keys(lua_State *L, int idx, const char *fname, const char *prefix,
                    const char *const allowed[]) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) == LUA_TSTRING) {
      const char *k = lua_tostring(L, -1);
      int ok = 0;
      for (int i = 0; allowed[i]; i++)
        if (strcmp(k, allowed[i]) == 0) ok = 1;
      if (!ok) {
        luaL_Buffer b;
        luaL_buffinit(L, &b);
        for (int i = 0; allowed[i]; i++) {
          if (i) luaL_addstring(&b, ", ");
          luaL_addstring(&b, allowed[i]);
        }
        luaL_pushresult(&b);
        cdL_error(L, fname, "unknown option '%s%s' (allowed: %s)", prefix, k, lua_tostring(L, -1));
      }
    } else if (lua_type(L, -1) != LUA_TNUMBER) {
      cdL_error(L, fname, "option keys must be names (got a %s key)", luaL_typename(L, -1));
    }
  }
}

double cdL_opt_number(lua_State *L, int idx, const char *fname, const char *field, double def,
                      int required) {
  lua_getfield(L, idx, field);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    if (required) cdL_error(L, fname, "%s is required", field);
    return def;
  }
  if (!lua_isnumber(L, -1) || lua_type(L, -1) == LUA_TSTRING)
    cdL_error(L, fname, "%s must be a number (got %s)", field, luaL_typename(L, -1));
  double v = lua_tonumber(L, -1);
  lua_pop(L, 1);
  if (!isfinite(v)) cdL_error(L, fname, "%s must be finite (got %f)", field, v);
  return v;
}

void cdL_new_type(lua_State *L, const char *tname, const luaL_Reg *methods, const luaL_Reg *meta) {
  luaL_newmetatable(L, tname);
  luaL_setfuncs(L, meta, 0);
  lua_newtable(L);
  luaL_setfuncs(L, methods, 0);
  lua_getfield(L, -2, "__index");
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    lua_setfield(L, -2, "__index");
  } else {
    /* keep the methods table reachable for completion and help */
    lua_pop(L, 1);
    lua_setfield(L, -2, "methods");
  }
  lua_pushstring(L, tname);
  lua_setfield(L, -2, "__name");
  lua_pop(L, 1);
}

/* ------------------------------------------------------------- lifetimes */

/* The registry marks each handle type's metatable by its address, so
 * cdL_tohandle recognizes one without allocating (it runs between a kernel
 * run and the handle that will own its result). */
void cdL_handle_type(lua_State *L, const char *tname) {
  luaL_getmetatable(L, tname);
  const void *mt = lua_topointer(L, -1);
  lua_pop(L, 1);
  lua_pushboolean(L, 1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, mt);
}

cdL_handle *cdL_tohandle(lua_State *L, int idx) {
  if (lua_type(L, idx) != LUA_TUSERDATA || !lua_getmetatable(L, idx)) return NULL;
  const void *mt = lua_topointer(L, -1);
  lua_pop(L, 1);
  int is = lua_rawgetp(L, LUA_REGISTRYINDEX, mt) == LUA_TBOOLEAN;
  lua_pop(L, 1);
  return is ? lua_touserdata(L, idx) : NULL;
}

cdL_handle *cdL_handle_new(lua_State *L, const char *tname, int nuv, void (*destroy)(void *)) {
  cdL_handle *h = lua_newuserdatauv(L, sizeof *h, nuv);
  memset(h, 0, sizeof *h);
  h->destroy = destroy;
  luaL_setmetatable(L, tname);
  return h;
}

void cdL_handle_set(cdL_handle *h, void *obj, cdL_handle *parent) {
  h->obj = obj;
  h->parent = parent;
  if (parent) parent->borrows++;
}

/* Frees the object of a closed handle that nothing borrows, then gives back
 * its borrow on the parent, which may free that in turn. */
static void collect(cdL_handle *h) {
  while (h && h->closed && h->borrows == 0 && h->obj) {
    h->destroy(h->obj);
    h->obj = NULL;
    cdL_handle *p = h->parent;
    h->parent = NULL;
    if (p) p->borrows--;
    h = p;
  }
}

void *cdL_handle_check(lua_State *L, int idx, const char *tname, const char *what) {
  cdL_handle *h = luaL_checkudata(L, idx, tname);
  if (h->closed || !h->obj)
    luaL_argerror(L, idx, lua_pushfstring(L, "%s is closed (its __close or __gc has run): make a new one", what));
  return h->obj;
}

cdL_handle *cdL_handle_test(lua_State *L, int idx, const char *tname) {
  cdL_handle *h = luaL_testudata(L, idx, tname);
  return h && !h->closed && h->obj ? h : NULL;
}

void cdL_handle_close(cdL_handle *h) {
  h->closed = 1;
  collect(h);
}

#define CD_GUARD_MT "camdyn.Guard"

/* A guard: user value 1 lists the handle userdata it holds (and keeps alive). */
typedef struct guard { int n; } guard;

static int guard_close(lua_State *L) {
  guard *g = luaL_checkudata(L, 1, CD_GUARD_MT);
  if (lua_getiuservalue(L, 1, 1) == LUA_TTABLE) {
    for (int i = 1; i <= g->n; i++) {
      lua_rawgeti(L, -1, i);
      cdL_handle *h = lua_touserdata(L, -1);
      if (h) {
        h->borrows--;
        collect(h);
      }
      lua_pop(L, 1);
    }
  }
  g->n = 0;
  lua_pushnil(L);
  lua_setiuservalue(L, 1, 1);
  return 0;
}

int cdL_guard_new(lua_State *L) {
  guard *g = lua_newuserdatauv(L, sizeof *g, 1);
  g->n = 0;
  lua_newtable(L);
  lua_setiuservalue(L, -2, 1);
  if (luaL_newmetatable(L, CD_GUARD_MT)) {
    lua_pushcfunction(L, guard_close);
    lua_setfield(L, -2, "__close");
    lua_pushcfunction(L, guard_close);
    lua_setfield(L, -2, "__gc");
    lua_pushliteral(L, "camdyn");
    lua_setfield(L, -2, "__metatable");
  }
  lua_setmetatable(L, -2);
  int idx = lua_gettop(L);
  lua_toclose(L, idx);
  return idx;
}

void cdL_guard_hold(lua_State *L, int gidx, int idx) {
  idx = lua_absindex(L, idx);
  guard *g = luaL_checkudata(L, gidx, CD_GUARD_MT);
  cdL_handle *h = lua_touserdata(L, idx);
  lua_getiuservalue(L, gidx, 1);
  lua_pushvalue(L, idx);
  lua_rawseti(L, -2, g->n + 1);   /* recorded before it is held: an error here holds nothing */
  lua_pop(L, 1);
  g->n++;
  h->borrows++;
}

/* ----------------------------------------------------------- options */

/* A copy of the table at idx, its tables copied too (raw: what pairs sees,
 * without metatables; a table met twice is copied once, so cycles and shared
 * subtables keep their shape); other values (cams, functions) are shared.
 * `seen` (an absolute index) maps originals to copies. Leaves the copy on top. */
static void copy_table(lua_State *L, int idx, int seen, int depth, const char *what) {
  idx = lua_absindex(L, idx);
  if (depth > 64) luaL_error(L, "%s nest more than 64 tables deep", what);
  luaL_checkstack(L, 6, what);
  lua_pushvalue(L, idx);
  if (lua_rawget(L, seen) == LUA_TTABLE) return;
  lua_pop(L, 1);
  lua_newtable(L);
  int copy = lua_gettop(L);
  lua_pushvalue(L, idx);
  lua_pushvalue(L, copy);
  lua_rawset(L, seen);
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    if (lua_type(L, -1) == LUA_TTABLE) {
      copy_table(L, -1, seen, depth + 1, what);
      lua_replace(L, -2);
    }
    lua_pushvalue(L, -2);
    lua_insert(L, -2);
    lua_rawset(L, copy);
  }
}

void cdL_push_copy(lua_State *L, int idx, const char *what) {
  idx = lua_absindex(L, idx);
  lua_newtable(L);
  int seen = lua_gettop(L);
  copy_table(L, idx, seen, 0, what);
  lua_remove(L, seen);
}

/* ------------------------------------------------------------- files */

int cdL_tempfile(const char *path, char *tmp, size_t n) {
  const char *slash = strrchr(path, '/');
  const char *base = slash ? slash + 1 : path;
  int dirlen = slash ? (int)(slash - path + 1) : 0;
  if (!*base) {
    errno = EISDIR;
    return -1;
  }
  if (snprintf(tmp, n, "%.*s.%s.XXXXXX", dirlen, path, base) >= (int)n) {   /* hidden, beside path */
    errno = ENAMETOOLONG;
    return -1;
  }
  int fd = mkstemp(tmp);
  if (fd < 0) return -1;
  /* mkstemp makes it 0600: the mode of the file it replaces, or fopen's */
  struct stat st;
  if (stat(path, &st) == 0 && S_ISREG(st.st_mode)) {
    fchmod(fd, st.st_mode & 07777);
  } else {
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
  }
  return fd;
}

static char *dupstr(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* What a writer may do at a path (issue 20.2): renaming a temporary file over
 * whatever the path names turned a symbolic link into a plain file and, as
 * root, replaced /dev/null. Only a regular file or a new name is replaced;
 * a link is written through to the regular file it names; a FIFO or a
 * character device (a terminal, /dev/null) is written in place; anything else
 * is refused with the reason. */
int cdL_write_target(const char *path, char **target, char *msg, size_t msglen) {
  struct stat lst, st;
  *target = NULL;
  const char *why = NULL;
  int e = 0;
  if (lstat(path, &lst) != 0) {
    if (errno != ENOENT) {
      e = errno;
      goto fail;
    }
    if (!(*target = dupstr(path))) {   /* a new name */
      e = ENOMEM;
      goto fail;
    }
    return CDL_TARGET_FILE;
  }
  if (S_ISLNK(lst.st_mode)) {
    if (stat(path, &st) != 0) {
      if (errno == ENOENT) why = "is a symbolic link to a file that does not exist (write to the file itself, or remove the link)";
      else e = errno;
      goto fail;
    }
  } else {
    st = lst;
  }
  if (S_ISREG(st.st_mode)) {
    /* through a link: the temporary file goes beside the file it names, and
       the rename replaces that file, not the link */
    *target = S_ISLNK(lst.st_mode) ? realpath(path, NULL) : dupstr(path);
    if (!*target) {
      e = errno ? errno : ENOMEM;
      goto fail;
    }
    return CDL_TARGET_FILE;
  }
  if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) return CDL_TARGET_IN_PLACE;
  why = S_ISDIR(st.st_mode)    ? "is a directory"
        : S_ISBLK(st.st_mode)  ? "is a block device (camdyn writes files, FIFOs and terminals only)"
        : S_ISSOCK(st.st_mode) ? "is a socket (camdyn writes files, FIFOs and terminals only)"
                               : "is not a regular file";
fail:
  if (msg && msglen) {
    if (why) snprintf(msg, msglen, "cannot write '%s': it %s", path, why);
    else snprintf(msg, msglen, "cannot write '%s': %s", path, strerror(e));
  }
  errno = e ? e : EINVAL;
  return -1;
}

/* A FIFO or a character device, written where it is: opened without
 * blocking, so a FIFO nobody reads is an error and never a hang. */
static int write_in_place(const char *path, cdL_writer write, void *ud, char *msg, size_t msglen) {
  int e = 0;
  int fd = open(path, O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    e = errno;
    if (msg && msglen) {
      if (e == ENXIO) snprintf(msg, msglen, "cannot write '%s': it is a FIFO that no program is reading", path);
      else snprintf(msg, msglen, "cannot write '%s': %s", path, strerror(e));
    }
    errno = e;
    return -1;
  }
  int fl = fcntl(fd, F_GETFL);
  if (fl >= 0) fcntl(fd, F_SETFL, fl & ~O_NONBLOCK);
  FILE *fp = fdopen(fd, "w");
  if (!fp) {
    e = errno;
    close(fd);
  } else {
    errno = 0;
    if (write(fp, ud) != 0) e = errno ? errno : EIO;
    if (fflush(fp) != 0 && !e) e = errno;
    if (fclose(fp) != 0 && !e) e = errno;
  }
  if (!e) return 0;
  if (msg && msglen) snprintf(msg, msglen, "cannot write '%s': %s", path, strerror(e));
  errno = e;
  return -1;
}

int cdL_write_atomic(const char *path, cdL_writer write, void *ud, char *msg, size_t msglen) {
  char *target = NULL;
  int kind = cdL_write_target(path, &target, msg, msglen);
  if (kind < 0) return -1;
  if (kind == CDL_TARGET_IN_PLACE) return write_in_place(path, write, ud, msg, msglen);
  size_t n = strlen(target) + 16;
  char *tmp = malloc(n);
  int e = 0, fd = -1;
  if (!tmp) {
    e = ENOMEM;
    goto fail;
  }
  fd = cdL_tempfile(target, tmp, n);
  if (fd < 0) {
    e = errno;
    free(tmp);
    tmp = NULL;
    goto fail;
  }
  FILE *fp = fdopen(fd, "w");
  if (!fp) {
    e = errno;
    close(fd);
    goto fail;
  }
  errno = 0;
  if (write(fp, ud) != 0) e = errno ? errno : EIO;
  if (!e && fflush(fp) != 0) e = errno;
  if (!e && fsync(fileno(fp)) != 0 && errno != EINVAL) e = errno;
  if (fclose(fp) != 0 && !e) e = errno;
  if (!e && rename(tmp, target) != 0) e = errno;
  if (!e) {
    free(tmp);
    free(target);
    return 0;
  }
fail:
  if (tmp) {
    unlink(tmp);
    free(tmp);
  }
  free(target);
  if (msg && msglen) snprintf(msg, msglen, "cannot write '%s': %s", path, strerror(e));
  errno = e;
  return -1;
}

const char *cdL_checkpath(lua_State *L, int idx, const char *fname) {
  size_t n;
  if (lua_type(L, idx) != LUA_TSTRING)
    cdL_error(L, fname, "the file name must be a string (got %s)", luaL_typename(L, idx));
  const char *path = lua_tolstring(L, idx, &n);
  if (n == 0) cdL_error(L, fname, "the file name is empty");
  if (strlen(path) != n) cdL_error(L, fname, "the file name must not contain a NUL byte");
  return path;
}
