"""Mission (validated data) -> the flat arrays the compiled engine flies (see lhvts.core.layout).

Also adds the implied events of the contract (mission-format.md, Defaults): the first stage's
motor ignites at t = 0 unless an event ignites it; rail exit switches ramp to turning unless a
rail-exit event sets the dynamics; the flight stops at impact. The apogee is always located.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lhvts.core import layout as L
from lhvts.core.atmosphere import MODEL_CODES
from lhvts.core.earth import (GRAVITY_CODES, WGS84_A_M, WGS84_GM_M3PS2, WGS84_J2, WGS84_OMEGA_RADPS)
from lhvts.errors import InputError
from lhvts.spec import Action, Condition, Event, Mission, Table
from lhvts.core.tables import pack_1d, pack_1d_cum, pack_2d


@dataclass(frozen=True)
class Compiled:
    mission: Mission
    P: np.ndarray
    I: np.ndarray
    T: np.ndarray
    paths: dict           # parameter path -> index into P
    stage_names: tuple
    events: tuple         # (label, Event) per compiled event, user events first
    n_user_events: int


def _table_kind(tab: Table | None) -> int:
    if tab is None:
        return 0
    if tab.axes == ("mach",):
        return 1
    if tab.axes == ("alpha_deg",):
        return 2
    if tab.axes == ("mach", "alpha_deg"):
        return 3
    raise InputError(f"unsupported table axes {tab.axes}")


def compile_mission(m: Mission) -> Compiled:
    src = m.source
    stages = m.stages
    ns = len(stages)
    names = [s.name for s in stages]
    index = {n: i for i, n in enumerate(names)}

    # ---- events: the file's, then the implied defaults
    events: list[tuple[str, Event]] = [(f"event[{i}]", e) for i, e in enumerate(m.events)]
    n_user = len(events)
    ignites_first = any(a.kind == "ignite" and a.stage == names[0] for _, e in events for a in e.actions)
    if stages[0].motor is not None and not ignites_first:
        events.append(("default: first stage ignites at t = 0",
                       Event(Condition("time", 0.0), (Action("ignite", stage=names[0]),))))
    on_rail = m.initial_state is None
    if on_rail and not any(e.when.kind == "rail_exit" and any(a.kind == "dynamics" for a in e.actions)
                           for _, e in events):
        events.append(("default: rail exit -> turning",
                       Event(Condition("rail_exit"), (Action("dynamics", dynamics="turning"),))))
    if on_rail:
        events.append(("lift-off", Event(Condition("liftoff"), ())))
    events.append(("apogee", Event(Condition("apogee"), ())))
    events.append(("impact", Event(Condition("impact"), (Action("stop"),))))
    ne = len(events)
    actions = [a for _, e in events for a in e.actions]
    na = len(actions)

    P = np.full(L.P_NG + ns * L.PS + ne * L.PE + na * L.PA, np.nan)
    I = np.full(L.I_NG + ns * L.IS + ne * L.IE + na * L.IA, -1, dtype=np.int64)
    chunks: list[np.ndarray] = []
    tsize = [0]

    def add_table(arr: np.ndarray) -> int:
        off = tsize[0]
        chunks.append(arr)
        tsize[0] += arr.size
        return off

    def add(tab: Table | None) -> int:
        if tab is None:
            return -1
        if len(tab.axes) == 1:
            return add_table(pack_1d(tab.grid[0], tab.values))
        return add_table(pack_2d(tab.grid[0], tab.grid[1], tab.values))

    paths: dict[str, int] = {}
    env = m.environment
    # ---- environment
    P[L.P_A] = env.radius_m if env.earth == "sphere" else WGS84_A_M
    if env.earth == "sphere":
        paths["environment.radius_m"] = L.P_A
    P[L.P_GM] = WGS84_GM_M3PS2
    P[L.P_J2] = WGS84_J2
    P[L.P_OMEGA] = WGS84_OMEGA_RADPS if env.rotation else 0.0
    P[L.P_G0] = env.g0_mps2
    P[L.P_RHO0] = env.rho0_kgpm3
    P[L.P_HS] = env.scale_height_m
    paths.update({"environment.g0_mps2": L.P_G0, "environment.rho0_kgpm3": L.P_RHO0,
                  "environment.scale_height_m": L.P_HS})
    I[L.I_GRAV] = GRAVITY_CODES[env.gravity]
    I[L.I_ATM] = MODEL_CODES[env.atmosphere]
    I[L.I_WIND] = add(env.wind)
    I[L.I_PROG] = add(m.pitch_program)
    # ---- start
    if on_rail:
        la = m.launch
        I[L.I_START] = 0
        I[L.I_DYN0] = L.D_RAMP
        P[L.P_ALT0] = la.altitude_m
        P[L.P_ELEV0] = la.elevation_deg
        P[L.P_RAIL] = la.rail_length_m
        P[L.P_DIR] = 1.0 if la.direction == "east" else -1.0
        P[L.P_VE0] = 0.0
        P[L.P_VU0] = 0.0
        P[L.P_PITCH0] = 0.0
        paths.update({"launch.altitude_m": L.P_ALT0, "launch.elevation_deg": L.P_ELEV0,
                      "launch.rail_length_m": L.P_RAIL})
    else:
        st = m.initial_state
        I[L.I_START] = 1
        I[L.I_DYN0] = L.DYNAMICS_CODES[st.dynamics]
        P[L.P_ALT0] = st.altitude_m
        P[L.P_ELEV0] = np.nan if st.elevation_deg is None else st.elevation_deg
        P[L.P_RAIL] = 0.0
        P[L.P_DIR] = 1.0 if st.direction == "east" else -1.0
        P[L.P_VE0] = st.velocity_east_mps
        P[L.P_VU0] = st.velocity_up_mps
        P[L.P_PITCH0] = st.pitch_rate_dps
        paths.update({"initial_state.altitude_m": L.P_ALT0,
                      "initial_state.velocity_east_mps": L.P_VE0,
                      "initial_state.velocity_up_mps": L.P_VU0,
                      "initial_state.pitch_rate_dps": L.P_PITCH0})
        if st.elevation_deg is not None:
            paths["initial_state.elevation_deg"] = L.P_ELEV0
        if st.dynamics == "program" and m.pitch_program is None:
            raise InputError("dynamics 'program' needs a [pitch_program]", file=src,
                             key="initial_state.dynamics")
    # ---- integrator and window
    it = m.integrator
    I[L.I_METHOD] = 0 if it.method == "rk4" else 1
    I[L.I_FRAME] = L.FRAME_CODES[m.dynamics.turning_frame]
    I[L.I_SCHEME] = L.SCHEME_CODES[m.dynamics.turning_scheme]
    I[L.I_MAXSTEPS] = int(it.max_steps)
    P[L.P_STEP] = it.step_s
    P[L.P_OUTSTEP] = it.output_step_s
    P[L.P_TMAX] = it.max_time_s
    P[L.P_RTOL] = it.rtol
    P[L.P_ATOL] = it.atol
    paths.update({"integrator.step_s": L.P_STEP, "integrator.output_step_s": L.P_OUTSTEP,
                  "integrator.max_time_s": L.P_TMAX, "integrator.rtol": L.P_RTOL,
                  "integrator.atol": L.P_ATOL})
    # the window is always tracked (studies may set it); the summary shows it if the file has one
    I[L.I_HASWIN] = 1 if m.window is not None else 0
    w = m.window
    P[L.P_WMACH] = w.mach_min if w is not None else 6.8
    P[L.P_WALTMIN] = w.altitude_min_m if w is not None else 0.0
    P[L.P_WALTMAX] = w.altitude_max_m if w is not None else 30000.0
    paths.update({"window.mach_min": L.P_WMACH, "window.altitude_min_m": L.P_WALTMIN,
                  "window.altitude_max_m": L.P_WALTMAX})
    # ---- stages
    I[L.I_NS] = ns
    for k, s in enumerate(stages):
        pb = L.P_NG + k * L.PS
        ib = L.I_NG + k * L.IS
        base = f"stage.{s.name}"
        P[pb + L.S_INERT] = s.inert_mass_kg
        paths[f"{base}.inert_mass_kg"] = pb + L.S_INERT
        mo = s.motor
        P[pb + L.S_PROP] = 0.0
        P[pb + L.S_TSCALE] = 1.0
        P[pb + L.S_AEXIT] = 0.0
        I[ib + L.SI_MOTOR] = 0
        I[ib + L.SI_VAC] = 0
        I[ib + L.SI_MASSMODE] = 0
        if mo is not None:
            I[ib + L.SI_MOTOR] = 1
            P[pb + L.S_PROP] = mo.propellant_mass_kg
            P[pb + L.S_TSCALE] = mo.thrust_scale
            P[pb + L.S_AEXIT] = mo.nozzle_exit_area_m2
            P[pb + L.S_ISP] = mo.isp_s if mo.isp_s is not None else np.nan
            P[pb + L.S_ISPG0] = mo.isp_g0_mps2
            I[ib + L.SI_VAC] = 1 if mo.thrust_is_vacuum else 0
            mk = f"{base}.motor"
            paths.update({f"{mk}.propellant_mass_kg": pb + L.S_PROP,
                          f"{mk}.thrust_scale": pb + L.S_TSCALE,
                          f"{mk}.nozzle_exit_area_m2": pb + L.S_AEXIT,
                          f"{mk}.isp_g0_mps2": pb + L.S_ISPG0})
            if mo.isp_s is not None:
                paths[f"{mk}.isp_s"] = pb + L.S_ISP
            if mo.thrust is not None:
                I[ib + L.SI_THRUST] = add_table(pack_1d_cum(mo.thrust.grid[0], mo.thrust.values))
                tt = np.asarray(mo.thrust.grid[0], float)
                vv = np.asarray(mo.thrust.values, float)
                P[pb + L.S_ITABLE] = float(np.sum(0.5 * (vv[1:] + vv[:-1]) * np.diff(tt)))
                if P[pb + L.S_ITABLE] <= 0:
                    raise InputError("the thrust table delivers no impulse", file=src,
                                     key=f"{mk}.thrust")
            else:
                if mo.constant_thrust_N is None or mo.isp_s is None:
                    raise InputError("a motor needs a thrust table, or constant_thrust_N with isp_s",
                                     file=src, key=f"{mk}.thrust")
                I[ib + L.SI_THRUST] = -1
                P[pb + L.S_CTHRUST] = mo.constant_thrust_N
                paths[f"{mk}.constant_thrust_N"] = pb + L.S_CTHRUST
            if mo.propellant_remaining is not None:
                I[ib + L.SI_MASSMODE] = 2
                I[ib + L.SI_PROPTAB] = add(mo.propellant_remaining)
            elif mo.isp_s is not None:
                I[ib + L.SI_MASSMODE] = 1
                if mo.thrust is not None:
                    need = mo.thrust_scale * P[pb + L.S_ITABLE] / (mo.isp_s * mo.isp_g0_mps2)
                    if need > mo.propellant_mass_kg * (1 + 1e-9):
                        raise InputError(
                            f"the thrust table at isp_s = {mo.isp_s:g} s burns {need:.6g} kg, more "
                            f"than propellant_mass_kg = {mo.propellant_mass_kg:g}", file=src,
                            key=f"{mk}.isp_s")
        ae = s.aero
        I[ib + L.SI_AERO] = 0
        I[ib + L.SI_CDKIND] = I[ib + L.SI_CLKIND] = I[ib + L.SI_CDPKIND] = 0
        P[pb + L.S_SREF] = 0.0
        P[pb + L.S_CDSCALE] = 1.0
        P[pb + L.S_CLSCALE] = 1.0
        P[pb + L.S_CLALPHA] = 0.0
        if ae is not None:
            I[ib + L.SI_AERO] = 1
            P[pb + L.S_SREF] = ae.reference_area_m2
            P[pb + L.S_CDSCALE] = ae.cd_scale
            P[pb + L.S_CLSCALE] = ae.cl_scale
            P[pb + L.S_CLALPHA] = ae.cl_alpha_per_rad
            I[ib + L.SI_CD] = add(ae.cd)
            I[ib + L.SI_CDKIND] = _table_kind(ae.cd)
            I[ib + L.SI_CL] = add(ae.cl)
            I[ib + L.SI_CLKIND] = _table_kind(ae.cl)
            I[ib + L.SI_CDP] = add(ae.cd_power_on)
            I[ib + L.SI_CDPKIND] = _table_kind(ae.cd_power_on)
            ak = f"{base}.aero"
            paths.update({f"{ak}.reference_area_m2": pb + L.S_SREF, f"{ak}.cd_scale": pb + L.S_CDSCALE,
                          f"{ak}.cl_scale": pb + L.S_CLSCALE,
                          f"{ak}.cl_alpha_per_rad": pb + L.S_CLALPHA})
    # ---- events and actions
    I[L.I_NE] = ne
    I[L.I_NA] = na
    I[L.I_NUSER] = n_user
    ep = L.P_NG + ns * L.PS
    ap = ep + ne * L.PE
    ei = L.I_NG + ns * L.IS
    ai = ei + ne * L.IE
    a_next = 0
    for e, (label, ev) in enumerate(events):
        c = ev.when
        I[ei + e * L.IE + L.EI_KIND] = L.CONDITION_CODES[c.kind]
        I[ei + e * L.IE + L.EI_STAGE] = index[c.stage] if c.stage is not None else -1
        I[ei + e * L.IE + L.EI_A0] = a_next
        I[ei + e * L.IE + L.EI_NA] = len(ev.actions)
        P[ep + e * L.PE + L.E_VALUE] = c.value
        P[ep + e * L.PE + L.E_DELAY] = ev.delay_s
        if e < n_user:
            paths[f"event.{e}.delay_s"] = ep + e * L.PE + L.E_DELAY
            if c.kind not in ("rail_exit", "burnout", "ignition", "apogee", "impact"):
                paths[f"event.{e}.value"] = ep + e * L.PE + L.E_VALUE
        for j, a in enumerate(ev.actions):
            I[ai + a_next * L.IA + L.AI_KIND] = L.ACTION_CODES[a.kind]
            I[ai + a_next * L.IA + L.AI_STAGE] = index[a.stage] if a.stage is not None else -1
            if a.kind == "turning_frame":
                I[ai + a_next * L.IA + L.AI_DYN] = L.FRAME_CODES[a.dynamics]
            else:
                I[ai + a_next * L.IA + L.AI_DYN] = L.DYNAMICS_CODES[a.dynamics] if a.dynamics else -1
            P[ap + a_next * L.PA + L.A_VALUE] = a.value
            if e < n_user and a.kind in ("pitch_rate_dps", "elevation_deg"):
                paths[f"event.{e}.do.{j}"] = ap + a_next * L.PA + L.A_VALUE
            if a.kind == "dynamics" and a.dynamics == "program" and m.pitch_program is None:
                raise InputError("dynamics 'program' needs a [pitch_program]", file=src,
                                 key=f"{label}.do")
            a_next += 1
    T = np.concatenate(chunks) if chunks else np.zeros(1)
    return Compiled(m, P, I, T, paths, tuple(names), tuple(events), n_user)
