"""Calibration lookup tables (awd_ecu/control/calibration.py): interpolation and clamping
against hand-computed values, bad tables refused naming the file, table and part, and every
lookup finite and within the table's values for any input."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from awd_ecu.control.calibration import CalibrationError, Map1D, Map2D, load_calibration
from awd_ecu.control.hang_on import RANGES, HangOnCalibration
from conftest import ROOT, calibration_data

CAL = ROOT / "config" / "ecu" / "haldex.yaml"


def test_a_1d_map_interpolates_linearly_and_holds_its_ends():
    m = Map1D((0.0, 10.0, 20.0), (1.0, 3.0, 2.0))
    assert m(5.0) == pytest.approx(2.0)
    assert m(15.0) == pytest.approx(2.5)
    assert m(10.0) == 3.0 and m(0.0) == 1.0 and m(20.0) == 2.0
    assert m(-5.0) == 1.0 and m(99.0) == 2.0  # clamped, never extrapolated


def test_a_2d_map_is_bilinear_in_its_cell_and_clamps_each_input():
    m = Map2D((0.0, 1.0), (0.0, 2.0), ((0.0, 2.0), (4.0, 10.0)))
    # at (0.5, 1.0): rows at x = 0 and 1 give 1.0 and 7.0 at y = 1; halfway: 4.0
    assert m(0.5, 1.0) == pytest.approx(4.0)
    assert m(0.25, 0.5) == pytest.approx((1 - 0.25) * 0.5 + 0.25 * (4.0 + 0.25 * 6.0))
    assert m(-1.0, 5.0) == 2.0 and m(3.0, -3.0) == 4.0


def _textbook(axis, x):
    """(i, t) by the module docstring's definition, nothing precomputed: x clamped to the
    axis, i its segment (the last one at the axis' end), t the fraction of the way."""
    x = min(max(x, axis[0]), axis[-1]) if not math.isnan(x) else x
    i = min(sum(1 for a in axis if a <= x) - 1, len(axis) - 2) if not math.isnan(x) else (
        len(axis) - 2)
    return i, (x - axis[i]) / (axis[i + 1] - axis[i])


# unique and sorted: strictly increasing (0.0 and -0.0 are not both drawn: they are equal)
_axes = st.lists(st.floats(-100, 100), min_size=2, max_size=6, unique=True).map(
    lambda v: tuple(sorted(v)))
_inputs = st.floats(-150, 150) | st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf])


@settings(max_examples=300, deadline=None)
@given(xs=_axes, ys=_axes, data=st.data())
def test_the_maps_precomputed_steps_give_the_textbook_value_to_the_bit(xs, ys, data):
    """The maps keep each segment's span and step (evaluated every frame): the values must
    be those of the plain formula, bit for bit, at the axis points, between and outside
    them, and for NaN and ±inf."""
    values = st.floats(-10, 10)
    m1 = Map1D(xs, tuple(data.draw(values) for _ in xs))
    m2 = Map2D(xs, ys, tuple(tuple(data.draw(values) for _ in ys) for _ in xs))
    for x in (*xs, data.draw(_inputs), data.draw(_inputs)):
        i, t = _textbook(xs, x)
        assert repr(m1.at(x)) == repr(m1(x)) == repr(m1.y[i] + t * (m1.y[i + 1] - m1.y[i]))
        y = data.draw(_inputs) if x in xs else ys[0]
        j, v = _textbook(ys, y)
        z = m2.z
        low = z[i][j] + v * (z[i][j + 1] - z[i][j])
        high = z[i + 1][j] + v * (z[i + 1][j + 1] - z[i + 1][j])
        assert repr(m2.at(x, y)) == repr(m2(x, y)) == repr(low + t * (high - low))


def _with(tmp_path, **changes):
    data = calibration_data(CAL)
    data.update(changes)
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(("table", "part", "expected"), [
    ({"x": [0.0, 30.0, 20.0], "y": [1.0, 0.5, 0.1]}, "speed_factor.x", "strictly increasing"),
    ({"x": [0.0, 30.0], "y": [1.0, 0.5, 0.1]}, "speed_factor.y", "a list of 2 numbers"),
    ({"x": [0.0, 30.0], "y": [1.0, float("nan")]}, "speed_factor.y", "a finite number"),
    # an integer too large for a float (found by the long fuzz profile: OverflowError)
    ({"x": [0.0, 30.0], "y": [1.0, 10**400]}, "speed_factor.y", "a finite number"),
    ({"x": [0.0, 30.0], "y": [1.0, 1.5]}, "speed_factor.y", r"in \[0, 1\]"),
    ({"x": [0.0], "y": [1.0]}, "speed_factor.x", "at least 2"),
    ({"x": [0.0, 30.0]}, "speed_factor", "the keys x, y"),
    (0.5, "speed_factor", "the keys x, y"),
])
def test_bad_1d_tables_are_refused_naming_the_part(tmp_path, table, part, expected):
    with pytest.raises(CalibrationError, match=f"field '{part}': expected .*{expected}"):
        load_calibration(HangOnCalibration, _with(tmp_path, speed_factor=table), RANGES)


def test_a_2d_table_of_the_wrong_shape_names_its_row(tmp_path):
    table = {"x": [0.0, 0.5], "y": [0.0, 4.0, 8.0], "z": [[1.0, 1.0, 1.0], [0.1, 0.5]]}
    with pytest.raises(CalibrationError, match=r"cal.yaml: field 'turn_factor.z\[1\]'"):
        load_calibration(HangOnCalibration, _with(tmp_path, turn_factor=table), RANGES)
    table["z"] = [[1.0, 1.0, 1.0]]
    with pytest.raises(CalibrationError, match="expected 2 rows"):
        load_calibration(HangOnCalibration, _with(tmp_path, turn_factor=table), RANGES)


finite = st.floats(allow_nan=False, allow_infinity=False, min_value=-1e6, max_value=1e6)


@settings(max_examples=300, deadline=None)
@given(finite, finite)
def test_every_lookup_is_finite_and_within_the_table(x, y):
    cal = load_calibration(HangOnCalibration, CAL, RANGES)
    for value, table in ((cal.turn_factor(x, y), [v for row in cal.turn_factor.z for v in row]),
                         (cal.speed_factor(x), list(cal.speed_factor.y))):
        assert math.isfinite(value)
        assert min(table) - 1e-12 <= value <= max(table) + 1e-12


def test_the_ecu_reads_every_layout_clutch_pack_as_the_plant_builds_it():
    """One kiss point and one capacity: for every clutch of every layout file, the ECU's pack
    (clutch_pack.py, its own reader) has the plant's torque per pascal (μ_k·D·N·r_eff·A) and
    threshold pressure, radii or diameters and de-rating included."""
    from awd_ecu.control.clutch_pack import read_clutch_pack  # noqa: PLC0415
    from awd_plant.physics.driveline.elements import Clutch  # noqa: PLC0415
    from awd_plant.runner.paths import find_layout, layout_names  # noqa: PLC0415

    seen = 0
    for name in layout_names():
        layout = find_layout(name)
        for element in layout.elements:
            if not isinstance(element, Clutch):
                continue
            pack = read_clutch_pack(Path(layout.file), element.name)
            kinetic, _ = element.friction.capacity_per_pascal()
            assert pack.torque_per_pascal == pytest.approx(kinetic, rel=1e-12), element.name
            assert pack.kiss_pressure == pytest.approx(element.friction.threshold_pressure,
                                                       rel=1e-12)
            seen += 1
    assert seen >= 10
