# railcal tune: the tuned controller of params/scenarios/downshift_3_2_tune.yaml
# algorithm ISRES+COBYLA, 30 evaluations in T s (done: ISRES: maxeval reached (16 evaluations); COBYLA: maxeval reached (13 evaluations))
# objective: mean of t_engage (t_penalty 1 s) + 10 s * blockout_rate
# sample set: 200 samples (lhs, seed 1); validation: 400 samples (mc, seed 2)
# sample set  gains          n  objective s  mean t_eng ms  p95 t_eng ms  block-out rate (95 % interval)
# in-sample   before       200     0.208089        208.089       256.823  0 % (0 .. 1.88453 %)
# in-sample   after        200     0.201135        201.135       250.225  0 % (0 .. 1.88453 %)
# validation  before       400     0.206315        206.315       254.035  0 % (0 .. 0.951229 %)
# validation  after        400     0.199379        199.379       247.261  0 % (0 .. 0.951229 %)
# run it with `railcal sim OUT/tuned.yaml`; `railcal batch` and `railcal tune` take it too
base: ROOT/params/scenarios/downshift_3_2_tune.yaml
controller:
  presync:
    Kp: 48.461180049090203   # A/m, bounds [40, 60], start 40
  sync:
    I_sync0: 0.739325760955161   # A, bounds [0.4, 0.8], start 0.6
    t_ramp: 0.023796059013661226   # s, bounds [0.01, 0.04], start 0.02
  unblock:
    Kp: 960.08703218767801   # A/m, bounds [100, 1000], start 400
    Ki: 36251.977532432298   # A/(m s), bounds [0, 50000], start 20000
  index:
    Kp: 294.31740442635623   # A/m, bounds [50, 600], start 150
    Ki: 34874.752737351249   # A/(m s), bounds [0, 50000], start 20000
  override:
    I_override: 0.79570646679794366   # A, bounds [0.6, 1], start 1
