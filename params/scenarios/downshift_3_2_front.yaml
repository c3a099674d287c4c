# The trade-off front of the 3-2 downshift's calibration against the ring
# impact speed, small enough to run in seconds: `railcal tune` of this file
# tunes PRESYNC Kp (the gain that sets how fast the sleeve reaches the ring)
# alone under v_ring p99 <= 0.3 m/s (the shipped tune's
# constraint, active at the tuned gains), then tightens that bound in
# front_size steps towards the start's 0.164 m/s: each step costs engagement
# time (docs/tune.md, "The trade-off front"). A front against a constraint that
# does not bind (E_f mean <= 80 J here: the tuned gains stay well below it) is
# flat, and `railcal tune --front E_f:mean` says so.
base: downshift_3_2_tune.yaml
tune:
  maxeval: 40                # evaluations per calibration of the front
  samples: 60                # the fixed sample set (Latin hypercube)
  validation: {samples: 200, seed: 2, plan: mc}
  population: 12             # of the global stage (ISRES)
  front: v_ring:p99          # the front's constraint (--front overrides it)
  front_size: 3              # calibrations on the front
  tunables:
    # the gain that moves the impact speed and the time, the rest at their values
    # (one gain: each calibration of the front is the optimum at its bound)
    controller.unblock.Kp: none
    controller.unblock.Ki: none
    controller.index.Kp: none
    controller.index.Ki: none
    controller.override.I_override: none
    controller.sync.I_sync0: none
    controller.sync.t_ramp: none
