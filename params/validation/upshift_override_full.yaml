# Validation overlay (docs/validation.md, "Override force levels"): as
# upshift_override_half.yaml with the higher override of the thesis' Figures
# 64-66: the full current, 8 bar, 560 N.
base: upshift_override_half.yaml
controller:
  override: {I_override: 1.0}       # A: 8 bar
