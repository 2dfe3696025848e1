"""Surfaces, tyre laws and Ackermann geometry against the seeds."""

from __future__ import annotations

import math

import pytest

from awd_plant.physics.steering import ackermann, turn_radius
from awd_plant.physics.tyre import TyreParams, combined_forces, load_surfaces
from conftest import ROOT

SURFACES = load_surfaces(ROOT / "config" / "surfaces.yaml")


@pytest.mark.parametrize(("name", "mu_max"),
                         [("ice", 0.1), ("snow", 0.3), ("wet", 0.82), ("dry", 0.97)])
def test_surface_peaks_match_the_thesis_table(name, mu_max):
    """Thesis §4.1.2: μ_max over κ ∈ [0, 1] per surface."""
    assert SURFACES[name].mu_peak == pytest.approx(mu_max, abs=0.01)


def test_common_dry_preset_peaks_near_18_percent():
    kappa, mu = SURFACES["dry_common"].law.peak()
    assert mu == pytest.approx(1.0, abs=0.01)
    assert 0.12 <= kappa <= 0.25


def test_combined_slip_stays_within_the_friction_circle():
    params = TyreParams()
    surface = SURFACES["dry_common"]
    for kappa in (-0.5, -0.1, 0.0, 0.05, 0.2, 1.0):
        for alpha in (-0.3, -0.05, 0.0, 0.02, 0.2):
            fx, fy = combined_forces(kappa, alpha, 3000.0, surface, params)
            assert math.hypot(fx, fy) <= 1.0001 * 3000.0
            assert fx * kappa >= 0.0 and fy * alpha >= 0.0


def test_pure_longitudinal_slip_is_the_magic_formula():
    params = TyreParams()
    surface = SURFACES["wet"]
    for kappa in (0.02, 0.1, 0.3):
        fx, fy = combined_forces(kappa, 0.0, 2000.0, surface, params)
        assert fy == 0.0
        assert fx == pytest.approx(2000.0 * surface.law.mu(kappa))


def test_seed_000_arctan_law():
    params = TyreParams(law="arctan")
    fx, _ = combined_forces(0.05, 0.0, 2500.0, SURFACES["dry"], params)
    assert fx == pytest.approx(2500.0 * SURFACES["dry"].mu_peak * 2 / math.pi * math.atan(1.0))


@pytest.mark.parametrize("delta", [-0.6, -0.2, -0.01, 0.003, 0.1, 0.35, 0.7])
def test_ackermann_angles_satisfy_equation_12(delta):
    track, wheelbase = 1.5, 3.0
    left, right = ackermann(delta, track, wheelbase)
    inner, outer = (left, right) if delta > 0 else (right, left)
    assert abs(inner) > abs(outer)
    assert 0.5 * (left + right) == pytest.approx(delta, abs=1e-12)
    lhs = 1.0 / math.tan(abs(outer)) - 1.0 / math.tan(abs(inner))
    assert lhs == pytest.approx(track / wheelbase, abs=1e-9)
    assert turn_radius(delta, track, wheelbase) > 0.0
