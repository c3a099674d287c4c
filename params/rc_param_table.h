/* rc_param_table.h - the one list of every railcal parameter (SPEC Appendix A).
 *
 * Each row declares a parameter once:
 *   X(type, section, key, field, unit, default, lo, hi, flags, help, model)
 * type     RC_PT_REAL, _INT, _BOOL, _ENUM_<list>, _GEAR, _GEARMAP, _SHAFTMAP,
 *          _LIST (a list of reals), _SIGNAL (a constant or a {t, v} table) or
 *          _OPTREAL (a real, or none: no value)
 * section  dotted YAML path of the mapping that holds the key ("controller.presync")
 * key      key name inside that mapping
 * field    member of struct rc_params that holds the value
 * unit     the key's documented unit: a bare number in a file is in this unit, and
 *          rc_params stores values in it (the model converts to SI). "-" is
 *          dimensionless, "steps" a whole number of steps.
 * default  YAML text of the default, parsed like a file value; "=a.b" copies the
 *          effective value of key a.b. For RC_REQ rows it is the thesis value, shown
 *          in the docs, and a file must give the key.
 * lo, hi   physical range of the value (of every element for lists and maps)
 * flags    RC_REQ required; RC_LO_OPEN / RC_HI_OPEN exclusive bounds
 * help     one line for `railcal params keys` and docs/parameters.md
 * model    SI: the compile step (params/rc_compile.c) copies the value into the
 *          rc_model field of the same name, converted to SI; NO: the model only
 *          holds constants derived from it (written out in rc_compile.c), or
 *          nothing (sampling)
 *
 * Everything else comes from this list: the struct, parsing, `params dump`,
 * range validation, the parameter reference and the plain part of the model. */
#ifndef RC_PARAM_TABLE_H
#define RC_PARAM_TABLE_H

#define RC_REQ 1u
#define RC_LO_OPEN 2u
#define RC_HI_OPEN 4u
#define RC_POS (RC_LO_OPEN)   /* lo = 0 exclusive: strictly positive */

#define RC_PARAM_TABLE(X)                                                                   \
  /* solver */                                                                              \
  X(REAL, "solver", "dt", dt, "s", "1.0e-5", 0, 1e-3, RC_POS,                               \
    "fixed plant integration step", SI)                                                     \
  X(REAL, "solver", "t_max", t_max, "s", "1.0", 0, 1e4, RC_POS,                             \
    "longest run, counted from the command", SI)                                            \
  X(INT, "solver", "trace_every", trace_every, "steps", "10", 1, 1e9, 0,                    \
    "a trace row every this many plant steps", SI)                                          \
  X(INT, "solver", "max_steps", max_steps, "steps", "100000000", 1, 2e9, 0,                 \
    "most plant steps of one run, (t_cmd [+ t_wait_max] + t_max)/dt; more is refused", NO)  \
  /* actuator */                                                                            \
  X(REAL, "actuator", "A_piston", A_piston, "m^2", "7.0e-4", 0, 1, RC_REQ | RC_POS,         \
    "piston area", SI)                                                                      \
  X(REAL, "actuator", "p_max", p_max, "Pa", "8.0e5", 0, 1e8, RC_REQ | RC_POS,               \
    "line pressure limit (8 bar): caps the valve table's pressure, so above "             \
    "max(table_p) it changes nothing", SI)                                                  \
  X(REAL, "actuator", "I_max", I_max, "A", "1.0", 0, 100, RC_POS,                           \
    "largest solenoid current (assumed)", SI)                                               \
  X(LIST, "actuator", "table_I", table_I, "A", "[0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]",       \
    0, 100, RC_REQ, "valve table: current points, strictly increasing (assumed shape)", NO) \
  X(LIST, "actuator", "table_p", table_p, "Pa",                                             \
    "[0.0, 0.0, 0.75e5, 2.75e5, 4.75e5, 6.75e5, 8.0e5]", 0, 1e8, RC_REQ,                    \
    "valve table: pressure at each current point, already halved", NO)                     \
  X(REAL, "actuator", "tau_p", tau_p, "s", "0.0", 0, 10, 0,                                 \
    "first-order pressure lag time constant (0: none)", NO)                                 \
  X(REAL, "actuator", "t_dead", t_dead, "s", "0.0", 0, 0.05, 0,                             \
    "pure dead time of the valve, rounded to whole steps", NO)                              \
  /* synchronizer */                                                                        \
  X(REAL, "synchronizer", "x_ring", x_ring, "m", "2.5e-3", 0, 0.1, RC_REQ | RC_POS,         \
    "sleeve travel to the ring's blocking position (x_sleeve_stop1)", SI)                   \
  X(REAL, "synchronizer", "x_ring_free", x_ring_free, "m", "3.5e-3", 0, 0.1,                \
    RC_REQ | RC_POS, "sleeve travel at which the ring is turned out of blocking", SI)      \
  X(REAL, "synchronizer", "x_gear", x_gear, "m", "4.0e-3", 0, 0.1, RC_REQ | RC_POS,         \
    "sleeve travel at which the sleeve meets the gear splines", SI)                         \
  X(REAL, "synchronizer", "x_in", x_in, "m", "8.0e-3", 0, 0.1, RC_REQ | RC_POS,             \
    "sleeve travel of the engaged gear (x_sleeve_in)", SI)                                  \
  X(REAL, "synchronizer", "m_fork", m_fork, "kg", "0.3", 0, 100, RC_REQ | RC_POS,           \
    "mass of rail and fork", NO)                                                            \
  X(REAL, "synchronizer", "m_sleeve", m_sleeve, "kg", "0.2", 0, 100, RC_REQ | RC_POS,       \
    "mass of the sleeve", NO)                                                               \
  X(REAL, "synchronizer", "alpha_c", alpha_c, "deg", "8", 0, 90, RC_REQ | RC_POS | RC_HI_OPEN, \
    "cone angle", NO)                                                                       \
  X(REAL, "synchronizer", "beta", beta, "deg", "45", 0, 90, RC_REQ | RC_POS | RC_HI_OPEN,   \
    "chamfer angle, from the axial direction", NO)                                          \
  X(REAL, "synchronizer", "theta", theta, "deg", "45", 0, 90, RC_REQ | RC_HI_OPEN,          \
    "detent ramp angle", NO)                                                                \
  X(REAL, "synchronizer", "R_c", R_c, "m", "0.041", 0, 1, RC_REQ | RC_POS,                  \
    "mean cone radius", NO)                                                                 \
  X(REAL, "synchronizer", "R_sl", R_sl, "m", "0.05", 0, 1, RC_REQ | RC_POS,                 \
    "chamfer (sleeve spline) radius, R_i in Table 2", SI)                                   \
  X(REAL, "synchronizer", "b", b, "m", "0.0695", 0, 1, RC_REQ | RC_POS,                     \
    "cone width", NO)                                                                       \
  X(REAL, "synchronizer", "a", a, "m", "1.5e-4", 0, 1, RC_REQ,                              \
    "width of one oil groove in the cone", NO)                                              \
  X(INT, "synchronizer", "n_grooves", n_grooves, "-", "3", 0, 1000, RC_REQ,                 \
    "number of oil grooves in the cone", NO)                                                \
  X(INT, "synchronizer", "n_struts", n_struts, "-", "3", 1, 100, RC_REQ,                    \
    "number of strut detents (assumed: thesis says usually three)", NO)                     \
  X(REAL, "synchronizer", "k_spring", k_spring, "N/m", "80", 0, 1e9, RC_REQ,                \
    "detent spring stiffness", NO)                                                          \
  X(REAL, "synchronizer", "L_spring", L_spring, "m", "0.04", 0, 1, RC_REQ | RC_POS,         \
    "detent spring length in neutral", NO)                                                  \
  X(REAL, "synchronizer", "L_spring0", L_spring0, "m", "0.045", 0, 1, RC_REQ | RC_POS,      \
    "free length of the detent spring", NO)                                                 \
  X(REAL, "synchronizer", "y_max", y_max, "m", "2.5e-3", 0, 1, RC_REQ,                      \
    "detent radial travel over P1 (assumed)", SI)                                           \
  X(REAL, "synchronizer", "mu_sl", mu_sl, "-", "0.08", 0, 2, RC_REQ,                        \
    "detent / sleeve friction coefficient (mu_fric in Table 2)", NO)                        \
  X(REAL, "synchronizer", "mu_ch", mu_ch, "-", "0.08", 0, 2, RC_REQ,                        \
    "chamfer friction coefficient", NO)                                                     \
  X(REAL, "synchronizer", "mu_solid", mu_solid, "-", "0.09", 0, 2, RC_REQ,                  \
    "cone friction coefficient, boundary lubrication (S <= S1)", SI)                        \
  X(REAL, "synchronizer", "mu_v", mu_v, "-", "0.02", 0, 2, RC_REQ,                          \
    "cone friction coefficient, full film (S >= S2)", SI)                                   \
  X(REAL, "synchronizer", "S1", S1, "-", "0.5", 0, 1e12, RC_REQ,                            \
    "Stribeck number where mixed lubrication starts", SI)                                   \
  X(REAL, "synchronizer", "S2", S2, "-", "5", 0, 1e12, RC_REQ,                              \
    "Stribeck number where full film starts", SI)                                           \
  X(REAL, "synchronizer", "mu_oil", mu_oil, "Pa s", "0.07221", 0, 100, RC_REQ,              \
    "dynamic viscosity of the oil in the cone", NO)                                         \
  X(REAL, "synchronizer", "h0", h0, "m", "1.0e-5", 0, 1, RC_REQ | RC_POS,                   \
    "oil film thickness in the cone at neutral", SI)                                        \
  X(REAL, "synchronizer", "h_min", h_min, "m", "1.0e-6", 0, 1, RC_REQ | RC_POS,             \
    "oil film thickness in the cone at the ring position", SI)                              \
  X(REAL, "synchronizer", "pitch", pitch, "mm", "10", 0, 1000, RC_REQ | RC_POS,             \
    "spline pitch at R_sl", SI)                                                             \
  X(REAL, "synchronizer", "clearance", clearance, "mm", "1.2", 0, 1000, RC_REQ,             \
    "spline clearance: |z| below it passes without contact (assumed)", SI)                 \
  X(REAL, "synchronizer", "J_ring", J_ring, "kg m^2", "5.0e-5", 0, 100, RC_REQ | RC_POS,    \
    "inertia of the synchronizer ring (assumed)", SI)                                       \
  X(REAL, "synchronizer", "F_fric_c", F_fric_c, "N", "0.0", 0, 1e6, 0,                      \
    "Coulomb sliding friction of the sleeve", SI)                                           \
  X(REAL, "synchronizer", "c_visc", c_visc, "N s/m", "0.0", 0, 1e9, 0,                      \
    "viscous sliding friction of the sleeve", SI)                                           \
  X(REAL, "synchronizer", "F_slr", F_slr, "N", "0.0", 0, 1e6, 0,                            \
    "fork self-locking resistance, opposes motion in P1", SI)                               \
  X(REAL, "synchronizer", "F_res", F_res, "N", "0.0", 0, 1e6, 0,                            \
    "residual axial force on the ring once it is free (FLY, P4)", SI)                       \
  X(REAL, "synchronizer", "delta_sync", delta_sync, "rad/s", "0.5", 0, 1e3, RC_POS,         \
    "speed difference below which the gear counts as synchronized (assumed)", SI)          \
  X(BOOL, "synchronizer", "enforce_blocking", enforce_blocking, "-", "true", 0, 1, 0,       \
    "the ring always blocks until sync (thesis); false allows EARLY_UNBLOCK", SI)           \
  X(BOOL, "synchronizer", "ring_turns_gear", ring_turns_gear, "-", "true", 0, 1, 0,         \
    "P3 turns ring and gear; false: ring alone, gear held at w_sl (Simulink model)", SI)    \
  X(BOOL, "synchronizer", "fly_desync", fly_desync, "-", "false", 0, 1, 0,                  \
    "the gear keeps its P3 relative speed in FLY and drag may desynchronize it", SI)        \
  /* clutch drag */                                                                         \
  X(ENUM_DRAG, "clutch_drag", "model", drag_model, "-", "liu_simplified", 0, 0, 0,          \
    "clutch drag model: liu_simplified (4.33), full (4.32) or none", NO)                   \
  X(INT, "clutch_drag", "N_plates", N_plates, "-", "8", 0, 1000, RC_REQ,                    \
    "number of friction plates in the open clutch", NO)                                     \
  X(REAL, "clutch_drag", "mu_cd", mu_cd, "Pa s", "0.0315", 0, 100, RC_REQ,                  \
    "dynamic viscosity of the clutch oil", NO)                                              \
  X(REAL, "clutch_drag", "r1", r1, "m", "0.0965", 0, 10, RC_REQ | RC_POS,                   \
    "inner radius of the clutch plates", NO)                                                \
  X(REAL, "clutch_drag", "r2", r2, "m", "0.106", 0, 10, RC_REQ | RC_POS,                    \
    "outer radius of the clutch plates", NO)                                                \
  X(REAL, "clutch_drag", "r_m", r_m, "m", "0.10125", 0, 10, RC_REQ | RC_POS,                \
    "mean radius of the clutch plates", NO)                                                 \
  X(REAL, "clutch_drag", "h_cd", h_cd, "m", "4.1e-4", 0, 1, RC_REQ | RC_POS,                \
    "oil gap between the plates", NO)                                                       \
  X(REAL, "clutch_drag", "r_e", r_e, "m", "=clutch_drag.r2", 0, 10, RC_POS,                 \
    "effective oil film radius (full model only; default r2)", NO)                          \
  X(REAL, "clutch_drag", "T_d0", T_d0, "N m", "0.0", 0, 1e4, 0,                             \
    "constant other drag (bearings, churning) on the target gear", SI)                      \
  X(REAL, "clutch_drag", "c_d", c_d, "N m s", "0.0", 0, 1e4, 0,                             \
    "speed-proportional other drag on the target gear", SI)                                 \
  /* gearbox */                                                                             \
  X(GEARMAP, "gearbox", "ratio", ratio, "-",                                                \
    "{1: 3.14, 2: 2.23, 3: 1.41, 4: 1.00, 5: 0.92, 6: 0.76, 7: 0.6, R: 4.04}", 0, 100,     \
    RC_REQ | RC_POS, "ratio of each gear", NO)                                              \
  X(GEARMAP, "gearbox", "J_gear", J_gear, "kg m^2",                                         \
    "{1: 0.0023, 2: 0.0009, 3: 0.0023, 4: 0.0009, 5: 0.0023, 6: 0.0009, 7: 0.0023, "        \
    "R: 0.0009}", 0, 100, RC_REQ | RC_POS, "inertia of each idler gear", NO)               \
  X(SHAFTMAP, "gearbox", "J_red", J_red, "kg m^2", "{odd: 0.105, even: 0.105}", 0, 100,     \
    RC_REQ, "reduced inertia of each open input shaft with its clutch", NO)                \
  X(ENUM_REFLECT, "gearbox", "inertia_reflection", inertia_reflection, "-", "thesis", 0, 0, \
    0, "J_red reflected to the gear with 1/i^2 (thesis) or i^2 (kinematic)", NO)           \
  /* scenario */                                                                            \
  X(GEAR, "scenario", "current_gear", current_gear, "-", "3", 0, 0, RC_REQ,                 \
    "gear engaged on the closed clutch", SI)                                                \
  X(GEAR, "scenario", "target_gear", target_gear, "-", "2", 0, 0, RC_REQ,                   \
    "gear to preselect, on the open clutch's shaft", SI)                                    \
  X(SIGNAL, "scenario", "w_cc", w_cc, "rad/s", "2000 rpm", -1e5, 1e5, RC_REQ,               \
    "closed-clutch speed: a constant or {t: [...], v: [...]} piecewise linear", NO)        \
  X(SIGNAL, "scenario", "w_oc", w_oc, "rad/s", "1400 rpm", -1e5, 1e5, RC_REQ,               \
    "open-clutch speed at t = 0, or a measured trace {t: [...], v: [...]}", NO)            \
  X(REAL, "scenario", "t_cmd", t_cmd, "s", "0.0", 0, 1e4, 0,                                \
    "time of the engagement request", SI)                                                   \
  X(REAL, "scenario", "z", z, "mm", "2.0", -1e3, 1e3, 0,                                    \
    "spline alignment at x_gear (wrapped into one pitch)", NO)                              \
  X(ENUM_COMMAND, "scenario", "command", command, "-", "engage", 0, 0, 0,                   \
    "engage the target gear, or return it to neutral", SI)                                  \
  X(OPTREAL, "scenario", "T_oil", T_oil, "degC", "none", -40, 150, 0,                       \
    "oil temperature: mu_cd and mu_oil scaled by s(T) (SPEC 3.8); none: as given", NO)     \
  /* oil (SPEC 3.8: Walther / ASTM D341 through two reference viscosities) */              \
  X(REAL, "oil", "T_ref", T_ref, "degC", "40", -40, 150, 0,                                 \
    "oil temperature at which mu_cd and mu_oil hold", NO)                                   \
  X(REAL, "oil", "nu40", nu40, "mm^2/s", "35.0", 2, 1e5, RC_LO_OPEN,                        \
    "kinematic viscosity at 40 degC (assumed DCT fluid)", NO)                               \
  X(REAL, "oil", "nu100", nu100, "mm^2/s", "7.0", 2, 1e5, RC_LO_OPEN,                       \
    "kinematic viscosity at 100 degC (assumed)", NO)                                        \
  X(REAL, "oil", "alpha_rho", alpha_rho, "1/K", "6.5e-4", 0, 5e-3, 0,                       \
    "relative density r(T) = 1 - alpha_rho*(T - 15 degC)", NO)                              \
  /* controller */                                                                          \
  X(ENUM_MODE, "controller", "mode", mode, "-", "supervisor", 0, 0, 0,                      \
    "supervisor (one controller per state) or single_pi", SI)                               \
  X(ENUM_START, "controller", "start", start, "-", "command", 0, 0, 0,                      \
    "command at t_cmd, or speed_crossing (sync-free strategy)", SI)                         \
  X(REAL, "controller", "t_slope", t_slope, "s", "1.0e-2", 0, 10, RC_POS,                   \
    "speed_crossing: window of the speed slopes", SI)                                       \
  X(REAL, "controller", "t_lead", t_lead, "s", "1.5e-2", 0, 10, 0,                          \
    "speed_crossing: command this long before the predicted crossing", SI)                  \
  X(REAL, "controller", "t_wait_max", t_wait_max, "s", "0.3", 0, 100, 0,                    \
    "speed_crossing: longest wait for the crossing", SI)                                    \
  X(REAL, "controller", "delta_cross", delta_cross, "rad/s", "0.5", 0, 1e3, 0,              \
    "speed_crossing: command at once below this speed difference", SI)                      \
  X(REAL, "controller", "ctrl_dt", ctrl_dt, "s", "1.0e-5", 0, 1, RC_POS,                    \
    "controller sample time, rounded to whole plant steps", NO)                             \
  X(REAL, "controller", "sigma_x", sigma_x, "m", "0.0", 0, 1, 0,                            \
    "position sensor noise (standard deviation)", SI)                                       \
  X(REAL, "controller", "q_x", q_x, "m", "0.0", 0, 1, 0,                                    \
    "position sensor resolution (0: exact)", SI)                                            \
  X(REAL, "controller", "tau_v", tau_v, "s", "5.0e-4", 0, 10, 0,                            \
    "time constant of the rail speed estimate", SI)                                         \
  X(REAL, "controller.single_pi", "Kp", single_Kp, "A/m", "150", 0, 1e7, 0,                 \
    "single_pi: proportional gain", SI)                                                     \
  X(REAL, "controller.single_pi", "Ki", single_Ki, "A/(m s)", "2000", 0, 1e9, 0,            \
    "single_pi: integral gain", SI)                                                         \
  X(REAL, "controller.single_pi", "dx_ref", dx_ref, "m", "1.0e-3", -0.1, 0.1, 0,            \
    "single_pi: set point beyond x_in", SI)                                                 \
  X(REAL, "controller.presync", "Kp", presync_Kp, "A/m", "40", 0, 1e7, 0,                  \
    "PRESYNC: proportional gain", SI)                                                       \
  X(REAL, "controller.presync", "Ki", presync_Ki, "A/(m s)", "0", 0, 1e9, 0,                \
    "PRESYNC: integral gain", SI)                                                           \
  X(REAL, "controller.presync", "dx1", dx1, "m", "1.0e-3", -0.1, 0.1, 0,                    \
    "PRESYNC: set point beyond x_ring", SI)                                                 \
  X(REAL, "controller.sync", "I_sync0", I_sync0, "A", "0.6", 0, 100, 0,                     \
    "SYNC: current at the start of the ramp", SI)                                           \
  X(REAL, "controller.sync", "I_sync", I_sync, "A", "1.0", 0, 100, 0,                       \
    "SYNC: current at the end of the ramp", SI)                                             \
  X(REAL, "controller.sync", "t_ramp", t_ramp, "s", "0.02", 0, 10, 0,                       \
    "SYNC: ramp time from I_sync0 to I_sync", SI)                                           \
  X(REAL, "controller.unblock", "Kp", unblock_Kp, "A/m", "400", 0, 1e7, 0,                  \
    "UNBLOCK: proportional gain", SI)                                                       \
  X(REAL, "controller.unblock", "Ki", unblock_Ki, "A/(m s)", "20000", 0, 1e9, 0,                \
    "UNBLOCK: integral gain", SI)                                                           \
  X(REAL, "controller.unblock", "dx3", dx3, "m", "0.5e-3", -0.1, 0.1, 0,                    \
    "UNBLOCK: set point beyond x_gear", SI)                                                 \
  X(REAL, "controller.index", "Kp", index_Kp, "A/m", "150", 0, 1e7, 0,                      \
    "INDEX: proportional gain", SI)                                                         \
  X(REAL, "controller.index", "Ki", index_Ki, "A/(m s)", "20000", 0, 1e9, 0,                \
    "INDEX: integral gain", SI)                                                             \
  X(REAL, "controller.index", "dx4", dx4, "m", "0.5e-3", -0.1, 0.1, 0,                      \
    "INDEX: set point beyond x_in", SI)                                                     \
  X(REAL, "controller.override", "I_override", I_override, "A", "1.0", 0, 100, 0,           \
    "OVERRIDE: open-loop current on bad alignment", SI)                                     \
  X(REAL, "controller.override", "v_trig", v_trig, "m/s", "5.0e-3", -10, 10, 0,             \
    "OVERRIDE: trigger when the estimated rail speed stays at or below this", SI)          \
  X(REAL, "controller.override", "t_trig", t_trig, "s", "2.0e-3", 0, 10, 0,                 \
    "OVERRIDE: ... for this long", SI)                                                      \
  X(REAL, "controller.hold", "I_hold", I_hold, "A", "0.0", -100, 100, 0,                    \
    "ENGAGED: holding current", SI)                                                         \
  X(REAL, "controller.ret", "Kp", ret_Kp, "A/m", "150", 0, 1e7, 0,                          \
    "RETURN: proportional gain", SI)                                                        \
  X(REAL, "controller.ret", "Ki", ret_Ki, "A/(m s)", "0", 0, 1e9, 0,                        \
    "RETURN: integral gain", SI)                                                            \
  X(REAL, "controller", "delta_abort", delta_abort, "rad/s", "1.0", 0, 1e4, 0,              \
    "abort when the gear has desynchronized by more than this (fly_desync)", SI)           \
  /* outcome */                                                                             \
  X(REAL, "outcome", "t_block", t_block, "s", "0.1", 0, 1e4, RC_POS,                        \
    "a continuous stall in P4 longer than this is a BLOCKOUT", SI)                          \
  /* sampling (railcal batch; its command-line options override these) */                   \
  X(ENUM_PLAN, "sampling", "plan", plan, "-", "mc", 0, 0, 0,                                \
    "sampling plan: mc (Philox Monte-Carlo), lhs (Latin hypercube), sobol; saltelli, "      \
    "saltelli_mc: the designs of Sobol indices (samples = N row tuples); stratified "       \
    "(10 strata of z, docs/rare.md)", NO)                                                   \
  X(INT, "sampling", "samples", samples, "-", "10000", 1, 2e9, 0,                           \
    "number of samples of a sweep", NO)                                                     \
  X(INT, "sampling", "seed", seed, "-", "1", 0, 2147483647, 0,                              \
    "seed of the sampling and sensor-noise streams", NO)

#endif
