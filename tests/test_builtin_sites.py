"""The built-in 3-D missions from real launch sites, vsb30-alcantara and vsb30-esrange
(docs/vsb30.md, real launch sites): what their files must hold whether or not the engine flies
them. Oracles: the file of vsb30-v07 (the vehicle is copied from it), the published site
coordinates cited in the files (degrees, minutes, seconds), pyproj.Geod (GeographicLib) for the
estimated nominal impact points along the launch azimuth's geodesic, and a brute-force
point-in-polygon count (matplotlib.path.Path) beside lhvts.geography.inside_polygon.
Flying them (impact inside the polygon, the dispersion block) is the 3-D engine's test."""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest

from lhvts.input import BUILTIN_DIR, builtin_missions
from lhvts.geography import inside_polygon

SITES = ("vsb30-alcantara", "vsb30-esrange")
# the estimated nominal range along the azimuth each file's comments state (km), and the margin
# its polygon keeps around that point (km)
RANGE_KM = {"vsb30-alcantara": 153.6, "vsb30-esrange": 64.4}
MARGIN_KM = {"vsb30-alcantara": 50.0, "vsb30-esrange": 25.0}


def _raw(name: str) -> dict:
    return tomllib.loads((BUILTIN_DIR / f"{name}.toml").read_text(encoding="utf-8"))


def _dms(d: float, m: float, s: float, sign: int) -> float:
    return sign * (d + m / 60.0 + s / 3600.0)


def test_listed_as_builtins():
    """Oracle: the folder of built-in missions; `lhvts missions` lists every .toml in it with
    the first line of its description."""
    missions = builtin_missions()
    for name in SITES:
        path, line = missions[name]
        assert path.stem == name and "estimated" in line


# the rigid model's data every built-in VSB-30 carries (docs/vsb30.md, rigid body): the two site
# files fly the rigid body after rail exit, the paper's mission stays a point mass
RIGID_MOTOR = ("propellant_cg_m", "propellant_inertia_transverse_kgm2",
               "propellant_inertia_axial_kgm2")
RIGID_AERO = ("cn_alpha_per_rad", "x_cp_m", "cm_q_per_rad")
# both motors' thrust scale fitted to the measured V01 and V08 (examples/campaigns/
# vsb30-garcia2011.toml; docs/vsb30.md): the one value the site files change in v07's vehicle
FITTED_THRUST_SCALE = 0.97463


def _point_mass(raw: dict, site: bool = True) -> dict:
    """The file without the rigid model's data, which every stage must carry, and (a site
    file: ``site``) without its rigid-body default and with v07's thrust scale (the motors'
    fitted one checked)."""
    if site:
        assert raw.pop("dynamics") == {"after_rail": "rigid"}
    for st in raw["stage"]:
        assert set(st.pop("mass_properties")) == {"cg_m", "inertia_transverse_kgm2",
                                                  "inertia_axial_kgm2"}
        if "motor" in st and site:
            assert st["motor"]["thrust_scale"] == FITTED_THRUST_SCALE
            st["motor"]["thrust_scale"] = 1.0
        for sec, keys in (("motor", RIGID_MOTOR), ("aero", RIGID_AERO)):
            if sec in st:
                for k in keys:
                    st[sec].pop(k)
    return raw


@pytest.mark.parametrize("name", SITES)
def test_the_vehicle_is_vsb30_v07(name):
    """Oracle: vsb30-v07.toml. Stages, tables, calibrated values, events, recovery, window and
    environment are the same values (besides the rigid model's data, present in every stage); the launch keeps v07's rail (and, at Alcantara, its
    calibrated elevation); the dispersion table is v07's plus an azimuth row."""
    v07, site = _point_mass(_raw("vsb30-v07"), site=False), _raw(name)
    site = _point_mass(site)
    for key in v07:
        if key not in ("mission", "launch", "dispersion"):
            assert site[key] == v07[key], f"{name}: [{key}] differs from vsb30-v07"
    assert set(site) == set(v07) | {"range_safety"}
    launch = site["launch"]
    assert launch["rail_length_m"] == v07["launch"]["rail_length_m"]
    assert "direction" not in launch                     # the azimuth says it
    if name == "vsb30-alcantara":
        assert launch["elevation_deg"] == v07["launch"]["elevation_deg"] == 85.7347
    else:                                                # steeper, to land inside the range
        assert launch["elevation_deg"] == 88.4
    extra = dict(site["dispersion"])
    azimuth = extra.pop("launch.azimuth_deg")
    assert extra == v07["dispersion"]
    # the 0.3 deg tilt of the elevation row, sideways: 0.3 / cos(elevation) deg of azimuth
    want = 0.3 / np.cos(np.radians(launch["elevation_deg"]))
    assert azimuth["sigma"] == pytest.approx(want, abs=0.05)


def _rigid_data(raw: dict) -> list:
    """Per stage: its mass properties and the rigid model's motor and aero keys."""
    return [(st.get("mass_properties"),
             {k: st.get(sec, {}).get(k) for sec, keys in (("motor", RIGID_MOTOR),
                                                          ("aero", RIGID_AERO)) for k in keys})
            for st in raw["stage"]]


@pytest.mark.parametrize("name", SITES + ("vsb30-hypersonic", "vsb30-hypersonic-pitch-rate"))
def test_every_vsb30_carries_the_same_rigid_data(name):
    """Oracle: vsb30-v07.toml's mass properties and stability estimates (docs/vsb30.md's table):
    every built-in VSB-30 carries the same values, so that `--set dynamics.after_rail=rigid`
    flies any of them as the same rigid body."""
    v07 = _raw("vsb30-v07")
    for st in v07["stage"]:                       # complete: every stage, every key
        assert st["mass_properties"] and all(k in st["aero"] for k in RIGID_AERO)
        assert "motor" not in st or all(k in st["motor"] for k in RIGID_MOTOR)
    assert _rigid_data(_raw(name)) == _rigid_data(v07)


def test_site_coordinates_are_the_published_ones():
    """Oracle: the published figures the files cite. Alcantara: 2 deg 19' 03.2" S,
    44 deg 22' 05" W (German Wikipedia); Esrange's suborbital launch site: 67.89331 N,
    21.10722 E (English Wikipedia's map), within 200 m of the German article's 67 deg 53' 38" N,
    21 deg 06' 25" E."""
    from pyproj import Geod
    alc, esr = _raw("vsb30-alcantara")["launch"], _raw("vsb30-esrange")["launch"]
    assert alc["latitude_deg"] == pytest.approx(_dms(2, 19, 3.2, -1), abs=1e-6)
    assert alc["longitude_deg"] == pytest.approx(_dms(44, 22, 5.0, -1), abs=1e-6)
    assert (esr["latitude_deg"], esr["longitude_deg"]) == (67.89331, 21.10722)
    _, _, d = Geod(ellps="WGS84").inv(esr["longitude_deg"], esr["latitude_deg"],
                                      _dms(21, 6, 25, 1), _dms(67, 53, 38, 1))
    assert d < 200.0
    assert alc["azimuth_deg"] == 45.0 and esr["azimuth_deg"] == 0.0     # E: north-east, north


@pytest.mark.parametrize("name", SITES)
def test_polygon_holds_the_estimated_nominal_impact(name):
    """Oracles: pyproj.Geod's direct geodesic for the estimated nominal impact (the stated range
    along the launch azimuth from the site), which the file's comments must quote to 1e-4 deg; a
    brute-force point-in-polygon count (matplotlib.path.Path) agreeing with
    lhvts.geography.inside_polygon; the geodesic distance from that point to every edge
    (straight in longitude/latitude, densified) at least the margin."""
    from matplotlib.path import Path as MPath
    from pyproj import Geod
    raw = _raw(name)
    launch, poly = raw["launch"], raw["range_safety"]
    lat_v, lon_v = np.array(poly["latitude_deg"]), np.array(poly["longitude_deg"])
    assert len(lat_v) == len(lon_v) >= 3 and poly["name"]
    geod = Geod(ellps="WGS84")
    lon, lat, _ = geod.fwd(launch["longitude_deg"], launch["latitude_deg"],
                           launch["azimuth_deg"], RANGE_KM[name] * 1e3)
    # the comments quote this point ("1.3350 deg S, 43.3922 deg W")
    text = (BUILTIN_DIR / f"{name}.toml").read_text(encoding="utf-8")
    m = re.search(r"(\d+\.\d{4}) deg ([NS]), (\d+\.\d{4}) deg ([EW])", text)
    assert m, f"{name}: the estimated nominal impact is not quoted in the comments"
    quoted = (float(m[1]) * (1 if m[2] == "N" else -1), float(m[3]) * (1 if m[4] == "E" else -1))
    assert quoted == pytest.approx((lat, lon), abs=1e-4)
    assert f"{RANGE_KM[name]} km" in text
    assert inside_polygon(np.array([lat]), np.array([lon]), lat_v, lon_v)[0]
    assert MPath(np.c_[lon_v, lat_v]).contains_point((lon, lat))
    t = np.linspace(0.0, 1.0, 2001)
    for i in range(len(lat_v)):
        j = (i + 1) % len(lat_v)
        el, eo = lat_v[i] + t * (lat_v[j] - lat_v[i]), lon_v[i] + t * (lon_v[j] - lon_v[i])
        _, _, d = geod.inv(np.full_like(el, lon), np.full_like(el, lat), eo, el)
        assert d.min() > MARGIN_KM[name] * 1e3, f"{name}: edge {i} is {d.min() / 1e3:.1f} km away"


@pytest.mark.parametrize("name", ("vsb30-v07", "vsb30-hypersonic", "vsb30-hypersonic-pitch-rate"))
def test_every_vsb30_flies_as_a_rigid_body(name):
    """Oracle: the files' own event sequence and the point-mass flight. `--set
    dynamics.after_rail=rigid` flies the two ascent stacks as a rigid body (the payload of the
    hypersonic missions, which carries a lift slope, leaves with dynamics:free and never flies
    rigid, so its CL is not refused); the apogee stays within 3 % of the point mass's (the
    rigid ascent of vsb30-v07: 254.3 against 252.9 km, docs/vsb30.md)."""
    import lhvts
    from lhvts.core.compile import rigid_stacks
    from lhvts.flight import resolve
    m = resolve(name, {"dynamics.after_rail": "rigid"})
    assert rigid_stacks(m) == {0, 1}
    rigid = lhvts.simulate(m, record=False).summary()
    point = lhvts.simulate(name, record=False).summary()
    assert rigid["apogee"]["altitude_m"] == pytest.approx(point["apogee"]["altitude_m"], rel=0.03)
    assert rigid["stability"]["static_margin_rail_exit_cal"] > 1.0


def test_a_lifting_stack_that_flies_rigid_is_refused():
    """Oracle: the rigid model's rule (docs/model.md, rigid body: the normal force replaces the
    CL tables). vsb30-hypersonic with its payload switched to dynamics:rigid instead of free:
    the payload's cl_alpha_per_rad is refused, naming the key."""
    import dataclasses

    from lhvts.core.compile import compile_mission
    from lhvts.errors import InputError
    from lhvts.flight import resolve
    from lhvts.spec import Action
    m = resolve("vsb30-hypersonic", {"dynamics.after_rail": "rigid"})
    events = list(m.events)
    k = next(i for i, e in enumerate(events) if any(a.kind == "dynamics" for a in e.actions))
    events[k] = dataclasses.replace(events[k], actions=tuple(
        Action(kind="dynamics", dynamics="rigid") if a.kind == "dynamics" else a
        for a in events[k].actions))
    with pytest.raises(InputError) as e:
        compile_mission(dataclasses.replace(m, events=tuple(events)))
    assert e.value.key == "stage.payload.aero.cl_alpha_per_rad"
