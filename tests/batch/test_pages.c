/* test_pages.c - faulting memory in ahead (batch/rc_pages.c): the bytes stay
 * as they were, the whole pages inside the range become resident, the pages
 * it only partly covers are left alone; after the heap's set-up a sweep-sized
 * block lands on 2 MB pages where the system has transparent huge pages. */
#define _DEFAULT_SOURCE /* mmap's MAP_ANONYMOUS, mincore */
#include <setjmp.h>
#include <stdio.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>
#include <cmocka.h>

#include "batch/rc_pages.h"

enum { RC_T_PAGES = 64 };

/* how many of the n pages from p are resident */
static size_t resident(unsigned char *p, size_t n, size_t page) {
  unsigned char vec[RC_T_PAGES];
  assert_int_equal(mincore(p, n * page, vec), 0);
  size_t k = 0;
  for (size_t i = 0; i < n; i++) k += vec[i] & 1;
  return k;
}

/* a range already written keeps every byte */
static void test_bytes_unchanged(void **state) {
  (void)state;
  const size_t n = 3u << 20;
  unsigned char *p = malloc(n);
  assert_non_null(p);
  for (size_t i = 0; i < n; i++) p[i] = (unsigned char)(i * 2654435761u >> 13);
  rc_pages_populate(p + 17, n - 40);
  for (size_t i = 0; i < n; i++)
    if (p[i] != (unsigned char)(i * 2654435761u >> 13)) fail_msg("byte %zu changed", i);
  free(p);
}

/* fresh pages: none resident before, the whole ones inside the range after,
 * the partly covered first and last untouched, their bytes still zero */
static void test_whole_pages_resident(void **state) {
  (void)state;
  const size_t page = (size_t)sysconf(_SC_PAGESIZE);
  unsigned char *p = mmap(NULL, RC_T_PAGES * page, PROT_READ | PROT_WRITE,
                          MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  assert_true(p != MAP_FAILED);
  assert_int_equal(resident(p, RC_T_PAGES, page), 0);
  /* from the middle of page 1 to the middle of page 61: pages 2..60 */
  bool done = rc_pages_populate(p + page + page / 2, 60 * page);
  if (done) {
    assert_int_equal(resident(p + 2 * page, 59, page), 59);
    assert_int_equal(resident(p, 2, page), 0);
    assert_int_equal(resident(p + 61 * page, 3, page), 0);
  } else {
    /* a kernel before 5.14: nothing done, nothing resident */
    assert_int_equal(resident(p, RC_T_PAGES, page), 0);
  }
  /* less than a whole page, or nothing: false, nothing done */
  assert_false(rc_pages_populate(p + 62 * page + 1, page - 2));
  assert_false(rc_pages_populate(NULL, 0));
  assert_int_equal(resident(p + 62 * page, 2, page), 0);
  /* (reading maps pages in: last) */
  for (size_t i = 0; i < RC_T_PAGES * page; i += 997) assert_int_equal(p[i], 0);
  munmap(p, RC_T_PAGES * page);
}

/* the kB of 2 MB pages /proc/self/smaps counts in the mappings that overlap
 * [p, p + n) (the advice splits the heap's mapping at 2 MB boundaries); -1
 * when it cannot be read */
static long huge_kb_in(const void *p, size_t n) {
  FILE *f = fopen("/proc/self/smaps", "r");
  if (!f) return -1;
  char line[512];
  bool in = false;
  long sum = 0, kb;
  const uintptr_t a = (uintptr_t)p, b = a + n;
  while (fgets(line, sizeof line, f)) {
    unsigned long lo, hi;
    if (sscanf(line, "%lx-%lx ", &lo, &hi) == 2 && strchr(line, '-') < strchr(line, ' '))
      in = a < hi && lo < b;
    else if (in && sscanf(line, "AnonHugePages: %ld kB", &kb) == 1)
      sum += kb;
  }
  fclose(f);
  return sum;
}

/* whether the system gives 2 MB pages to memory that asks (THP not "never") */
static bool thp_available(void) {
  FILE *f = fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
  if (!f) return false;
  char line[128] = "";
  bool ok = fgets(line, sizeof line, f) && !strstr(line, "[never]");
  fclose(f);
  return ok;
}

/* after the set-up, a block of 8 MB allocated past rc_pages_heap_huge comes
 * from the heap (not a mapping of its own) and, populated, is on 2 MB pages;
 * its bytes are what was written */
static void test_heap_huge(void **state) {
  (void)state;
  unsetenv("RAILCAL_PLAIN_HEAP");
  if (!rc_pages_heap_prepare()) {
    print_message("this C library has no such malloc settings: nothing to check\n");
    skip();
  }
  void *probe = malloc(1 << 20); /* grows the heap by the reserve */
  assert_non_null(probe);
  bool advised = rc_pages_heap_huge();
  const size_t n = (size_t)8 << 20;
  unsigned char *p = malloc(n);
  assert_non_null(p);
  /* from the heap: below the break */
  assert_true((uintptr_t)p + n <= (uintptr_t)sbrk(0));
  rc_pages_populate(p, n);
  for (size_t i = 0; i < n; i += 4093) p[i] = (unsigned char)i;
  long kb = huge_kb_in(p, n);
  if (thp_available()) {
    assert_true(advised);
    /* at least the 3 whole 2 MB pages an 8 MB block always holds */
    if (kb < 3 * 2048) fail_msg("%ld kB on 2 MB pages, expected >= 6144", kb);
  } else {
    print_message("transparent huge pages are off here: %ld kB, not checked\n", kb);
  }
  for (size_t i = 0; i < n; i += 4093) assert_int_equal(p[i], (unsigned char)i);
  free(p);
  free(probe);
}

/* RAILCAL_PLAIN_HEAP=1: nothing set up, nothing asked */
static void test_heap_plain(void **state) {
  (void)state;
  setenv("RAILCAL_PLAIN_HEAP", "1", 1);
  assert_false(rc_pages_heap_prepare());
  assert_false(rc_pages_heap_huge());
  unsetenv("RAILCAL_PLAIN_HEAP");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bytes_unchanged),
      cmocka_unit_test(test_whole_pages_resident),
      cmocka_unit_test(test_heap_plain),
      cmocka_unit_test(test_heap_huge),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
