"""Standard atmospheres against the standards' published tables.

Oracles (never values computed by lhvts or from the defining constants, except where a test says
it checks a definition):

- [T1] U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), Part 4, Table I,
  geometric-altitude pages, as transcribed with document page numbers in a public golden-vector
  generator ("BELOW86_ROWS", pp. 53-67; density nodes pp. 68-73).
- [T1h] Table I rows 80-100 km at 0.5 km, public copy (the ``atmosphere100`` array of a missile
  trajectory code; its last two rows are mislabelled and not used). Columns T, rho, p.
- [T1g] Table I geopotential-altitude rows and the Table 4 layer-base values, as used in the
  ussa1976 package tests (rayference/ussa1976, tests/test_core.py).
- [T1p] Table I rows in the poliastro COESA76 tests ("solutions directly taken from COESA76
  report") and Table III speed of sound there; layer-base values in the poliastro
  documentation, poliastro.earth.atmosphere.coesa76.
- [T1j] Table I rows in the COESA.jl tests (danielmatz/COESA.jl, test/runtests.jl).
- [PDAS] R. Carmichael's Public Domain Aeronautical Software atmosphere module, UpperAtmosphere:
  pressure and density ratios of the 1976 standard at 25 altitudes 86-1000 km (times
  p0 = 101325 Pa, rho0 = 1.225 kg/m^3).
- [C] the USSA76 density list of H. D. Curtis, Orbital Mechanics for Engineering Students.
- [S62] U.S. Standard Atmosphere 1962, values at the layer and segment bases (geopotential
  52, 61, 79 km'; geometric 90-700 km) as reproduced in the poliastro documentation,
  poliastro.earth.atmosphere.coesa62 (kinetic T, p in mbar, rho). Its geometric altitudes of the
  geopotential bases are not used (one is mistyped); z is computed from H.
- [H62] mean molecular weight of the 1962 standard at the segment bases, J. A. Huwaldt,
  StdAtmos1962 (public aerotools library).

Tolerances: 1e-4 relative below 86 km, 1e-3 above (the 1976 density is printed to 4 digits, the
1962 table deviates from the exact closed form by up to 6e-4 at 700 km); temperatures 1e-4.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lhvts.core import atmosphere as atm
from lhvts.core.atmosphere import (
    EXPONENTIAL, MODEL_CODES, NONE, US1962, US1976, atmosphere_state, properties,
    speed_of_sound_defined,
)
from lhvts.errors import InputError

R0 = 6356766.0          # the standards' radius for geopotential altitude (a definition)
HYP = settings(max_examples=150, derandomize=True, deadline=None)


def z_of_h(h_m):
    """Geometric altitude of a geopotential altitude: the definition H = r0 z / (r0 + z)."""
    return R0 * h_m / (R0 - h_m)


def state(model, z_m, rho0=1.225, scale_height=7200.0):
    return atmosphere_state(model, float(z_m), rho0, scale_height)


def rel(a, b):
    return abs(a / b - 1.0)


# --- oracle tables ----------------------------------------------------------------------------
# [T1] geometric rows below 86 km: z (m), T (K), p (Pa), rho (kg/m^3)
T1_BELOW_86 = [
    (0, 288.150, 101325.0, 1.2250), (1000, 281.651, 89876.0, 1.1117),
    (2000, 275.154, 79501.0, 1.0066), (5000, 255.676, 54048.0, 0.73643),
    (10000, 223.252, 26499.0, 0.41351), (11000, 216.774, 22699.0, 0.36480),
    (15000, 216.650, 12111.0, 0.19476), (20000, 216.650, 5529.3, 0.088910),
    (25000, 221.552, 2549.2, 0.040084), (30000, 226.509, 1197.0, 0.018410),
    (32000, 228.490, 889.06, 0.013555), (36000, 239.282, 498.52, 0.0072579),
    (40000, 250.350, 287.14, 0.0039957), (45000, 264.164, 149.10, 0.0019663),
    (47400, 270.650, 110.22, 0.0014187), (50000, 270.650, 79.779, 0.0010269),
    (55000, 260.771, 42.525, 5.6810e-4), (60000, 247.021, 21.958, 3.0968e-4),
    (65000, 233.292, 10.929, 1.6321e-4), (70000, 219.585, 5.2209, 8.2829e-5),
    (75000, 208.399, 2.3881, 3.9921e-5), (80000, 198.639, 1.0524, 1.8458e-5),
    (85000, 188.893, 0.44568, 8.2196e-6),
    # [T1j] -5 km and [T1p] 0.5 km
    (-5000, 320.676, 1.7776e5, 1.9311), (500, 284.90, 95461.0, 1.1673),
]
# [T1h] 80.5-85.5 km: z, T, rho, p
T1H_80_86 = [
    (80500, 197.663, 1.7054e-5, 9.6761e-1), (81000, 196.688, 1.5750e-5, 8.8923e-1),
    (81500, 195.713, 1.4540e-5, 8.1687e-1), (82000, 194.739, 1.3418e-5, 7.5009e-1),
    (82500, 193.764, 1.2378e-5, 6.8848e-1), (83000, 192.790, 1.1414e-5, 6.3167e-1),
    (83500, 191.815, 1.0521e-5, 5.7930e-1), (84000, 190.841, 9.6940e-6, 5.3105e-1),
    (84500, 189.867, 8.9282e-6, 4.8660e-1), (85500, 187.920, 7.5641e-6, 4.0802e-1),
]
# [T1g] geopotential rows: H (m'), T, p, rho
T1G_GEOPOTENTIAL = [
    (200.0, 286.850, 98945.0, 1.2017), (1450.0, 278.725, 85076.0, 1.0633),
    (5250.0, 254.025, 52239.0, 0.71641), (6500.0, 245.900, 44034.0, 0.62384),
    (9800.0, 224.450, 27255.0, 0.42304), (17900.0, 216.650, 7624.1, 0.12259),
    (24800.0, 221.450, 2589.6, 0.040739), (27100.0, 223.750, 1819.4, 0.028328),
    (37200.0, 243.210, 408.7, 0.0058542), (40000.0, 251.050, 277.52, 0.0038510),
    (49400.0, 270.650, 81.919, 0.0010544), (61500.0, 241.250, 16.456, 0.00023764),
    (79500.0, 197.650, 0.96649, 0.000017035), (84000.0, 188.650, 0.43598, 0.0000080510),
]
# [T1g] Table 4 layer bases H (m') with Table I T, p, rho there (the last is z = 86 km)
T1G_BASES = [
    (0.0, 288.15, 101325.0, 1.225), (11000.0, 216.65, 22632.0, 0.36392),
    (20000.0, 216.65, 5474.8, 0.088035), (32000.0, 228.65, 868.01, 0.013225),
    (47000.0, 270.65, 110.90, 0.0014275), (51000.0, 270.65, 66.938, 0.00086160),
    # rho at 71 km': the ussa1976 tests have 6.4261e-5 (a typo, they test rho at 1e-3 only);
    # the layer-base table of the poliastro coesa76 documentation prints 6.4211e-5
    (71000.0, 214.65, 3.9564, 6.4211e-5),
]
# Table III speed of sound: [T1p] and [T1j], z (m), a (m/s)
T3_SOUND = [
    (500, 338.37), (10000, 299.53), (24000, 297.72), (41000, 318.94), (50000, 329.80),
    (67000, 302.57), (85000, 275.52), (-5000, 358.99), (0, 340.29), (5000, 320.55),
    (15000, 295.07), (25000, 298.39), (40000, 317.19), (60000, 315.07), (75000, 289.40),
    (86000, 274.10),
]

# 1976 above 86 km: z (km), kinetic T, p (Pa), rho; None where the source has no value
T1_ABOVE_86 = [
    # [T1h] 0.5-km rows (nodes at integer km, the half-km rows fall between nodes)
    (86.0, 186.87, 3.7338e-1, 6.958e-6), (86.5, 186.87, 3.4163e-1, 6.3660e-6),
    (87.0, 186.87, 3.1259e-1, 5.8240e-6), (87.5, 186.87, 2.8602e-1, 5.3280e-6),
    (88.0, 186.87, 2.6173e-1, 4.8750e-6), (88.5, 186.87, 2.3951e-1, 4.4600e-6),
    (89.0, 186.87, 2.1919e-1, 4.0810e-6), (89.5, 186.87, 2.0060e-1, 3.7340e-6),
    (90.0, 186.87, 1.8359e-1, 3.4160e-6), (90.5, 186.87, 1.6804e-1, 3.1260e-6),
    (91.0, 186.87, 1.5381e-1, 2.8600e-6), (91.5, 186.89, 1.4078e-1, 2.6160e-6),
    (92.0, 186.96, 1.2887e-1, 2.3930e-6), (92.5, 187.08, 1.1798e-1, 2.1880e-6),
    (93.0, 187.25, 1.0801e-1, 2.0000e-6), (93.5, 187.47, 9.8896e-2, 1.8280e-6),
    (94.0, 187.74, 9.0560e-2, 1.6700e-6), (94.5, 188.05, 8.2937e-2, 1.5260e-6),
    (95.0, 188.42, 7.5966e-2, 1.3930e-6), (95.5, 188.84, 6.9592e-2, 1.2730e-6),
    (96.0, 189.31, 6.3765e-2, 1.1620e-6), (96.5, 189.83, 5.8439e-2, 1.0610e-6),
    (97.0, 190.40, 5.3571e-2, 9.6850e-7), (97.5, 191.04, 4.9122e-2, 8.8420e-7),
    (98.0, 191.72, 4.5057e-2, 8.0710e-7), (98.5, 192.47, 4.1342e-2, 7.3670e-7),
    (99.0, 193.28, 3.7948e-2, 6.7250e-7), (99.5, 194.15, 3.4846e-2, 6.1390e-7),
    (100.0, 195.08, 3.2011e-2, 5.6040e-7),
    # [T1j]
    (115.0, 300.00, 4.0096e-3, 4.289e-8), (200.0, 854.56, 8.4736e-5, 2.541e-10),
    (750.0, 999.99, 2.2599e-8, 1.788e-14), (985.0, 1000.00, 7.9185e-9, 3.797e-15),
    (1000.0, 1000.00, 7.5138e-9, 3.561e-15),
    # [T1p]
    (230.0, 915.78, 3.9276e-5, 1.029e-10),
    # [T1g] temperatures, [T1] density nodes
    (110.0, 240.00, None, 9.708e-8), (120.0, 360.0, None, 2.222e-8),
    (130.0, 469.27, None, 8.152e-9), (500.0, 999.24, None, 5.215e-13),
    (150.0, None, None, 2.076e-9), (300.0, None, None, 1.916e-11),
    (400.0, None, None, 2.803e-12), (700.0, None, None, 3.070e-14),
]
# [PDAS] z (km), p/p0, rho/rho0 (altitudes that are not in the lists above)
PDAS = [
    (107.0, 1.0611e-7, 1.341e-7), (114.0, 4.3892e-8, 4.061e-8), (121.0, 2.3095e-8, 1.614e-8),
    (128.0, 1.3997e-8, 7.932e-9), (135.0, 9.2345e-9, 4.461e-9), (142.0, 6.4440e-9, 2.741e-9),
    (150.0, 4.4828e-9, 1.694e-9), (160.0, 2.9997e-9, 1.007e-9), (170.0, 2.0933e-9, 6.380e-10),
    (180.0, 1.5072e-9, 4.240e-10), (190.0, 1.1118e-9, 2.923e-10), (220.0, 4.9494e-10, 1.116e-10),
    (260.0, 1.9634e-10, 3.871e-11), (300.0, 8.6557e-11, 1.564e-11), (400.0, 1.4328e-11, 2.288e-12),
    (500.0, 2.9840e-12, 4.257e-13), (600.0, 8.1056e-13, 9.279e-14), (700.0, 3.1491e-13, 2.506e-14),
    (800.0, 1.6813e-13, 9.272e-15), (900.0, 1.0731e-13, 4.701e-15),
]
# [C] z (km), rho (100 km omitted: Curtis has 5.606e-7 where Table I prints 5.604e-7)
CURTIS = [
    (25, 4.008e-2), (30, 1.841e-2), (40, 3.996e-3), (50, 1.027e-3), (60, 3.097e-4),
    (70, 8.283e-5), (80, 1.846e-5), (90, 3.416e-6), (110, 9.708e-8), (120, 2.222e-8),
    (130, 8.152e-9), (140, 3.831e-9), (150, 2.076e-9), (180, 5.194e-10), (200, 2.541e-10),
    (250, 6.073e-11), (300, 1.916e-11), (350, 7.014e-12), (400, 2.803e-12), (450, 1.184e-12),
    (500, 5.215e-13), (600, 1.137e-13), (700, 3.070e-14), (800, 1.136e-14), (900, 5.759e-15),
    (1000, 3.561e-15),
]
# [S62] bases: H (m') or None, z (km) or None, kinetic T (K), p (mbar), rho
S62 = [
    (52000.0, None, 270.650, 5.90005e-1, 7.5943e-4), (61000.0, None, 252.650, 1.82099e-1, 2.5109e-4),
    (79000.0, None, 180.650, 1.0377e-2, 2.001e-5),
    (None, 90, 180.650, 1.6438e-3, 3.170e-6), (None, 100, 210.020, 3.0075e-4, 4.974e-7),
    (None, 110, 257.000, 7.3544e-5, 9.829e-8), (None, 120, 349.490, 2.5217e-5, 2.436e-8),
    (None, 150, 892.790, 5.0617e-6, 1.836e-9), (None, 160, 1022.23, 3.6943e-6, 1.159e-9),
    (None, 170, 1105.51, 2.7926e-6, 8.036e-10), (None, 190, 1205.50, 1.6852e-6, 4.347e-10),
    (None, 230, 1321.70, 6.9604e-7, 1.564e-10), (None, 300, 1432.11, 1.8838e-7, 3.585e-11),
    (None, 400, 1487.38, 4.0304e-8, 6.498e-12), (None, 500, 1499.22, 1.0957e-8, 1.577e-12),
    (None, 600, 1506.13, 3.4502e-9, 4.640e-13), (None, 700, 1507.61, 1.1918e-9, 1.537e-13),
]
# [H62] z (km), M (kg/kmol)
H62_M = [(100, 28.88), (110, 28.56), (120, 28.07), (150, 26.92), (160, 26.66), (170, 26.40),
         (190, 25.85), (230, 24.70), (300, 22.66), (400, 19.94), (500, 17.94), (600, 16.84),
         (700, 16.17)]

Z_H51 = z_of_h(51000.0)      # top of the part the 1962 and 1976 standards share


def t_tol(z_m):
    """Temperature tolerance: 1e-4, but 4e-4 between 80 and 86 km where Table I prints TM and
    lhvts gives the kinetic T = TM M/M0 (see test_us1976_temperature_80_to_86_km)."""
    return 4e-4 if 80000.0 < z_m < 86000.0 else 1e-4


# --- 1976 below 86 km ----------------------------------------------------------------------------
@pytest.mark.parametrize("z, t, p, rho", T1_BELOW_86)
def test_us1976_table_I_geometric_rows(z, t, p, rho):
    """Oracle: [T1] Table I geometric rows 0-85 km, [T1j] -5 km, [T1p] 0.5 km. Below 51 km' the
    1962 standard is identical to the 1976 one, so the same rows check us1962 too."""
    models = (US1976, US1962) if z < Z_H51 else (US1976,)
    for model in models:
        T, P, RHO, _ = state(model, z)
        assert rel(T, t) < t_tol(z)
        assert rel(P, p) < 1e-4
        assert rel(RHO, rho) < 1e-4


@pytest.mark.parametrize("z, t, rho, p", T1H_80_86)
def test_us1976_table_I_rows_80_to_86_km(z, t, rho, p):
    """Oracle: [T1h] Table I rows at 0.5 km steps between 80 and 86 km."""
    T, P, RHO, _ = state(US1976, z)
    assert rel(P, p) < 1e-4
    assert rel(RHO, rho) < 1e-4
    assert rel(T, t) < t_tol(z)


@pytest.mark.parametrize("h, t, p, rho", T1G_GEOPOTENTIAL)
def test_us1976_table_I_geopotential_rows(h, t, p, rho):
    """Oracle: [T1g] Table I rows by geopotential altitude (z from the definition of H)."""
    z = z_of_h(h)
    T, P, RHO, _ = state(US1976, z)
    assert rel(T, t) < t_tol(z)
    assert rel(P, p) < 1e-4
    assert rel(RHO, rho) < 1e-4


@pytest.mark.parametrize("h, t, p, rho", T1G_BASES)
def test_us1976_layer_bases(h, t, p, rho):
    """Oracle: [T1g] Table 4 base pressures and Table I values at the geopotential layer bases."""
    T, P, RHO, _ = state(US1976, z_of_h(h))
    assert rel(T, t) < 1e-4
    assert rel(P, p) < 1e-4
    assert rel(RHO, rho) < 1e-4


@pytest.mark.parametrize("z, a", T3_SOUND)
def test_us1976_speed_of_sound_table_III(z, a):
    """Oracle: Table III speed of sound, [T1p] and [T1j]."""
    assert rel(state(US1976, z)[3], a) < 1e-4
    assert speed_of_sound_defined(US1976, float(z))


def test_us1976_temperature_80_to_86_km():
    """Oracle: [T1h] Table I prints T = TM up to 85.5 km and the kinetic 186.87 K at 86 km; lhvts
    follows the report's M/M0 smoothing (docs/model.md, atmospheres), so its T lies below the printed value
    by at most TM (1 - 0.999579) < 0.08 K there, and matches at 80 and 86 km."""
    for z, t, _, _ in T1H_80_86:
        T = state(US1976, z)[0]
        assert 0.0 <= t - T < 0.08
    assert rel(state(US1976, 80000.0)[0], 198.639) < 1e-5
    assert rel(state(US1976, 86000.0)[0], 186.87) < 1e-4


# --- 1976 above 86 km -------------------------------------------------------------------------
@pytest.mark.parametrize("z_km, t, p, rho", T1_ABOVE_86)
def test_us1976_table_I_above_86_km(z_km, t, p, rho):
    """Oracle: Table I rows 86-1000 km from [T1h], [T1j], [T1p], [T1g] and [T1]. Kinetic T from
    the defining equations (1e-4); p and rho interpolated between Table I nodes (1e-3)."""
    T, P, RHO, a = state(US1976, z_km * 1000.0)
    if t is not None:
        assert rel(T, t) < 1e-4
    if p is not None:
        assert rel(P, p) < 1e-3
    if rho is not None:
        assert rel(RHO, rho) < 1e-3


@pytest.mark.parametrize("z_km, delta, sigma", PDAS)
def test_us1976_against_pdas_ratios(z_km, delta, sigma):
    """Oracle: [PDAS] pressure and density ratios of the 1976 standard (several fall between the
    nodes lhvts interpolates: 107, 121, 135 km for density, 121, 128, 142 km for pressure)."""
    _, P, RHO, _ = state(US1976, z_km * 1000.0)
    assert rel(P, delta * 101325.0) < 1e-3
    assert rel(RHO, sigma * 1.225) < 1e-3


@pytest.mark.parametrize("z_km, rho", CURTIS)
def test_us1976_against_curtis_densities(z_km, rho):
    """Oracle: [C] USSA76 densities 25-1000 km (4 digits; 1e-3 below 86 km too, the print)."""
    assert rel(state(US1976, z_km * 1000.0)[2], rho) < 1e-3


def test_us1976_speed_of_sound_not_defined_above_86_km_but_extended():
    """Oracle: the standard (Table III stops at 86 km). Above it a positive extension
    sqrt(gamma R* T / M0) with the kinetic T is returned so that a Mach number can be formed."""
    for z in (86001.0, 100e3, 500e3, 1e6):
        T, _, _, a = state(US1976, z)
        assert not speed_of_sound_defined(US1976, z)
        assert a == pytest.approx(math.sqrt(1.4 * 8314.32 / 28.9644 * T), rel=1e-12)


# --- 1962 ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("h, z_km, t_kinetic, p_mbar, rho", S62)
def test_us1962_layer_and_segment_bases(h, z_km, t_kinetic, p_mbar, rho):
    """Oracle: [S62] the 1962 tables at the layer bases (52, 61, 79 km') and at the segment bases
    90-700 km (every value above 90 km comes from lhvts' closed-form integration from 90 km).
    1e-4 below 90 km; 1e-3 above, where the printed table departs from the exact closed form by
    up to 6e-4 (700 km)."""
    z = z_of_h(h) if h is not None else z_km * 1000.0
    T, P, RHO, _ = state(US1962, z)
    tol = 1e-4 if z < 89999.0 else 1e-3
    assert rel(P, p_mbar * 100.0) < tol
    assert rel(RHO, rho) < tol
    kinetic = atm.us1962_kinetic_temperature_K(z)
    assert rel(float(kinetic), t_kinetic) < 1e-4
    if z <= 90000.0:
        assert rel(T, t_kinetic) < 1e-4


def test_us1962_molecular_scale_temperature_above_90_km():
    """Oracle: the 1962 definition (docs/model.md, atmospheres): TM 180.65 K at 90 km, linear in z with the
    tabulated gradients, 2700.65 K at 700 km; the temperature returned above 90 km is TM."""
    assert state(US1962, 90000.0)[0] == pytest.approx(180.65, abs=1e-9)
    assert state(US1962, 95000.0)[0] == pytest.approx(180.65 + 3.0 * 5.0, abs=1e-9)
    assert state(US1962, 135000.0)[0] == pytest.approx(360.65 + 20.0 * 15.0, abs=1e-9)
    assert state(US1962, 700000.0)[0] == pytest.approx(2700.65, abs=1e-9)
    assert atm.temperature_kind(US1962, 90000.0) == "kinetic"
    assert atm.temperature_kind(US1962, 90001.0) == "molecular-scale"


@pytest.mark.parametrize("z_km, m", H62_M)
def test_us1962_molecular_weight_against_huwaldt(z_km, m):
    """Oracle: [H62] M at the segment bases; lhvts' kinetic T / TM = M / M0 within 2e-3 (the 4-digit
    M of [H62] differs from the printed kinetic temperatures of [S62] by 1.9e-3 at 170 km)."""
    z = z_km * 1000.0
    ratio = float(atm.us1962_kinetic_temperature_K(z)) / state(US1962, z)[0]
    assert rel(ratio * 28.9644, m) < 2e-3


def test_us1962_and_us1976_agree_below_51_km_and_differ_above():
    """Oracle: both standards (docs/model.md, atmospheres: identical up to H = 51 km'); above, [T1] 1976 rows
    at 60 and 80 km and [S62] at 61 km' show different temperatures (1962: TM linear from
    270.65 K at 52 km' to 252.65 K at 61 km' and to 180.65 K at 79 km')."""
    for z in np.linspace(-5000.0, Z_H51 - 1.0, 301):
        a, b = state(US1962, z), state(US1976, z)
        for x, y in zip(a, b):
            assert x == pytest.approx(y, rel=1e-12)
    assert rel(state(US1976, 60000.0)[0], 247.021) < 1e-4
    assert rel(state(US1976, 80000.0)[0], 198.639) < 1e-4
    t62_60 = state(US1962, 60000.0)[0]
    t62_80 = state(US1962, 80000.0)[0]
    assert 252.65 < t62_60 < 270.65 and t62_60 - 247.021 > 5.0
    assert t62_80 == pytest.approx(180.65, abs=1e-9) and 198.639 - t62_80 > 15.0
    assert state(US1962, 60000.0)[1] != pytest.approx(21.958, rel=1e-2)


# --- continuity -----------------------------------------------------------------------------------
def _boundaries(model):
    if model == US1976:
        hs = [11e3, 20e3, 32e3, 47e3, 51e3, 71e3]
        zs = [80e3, 80.5e3, 85.5e3, 86e3, 91e3, 100e3, 110e3, 120e3]
        zs += list(atm._Z76_P_M[1:-1]) + list(atm._Z76_RHO_M[1:-1])
    else:
        hs = [11e3, 20e3, 32e3, 47e3, 52e3, 61e3, 79e3]
        zs = list(atm._Z62_UP_BASE_M[:-1])
    return [z_of_h(h) for h in hs] + [float(z) for z in zs]


@pytest.mark.parametrize("model", [US1962, US1976])
def test_continuity_at_every_boundary(model):
    """Oracle: the standards are continuous in p and rho at every layer boundary (and the lhvts
    1976 interpolation at every table node): relative jump < 1e-6 between z -/+ 1 micrometre.
    T too (it has kinks, no jumps): at 86 km the defining 186.8673 K meets TM M/M0 with M/M0
    printed to 6 digits (6e-7); at 110 km the ellipse meets 240 K because lhvts takes its a from
    that condition (the printed a, rounded to 6 digits, would leave a 1.1e-6 step)."""
    for z in _boundaries(model):
        below, above = state(model, z - 1e-6), state(model, z + 1e-6)
        for i in range(3):
            assert rel(above[i], below[i]) < 1e-6, (model, z, i, below[i], above[i])


# --- properties for any altitude (hypothesis) -------------------------------------------------
TOPS = {US1962: 700000.0, US1976: 1000000.0, EXPONENTIAL: 2000000.0}


@HYP
@given(model=st.sampled_from([US1962, US1976, EXPONENTIAL]),
       z1=st.floats(-5000.0, 2_000_000.0), dz=st.floats(1.0, 2_000_000.0))
def test_pressure_and_density_strictly_decrease_with_altitude(model, z1, dz):
    """Oracle: hydrostatics (dp/dz = -rho g < 0) and every standard's tables: p and rho strictly
    decrease with altitude within the model's range (pairs at least 1 m apart)."""
    z2 = z1 + dz
    if z2 > TOPS[model]:
        z2 = TOPS[model]
        if z2 - z1 < 1.0:
            return
    a, b = state(model, z1), state(model, z2)
    assert b[1] < a[1]
    assert b[2] < a[2]


@HYP
@given(model=st.sampled_from([NONE, US1962, US1976, EXPONENTIAL]),
       z=st.one_of(st.floats(-5000.0, 2_000_000.0), st.floats(-1e7, 1e7)))
def test_never_negative_nan_or_infinite(model, z):
    """Oracle: physics (p, rho >= 0) and the contract: finite, never negative, for any finite
    altitude (below -5 km the values at -5 km); 0 above the model top."""
    T, P, RHO, A = state(model, z)
    for x in (T, P, RHO, A):
        assert math.isfinite(x) and x >= 0.0
    if model in (US1962, US1976) and z <= TOPS[model]:
        assert P > 0.0 and RHO > 0.0 and A > 0.0
    if model in (US1962, US1976) and z > TOPS[model]:
        assert P == 0.0 and RHO == 0.0 and A == 0.0
        assert T == state(model, TOPS[model])[0]


@HYP
@given(rho0=st.floats(0.01, 100.0), hs=st.floats(100.0, 50000.0), z=st.floats(-5000.0, 2e5))
def test_exponential_closed_form(rho0, hs, z):
    """Oracle: the closed form rho = rho0 exp(-z/H), T0 = g0 H / R, p = rho R T0,
    a = sqrt(gamma R T0), R = R*/M0 (docs/model.md)."""
    r = 8314.32 / 28.9644
    t0 = 9.80665 * hs / r
    rho = rho0 * math.exp(-z / hs)
    T, P, RHO, A = state(EXPONENTIAL, z, rho0, hs)
    assert T == pytest.approx(t0, rel=1e-12)
    assert RHO == pytest.approx(rho, rel=1e-12)
    assert P == pytest.approx(rho * r * t0, rel=1e-12)
    assert A == pytest.approx(math.sqrt(1.4 * r * t0), rel=1e-12)


def test_above_the_top_and_vacuum():
    """Oracle: the contract (docs/model.md): above 700 km (1962) / 1000 km (1976) density and
    pressure are 0, temperature stays at the top value; "none" is vacuum."""
    for model, top in ((US1962, 700e3), (US1976, 1000e3)):
        at_top = state(model, top)
        assert at_top[1] > 0.0 and at_top[2] > 0.0
        for z in (top + 1e-3, top + 1.0, 5e6):
            T, P, RHO, A = state(model, z)
            assert (P, RHO, A) == (0.0, 0.0, 0.0)
            assert T == at_top[0]
    assert state(NONE, 0.0) == (0.0, 0.0, 0.0, 0.0)
    assert state(NONE, 50e3) == (0.0, 0.0, 0.0, 0.0)
    assert not speed_of_sound_defined(NONE, 0.0)


def test_speed_of_sound_defined_limits():
    """Oracle: the standards give the speed of sound up to 90 km (1962) and 86 km (1976)."""
    assert speed_of_sound_defined(US1962, 90000.0)
    assert not speed_of_sound_defined(US1962, 90000.5)
    assert speed_of_sound_defined(US1976, 86000.0)
    assert not speed_of_sound_defined(US1976, 86000.5)
    assert speed_of_sound_defined(EXPONENTIAL, 3e6)
    assert not speed_of_sound_defined(US1976, -6000.0)


# --- the vectorised layer ----------------------------------------------------------------------
def test_properties_arrays_and_nan_where_not_defined():
    """Oracle: [T1] sea level and 86 km, [S62] 700 km; the contract for undefined values (NaN)."""
    d = properties("us1976", [0.0, 86000.0, 90000.0, 2e6, -6000.0])
    assert set(d) >= {"altitude_m", "temperature_K", "pressure_Pa", "density_kgpm3",
                      "speed_of_sound_mps"}
    assert d["altitude_m"].tolist() == [0.0, 86000.0, 90000.0, 2e6, -6000.0]
    assert rel(d["pressure_Pa"][0], 101325.0) < 1e-9
    assert rel(d["speed_of_sound_mps"][1], 274.10) < 1e-4
    assert math.isnan(d["speed_of_sound_mps"][2])
    assert math.isnan(d["temperature_K"][3]) and d["pressure_Pa"][3] == 0.0
    assert d["density_kgpm3"][3] == 0.0
    assert all(math.isnan(d[k][4]) for k in ("temperature_K", "pressure_Pa", "density_kgpm3"))
    d62 = properties("US1962", np.array([[700000.0]]))
    assert d62["temperature_K"].shape == (1, 1)
    assert d62["temperature_kind"][0, 0] == "molecular-scale"
    assert rel(d62["kinetic_temperature_K"][0, 0], 1507.61) < 1e-4
    assert rel(d62["density_kgpm3"][0, 0], 1.537e-13) < 1e-3
    assert math.isnan(d62["speed_of_sound_mps"][0, 0])
    vac = properties("none", [0.0])
    assert vac["density_kgpm3"][0] == 0.0 and math.isnan(vac["speed_of_sound_mps"][0])
    exp = properties("exponential", [7200.0], rho0_kgpm3=2.0, scale_height_m=7200.0)
    assert exp["density_kgpm3"][0] == pytest.approx(2.0 / math.e, rel=1e-12)


def test_unknown_model_name_is_an_input_error_with_a_suggestion():
    """Oracle: the contract (docs/mission-reference.md: bad input names the key and what is wrong)."""
    with pytest.raises(InputError) as err:
        properties("us1977", [0.0])
    assert "did you mean 'us1976'" in str(err.value)
    with pytest.raises(InputError):
        properties("standard", [0.0])
    with pytest.raises(InputError) as err:
        properties("exponential", [0.0], scale_height_m=-1.0)
    assert "scale_height_m" in str(err.value)
    assert MODEL_CODES == {"none": 0, "us1962": 1, "us1976": 2, "exponential": 3}
    assert atm.model_code(" US1976 ") == US1976
