/* rc_pages.h - memory a sweep is about to fill: faulted in ahead with one
 * system call instead of one trap a 4 KiB page, and on 2 MB pages where the
 * system allows */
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

/* the process's malloc set up for a sweep, once, before any thread starts:
 * one heap for every thread (glibc's arenas to 1), blocks up to 32 MB served
 * from it, freed memory kept for the next blocks, the heap grown 64 MB at a
 * time. With rc_pages_heap_huge, the sweep's blocks (the lane states of every
 * worker, the ring of batches, the summary's columns and scratch) land on 2 MB
 * pages. false where the C library has no such settings (or
 * RAILCAL_PLAIN_HEAP=1 is set, to measure without): malloc as it was */
bool rc_pages_heap_prepare(void);

/* ask for 2 MB pages (transparent huge pages, MADV_HUGEPAGE) over the heap's
 * free top, where the blocks allocated next come from: a 2 MB page is one
 * trap and one clear where 512 small ones are 512 traps (on this kind of
 * virtual machine 5-9 us each). Memory is counted resident 2 MB at a time.
 * false (nothing changed) when the system has no transparent huge pages, there
 * is no free top, or RAILCAL_PLAIN_HEAP=1 is set; without rc_pages_heap_prepare
 * (a test program) it advises the default heap's free top the same way */
bool rc_pages_heap_huge(void);

#endif
