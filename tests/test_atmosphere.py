"""Tests of launchopt.atmosphere against published ISA tables and the seed paper.

Reference table: ICAO Doc 7488/3, Manual of the ICAO Standard Atmosphere (1993),
table by geopotential altitude H, identical below 20 km to the U.S. Standard
Atmosphere 1976, Table 4 (geopotential altitude). The tables print 5-6
significant figures, so table rows are asserted to 1e-4 relative.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from launchopt.atmosphere import (
    air_density,
    density_altitude,
    isa_density,
    isa_pressure,
    isa_temperature,
    pressure_altitude,
)

FOOT = 0.3048  # international foot [m]
TABLE_RTOL = 1e-4  # the tables print 5-6 significant figures

# (geopotential height [m], temperature [K], pressure [Pa], density [kg/m^3])
# ICAO Doc 7488/3 / US Standard Atmosphere 1976 (geopotential table).
ISA_TABLE = [
    (0.0, 288.150, 101325.0, 1.22500),
    (1000.0, 281.650, 89874.6, 1.11164),
    (2000.0, 275.150, 79495.2, 1.00649),
    (5000.0, 255.650, 54019.9, 0.736116),
    (11000.0, 216.650, 22632.1, 0.363918),
    (15000.0, 216.650, 12044.6, 0.193674),
    (20000.0, 216.650, 5474.89, 0.0880349),
]

# Heights across the modelled range, with points close to both sides of the tropopause.
HEIGHTS = np.concatenate([np.linspace(0.0, 20000.0, 41), [10999.0, 10999.999, 11000.0, 11000.001, 11001.0]])


@pytest.mark.parametrize(("height", "temperature", "pressure", "density"), ISA_TABLE)
def test_isa_temperature_matches_icao_table(height, temperature, pressure, density):
    assert isa_temperature(height) == pytest.approx(temperature, rel=TABLE_RTOL)


@pytest.mark.parametrize(("height", "temperature", "pressure", "density"), ISA_TABLE)
def test_isa_pressure_matches_icao_table(height, temperature, pressure, density):
    assert isa_pressure(height) == pytest.approx(pressure, rel=TABLE_RTOL)


@pytest.mark.parametrize(("height", "temperature", "pressure", "density"), ISA_TABLE)
def test_isa_density_matches_icao_table(height, temperature, pressure, density):
    assert isa_density(height) == pytest.approx(density, rel=TABLE_RTOL)


@pytest.mark.parametrize(("height", "temperature", "pressure", "density"), ISA_TABLE)
def test_air_density_of_table_row_matches_table_density(height, temperature, pressure, density):
    # The ideal-gas law applied to a table row must give that row's density.
    assert air_density(pressure, temperature) == pytest.approx(density, rel=TABLE_RTOL)


def test_standard_pressure_at_540_m_is_950_hpa():
    # Paper, case U: "Standard pressure at 540 m (1,773 ft) is 950 hPa"; printed to the hPa.
    assert isa_pressure(540.0) / 100.0 == pytest.approx(950.0, abs=0.5)


def test_pressure_altitude_of_950_hpa_is_1773_ft():
    # Paper prints "540 m (1,773 ft)"; 1,773 ft is the pressure altitude of exactly 950 hPa
    # (540 m itself is 1,771.7 ft). Printed to the foot.
    assert pressure_altitude(95000.0) / FOOT == pytest.approx(1773.0, abs=0.5)


def test_density_altitude_at_540_m_pressure_altitude_and_20_degc_is_842_m():
    # Paper: "DA (dry air) at 540 m PA and ambient 20 degC is 842 m"; printed to the metre.
    density = air_density(isa_pressure(540.0), 293.15)
    assert density_altitude(density) == pytest.approx(842.0, abs=1.0)


def test_density_altitude_at_950_hpa_and_20_degc_is_2764_ft():
    # Paper prints "842 m (2,764 ft)"; with exactly 950 hPa the density altitude is
    # 2,764 ft to the foot (the paper's feet figure).
    density = air_density(95000.0, 293.15)
    assert density_altitude(density) / FOOT == pytest.approx(2764.0, abs=0.5)


def test_temperature_is_continuous_and_constant_above_tropopause():
    # ISA: 216.65 K from 11 km to 20 km geopotential.
    assert isa_temperature(10999.999) == pytest.approx(216.65, abs=1e-4)
    np.testing.assert_allclose(isa_temperature(np.array([11000.0, 15000.0, 20000.0])), 216.65, rtol=1e-12)


@pytest.mark.parametrize("function", [isa_pressure, isa_density])
def test_pressure_and_density_are_continuous_at_tropopause(function):
    below, above = function(11000.0 - 1e-6), function(11000.0 + 1e-6)
    assert below == pytest.approx(above, rel=1e-9)


def test_pressure_altitude_inverts_isa_pressure():
    np.testing.assert_allclose(pressure_altitude(isa_pressure(HEIGHTS)), HEIGHTS, rtol=0.0, atol=1e-6)


def test_density_altitude_inverts_isa_density():
    np.testing.assert_allclose(density_altitude(isa_density(HEIGHTS)), HEIGHTS, rtol=0.0, atol=1e-6)


def test_pressure_altitude_of_table_pressures_is_table_height():
    # The inverse on the published pressures: 1e-4 relative in p is about 1 m in height.
    heights = np.array([row[0] for row in ISA_TABLE])
    pressures = np.array([row[2] for row in ISA_TABLE])
    np.testing.assert_allclose(pressure_altitude(pressures), heights, rtol=0.0, atol=1.0)


def _symbolic_vs_numeric(function, inputs, symbol_type):
    x = symbol_type.sym("x")
    compiled = ca.Function("f", [x], [function(x)])
    symbolic = np.array([float(compiled(value)) for value in inputs])
    numeric = np.array([function(float(value)) for value in inputs])
    return symbolic, numeric


@pytest.mark.parametrize("symbol_type", [ca.SX, ca.MX], ids=["SX", "MX"])
@pytest.mark.parametrize("function", [isa_temperature, isa_pressure, isa_density], ids=lambda f: f.__name__)
def test_symbolic_height_functions_match_numeric(function, symbol_type):
    symbolic, numeric = _symbolic_vs_numeric(function, HEIGHTS, symbol_type)
    np.testing.assert_allclose(symbolic, numeric, rtol=1e-12, atol=0.0)


@pytest.mark.parametrize("symbol_type", [ca.SX, ca.MX], ids=["SX", "MX"])
@pytest.mark.parametrize(
    ("function", "forward"),
    [(pressure_altitude, isa_pressure), (density_altitude, isa_density)],
    ids=["pressure_altitude", "density_altitude"],
)
def test_symbolic_inverse_functions_match_numeric(function, forward, symbol_type):
    # Inputs are the ISA pressures/densities of the height grid (both sides of 11 km);
    # atol covers the altitude 0 m, where a relative test is meaningless.
    symbolic, numeric = _symbolic_vs_numeric(function, forward(HEIGHTS), symbol_type)
    np.testing.assert_allclose(symbolic, numeric, rtol=1e-12, atol=1e-9)


def test_symbolic_air_density_matches_numeric():
    p, t = ca.SX.sym("p"), ca.SX.sym("t")
    compiled = ca.Function("rho", [p, t], [air_density(p, t)])
    assert float(compiled(95000.0, 293.15)) == pytest.approx(air_density(95000.0, 293.15), rel=1e-12)


@pytest.mark.parametrize(
    ("function", "inputs"),
    [
        (isa_temperature, np.array([[0.0, 5000.0, 9000.0], [11000.0, 15000.0, 20000.0]])),
        (isa_pressure, np.array([[0.0, 5000.0, 9000.0], [11000.0, 15000.0, 20000.0]])),
        (isa_density, np.array([[0.0, 5000.0, 9000.0], [11000.0, 15000.0, 20000.0]])),
        (pressure_altitude, np.array([[101325.0, 54019.9, 30000.0], [22632.1, 12044.6, 5474.89]])),
        (density_altitude, np.array([[1.225, 0.736116, 0.5], [0.363918, 0.193674, 0.0880349]])),
    ],
    ids=lambda f: getattr(f, "__name__", ""),
)
def test_array_input_returns_array_of_same_shape(function, inputs):
    result = function(inputs)
    assert isinstance(result, np.ndarray)
    assert result.shape == inputs.shape
    elementwise = np.array([function(float(v)) for v in inputs.ravel()]).reshape(inputs.shape)
    np.testing.assert_array_equal(result, elementwise)


@pytest.mark.parametrize("function", [isa_temperature, isa_pressure, isa_density])
def test_one_element_and_empty_arrays_keep_their_shape(function):
    assert function(np.array([1000.0])).shape == (1,)
    assert function(np.zeros((0,))).shape == (0,)


@pytest.mark.parametrize("function", [isa_temperature, isa_pressure, isa_density])
def test_scalar_input_returns_float(function):
    assert isinstance(function(1000.0), float)
    assert isinstance(function(np.float64(1000.0)), float)
