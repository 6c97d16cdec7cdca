/* embedded.h — the files of lua/, docs/ and lessons/ compiled into the binary (cmake/embed.cmake). */
#ifndef CD_EMBEDDED_H
#define CD_EMBEDDED_H
#include <stddef.h>

typedef struct cd_embedded {
  const char *name;   /* file name, e.g. "camdyn.lua" */
  int kind;           /* 0 Lua source, 1 documentation, 2 lesson */
  const char *data;   /* NUL-terminated contents */
  size_t len;
} cd_embedded;

extern const cd_embedded cd_embedded_files[];
#endif
