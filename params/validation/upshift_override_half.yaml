# Validation overlay (docs/validation.md, "Override force levels"): the 2-3
# upshift under the supervisor with a weak INDEX PI (P only), so that a bad
# alignment against the drag (z < 0 in an upshift) stalls and OVERRIDE takes
# over, and the thesis' override of its second set, "only half of the force
# maximum" (section 6.3.1): 0.525 A -> 4 bar -> 280 N, half of 560 N.
base: ../scenarios/upshift_2_3_supervisor.yaml
scenario:
  z: -4.0                           # mm, a bad alignment against the drag
controller:
  index: {Kp: 60, Ki: 0}            # A/m, A/(m s) (defaults 150, 20000)
  override: {I_override: 0.525}     # A: 4 bar, half the 8 bar line limit
