/* rc_pages.c - faulting memory in ahead, on huge pages where it can (rc_pages.h) */
#define _DEFAULT_SOURCE /* madvise, sbrk */
#include "batch/rc_pages.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

bool rc_pages_populate(void *p, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  const long page = sysconf(_SC_PAGESIZE);
  if (!p || page <= 0) return false;
  const uintptr_t mask = (uintptr_t)page - 1;
  uintptr_t lo = ((uintptr_t)p + mask) & ~mask, hi = ((uintptr_t)p + bytes) & ~mask;
  if (hi <= lo) return false;
  return madvise((void *)lo, hi - lo, MADV_POPULATE_WRITE) == 0;
#else
  (void)p, (void)bytes;
  return false;
#endif
}

/* glibc's malloc with the knobs this needs (mallinfo2: 2.33 and later) */
#if defined(__GLIBC__) && defined(M_ARENA_MAX) && defined(M_TOP_PAD) && defined(MADV_HUGEPAGE) && \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 33))
#define RC_PAGES_HEAP 1
#endif

/* the reserve's size and the largest block the heap serves [bytes] */
#define RC_HEAP_RESERVE ((size_t)64 << 20)
#define RC_HEAP_BLOCK_MAX ((size_t)32 << 20)
#define RC_HUGE_PAGE ((size_t)2 << 20)

static bool rc_heap_plain(void) {
  const char *e = getenv("RAILCAL_PLAIN_HEAP");
  return e && *e && strcmp(e, "0") != 0;
}

bool rc_pages_heap_prepare(void) {
#ifdef RC_PAGES_HEAP
  if (rc_heap_plain()) return false;
  /* one heap for every thread, blocks up to 32 MB from it (not a mapping of
   * their own each, new pages every time), freed memory kept for the next
   * blocks, and the heap grown a reserve at a time */
  return mallopt(M_ARENA_MAX, 1) == 1 && mallopt(M_MMAP_THRESHOLD, (int)RC_HEAP_BLOCK_MAX) == 1 &&
         mallopt(M_TRIM_THRESHOLD, (int)RC_HEAP_RESERVE) == 1 &&
         mallopt(M_TOP_PAD, (int)RC_HEAP_RESERVE) == 1;
#else
  return false;
#endif
}

bool rc_pages_heap_huge(void) {
#ifdef RC_PAGES_HEAP
  if (rc_heap_plain()) return false;
  /* the heap's free top (its whole 2 MB pages): where the next blocks come from */
  struct mallinfo2 mi = mallinfo2();
  void *brk = sbrk(0);
  if (brk == (void *)-1 || mi.keepcost == 0) return false;
  const uintptr_t top = (uintptr_t)brk, mask = (uintptr_t)RC_HUGE_PAGE - 1;
  if (mi.keepcost > top) return false;
  uintptr_t lo = (top - mi.keepcost + mask) & ~mask, hi = top & ~mask;
  return hi > lo && madvise((void *)lo, hi - lo, MADV_HUGEPAGE) == 0;
#else
  return false;
#endif
}
