# A tune of the rare-failure downshift (downshift_3_2_rare.yaml: SYNC_FAIL about
# once in a thousand) small enough to run in seconds, with the rare-event check
# of the tuned gains after it (docs/tune.md, "A rare-event estimate after the
# tune"): validation.rare runs the subset simulation of `railcal rare` on the
# tuned file with the tuned gains and reports p with its 95 % interval next to
# the validation sweep.
base: downshift_3_2_rare.yaml
tune:
  algorithm: COBYLA
  maxeval: 10
  samples: 40
  validation:
    samples: 100
    seed: 2
    rare: {n_level: 200, failures: SYNC_FAIL, seed: 1}
  tunables:
    controller.presync.Kp: {lower: 40, upper: 60}
