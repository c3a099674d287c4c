/* rc_small_fs.h - a CLI test's fixture with a small file system of its own: a
 * tmpfs of a given size at a unique mount point (unmounted in the teardown),
 * for full-disk tests; mounted is false where mount is not permitted (the tests
 * skip then). Include after util/rc_cli_fixture.h. */
#ifndef RC_SMALL_FS_H
#define RC_SMALL_FS_H

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <unistd.h>

typedef struct rc_small_fs {
  rc_fx *fx;
  char mnt[64];
  bool mounted;
} rc_small_fs;

/* the CLI fixture and a tmpfs of size (mount's "size=" text: "64k") */
static inline int rc_small_fs_setup(void **state, const char *size) {
  void *fx = NULL;
  if (fx_setup(&fx) != 0) return -1;
  rc_small_fs *w = calloc(1, sizeof *w);
  if (!w) return -1;
  w->fx = fx;
  snprintf(w->mnt, sizeof w->mnt, "/tmp/rc_full_XXXXXX");
  if (!mkdtemp(w->mnt)) return -1;
  char opt[32];
  snprintf(opt, sizeof opt, "size=%s", size);
  w->mounted = mount("tmpfs", w->mnt, "tmpfs", 0, opt) == 0;
  *state = w;
  return 0;
}

static inline int rc_small_fs_teardown(void **state) {
  rc_small_fs *w = *state;
  int rc = 0;
  if (w->mounted && umount2(w->mnt, MNT_DETACH) != 0) {
    fprintf(stderr, "cannot unmount the test file system %s: %s\n", w->mnt, strerror(errno));
    rc = -1;
  } else if (rmdir(w->mnt) != 0) {
    fprintf(stderr, "cannot remove the test mount point %s: %s\n", w->mnt, strerror(errno));
    rc = -1;
  }
  void *fx = w->fx;
  if (fx_teardown(&fx) != 0) rc = -1;
  free(w);
  return rc;
}

#endif
