"""The per-step arithmetic of the vehicle body and tyres, compiled with numba.

The equations are those of :mod:`awd_plant.vehicle` and :mod:`awd_plant.tyre` (their docstrings
state them, with units and signs); this module evaluates them for the four wheels on flat
arrays, so that a 1 ms step costs microseconds. ``tests/test_vehicle_kernel.py`` checks it
against the reference functions of :mod:`awd_plant.tyre`.

Array layouts (all float64 unless noted):
    body  [x, y, yaw, vx, vy, r, ax, ay]                           (odom / body frame, SI)
    par   [m, l_f, l_r, h, B, I_z, ½ρC_dA, f_r, r_w, L_x, L_y, v_min, F_z0, k_load, grade, g]
    geo   4 × [x_i, y_i, F_z,static, front (1/0)]                 (wheel fl, fr, rl, rr)
    mf    n_surfaces × [B, C, D, E, μ_peak]
    seg   n_segments × [x_start, x_end, y_min, y_max, surface]
    wheel 4 × [κ, tan α, F_z, F_x, F_y, v_cx, v_cy, surface, wheel angle]
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

KAPPA, TAN_ALPHA, FZ, FX, FY, VCX, VCY, SURFACE, ANGLE = range(9)


@njit(cache=True)
def _mu(b: float, c: float, d: float, e: float, s: float) -> float:
    bs = b * s
    return d * math.sin(c * math.atan(bs - e * (bs - math.atan(bs))))


@njit(cache=True)
def tyre_forces(body: np.ndarray, wheel: np.ndarray, omega: np.ndarray, steer: np.ndarray,
                par: np.ndarray, geo: np.ndarray, mf: np.ndarray, seg: np.ndarray,
                default_surface: int, arctan_law: bool, load: np.ndarray) -> tuple:
    """Loads, surfaces and tyre forces of the four wheels; fills ``load`` with the torque each
    tyre (and its rolling resistance) applies to its wheel shaft; returns the body-frame
    force and yaw moment (ΣF_x, ΣF_y, M_z)."""
    x, y, yaw, vx, vy, r, ax, ay = body[0], body[1], body[2], body[3], body[4], body[5], \
        body[6], body[7]
    mass, lf, lr, h, track = par[0], par[1], par[2], par[3], par[4]
    radius, f_r, fz0, k_load = par[8], par[7], par[12], par[13]
    wheelbase = lf + lr
    long_t = mass * ax * h / (2.0 * wheelbase)
    lat = mass * ay * h / track
    cy, sy = math.cos(yaw), math.sin(yaw)
    fxb = 0.0
    fyb = 0.0
    mz = 0.0
    for i in range(4):
        xi, yi, static, front = geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3]
        c, s = math.cos(steer[i]), math.sin(steer[i])
        vxi, vyi = vx - r * yi, vy + r * xi
        vcx, vcy = c * vxi + s * vyi, -s * vxi + c * vyi
        side = 1.0 if yi > 0.0 else -1.0
        share = lr / wheelbase if front > 0.5 else lf / wheelbase
        fz = static + (-long_t if front > 0.5 else long_t) - side * lat * share
        fz = max(fz, 0.0)
        # the surface under the wheel: the last segment that contains it wins
        px, py = x + cy * xi - sy * yi, y + sy * xi + cy * yi
        surface = default_surface
        for k in range(seg.shape[0]):
            if seg[k, 0] <= px < seg[k, 1] and seg[k, 2] <= py <= seg[k, 3]:
                surface = int(seg[k, 4])
        fx = 0.0
        fy = 0.0
        if fz > 0.0:
            scale = fz * max(0.0, 1.0 - k_load * (fz - fz0) / fz0)
            kap, tan_a = wheel[i, KAPPA], wheel[i, TAN_ALPHA]
            if arctan_law:
                peak = mf[surface, 4]
                fx = scale * peak * (2.0 / math.pi) * math.atan(20.0 * kap)
                fy = scale * peak * (2.0 / math.pi) * math.atan(20.0 * tan_a)
            else:
                sigma = math.sqrt(kap * kap + tan_a * tan_a)
                if sigma >= 1e-12:
                    force = scale * _mu(mf[surface, 0], mf[surface, 1], mf[surface, 2],
                                        mf[surface, 3], sigma)
                    fx = force * kap / sigma
                    fy = force * tan_a / sigma
        wheel[i, FZ], wheel[i, FX], wheel[i, FY] = fz, fx, fy
        wheel[i, VCX], wheel[i, VCY], wheel[i, SURFACE] = vcx, vcy, surface
        load[i] = -fx * radius - f_r * fz * radius * math.tanh(omega[i] / 0.5)
        bx, by = c * fx - s * fy, s * fx + c * fy
        fxb += bx
        fyb += by
        mz += xi * by - yi * bx
    return fxb, fyb, mz


@njit(cache=True)
def advance_body(body: np.ndarray, wheel: np.ndarray, omega: np.ndarray, par: np.ndarray,
                 fxb: float, fyb: float, mz: float, dt: float) -> None:
    """Integrate the body (semi-implicit Euler), relax the tyre slips with the wheel speeds ω⁺
    that the driveline step produced, and advance the wheel angles."""
    mass, iz, drag, grade, g = par[0], par[5], par[6], par[14], par[15]
    radius, lx, ly, v_min = par[8], par[9], par[10], par[11]
    vx, vy, r = body[3], body[4], body[5]
    yaw = body[2]
    cy, sy = math.cos(yaw), math.sin(yaw)
    ax = (fxb - drag * vx * abs(vx) - mass * g * math.sin(grade)) / mass
    ay = fyb / mass
    vx += dt * (ax + r * vy)
    vy += dt * (ay - r * vx)
    r += dt * mz / iz
    body[0] += dt * (cy * vx - sy * vy)
    body[1] += dt * (sy * vx + cy * vy)
    body[2] += dt * r
    body[3], body[4], body[5] = vx, vy, r
    alpha = dt / (0.02 + dt)  # load-transfer accelerations, low-passed (20 ms)
    body[6] += alpha * (ax - body[6])
    body[7] += alpha * (ay - body[7])
    for i in range(4):
        vcx, vcy = wheel[i, VCX], wheel[i, VCY]
        damp = max(abs(vcx), v_min)
        wheel[i, KAPPA] += dt * (omega[i] * radius - vcx - damp * wheel[i, KAPPA]) / lx
        wheel[i, TAN_ALPHA] += dt * (-vcy - damp * wheel[i, TAN_ALPHA]) / ly
        wheel[i, ANGLE] += dt * omega[i]
