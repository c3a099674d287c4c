/* rc_cli_cycle.c - `railcal cycle`: the events of a drive cycle, and a fleet of
 * vehicles driving it (SPEC 10). */
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/rc_cli.h"
#include "batch/rc_cycle_study.h"
#include "batch/rc_mpi.h"
#include "batch/rc_stats.h"
#include "batch/rc_sweep.h"
#include "params/rc_check.h"
#include "results/rc_json.h"

static const char rc_cycle_usage[] =
    "usage: railcal cycle FILE --events [--csv] [--json] [--set key.path=value]...\n"
    "       railcal cycle FILE --vehicles N [--seed S] [--threads T] [--out DB] [--resume]\n"
    "                          [--engine lanes|scalar] [--batch-size B] [--json] [--quiet]\n"
    "                          [--keep all|failures] [--shard k/K]\n"
    "                          [--set key.path=value]...\n"
    "       railcal cycle FILE --vehicles N [--seed S] --command V:E\n"
    "\n"
    "FILE is a parameter file with a cycle: section (SPEC 10; `railcal params keys\n"
    "cycle`): a speed trace, the vehicle and its shift rule, the oil warm-up. Each\n"
    "change of gear or of preselected gear above v_min is an event: a preselection\n"
    "of the target gear from the current one, at w_cc = engine speed, w_oc =\n"
    "w_oc_ratio * w_cc (an upshift's w_oc_ratio_up * w_cc when given, beyond the\n"
    "SPEC) and the oil temperature of that moment. The answers count the events\n"
    "synchronized against their shift's direction (docs/cycle.md, Limits).\n"
    "\n"
    "  --events        list the events: time, gears, w_cc, w_oc, T_oil (text, --csv\n"
    "                  or --json), then the counts per gear pair and the distance\n"
    "  --vehicles N    simulate N vehicles: vehicle i draws its parts (every spread\n"
    "                  input but scenario.z) once from (seed, i); event e of vehicle\n"
    "                  i draws z and sensor noise from (seed, i, e). Every event goes\n"
    "                  into the results database (a sweep's, one row per event:\n"
    "                  `railcal export DB --csv`), the fleet's answers into its\n"
    "                  summary table and on stdout: failure rate per event, per gear\n"
    "                  pair and per oil temperature (95 % Wilson), the probability\n"
    "                  that a cycle fails, failures per 1000 km, per target gear the\n"
    "                  friction work per cycle (mean, p99 over vehicles) and over\n"
    "                  life_km, the peak friction power and the mean t_engage;\n"
    "                  the `railcal sim` commands of the first failed events\n"
    "  --seed S        seed of the parts, z and noise (default: sampling.seed)\n"
    "  --threads T     worker threads (default: all cores); results do not depend\n"
    "                  on it\n"
    "  --out DB        results database (default cycle.db; never overwritten)\n"
    "  --resume        continue an interrupted study in DB (the same command)\n"
    "  --batch-size B  events per transaction (default " RC_BATCH_SIZE_DEFAULT_TEXT ")\n"
    "  --engine E      lanes (default) or scalar (the reference; same bits)\n"
    "  --keep K        all (default: a row per event) or failures (rows of the\n"
    "                  events that did not engage; every answer from running\n"
    "                  tallies, memory independent of the fleet; the p99 of the\n"
    "                  friction work needs all)\n"
    "  --shard k/K     run shard k of K (1-based) of the N vehicles: vehicles\n"
    "                  [floor((k-1) N / K), floor(k N / K)), each event the same bits\n"
    "                  as in the whole study; its database holds its vehicles' events\n"
    "                  (and tallies), its answers are theirs. `railcal merge --out DB\n"
    "                  part_1.db ... part_K.db` joins the K shards into the database\n"
    "                  and answers of the whole study\n"
    "  --command V:E   print the `railcal sim` command that reproduces event E of\n"
    "                  vehicle V bit for bit (nothing is simulated)\n"
    "  --json          the events or the answers as one JSON object\n"
    "  --quiet         no progress line\n"
    "  -h, --help      this text\n"
    "\n"
    "An option outside the usage lines above is refused (exit 2, naming what it\n"
    "works with): --out with --events, say, or --threads with --command.\n"
    "Ctrl-C or SIGTERM commits the events done so far and stops (exit 130 / 143);\n"
    "--resume continues. A full disk: exit 1, the committed events kept (continue\n"
    "with --resume once there is room; a --keep failures fleet runs again).\n"
    "Exit codes: 0 done, 2 bad input, 1 internal failure.\n";

/* what the command line asks */
typedef struct rc_cycle_cli {
  rc_cli_common c;
  bool events, json, csv, quiet, resume, have_seed;
  unsigned long long vehicles, seed, cmd_v, cmd_e, batch_size;
  bool command, have_keep, have_shard;
  rc_keep_mode keep;
  int threads, shard_k, shard_n;
  rc_engine engine;
  const char *out;
} rc_cycle_cli;

/* a whole number option */
static int rc_cycle_number(const char *opt, const char *text, unsigned long long lo,
                           unsigned long long hi, unsigned long long *out) {
  if (!text || text[0] == '-' || !*text)
    return rc_cli_usage_error("cycle", "%s needs a whole number from %llu to %llu", opt, lo, hi);
  uint64_t v;
  if (!rc_cli_parse_u64(text, lo, hi, &v))
    return rc_cli_usage_error("cycle", "%s needs a whole number from %llu to %llu, not '%s'",
                              opt, lo, hi, text);
  *out = v;
  return 0;
}

/* whether option name is on the command line (the values of options skipped) */
static bool rc_cycle_given(int argc, char **argv, const char *name) {
  static const char *const valued[] = {"--set", "--vehicles", "--seed", "--batch-size",
                                       "--threads", "--out", "--engine", "--keep", "--shard",
                                       "--command"};
  for (int i = 1; i < argc; i++) {
    if (!strcmp(argv[i], name)) return true;
    for (size_t k = 0; k < sizeof valued / sizeof valued[0]; k++)
      if (!strcmp(argv[i], valued[k])) i++;
  }
  return false;
}

/* an option without the use it works with is refused, naming what it needs:
 * the fleet's options with --events, the run's options with --command; 0 or 2 */
static int rc_cycle_needs(int argc, char **argv, const rc_cycle_cli *o) {
  static const char *const fleet[] = {"--seed", "--threads", "--out", "--resume",
                                      "--batch-size", "--engine", "--keep", "--shard",
                                      "--quiet", "--command"};
  for (size_t k = 0; o->events && k < sizeof fleet / sizeof fleet[0]; k++)
    if (rc_cycle_given(argc, argv, fleet[k]))
      return rc_cli_usage_error("cycle", "%s works with --vehicles N (a fleet), not with "
                                "--events (which lists the events only)", fleet[k]);
  /* --command prints a command: nothing is simulated, written or shown in JSON */
  for (size_t k = 1; o->command && k < sizeof fleet / sizeof fleet[0] - 1; k++)
    if (rc_cycle_given(argc, argv, fleet[k]))
      return rc_cli_usage_error("cycle", "%s works with a fleet's run (--vehicles N without "
                                "--command), not with --command V:E (which simulates nothing)",
                                fleet[k]);
  if (o->command && o->json)
    return rc_cli_usage_error("cycle", "--json works with --events or a fleet's run, not with "
                              "--command V:E (which prints a command)");
  return 0;
}

static int rc_cycle_args(int argc, char **argv, rc_cycle_cli *o) {
  /* every option but --set once, before any value is read */
  for (int i = 1; i < argc; i++) {
    if (strncmp(argv[i], "--", 2) || !strncmp(argv[i], "--set", 5)) continue;
    for (int k = 1; k < i; k++)
      if (!strcmp(argv[k], argv[i]) && (k == 1 || strcmp(argv[k - 1], "--set")))
        return rc_cli_usage_error("cycle", "%s is given twice", argv[i]);
  }
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
    int taken = rc_cli_take_set("cycle", &o->c, argc, argv, &i);
    if (taken < 0) return 2;
    if (taken) continue;
    if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
      fputs(rc_cycle_usage, stdout);
      return -1;
    } else if (!strcmp(a, "--events")) {
      o->events = true;
    } else if (!strcmp(a, "--json")) {
      o->json = true;
    } else if (!strcmp(a, "--csv")) {
      o->csv = true;
    } else if (!strcmp(a, "--quiet")) {
      o->quiet = true;
    } else if (!strcmp(a, "--resume")) {
      o->resume = true;
    } else if (!strcmp(a, "--vehicles")) {
      if (rc_cycle_number(a, next, 1, (1ULL << 31) - 1, &o->vehicles)) return 2;
      i++;
    } else if (!strcmp(a, "--seed")) {
      if (rc_cycle_number(a, next, 0, 9007199254740991ULL, &o->seed)) return 2;
      o->have_seed = true;
      i++;
    } else if (!strcmp(a, "--batch-size")) {
      if (rc_cycle_number(a, next, 1, 1000000, &o->batch_size)) return 2;
      i++;
    } else if (!strcmp(a, "--threads")) {
      if (rc_cli_parse_threads("cycle", next, &o->threads)) return 2;
      i++;
    } else if (!strcmp(a, "--out")) {
      if (!next) return rc_cli_usage_error("cycle", "--out needs a file name");
      o->out = argv[++i];
    } else if (!strcmp(a, "--engine")) {
      int e = next ? rc_engine_parse(next) : -1;
      if (e < 0) return rc_cli_usage_error("cycle", "--engine needs lanes or scalar");
      o->engine = (rc_engine)e;
      i++;
    } else if (!strcmp(a, "--keep")) {
      int k = next ? rc_keep_lookup(next) : -1;
      if (k < 0) return rc_cli_usage_error("cycle", "--keep needs all or failures");
      o->keep = (rc_keep_mode)k;
      o->have_keep = true;
      i++;
    } else if (!strcmp(a, "--shard")) {
      char tail;
      if (!next || sscanf(next, "%d/%d%c", &o->shard_k, &o->shard_n, &tail) != 2 ||
          o->shard_n < 1 || o->shard_k < 1 || o->shard_k > o->shard_n)
        return rc_cli_usage_error("cycle", "--shard needs k/K with 1 <= k <= K (e.g. 2/3)");
      o->have_shard = true;
      i++;
    } else if (!strcmp(a, "--command")) {
      char *end;
      if (!next) return rc_cli_usage_error("cycle", "--command needs V:E (vehicle:event)");
      o->cmd_v = strtoull(next, &end, 10);
      if (*end != ':' || end == next || !end[1])
        return rc_cli_usage_error("cycle", "--command needs V:E (vehicle:event), not '%s'", next);
      char *e2;
      o->cmd_e = strtoull(end + 1, &e2, 10);
      if (*e2) return rc_cli_usage_error("cycle", "--command needs V:E (vehicle:event), not '%s'", next);
      o->command = true;
      i++;
    } else if (rc_cli_take_operand("cycle", "cycle file", &o->c.file, a)) {
      return 2;
    }
  }
  if (!o->c.file) return rc_cli_usage_error("cycle", "no cycle file given");
  if (!o->events && !o->vehicles)
    return rc_cli_usage_error("cycle", "expected --events or --vehicles N");
  if (o->events && o->vehicles)
    return rc_cli_usage_error("cycle", "--events and --vehicles are two uses; give one");
  if (o->csv && o->json) return rc_cli_usage_error("cycle", "--csv or --json, not both");
  if (o->csv && !o->events) return rc_cli_usage_error("cycle", "--csv lists --events only");
  if (rc_cycle_needs(argc, argv, o)) return 2;
  if (o->have_shard && !o->vehicles)
    return rc_cli_usage_error("cycle", "--shard k/K splits a --vehicles N study");
  if (o->have_shard && (unsigned long long)o->shard_n > o->vehicles)
    return rc_cli_usage_error("cycle", "--shard %d/%d: K is more than the %llu vehicles",
                              o->shard_k, o->shard_n, o->vehicles);
  return 0;
}

/* ---- --events ---- */

static void rc_events_print(const rc_cycle_cli *o, const rc_cycle_events *ev) {
  long pairs[RC_GEAR_COUNT_][RC_GEAR_COUNT_] = {{0}};
  for (int k = 0; k < ev->n; k++) pairs[ev->e[k].gear][ev->e[k].target]++;
  if (o->csv) {
    printf("event,t,current_gear,target_gear,w_cc,w_oc,T_oil,v\n");
    for (int k = 0; k < ev->n; k++) {
      const rc_cycle_event *e = &ev->e[k];
      printf("%d,%.17g,%s,%s,%.17g,%.17g,", k, e->t, rc_gear_names[e->gear],
             rc_gear_names[e->target], e->w_cc, e->w_oc);
      if (isfinite(e->T_oil)) printf("%.17g", e->T_oil);
      printf(",%.17g\n", e->v);
    }
    return;
  }
  if (o->json) {
    printf("{\"events\": %d, \"km\": %.17g, \"cycle_km\": %.17g, \"list\": [", ev->n, ev->km,
           ev->cycle_km);
    for (int k = 0; k < ev->n; k++) {
      const rc_cycle_event *e = &ev->e[k];
      printf("%s\n  {\"t\": %.17g, \"current_gear\": \"%s\", \"target_gear\": \"%s\", "
             "\"w_cc\": %.17g, \"w_oc\": %.17g, \"T_oil\": ",
             k ? "," : "", e->t, rc_gear_names[e->gear], rc_gear_names[e->target], e->w_cc,
             e->w_oc);
      if (isfinite(e->T_oil))
        printf("%.17g}", e->T_oil);
      else
        printf("null}");
    }
    printf("], \"pairs\": {");
    bool first = true;
    for (int c = 1; c < RC_GEAR_COUNT_; c++)
      for (int t = 1; t < RC_GEAR_COUNT_; t++)
        if (pairs[c][t]) {
          printf("%s\"%s->%s\": %ld", first ? "" : ", ", rc_gear_names[c], rc_gear_names[t],
                 pairs[c][t]);
          first = false;
        }
    printf("}}\n");
    return;
  }
  printf("railcal cycle %s: %d events in %.3f km\n", o->c.file, ev->n, ev->km);
  printf("  event        t [s]  gears    w_cc [rad/s]  w_oc [rad/s]  T_oil [degC]  v [km/h]\n");
  for (int k = 0; k < ev->n; k++) {
    const rc_cycle_event *e = &ev->e[k];
    printf("  %5d  %11.1f  %s -> %s  %12.4f  %12.4f  %12.3f  %8.1f\n", k, e->t,
           rc_gear_names[e->gear], rc_gear_names[e->target], e->w_cc, e->w_oc, e->T_oil,
           e->v * 3.6);
  }
  printf("per gear pair:");
  for (int c = 1; c < RC_GEAR_COUNT_; c++)
    for (int t = 1; t < RC_GEAR_COUNT_; t++)
      if (pairs[c][t]) printf(" %s->%s %ld", rc_gear_names[c], rc_gear_names[t], pairs[c][t]);
  printf("\n");
}

/* ---- --vehicles ---- */

/* the fleet's answers from a finished study's store: on stdout (text or JSON)
 * and into its summary table with the first failed events */
static rc_status rc_cycle_answer(const rc_cycle_cli *o, const rc_cycle_jobs *jobs,
                                 const rc_batch_config *cfg, const rc_batch_report *rep,
                                 rc_store *store, const rc_cycle_tally *tally, rc_diag *diag) {
  rc_cycle_answers *a = malloc(sizeof *a);
  rc_status st = a ? RC_OK : rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  const uint64_t E = (uint64_t)jobs->ev->n, v0 = rep->first / E, v1 = rep->end / E;
  if (a && tally)
    rc_cycle_tally_answers(tally, a);
  else if (a)
    st = rc_cycle_answers_read(store, jobs->spec, jobs->ev, v1 - v0, a, diag);
  if (st == RC_OK && o->json) {
    rc_cycle_answers_json(stdout, a);
  } else if (st == RC_OK) {
    char ranks[32] = "", shard[96] = "";
    if (rc_mpi_size() > 1) snprintf(ranks, sizeof ranks, "%d ranks x ", rc_mpi_size());
    if (o->shard_n > 1)
      snprintf(shard, sizeof shard, "shard %d/%d: vehicles [%llu, %llu) of ", o->shard_k,
               o->shard_n, (unsigned long long)v0, (unsigned long long)v1);
    printf("railcal cycle %s: %s%llu vehicles, seed %llu, %s%d thread%s, %.1f s, %.0f events/s\n"
           "results in %s\n\n",
           o->c.file, shard, o->vehicles, (unsigned long long)cfg->seed, ranks, cfg->threads,
           cfg->threads == 1 ? "" : "s", rep->wall, rep->wall > 0 ? (double)(rep->done - rep->done_before) / rep->wall : 0.0,
           cfg->out_path);
    rc_cycle_answers_text(stdout, a);
  }
  const rc_cycle_repro r = {rc_cli_exe, o->c.file, o->c.sets, o->c.n_sets};
  if (st == RC_OK) st = rc_cycle_summary_write(store, jobs, &r, a, tally, o->json ? NULL : stdout, diag);
  free(a);
  return st;
}

/* --command V:E: the reproduction command of one event; the exit code */
static int rc_cycle_command(const rc_cycle_cli *o, const rc_cycle_jobs *jobs) {
  const rc_cycle_events *ev = jobs->ev;
  if (o->cmd_v >= o->vehicles || o->cmd_e >= (unsigned long long)ev->n)
    return rc_cli_usage_error("cycle", "--command %llu:%llu is not an event of %llu vehicles "
                              "x %d events", o->cmd_v, o->cmd_e, o->vehicles, ev->n);
  rc_cycle_print_command(stdout, rc_cli_exe, o->c.file, o->c.sets, o->c.n_sets, jobs,
                         o->cmd_v * (uint64_t)ev->n + o->cmd_e);
  return 0;
}

/* the refusal of a --keep failures database whose running tallies do not cover
 * its committed events (killed outright, or a failed write): it can be neither
 * resumed nor overwritten, so the way out is to remove it */
static rc_status rc_cycle_dead_end(const char *out, uint64_t covered, uint64_t done,
                                   bool resume, rc_diag *diag) {
  return rc_diag_fail(diag, RC_ERR_VALUE,
                      "%s %s: its running tallies (--keep failures) cover %llu of its %llu "
                      "committed events (the run ended without saving them: killed outright, "
                      "or a failed write; only a stop by Ctrl-C or SIGTERM saves them), so it "
                      "cannot be continued; remove it with `rm -f %s %s-wal %s-shm` and run "
                      "the same command %s, or write to another --out",
                      resume ? "cannot resume" : "cannot start a study in", out,
                      (unsigned long long)covered, (unsigned long long)done, out, out, out,
                      resume ? "without --resume" : "again");
}

/* the keep mode of the study (a resumed one's from its database) and, with
 * --keep failures, its running tallies (a resumed one's as saved); RC_OK or the
 * refusal. Without --resume an existing database is the store's to refuse,
 * except a --keep failures one that cannot be resumed: that refusal says how
 * to start again */
static rc_status rc_cycle_keep(const rc_cycle_cli *o, const char *out, rc_keep_mode *keep,
                               rc_cycle_tally *t, uint64_t first, rc_diag *diag) {
  *keep = o->keep;
  rc_store *db = NULL;
  if (!o->resume) {
    rc_diag quiet = {{0}};
    if (access(out, F_OK) != 0 || !rc_cli_is_sqlite(out) ||
        rc_store_open_read(out, false, &db, &quiet) != RC_OK)
      return RC_OK;
    uint64_t done = 0;
    bool found = false;
    rc_status q = rc_store_keep(db) == RC_KEEP_FAILURES ? rc_store_count(db, &done, &quiet)
                                                         : RC_ERR_VALUE;
    /* a scratch tally: t stays the empty one of this study */
    rc_cycle_tally *scratch = q == RC_OK ? malloc(sizeof *scratch) : NULL;
    if (scratch) {
      *scratch = *t;
      q = rc_cycle_tally_get(db, scratch, &found, &quiet);
    }
    /* no tallies, or tallies behind the committed events (a stop saved them,
     * a kill of the resumed run did not: review11b C2) */
    bool dead = scratch && q == RC_OK && done > 0 && (!found || scratch->next != first + done);
    uint64_t covered = dead && found ? scratch->next - first : 0;
    free(scratch);
    rc_store_close(db);
    return dead ? rc_cycle_dead_end(out, covered, done, false, diag) : RC_OK;
  }
  rc_status st = rc_store_resume_exists(out, diag);
  if (st == RC_OK) st = rc_store_open_read(out, false, &db, diag);
  if (st != RC_OK) return st;
  if (!o->have_keep) *keep = rc_store_keep(db);
  uint64_t done = 0;
  bool found = false;
  if (*keep == RC_KEEP_FAILURES) st = rc_store_count(db, &done, diag);
  if (st == RC_OK && *keep == RC_KEEP_FAILURES && rc_store_keep(db) == RC_KEEP_FAILURES)
    st = rc_cycle_tally_get(db, t, &found, diag);
  rc_store_close(db);
  if (st == RC_OK && *keep == RC_KEEP_FAILURES && done > 0 && (!found || t->next != first + done))
    st = rc_cycle_dead_end(out, found ? t->next - first : 0, done, true, diag);
  return st;
}

/* the database is never one of the study's inputs: the cycle file, its base:
 * chain, its speed trace (an existing database is the store's to refuse or
 * resume); RC_OK or the refusal */
static rc_status rc_cycle_out_check(const char *out, const rc_param_set *set,
                                    const rc_cycle_spec *spec, rc_diag *diag) {
  rc_cli_input in[sizeof set->files / sizeof set->files[0] + 1];
  int n = rc_cli_param_inputs(set, "the cycle file", "a base: file of the cycle file", in,
                              (int)(sizeof in / sizeof in[0]) - 1);
  in[n++] = (rc_cli_input){spec->speed, "the cycle's speed trace (cycle.speed)"};
  char why[8448]; /* two paths of up to 4 kB and the words */
  if (!rc_cli_output_refused("--out", out, in, n, false, why, sizeof why)) return RC_OK;
  return rc_diag_fail(diag, RC_ERR_VALUE, "%s", why);
}

/* the sweep of the study's events, its answers; an exit code */
static int rc_cycle_sweep(const rc_cycle_cli *o, rc_batch_config *cfg, const rc_cycle_jobs *jobs,
                          rc_cycle_tally *tally, rc_diag *diag) {
  rc_store *store = NULL;
  rc_batch_report rep = {0};
  int code = 1;
  cfg->stop = rc_cli_stop_catch();
  rc_status st = rc_mpi_batch_run(cfg, &store, &rep, diag);
  rc_cli_stop_release();
  if (rc_mpi_rank() != 0) {
    /* a worker: rank 0 writes, answers and names any failure */
    return st == RC_OK ? 0 : 1;
  }
  if (st != RC_OK) {
    code = store ? 1 : rc_status_exit_code(st);
  } else if (rep.interrupted) {
    /* the tallies of what is committed, for --resume */
    rc_summary_row *rows = tally ? malloc(RC_CYCLE_TALLY_ROWS * sizeof *rows) : NULL;
    char(*names)[RC_CYCLE_TALLY_NAME] = tally ? malloc(RC_CYCLE_TALLY_ROWS * sizeof *names) : NULL;
    if (tally && rows && names)
      st = rc_store_put_summary(store, rows, rc_cycle_tally_put(tally, rows, names), diag);
    else if (tally)
      st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
    free(rows);
    free(names);
    /* no answers of a part of the fleet; stdout (a file, a pipe) says why it has none */
    if (o->json) {
      printf("{\"status\": \"interrupted\", \"committed\": %llu, \"planned\": %llu, "
             "\"out\": ",
             (unsigned long long)rep.done, (unsigned long long)cfg->n);
      rc_json_string(stdout, cfg->out_path);
      fputs("}\n", stdout);
    } else {
      printf("railcal cycle %s: INTERRUPTED: %llu of %llu events committed in %s; no answers "
             "before the whole fleet is: continue with the same command and --resume\n",
             o->c.file, (unsigned long long)rep.done, (unsigned long long)cfg->n,
             cfg->out_path);
    }
    fprintf(stderr,
            "railcal cycle: interrupted: %llu of %llu events committed in %s; continue with "
            "the same command and --resume\n",
            (unsigned long long)rep.done, (unsigned long long)cfg->n, cfg->out_path);
    code = st == RC_OK ? rc_cli_stop_code() : 1;
  } else {
    st = rc_cycle_answer(o, jobs, cfg, &rep, store, tally, diag);
    code = st == RC_OK ? 0 : 1;
  }
  if (st != RC_OK)
    fprintf(stderr, "railcal cycle: %s\n", diag->msg[0] ? diag->msg : rc_status_name(st));
  /* a failure while running (a full disk): what is committed, and whether it resumes */
  if (code == 1 && tally && rc_cli_is_sqlite(cfg->out_path))
    fprintf(stderr, "railcal cycle: %s keeps %llu of %llu events, but a --keep failures "
            "study resumes only from the running tallies a stop saves: once there is room, "
            "remove it (`rm -f %s %s-wal %s-shm`) and run the study again\n", cfg->out_path,
            (unsigned long long)rep.done, (unsigned long long)cfg->n, cfg->out_path,
            cfg->out_path, cfg->out_path);
  else if (code == 1)
    rc_cli_failure_note("cycle", cfg->out_path, rep.done, rep.end - rep.first, "events");
  rc_store_close(store);
  return code;
}

/* under MPI: rank 0's keep mode to every rank, then every rank loaded the same
 * study (else rank 0 names the ranks that differ or failed, rank 0's own
 * failure among them); 0 or the exit code */
static int rc_cycle_agree(rc_status st, const rc_diag *diag, rc_keep_mode *keep,
                          const rc_batch_config *cfg) {
  if (rc_mpi_size() <= 1) return 0;
  int32_t k = (int32_t)*keep;
  rc_mpi_bcast(&k, sizeof k);
  *keep = (rc_keep_mode)k;
  char fp[RC_FINGERPRINT_SIZE] = "";
  if (st == RC_OK) {
    rc_run_meta m;
    rc_sweep_meta(cfg, 0, 0, &m);
    m.keep = *keep;
    rc_run_fingerprint(&m, fp);
  }
  rc_diag all = {{0}};
  st = rc_mpi_agree(st, diag, fp, &all);
  if (st == RC_OK) return 0;
  if (rc_mpi_rank() == 0) fprintf(stderr, "railcal cycle: %s\n", all.msg);
  return rc_status_exit_code(st);
}

/* a fleet's study (every rank under MPI; rank 0 alone reads a resumed
 * database, writes and answers); st: this rank's loading so far */
static int rc_cycle_study(const rc_cycle_cli *o, rc_param_set *set, rc_spread_set *spread,
                          rc_cycle_spec *spec, rc_cycle_events *ev, rc_status st,
                          rc_diag *diag) {
  rc_cycle_jobs jobs;
  uint64_t seed = o->have_seed ? o->seed : (uint64_t)set->p.seed;
  if (st == RC_OK) st = rc_cycle_jobs_init(&jobs, set, spread, spec, ev, seed, o->vehicles, diag);
  if (st == RC_OK && o->command) return rc_mpi_rank() == 0 ? rc_cycle_command(o, &jobs) : 0;
  if (st != RC_OK && (o->command || rc_mpi_size() <= 1)) {
    fprintf(stderr, "railcal cycle: %s\n", diag->msg[0] ? diag->msg : rc_status_name(st));
    return rc_status_exit_code(st);
  }
  const char *out = o->out ? o->out : "cycle.db";
  rc_keep_mode keep = o->keep;
  rc_cycle_tally *tally = malloc(sizeof *tally);
  if (!tally && st == RC_OK) st = rc_diag_fail(diag, RC_ERR_NOMEM, "out of memory");
  /* this shard's vehicles [v0, v1): their tallies */
  uint64_t v0 = 0, v1 = 0;
  rc_shard_range(o->vehicles, o->shard_k, o->shard_n, &v0, &v1);
  if (st == RC_OK) {
    rc_cycle_tally_init(tally, &jobs);
    tally->vehicles = v1 - v0;
    tally->next = v0 * (uint64_t)ev->n;
  }
  if (st == RC_OK && rc_mpi_rank() == 0) st = rc_cycle_out_check(out, set, spec, diag);
  if (st == RC_OK && rc_mpi_rank() == 0)
    st = rc_cycle_keep(o, out, &keep, tally, v0 * (uint64_t)ev->n, diag);
  if (st != RC_OK && rc_mpi_size() <= 1) {
    fprintf(stderr, "railcal cycle: %s\n", diag->msg);
    free(tally);
    return rc_status_exit_code(st);
  }
  /* the events of every vehicle: a sweep of jobs (batch/rc_sweep.h) */
  rc_batch_prov prov = {0};
  rc_batch_config cfg = {
      .set = set, .spread = spread, .plan = RC_PLAN_MC, .seed = seed,
      .n = o->vehicles * (uint64_t)ev->n, .shard_k = o->shard_k, .shard_n = o->shard_n,
      .shard_unit = (uint64_t)ev->n,
      .threads = o->threads > 0 ? o->threads : omp_get_num_procs(), .engine = o->engine,
      .out_path = out, .resume = o->resume, .keep = keep,
      .batch_size = (size_t)o->batch_size, .job = rc_cycle_job, .job_user = &jobs,
      .progress = o->quiet || rc_mpi_rank() != 0 ? NULL : stderr,
      .progress_tty = isatty(STDERR_FILENO), .progress_what = "events"};
  int code = rc_cli_test_signal("cycle", &cfg.raise_signal, &cfg.raise_at);
  if (code != 0) goto done;
  code = 1;
  if (st == RC_OK)
    st = rc_batch_provenance(&cfg, RAILCAL_VERSION, RAILCAL_BUILD_FLAGS, o->c.file, o->c.sets,
                             o->c.n_sets, &prov, diag);
  if (st == RC_OK) rc_cycle_meta(&jobs, &cfg.meta);
  if ((code = rc_cycle_agree(st, diag, &keep, &cfg)) != 0) goto done;
  code = 1;
  cfg.keep = keep;
  if (keep == RC_KEEP_FAILURES) {
    /* fed on rank 0, which alone puts the rows in order */
    cfg.rows_seen = rc_cycle_tally_rows;
    cfg.rows_user = tally;
  }
  if (st == RC_OK) {
    rc_cycle_meta_keep(&jobs, keep, &cfg.meta);
    code = rc_cycle_sweep(o, &cfg, &jobs, keep == RC_KEEP_FAILURES ? tally : NULL, diag);
  } else {
    fprintf(stderr, "railcal cycle: %s\n", diag->msg);
  }
done:
  rc_batch_prov_free(&prov);
  free(tally);
  return code;
}

static int rc_cmd_cycle_ranks(int argc, char **argv);

int rc_cmd_cycle(int argc, char **argv) {
  /* under mpirun / srun: one fleet over all ranks */
  rc_mpi_init(NULL, NULL);
  int code = rc_cmd_cycle_ranks(argc, argv);
  /* rank 0's exit code on every rank */
  double v = rc_mpi_rank() == 0 ? (double)code : -INFINITY;
  rc_mpi_max(&v, 1);
  rc_mpi_finalize();
  return (int)v;
}

static int rc_cmd_cycle_ranks(int argc, char **argv) {
  rc_cycle_cli o = {.engine = RC_ENGINE_LANES, .shard_k = 1, .shard_n = 1};
  int code = rc_cycle_args(argc, argv, &o);
  if (code) return code < 0 ? 0 : code;
  rc_file_check *fc = malloc(sizeof *fc);
  rc_diag diag = {{0}};
  rc_cycle_trace tr = {0};
  rc_cycle_events ev = {0};
  rc_status st = fc ? rc_params_check_file(o.c.file, o.c.sets, o.c.n_sets, fc, &diag) : RC_ERR_NOMEM;
  if (st == RC_OK && !fc->has_cycle)
    st = rc_diag_fail(&diag, RC_ERR_MISSING,
                      "%s: no cycle: section; expected a cycle file (SPEC 10, railcal params "
                      "keys cycle)",
                      o.c.file);
  if (st == RC_OK) st = rc_cycle_trace_read(fc->cycle.speed, &tr, &diag);
  if (st == RC_OK) st = rc_cycle_events_make(&fc->cycle, &fc->set.p, &tr, &ev, &diag);
  if (st != RC_OK && (o.events || !fc || rc_mpi_size() <= 1)) {
    fprintf(stderr, "railcal: %s\n", diag.msg[0] ? diag.msg : rc_status_name(st));
    code = rc_status_exit_code(st);
  } else if (o.vehicles) {
    /* under MPI every rank into the study, so that rank 0 names a rank that failed */
    code = rc_cycle_study(&o, &fc->set, &fc->spread, &fc->cycle, &ev, st, &diag);
  } else if (rc_mpi_rank() == 0) {
    rc_events_print(&o, &ev);
  }
  rc_cycle_events_free(&ev);
  rc_cycle_trace_free(&tr);
  free(fc);
  return code;
}
