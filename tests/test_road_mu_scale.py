"""A road's continuous grip (``mu_scale`` on the road's default and on each segment): the
surface's μ(s) × the factor, the same peak slip, refused outside (0, 2] naming the file and
field, and what the car's wheels stand on."""

from __future__ import annotations

import copy

import pytest

from awd_plant.physics.tyre import load_surfaces, scaled_name, with_scaled
from awd_plant.physics.yaml_io import ConfigError, read_yaml
from awd_plant.runner.build import build_vehicle
from awd_plant.runner.config import load_scenario
from awd_plant.runner.paths import config_dir, named_file

SURFACES = load_surfaces(config_dir() / "surfaces.yaml")


@pytest.mark.parametrize("factor", [0.37, 1.6])
def test_a_scaled_surface_is_the_same_curve_times_the_factor(factor: float) -> None:
    snow = SURFACES["snow"]
    scaled = snow.scaled(factor)
    for s in (-0.8, -0.05, 0.01, 0.1, snow.slip_peak, 0.5, 1.0):
        assert scaled.law.mu(s) == pytest.approx(factor * snow.law.mu(s), rel=1e-12)
    assert scaled.slip_peak == snow.slip_peak
    assert scaled.mu_peak == pytest.approx(factor * snow.mu_peak, rel=1e-12)
    assert scaled.name == f"snow*{factor!r}"


def test_factors_that_differ_never_share_a_surface() -> None:
    close = (0.8, 0.8000000001)
    names = {scaled_name("ice", f) for f in close}
    assert len(names) == 2
    assert scaled_name("ice", 1.0) == "ice"
    made = with_scaled(SURFACES, names | {"ice"})
    assert [made[n].law.D for n in sorted(names)] == [SURFACES["ice"].law.D * f for f in close]


def _scenario(**road_changes: object) -> object:
    path = named_file("mu_transition", "scenario", "scenarios")
    doc = copy.deepcopy(read_yaml(path))
    for key, value in road_changes.items():
        if key == "segment0":
            doc["road"]["segments"][0]["mu_scale"] = value
        else:
            doc["road"][key] = value
    return load_scenario(path, doc)


def test_the_wheels_stand_on_the_scaled_default_and_segment() -> None:
    car = build_vehicle(_scenario(mu_scale=0.5, segment0=1.25), "haldex")
    assert car.road.default == "ice*0.5"
    assert car.road.segments[0].surface == "snow*1.25"
    assert car.road_mu == pytest.approx([0.5 * SURFACES["ice"].mu_peak] * 4, rel=1e-12)
    plain = build_vehicle(_scenario(), "haldex")
    assert plain.road.default == "ice" and plain.road_mu == [SURFACES["ice"].mu_peak] * 4


@pytest.mark.parametrize("value, expected", [(0, "expected a value in (0, 2]"),
                                             (2.5, "expected a value in (0, 2]"),
                                             ("much", "expected a number")])
def test_a_scale_outside_its_range_is_refused_naming_file_and_field(value: object,
                                                                      expected: str) -> None:
    with pytest.raises(ConfigError) as err:
        _scenario(mu_scale=value)
    text = str(err.value)
    assert "mu_transition.yaml" in text and "'road'" in text and "'mu_scale'" in text
    assert expected in text
    with pytest.raises(ConfigError, match=r"road\.segments\[0\].*mu_scale"):
        _scenario(segment0=-1)
