/* rc_tmpdir.h - remove the temporary directory trees tests write. */
#ifndef RC_TMPDIR_H
#define RC_TMPDIR_H

#include <errno.h>
#include <ftw.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* one entry of the tree, children before their directory (FTW_DEPTH); a symbolic
 * link is removed itself, never followed (FTW_PHYS); the first failure is kept */
static int rc_rm_tree_errno;
static char rc_rm_tree_failed[4096];

static inline int rc_rm_tree_entry(const char *path, const struct stat *sb, int flag,
                                   struct FTW *ftw) {
  (void)sb;
  (void)ftw;
  int rc = flag == FTW_DP ? rmdir(path) : unlink(path);
  /* FTW_DNR: a directory that cannot be read keeps its entries: its rmdir fails */
  if (rc != 0 && !rc_rm_tree_errno) {
    rc_rm_tree_errno = errno;
    snprintf(rc_rm_tree_failed, sizeof rc_rm_tree_failed, "%s", path);
  }
  return 0; /* go on: remove all that can be */
}

/* remove a directory tree (the directory too); a tree that does not exist is
 * removed already. 0, or -1 with the entry that stayed and why on stderr */
static inline int rc_rm_tree(const char *path) {
  struct stat sb;
  if (!path || !path[0] || strcmp(path, "/") == 0) return -1;
  if (lstat(path, &sb) != 0 && errno == ENOENT) return 0;
  rc_rm_tree_errno = 0;
  rc_rm_tree_failed[0] = '\0';
  /* FTW_MOUNT: a file system mounted inside is not entered (its rmdir fails) */
  if (nftw(path, rc_rm_tree_entry, 16, FTW_DEPTH | FTW_PHYS | FTW_MOUNT) != 0 &&
      !rc_rm_tree_errno) {
    rc_rm_tree_errno = errno;
    snprintf(rc_rm_tree_failed, sizeof rc_rm_tree_failed, "%s", path);
  }
  if (!rc_rm_tree_errno && lstat(path, &sb) == 0) {
    rc_rm_tree_errno = EEXIST;
    snprintf(rc_rm_tree_failed, sizeof rc_rm_tree_failed, "%s", path);
  }
  if (!rc_rm_tree_errno) return 0;
  fprintf(stderr, "cannot remove the test directory %s: %s stays (%s)\n", path,
          rc_rm_tree_failed, strerror(rc_rm_tree_errno));
  return -1;
}

#endif
