"""The pitch program's azimuth column (issue 13): `[pitch_program] azimuth_deg = [...]` points the
axis at the table's elevation and azimuth in the local frame."""

from __future__ import annotations

import numpy as np
import pytest

from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import mission_from_dict

PROGRAM = {"time_s": [0.0, 10.0, 20.0], "elevation_deg": [80.0, 60.0, 40.0]}


def _mission(azimuth=None, lat=30.0, heading=90.0):
    pp = dict(PROGRAM)
    if azimuth is not None:
        pp["azimuth_deg"] = azimuth
    raw = {"mission": {"name": "program"},
           "environment": {"earth": "sphere", "radius_m": 6371000.0, "gravity": "point_mass",
                           "rotation": False, "atmosphere": "none"},
           "initial_state": {"altitude_m": 20000.0, "speed_mps": 800.0,
                             "flight_path_angle_deg": 60.0, "latitude_deg": lat,
                             "heading_deg": heading, "dynamics": "program"},
           "pitch_program": pp,
           "integrator": {"method": "rk4", "step_s": 0.01, "output_step_s": 0.5,
                          "max_time_s": 30.0},
           "stage": [{"name": "body", "inert_mass_kg": 100.0}]}
    return mission_from_dict(raw, source="program.toml")


def test_launch_azimuth_column_is_the_flight_without_it():
    """Oracle: the definition (without the column the program's azimuth is the launch azimuth):
    a column holding the heading flies the same flight, every history column equal."""
    a = simulate(_mission([90.0, 90.0, 90.0]))
    b = simulate(_mission())
    for col in ("x_m", "y_m", "z_m", "elevation_deg", "axis_azimuth_deg", "theta_rad"):
        np.testing.assert_array_equal(a[col], b[col])


def test_axis_follows_the_azimuth_and_elevation_tables():
    """Oracle: linear interpolation of the tables (numpy.interp): at every sample of the program
    the axis' elevation and azimuth in the local geodetic frame (history columns) are the
    tables' values."""
    az = [90.0, 45.0, 10.0]
    tr = simulate(_mission(az))
    t = np.asarray(tr["time_s"])
    np.testing.assert_allclose(tr["axis_azimuth_deg"], np.interp(t, PROGRAM["time_s"], az),
                               atol=1e-9)
    np.testing.assert_allclose(tr["elevation_deg"],
                               np.interp(t, PROGRAM["time_s"], PROGRAM["elevation_deg"]), atol=1e-9)


def test_bad_azimuth_column():
    """Bad input names the key: azimuths beyond [-360, 720], a column of another length."""
    with pytest.raises(InputError, match="pitch_program.azimuth_deg"):
        _mission([90.0, 800.0, 90.0])
    with pytest.raises(InputError, match="pitch_program"):
        _mission([90.0, 80.0])
