/* rc_tmpdir.h - remove the temporary directory trees tests write. */
#ifndef RC_TMPDIR_H
#define RC_TMPDIR_H

#include <dirent.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* remove a directory tree (symbolic links are removed, not followed) */
static inline void rc_rm_tree(const char *path) {
  DIR *d = opendir(path);
  if (!d) {
    unlink(path);
    return;
  }
  struct dirent *e;
  while ((e = readdir(d))) {
    if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0) continue;
    char p[PATH_MAX + 64];
    if (snprintf(p, sizeof p, "%s/%s", path, e->d_name) >= (int)sizeof p) continue;
    struct stat sb;
    if (lstat(p, &sb) == 0 && S_ISDIR(sb.st_mode))
      rc_rm_tree(p);
    else
      unlink(p);
  }
  closedir(d);
  rmdir(path);
}

#endif
