# railcal tune: the tuned controller of params/scenarios/downshift_3_2_tune.yaml
# algorithm ISRES+COBYLA, 30 evaluations in T s, the start included (done: ISRES: maxeval reached (16 new evaluations; NLopt also counted 1 repeat of the point just evaluated); COBYLA: maxeval reached (13 new evaluations))
# objective: mean of t_engage (t_penalty 1 s) + 10 s * blockout_rate
# sample set: 200 samples (lhs, seed 1); validation: 400 samples (mc, seed 2)
# validated: every constraint met on the sample set and the validation set, no gain at a bound
# validation of the tuned gains: warning: blocking_safety T_c/T_I < 1 in all 400 samples (0.6225 .. 0.6225): there the ring cannot block, only synchronizer.enforce_blocking: true assumes it does (false: EARLY_UNBLOCK, a clash); see docs/model.md "The blocking assumption"
# sample set  gains          n objective ms  mean t_eng ms  p95 t_eng ms  block-out rate (95 % interval)
# in-sample   before       200      208.089        208.089       256.823  0 % (0 .. 1.88 %)
# in-sample   after        200       201.48         201.48       250.538  0 % (0 .. 1.88 %)
# validation  before       400      206.315        206.315       254.035  0 % (0 .. 0.951 %)
# validation  after        400      199.725        199.725       247.609  0 % (0 .. 0.951 %)
# run it with `railcal sim OUT/tuned.yaml`; `railcal batch` and `railcal tune` take it too
# left out: controller.override.I_override, NOT IDENTIFIED: no sample of the tuning set ran OVERRIDE, so any value gives the same figures; the base's value stays
base: ROOT/params/scenarios/downshift_3_2_tune.yaml
controller:
  presync:
    Kp: 48.4586786259281   # A/m, bounds [40, 60], start 40
  sync:
    I_sync0: 0.7242086221279951   # A, bounds [0.4, 0.8], start 0.6
    t_ramp: 0.025956069949672436   # s, bounds [0.01, 0.04], start 0.02
  unblock:
    Kp: 951.0721387074547   # A/m, bounds [100, 1000], start 400
    Ki: 36226.82979386769   # A/(m s), bounds [0, 50000], start 20000
  index:
    Kp: 262.93286598412715   # A/m, bounds [50, 600], start 150
    Ki: 34768.50259863333   # A/(m s), bounds [0, 50000], start 20000
