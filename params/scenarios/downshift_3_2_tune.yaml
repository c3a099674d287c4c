# Tuning the TCU of the 3-2 downshift preselection (supervisor control):
#   railcal tune params/scenarios/downshift_3_2_tune.yaml --out tuned_down.yaml
#   railcal sim tuned_down.yaml
#
# The gains are tuned over three inputs of the everyday spread: the spline
# alignment z (uniform over one pitch), the clutch-oil viscosity mu_cd (+-20 %
# about Table 2's value, which holds at oil.T_ref = 40 degC: the oil at about
# 35-46 degC, model.md 5.1) and the reduced inertia of the open
# shaft K2 with its clutch (J_red.even: 2nd is an even gear; +-20 %). The
# objective is the mean engagement time over a fixed set of 400 samples (common
# random numbers), a sample that does not engage counted at t_penalty
# (solver.t_max = 1 s), plus 10 s per unit block-out rate: one block-out in 400
# samples costs 25 ms, more than any gain in speed found here, so the tuning
# cannot trade block-outs for speed. The tuned gains are checked on 4000 fresh
# Monte-Carlo samples. See docs/tune.md for the format and the measured result.
base: downshift_3_2_supervisor.yaml
spread:
  scenario.z: uniform(-pitch/2, pitch/2)
  clutch_drag.mu_cd: ±20%
  gearbox.J_red.even: ±20%
tune:
  objective: mean            # of t_engage
  w_blockout: 10             # s per unit block-out rate
  # algorithm: the default, ISRES+COBYLA with constraints (a global search,
  # then a local polish); CRS2_LM+BOBYQA without
  maxeval: 300               # evaluations, the start included
  samples: 400               # the fixed sample set (Latin hypercube) ...
  seed: 1                    # ... its seed, and the optimizer's
  validation: {samples: 4000, seed: 2, plan: mc}
  # the limits the objective does not see, at every sample set (docs/tune.md):
  # the hand-tuned defaults give v_ring 0.164 m/s, E_f mean 75.9 J, P_f_peak
  # p99 1010 W on the tuning set
  constraints:
    v_ring: {p99: 0.3 m/s}         # ring impact speed (0.44 m/s at presync.Kp 60 A/m)
    E_f: {mean: 80 J}              # cone friction work (wear)
    P_f_peak: {p99: 1.1 kW}        # peak friction power (heat)
  tunables:
    # PRESYNC (start: the hand-tuned defaults). The objective sees only time:
    # with a free hand it makes PRESYNC bang-bang and the sleeve hits the ring
    # at 2.4 m/s (docs/tune.md). Kp up to 60 A/m keeps the ring impact speed
    # v_ring at most 0.44 m/s (0.16 m/s with the defaults); at 30 A/m (or with
    # a smaller dx1) the P-only PRESYNC stalls short of the ring.
    controller.presync.Kp: {lower: 40, upper: 60}             # A/m
    # SYNC: a current ramp of at least 10 ms from at most 0.8 A, against early
    # ring unblocking (which the model, with enforce_blocking, does not show)
    controller.sync.I_sync0: {lower: 0.4, upper: 0.8}         # A (I_max = 1 A)
    controller.sync.t_ramp: {lower: 10 ms, upper: 40 ms}
    # UNBLOCK and INDEX: the PI gains through the ring and into the gear
    controller.unblock.Kp: {lower: 100, upper: 1000}          # A/m
    controller.unblock.Ki: {lower: 0, upper: 50000}           # A/(m s)
    controller.index.Kp: {lower: 50, upper: 600}              # A/m
    controller.index.Ki: {lower: 0, upper: 50000}             # A/(m s)
    # OVERRIDE: the open-loop current on a bad alignment
    controller.override.I_override: {lower: 0.6, upper: 1.0}  # A
