/* test_pages.c - faulting memory in ahead (batch/rc_pages.c): the bytes stay
 * as they were, the whole pages inside the range become resident, the pages
 * it only partly covers are left alone. */
#define _DEFAULT_SOURCE /* mmap's MAP_ANONYMOUS, mincore */
#include <setjmp.h>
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_bytes_unchanged),
      cmocka_unit_test(test_whole_pages_resident),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
