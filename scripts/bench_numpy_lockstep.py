#!/usr/bin/python3
# bench_numpy_lockstep.py - the preselection model in numpy, all samples advanced in lock-step: the yardstick of docs/performance.md, and its check against railcal.
"""The same preselection as railcal (docs/model.md), written the way a calibration
engineer would write it without railcal: numpy arrays of N samples, one fixed step
for all of them per loop turn, a mask per phase and np.where for every branch.
It follows the model's discretization operation for operation, so its outcomes and
t_engage are meant to equal railcal's bit for bit.

It covers the configuration of the shipped downshift sweep (supervisor control,
command start, engage, constant speeds, no sliding friction, no dead time, no
residual cone force, no sensor noise); a parameter set outside it is refused with
exit 2, naming the key.

  bench_numpy_lockstep.py validate --railcal build/railcal FILE [--samples N] ...
      runs `railcal batch FILE` on N samples, reads their inputs with `railcal
      export`, runs them here and compares outcome and t_engage sample by sample;
      exit 0 all agree, 1 a disagreement, 2 bad input, 77 numpy missing (SKIP)
  bench_numpy_lockstep.py bench --railcal build/railcal FILE --samples N [--runs R]
      times this implementation alone on the N samples' inputs (one core),
      prints samples/s per run
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
import time

try:
    import numpy as np
except ImportError:  # not a railcal dependency: the ctest reports SKIP
    np = None

EXIT_SKIP = 77

# phases and controller states (core/rc_enums.h), outcomes by name
P_NEUTRAL, P_P1, P_P2, P_P3, P_FLY, P_P4, P_ENGAGED = range(7)
C_IDLE, C_PRESYNC, C_SYNC, C_UNBLOCK, C_INDEX, C_OVERRIDE, C_ENGAGED = range(7)
OUTCOMES = ["RUNNING", "ENGAGED", "BLOCKOUT", "SYNC_FAIL", "TIMEOUT", "NUMERIC", "UNSUPPORTED"]
O_RUN, O_ENGAGED, O_BLOCKOUT, O_SYNC_FAIL, O_TIMEOUT, O_NUMERIC, O_UNSUPPORTED = range(7)


class InputError(Exception):
    """bad input: reported as one line, exit 2"""


# ---- the parameter set: `railcal params dump` (values and their units) ----

def read_dump(text, where):
    """{'section.key': (value text, unit)} of a `railcal params dump`"""
    out, path = {}, []
    for lineno, line in enumerate(text.splitlines(), 1):
        body, _, unit = line.partition("  # ")
        if not body.strip() or body.lstrip().startswith("#"):
            continue
        depth = (len(body) - len(body.lstrip())) // 2
        key, sep, value = body.strip().partition(":")
        if not sep:
            raise InputError(f"{where}:{lineno}: expected 'key: value', got {line!r}")
        path = path[:depth] + [key]
        if value.strip():
            out[".".join(path)] = (value.strip(), unit.strip())
    return out


# documented units that are not SI, as railcal converts them (params/rc_units.c)
UNIT_SCALE = {"mm": (1.0, 1000.0), "deg": (3.14159265358979323846, 180.0)}


def to_si(value, unit):
    num, den = UNIT_SCALE.get(unit, (1.0, 1.0))
    if num == den:
        return value
    if den == 1.0:
        return value * num
    if num == 1.0:
        return value / den
    return value * num / den


class Params:
    """the dumped parameter set: p.real('synchronizer.beta') in SI"""

    def __init__(self, values, where):
        self.values, self.where = values, where

    def text(self, key):
        if key not in self.values:
            raise InputError(f"{self.where}: key {key} missing from the dump")
        return self.values[key][0]

    def real(self, key):
        text, unit = self.values.get(key, (None, ""))
        try:
            return to_si(float(self.text(key)), unit)
        except ValueError:
            raise InputError(f"{self.where}: {key}: expected a number, got {text!r}")

    def list(self, key):
        return [float(v) for v in self.text(key).strip("[]").split(",")]

    def per_gear(self, key, gear):
        for item in self.text(key).strip("{}").split(","):
            name, _, value = item.partition(":")
            if name.strip() == str(gear):
                return float(value)
        raise InputError(f"{self.where}: {key} has no entry {gear}")


def steps(T, h, up):
    """a time in whole steps as params/rc_compile.c counts it (rc_steps)"""
    r = T / h
    n = float(round(r))
    if abs(r - n) <= 1e-9 * (n if n > 1.0 else 1.0):
        return int(n)
    return int(math.ceil(r) if up else math.floor(r))


def require(p, key, expected):
    got = p.text(key)
    try:
        same = float(got) == float(expected)
    except ValueError:
        same = got == expected
    if not same:
        raise InputError(f"{p.where}: {key} = {got}: this numpy model covers only {key} = "
                         f"{expected} (the shipped sweep's configuration)")


SUPPORTED = {
    "controller.mode": "supervisor", "controller.start": "command", "scenario.command": "engage",
    "scenario.T_oil": "none", "clutch_drag.model": "liu_simplified",
    "gearbox.inertia_reflection": "thesis", "synchronizer.enforce_blocking": "true",
    "synchronizer.ring_turns_gear": "true", "synchronizer.fly_desync": "false",
    "synchronizer.F_fric_c": 0, "synchronizer.c_visc": 0, "synchronizer.F_slr": 0,
    "synchronizer.F_res": 0, "clutch_drag.T_d0": 0, "clutch_drag.c_d": 0,
    "actuator.t_dead": 0, "controller.sigma_x": 0, "controller.q_x": 0,
}


def build_model(p, inputs):
    """the constants of params/rc_compile.c, in its operation order; a spread key
    (a column of `inputs`, in its documented unit) is an array of the samples"""
    for key, expected in SUPPORTED.items():
        if key not in inputs:
            require(p, key, expected)
    for key in ("scenario.w_cc", "scenario.w_oc"):
        if p.text(key).startswith("{"):
            raise InputError(f"{p.where}: {key}: this numpy model covers constant speeds only")

    def g(key):  # a sampled column or the dumped value, in SI
        if key in inputs:
            return to_si(inputs[key], p.values.get(key, ("", ""))[1])
        return p.real(key)

    m = {}
    m["dt"] = g("solver.dt")
    n_ctrl = max(1, int(round(g("controller.ctrl_dt") / m["dt"])))
    if n_ctrl != 1:
        raise InputError(f"{p.where}: controller.ctrl_dt: this numpy model covers ctrl_dt = solver.dt only")
    m["ctrl_dt"] = n_ctrl * m["dt"]
    m["A_piston"], m["p_max"], m["I_max"] = g("actuator.A_piston"), g("actuator.p_max"), g("actuator.I_max")
    m["table_I"], m["table_p"] = np.array(p.list("actuator.table_I")), np.array(p.list("actuator.table_p"))
    tau_p = g("actuator.tau_p")
    m["lag"] = 1.0 - math.exp(-m["dt"] / tau_p) if tau_p > 0.0 else 1.0

    s = "synchronizer."
    m["M"] = g(s + "m_fork") + g(s + "m_sleeve")
    for k in ("x_ring", "x_ring_free", "x_gear", "x_in", "h0", "h_min", "R_sl", "pitch",
              "clearance", "delta_sync", "mu_v", "S1", "S2", "J_ring", "y_max"):
        m[k] = g(s + k)
    tan_theta = math.tan(g(s + "theta"))
    mu_sl = g(s + "mu_sl")
    m["btl_k"] = int(p.text(s + "n_struts")) * g(s + "k_spring") * (mu_sl + tan_theta) / (1.0 + mu_sl * tan_theta)
    m["btl_dL0"] = g(s + "L_spring0") - g(s + "L_spring")
    alpha = g(s + "alpha_c")
    R_c, b, a, n_grooves = g(s + "R_c"), g(s + "b"), g(s + "a"), int(p.text(s + "n_grooves"))
    mu_oil = g(s + "mu_oil")
    m["cone_arm"] = R_c / math.sin(alpha)
    b_i = b - n_grooves * a / 2.0
    K_CC = 1.0 + (1.0 - n_grooves) * a / b_i
    m["hyd_k"] = K_CC * 4.0 * math.pi * mu_oil * R_c * R_c * R_c * b
    m["stribeck_k"] = mu_oil * 4.0 * math.pi * R_c * b * math.sin(alpha)
    m["mu_solid"] = g(s + "mu_solid")
    m["mu_d"] = m["mu_solid"] - m["mu_v"]
    m["S21"] = m["S2"] - m["S1"]
    beta, mu_ch = g(s + "beta"), g(s + "mu_ch")
    m["tan_beta"] = math.tan(beta)
    m["c1"] = math.cos(beta) - mu_ch * math.sin(beta)
    m["c2"] = math.sin(beta) + mu_ch * math.cos(beta)

    cg, tg = int(p.text("scenario.current_gear")), int(p.text("scenario.target_gear"))
    m["i_cg"], m["i_tg"] = p.per_gear("gearbox.ratio", cg), p.per_gear("gearbox.ratio", tg)
    shaft = "even" if tg % 2 == 0 else "odd"
    J_red = g(f"gearbox.J_red.{shaft}") if f"gearbox.J_red.{shaft}" in inputs else p.per_gear("gearbox.J_red", shaft)
    J_gear = g(f"gearbox.J_gear.{tg}") if f"gearbox.J_gear.{tg}" in inputs else p.per_gear("gearbox.J_gear", tg)
    m["J_eq"] = J_gear + J_red * (1.0 / (m["i_tg"] * m["i_tg"]))
    c = "clutch_drag."
    r1, r2, r_m = g(c + "r1"), g(c + "r2"), g(c + "r_m")
    m["k_cd"] = int(p.text(c + "N_plates")) * math.pi * g(c + "mu_cd") * (r2 * r2 - r1 * r1) * r_m * r_m / g(c + "h_cd")

    m["w_cc"], m["w_oc"] = g("scenario.w_cc"), g("scenario.w_oc")
    z = g("scenario.z")
    wrap = lambda z: z - m["pitch"] * np.floor((z + m["pitch"] / 2.0) / m["pitch"])
    m["z"] = wrap(wrap(z))  # the model's nominal z, wrapped again for the run (rc_sim_reset)

    k = "controller."
    m["v_alpha"] = m["ctrl_dt"] / (g(k + "tau_v") + m["ctrl_dt"])
    for state in ("presync", "unblock", "index"):
        m[state + "_Kp"], m[state + "_Ki"] = g(f"{k}{state}.Kp"), g(f"{k}{state}.Ki")
    m["e_presync"] = m["x_ring"] + g(k + "presync.dx1")
    m["e_unblock"] = m["x_gear"] + g(k + "unblock.dx3")
    m["e_index"] = m["x_in"] + g(k + "index.dx4")
    m["I_sync0"], m["I_sync"], m["t_ramp"] = g(k + "sync.I_sync0"), g(k + "sync.I_sync"), g(k + "sync.t_ramp")
    m["I_override"], m["v_trig"] = g(k + "override.I_override"), g(k + "override.v_trig")
    m["I_hold"] = g(k + "hold.I_hold")
    m["n_max"] = steps(g("solver.t_max"), m["dt"], True)
    m["n_block"] = steps(g("outcome.t_block"), m["dt"], False)
    m["n_request"] = steps(g("scenario.t_cmd"), m["ctrl_dt"], True)
    m["n_ramp"] = steps(m["t_ramp"], m["ctrl_dt"], True)
    m["n_trig"] = steps(g(k + "override.t_trig"), m["ctrl_dt"], True)
    return m


# ---- the lock-step simulation ----

def clamp(v, lim):
    return np.where(v > lim, lim, np.where(v < -lim, -lim, v))


def mu_cone(m, dw_abs, F_ax):
    """Stribeck cone friction (no axial force: mu_v)"""
    S = m["stribeck_k"] * dw_abs / F_ax
    mid = m["mu_solid"] + m["mu_d"] * (m["S1"] - S) / m["S21"]
    mu = np.where(S <= m["S1"], m["mu_solid"], np.where(S >= m["S2"], m["mu_v"], mid))
    return np.where(F_ax <= 0.0, m["mu_v"], mu)


def valve_force(m, I):
    """valve table (linear segments, capped at p_max), signed, times the piston"""
    tI, tp = m["table_I"], m["table_p"]
    I_abs = np.abs(I)
    i = np.clip(np.searchsorted(tI, I_abs, side="left"), 1, len(tI) - 1) - 1
    p = tp[i] + (I_abs - tI[i]) * (tp[i + 1] - tp[i]) / (tI[i + 1] - tI[i])
    p = np.where(I_abs <= tI[0], tp[0], np.where(I_abs >= tI[-1], tp[-1], p))
    p = np.where(p < m["p_max"], p, m["p_max"])
    return np.where(I < 0.0, -p, np.where(I > 0.0, p, 0.0))


def pi_step(S, m, on, e, Kp, Ki):
    """PI with clamping anti-windup; the integral moves only where `on`"""
    h, I_max = m["ctrl_dt"], m["I_max"]
    Iacc_n = S["Iacc"] + e * h
    u = Kp * e + Ki * Iacc_n
    wind = (np.abs(u) > I_max) & (((e > 0.0) & (u > 0.0)) | ((e < 0.0) & (u < 0.0)))
    S["Iacc"] = np.where(on & ~wind, Iacc_n, S["Iacc"])
    return clamp(np.where(wind, Kp * e + Ki * S["Iacc"], u), I_max)


def enter(S, mask, state, k, t):
    S["cs"] = np.where(mask, state, S["cs"])
    S["t_state"] = np.where(mask, t, S["t_state"])
    S["j_state"] = np.where(mask, k, S["j_state"])
    S["Iacc"] = np.where(mask, 0.0, S["Iacc"])
    S["trig_on"] &= ~mask


def controller(S, m, k, t):
    """sense, command, supervisor transitions (forward only, so one pass in order
    equals railcal's chaining loop), control law: the current I [A]"""
    x_m = S["x"]
    prev = x_m if k == 0 else S["x_m_prev"]
    S["v_est"] = S["v_est"] + m["v_alpha"] * ((x_m - prev) / m["ctrl_dt"] - S["v_est"])
    S["x_m_prev"] = x_m
    adw = np.abs(S["w_sl"] - S["w_tg"] * m["i_tg"] / m["i_tg"])
    if k == m["n_request"]:
        enter(S, S["cs"] == C_IDLE, C_PRESYNC, k, t)
    cs = S["cs"]
    go = (cs == C_PRESYNC) & (x_m >= m["x_ring"])
    enter(S, go & (adw > m["delta_sync"]), C_SYNC, k, t)
    enter(S, go & ~(adw > m["delta_sync"]), C_UNBLOCK, k, t)
    enter(S, (S["cs"] == C_SYNC) & (adw <= m["delta_sync"]), C_UNBLOCK, k, t)
    enter(S, (S["cs"] == C_UNBLOCK) & (x_m >= m["x_gear"]), C_INDEX, k, t)
    idx = S["cs"] == C_INDEX
    eng = idx & (x_m >= m["x_in"])
    enter(S, eng, C_ENGAGED, k, t)
    slow = idx & ~eng & (S["v_est"] <= m["v_trig"])
    S["j_trig"] = np.where(slow & ~S["trig_on"], k, S["j_trig"])
    S["trig_on"] = np.where(slow, True, np.where(idx & ~eng, False, S["trig_on"]))
    ovr = slow & (k - S["j_trig"] >= m["n_trig"])
    S["I_entry"] = np.where(ovr, S["I"], S["I_entry"])
    enter(S, ovr, C_OVERRIDE, k, t)
    enter(S, (S["cs"] == C_OVERRIDE) & (x_m >= m["x_in"]), C_ENGAGED, k, t)

    cs = S["cs"]
    pre, unb, ind = cs == C_PRESYNC, cs == C_UNBLOCK, cs == C_INDEX
    e = np.where(pre, m["e_presync"], np.where(unb, m["e_unblock"], m["e_index"])) - x_m
    Kp = np.where(pre, m["presync_Kp"], np.where(unb, m["unblock_Kp"], m["index_Kp"]))
    Ki = np.where(pre, m["presync_Ki"], np.where(unb, m["unblock_Ki"], m["index_Ki"]))
    I_pi = pi_step(S, m, pre | unb | ind, e, Kp, Ki)
    f = np.where(k - S["j_state"] >= m["n_ramp"], 1.0, (t - S["t_state"]) / m["t_ramp"])
    f = np.where(f > 1.0, 1.0, f)
    I_sync = clamp(m["I_sync0"] + (m["I_sync"] - m["I_sync0"]) * f, m["I_max"])
    I_ovr = clamp(np.where(m["I_override"] > S["I_entry"], m["I_override"], S["I_entry"]), m["I_max"])
    I_hold = clamp(np.float64(m["I_hold"]), m["I_max"])
    S["I"] = np.where(pre | unb | ind, I_pi, np.where(cs == C_SYNC, I_sync, np.where(
        cs == C_OVERRIDE, I_ovr, np.where(cs == C_ENGAGED, I_hold, 0.0))))


def impact(S, m, mask, J):
    """plastic impulse along the chamfer constraint as contact starts or closes"""
    AB = m["R_sl"] * m["R_sl"] * m["c1"] / J + m["tan_beta"] * m["c2"] / m["M"]
    u = S["v"] * m["tan_beta"] - S["d"] * (S["w_tg"] - S["w_sl"]) * m["R_sl"]
    hit = mask & (u > 0.0)
    P = u / AB
    S["v"] = np.where(hit, S["v"] - P * m["c2"] / m["M"], S["v"])
    S["w_tg"] = np.where(hit, S["w_tg"] + S["d"] * P * m["c1"] * m["R_sl"] / J, S["w_tg"])
    S["contact"] |= mask


def chamfer(S, m, mc, F, J, T_ext, dt):
    """one step of P3 or P4 in chamfer contact, closed or open; the stalled mask"""
    v, w, x, q, d, w_sl = S["v"], S["w_tg"], S["x"], S["q"], S["d"], S["w_sl"]
    AB = m["R_sl"] * m["R_sl"] * m["c1"] / J + m["tan_beta"] * m["c2"] / m["M"]
    N = (m["tan_beta"] * F / m["M"] - m["R_sl"] * d * T_ext / J + m["R_sl"] * d * 0.0) / AB
    push = mc & S["contact"] & (N > 0.0)
    a = (F - N * m["c2"]) / m["M"]
    v_new = v + a * dt
    stall = push & (v <= 0.0) & (a <= 0.0)
    stop = push & ~stall & (v_new < 0.0)
    move = push & ~stall & ~stop
    S["contact"] &= ~(mc & ~push)  # the body runs ahead: contact opens
    # open contact: sleeve free, body under its drags alone
    free = mc & ~push
    v_o = v + F / m["M"] * dt
    x_o = x + v_o * dt
    w_o = w + T_ext / J * dt
    q_o = q + d * (w_o - w_sl) * m["R_sl"] * dt
    q_sl = (x_o - S["x_start"]) * m["tan_beta"]
    close = free & (q_o <= q_sl) & (q_o < S["s_req"])
    x_m = x + v_new * dt
    S["v"] = np.where(stall | stop, 0.0, np.where(move, v_new, np.where(free, v_o, v)))
    S["x"] = np.where(move, x_m, np.where(free, x_o, x))
    S["w_tg"] = np.where(stall | stop, w_sl, np.where(
        move, w + (d * N * m["c1"] * m["R_sl"] + T_ext) / J * dt, np.where(free, w_o, w)))
    S["q"] = np.where(move, (x_m - S["x_start"]) * m["tan_beta"], np.where(
        close, q_sl, np.where(free, q_o, q)))
    impact(S, m, close, J)
    return stall


def plant(S, m, k, t, F):
    """one plant step of every running sample: mode, forces by phase, transitions
    inside the step; returns (ENGAGED mask, its time, P4-contact mask, its stalled)"""
    pf, x0, was_closed, al0, sync2, stalled = forces(S, m, F)
    return transitions(S, m, t, pf, x0, was_closed, al0, sync2, stalled)


def forces(S, m, F):
    """mode and integration by phase: the phase integrated, what the transitions need"""
    dt, w_sl = m["dt"], S["w_sl"]
    ph = S["phase"]
    T_cd = m["k_cd"] * (S["w_cc"] - S["w_tg"] * m["i_tg"]) * m["i_tg"]
    # mode: a negative force would return the sleeve (RETURN: not in this model)
    S["unsupported"] = (F < 0.0) & (ph != P_NEUTRAL)
    hold = m["btl_k"] * (m["btl_dL0"] + m["y_max"] * 0.0 / m["x_ring"])
    go = (ph == P_NEUTRAL) & (F > hold)
    pf = np.where(go, P_P1, ph)  # the phase integrated
    S["contact"] &= ~go
    x0, v0 = S["x"], S["v"]
    was_closed, al0 = S["contact"], S["aligned"]
    w0 = S["w_tg"]
    x1, v1, w1 = x0, v0, w0

    # NEUTRAL: the gear free-runs under clutch drag
    n0 = pf == P_NEUTRAL
    if n0.any():
        w1 = np.where(n0, w0 + T_cd / m["J_eq"] * dt, w1)
    # P1: sleeve against the detent; oil film on the cone, capped by the strut load
    m1 = pf == P_P1
    if m1.any():
        xr = np.where(x0 < m["x_ring"], x0, m["x_ring"])
        xr = np.where(xr < 0.0, 0.0, xr)
        F_btl = m["btl_k"] * (m["btl_dL0"] + m["y_max"] * xr / m["x_ring"])
        vp = v0 + (F - F_btl) / m["M"] * dt
        v1 = np.where(m1, vp, v1)
        x1 = np.where(m1, x0 + vp * dt, x1)
        dw0 = w_sl - w0
        cap = mu_cone(m, np.abs(dw0), F_btl) * F_btl * m["cone_arm"]
        xh = np.where(x0 < m["x_ring"], np.where(x0 > 0.0, x0, 0.0), m["x_ring"])
        h = m["h0"] - (m["h0"] - m["h_min"]) * xh / m["x_ring"]
        T_hyd = m["hyd_k"] * dw0 / h
        T_hyd = np.where(np.abs(T_hyd) > cap, np.copysign(cap, T_hyd), T_hyd)
        w1 = np.where(m1, w0 + (T_hyd + T_cd) / m["J_eq"] * dt, w1)
    # P2: the ring blocks; cone friction synchronizes the gear
    m2 = pf == P_P2
    sync2 = np.zeros_like(m2)
    if m2.any():
        dw0 = w_sl - w0
        F_ax = np.where(F > 0.0, F, 0.0)
        T_c = mu_cone(m, np.abs(dw0), F_ax) * F_ax * m["cone_arm"]
        T_cone = np.sign(dw0) * T_c
        w2 = w0 + (T_cone + T_cd) / m["J_eq"] * dt
        w1 = np.where(m2, w2, w1)
        dw1 = w_sl - w2
        crossed = ((dw0 > 0.0) & (dw1 < 0.0)) | ((dw0 < 0.0) & (dw1 > 0.0))
        sync2 = m2 & (crossed | (np.abs(dw1) <= m["delta_sync"]))
    # FLY, and P4 once aligned: the sleeve slides freely, the gear turns with it
    mf = (pf == P_FLY) | ((pf == P_P4) & al0)
    if mf.any():
        vf = v0 + F / m["M"] * dt
        v1 = np.where(mf, vf, v1)
        x1 = np.where(mf, x0 + vf * dt, x1)
        w1 = np.where(mf, w_sl, w1)
    S["x"], S["v"], S["w_tg"] = x1, v1, w1
    # P3 (ring + gear) and P4 (gear) in chamfer contact
    m3 = pf == P_P3
    m4 = (pf == P_P4) & ~al0
    mc = m3 | m4
    stalled = np.zeros_like(mc)
    if mc.any():
        J = np.where(m3, m["J_eq"] + m["J_ring"], m["J_eq"])
        T_ext = np.where(m3, T_cd, T_cd + 0.0)
        stalled = chamfer(S, m, mc, F, J, T_ext, dt)

    return pf, x0, was_closed, al0, sync2, stalled


def transitions(S, m, t, pf, x0, was_closed, al0, sync2, stalled):
    """phase ends located inside the step, by the phase integrated"""
    dt, w_sl = m["dt"], S["w_sl"]
    m1, m2, m3 = pf == P_P1, pf == P_P2, pf == P_P3
    m4 = (pf == P_P4) & ~al0
    ph = pf.copy()
    if m1.any():
        hit = m1 & (S["x"] >= m["x_ring"])
        back = m1 & ~hit & (S["x"] <= 0.0)
        S["x"] = np.where(hit, m["x_ring"], np.where(back, 0.0, S["x"]))
        S["v"] = np.where(hit | back, 0.0, S["v"])
        ph = np.where(hit, P_P2, np.where(back, P_NEUTRAL, ph))
        S["contact"] &= ~(hit | back)
        dw = w_sl - S["w_tg"]
        S["d_sync"] = np.where(hit, np.where(dw < 0.0, -1.0, 1.0), S["d_sync"])
        ph = enter_p3(S, m, hit & (np.abs(dw) <= m["delta_sync"]), ph)
    if m2.any():
        ph = enter_p3(S, m, sync2, ph)
    if m3.any():
        free3 = m3 & (S["q"] >= S["s_req"])
        S["x"] = np.where(free3 & S["contact"], m["x_ring_free"], S["x"])
        ph = np.where(free3, P_FLY, ph)
        S["contact"] &= ~free3
        S["w_tg"] = np.where(free3, w_sl, S["w_tg"])
    # FLY -> P4 at x_gear: aligned, or the first clash with the gear splines
    reach = (pf == P_FLY) & (S["x"] >= m["x_gear"])
    if reach.any():
        S["x"] = np.where(reach, m["x_gear"], S["x"])
        ph = np.where(reach, P_P4, ph)
        S["contact"] &= ~reach
        S["x_start"] = np.where(reach, m["x_gear"], S["x_start"])
        S["q"] = np.where(reach, 0.0, S["q"])
        az = np.abs(S["z"])
        lucky = reach & (az <= m["clearance"])
        S["aligned"] |= lucky
        S["w_tg"] = np.where(lucky, w_sl, S["w_tg"])
        clash = reach & ~lucky
        S["d"] = np.where(clash, np.where(S["z"] > 0.0, 1.0, -1.0), S["d"])
        S["s_req"] = np.where(clash, az - m["clearance"], S["s_req"])
        impact(S, m, clash, m["J_eq"])
    if m4.any():
        lock = m4 & (S["q"] >= S["s_req"])
        S["x"] = np.where(lock & was_closed & S["contact"],
                          m["x_gear"] + S["s_req"] / m["tan_beta"], S["x"])
        S["aligned"] |= lock
        S["contact"] &= ~lock
        S["w_tg"] = np.where(lock, w_sl, S["w_tg"])
    engaged = (pf == P_P4) & al0 & (S["x"] >= m["x_in"])
    t_end = None
    if engaged.any():
        f = (m["x_in"] - x0) / (S["x"] - x0)
        f = np.where(f < 0.0, 0.0, np.where(f > 1.0, 1.0, f))
        t_end = t + f * dt
        S["x"] = np.where(engaged, m["x_in"], S["x"])
        S["v"] = np.where(engaged, 0.0, S["v"])
        ph = np.where(engaged, P_ENGAGED, ph)
    S["phase"] = ph
    return engaged, t_end, m4, m4 & stalled


def enter_p3(S, m, mask, ph):
    """synchronized: the sleeve chamfers start turning the ring out of blocking"""
    S["w_tg"] = np.where(mask, S["w_sl"], S["w_tg"])
    S["x_start"] = np.where(mask, m["x_ring"], S["x_start"])
    S["q"] = np.where(mask, 0.0, S["q"])
    S["s_req"] = np.where(mask, (m["x_ring_free"] - m["x_ring"]) * m["tan_beta"], S["s_req"])
    S["d"] = np.where(mask, S["d_sync"], S["d"])
    S["contact"] |= mask
    return np.where(mask, P_P3, ph)


P_DONE = 9  # a finished sample, not yet dropped from the arrays
TABLES = ("table_I", "table_p")


def simulate(m, n):
    """all n samples in lock-step to their outcomes: (outcome codes, t_engage [s])"""
    mm = dict(m)
    full = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy()
    per_sample = [k for k, v in m.items() if isinstance(v, np.ndarray) and v.ndim == 1 and k not in TABLES]
    S = {"w_cc": full(m["w_cc"]), "z": full(m["z"])}
    S["w_sl"] = S["w_cc"] / m["i_cg"]
    S["w_tg"] = full(m["w_oc"]) / m["i_tg"]
    for k in ("x", "v", "q", "x_start", "s_req", "Iacc", "x_m_prev", "v_est", "t_state", "I",
              "I_entry", "p"):
        S[k] = np.zeros(n)
    S["d"], S["d_sync"] = np.ones(n), np.ones(n)
    for k in ("contact", "aligned", "trig_on", "stall_open"):
        S[k] = np.zeros(n, dtype=bool)
    for k in ("j_state", "j_trig", "n_stall"):
        S[k] = np.zeros(n, dtype=np.int64)
    S["phase"] = np.full(n, P_NEUTRAL, dtype=np.int8)
    S["cs"] = np.full(n, C_IDLE, dtype=np.int8)
    idx = np.arange(n)
    outcome, t_engage = np.zeros(n, dtype=np.int8), np.full(n, np.nan)
    dt, k_command = m["dt"], m["n_request"]
    t_command = float(k_command) * dt
    k = 0
    while len(idx):
        t = float(k) * dt
        controller(S, mm, k, t)
        p_cmd = valve_force(mm, S["I"])
        S["p"] = S["p"] + (p_cmd - S["p"]) * mm["lag"] if mm["lag"] < 1.0 else p_cmd
        F = S["p"] * mm["A_piston"]
        live = S["phase"] != P_DONE
        engaged, t_end, p4, p4_stall = plant(S, mm, k, t, F)
        # the stall clock of indexing: BLOCKOUT after more than n_block stalled steps
        S["n_stall"] = np.where(p4_stall, np.where(S["stall_open"], S["n_stall"], 0) + 1, S["n_stall"])
        S["stall_open"] = np.where(p4, p4_stall, S["stall_open"])
        o = np.where(engaged, O_ENGAGED, np.where(p4_stall & (S["n_stall"] > mm["n_block"]), O_BLOCKOUT, O_RUN))
        finite = np.isfinite(S["x"]) & np.isfinite(S["v"]) & np.isfinite(S["w_tg"]) & np.isfinite(S["q"]) & np.isfinite(F)
        o = np.where(finite, o, O_NUMERIC)
        o = np.where(S["unsupported"], O_UNSUPPORTED, o)
        if k >= k_command and k + 1 - k_command >= mm["n_max"]:
            late = np.where(S["phase"] == P_P4, O_BLOCKOUT, np.where(S["phase"] == P_P2, O_SYNC_FAIL, O_TIMEOUT))
            o = np.where(o == O_RUN, late, o)
        o = np.where(live, o, O_RUN)
        k += 1
        fin = o != O_RUN
        if not fin.any():
            continue
        outcome[idx[fin]] = o[fin]
        if engaged.any():
            e = fin & engaged & (o == O_ENGAGED)
            t_engage[idx[e]] = t_end[e] - t_command
        S["phase"] = np.where(fin, P_DONE, S["phase"])
        # drop the finished samples from the arrays once they are a quarter of them
        dead = S["phase"] == P_DONE
        if dead.sum() * 4 >= len(idx):
            keep = ~dead
            idx = idx[keep]
            for key in S:
                S[key] = S[key][keep]
            for key in per_sample:
                mm[key] = m[key][idx]
    return outcome, t_engage


# ---- the samples, from railcal ----

def run(cmd, what):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise InputError(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stderr.strip()}")
    return r.stdout


def railcal_samples(args, tmp):
    """run `railcal batch`, export its samples: (parameter dump, column dict, n)"""
    sets = [a for s in args.set for a in ("--set", s)]
    db = os.path.join(tmp, "samples.db")
    run([args.railcal, "batch", args.file, "--samples", str(args.samples), "--seed", str(args.seed),
         "--out", db, "--quiet", "--threads", str(args.threads)] + sets, "railcal batch")
    text = run([args.railcal, "export", db, "--csv"], "railcal export")
    rows = list(csv.reader(text.splitlines()))
    header, rows = rows[0], rows[1:]
    if "outcome" not in header:
        raise InputError(f"railcal export {db}: no outcome column in its header")
    cols = {h: [r[i] for r in rows] for i, h in enumerate(header)}
    dump = run([args.railcal, "params", "dump", args.file] + sets, "railcal params dump")
    return Params(read_dump(dump, f"railcal params dump {args.file}"), args.file), header, cols


def inputs_of(header, cols, pick):
    """the sampled inputs (the columns between idx and outcome) of rows `pick`"""
    names = header[1:header.index("outcome")]
    return {h: np.array([float(cols[h][i]) for i in pick]) for h in names}


def choose(cols, first):
    """rows compared: the first `first`, and every sample that did not engage"""
    n = len(cols["idx"])
    return [i for i in range(n) if i < first or cols["outcome"][i] != "ENGAGED"]


# ---- commands ----

def validate(args):
    with tempfile.TemporaryDirectory() as tmp:
        p, header, cols = railcal_samples(args, tmp)
    pick = choose(cols, args.first if args.first is not None else len(cols["idx"]))
    m = build_model(p, inputs_of(header, cols, pick))
    t0 = time.perf_counter()
    outcome, t_engage = simulate(m, len(pick))
    wall = time.perf_counter() - t0
    dt = m["dt"]
    bad, exact, worst = 0, 0, 0.0
    for j, i in enumerate(pick):
        want_o, got_o = cols["outcome"][i], OUTCOMES[outcome[j]]
        want_t = float(cols["t_engage"][i]) if cols["t_engage"][i] else float("nan")
        same_t = (math.isnan(want_t) and math.isnan(t_engage[j])) or want_t == t_engage[j]
        off = 0.0 if same_t else abs(want_t - t_engage[j]) / dt
        if want_o != got_o or not (off <= args.steps):
            bad += 1
            if bad <= 10:
                print(f"sample {cols['idx'][i]}: railcal {want_o} t_engage {want_t!r}, "
                      f"numpy {got_o} t_engage {t_engage[j]!r}")
        else:
            exact += same_t
            worst = max(worst, off)
    counts = {}
    for i in pick:
        counts[cols["outcome"][i]] = counts.get(cols["outcome"][i], 0) + 1
    print(f"{len(pick)} samples of {args.file} ({', '.join(f'{v} {k}' for k, v in sorted(counts.items()))}), "
          f"numpy lock-step {wall:.1f} s: {len(pick) - bad} agree in outcome and t_engage "
          f"({exact} bit-identical, largest difference {worst:.3g} steps), {bad} disagree")
    missing = [o for o in args.require.split(",") if o and o not in counts]
    if missing:
        print(f"the compared samples hold no {', '.join(missing)} (--require): nothing shows "
              f"that the numpy model gets those right")
    return 1 if bad or missing else 0


def bench(args):
    with tempfile.TemporaryDirectory() as tmp:
        p, header, cols = railcal_samples(args, tmp)
    pick = list(range(len(cols["idx"])))
    m = build_model(p, inputs_of(header, cols, pick))
    for r in range(args.runs):
        t0, c0 = time.perf_counter(), time.process_time()
        simulate(m, len(pick))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(f"numpy lock-step, {len(pick)} samples, run {r + 1}: wall {wall:.2f} s "
              f"({len(pick) / wall:.0f} samples/s), CPU {cpu:.2f} s ({len(pick) / cpu:.0f} samples/s)",
              flush=True)
    return 0


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    for name in ("validate", "bench"):
        c = sub.add_parser(name)
        c.add_argument("file", help="a sweep file (batch FILE)")
        c.add_argument("--railcal", default="build/railcal", help="the railcal executable")
        c.add_argument("--samples", type=int, default=200, help="samples of the railcal sweep")
        c.add_argument("--seed", type=int, default=1)
        c.add_argument("--threads", type=int, default=2, help="railcal's threads (not timed)")
        c.add_argument("--set", action="append", default=[], help="key=value for railcal")
    sub.choices["validate"].add_argument(
        "--first", type=int, help="compare the first FIRST samples and every failure (default: all)")
    sub.choices["validate"].add_argument(
        "--steps", type=float, default=0.0, help="t_engage tolerance in steps (default 0: bit-identical)")
    sub.choices["validate"].add_argument(
        "--require", default="", help="outcomes the compared samples must hold, e.g. SYNC_FAIL,BLOCKOUT")
    sub.choices["bench"].add_argument("--runs", type=int, default=3)
    args = ap.parse_args(argv)
    if np is None:
        print("SKIP: numpy is not installed for this python (/usr/bin/python3 with python3-numpy)")
        return EXIT_SKIP
    np.seterr(all="ignore")  # branches np.where discards may divide by zero
    try:
        return validate(args) if args.command == "validate" else bench(args)
    except InputError as e:
        print(f"bench_numpy_lockstep.py: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
