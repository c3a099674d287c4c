/* rc_pages.c - faulting memory in ahead (rc_pages.h) */
#define _DEFAULT_SOURCE /* madvise */
#include "batch/rc_pages.h"

#include <stdint.h>
#include <sys/mman.h>
#include <unistd.h>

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
