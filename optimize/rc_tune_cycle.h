/* rc_tune_cycle.h - tuning over a drive cycle (issue 22 item 5, docs/tune.md):
 * the fixed sample set of a tune is the events of N vehicles driving the tuned
 * file's own cycle: section, drawn exactly as `railcal cycle FILE --vehicles N
 * --seed S` draws them (batch/rc_cycle_study.h: vehicle i's parts once from
 * (seed, i), event e's z and sensor noise from (seed, i, e)), each event run at
 * its gears, w_cc, w_oc and T_oil.
 *
 *   base: wltc_cold_start_cycle.yaml   # a cycle file: its cycle: and spread:
 *   tune:
 *     vehicles: 20                     # the sample set: 20 vehicles' events
 *     seed: 1
 *     validation: {vehicles: 40, seed: 2}
 *     constraints:
 *       failure_rate: {rate: 0.02}        # per event: not engaged / simulated
 *       cycle_failure_rate: {rate: 0.05}  # per cycle: cycles with a failed event
 *     tunables: {...}
 *
 * Every figure of a plain tune is over the events (the objective, t_engage,
 * the block-out rate, each metric's constraint); a cycle's figures add the
 * per-cycle failure rate (cycles = vehicles x cycle.repeat, as `railcal
 * cycle`'s "cycles failed"). A cycle tune takes no points:, samples:, plan: or
 * validation.samples/plan (the events are the set); a per-cycle constraint
 * needs one. */
#ifndef RC_TUNE_CYCLE_H
#define RC_TUNE_CYCLE_H

#include <stdint.h>

#include "optimize/rc_tune.h"
#include "optimize/rc_tune_sync.h"
#include "params/rc_cycle.h"
#include "params/rc_params.h"
#include "params/rc_spread.h"
#include "params/rc_tune_spec.h"

typedef struct rc_tune_cycle rc_tune_cycle;

/* the cycle of spec (tune.vehicles given), or *out NULL without one: checks the
 * cycle keys against the rest of the section (file:line: tune.KEY on a
 * conflict), reads file's cycle: section (rc_cycle_read, rc_cycle_check
 * against set and spread), its trace and events, and sets spec->samples and
 * val_samples to the events of the vehicles (val_vehicles defaults to vehicles)
 * and both plans to mc. Call before rc_tune_spec_resolve. */
rc_status rc_tune_cycle_prepare(const char *file, rc_tune_spec *spec, const rc_param_set *set,
                                const rc_spread_set *spread, rc_tune_cycle **out, rc_diag *diag);

/* an evaluator over the events of the tuning set (val false: spec->vehicles
 * vehicles, seed spec->seed) or of the validation set (val_vehicles,
 * val_seed), on threads threads */
rc_status rc_tune_cycle_eval_new(rc_tune_cycle *c, bool val, const rc_param_set *nominal,
                                 const rc_spread_set *spread, const rc_tune_spec *spec,
                                 int threads, rc_tune_eval **out, rc_diag *diag);

void rc_tune_cycle_free(rc_tune_cycle *c);

/* the synchronization check (optimize/rc_tune_sync.h) of every event of the
 * cycle: set (the nominal parameters) with the event applied as its runs apply
 * it (rc_cycle_apply), the tunables at their starts and the SYNC currents at
 * their upper bounds, summed up per gear pair into *out */
rc_status rc_tune_cycle_sync(const rc_tune_cycle *c, const rc_tune_spec *spec,
                             const rc_param_set *set, rc_tune_sync_events *out, rc_diag *diag);

/* the unit of one member of spec's sample sets: "event" of a drive-cycle tune
 * (spec->vehicles > 0), "sample" of any other */
const char *rc_tune_set_unit(const rc_tune_spec *spec);

/* the words of a sample set (val: the validation set) into buf: "394 events of 2
 * vehicles (drive cycle, seed 1)" of a drive-cycle tune, "200 samples (lhs, seed
 * 1)" of any other */
void rc_tune_set_words(const rc_tune_spec *spec, bool val, char *buf, size_t size);

#endif
