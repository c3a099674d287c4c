/* rc_pages.h - memory a sweep is about to fill, faulted in ahead with one
 * system call instead of one trap a 4 KiB page */
#ifndef RC_PAGES_H
#define RC_PAGES_H

#include <stdbool.h>
#include <stddef.h>

/* make the whole pages of [p, p + bytes) resident and writable without
 * changing a byte of them (Linux's MADV_POPULATE_WRITE, 5.14 and later).
 * On a virtual machine a page's first touch traps to the hypervisor: faulting
 * the 10 MB a 40 000-sample sweep's summary columns take one page at a time
 * cost the writer about 15 ms, one call about 2 ms. false (and nothing done)
 * where the system cannot: the pages then fault in when first touched, as
 * before */
bool rc_pages_populate(void *p, size_t bytes);

#endif
