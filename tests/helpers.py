"""Missions built directly from lhvts.spec for engine tests (no mission-file parsing)."""

from __future__ import annotations

import numpy as np

from lhvts.spec import (Aero, Action, Condition, Dynamics, Environment, Event, InitialState,
                        Integrator, Launch, Mission, Motor, Stage, Table)


def table(axis, x, y):
    return Table((axis,), (np.asarray(x, float),), np.asarray(y, float))


def vacuum_env(rotation=False, gravity="point_mass", earth="sphere", radius_m=6371000.0, g0=9.80665):
    return Environment(earth=earth, radius_m=radius_m, gravity=gravity, g0_mps2=g0,
                       rotation=rotation, atmosphere="none")


def coast_mission(alt=100e3, ve=3000.0, vu=2000.0, method="rk4", step=0.01, tmax=3000.0,
                  env=None, dynamics="free", events=(), stages=None, **integ):
    return Mission(
        name="coast",
        stages=stages or (Stage("body", 100.0),),
        environment=env or vacuum_env(),
        launch=None,
        initial_state=InitialState(altitude_m=alt, velocity_east_mps=ve, velocity_up_mps=vu,
                                   dynamics=dynamics),
        integrator=Integrator(method=method, step_s=step, output_step_s=integ.pop("output_step_s", 1.0),
                              max_time_s=tmax, **integ),
        events=tuple(events),
    )


# The reconstructed VSB-30 data set of docs/vsb30.md (E: estimates), for engine tests.
MACH = [0, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 8, 10]
CD_FULL = [.45, .45, .48, .56, .80, .92, .90, .80, .66, .57, .50, .42, .37, .34, .31, .30]
CD_UPPER = [.38, .38, .41, .48, .70, .80, .78, .70, .58, .50, .44, .37, .33, .30, .28, .27]
CD_PAYLOAD = [.30, .30, .33, .40, .58, .65, .64, .58, .50, .44, .40, .34, .30, .28, .26, .25]
S31_T = [0, 0.15, 0.4, 1.5, 4, 7, 9.5, 11, 12, 12.8, 13.5]
S31_F = [0, 133.1, 166.3, 162.2, 149.7, 133.1, 116.4, 99.8, 66.5, 24.9, 0]
S30_T = [0, 0.3, 0.8, 5, 10, 15, 20, 24, 25.5, 27, 28.2, 29]
S30_F = [0, 91.9, 103.6, 96.8, 90.0, 83.2, 76.5, 69.7, 63.9, 38.7, 11.6, 0]


def power_on(cd):
    return [c - 0.08 * max(0.0, 1 - m / 4) for m, c in zip(MACH, cd)]


def vsb30(method="rk4", step=0.01, elevation=86.0, frame="air", scheme="paper", payload_kg=400.0,
          atmosphere="us1962", output_step=0.1, rtol=1e-8, extra_events=(), cl_alpha=0.0,
          pitch_after_59=0.0):
    env = Environment(atmosphere=atmosphere)
    s31 = Stage("S31", 380.0,
                Motor(650.0, thrust=table("time_s", S31_T, np.array(S31_F) * 1e3),
                      thrust_is_vacuum=True, nozzle_exit_area_m2=0.10),
                Aero(0.2437, cd=table("mach", MACH, CD_FULL),
                     cd_power_on=table("mach", MACH, power_on(CD_FULL))))
    s30 = Stage("S30", 290.0,
                Motor(880.0, thrust=table("time_s", S30_T, np.array(S30_F) * 1e3),
                      thrust_is_vacuum=True, nozzle_exit_area_m2=0.10),
                Aero(0.2437, cd=table("mach", MACH, CD_UPPER),
                     cd_power_on=table("mach", MACH, power_on(CD_UPPER))))
    pay = Stage("payload", payload_kg, None,
                Aero(0.1507, cd=table("mach", MACH, CD_PAYLOAD), cl_alpha_per_rad=cl_alpha))
    events = (
        Event(Condition("burnout", stage="S31"), (Action("jettison", stage="S31"),)),
        Event(Condition("time", 15.0), (Action("ignite", stage="S30"),)),
        Event(Condition("time", 59.0), (Action("jettison", stage="S30"), Action("dynamics", dynamics="free"),
                                        Action("pitch_rate_dps", value=pitch_after_59))),
    ) + tuple(extra_events)
    return Mission(name="vsb30-test", stages=(s31, s30, pay), environment=env,
                   launch=Launch(0.0, elevation, 10.0, "east"),
                   integrator=Integrator(method=method, step_s=step, output_step_s=output_step,
                                         max_time_s=3000.0, rtol=rtol),
                   dynamics=Dynamics(turning_frame=frame, turning_scheme=scheme),
                   events=events)
