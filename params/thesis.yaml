# thesis.yaml - the thesis' Table 2 parameter set (one rail, SPEC Appendix A).
#
# A bare number is in the key's documented unit (angles in deg; pitch and
# clearance in mm; everything else SI). Values marked "assumed" are not in the
# thesis. Table 2 gives no ring inertia (J_ring assumed), no detent groove depth
# (y_max assumed) and no sleeve friction (F_fric_c = 0 and c_visc = 0, as in the
# thesis' Simulink model, which neglects it as "small"). Table 2's n_g = 28 is
# not a parameter of this model. Keys not listed here (tau_p, t_dead, the drag
# options, the controller gains, ...) take the table defaults: see
# docs/parameters.md; `railcal params dump` prints the complete set.
solver:      {dt: 1.0e-5, t_max: 1.0, trace_every: 10}          # s, s, steps
actuator:
  A_piston: 7.0e-4          # m^2
  p_max: 8.0e5              # Pa (8 bar line limit)
  I_max: 1.0                # A  (assumed: largest solenoid current)
  table_I: [0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]             # A   (assumed shape, after thesis Figure 47)
  table_p: [0.0, 0.0, 0.75e5, 2.75e5, 4.75e5, 6.75e5, 8.0e5] # Pa, already halved (assumed shape)
synchronizer:
  x_ring: 2.5e-3            # m  (x_sleeve_stop1)
  x_ring_free: 3.5e-3       # m  (x_sleeve_stop3, see SPEC section 9 for the order)
  x_gear: 4.0e-3            # m  (x_sleeve_stop2)
  x_in: 8.0e-3              # m  (x_sleeve_in)
  m_fork: 0.3               # kg (m_f)
  m_sleeve: 0.2             # kg (m_s)
  alpha_c: 8                # deg cone angle
  beta: 45                  # deg chamfer angle (from the axial direction)
  theta: 45                 # deg detent ramp angle
  R_c: 0.041                # m
  R_sl: 0.05                # m  (R_i in Table 2)
  b: 0.0695                 # m
  a: 1.5e-4                 # m
  n_grooves: 3              # (n in Table 2)
  n_struts: 3               # assumed (thesis: "usually three")
  k_spring: 80              # N/m
  L_spring: 0.04            # m
  L_spring0: 0.045          # m
  y_max: 2.5e-3             # m  detent radial travel over P1 (assumed: Table 2 gives no
                            #    detent groove depth)
  mu_sl: 0.08               # detent / sleeve (mu_fric in Table 2)
  mu_ch: 0.08               # chamfer
  mu_solid: 0.09
  mu_v: 0.02
  S1: 0.5
  S2: 5
  mu_oil: 0.07221           # Pa s (mu in Table 2; at oil.T_ref)
  h0: 1.0e-5                # m
  h_min: 1.0e-6             # m
  pitch: 10                 # mm (p in Table 2)
  clearance: 1.2            # mm (assumed: spline clearance; with Table 2 it is what
                            #     makes the chamfers fit the 4 mm stroke, SPEC 3.4:
                            #     (pitch/2 - clearance)/tan(beta) = 3.8 mm <= x_in - x_gear
                            #     = 4 mm; clearance 0 would be 1 mm too deep, 1.2 leaves
                            #     0.2 mm of margin for modest spreads on the geometry)
  J_ring: 5.0e-5            # kg m^2 (assumed: Table 2 gives no ring inertia)
  F_fric_c: 0.0             # N      (assumed: Table 2 gives no sleeve friction)
  c_visc: 0.0               # N s/m  (assumed: Table 2 gives no sleeve friction)
  delta_sync: 0.5           # rad/s (assumed: the thesis' "small value" delta)
clutch_drag:
  model: liu_simplified     # liu_simplified | full | none
  N_plates: 8               # (N in Table 2)
  mu_cd: 0.0315             # Pa s (at oil.T_ref: the assumed fluid's dynamic viscosity
                            #       at 40 degC, nu ~ 37 mm^2/s at 850 kg/m^3)
  r1: 0.0965                # m
  r2: 0.106                 # m
  r_m: 0.10125              # m
  h_cd: 4.1e-4              # m
gearbox:
  ratio:  {1: 3.14, 2: 2.23, 3: 1.41, 4: 1.00, 5: 0.92, 6: 0.76, 7: 0.6, R: 4.04}
  J_gear: {1: 0.0023, 2: 0.0009, 3: 0.0023, 4: 0.0009, 5: 0.0023, 6: 0.0009, 7: 0.0023, R: 0.0009}  # kg m^2
  J_red:  {odd: 0.105, even: 0.105}   # kg m^2 (J_outputshaft1, J_outputshaft2)
scenario:
  current_gear: 3
  target_gear: 2
  w_cc: 2000 rpm            # constant, or {t: [...], v: [...]} piecewise linear
  w_oc: 1400 rpm            # open-clutch speed at t = 0, or a measured trace (SPEC 3.6)
  T_oil: none               # degC (SPEC 3.8); none: the viscosities as given, Table 2's,
                            #      which hold at oil.T_ref = 40 degC (a run equals
                            #      T_oil: 40 bit for bit): railcal's reading of the
                            #      thesis' "working temperature". A gearbox at 80-90
                            #      degC has 0.30-0.24 of this drag: set T_oil for it
# oil temperature law (SPEC 3.8), used only when scenario.T_oil is set: mu_cd and
# mu_oil scale with Walther's equation through (40 degC, nu40), (100 degC, nu100)
# and the relative density 1 - alpha_rho*(T - 15 degC). Table 2 gives no oil data.
oil:
  T_ref: 40                 # degC (assumed: where Table 2's mu_cd and mu_oil hold)
  nu40: 35.0                # mm^2/s (assumed: a typical DCT fluid)
  nu100: 7.0                # mm^2/s (assumed)
  alpha_rho: 6.5e-4         # 1/K (assumed: typical of mineral and synthetic oils)
