/*
 * cd_alloc.h — the kernel's one allocation hook.
 *
 * Every allocation the kernel makes goes through these four functions, so a
 * test can make the k-th of them fail and watch each caller turn it into a
 * clean CD_ENOMEM ("out of memory ...") with nothing leaked (tests/c/
 * test_oom.c). GSL's own allocations are its own and not hooked. Unarmed, the
 * hook costs one relaxed atomic load an allocation.
 */
#ifndef CD_ALLOC_H
#define CD_ALLOC_H

#include <stddef.h>

void *cd_malloc(size_t size);
void *cd_calloc(size_t n, size_t size);
void *cd_realloc(void *p, size_t size);   /* as realloc: NULL on failure, p untouched */
void cd_free(void *p);

/* Testing: from now on, the k-th kernel allocation fails (k >= 1; with sticky,
 * every one after it too); k = 0 disarms. Allocations are counted from the
 * call, by every thread. */
void cd_alloc_fail_at(long k, int sticky);
/* Allocations made, and made to fail, since the last cd_alloc_fail_at. */
long cd_alloc_count(void);
long cd_alloc_failed(void);

#endif
