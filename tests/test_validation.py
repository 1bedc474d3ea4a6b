"""The validation against the ten published VSB-30 flights (``lhvts.validation``).

Oracles: the published table itself (Garcia et al. 2011: the operators' nominal predictions are
4.5 % apogee RMS and 19.7 km range RMS from the measured flights, a check of the transcription);
``lhvts.simulate`` at the published settings for two rows (the table's numbers are what the
public API gives); GeographicLib (pyproj) for the impact's distance from the site; the
checked-in tables of docs/vsb30.md and README.md are the generated one.
"""

import math
from pathlib import Path

import pytest

import lhvts
import lhvts.validation as V

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def table():
    return V.table()


def test_transcribed_flights_give_the_published_nominal_errors():
    """Oracle: the paper's own statistics of the operators' nominal against the measured."""
    a = [100 * (f.apogee_nominal_km - f.apogee_measured_km) / f.apogee_measured_km for f in V.FLIGHTS]
    r = [f.range_nominal_km - f.range_measured_km for f in V.FLIGHTS]
    assert math.sqrt(sum(x * x for x in a) / 10) == pytest.approx(4.5, abs=0.05)
    assert math.sqrt(sum(x * x for x in r) / 10) == pytest.approx(19.7, abs=0.05)
    assert [f.name for f in V.FLIGHTS] == [f"V{i:02d}" for i in range(1, 11)]


@pytest.mark.parametrize("name", ["V01", "V08"])
def test_two_rows_are_what_simulate_gives_at_the_published_settings(table, name):
    f = V.flight(name)
    mission = "vsb30-alcantara" if name == "V01" else "vsb30-esrange"
    s = lhvts.simulate(mission, overrides={"launch.elevation_deg": f.elevation_deg,
                                           "launch.azimuth_deg": f.azimuth_deg,
                                           "stage.payload.inert_mass_kg": f.payload_kg},
                       record=False).summary()
    row = next(r for r in table["rows"] if r["flight"] == name)
    assert row["lhvts_apogee_km"] == pytest.approx(s["apogee"]["altitude_m"] / 1e3, rel=1e-12)
    pyproj = pytest.importorskip("pyproj")
    _, _, dist = pyproj.Geod(ellps="WGS84").inv(s["launch_site"]["longitude_deg"],
                                                s["launch_site"]["latitude_deg"],
                                                s["impact"]["longitude_deg"], s["impact"]["latitude_deg"])
    assert row["lhvts_range_km"] == pytest.approx(dist / 1e3, abs=1e-6)


def test_statistics_split_fitted_and_held_out(table):
    """Oracle: the statistics recomputed by hand from the rows."""
    st = table["statistics"]
    held = [r for r in table["rows"] if not r["fitted"]]
    assert st["held_out"]["apogee_vs_measured_pct"]["n"] == len(held)
    assert st["fitted"]["apogee_vs_measured_pct"]["n"] == len(table["rows"]) - len(held)
    e = [r["lhvts_range_km"] - r["measured_range_km"] for r in held]
    assert st["held_out"]["range_vs_measured_km"]["rms"] == pytest.approx(
        math.sqrt(sum(x * x for x in e) / len(e)), rel=1e-12)
    assert {r["flight"] for r in table["rows"] if r["fitted"]} == set(V.FITTED)


def test_docs_and_readme_show_the_generated_table(table):
    text = V.markdown(table)
    for page in (ROOT / "docs/vsb30.md", ROOT / "README.md"):
        assert text in page.read_text(encoding="utf-8"), (
            f"{page.name} does not show the current validation table: "
            "python -m lhvts.validation --update README.md docs/vsb30.md")


def test_a_set_without_a_value_is_exit_2(capsys):
    """Bad input: ``--set PATH`` without ``=VALUE`` is exit 2 naming --set, not a traceback."""
    assert V.main(["--set", "launch.elevation"]) == 2
    assert "--set: expected PATH=VALUE" in capsys.readouterr().err
