# Calibration over a drive cycle (docs/tune.md, "Tuning over a drive cycle"):
# the supervisor's gains tuned against the events that two vehicles meet in a
# WLTC from a 20 degC cold start (params/scenarios/wltc_cold_start_cycle.yaml),
# not against one scenario:
#   railcal tune params/scenarios/wltc_cycle_tune.yaml --out tuned_wltc.yaml
#   railcal cycle tuned_wltc.yaml --vehicles 2 --seed 1   # the same events, the same figures
base: wltc_cold_start_cycle.yaml
tune:
  vehicles: 2                         # the sample set: 2 vehicles x 197 events
  seed: 1
  validation: {vehicles: 4, seed: 2}
  t_penalty: 1.0
  w_blockout: 10
  algorithm: COBYLA
  maxeval: 12
  constraints:
    v_ring: {p99: 0.3 m/s}            # per event, as any metric
    failure_rate: {rate: 0.05}        # per event: not engaged / simulated
    cycle_failure_rate: {rate: 1.0}   # per cycle: cycles with a failed event
  tunables:
    controller.presync.Kp: {lower: 40, upper: 60}
    controller.index.Kp: {lower: 100, upper: 600}
    controller.index.Ki: {lower: 0, upper: 50000}
