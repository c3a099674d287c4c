# A calibration that blocks out, tuned over two operating points under wear and
# impact constraints (docs/tune.md, "The shipped examples"):
#   railcal tune params/scenarios/downshift_3_2_blockout_tune.yaml --out tuned_bo.yaml
#
# The start is a weak INDEX PI (Kp 60 A/m, no integral) with an override
# current set too low (0.25 A): on a bad alignment the sleeve stalls on the
# chamfer under the clutch drag, OVERRIDE fires and cannot push it through, and
# the stall becomes a block-out (the thesis' case of an override current too
# low). The tune must remove the block-outs (blockout_rate: rate 0) at both
# points, the warm and a colder oil (downshift_3_2_blockout_cold.yaml: more
# drag), without hitting the ring harder (v_ring p99), wearing the cone more
# (E_f mean) or heating it more (P_f_peak p99) than the limits.
base: downshift_3_2_supervisor.yaml
controller:
  index: {Kp: 60, Ki: 0}
  override: {I_override: 0.25}
spread:
  scenario.z: uniform(-pitch/2, pitch/2)
  clutch_drag.mu_cd: ±20%
  gearbox.J_red.even: ±20%
tune:
  objective: mean            # of t_engage (t_penalty: solver.t_max for the others)
  w_blockout: 0              # the block-outs are a constraint here
  maxeval: 80
  samples: 100
  seed: 1
  validation: {samples: 400, seed: 2, plan: mc}
  constraints:
    blockout_rate: {rate: 0}
    v_ring: {p99: 0.3 m/s}         # ring impact speed (0.16 m/s with the defaults)
    E_f: {mean: 85 J}              # cone friction work
    P_f_peak: {p99: 1.1 kW}        # peak friction power
  points:
    warm: {file: downshift_3_2_blockout_tune.yaml, weight: 1}
    cold: {file: downshift_3_2_blockout_cold.yaml, weight: 1}
  tunables:
    controller.presync.Kp: {lower: 40, upper: 200}            # A/m, held by v_ring
    controller.index.Kp: {lower: 20, upper: 600}              # A/m
    controller.index.Ki: {lower: 0, upper: 50000}             # A/(m s)
    controller.override.I_override: {lower: 0.2, upper: 1.0}  # A
