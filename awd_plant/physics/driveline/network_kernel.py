"""One step of the driveline network, compiled with numba.

The method and its equations are :mod:`awd_plant.physics.driveline.network`'s (its module docstring
states them, with units and signs): the active-set iteration over the cached KKT operators,
the clutch state machine, the lossy-mesh modes, the explicit non-linear viscous terms and the
energy ledger. :class:`~awd_plant.physics.driveline.network.Network` builds the configurations (KKT
inverses) in Python and packs them into the ``cfg_*`` arrays; this module only evaluates them,
so that a 1 ms step costs a few microseconds instead of tens. When the iteration needs a
configuration not yet built, :func:`step_network` returns ``MISS`` without changing the
integrated state (speeds, observations, stuck/direction/modes, ledger, heat, sensed torques),
having written the wanted modes and locks into ``out[1:]`` (the packs' capacities and live
flags, pure functions of the commands, are already updated, as the retry updates them again);
the caller builds it and calls again (the step is deterministic, so the retry takes the same
path up to that point).

Nothing here allocates (vehicle_kernel.physics_steps, which inlines :func:`step_network`, and
:func:`step_network` itself are compiled without numba's runtime): no ``.copy()``,
``np.empty``/``np.zeros``, array-to-array slice assignment (:func:`copy_into` instead),
returned new arrays, or exception messages built at run time; a kernel a step calls is
``inline="always"`` (a compiled call to one with the runtime would leak what it allocates).
Compiling a step that breaks this fails with a typing error about returning arrays or "NRT
required but not enabled". tests/test_vehicle_kernel.py checks both rules.

Array layouts (the state arrays are shared with the Network, which keeps views of them):
    dims        ints: the ``DIMS`` sizes and offsets, then each clutch's sensed [row, shaft]
                (−1 unless its law is torque-sensing), then the speed-source rows
    eta         2 × n_perm: η_ab, η_ba of every row
    cl_par      n_clutch × [law (0 commanded, 1 constant, 2 torque-sensing), value (Pa; the
                preload for law 2), gain (Pa per N·m), threshold (Pa), kinetic N·m per Pa,
                static N·m per Pa, sensing lag (s), the pack's drag row among the damping
                observations (−1: none)]
    vc_par      n_viscous × [b1 … b5, non-linear (1/0)]
    cfg_dt      n_cfg: the step each configuration was built for (s)
    cfg_i       n_cfg × [m, key (mode of each lossy row, then 1/0 stuck of each clutch), lock
                row of each clutch (−1: none), lock row of each lossy mesh (−1: none)]
    cfg_f       n_cfg × (R + m_max) × (C + n_perm): rows 0…R−1 are [k_all | k_target] with
                rows ω⁺, λ (padded to m_max with zeros), the observations; then J_T (padded)
    flags       3 × n_clutch: stuck, live (engaged or stuck); the iteration's stuck
    cl_state    6 × n_clutch: pressure (Pa), kinetic and static capacity (N·m), direction of
                slip (±1), sensed torque (N·m), heat (J: the kinetic friction work and the
                viscous drag loss the ledger books for the pack, accumulated; the plant's
                pack temperature takes it from here)
    istate      [commands changed since the last step (1/0), ``end`` valid (1/0)]
    end         the observations at the end of the last step = this step's start
    scratch     [solution (R); kinetic clutch torques (n_clutch); viscous torques (n_viscous);
                the operand x (n + n_drive + n_clutch + n_viscous); the iteration's
                directions of slip (n_clutch)]
    iwork       ints: the iteration's modes (n_lossy), changes per clutch (n_clutch), flips
                per lossy mesh (n_lossy)
    ledger      [work of each source, actuator and speed source …, loss, numerical] (J)
    out         [configuration used or MISS, the wanted key when MISS …]
"""

from __future__ import annotations

import numpy as np
from numba import njit

MODE_N, MODE_A, MODE_B, MODE_S = 0, 1, 2, 3
MISS = -1
DIMS = ("n", "n_lossy", "n_clutch", "n_viscous", "n_drive", "m_max", "n_mean", "mean_ports",
        "mean_mesh_loss", "mean_drive", "mean_slip", "mean_damping", "n_damping", "mean_vc",
        "rel", "slip", "vc", "end_rel", "end_slip", "end_vc")
(N, N_LOSSY, N_CLUTCH, N_VISCOUS, N_DRIVE, M_MAX, N_MEAN, MEAN_PORTS, MEAN_MESH_LOSS, MEAN_DRIVE,
 MEAN_SLIP, MEAN_DAMPING, N_DAMPING, MEAN_VC, REL, SLIP, VC, END_REL, END_SLIP,
 END_VC) = range(len(DIMS))


@njit(cache=True, inline="always")
def copy_into(dst: np.ndarray, at: int, src: np.ndarray) -> None:
    """dst[at:at + len(src)] = src, as a loop: numba compiles a slice assignment between two
    arrays with a copy of the source for when they overlap, which needs its runtime (the
    physics step is compiled without it: vehicle_kernel.physics_steps). Refuses a copy that
    does not fit, as the slice assignment did (a loop would write past ``dst``)."""
    if at < 0 or at + src.shape[0] > dst.shape[0]:
        raise ValueError("copy_into: the destination is too short")
    for i in range(src.shape[0]):
        dst[at + i] = src[i]


@njit(cache=True, inline="always")
def update_springs(dt: float, omega_start: np.ndarray, omega: np.ndarray,
                   springs: np.ndarray, twist: np.ndarray, drive: np.ndarray) -> None:
    """After a step: each torsional spring's twist θ⁺ = θ + h·Δω̄ and its explicit torque for
    the next step, −k·θ⁺ on its drive slot (elements.TorsionalSpring; ``springs`` rows
    [a, b (−1: the housing), k, drive slot])."""
    for s in range(springs.shape[0]):
        a, b = int(springs[s, 0]), int(springs[s, 1])
        dw = omega_start[a] + omega[a]
        if b >= 0:
            dw -= omega_start[b] + omega[b]
        twist[s] += 0.5 * dt * dw
        drive[int(springs[s, 3])] = -springs[s, 2] * twist[s]


@njit(cache=True, inline="always")
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else -1.0


@njit(cache=True, inline="always")
def _capacities(dims: np.ndarray, cl_par: np.ndarray, sensed: np.ndarray, caps: np.ndarray,
                stuck: np.ndarray, live: np.ndarray, dirty: bool) -> None:
    """Pressure of each pack from its law, its capacities, and which packs are live (can
    transmit torque this step: engaged or stuck). Commanded and constant packs change only
    with a command (``dirty``); torque-sensing ones every step."""
    any_updated = False
    for i in range(dims[N_CLUTCH]):
        law = int(cl_par[i, 0])
        if not dirty and law != 2:
            continue
        p = cl_par[i, 1] if law != 2 else cl_par[i, 1] + cl_par[i, 2] * abs(sensed[i])
        engaged = p >= cl_par[i, 3] and p > 0.0
        caps[0, i] = p
        caps[1, i] = cl_par[i, 4] * p if engaged else 0.0
        caps[2, i] = cl_par[i, 5] * p if engaged else 0.0
        any_updated = True
    if any_updated:
        for i in range(dims[N_CLUTCH]):
            live[i] = caps[2, i] > 0.0 or stuck[i]


@njit(cache=True, inline="always")
def _find_config(dt: float, modes: np.ndarray, stuck: np.ndarray, cfg_dt: np.ndarray,
                 cfg_key: np.ndarray) -> int:
    n_l = modes.shape[0]
    for c in range(cfg_dt.shape[0]):
        if cfg_dt[c] != dt:
            continue
        same = True
        for k in range(n_l):
            if cfg_key[c, k] != modes[k]:
                same = False
                break
        if same:
            for i in range(stuck.shape[0]):
                if cfg_key[c, n_l + i] != (1 if stuck[i] else 0):
                    same = False
                    break
        if same:
            return c
    return MISS


@njit(cache=True, inline="always")
def _update_clutches(dims: np.ndarray, c: int, sol: np.ndarray, dt: float, tol: float,
                     caps: np.ndarray, live: np.ndarray, stuck: np.ndarray,
                     direction: np.ndarray, changes: np.ndarray, cfg_lock: np.ndarray) -> bool:
    """A slipping pack whose slip reaches or crosses zero is re-solved stuck; a stuck one whose
    torque exceeds the static capacity slips in that torque's direction (≤ 2 changes each)."""
    n, m_max, n_cl = dims[N], dims[M_MAX], dims[N_CLUTCH]
    obs = n + m_max
    slip0 = obs + dims[SLIP]
    # a stuck pack that still slips contradicts the other rows (a rig forcing a speed
    # difference): release the one that slips most, in its direction of slip
    worst, worst_slip = -1, 1e-12
    for i in range(n_cl):
        s = sol[slip0 + i]
        if stuck[i] and changes[i] < 2 and abs(s) > abs(worst_slip):
            worst, worst_slip = i, s
    if worst >= 0 and abs(worst_slip) > 10.0 * tol:
        stuck[worst] = False
        direction[worst] = _sign(worst_slip)
        changes[worst] += 1
        return True
    changed = False
    for i in range(n_cl):
        if not live[i] or changes[i] >= 2:
            continue
        sta = caps[2, i]
        if stuck[i]:
            pos = cfg_lock[c, i]
            torque = 0.0 if pos < 0 else sol[n + pos] / dt
            if abs(torque) > sta:
                stuck[i] = False
                direction[i] = _sign(torque)
                changes[i] += 1
                changed = True
        elif sta > 0.0 and sol[slip0 + i] * direction[i] <= 0.0:
            stuck[i] = True  # stays live: it is engaged
            changes[i] += 1
            changed = True
    return changed


@njit(cache=True, inline="always")
def _stuck_mesh_mode(k: int, c: int, sol: np.ndarray, n: int, rel: float, q_a: float,
                     tol: float, eta_ab: np.ndarray, eta_ba: np.ndarray,
                     cfg_mlock: np.ndarray) -> int:
    """A stuck mesh stays stuck while its lock holds and its port efforts e_a = F + G,
    e_b = F (F the mesh force, G the lock's) keep e_b/e_a within [η_ab, 1/η_ba]."""
    if abs(rel) > 1e-12 and abs(rel) > tol:
        return MODE_A if q_a > 0.0 else MODE_B  # the lock contradicts the other rows
    pos = cfg_mlock[c, k]
    e_b = sol[n + k]
    e_a = e_b + (sol[n + pos] if pos >= 0 else 0.0)
    sign = 1.0 if e_a + e_b >= 0.0 else -1.0
    if sign * e_b < eta_ab[k] * sign * e_a:
        return MODE_A  # port a overpowers what friction can hold: it drives
    if sign * e_a < eta_ba[k] * sign * e_b:
        return MODE_B
    return MODE_S


@njit(cache=True, inline="always")
def _update_meshes(dims: np.ndarray, c: int, sol: np.ndarray, eps: float, tol: float,
                   modes: np.ndarray, flips: np.ndarray, start: np.ndarray,
                   eta_ab: np.ndarray, eta_ba: np.ndarray, cfg_mlock: np.ndarray) -> bool:
    """Keep each lossy mesh's mode while the power it assumes flows that way; when neither
    direction holds, lock it if its relative motion stops within the step (else no power)."""
    n, n_l = dims[N], dims[N_LOSSY]
    obs = n + dims[M_MAX]
    changed = False
    for k in range(n_l):
        if flips[k] > 3:
            continue
        mode = modes[k]
        rel = sol[obs + dims[REL] + k]  # port a relative speed at the end of the step
        lam = sol[n + k]
        q_a = sol[obs + dims[MEAN_PORTS] + k] * lam  # energy given by port a, at ω̄
        q_b = sol[obs + dims[MEAN_PORTS] + n_l + k] * lam
        if mode == MODE_S:
            new = _stuck_mesh_mode(k, c, sol, n, rel, q_a, tol, eta_ab, eta_ba, cfg_mlock)
        elif mode == MODE_A:
            new = mode if q_b <= 0.0 else (MODE_B if q_b > eps else MODE_N)
        elif mode == MODE_B:
            new = mode if q_a <= 0.0 else (MODE_A if q_a > eps else MODE_N)
        else:
            new = MODE_A if q_a > eps else (MODE_B if q_b > eps else MODE_N)
        if new == mode:
            continue
        if MODE_A <= mode <= MODE_B and MODE_A <= new <= MODE_B and flips[k] >= 1:
            rel0 = start[dims[END_REL] + k]
            crossing = rel0 * rel <= 0.0 or abs(rel0) <= tol
            new = MODE_S if crossing else MODE_N
        flips[k] += 1
        modes[k] = new
        changed = True
    return changed


@njit(cache=True, inline="always")
def _commit(dims: np.ndarray, c: int, sol: np.ndarray, dt: float, omega: np.ndarray,
            drive: np.ndarray, start: np.ndarray, stuck: np.ndarray, direction: np.ndarray,
            live: np.ndarray, cl_torque: np.ndarray, vc_torque: np.ndarray,
            vc_par: np.ndarray, target_rows: np.ndarray, jc_perm: np.ndarray,
            cl_par: np.ndarray, cl_sense: np.ndarray, sensed: np.ndarray,
            cfg_jt: np.ndarray, cfg_lock: np.ndarray, cfg_mlock: np.ndarray,
            work: np.ndarray, acc: np.ndarray, heat: np.ndarray) -> None:
    """Book the step's work and losses at ω̄ (network.py's module docstring) and advance the
    torque-sensing packs' sensed torque."""
    n, n_l, n_cl, n_d = dims[N], dims[N_LOSSY], dims[N_CLUTCH], dims[N_DRIVE]
    obs = n + dims[M_MAX]
    for i in range(n_cl):
        if int(cl_par[i, 0]) == 2:
            row, shaft = cl_sense[i, 0], cl_sense[i, 1]
            measured = -cfg_jt[c, row, shaft] * sol[n + row] / dt
            lag = cl_par[i, 6]
            alpha = 1.0 if lag <= 0.0 else dt / (lag + dt)
            sensed[i] += alpha * (measured - sensed[i])
    for j in range(n_d):
        work[j] += dt * sol[obs + dims[MEAN_DRIVE] + j] * drive[j]
    for t in range(target_rows.shape[0]):
        row = target_rows[t]
        power = 0.0
        for s in range(n):
            power += jc_perm[row, s] * 0.5 * (omega[s] + sol[s])
        work[n_d + t] -= sol[n + row] * power
    loss = 0.0
    for d in range(dims[N_DAMPING]):  # shaft, pack and viscous drag
        v = sol[obs + dims[MEAN_DAMPING] + d]
        loss += dt * v * v
    numerical = 0.0
    for k in range(n_l):
        loss += sol[n + k] * sol[obs + dims[MEAN_MESH_LOSS] + k]
        pos = cfg_mlock[c, k]
        if pos >= 0:
            numerical += sol[n + pos] * sol[obs + dims[MEAN_PORTS] + k]
    for i in range(n_cl):
        slip_mean = sol[obs + dims[MEAN_SLIP] + i]
        if live[i]:
            # Slipping packs: kinetic torque × mean slip (0 for stuck ones). A pack whose
            # slip reversed within the step (it failed to lock at the crossing) applied the
            # new direction's torque to the whole step: that work is the discrete event's,
            # booked with the numerical terms as lock-ups are.
            friction = dt * cl_torque[i] * slip_mean
            if not stuck[i] and direction[i] * start[dims[END_SLIP] + i] < 0.0:
                numerical += friction
            else:
                loss += friction
                heat[i] += friction
        pos = cfg_lock[c, i]
        if pos >= 0:
            numerical += sol[n + pos] * slip_mean
    for i in range(n_cl):  # the pack's viscous drag heats it too
        d = int(cl_par[i, 7])
        if d >= 0:
            v = sol[obs + dims[MEAN_DAMPING] + d]
            heat[i] += dt * v * v
    for k in range(dims[N_VISCOUS]):
        if vc_par[k, 5] != 0.0:
            loss += dt * vc_torque[k] * sol[obs + dims[MEAN_VC] + k]
    acc[0] += loss
    acc[1] += numerical


@njit(cache=True, inline="always")
def _product(f: np.ndarray, x: np.ndarray, n_x: int, targets: np.ndarray,
             target_rows: np.ndarray, first: int, last: int, sol: np.ndarray) -> None:
    """sol[r] = f[r, :n_x]·x + Σ f[r, n_x + row]·targets[row] for rows first…last−1: x's
    terms eight rows at a time, then the speed sources' terms row by row. Each row's sum takes
    its terms in the order of its dot product (the same result bit for bit), and the eight
    independent sums do not wait on one another (a sum alone waits an addition's latency per
    term)."""
    r = first
    while r + 8 <= last:
        v0 = v1 = v2 = v3 = v4 = v5 = v6 = v7 = 0.0
        for j in range(n_x):
            xj = x[j]
            v0 += f[r, j] * xj
            v1 += f[r + 1, j] * xj
            v2 += f[r + 2, j] * xj
            v3 += f[r + 3, j] * xj
            v4 += f[r + 4, j] * xj
            v5 += f[r + 5, j] * xj
            v6 += f[r + 6, j] * xj
            v7 += f[r + 7, j] * xj
        sol[r], sol[r + 1], sol[r + 2], sol[r + 3] = v0, v1, v2, v3
        sol[r + 4], sol[r + 5], sol[r + 6], sol[r + 7] = v4, v5, v6, v7
        r += 8
    for rest in range(r, last):
        v = 0.0
        for j in range(n_x):
            v += f[rest, j] * x[j]
        sol[rest] = v
    for row in target_rows:  # after x's terms, in their order: as in each row's dot product
        j, tj = n_x + row, targets[row]
        for r in range(first, last):
            sol[r] += f[r, j] * tj


# inlined into vehicle_kernel.physics_steps; called alone (Network.step) without numba's runtime
# too: it allocates nothing
@njit(cache=True, inline="always", _nrt=False)
def step_network(dt: float, eps: float, omega: np.ndarray, omega_start: np.ndarray,
                 drive: np.ndarray, targets: np.ndarray, end: np.ndarray, dims: np.ndarray,
                 eta: np.ndarray, cl_par: np.ndarray, vc_par: np.ndarray,
                 jc_perm: np.ndarray, cfg_dt: np.ndarray, cfg_i: np.ndarray,
                 cfg_f: np.ndarray, flags: np.ndarray, cl_state: np.ndarray,
                 modes: np.ndarray, istate: np.ndarray, scratch: np.ndarray,
                 iwork: np.ndarray, ledger: np.ndarray, out: np.ndarray) -> int:
    """Advance by dt: ω and the state arrays get their new values, ``scratch`` the solution,
    ``ledger`` the step's work and losses. Returns the configuration used (≥ 0), or ``MISS``
    with the integrated state unchanged and the wanted key in ``out[1:]`` (module docstring).
    Allocates nothing: its working
    copies are in ``scratch``, ``flags`` and ``iwork``, so that vehicle_kernel.physics_steps
    compiles without numba's runtime."""
    n, n_l, n_cl, n_vc, n_d = dims[N], dims[N_LOSSY], dims[N_CLUTCH], dims[N_VISCOUS], \
        dims[N_DRIVE]
    n_key = n_l + n_cl
    m_max = dims[M_MAX]
    sense = dims[len(DIMS):len(DIMS) + 2 * n_cl].reshape(n_cl, 2)
    target_rows = dims[len(DIMS) + 2 * n_cl:]
    rows = cfg_f.shape[1] - dims[M_MAX]
    n_x = n + n_d + n_cl + n_vc
    sol = scratch[:rows]
    cl_torque = scratch[rows:rows + n_cl]
    vc_torque = scratch[rows + n_cl:rows + n_cl + n_vc]
    x = scratch[rows + n_cl + n_vc:rows + n_cl + n_vc + n_x]
    dir_l = scratch[rows + n_cl + n_vc + n_x:rows + n_cl + n_vc + n_x + n_cl]
    stuck, live, stuck_l = flags[0], flags[1], flags[2]
    modes_l, changes, flips = iwork[:n_l], iwork[n_l:n_l + n_cl], iwork[n_l + n_cl:2 * n_l + n_cl]
    if (scratch.shape[0] != rows + 2 * n_cl + n_vc + n_x or iwork.shape[0] != 2 * n_l + n_cl
            or flags.shape[0] != 3):
        raise ValueError("step_network: scratch, iwork or flags not of the network's sizes")
    caps, direction, sensed, heat = cl_state[:3], cl_state[3], cl_state[4], cl_state[5]
    cfg_key = cfg_i[:, 1:1 + n_key]
    cfg_lock = cfg_i[:, 1 + n_key:1 + n_key + n_cl]
    cfg_mlock = cfg_i[:, 1 + n_key + n_cl:]
    work, acc = ledger[:ledger.shape[0] - 2], ledger[ledger.shape[0] - 2:]
    start = end
    _capacities(dims, cl_par, sensed, caps, stuck, live, istate[0] != 0)
    # the iteration works on copies, so that a MISS leaves the state as it was
    copy_into(stuck_l, 0, stuck)
    copy_into(dir_l, 0, direction)
    copy_into(modes_l, 0, modes)
    changes[:] = 0
    for i in range(n_cl):
        s = start[dims[END_SLIP] + i]
        if live[i] and not stuck_l[i] and s != 0.0:
            dir_l[i] = _sign(s)
    # explicit non-linear viscous torques at the slips of the step's start
    n_nonlinear = 0
    for k in range(n_vc):
        vc_torque[k] = 0.0
        if vc_par[k, 5] != 0.0:
            n_nonlinear += 1
            dw = start[dims[END_VC] + k]
            s = 1.0 if dw >= 0.0 else -1.0
            vc_torque[k] = (s * vc_par[k, 1] * dw * dw + vc_par[k, 2] * dw ** 3
                            + s * vc_par[k, 3] * dw ** 4 + vc_par[k, 4] * dw ** 5)
    flips[:] = 0
    tol = 0.0  # what counts as zero relative speed: rounding on the largest shaft speed
    for s in range(n):
        tol = max(tol, abs(omega[s]))
    tol = 1e-9 * (1.0 + tol)
    copy_into(x, 0, omega)
    copy_into(x, n, drive)
    obs = n + dims[M_MAX]
    # Every iteration that changes something uses up one unit of a finite budget (two
    # changes per clutch, four flips per mesh, one drop per viscous term), so this many
    # iterations always reach a consistent set.
    c = MISS
    for _ in range(2 * n_cl + 4 * n_l + n_nonlinear + 2):
        for i in range(n_cl):
            cl_torque[i] = caps[1, i] * dir_l[i] if live[i] and not stuck_l[i] else 0.0
        copy_into(x, n + n_d, cl_torque)
        copy_into(x, n + n_d + n_cl, vc_torque)
        c = _find_config(dt, modes_l, stuck_l, cfg_dt, cfg_key)
        if c == MISS:
            out[0] = MISS
            copy_into(out, 1, modes_l)
            for i in range(n_cl):
                out[1 + n_l + i] = 1 if stuck_l[i] else 0
            return MISS
        f = cfg_f[c]
        m = cfg_i[c, 0]
        _product(f, x, n_x, targets, target_rows, 0, n + m, sol)
        sol[n + m:n + m_max] = 0.0  # λ's padding
        _product(f, x, n_x, targets, target_rows, n + m_max, rows, sol)
        changed = False
        if n_cl:
            changed = _update_clutches(dims, c, sol, dt, tol, caps, live, stuck_l, dir_l,
                                       changes, cfg_lock)
        if n_l:
            changed |= _update_meshes(dims, c, sol, eps, tol, modes_l, flips, start, eta[0],
                                      eta[1], cfg_mlock)
        for k in range(n_vc):
            # a non-linear term whose slip reverses within the step would do negative work;
            # near Δω = 0 it is O(Δω²), so it is dropped for that step
            if vc_torque[k] != 0.0 and start[dims[END_VC] + k] * sol[obs + dims[VC] + k] < 0.0:
                vc_torque[k] = 0.0
                changed = True
        if not changed:
            break
    copy_into(stuck, 0, stuck_l)
    copy_into(direction, 0, dir_l)
    copy_into(modes, 0, modes_l)
    _commit(dims, c, sol, dt, omega, drive, start, stuck, direction, live, cl_torque,
            vc_torque, vc_par, target_rows, jc_perm, cl_par, sense, sensed,
            cfg_f[:, rows:, :n], cfg_lock, cfg_mlock, work, acc, heat)
    copy_into(omega_start, 0, omega)
    copy_into(omega, 0, sol[:n])
    copy_into(end, 0, sol[obs + dims[N_MEAN]:])
    istate[0], istate[1] = 0, 1
    out[0] = c
    return c
