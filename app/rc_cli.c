/* rc_cli.c - what the commands share: usage errors, --set overrides, loading
 * a parameter file into a model. */
#include "app/rc_cli.h"

#include "params/rc_check.h"
#include "params/rc_compile.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* argv[0], written by main alone (rc_cli_set_exe) before any thread exists */
static const char *rc_cli_argv0 = "railcal";

const char *rc_cli_exe_name(void) { return rc_cli_argv0; }

void rc_cli_set_exe(const char *argv0) { rc_cli_argv0 = argv0 && argv0[0] ? argv0 : "railcal"; }

bool rc_cli_parse_u64(const char *s, uint64_t lo, uint64_t hi, uint64_t *out) {
  if (!s || !*s || s[0] == '-' || s[0] == '+' || s[0] == ' ') return false;
  char *end;
  errno = 0;
  unsigned long long v = strtoull(s, &end, 10);
  if (errno || *end || end == s || v < lo || v > hi) return false;
  *out = (uint64_t)v;
  return true;
}

bool rc_cli_parse_double(const char *s, double lo, double hi, double *out) {
  if (!s || !*s) return false;
  char *end;
  errno = 0;
  double v = strtod(s, &end);
  if (errno || *end || end == s || !isfinite(v) || !(v >= lo && v <= hi)) return false;
  *out = v;
  return true;
}

/* the signal that stopped a long command (0: none) and when it came; the one
 * global of app/ written while a command runs, as a signal handler can reach
 * nothing else */
static volatile sig_atomic_t rc_cli_stop_signal = 0;
static struct timespec rc_cli_stop_time;

/* a repeat within this of the first signal is the same stop: timeout(1) and a
 * shell's kill of a process group signal the process twice at once [ns] */
#define RC_CLI_STOP_REPEAT_NS 500000000L

static void rc_cli_on_stop(int sig) {
  struct timespec now = {0, 0};
  clock_gettime(CLOCK_MONOTONIC, &now); /* async-signal-safe (POSIX) */
  if (!rc_cli_stop_signal) {
    rc_cli_stop_time = now;
    rc_cli_stop_signal = sig;
    return;
  }
  const long long since = (long long)(now.tv_sec - rc_cli_stop_time.tv_sec) * 1000000000LL +
                          (now.tv_nsec - rc_cli_stop_time.tv_nsec);
  if (since < RC_CLI_STOP_REPEAT_NS) return;
  /* a second signal, later, ends the process at once (delivered as the handler returns) */
  signal(sig, SIG_DFL);
  raise(sig);
}

volatile sig_atomic_t *rc_cli_stop_catch(void) {
  rc_cli_stop_signal = 0;
  struct sigaction sa = {0};
  sa.sa_handler = rc_cli_on_stop;
  sigemptyset(&sa.sa_mask);
  /* the handler of one signal runs with the other blocked: one writer at a time */
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  return &rc_cli_stop_signal;
}

void rc_cli_stop_release(void) {
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
}

int rc_cli_stop_code(void) { return rc_cli_stop_signal == SIGTERM ? 143 : 130; }

int rc_cli_test_signal(const char *cmd, int *sig, uint64_t *job) {
  *sig = 0;
  *job = 0;
  const char *v = getenv("RAILCAL_TEST_SIGNAL");
  if (!v || !*v) return 0;
  const char *at = strchr(v, '@');
  char num[16];
  uint64_t s = 0;
  if (at && (size_t)(at - v) < sizeof num) {
    memcpy(num, v, (size_t)(at - v));
    num[at - v] = '\0';
  }
  if (!at || (size_t)(at - v) >= sizeof num || !rc_cli_parse_u64(num, 1, 64, &s) ||
      !rc_cli_parse_u64(at + 1, 0, UINT64_MAX, job)) {
    fprintf(stderr, "railcal %s: RAILCAL_TEST_SIGNAL=%s: expected SIG@JOB (e.g. 15@128), a "
                    "signal number and a job index\n", cmd, v);
    return 2;
  }
  *sig = (int)s;
  return 0;
}

int rc_cli_usage_error(const char *cmd, const char *fmt, ...) {
  va_list ap;
  fprintf(stderr, "railcal %s: ", cmd);
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fprintf(stderr, "; see `%s %s --help`\n", rc_cli_exe_name(), cmd);
  return 2;
}

int rc_cli_threads_bound(void) {
  int cpus = omp_get_num_procs();
  if (cpus < 1) cpus = 1;
  return cpus > RC_CLI_THREADS_MAX / 4 ? RC_CLI_THREADS_MAX : 4 * cpus;
}

int rc_cli_parse_threads(const char *cmd, const char *text, int *threads) {
  const int bound = rc_cli_threads_bound();
  uint64_t t;
  if (text && rc_cli_parse_u64(text, 1, (uint64_t)bound, &t)) {
    *threads = (int)t;
    return 0;
  }
  if (text && rc_cli_parse_u64(text, 1, UINT64_MAX, &t))
    return rc_cli_usage_error(cmd,
                              "--threads %s is more than %d, 4x the %d CPUs railcal may use "
                              "here: more threads only take turns on the same cores (each with "
                              "its own runs in flight and memory); give at most %d",
                              text, bound, omp_get_num_procs(), bound);
  return rc_cli_usage_error(cmd, "--threads needs a whole number from 1 to %d (4x the %d CPUs "
                            "railcal may use here)%s%s%s",
                            bound, omp_get_num_procs(), text ? ", not '" : "", text ? text : "",
                            text ? "'" : "");
}

int rc_cli_sobol_samples_check(const char *cmd, rc_plan plan, uint64_t n, const char *file) {
  if ((plan != RC_PLAN_SOBOL && plan != RC_PLAN_SALTELLI) || n < RC_SOBOL_SAMPLES_MAX) return 0;
  char from[600];
  if (file) snprintf(from, sizeof from, "sampling.samples %llu of %s", (unsigned long long)n, file);
  else snprintf(from, sizeof from, "--samples %llu", (unsigned long long)n);
  const bool sobol = plan == RC_PLAN_SOBOL;
  return rc_cli_usage_error(cmd,
                            "%s with plan %s%s: at most %u (2^30 - 1: GSL's Sobol sequence "
                            "has 30 bits), or plan %s",
                            from, rc_plan_names[plan], sobol ? "" : " (N rows over Sobol points)",
                            RC_SOBOL_SAMPLES_MAX - 1, sobol ? "mc or lhs" : "saltelli_mc");
}

int rc_cli_take_operand(const char *cmd, const char *what, const char **file, const char *a) {
  if (a[0] == '-') return rc_cli_usage_error(cmd, "unknown option '%s'", a);
  if (*file) return rc_cli_usage_error(cmd, "one %s only ('%s' and '%s')", what, *file, a);
  *file = a;
  return 0;
}

int rc_cli_take_set(const char *cmd, rc_cli_common *c, int argc, char **argv, int *i) {
  const char *a = argv[*i], *value = NULL;
  if (strcmp(a, "--set") == 0) {
    if (*i + 1 >= argc) {
      rc_cli_usage_error(cmd, "--set needs key.path=value");
      return -1;
    }
    value = argv[++*i];
  } else if (strncmp(a, "--set=", 6) == 0) {
    value = a + 6;
  } else {
    return 0;
  }
  if (!strchr(value, '=')) {
    rc_cli_usage_error(cmd, "--set '%s' has no '='; expected key.path=value", value);
    return -1;
  }
  /* the cycle: section's keys (railcal params keys cycle) are read from the
   * file only: said here, not as an unknown parameter path */
  const char *key = value;
  while (*key == ' ' || *key == '\t') key++;
  if (strncmp(key, "cycle.", 6) == 0) {
    rc_cli_usage_error(cmd,
                       "--set '%s': the keys of the cycle: section (railcal params keys "
                       "cycle) are set in the file only, not with --set; write them under "
                       "cycle: in a small file that names this one as its base: (its keys "
                       "replace the base's one by one)",
                       value);
    return -1;
  }
  if (c->n_sets >= RC_CLI_MAX_SETS) {
    rc_cli_usage_error(cmd, "more than %d --set overrides ('%s')", RC_CLI_MAX_SETS, value);
    return -1;
  }
  c->sets[c->n_sets++] = value;
  return 1;
}

int rc_cli_load(const rc_cli_common *c, rc_param_set *set, rc_model *m) {
  rc_diag diag = {{0}};
  /* the spread: section is checked too (sim runs the nominal point, but a file
   * that batch and params check refuse is refused here with their message) */
  rc_spread_set *spread = malloc(sizeof *spread);
  rc_status st = spread ? rc_file_load_run(c->file, c->sets, c->n_sets, set, spread, &diag)
                        : RC_ERR_NOMEM;
  free(spread);
  if (st == RC_OK) st = rc_model_build(&set->p, m, &diag);
  if (st != RC_OK) {
    fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    return rc_status_exit_code(st);
  }
  return 0;
}

/* the option of s that argument a names ("--set" or "--set=..."), or NULL */
static const rc_cli_opt *rc_cli_find(const rc_cli_spec *s, const char *a, bool *inline_value) {
  for (int k = 0; k < s->n_opts; k++) {
    size_t n = strlen(s->opts[k].name);
    if (strncmp(a, s->opts[k].name, n) != 0) continue;
    if (a[n] == '\0' || (a[n] == '=' && s->opts[k].arg)) {
      *inline_value = a[n] == '=';
      return &s->opts[k];
    }
  }
  return NULL;
}

bool rc_cli_is_help(const char *a) { return strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0; }

bool rc_cli_help(const rc_cli_spec *s, const char *text, const char *a) {
  if (!rc_cli_is_help(a)) return false;
  rc_cli_synopsis(s, "usage: ", stdout);
  fputs(text, stdout);
  return true;
}

int rc_cli_check(const rc_cli_spec *s, int argc, char **argv, int first) {
  for (int i = first; i < argc; i++)
    if (rc_cli_is_help(argv[i])) return 0;
  int seen[64] = {0};
  if (s->n_opts > 64) return rc_cli_usage_error(s->cmd, "more than 64 options in its table");
  for (int i = first; i < argc; i++) {
    bool inline_value = false;
    const rc_cli_opt *o = rc_cli_find(s, argv[i], &inline_value);
    if (!o) continue;
    int k = (int)(o - s->opts);
    if (seen[k] && !o->many)
      return rc_cli_usage_error(s->cmd, "%s is given twice; give it once", o->name);
    seen[k]++;
    if (o->arg && !inline_value) i++; /* its value, whatever it looks like */
  }
  return 0;
}

/* "[--opt ARG]" of option k ("--opt ARG" when required, "..." when it repeats) */
static void rc_cli_opt_text(const rc_cli_spec *s, int k, char *buf, size_t size) {
  const rc_cli_opt *o = &s->opts[k];
  snprintf(buf, size, "%s%s%s%s%s%s", o->required ? "" : "[", o->name, o->arg ? " " : "",
           o->arg ? o->arg : "", o->required ? "" : "]", o->many ? "..." : "");
}

void rc_cli_synopsis(const rc_cli_spec *s, const char *lead, FILE *out) {
  char head[128];
  int indent = snprintf(head, sizeof head, "%srailcal %s%s%s", lead, s->cmd,
                        s->operands ? " " : "", s->operands ? s->operands : "");
  fputs(head, out);
  int col = indent;
  indent = (int)strlen(lead) + (int)strlen("railcal ") + (int)strlen(s->cmd) + 1;
  for (int k = 0; k < s->n_opts; k++) {
    char word[512];
    rc_cli_opt_text(s, k, word, sizeof word);
    int len = (int)strlen(word);
    if (col + 1 + len > 92) {
      fprintf(out, "\n%*s%s", indent, "", word);
      col = indent + len;
    } else {
      fprintf(out, " %s", word);
      col += 1 + len;
    }
  }
  fputc('\n', out);
}

bool rc_cli_write_in_place(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && !S_ISREG(st.st_mode);
}

bool rc_cli_same_file(const char *a, const char *b) {
  struct stat sa, sb;
  return a && b && stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
         sa.st_ino == sb.st_ino;
}

bool rc_cli_is_sqlite(const char *path) {
  static const char magic[16] = "SQLite format 3";
  char head[16];
  FILE *f = fopen(path, "rb");
  if (!f) return false;
  size_t n = fread(head, 1, sizeof head, f);
  fclose(f);
  return n == sizeof head && memcmp(head, magic, sizeof head) == 0;
}

bool rc_cli_output_refused(const char *option, const char *path, const rc_cli_input *inputs,
                           int n, bool refuse_db, char *why, size_t size) {
  struct stat sb;
  if (stat(path, &sb) != 0) return false;
  /* an input: the same file under any name */
  for (int k = 0; k < n; k++) {
    if (!rc_cli_same_file(path, inputs[k].path)) continue;
    bool named = strcmp(path, inputs[k].path) == 0;
    snprintf(why, size, "%s %s is %s%s%s%s, an input of this command; expected another file "
             "name (an output never replaces an input)", option, path, inputs[k].what,
             named ? "" : " ", named ? "" : inputs[k].path, named ? "" : " (the same file)");
    return true;
  }
  /* a database: a sweep's night of work */
  if (refuse_db && S_ISREG(sb.st_mode) && rc_cli_is_sqlite(path)) {
    snprintf(why, size, "%s %s is an existing SQLite database, which is never overwritten; "
             "expected a new file name", option, path);
    return true;
  }
  return false;
}

int rc_cli_param_inputs(const rc_param_set *set, const char *what, const char *base_what,
                        rc_cli_input *in, int cap) {
  int n = 0;
  for (; n < set->n_files && n < cap; n++)
    in[n] = (rc_cli_input){set->files[n], n ? base_what : what};
  return n;
}

int rc_cli_output_check(const char *cmd, const char *option, const char *path,
                        const rc_cli_input *inputs, int n, bool refuse_db) {
  char why[2 * PATH_MAX + 256];
  if (!rc_cli_output_refused(option, path, inputs, n, refuse_db, why, sizeof why)) return 0;
  fprintf(stderr, "railcal %s: %s\n", cmd, why);
  return 2;
}

void rc_cli_failure_note(const char *cmd, const char *out, uint64_t done, uint64_t planned,
                         const char *what) {
  if (!out || !rc_cli_is_sqlite(out)) return;
  fprintf(stderr,
          "railcal %s: %llu of %llu %s are committed in %s and safe (the batch that failed "
          "was rolled back); once there is room (or the error is mended), continue with the "
          "same command and --resume\n",
          cmd, (unsigned long long)done, (unsigned long long)planned, what, out);
}

/* ---- the progress of a long read (export, merge) ---- */

void rc_cli_read_progress_start(rc_cli_read_progress *p, const char *cmd, bool quiet) {
  double after = 2.0, v;
  const char *env = getenv("RAILCAL_PROGRESS_AFTER");
  if (env && rc_cli_parse_double(env, 0.0, 1e9, &v)) after = v;
  *p = (rc_cli_read_progress){
      .pg = {.out = quiet ? NULL : stderr, .what = "rows", .cmd = cmd,
             .tty = isatty(STDERR_FILENO), .t0 = rc_clock(), .t_last = -1e300},
      .after = after};
}

void rc_cli_read_rows(void *user, uint64_t done, uint64_t total) {
  rc_cli_read_progress *p = user;
  p->done = done;
  p->pg.total = total;
  if (!p->pg.out || (!p->shown && rc_clock() - p->pg.t0 < p->after)) return;
  p->shown = true;
  /* the end of the read: its line is the last one (rc_cli_read_progress_end) */
  if (done < total) rc_progress_rows(&p->pg, done, false);
}

void rc_cli_read_progress_end(rc_cli_read_progress *p, bool ok) {
  if (!p->shown) return;
  if (ok) {
    rc_progress_rows(&p->pg, p->done, true);
  } else if (p->pg.tty) {
    /* a failed read: its message starts on a clean line */
    fputs("\r\033[K", p->pg.out);
  }
}
