# Validation overlay (docs/validation.md, "Block-out"): the 3-2 downshift under
# the supervisor with a calibration that cannot turn a bad alignment against
# the clutch drag, the thesis' Figures 59-60 (its gains are not given): a weak
# INDEX PI (P only) and an OVERRIDE current far below the maximum (0.25 A:
# 1.25 bar, 87.5 N). The same calibration as the start of
# params/scenarios/downshift_3_2_blockout_tune.yaml.
base: ../scenarios/downshift_3_2_supervisor.yaml
controller:
  index: {Kp: 60, Ki: 0}            # A/m, A/(m s) (defaults 150, 20000)
  override: {I_override: 0.25}      # A (default 1)
