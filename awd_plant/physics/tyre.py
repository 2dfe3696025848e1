"""Tyre force laws: the Magic Formula on each surface, combined slip, load sensitivity, and the
simple arctan law of seed 000 eq. 17.

Conventions (SAE/ISO, REP-103 wheel frame: x forward along the wheel heading, y left):
longitudinal slip κ = (ω·r − v_x)/max(|v_x|, v_min) (> 0 driving), slip angle α = −atan(v_y/|v_x|)
(> 0 gives a force to the left), forces in N, positive along +x and +y of the wheel frame.

Pure slip:    μ(s) = D·sin(C·arctan(B·s − E·(B·s − arctan(B·s))))      (thesis eq. 4-1 with C)
Combined:     σ_x = κ, σ_y = s·tan α (s: the load law below), σ = √(σ_x² + σ_y²);
              F = μ(σ)·F_z·λ(F_z) directed along (σ_x, σ_y): F_x = F·σ_x/σ, F_y = F·σ_y/σ,
              which bounds the resultant by the friction circle μ_peak·F_z and keeps the pure-slip
              curves exactly the surface's μ(κ) (the thesis's μ_max table) and μ(tan α).
Load:         λ(F_z) = 1 − k_load·(F_z − F_z0)/F_z0, the usual fall of μ with load; and the
              cornering stiffness per unit load falls with load as the cited tyre's does,
              C_α(F_z) = a3·sin(2·arctan(F_z/a4)) (Pacejka '89): each surface's μ(σ) holds at
              F_z0 and the lateral slip enters it as s·tan α, σ_y = s·tan α, with the
              stiffness factor s(F_z) = [sin(2·arctan(F_z/a4))/F_z] /
              [sin(2·arctan(F_z0/a4))/F_z0] (:func:`stiffness_factor`; a4 = 0: s = 1). The
              longitudinal slip stiffness per unit load of the same tyre, (b3·F_z + b4)·
              e^(−b5·F_z), changes by 7 % from 2.45 to 3.5 kN, so σ_x = κ stays the thesis's.
Data:         the reference car's tyre is the Michelin MXV8 passenger-car tyre's Pacejka '89
              set (G. Genta, Motor Vehicle Dynamics: Modeling and Simulation, World
              Scientific 1997; a0…a8, b0…b8 as reproduced in public code, e.g.
              n-jokic/Vehicle_MPC_control pacajeka_init.m): μ_y(F_z) = (a1·F_z + a2)/1000
              with a1 = −22.1 /kN, a2 = 1011 (F_z in kN) gives k_load = −a1·F_z0/(a1·F_z0 +
              a2) = 0.057 at F_z0 = 2.45 kN, and a4 = 1.82 kN is where its cornering stiffness
              peaks. The surfaces' μ(σ) curves stay the thesis's (config/surfaces.yaml).
Seed 000:     F = μ·F_z·(2/π)·arctan(20·κ)  (eq. 17 per wheel, F_z the wheel's share of m·g).
Low speed:    the relaxation state is a spring at standstill (a deflection over the relaxation
              length); the patch is damped as MF-Tyre's k_vlow does: with the slip speed
              v_s = ω·r − v_cx and s = max(|(v_cx, v_cy)|, |v_s|) below V_low,
              F_x += w·v_s, F_y −= w·v_cy, w = ½·k_vlow·F_z·λ·(1 + cos(π·s/V_low)) (N per m/s)
              but at most ½·J_wheel/(r²·h) (the step is explicit: no overshoot at any step h
              or load), the sum held within μ_peak·F_z·λ (:func:`low_speed_damped`); the
              vehicle step also holds a resting wheel's slip state within the sticking range.
Saturation:   the relaxation state is the patch's deflection over the relaxation length, and
              a sliding patch holds no more deflection than at the force peak: the vehicle step
              keeps |κ| ≤ max(|κ_kin|, κ_peak) and |tan α| ≤ max(|tan α_kin|, κ_peak/s), with
              the kinematic slips κ_kin = (ω·r − v_cx)/max(|v_cx|, v_min), tan α_kin =
              −v_cy/max(|v_cx|, v_min) and κ_peak the slip of the surface's μ peak (the
              relaxation length falls to 0 beyond the peak, Pacejka, Tire and Vehicle
              Dynamics, 3rd ed., §7.2.2). Without it a wheel spun up on ice and then
              released kept a lagged slip of 1–3 that drove it backwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from .driveline import units as u
from .driveline.layout import Fields
from .yaml_io import ConfigError, read_yaml


@dataclass(frozen=True)
class MagicFormula:
    """μ(s) = D·sin(C·arctan(B·s − E·(B·s − arctan(B·s)))), odd in s."""

    B: float
    C: float
    D: float
    E: float

    def mu(self, s: float) -> float:
        bs = self.B * s
        return self.D * math.sin(self.C * math.atan(bs - self.E * (bs - math.atan(bs))))

    def peak(self, lo: float = 0.0, hi: float = 1.0, samples: int = 2001) -> tuple[float, float]:
        """(s, μ) of the largest μ for s in [lo, hi], on a fine grid."""
        best = max(((lo + (hi - lo) * k / (samples - 1)) for k in range(samples)), key=self.mu)
        return best, self.mu(best)


@dataclass(frozen=True)
class Surface:
    name: str
    description: str
    law: MagicFormula
    mu_peak: float = field(init=False)  # max μ for κ in [0, 1]
    slip_peak: float = field(init=False)  # the slip of that peak

    def __post_init__(self) -> None:
        slip, mu = self.law.peak()
        object.__setattr__(self, "mu_peak", mu)
        object.__setattr__(self, "slip_peak", slip)

    def scaled(self, factor: float) -> Surface:
        """This surface with μ(s) × ``factor`` (D × factor): the same shape and peak slip, a
        proportionally higher or lower grip; named :func:`scaled_name`."""
        law = self.law
        return Surface(scaled_name(self.name, factor), f"{self.description} (μ × {factor:g})",
                       MagicFormula(law.B, law.C, law.D * factor, law.E))


SCALE_MARK = "*"  # "snow*0.8": snow with μ × 0.8 (a road's mu_scale)


def scaled_name(name: str, factor: float) -> str:
    """The name a road gives ``name`` with μ × ``factor``; ``name`` itself for 1. The factor
    is written exactly (repr) so that two different factors never share a surface."""
    return name if factor == 1.0 else f"{name}{SCALE_MARK}{factor!r}"


def with_scaled(surfaces: dict[str, Surface], names: set[str]) -> dict[str, Surface]:
    """``surfaces`` plus the scaled ones among ``names`` (``snow*0.8``: :func:`scaled_name`),
    each made from its base surface; a base the file does not hold is left for the caller's
    unknown-surface error."""
    out = dict(surfaces)
    for name in names - set(surfaces):
        base, mark, factor = name.rpartition(SCALE_MARK)
        if mark and base in surfaces:
            out[name] = surfaces[base].scaled(float(factor))
    return out


def load_surfaces(path: str | Path) -> dict[str, Surface]:
    """Read ``config/surfaces.yaml``; errors name the file, surface and field. Cached per
    file and modification time (the peaks take a few milliseconds to find)."""
    path = Path(path)
    try:
        stamp = path.stat().st_mtime_ns
    except OSError as exc:
        raise ConfigError(str(path), f"cannot read: {exc.strerror}") from None
    return dict(_load_surfaces(path, stamp))


# the Magic Formula coefficients' physical ranges: (lowest, highest, lowest excluded)
_COEFFICIENTS = {"B": (0.0, 50.0, True), "C": (0.0, 3.0, True), "D": (0.0, 2.0, True),
                 "E": (0.0, 1.0, False)}


# the Magic Formula coefficients' physical ranges: (lowest, highest, lowest excluded)
_COEFFICIENTS = {"B": (0.0, 50.0, True), "C": (0.0, 3.0, True), "D": (0.0, 2.0, True),
                 "E": (0.0, 1.0, False)}


@cache
def _load_surfaces(path: Path, mtime_ns: int) -> dict[str, Surface]:
    top = Fields({"surfaces": read_yaml(path)}, str(path), None, "the surfaces file")
    names = top.names("surfaces", "surface names to {description, longitudinal}")
    if not names:
        raise ConfigError(str(path), "expected a mapping of surface names, got none")
    out = {}
    for name, spec in names.items():
        f = Fields(spec, str(path), name, "a surface")
        law = f.section("longitudinal", "the Magic Formula coefficients {B, C, D, E}")
        coeffs = {k: law.number(k, u.DIMENSIONLESS, lo=lo, hi=hi, lo_open=open_)
                  for k, (lo, hi, open_) in _COEFFICIENTS.items()}
        law.finish()
        out[name] = Surface(name, f.text("description", ""), MagicFormula(**coeffs))
        f.finish()
    return out


@dataclass(frozen=True)
class TyreParams:
    """Per-tyre parameters: rolling radius (m), nominal load F_z0 (N), load sensitivity
    k_load (-), relaxation lengths (m) and the speed below which slip is measured against
    v_min (m/s)."""

    radius: float = 0.3
    nominal_load: float = 2500.0
    load_sensitivity: float = 0.0
    relaxation_long: float = 0.15
    relaxation_lat: float = 0.4
    v_min: float = 0.5
    law: str = "magic_formula"  # or "arctan" (seed 000 eq. 17)
    low_speed_damping: float = 3.0  # k_vlow, s/m per unit of load (chosen: ζ ≈ 0.45 at rest)
    low_speed: float = 0.5  # V_low, m/s: the damping fades out by this contact-patch speed
    stiffness_peak_load: float = 0.0  # a4, N: the load of the peak cornering stiffness; 0 off


def load_factor(fz: float, params: TyreParams) -> float:
    """λ(F_z) of the module docstring, ≥ 0: μ per nominal μ at load F_z."""
    return max(0.0, 1.0 - params.load_sensitivity * (fz - params.nominal_load)
               / params.nominal_load)


def stiffness_factor(fz: float, params: TyreParams) -> float:
    """s(F_z) of the module docstring: the cornering stiffness per unit load against
    F_z0's."""
    a4 = params.stiffness_peak_load
    if a4 <= 0.0 or fz <= 0.0:
        return 1.0
    f0 = params.nominal_load
    return (math.sin(2.0 * math.atan(fz / a4)) / fz) / (math.sin(2.0 * math.atan(f0 / a4)) / f0)


def combined_forces(kappa: float, alpha: float, fz: float, surface: Surface,
                    params: TyreParams) -> tuple[float, float]:
    """(F_x, F_y) in N in the wheel frame for slip κ, slip angle α (rad) and load F_z (N)."""
    return slip_forces(kappa, math.tan(alpha), fz, surface, params)


def low_speed_damped(fx: float, fy: float, slip_speed: float, vcx: float, vcy: float,
                     fz: float, surface: Surface, params: TyreParams,
                     cap: float = math.inf) -> tuple[float, float]:
    """(F_x, F_y) with the low-speed damping of the module docstring (speeds in m/s; ``cap``:
    the most damping, N per m/s, the explicit step allows: ½·J_wheel/(r²·h))."""
    speed = max(math.hypot(vcx, vcy), abs(slip_speed))
    if fz <= 0.0 or speed >= params.low_speed:
        return fx, fy
    scale = fz * load_factor(fz, params)
    w = min(0.5 * params.low_speed_damping * scale * (1.0 + math.cos(math.pi * speed
                                                                     / params.low_speed)),
            cap)
    fx, fy = fx + w * slip_speed, fy - w * vcy
    limit = scale * surface.mu_peak
    total = math.hypot(fx, fy)
    return (fx * limit / total, fy * limit / total) if total > limit else (fx, fy)


def slip_forces(kappa: float, tan_alpha: float, fz: float, surface: Surface,
                params: TyreParams) -> tuple[float, float]:
    """:func:`combined_forces` with the slip angle given as tan α (what the relaxation
    equations integrate)."""
    if fz <= 0.0:
        return 0.0, 0.0
    scale = fz * load_factor(fz, params)
    k = stiffness_factor(fz, params)
    if params.law == "arctan":
        peak = surface.mu_peak
        return (scale * peak * (2.0 / math.pi) * math.atan(20.0 * kappa),
                scale * peak * (2.0 / math.pi) * math.atan(20.0 * k * tan_alpha))
    sx = kappa
    sy = k * tan_alpha
    sigma = math.hypot(sx, sy)
    if sigma < 1e-12:
        return 0.0, 0.0
    force = scale * surface.law.mu(sigma)
    return force * sx / sigma, force * sy / sigma
