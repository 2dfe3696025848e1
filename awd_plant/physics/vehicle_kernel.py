"""The per-step arithmetic of the vehicle body and tyres, compiled with numba.

The equations are those of :mod:`awd_plant.physics.vehicle` and :mod:`awd_plant.physics.tyre`
(their docstrings state them, with units and signs); this module evaluates them for the four
wheels on flat arrays, so that a 1 ms step costs microseconds. ``tests/test_vehicle_kernel.py``
checks it against the reference functions of :mod:`awd_plant.physics.tyre`.
:func:`physics_step` is the whole 1 ms step of :meth:`awd_plant.physics.vehicle.Vehicle.step`
in one call: powertrain (engine.py), tyres, the driveline (driveline/network_kernel.py) and
the body; :func:`physics_steps` runs n of them.

Every kernel physics_steps calls is compiled ``inline="always"`` (numba inlines it at its call
site), and physics_steps is compiled without numba's runtime (``_nrt=False``): with it, each
array an argument or a view increfs and decrefs a reference count (an atomic operation each,
about 300 per 1 ms step, more than the step's arithmetic), and each array unboxed from Python
gets a heap-allocated record. So nothing in the step allocates: its working arrays are
arguments (the vehicle's ``vwork``, the network's ``scratch`` and ``iwork``), and array copies
are loops (network_kernel.copy_into). The kernels stay callable on their own (with the runtime).

Array layouts (all float64 unless noted):
    body  [x, y, yaw, vx, vy, r, ax, ay, φ, φ̇, θ, θ̇]              (odom / body frame, SI)
    par   [m, l_f, l_r, h, B, I_z, ½ρC_dA, f_r, r_w, L_x, L_y, v_min, F_z0, k_load, grade, g,
           k_vlow, V_low, h_rf, h_rr, K_φf, K_φr, C_φf, C_φr, I_xx, K_θ, C_θ, I_yy, h_s,
           t/k_s (steering compliance, rad/N), a4 (the tyre's stiffness peak load, N)]
    geo   4 × [x_i, y_i, F_z,static, front (1/0), J_wheel kg·m²]  (wheel fl, fr, rl, rr)
    mf    n_surfaces × [B, C, D, E, μ_peak, κ_peak]
    seg   n_segments × [x_start, x_end, y_min, y_max, surface]
    wheel 4 × [κ, tan α, F_z, F_x, F_y, v_cx, v_cy, surface, wheel angle, stiffness factor,
               F_y of the last step taken (the steering compliance's input)]
    vwork [ω of the four wheels, the body at the step's start (12)]: physics_step's working
          arrays (the step allocates nothing: network_kernel.py's module docstring)
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

import numba
import numpy as np
from numba import njit


def drop_stale_cache(module: Path, sources: tuple[Path, ...], cache: Path | None = None
                     ) -> bool:
    """numba's on-disk cache checks only the stamp of the file a kernel is defined in, not of
    the kernels it calls from other files (physics_steps inlines network_kernel.py's and
    engine.py's). So ``module``'s cached kernels in ``cache`` (default: its ``__pycache__``)
    are dropped whenever ``sources`` change, by a digest of them kept beside the cache.
    Returns whether anything was dropped."""
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()
    cache = module.parent / "__pycache__" if cache is None else cache
    marker = cache / f"{module.stem}.sources"
    try:
        if marker.read_text() == digest:
            return False
    except OSError:
        pass
    dropped = False
    try:
        for cached in cache.glob(f"{module.stem}.*.nb[ic]"):
            cached.unlink(missing_ok=True)
            dropped = True
        cache.mkdir(exist_ok=True)
        marker.write_text(digest)
    except OSError:
        pass  # a read-only install: numba caches elsewhere, or compiles each time
    return dropped


_HERE = Path(__file__)


# what the command line says when kernels_cached() is False
FIRST_RUN_NOTE = ("note: first run here: compiling the physics kernels (about 40 s, cached "
                  "afterwards)")


def kernels_cached() -> bool:
    """Whether the compiled physics step is in numba's on-disk cache (else the first step of a
    run compiles it, about 40 s: FIRST_RUN_NOTE)."""
    return any(_cache_dir().glob(f"{_HERE.stem}.physics_steps-*.nbi"))


def _cache_dir() -> Path:
    """Where numba caches this module's kernels: its ``__pycache__``, or with NUMBA_CACHE_DIR
    set, the subdirectory numba names after this file's directory (its name and the SHA-1 of
    its absolute path, numba.core.caching's cache locators; tests/test_vehicle_kernel.py checks
    that numba's compiled kernels land there)."""
    root = numba.config.CACHE_DIR
    if not root:
        return _HERE.parent / "__pycache__"
    folder = os.path.dirname(os.path.abspath(_HERE))
    digest = hashlib.sha1(folder.encode()).hexdigest()
    return Path(root) / f"{os.path.basename(folder)}_{digest}"

from . import shift_control  # noqa: E402
from .brakes import edl_step  # noqa: E402
from .clutch_thermal import take_heat  # noqa: E402
from .driveline.network_kernel import MISS, copy_into, step_network, update_springs  # noqa: E402
from .engine import converter_torques, engine_torque  # noqa: E402

KAPPA, TAN_ALPHA, FZ, FX, FY, VCX, VCY, SURFACE, ANGLE, STIFFNESS, FY_LAST = range(11)
STICK_SPEED = 0.02  # m/s: below it the contact patch sticks (advance_body)
# the dynamic actuators (actuator.py's law), n × [τ s, rate limit /s, min, max, value, command,
# dead-time steps, queue head, τ while falling s]; their targets m × [actuator row, kind (0 pack
# pressure, 1 drive value), index, factor]
A_TAU, A_RATE, A_MIN, A_MAX, A_VALUE, A_COMMAND, A_DELAY, A_HEAD, A_TAU_DOWN = range(9)
# the brake array, 4 × [brake clutch, p_max Pa, τ s, p Pa, p_pedal, p_ECU, p_EDL, p_ABS Pa,
# under ABS (1/0), ABS on (1/0), κ of the last step] (brakes.py states the equations)
B_CLUTCH, B_PMAX, B_TAU, B_P, B_PEDAL, B_ECU, B_EDL, B_LIMIT, B_ACTIVE, B_ON, B_KAPPA = \
    range(11)
# where physics_steps finds the arrays it reads itself in the state tuple (physics_step's
# unpacking names them all; tests/test_vehicle_kernel.py checks these against the Vehicle's)
S_TC, S_PT_STATE, S_BODY, S_PAR, S_WHEEL_IDX, S_OMEGA, S_CL_PAR, S_ISTATE = \
    1, 2, 3, 6, 13, 26, 33, 42
S_WHEEL, S_BRAKES, S_VWORK, S_CL_STATE = 4, 15, 25, 40
# the 10 ms controllers (slow_controllers): [period s, time since the last update s, the
# driver drives (1/0: throttle > 0.05, no pedal), EDL on (1/0), the contact patches' speeds
# m/s and the EDL's pressures Pa (working rows, fl fr rl rr)]
SL_PERIOD, SL_ELAPSED, SL_DRIVING, SL_EDL = range(4)
SL_PATCH, SL_OUT = 4, 8
SL_SIZE = 12
# a layout pack's row: [clutch, kinetic and static capacity per Pa at friction scale 1, its
# friction scale, the heat it had at the last update J]
PK_CLUTCH, PK_KINETIC, PK_STATIC, PK_SCALE, PK_SEEN = range(5)


@njit(cache=True, inline="always")
def _mu(b: float, c: float, d: float, e: float, s: float) -> float:
    bs = b * s
    return d * math.sin(c * math.atan(bs - e * (bs - math.atan(bs))))


@njit(cache=True, inline="always")
def tyre_forces(body: np.ndarray, wheel: np.ndarray, omega: np.ndarray, steer: np.ndarray,
                par: np.ndarray, geo: np.ndarray, mf: np.ndarray, seg: np.ndarray,
                default_surface: int, arctan_law: bool, load: np.ndarray,
                dt: float) -> tuple:
    """Loads, surfaces and tyre forces of the four wheels; fills ``load`` with the torque each
    tyre (and its rolling resistance) applies to its wheel shaft; returns the body-frame
    force and yaw moment (ΣF_x, ΣF_y, M_z)."""
    x, y, yaw, vx, vy, r, ay = body[0], body[1], body[2], body[3], body[4], body[5], body[7]
    mass, lf, lr, track = par[0], par[1], par[2], par[4]
    radius, f_r, fz0, k_load = par[8], par[7], par[12], par[13]
    k_vlow, v_low = par[16], par[17]
    compliance, a4 = par[29], par[30]
    wheelbase = lf + lr
    # the suspension's transfers (suspension.py): per wheel to the front, and to the right
    # wheel of each axle
    long_t = (par[25] * body[10] + par[26] * body[11]) / (2.0 * wheelbase)
    lat_f = (par[20] * body[8] + par[22] * body[9] + mass * ay * lr / wheelbase * par[18]) \
        / track
    lat_r = (par[21] * body[8] + par[23] * body[9] + mass * ay * lf / wheelbase * par[19]) \
        / track
    stiff0 = math.sin(2.0 * math.atan(fz0 / a4)) / fz0 if a4 > 0.0 else 1.0
    cy, sy = math.cos(yaw), math.sin(yaw)
    fxb = 0.0
    fyb = 0.0
    mz = 0.0
    for i in range(4):
        xi, yi, static, front = geo[i, 0], geo[i, 1], geo[i, 2], geo[i, 3]
        # a steered wheel turns back under its aligning torque (steering.py)
        delta = steer[i] - compliance * wheel[i, FY_LAST] if front > 0.5 else steer[i]
        c, s = math.cos(delta), math.sin(delta)
        vxi, vyi = vx - r * yi, vy + r * xi
        vcx, vcy = c * vxi + s * vyi, -s * vxi + c * vyi
        side = 1.0 if yi > 0.0 else -1.0
        fz = static + (long_t if front > 0.5 else -long_t) \
            - side * (lat_f if front > 0.5 else lat_r)
        fz = max(fz, 0.0)
        # the cornering stiffness per unit load against F_z0's (tyre.stiffness_factor)
        stiff = math.sin(2.0 * math.atan(fz / a4)) / fz / stiff0 if a4 > 0.0 and fz > 0.0 \
            else 1.0
        wheel[i, STIFFNESS] = stiff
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
            kap, tan_a = wheel[i, KAPPA], stiff * wheel[i, TAN_ALPHA]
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
            # low-speed damping of the contact patch (tyre.py): the relaxation's spring at
            # standstill would ring; within the friction limit
            slide = omega[i] * radius - vcx
            # a spinning wheel, or one sliding along or across, is not damped
            speed = max(math.sqrt(vcx * vcx + vcy * vcy), abs(slide))
            if speed < v_low:
                w = 0.5 * k_vlow * scale * (1.0 + math.cos(math.pi * speed / v_low))
                # explicit in the step: at most half of what would stop the wheel's slip in
                # one step (w·r²·h/J ≤ ½), so it cannot overshoot at any step or load
                w = min(w, 0.5 * geo[i, 4] / (radius * radius * dt))
                fx += w * slide
                fy -= w * vcy
                limit = scale * mf[surface, 4]
                total = math.sqrt(fx * fx + fy * fy)
                if total > limit:
                    fx *= limit / total
                    fy *= limit / total
        wheel[i, FZ], wheel[i, FX], wheel[i, FY] = fz, fx, fy
        wheel[i, VCX], wheel[i, VCY], wheel[i, SURFACE] = vcx, vcy, surface
        load[i] = -fx * radius - f_r * fz * radius * math.tanh(omega[i] / 0.5)
        bx, by = c * fx - s * fy, s * fx + c * fy
        fxb += bx
        fyb += by
        mz += xi * by - yi * bx
    return fxb, fyb, mz


@njit(cache=True, inline="always")
def advance_body(body: np.ndarray, wheel: np.ndarray, omega: np.ndarray, par: np.ndarray,
                 mf: np.ndarray, fxb: float, fyb: float, mz: float, dt: float) -> None:
    """Integrate the body (semi-implicit Euler), relax the tyre slips with the wheel speeds ω⁺
    that the driveline step produced, and advance the wheel angles. A wheel at rest on the
    ground (contact-patch and wheel surface speeds below STICK_SPEED) has its
    slip states (the contact patch's deflection over the relaxation length) held within
    the sticking range |κ|, |tan α| ≤ μ_peak/(B·C·D), where the patch's elastic force reaches
    the friction limit: a sliding wheel's state beyond it is not a deflection the tyre can
    give back when the car comes to rest."""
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
    # roll and pitch on the suspension (suspension.py), semi-implicit Euler
    h, arm = par[3], par[28]
    roll_acc = (mass * body[7] * arm + mass * g * arm * body[8]
                - (par[20] + par[21]) * body[8] - (par[22] + par[23]) * body[9]) / par[24]
    body[9] += dt * roll_acc
    body[8] += dt * body[9]
    pitch_acc = (-mass * body[6] * h + mass * g * h * body[10]
                 - par[25] * body[10] - par[26] * body[11]) / par[27]
    body[11] += dt * pitch_acc
    body[10] += dt * body[11]
    for i in range(4):
        vcx, vcy = wheel[i, VCX], wheel[i, VCY]
        # the slip reference speed is held at v_min only while the wheel turns: a wheel at
        # rest (held by its brake) keeps its deflection, so a parked car does not creep
        resting = abs(omega[i]) * radius < STICK_SPEED
        damp = abs(vcx) if resting else max(abs(vcx), v_min)
        wheel[i, KAPPA] += dt * (omega[i] * radius - vcx - damp * wheel[i, KAPPA]) / lx
        wheel[i, TAN_ALPHA] += dt * (-vcy - damp * wheel[i, TAN_ALPHA]) / ly
        # a sliding patch stores no more deflection than at the force peak (tyre.py)
        ref = max(abs(vcx), v_min)
        peak = mf[int(wheel[i, SURFACE]), 5]
        bound = max(abs(omega[i] * radius - vcx) / ref, peak)
        wheel[i, KAPPA] = min(max(wheel[i, KAPPA], -bound), bound)
        bound = max(abs(vcy) / ref, peak / wheel[i, STIFFNESS])
        wheel[i, TAN_ALPHA] = min(max(wheel[i, TAN_ALPHA], -bound), bound)
        if resting and math.sqrt(vcx * vcx + vcy * vcy) < STICK_SPEED:
            s = int(wheel[i, SURFACE])
            stick = mf[s, 4] / (mf[s, 0] * mf[s, 1] * mf[s, 2])
            wheel[i, KAPPA] = min(max(wheel[i, KAPPA], -stick), stick)
            stick /= wheel[i, STIFFNESS]
            wheel[i, TAN_ALPHA] = min(max(wheel[i, TAN_ALPHA], -stick), stick)
        wheel[i, ANGLE] += dt * omega[i]


@njit(cache=True, inline="always")
def brake_pressures(dt: float, brakes: np.ndarray, abs_par: np.ndarray, wheel: np.ndarray,
                    omega: np.ndarray, radius: float, new: np.ndarray) -> None:
    """The wheel brakes' pressures after this step (brakes.py's equations): fills ``new``
    with 4 × [p⁺, p_ABS⁺, under ABS, κ]; a pure function of the state (physics_step commits
    it once the driveline step is taken). The ABS reads the wheel's kinematic slip
    κ = (ω·r − v_cx)/v_cx from its speed ω (rad/s), as a wheel-speed sensor sees it, not the
    tyre's relaxed slip state."""
    for i in range(4):
        demand = max(brakes[i, B_PEDAL], brakes[i, B_ECU], brakes[i, B_EDL])
        p, limit, active = brakes[i, B_P], brakes[i, B_LIMIT], 0.0
        kappa = (omega[i] * radius - wheel[i, VCX]) / max(abs(wheel[i, VCX]), abs_par[4])
        if brakes[i, B_ON] > 0.5 and demand > 0.0 and wheel[i, VCX] > abs_par[4]:
            if kappa < abs_par[0] and kappa < brakes[i, B_KAPPA]:  # beyond, and diverging
                limit = min(limit, p) - abs_par[2] * dt
            elif kappa > abs_par[1]:
                limit += abs_par[3] * dt
            limit = min(max(limit, 0.0), brakes[i, B_PMAX])
            if limit < demand:
                active, demand = 1.0, limit
        else:
            limit = brakes[i, B_PMAX]
        tau = brakes[i, B_TAU]
        new[i, 0] = p + (demand - p) * (dt / (tau + dt)) if tau > 0.0 else demand
        new[i, 1], new[i, 2], new[i, 3] = limit, active, kappa


@njit(cache=True, inline="always")
def actuator_outputs(dt: float, act: np.ndarray, queue: np.ndarray, new: np.ndarray) -> None:
    """The dynamic actuators' outputs after this step, actuator.ActuatorModel.step's law (dead
    time as a queue of commands, first-order lag, rate limit, range): fills ``new`` with
    n × [output, the command leaving the queue]; pure (physics_step commits it)."""
    for a in range(act.shape[0]):
        n_delay = int(act[a, A_DELAY])
        delayed = queue[a, int(act[a, A_HEAD])] if n_delay > 0 else act[a, A_COMMAND]
        value = act[a, A_VALUE]
        goal = delayed
        tau = act[a, A_TAU_DOWN] if delayed < value else act[a, A_TAU]
        if tau > 0.0:
            blend = 1.0 - math.exp(-dt / tau)
            goal = value + (delayed - value) * blend
            if abs(goal - delayed) <= 1e-9 * max(1.0, abs(delayed)):
                goal = delayed
        if act[a, A_RATE] > 0.0:
            step = act[a, A_RATE] * dt
            goal = min(max(goal, value - step), value + step)
        new[a, 0] = min(max(goal, act[a, A_MIN]), act[a, A_MAX])
        new[a, 1] = delayed


# the vehicle's energy books (energy.py states the ledger), J, accumulated per step
(E_ENGINE, E_ROLLING, E_TRACTION, E_TYRE_BODY, E_AERO, E_CLIMB, E_BODY_NUMERICAL, E_SUSP_IN,
 E_SUSP_DAMPING) = range(9)


@njit(cache=True, inline="always")
def book_driveline(dt: float, torque: float, engine_speed: float, wheel: np.ndarray,
                   load: np.ndarray, omega_start: np.ndarray, omega: np.ndarray,
                   wheel_idx: np.ndarray, radius: float, energy: np.ndarray) -> None:
    """The step's engine work τ·ω̄ and, per wheel at its mean speed ω̄, the traction work
    F_x·r·ω̄ the wheel gives its tyre and the rolling resistance's −(load + F_x·r)·ω̄ (the
    network books the load torque's work with the same ω̄)."""
    energy[E_ENGINE] += dt * torque * engine_speed
    for i in range(4):
        w = 0.5 * (omega_start[wheel_idx[i]] + omega[wheel_idx[i]])
        traction = wheel[i, FX] * radius
        energy[E_TRACTION] += dt * traction * w
        energy[E_ROLLING] += dt * (-load[i] - traction) * w


@njit(cache=True, inline="always")
def book_body(dt: float, start: np.ndarray, body: np.ndarray, fxb: float, fyb: float,
              mz: float, par: np.ndarray, energy: np.ndarray) -> None:
    """The body's books over its semi-implicit step from ``start``: the tyre forces' work
    F·v̄ + M_z·r̄, the drag's and the grade's, and the residue of the step's rotation terms
    m·h·r·(v̄_x·v_y − v̄_y·v_x⁺) (so ½m|v|² + ½I_z·r² changes by exactly the sum); the
    suspension's inertial-moment work in and its dampers' loss (its own sub-ledger)."""
    mass = par[0]
    vx0, vy0, r0 = start[3], start[4], start[5]
    vx1, vy1, r1 = body[3], body[4], body[5]
    mx, my, mr = 0.5 * (vx0 + vx1), 0.5 * (vy0 + vy1), 0.5 * (r0 + r1)
    energy[E_TYRE_BODY] += dt * (fxb * mx + fyb * my + mz * mr)
    energy[E_AERO] += dt * par[6] * vx0 * abs(vx0) * mx
    energy[E_CLIMB] += dt * mass * par[15] * math.sin(par[14]) * mx
    energy[E_BODY_NUMERICAL] += mass * dt * r0 * (mx * vy0 - my * vx1)
    roll_rate = 0.5 * (start[9] + body[9])
    pitch_rate = 0.5 * (start[11] + body[11])
    energy[E_SUSP_IN] += dt * (mass * body[7] * par[28] * roll_rate
                               - mass * body[6] * par[3] * pitch_rate)
    energy[E_SUSP_DAMPING] += dt * ((par[22] + par[23]) * start[9] * roll_rate
                                    + par[26] * start[11] * pitch_rate)


@njit(cache=True, inline="always")
def fastest_wheel(omega: np.ndarray, wheel_idx: np.ndarray) -> float:
    """The fastest of the four wheel shafts' speeds ω[wheel_idx], rad/s; NaN if one is NaN
    (as ndarray.max gives it: a broken speed is not hidden behind the others)."""
    fastest = omega[wheel_idx[0]]
    for i in range(1, 4):
        if math.isnan(fastest):
            break
        w = omega[wheel_idx[i]]
        if w > fastest or math.isnan(w):
            fastest = w
    return fastest


@njit(cache=True, inline="always")
def tcs_factor(tcs: np.ndarray, fastest: float, vx: float, dt: float,
               new: np.ndarray) -> float:
    """The engine traction control's throttle factor for this step, traction_control.py's
    law (TractionControl.step, operation for operation), from ``tcs`` = [on, κ*, Δv_min,
    k_p, k_i, τ_f, integral, reduction, filtered wheel speed u, u set (1/0)]; pure: the new
    [integral, reduction, u] go to ``new`` (physics_steps commits them)."""
    u = tcs[8] if tcs[9] > 0.5 else fastest
    u += (fastest - u) * dt / (tcs[5] + dt)
    allowed = max(tcs[1] * vx, tcs[2])
    error = u - vx - allowed
    integral = min(max(tcs[6] + tcs[4] * error * dt, 0.0), 1.0)
    reduction = min(max(tcs[3] * error + integral, 0.0), 1.0)
    new[0], new[1], new[2] = integral, reduction, u
    return 1.0 - reduction


@njit(cache=True, inline="always")
def slow_controllers(slow: np.ndarray, edl_par: np.ndarray, edl: np.ndarray,
                     thermal_par: np.ndarray, packs: np.ndarray, pack_rows: np.ndarray,
                     state: tuple) -> None:
    """The plant's 10 ms controllers, over the time since their last update h: the brake
    traction control (brakes.edl_step, when ``slow[SL_EDL]`` is on: its pressures to the
    brakes' p_EDL) and the layout's packs, which take in their heat since the last update
    (clutch_thermal.take_heat: their temperatures, then μ(T) as the packs' friction scale in
    ``cl_par``, flagged in ``istate`` for the capacities to follow)."""
    body, wheel, par, wheel_idx, brakes, omega = (
        state[S_BODY], state[S_WHEEL], state[S_PAR], state[S_WHEEL_IDX], state[S_BRAKES],
        state[S_OMEGA])
    cl_par, cl_state, istate = state[S_CL_PAR], state[S_CL_STATE], state[S_ISTATE]
    h = slow[SL_ELAPSED]
    if slow[SL_EDL] > 0.5:
        omega_w, patch, out = state[S_VWORK][:4], slow[SL_PATCH:SL_OUT], slow[SL_OUT:]
        for i in range(4):
            omega_w[i], patch[i] = omega[wheel_idx[i]], wheel[i, VCX]
        edl_step(edl_par, edl, omega_w, patch, par[8], body[3], slow[SL_DRIVING] > 0.5, h, out)
        for i in range(4):
            brakes[i, B_EDL] = out[i]
    heat = cl_state[5]
    for k in range(pack_rows.shape[0]):
        clutch = int(pack_rows[k, PK_CLUTCH])
        total = heat[clutch]
        q = total - pack_rows[k, PK_SEEN]
        pack_rows[k, PK_SEEN] = total
        f = take_heat(thermal_par, packs, k, q, h)
        if f != pack_rows[k, PK_SCALE]:
            pack_rows[k, PK_SCALE] = f
            cl_par[clutch, 4] = pack_rows[k, PK_KINETIC] * f
            cl_par[clutch, 5] = pack_rows[k, PK_STATIC] * f
            istate[0] = 1
    slow[SL_ELAPSED] = 0.0


@njit(cache=True, _nrt=False)
def physics_steps(n: int, dt: float, eps: float, batch: np.ndarray, throttle: float,
                  tcs: np.ndarray, tcs_new: np.ndarray, tcu_par: np.ndarray,
                  tcu: np.ndarray, slow: np.ndarray, edl_par: np.ndarray, edl: np.ndarray,
                  thermal_par: np.ndarray, packs: np.ndarray, pack_rows: np.ndarray,
                  *state: np.ndarray) -> int:
    """``n`` physics steps with the same driver throttle (one call: the arguments are
    unboxed once, which costs as much as a step): per step the traction control's factor
    (:func:`tcs_factor`, when ``tcs[0]`` is on), then :func:`physics_step` at throttle ×
    that factor × the TCU's torque factor on ``state``, physics_step's arrays after its
    throttle; then, with the automatic (``tcu_par``, ``tcu``: shift_control's arrays), the
    TCU's update (shift_control.tick) when it is due: every step during a shift, every
    period otherwise; and every period (``slow``: SL_*) the 10 ms controllers
    (:func:`slow_controllers`: the EDL and the pack temperatures). ``batch[0]`` gets the
    steps taken; returns the last step's configuration, or ``MISS`` for the step
    ``batch[0]`` (nothing of it taken: the caller builds the configuration and calls again
    for the rest)."""
    body, wheel_idx, par, omega = (state[S_BODY], state[S_WHEEL_IDX], state[S_PAR],
                                   state[S_OMEGA])
    tc, pt_state, cl_par, istate = state[S_TC], state[S_PT_STATE], state[S_CL_PAR], \
        state[S_ISTATE]
    last = 0
    for k in range(n):
        th = throttle
        if tcs[0] > 0.5:
            fastest = fastest_wheel(omega, wheel_idx) * par[8]
            th = throttle * tcs_factor(tcs, fastest, body[3], dt, tcs_new)
        c = physics_step(dt, eps, th * tcu[shift_control.ST_FACTOR], state)
        if c == MISS:
            batch[0] = k
            return MISS
        if tcs[0] > 0.5:
            tcs[6], tcs[7], tcs[8], tcs[9] = tcs_new[0], tcs_new[1], tcs_new[2], 1.0
        if tcu_par[shift_control.PAR_ON] > 0.5:  # the TCU, for the steps that follow
            tcu[shift_control.ST_ELAPSED] += dt
            if (tcu[shift_control.ST_PHASE] != shift_control.STEADY
                    or tcu[shift_control.ST_ELAPSED] >= tcu_par[shift_control.PAR_PERIOD]):
                shift_control.tick(tcu_par, tcu, throttle, omega, pt_state[1], tc,
                                   fastest_wheel(omega, wheel_idx) * par[8], body[3], cl_par,
                                   istate)
        slow[SL_ELAPSED] += dt
        if slow[SL_ELAPSED] >= slow[SL_PERIOD]:
            slow_controllers(slow, edl_par, edl, thermal_par, packs, pack_rows, state)
        last = c
    batch[0] = n
    return last


@njit(cache=True, inline="always")
def physics_step(dt: float, eps: float, throttle: float, state: tuple) -> int:
    """One physics step in one call: the powertrain's torque into the driveline, tyre forces at
    the present state and their torques into the wheel-load sources, the wheel brakes'
    pressures (:func:`brake_pressures`, into their packs' ``cl_par``), the driveline step
    (network_kernel.step_network, whose arrays follow ``brake_new``), then the body, the tyre
    slips with the new wheel speeds, the engine speed and the brake state. Returns
    step_network's answer; on ``MISS`` only pure functions of the state were evaluated: their
    outputs (tyre forces and loads, the actuators' and brakes' next values, the packs'
    pressures and capacities) and the working arrays changed, and the retry rewrites them
    identically; nothing integrated changed (the body, ω, the brake and actuator states, the
    books), so the caller builds the configuration and calls again.

    Powertrain (engine.py's equations), ``pt`` = [mode, engine shaft, turbine shaft, engine
    source, turbine source, curve (GenericEngine.curve)…], ``pt_state`` = [Ω_engine,
    τ_engine]: the engine is a shaft of the network; mode 0 neutral (no torque); 1 the engine
    drives the gearbox's input shaft; 2 through the torque converter (``tc``: its tables):
    the engine shaft takes τ_engine − τ_pump, the turbine τ_turbine (explicit in the step).

    ``state``: Vehicle's kernel arrays then the network's (Network._args), in the order they
    are unpacked below. A tuple, not star-arguments: numba inlines only a call without them."""
    (pt, tc, pt_state, body, wheel, steer, par, geo, mf, seg, default_surface, arctan_law, load,
     wheel_idx, load_idx, brakes, abs_par, brake_new, act, act_queue, act_targets, act_new,
     springs, twist, energy, vwork, omega, omega_start, drive, targets, end, dims, eta, cl_par,
     vc_par, jc_perm, cfg_dt, cfg_i, cfg_f, flags, cl_state, modes, istate, scratch, iwork,
     ledger, out) = state
    mode = int(pt[0])
    engine, esrc, tsrc = int(pt[1]), int(pt[3]), int(pt[4])
    speed, torque = omega[engine], 0.0
    if mode != 0:
        torque = engine_torque(speed, throttle, pt[5], pt[6], pt[7], pt[8], pt[9], pt[10],
                               pt[11], pt[12])
    drive[esrc] = torque
    if tsrc >= 0:
        drive[tsrc] = 0.0
        if mode == 2:
            pump, turbine = converter_torques(speed, omega[int(pt[2])], tc)
            drive[esrc] = torque - pump
            drive[tsrc] = turbine
    if vwork.shape[0] != 4 + body.shape[0]:
        raise ValueError("physics_step: the work array is not 4 + the body's length")
    omega_w, body_start = vwork[:4], vwork[4:]  # the wheels' ω; the body at the step's start
    for i in range(4):
        omega_w[i] = omega[wheel_idx[i]]
    fxb, fyb, mz = tyre_forces(body, wheel, omega_w, steer, par, geo, mf, seg,
                               default_surface, arctan_law, load, dt)
    for i in range(4):
        drive[load_idx[i]] = load[i]
    actuator_outputs(dt, act, act_queue, act_new)
    for m in range(act_targets.shape[0]):
        a, k = int(act_targets[m, 0]), int(act_targets[m, 2])
        value = act_new[a, 0] * act_targets[m, 3]
        if act_targets[m, 1] == 0.0:
            if cl_par[k, 1] != value:
                cl_par[k, 1] = value  # the same value again on a MISS and retry
                istate[0] = 1
        else:
            drive[k] = value
    brake_pressures(dt, brakes, abs_par, wheel, omega_w, par[8], brake_new)
    for i in range(4):
        k = int(brakes[i, B_CLUTCH])
        if cl_par[k, 1] != brake_new[i, 0]:
            cl_par[k, 1] = brake_new[i, 0]  # the same value again on a MISS and retry
            istate[0] = 1  # the packs' capacities follow
    c = step_network(dt, eps, omega, omega_start, drive, targets, end, dims, eta, cl_par,
                     vc_par, jc_perm, cfg_dt, cfg_i, cfg_f, flags, cl_state, modes, istate,
                     scratch, iwork, ledger, out)
    if c == MISS:
        return MISS
    update_springs(dt, omega_start, omega, springs, twist, drive)
    for i in range(4):
        omega_w[i] = omega[wheel_idx[i]]
    book_driveline(dt, torque, 0.5 * (omega_start[engine] + omega[engine]), wheel, load,
                   omega_start, omega, wheel_idx, par[8], energy)
    copy_into(body_start, 0, body)
    advance_body(body, wheel, omega_w, par, mf, fxb, fyb, mz, dt)
    book_body(dt, body_start, body, fxb, fyb, mz, par, energy)
    for i in range(4):  # the step is taken: its lateral forces feed the next one's steering
        wheel[i, FY_LAST] = wheel[i, FY]
    pt_state[0], pt_state[1] = omega[engine], torque
    for a in range(act.shape[0]):
        act[a, A_VALUE] = act_new[a, 0]
        n_delay = int(act[a, A_DELAY])
        if n_delay > 0:  # the command enters the queue where the delayed one left
            head = int(act[a, A_HEAD])
            queue_in = act[a, A_COMMAND]
            act_queue[a, head] = queue_in
            act[a, A_HEAD] = (head + 1) % n_delay
    for i in range(4):
        brakes[i, B_P], brakes[i, B_LIMIT] = brake_new[i, 0], brake_new[i, 1]
        brakes[i, B_ACTIVE], brakes[i, B_KAPPA] = brake_new[i, 2], brake_new[i, 3]
    return c


drop_stale_cache(_HERE, (_HERE.parent / "driveline" / "network_kernel.py",
                         _HERE.parent / "engine.py", _HERE.parent / "shift_control.py",
                         _HERE.parent / "brakes.py", _HERE.parent / "clutch_thermal.py"),
                 _cache_dir())
