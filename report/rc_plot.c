/* rc_plot.c - gnuplot plots: data and script files, one gnuplot process per plot
 * (fork/exec, no shell), checked outputs. */
#include "report/rc_plot.h"

#include <dirent.h>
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

/* ---- scripts someone changed: the mark on railcal's own ---- */

#define RC_PLOT_MARK "# railcal: fnv1a64 "
#define RC_PLOT_SCRIPT_MAX (8L << 20) /* a longer .gp is nobody's plot of railcal */

/* the scripts this run wrote (rc_plot_run_begin): a tidy keeps them; more
 * than fit make the tidy remove nothing */
#define RC_PLOT_RUN_MAX 64
static char rc_plot_run[RC_PLOT_RUN_MAX][RC_PLOT_NAME_MAX + 16];
static int rc_plot_run_n;
static bool rc_plot_run_full;

void rc_plot_run_begin(void) {
  rc_plot_run_n = 0;
  rc_plot_run_full = false;
}

static void rc_plot_run_add(const char *script) {
  if (rc_plot_run_n < RC_PLOT_RUN_MAX)
    snprintf(rc_plot_run[rc_plot_run_n++], sizeof rc_plot_run[0], "%s", script);
  else
    rc_plot_run_full = true;
}

static bool rc_plot_run_has(const char *script) {
  for (int i = 0; i < rc_plot_run_n; i++)
    if (strcmp(rc_plot_run[i], script) == 0) return true;
  return false;
}

static unsigned long long rc_fnv1a64(const char *b, size_t n) {
  unsigned long long h = 0xcbf29ce484222325ull;
  for (size_t i = 0; i < n; i++) h = (h ^ (unsigned char)b[i]) * 0x100000001b3ull;
  return h;
}

/* the whole file into a malloc'ed buffer (NUL-terminated), NULL on failure
 * (errno set; EFBIG for a file too long to be a plot's script) */
static char *rc_slurp(const char *path, size_t *len) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  char *buf = NULL;
  long size = -1;
  if (fseek(f, 0, SEEK_END) == 0) size = ftell(f);
  if (size >= 0 && size <= RC_PLOT_SCRIPT_MAX && fseek(f, 0, SEEK_SET) == 0)
    buf = malloc((size_t)size + 1);
  if (!buf) {
    fclose(f);
    errno = size > RC_PLOT_SCRIPT_MAX ? EFBIG : EIO;
    return NULL;
  }
  *len = fread(buf, 1, (size_t)size, f);
  buf[*len] = '\0';
  fclose(f);
  return buf;
}

int rc_plot_script_ours(const char *path) {
  size_t n = 0;
  char *b = rc_slurp(path, &n);
  if (!b) return errno == ENOENT ? -1 : 0;
  /* the mark is the last line, whole: "# railcal: fnv1a64 HASH\n" */
  int ours = 0;
  if (n > 0 && b[n - 1] == '\n') {
    size_t at = n - 1;
    while (at > 0 && b[at - 1] != '\n') at--;
    unsigned long long h = 0;
    char tail = 0;
    if (strncmp(b + at, RC_PLOT_MARK, strlen(RC_PLOT_MARK)) == 0 &&
        sscanf(b + at + strlen(RC_PLOT_MARK), "%16llx%c", &h, &tail) == 2 && tail == '\n' &&
        h == rc_fnv1a64(b, at))
      ours = 1;
  }
  free(b);
  return ours;
}

/* the mark after the script's last byte: it is railcal's, unchanged */
static int rc_plot_mark(const char *path) {
  size_t n = 0;
  char *b = rc_slurp(path, &n);
  if (!b) return errno ? errno : EIO;
  unsigned long long h = rc_fnv1a64(b, n);
  free(b);
  FILE *f = fopen(path, "a");
  if (!f) return errno;
  errno = 0;
  int bad = fprintf(f, RC_PLOT_MARK "%016llx\n", h) < 0 || fflush(f) != 0;
  int err = bad ? (errno ? errno : EIO) : 0;
  if (fclose(f) != 0 && !err) err = errno ? errno : EIO;
  return err;
}

/* the script's file: NAME.gp unless someone changed that one (then it stays,
 * and the first of NAME.new.gp, NAME.new2.gp ... that is free or railcal's) */
static rc_status rc_plot_pick_script(rc_plot *p, rc_diag *diag) {
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 24];
  for (int k = 0; k < 10; k++) {
    if (k == 0)
      snprintf(p->script, sizeof p->script, "%s.gp", p->name);
    else if (k == 1)
      snprintf(p->script, sizeof p->script, "%s.new.gp", p->name);
    else
      snprintf(p->script, sizeof p->script, "%s.new%d.gp", p->name, k);
    snprintf(path, sizeof path, "%s/%s", p->dir, p->script);
    if (rc_plot_script_ours(path) != 0) return RC_OK;
    p->kept = true;
  }
  return rc_diag_fail(diag, RC_ERR_IO, "cannot write a script for %s/%s: %s.gp and %s.new.gp to "
                      "%s.new9.gp were all changed since railcal wrote them; move them away",
                      p->dir, p->name, p->name, p->name, p->name);
}

static FILE *rc_plot_open(const rc_plot *p, const char *ext, rc_diag *diag) {
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 24];
  if (strcmp(ext, "gp") == 0)
    snprintf(path, sizeof path, "%s/%s", p->dir, p->script);
  else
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
  rc_status picked = rc_plot_pick_script(p, diag);
  if (picked != RC_OK) return picked;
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
          "# %s - %s (railcal)\n"
          "# remake %s.png and %s.svg from %s.dat: run `gnuplot %s` in this directory;\n"
          "# restyle freely (colours, ranges, titles): everything below is plain gnuplot 5;\n"
          "# once changed, railcal keeps this script (a new report writes NAME.new.gp).\n"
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
          p->script, what, name, name, name, p->script, width, height, name, width, height, name);
  return RC_OK;
}

/* remove the plot's files: nothing of a plot that failed is left as if complete */
static void rc_plot_remove(const rc_plot *p) {
  static const char *const ext[] = {"dat", "png", "svg"};
  char path[PATH_MAX + RC_PLOT_NAME_MAX + 24];
  for (int k = 0; k < 3; k++) {
    snprintf(path, sizeof path, "%s/%s.%s", p->dir, p->name, ext[k]);
    unlink(path);
  }
  /* the script railcal wrote (never a kept NAME.gp of someone) */
  if (p->script[0]) {
    snprintf(path, sizeof path, "%s/%s", p->dir, p->script);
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
  return rc_diag_fail(diag, RC_ERR_INTERNAL, "gnuplot ran %s/%s but wrote no valid %s.%s%s%s",
                      p->dir, p->script, p->name, ext, err[0] ? ": " : "", err);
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
  char script[RC_PLOT_NAME_MAX + 16], png[PATH_MAX + RC_PLOT_NAME_MAX + 8],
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
    if (strcmp(which, "gp") == 0)
      return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s/%s: %s (the plot's files are "
                          "removed)", p->dir, p->script, err_no ? strerror(err_no) : "write error");
    return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s/%s.%s: %s (the plot's files are "
                        "removed)", p->dir, p->name, which,
                        err_no ? strerror(err_no) : "write error");
  }
  /* the mark: the script is railcal's until someone changes it */
  char gp_path[PATH_MAX + RC_PLOT_NAME_MAX + 24];
  snprintf(gp_path, sizeof gp_path, "%s/%s", p->dir, p->script);
  int mark_err = rc_plot_mark(gp_path);
  if (mark_err) {
    rc_plot_remove(p);
    return rc_diag_fail(diag, RC_ERR_WRITE, "cannot write %s: %s (the plot's files are removed)",
                        gp_path, strerror(mark_err));
  }
  rc_plot_run_add(p->script);
  if (!gnuplot || !gnuplot[0]) return rc_diag_fail(diag, RC_ERR_INTERNAL, "%s", RC_GNUPLOT_MISSING);

  snprintf(script, sizeof script, "%s", p->script);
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

/* ---- a directory shared by several runs ---- */

/* dir/NAME.dat begins with railcal's header line ("# NAME.dat - ... (railcal)") */
static bool rc_plot_dat_ours(const char *dir, const char *stem) {
  char path[PATH_MAX + 2 * RC_PLOT_NAME_MAX], head[2 * RC_PLOT_NAME_MAX + 32],
      want[2 * RC_PLOT_NAME_MAX + 32];
  snprintf(path, sizeof path, "%s/%s.dat", dir, stem);
  FILE *f = fopen(path, "r");
  if (!f) return false;
  bool ok = fgets(head, sizeof head, f) != NULL;
  fclose(f);
  snprintf(want, sizeof want, "# %s.dat - ", stem);
  return ok && strncmp(head, want, strlen(want)) == 0;
}

/* the script of this run that stands in for a kept stem.gp, or NULL */
static const char *rc_plot_stand_in(const char *dir, const char *stem, char *buf, size_t size) {
  for (int k = 1; k < 10; k++) {
    char path[PATH_MAX + 2 * RC_PLOT_NAME_MAX];
    if (k == 1)
      snprintf(buf, size, "%s.new.gp", stem);
    else
      snprintf(buf, size, "%s.new%d.gp", stem, k);
    snprintf(path, sizeof path, "%s/%s", dir, buf);
    if (rc_plot_run_has(buf) && rc_plot_script_ours(path) == 1) return buf;
  }
  return NULL;
}

int rc_plot_dir_tidy(const char *dir, const char *who, FILE *err) {
  DIR *d = opendir(dir);
  if (!d) return 0;
  char gone[1024] = "";
  int removed = 0;
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    size_t len = strlen(e->d_name);
    if (e->d_name[0] == '.' || len < 4 || len - 3 > RC_PLOT_NAME_MAX + 8 ||
        strcmp(e->d_name + len - 3, ".gp") != 0)
      continue;
    char stem[RC_PLOT_NAME_MAX + 16], path[PATH_MAX + 2 * RC_PLOT_NAME_MAX], other[RC_PLOT_NAME_MAX + 24];
    snprintf(stem, sizeof stem, "%.*s", (int)(len - 3), e->d_name);
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    int ours = rc_plot_script_ours(path);
    if (ours == 1 && !rc_plot_run_full && !rc_plot_run_has(e->d_name)) {
      /* an earlier run's plot, unchanged, that this run did not draw */
      static const char *const ext[] = {"dat", "png", "svg", "gp"};
      for (int k = 0; k < 4; k++) {
        snprintf(path, sizeof path, "%s/%s.%s", dir, stem, ext[k]);
        unlink(path);
      }
      /* a stand-in script (NAME.new.gp) is no plot of its own */
      const char *dot = strrchr(stem, '.');
      if (dot && strncmp(dot, ".new", 4) == 0) continue;
      size_t at = strlen(gone);
      if (at + strlen(stem) + 8 < sizeof gone)
        snprintf(gone + at, sizeof gone - at, "%s%s", removed ? ", " : "", stem);
      removed++;
    } else if (ours == 0 && rc_plot_stand_in(dir, stem, other, sizeof other)) {
      if (err)
        fprintf(err, "%s: kept %s/%s: it was changed since railcal wrote it (or is not "
                     "railcal's); the page's %s is drawn from the new script %s/%s, and "
                     "`gnuplot %s` in %s redraws it your way from the new %s.dat\n",
                who, dir, e->d_name, stem, dir, other, e->d_name, dir, stem);
    } else if (ours == 0 && rc_plot_dat_ours(dir, stem)) {
      if (err)
        fprintf(err, "%s: kept %s/%s and its plot (.dat, .png, .svg) of an earlier run: the "
                     "script was changed since railcal wrote it (or is older than railcal's "
                     "mark); this run does not draw %s\n",
                who, dir, e->d_name, stem);
    }
  }
  closedir(d);
  if (removed && err)
    fprintf(err, "%s: removed the files (.gp, .dat, .png, .svg) of %d plot%s an earlier run of "
                 "railcal wrote into %s and this one does not draw: %s\n",
            who, removed, removed > 1 ? "s" : "", dir, gone);
  return removed;
}
