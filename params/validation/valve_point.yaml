# Validation overlay (docs/validation.md, "Actuator"): the 3-2 downshift held in
# SYNC at one constant current (t_ramp 0: I_sync at once) for a few ms, to read
# the valve pressure and force railcal makes of it (trace columns I, p, F).
# Sweep it with --set controller.sync.I_sync=...
base: ../scenarios/downshift_3_2_supervisor.yaml
solver: {t_max: 0.02, trace_every: 100}
controller:
  sync: {t_ramp: 0.0}
