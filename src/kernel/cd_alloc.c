/* cd_alloc.c — the kernel's allocation hook (cd_alloc.h). */
#include "cd_alloc.h"

#include <stdatomic.h>
#include <stdlib.h>

static atomic_int armed = 0;       /* a failure is planned */
static atomic_long count = 0;      /* allocations since armed */
static atomic_long failed = 0;
static long fail_at = 0;           /* written only while unarmed */
static int fail_sticky = 0;

/* Counts an allocation of an armed hook; true if it is to fail. */
static int fails(void) {
  if (!atomic_load_explicit(&armed, memory_order_acquire)) return 0;
  long k = atomic_fetch_add_explicit(&count, 1, memory_order_relaxed) + 1;
  if (k == fail_at || (fail_sticky && k > fail_at)) {
    atomic_fetch_add_explicit(&failed, 1, memory_order_relaxed);
    return 1;
  }
  return 0;
}

void *cd_malloc(size_t size) { return fails() ? NULL : malloc(size); }
void *cd_calloc(size_t n, size_t size) { return fails() ? NULL : calloc(n, size); }
void *cd_realloc(void *p, size_t size) { return fails() ? NULL : realloc(p, size); }
void cd_free(void *p) { free(p); }

void cd_alloc_fail_at(long k, int sticky) {
  atomic_store_explicit(&armed, 0, memory_order_release);
  fail_at = k;
  fail_sticky = sticky;
  atomic_store_explicit(&count, 0, memory_order_relaxed);
  atomic_store_explicit(&failed, 0, memory_order_relaxed);
  if (k > 0) atomic_store_explicit(&armed, 1, memory_order_release);
}

long cd_alloc_count(void) { return atomic_load_explicit(&count, memory_order_relaxed); }
long cd_alloc_failed(void) { return atomic_load_explicit(&failed, memory_order_relaxed); }
