# Validation overlay (docs/validation.md, "Clutch drag"): one step of the 3-2
# preselection at 3000 rpm engine speed, to read the clutch drag torque railcal
# applies at a given open-clutch speed (trace column T_cd, at the gear, at t = 0).
# Sweep it with --set "scenario.w_oc=... rpm" (and clutch_drag.model, T_oil).
base: ../scenarios/downshift_3_2_supervisor.yaml
solver: {t_max: 1.0e-4, trace_every: 1}
scenario:
  w_cc: 3000 rpm
