"""The Calisto wind oracle measured with RocketPy (an external check, not a dependency of lhvts:
run it with a separate Python that has RocketPy installed, e.g.
``python -m venv /tmp/rp && /tmp/rp/bin/pip install rocketpy``)::

    /tmp/rp/bin/python benchmarks/rocketpy_calisto_wind.py

RocketPy's first-simulation Calisto (its docs' inputs, the thrust and drag curves of
examples/calisto/, fins without the airfoil file), ballistic (no parachutes), in the standard
atmosphere with and without a steady 5 m/s wind from the west: the impact's upwind (westward)
shift, flown twice by RocketPy's 6-DoF:

- as released (measured with 1.13.0: 770.7 m; 771.2 m with the NACA 0012 airfoil file);
- with the position-vector convention of ``Flight.u_dot_generalized`` corrected (RocketPy issue
  #1186, pull request #1196, both open when measured): its equations want r_CM and r_NOZ from
  the centre of dry mass to the centre of mass and to the nozzle, the Rocket attributes it reads
  (``com_to_cdm_function``, ``nozzle_to_cdm``) run the other way, which puts the burning rocket's
  centre of mass on the nose side of the dry one and lengthens the restoring moment's arm by
  twice their distance (0.2 m, 1.7 calibres, at rail exit). Negating the two attributes (nothing
  else) gives the corrected flight: 633.6 m (634.3 m with the airfoil file), the oracle of
  tests/test_geometry_aero.py.

The fins with span 0.15 m instead of 0.11 (a larger margin) are flown too: 947.7 m as released,
847.3 m corrected.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rocketpy import Environment, Flight, Rocket, SolidMotor

DATA = Path(__file__).resolve().parent.parent / "examples" / "calisto"


def _curve(name):
    return [tuple(r) for r in np.loadtxt(DATA / name, delimiter=",", comments="#", skiprows=4)]


def calisto(span_m=0.110, corrected=False):
    """RocketPy's Calisto of its first-simulation docs (positions on its tail-to-nose axis)."""
    motor = SolidMotor(
        thrust_source=str(DATA / "Cesaroni_M1670.eng"), dry_mass=1.815,
        dry_inertia=(0.125, 0.125, 0.002), nozzle_radius=0.033, grain_number=5,
        grain_density=1815, grain_outer_radius=0.033, grain_initial_inner_radius=0.015,
        grain_initial_height=0.120, grain_separation=0.005,
        grains_center_of_mass_position=0.397, center_of_dry_mass_position=0.317,
        nozzle_position=0, burn_time=3.9, throat_radius=0.011,
        coordinate_system_orientation="nozzle_to_combustion_chamber")
    r = Rocket(radius=0.0635, mass=14.426, inertia=(6.321, 6.321, 0.034),
               power_off_drag=_curve("power-off-drag.csv"),
               power_on_drag=_curve("power-on-drag.csv"), center_of_mass_without_motor=0,
               coordinate_system_orientation="tail_to_nose")
    r.add_motor(motor, position=-1.255)
    r.set_rail_buttons(upper_button_position=0.0818, lower_button_position=-0.6182,
                       angular_position=45)
    r.add_nose(length=0.55829, kind="von karman", position=1.278)
    r.add_trapezoidal_fins(n=4, root_chord=0.120, tip_chord=0.060, span=span_m,
                           position=-1.04956, cant_angle=0.5)
    r.add_tail(top_radius=0.0635, bottom_radius=0.0435, length=0.060, position=-1.194656)
    if corrected:                   # issue #1186: the vectors from the centre of dry mass
        r.com_to_cdm_function = -1 * r.com_to_cdm_function
        r.nozzle_to_cdm = -r.nozzle_to_cdm
    return r


def upwind_m(**kw) -> float:
    """The westward shift of the impact in the 5 m/s west wind from the still-air one."""
    x = []
    for u in (0.0, 5.0):
        env = Environment(latitude=32.990254, longitude=-106.974998, elevation=1400)
        env.set_atmospheric_model(type="custom_atmosphere", wind_u=[(0, u), (30000, u)],
                                  wind_v=[(0, 0), (30000, 0)])
        f = Flight(rocket=calisto(**kw), environment=env, rail_length=5.2, inclination=85,
                   heading=0, terminate_on_apogee=False)
        x.append(f.x_impact)
    return -(x[1] - x[0])


if __name__ == "__main__":
    for kw in ({}, {"corrected": True}, {"span_m": 0.15}, {"span_m": 0.15, "corrected": True}):
        print(kw, f"upwind shift {upwind_m(**kw):.1f} m")
