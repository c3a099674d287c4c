# Validation overlay (docs/validation.md, "Half-force override, Monte-Carlo"):
# halfforce_sweep.yaml with the override at the full current (8 bar, 560 N).
base: halfforce_sweep.yaml
controller:
  override: {I_override: 1.0}       # A
