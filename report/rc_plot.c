/* rc_plot.c - gnuplot plots: data and script files, one gnuplot process per plot
 * (fork/exec, no shell), checked outputs. */
#include "report/rc_plot.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

/* gnuplot's stderr kept for the error message [bytes] */
#define RC_PLOT_ERR_KEEP 1536

const char *const rc_plot_colors[8] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                       "#9467bd", "#8c564b", "#e377c2", "#17becf"};

const char *rc_plot_outcome_color(const char *outcome) {
  static const struct {
    const char *name, *color;
  } map[] = {{"ENGAGED", "#1f77b4"},       {"BLOCKOUT", "#d62728"},     {"SYNC_FAIL", "#ff7f0e"},
             {"EARLY_UNBLOCK", "#9467bd"}, {"DESYNC_ABORT", "#8c564b"}, {"TIMEOUT", "#7f7f7f"},
             {"NUMERIC", "#e377c2"},       {"NEUTRAL", "#17becf"}};
  for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
    if (outcome && strcmp(outcome, map[i].name) == 0) return map[i].color;
  return "#bcbd22";
}

/* ---- finding gnuplot ---- */

static bool rc_is_executable(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && S_ISREG(sb.st_mode) && access(path, X_OK) == 0;
}

/* name as a path (it has a slash) or looked up on PATH */
static bool rc_find_exe(const char *name, char *out, size_t size) {
  if (!name || !name[0]) return false;
  if (strchr(name, '/')) {
    if (!rc_is_executable(name)) return false;
    snprintf(out, size, "%s", name);
    return true;
  }
  const char *path = getenv("PATH");
  if (!path) return false;
  for (const char *at = path;;) {
    size_t len = strcspn(at, ":");
    char cand[PATH_MAX];
    int w = snprintf(cand, sizeof cand, "%.*s%s%s", (int)len, at, len ? "/" : "", name);
    if (w > 0 && (size_t)w < sizeof cand && rc_is_executable(cand)) {
      snprintf(out, size, "%s", cand);
      return true;
    }
    if (!at[len]) break;
    at += len + 1;
  }
  return false;
}

bool rc_gnuplot_find(char *path, size_t size) {
  const char *env = getenv(RC_GNUPLOT_ENV);
  return rc_find_exe(env && env[0] ? env : "gnuplot", path, size);
}

/* ---- directories ---- */

/* only the last component is created: a typo in a parent (/nonexist/p) is
 * refused naming the parent, not created at the root */
rc_status rc_mkdir_p(const char *dir, rc_diag *diag) {
  char buf[PATH_MAX];
  struct stat sb;
  if (!dir || !dir[0]) return rc_diag_fail(diag, RC_ERR_IO, "no output directory given");
  if (snprintf(buf, sizeof buf, "%s", dir) >= (int)sizeof buf)
    return rc_diag_fail(diag, RC_ERR_IO, "output directory name too long: %.200s", dir);
  if (mkdir(dir, 0777) != 0 && errno != EEXIST) {
    int err = errno;
    /* the parent: dir without its trailing slashes and last component */
    size_t n = strlen(buf);
    while (n > 1 && buf[n - 1] == '/') buf[--n] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
      snprintf(buf, sizeof buf, ".");
    else
      slash[slash == buf ? 1 : 0] = '\0';
    if (err == ENOENT)
      return rc_diag_fail(diag, RC_ERR_IO, "cannot create directory %s: its parent %s does not "
                          "exist; expected a directory in an existing one (create the parent "
                          "first)", dir, buf);
    return rc_diag_fail(diag, RC_ERR_IO, "cannot create directory %s: %s", dir, strerror(err));
  }
  if (stat(dir, &sb) != 0 || !S_ISDIR(sb.st_mode))
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write into %s: it is not a directory", dir);
  if (access(dir, W_OK) != 0)
    return rc_diag_fail(diag, RC_ERR_IO, "cannot write into directory %s: %s", dir,
                        strerror(errno));
  return RC_OK;
}

/* ---- scripts ---- */

void rc_gp_str(FILE *f, const char *s) {
  fputc('"', f);
  for (; s && *s; s++) {
    if (*s == '"' || *s == '\\')
      fprintf(f, "\\%c", *s);
    else if (*s == '\n')
      fputs("\\n", f);
    else if ((unsigned char)*s >= 0x20)
      fputc(*s, f);
  }
  fputc('"', f);
}

static FILE *rc_plot_open(const rc_plot *p, const char *ext, rc_diag *diag) {
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 8];
  snprintf(path, sizeof path, "%s/%s.%s", p->dir, p->name, ext);
  FILE *f = fopen(path, "w");
  if (!f) rc_diag_fail(diag, RC_ERR_IO, "cannot write %s: %s", path, strerror(errno));
  return f;
}

rc_status rc_plot_begin(rc_plot *p, const char *dir, const char *name, int width, int height,
                        const char *what, rc_diag *diag) {
  memset(p, 0, sizeof *p);
  if (strlen(name) > RC_PLOT_NAME_MAX || strlen(dir) >= sizeof p->dir)
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "plot name or directory too long: %s", name);
  snprintf(p->dir, sizeof p->dir, "%s", dir);
  snprintf(p->name, sizeof p->name, "%s", name);
  p->width = width;
  p->height = height;
  p->dat = rc_plot_open(p, "dat", diag);
  if (!p->dat) return RC_ERR_IO;
  p->gp = rc_plot_open(p, "gp", diag);
  if (!p->gp) {
    fclose(p->dat);
    p->dat = NULL;
    return RC_ERR_IO;
  }
  fprintf(p->dat,
          "# %s.dat - %s (railcal)\n# data of %s.gp; blocks are separated by two "
          "blank lines (gnuplot: index 0, 1, ...)\n",
          name, what, name);
  FILE *g = p->gp;
  fprintf(g,
          "# %s.gp - %s (railcal)\n"
          "# remake %s.png and %s.svg from %s.dat: run `gnuplot %s.gp` in this directory;\n"
          "# restyle freely (colours, ranges, titles): everything below is plain gnuplot 5.\n"
          "set encoding utf8\n"
          "do for [rc_term = 1:2] {\n"
          "  if (rc_term == 1) {\n"
          "    set terminal pngcairo size %d,%d noenhanced font \"DejaVu Sans,12\" "
          "background rgb \"white\"\n"
          "    set output \"%s.png\"\n"
          "  } else {\n"
          "    set terminal svg size %d,%d dynamic noenhanced font \"DejaVu Sans,12\" "
          "background rgb \"white\"\n"
          "    set output \"%s.svg\"\n"
          "  }\n"
          "  reset\n"
          "  set encoding utf8\n"
          "  set border lc rgb \"#555555\"\n"
          "  set grid lc rgb \"#dddddd\" lw 1 dt 1\n"
          "  set key opaque box lc rgb \"#cccccc\"\n"
          "  set style fill solid 0.85 noborder\n",
          name, what, name, name, name, name, width, height, name, width, height, name);
  return RC_OK;
}

/* remove the plot's files: nothing of a plot that failed is left as if complete */
static void rc_plot_remove(const rc_plot *p) {
  static const char *const ext[] = {"dat", "gp", "png", "svg"};
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 8];
  for (int k = 0; k < 4; k++) {
    snprintf(path, sizeof path, "%s/%s.%s", p->dir, p->name, ext[k]);
    unlink(path);
  }
}

void rc_plot_abort(rc_plot *p) {
  if (!p) return;
  bool open = p->dat || p->gp;
  if (p->dat) fclose(p->dat);
  if (p->gp) fclose(p->gp);
  p->dat = p->gp = NULL;
  if (open) rc_plot_remove(p);
}

/* why an image gnuplot left short or missing could not be written: railcal
 * appends up to 64 kB to it itself (the files are removed after) and keeps
 * the system's error, ENOSPC on a full disk, EFBIG past a file-size limit,
 * EDQUOT over a quota; 0 when the file system takes the bytes (then the fault
 * is gnuplot's). SIGXFSZ is ignored meanwhile: past the limit the write must
 * fail, not kill railcal */
static int rc_image_write_errno(const char *path) {
  int fd = open(path, O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) return errno;
  struct sigaction ign = {0}, old;
  ign.sa_handler = SIG_IGN;
  sigemptyset(&ign.sa_mask);
  bool masked = sigaction(SIGXFSZ, &ign, &old) == 0;
  static const char zeros[4096];
  int err = 0;
  for (size_t done = 0; done < 65536 && !err;) {
    ssize_t got = write(fd, zeros, sizeof zeros);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) err = got < 0 ? errno : EIO;
    else done += (size_t)got;
  }
  if (!err && fsync(fd) != 0 && errno != EINVAL) err = errno;
  if (close(fd) != 0 && !err && errno != EINTR) err = errno;
  if (masked) sigaction(SIGXFSZ, &old, NULL);
  return err;
}

/* an image gnuplot could not write whole: the file system names the cause
 * (the failed write's error, or ENOSPC when it has no room left) */
static rc_status rc_image_fail(const rc_plot *p, const char *ext, const char *err,
                               rc_diag *diag) {
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 8];
  snprintf(path, sizeof path, "%s/%s.%s", p->dir, p->name, ext);
  int why = rc_image_write_errno(path);
  struct statvfs fs;
  if (!why && statvfs(p->dir, &fs) == 0 && (unsigned long long)fs.f_bavail * fs.f_frsize < 65536)
    why = ENOSPC;
  rc_plot_remove(p);
  if (why)
    return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s: %s (gnuplot wrote it "
                        "incomplete; the plot's files are removed)",
                        path, strerror(why));
  return rc_diag_fail(diag, RC_ERR_INTERNAL, "gnuplot ran %s/%s.gp but wrote no valid %s.%s%s%s",
                      p->dir, p->name, p->name, ext, err[0] ? ": " : "", err);
}

/* ---- checking the images ---- */

bool rc_png_valid(const char *path, int *w, int *h) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char b[24];
  FILE *f = fopen(path, "rb");
  if (!f) return false;
  size_t got = fread(b, 1, sizeof b, f);
  fclose(f);
  if (got != sizeof b || memcmp(b, sig, 8) != 0) return false;
  /* the first chunk: length 13, type IHDR, width and height (big endian) */
  unsigned long len =
      (unsigned long)b[8] << 24 | (unsigned long)b[9] << 16 | (unsigned long)b[10] << 8 | b[11];
  if (len != 13 || memcmp(b + 12, "IHDR", 4) != 0) return false;
  unsigned long ww =
      (unsigned long)b[16] << 24 | (unsigned long)b[17] << 16 | (unsigned long)b[18] << 8 | b[19];
  unsigned long hh =
      (unsigned long)b[20] << 24 | (unsigned long)b[21] << 16 | (unsigned long)b[22] << 8 | b[23];
  if (ww == 0 || hh == 0) return false;
  /* complete: the file ends with the IEND chunk (a full disk cuts it short) */
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  unsigned char e[12];
  f = fopen(path, "rb");
  if (!f) return false;
  bool whole = fseek(f, -12, SEEK_END) == 0 && fread(e, 1, 12, f) == 12 && !memcmp(e, iend, 12);
  fclose(f);
  if (!whole) return false;
  if (w) *w = (int)ww;
  if (h) *h = (int)hh;
  return true;
}

/* a file is an SVG document: non-empty, an <svg element and its end tag */
bool rc_svg_valid(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return false;
  /* the opening element is near the start, the end tag near the end */
  char head[2048 + 1], tail[512 + 1];
  size_t n = fread(head, 1, sizeof head - 1, f);
  head[n] = '\0';
  bool ok = n > 0 && strstr(head, "<svg") != NULL;
  if (ok && fseek(f, 0, SEEK_END) == 0) {
    long size = ftell(f);
    long from = size > 512 ? size - 512 : 0;
    if (fseek(f, from, SEEK_SET) == 0) {
      size_t m = fread(tail, 1, sizeof tail - 1, f);
      tail[m] = '\0';
      ok = strstr(tail, "</svg>") != NULL;
    } else {
      ok = false;
    }
  }
  fclose(f);
  return ok;
}

/* ---- running gnuplot ---- */

/* run gnuplot NAME.gp in dir; its stderr (clipped) into err */
static rc_status rc_run_gnuplot(const char *gnuplot, const char *dir, const char *script,
                                int *exit_code, char *err, size_t err_size, rc_diag *diag) {
  int fds[2];
  err[0] = '\0';
  if (pipe(fds) != 0)
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "cannot run gnuplot: pipe: %s", strerror(errno));
  fflush(NULL);
  pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "cannot run gnuplot: fork: %s", strerror(errno));
  }
  if (pid == 0) {
    /* the child: stdin and stdout from/to /dev/null, stderr into the pipe */
    int null_fd = open("/dev/null", O_RDWR);
    if (null_fd < 0 || dup2(null_fd, 0) < 0 || dup2(null_fd, 1) < 0 || dup2(fds[1], 2) < 0)
      _exit(126);
    close(fds[0]);
    if (chdir(dir) != 0) {
      dprintf(2, "cannot enter %s: %s\n", dir, strerror(errno));
      _exit(126);
    }
    execl(gnuplot, "gnuplot", script, (char *)NULL);
    dprintf(2, "cannot execute %s: %s\n", gnuplot, strerror(errno));
    _exit(127);
  }
  close(fds[1]);
  /* read all of stderr (keeping its start) before waiting: no pipe deadlock */
  size_t used = 0;
  char chunk[1024];
  for (;;) {
    ssize_t got = read(fds[0], chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    size_t take = (size_t)got;
    if (used + take >= err_size) take = err_size - 1 - used;
    memcpy(err + used, chunk, take);
    used += take;
  }
  err[used] = '\0';
  close(fds[0]);
  int ws = 0;
  while (waitpid(pid, &ws, 0) < 0) {
    if (errno != EINTR)
      return rc_diag_fail(diag, RC_ERR_INTERNAL, "cannot wait for gnuplot: %s", strerror(errno));
  }
  *exit_code = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
  return RC_OK;
}

/* the first lines of gnuplot's stderr, on one line each, without trailing space */
static void rc_trim(char *s) {
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == ' ' || s[n - 1] == '\r')) s[--n] = '\0';
}

rc_status rc_plot_finish(rc_plot *p, const char *gnuplot, rc_diag *diag) {
  char err[RC_PLOT_ERR_KEEP];
  char script[RC_PLOT_NAME_MAX + 8], png[PATH_MAX + RC_PLOT_NAME_MAX + 8],
      svg[PATH_MAX + RC_PLOT_NAME_MAX + 8];
  int code = 0;
  bool bad = false;

  if (!p->dat || !p->gp) return rc_diag_fail(diag, RC_ERR_INTERNAL, "plot %s is not open", p->name);
  fputs("  set output\n}\n", p->gp);
  /* the first error's errno: fclose of the other file must not overwrite it */
  int err_no = 0;
  const char *which = "dat";
  errno = 0;
  if (fflush(p->dat) != 0 || ferror(p->dat)) bad = true, err_no = errno;
  if (fclose(p->dat) != 0 && !bad) bad = true, err_no = errno;
  errno = 0;
  if (!bad && (fflush(p->gp) != 0 || ferror(p->gp))) bad = true, err_no = errno, which = "gp";
  if (fclose(p->gp) != 0 && !bad) bad = true, err_no = errno, which = "gp";
  p->dat = p->gp = NULL;
  if (bad) {
    rc_plot_remove(p);
    return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s/%s.%s: %s (the plot's files are "
                        "removed)", p->dir, p->name, which,
                        err_no ? strerror(err_no) : "write error");
  }
  if (!gnuplot || !gnuplot[0]) return rc_diag_fail(diag, RC_ERR_INTERNAL, "%s", RC_GNUPLOT_MISSING);

  snprintf(script, sizeof script, "%s.gp", p->name);
  snprintf(png, sizeof png, "%s/%s.png", p->dir, p->name);
  snprintf(svg, sizeof svg, "%s/%s.svg", p->dir, p->name);
  /* no stale image from an earlier run can pass the check */
  unlink(png);
  unlink(svg);
  rc_status st = rc_run_gnuplot(gnuplot, p->dir, script, &code, err, sizeof err, diag);
  if (st != RC_OK) {
    rc_plot_remove(p);
    return st;
  }
  rc_trim(err);
  if (code == 127) {
    rc_plot_remove(p);
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "%s (%s)", RC_GNUPLOT_MISSING, err);
  }
  if (code != 0) {
    rc_status img = rc_image_fail(p, "png", err, diag);
    if (img == RC_ERR_WRITE) return img;
    return rc_diag_fail(diag, RC_ERR_INTERNAL, "gnuplot failed on %s/%s (exit %d): %s", p->dir,
                        script, code, err[0] ? err : "no message");
  }
  if (!rc_png_valid(png, NULL, NULL)) return rc_image_fail(p, "png", err, diag);
  if (!rc_svg_valid(svg)) return rc_image_fail(p, "svg", err, diag);
  return RC_OK;
}
