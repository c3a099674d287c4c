# Monte-Carlo sweep of the 2-3 upshift preselection (supervisor control):
#   railcal batch params/scenarios/upshift_2_3_sweep.yaml
#
# Liu's clutch drag works against the cone all through this synchronization, but
# the speed difference is small (22.5 rad/s at the gear): the upshift has more
# margin on drag than the 3-2 downshift (it still synchronizes at 2.2 times the
# nominal mu_cd, in 535 ms, and fails at 2.4 times). The spreads are the same
# everyday variation as in downshift_3_2_sweep.yaml, on the parts this shift
# uses: the odd shaft K1 and idler gear 3. All 64 corners of mu_cd, h_cd,
# mu_solid, w_cc, z and J_red engage.
base: upshift_2_3_supervisor.yaml
spread:
  # spline alignment at x_gear: uniform over one pitch (also the default when
  # scenario.z is not named; `scenario.z: none` keeps it at scenario.z)
  scenario.z: uniform(-pitch/2, pitch/2)
  # clutch-oil viscosity: the nominal 0.0315 Pa s is Table 2's value, which the
  # model holds at oil.T_ref = 40 degC (scenario.T_oil: none runs at it, model.md
  # 5.1); for the assumed fluid +-20 % is the oil at about 35-46 degC, not a warm
  # gearbox (80 degC is x0.30: set scenario.T_oil for that)
  clutch_drag.mu_cd: ±20%
  # oil gap between the open clutch's plates: tolerance stack and plate wear
  clutch_drag.h_cd: ±10%
  # reduced inertia of the open shaft K1 with its clutch (3rd is an odd gear),
  # and of the idler gear 3: a few % from castings and machining
  gearbox.J_red.odd: normal(0.105 kg m^2, 0.003 kg m^2)
  gearbox.J_gear.3: normal(0.0023, 0.00007)        # kg m^2
  # detent spring stiffness: +-15 % production tolerance
  synchronizer.k_spring: ±15%
  # cone friction: 0.09 new, dropping with wear of the lining; bounded by a
  # worn-out cone (0.08) and a fresh, rough one (0.10)
  synchronizer.mu_solid: truncnormal(0.09, 0.005, 0.08, 0.10)
  # driving speeds: engine speed in a band of +-5 % around 3000 rpm, the free
  # open shaft within +-50 rpm of 2200 rpm
  scenario.w_cc: uniform(2850 rpm, 3150 rpm)
  scenario.w_oc: uniform(2150 rpm, 2250 rpm)
sampling: {plan: mc, samples: 10000, seed: 1}
