"""The driveline engine: one Lagrange-multiplier solver for every layout (seed 000 §2.3).

State: shaft speeds ω (rad/s). Each step of length h solves, at the velocity level,

    [ J + h/2·D   J_Tᵀ ] [ ω⁺ ]   [ (J − h/2·D)·ω + h·T ]
    [ J_C         0    ] [ λ  ] = [ v                   ]

J: diagonal inertias (kg·m²); D: constant damping matrix (shaft drag, the linear term of
viscous couplings, clutch viscous drag; trapezoidal, so its dissipation is h·ω̄ᵀDω̄ ≥ 0);
T: explicit torques (sources, actuators, kinetic clutch torque, non-linear viscous terms);
J_C: active constraint rows (meshes, joints, speed sources, stuck clutches); v: their
right-hand side (speed-source targets at the end of the step, 0 otherwise); λ = h·F, the
impulses of the multipliers F (mesh forces; a stuck clutch's F is its transmitted torque).
J_T = J_C for loss-free rows; a lossy row scales its driven port by η (elements.py).

Because the constraints are imposed on ω⁺ itself they never drift. Multiplying the first
block row by the step's mean speed ω̄ = (ω + ω⁺)/2 gives the kinetic energy change exactly:

    ΔE_k = h·Tᵀω̄ − h·ω̄ᵀDω̄ − λᵀJ_T·ω̄,

which is how the energy ledger counts work and losses, so the balance closes to rounding.
The work of a torque held over the step is h·T·ω̄ (exact for a constant torque). The losses
are sign-definite: h·ω̄ᵀDω̄, the mesh losses λ(J_T − J_C)ω̄ (≥ 0 by the mode rules below) and
kinetic clutch torque × mean slip. ``numerical`` in the ledger collects the discrete events
that a step cannot resolve in time: the work λ·(row·ω̄) of a lock row in the step that locks it
(the impulsive lock-up of a discrete clutch, half the slip it removes) and the friction work of
a pack whose slip reverses within one step.

Discrete state, resolved per step by an active-set iteration on cached KKT inverses:

* each lossy mesh is in mode A (port a drives), B (port b drives), S (stuck: its relative
  motion locked, as Modelica's LossyGear) or N (no power through it, loss-free). A mode is
  kept while the power it assumes flows the right way; otherwise the mesh flips. When
  neither A nor B is consistent, the mesh is S if its relative speed reaches zero in the step
  (a Torsen or lossy differential whose torque bias is within its TBR locks, thesis eq. 2-7)
  and N otherwise (a torque reversal at speed). S is kept while the efforts of its two ports,
  e_b/e_a, stay within [η_ab, 1/η_ba]. So the driving side never chatters and every loss is
  ≥ 0.
* each clutch is stuck (a row, valid while |F| ≤ static capacity) or slipping with a
  direction (kinetic torque applied). A slipping clutch whose slip reaches or crosses zero
  within the step is re-solved stuck; a stuck one whose torque exceeds the static capacity is
  re-solved slipping in the direction of that torque. At most two changes per clutch per step.
  A stuck clutch whose row is implied by the other active rows (the second pack of a locked
  ZF differential) adds no row and carries no torque while the others hold; a lock that
  contradicts the other rows (a rig forcing a speed difference) is released.

The discrete configurations are few, so the KKT inverse of each is computed once and cached,
folded with every projection of the speeds that the checks and the ledger need: a step is one
matrix-vector product and some scalar logic. That step (the iteration, the state machines and
the ledger) is compiled (network_kernel.py); this class builds the configurations, packs them
for the kernel on first use, and answers the queries from what the kernel left.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .elements import (
    ActuatorPressure,
    Clutch,
    ConstantPressure,
    ConstraintRow,
    Layout,
    SpeedSource,
    TorqueActuator,
    TorqueSensingPressure,
    TorqueSource,
    TorsionalSpring,
    ViscousCoupling,
)
from .layout import LayoutError, layout_from_dict, load_layout
from .network_kernel import DIMS, MISS, MODE_A, MODE_B, MODE_N, MODE_S, step_network, update_springs
from .redundancy import find_redundant_rows


@dataclass(frozen=True)
class EnergyLedger:
    """Energies since the last reset, in J (a snapshot; ``Network.ledger`` makes a new one).

    ``input``: net work done on the network by each source, actuator and speed source, summed
    over those whose net is positive; ``output``: the net work taken out by the others (the
    rig's speed-held outputs, a vehicle's wheel loads);
    ``loss``: dissipated in meshes, clutches, couplings and drag (every term ≥ 0 each step);
    ``numerical``: dissipated by the implicit step itself, Σ ½(ω⁺ − ω)ᵀJ(ω⁺ − ω) ≥ 0;
    ``kinetic`` / ``kinetic_initial``: Σ ½Jω² now and at the reset.
    """

    input: float
    output: float
    loss: float
    numerical: float
    kinetic: float
    kinetic_initial: float

    @property
    def residual(self) -> float:
        """input − output − loss − numerical − ΔE_k: zero for a consistent integration."""
        return (self.input - self.output - self.loss - self.numerical
                - (self.kinetic - self.kinetic_initial))

    @property
    def relative_residual(self) -> float:
        scale = max(self.input, self.output, self.loss, self.kinetic, self.kinetic_initial,
                    1e-300)
        return abs(self.residual) / scale


@dataclass(frozen=True)
class ClutchStatus:
    """A clutch's state after the last step. Torque is transmitted from shaft a to shaft b."""

    state: str  # "stuck" | "slipping" | "open"
    slip: float  # ω_a − ω_b, rad/s
    torque: float  # N·m
    pressure: float  # Pa
    capacity_kinetic: float  # N·m
    capacity_static: float  # N·m


@dataclass
class _Config:
    """Cached solution operators for one discrete configuration (modes, locks, dt).

    ``k_all @ x (+ k_target @ v)``, with x = [ω; drive values u; kinetic clutch torques;
    non-linear viscous torques] (T = D_uᵀu − C_clᵀτ_cl − C_vcᵀτ_vc), gives in one product
    ω⁺ (n), λ (m), then the observations of :class:`_Obs`: means over the step (at ω̄) and
    end values (at ω⁺).
    """

    k_all: np.ndarray  # (n + m + n_obs, n + n_drive + n_clutch + n_viscous)
    k_target: np.ndarray  # (n + m + n_obs, n_perm)
    jt: np.ndarray  # (m, n) J_T of the active rows
    lock_pos: dict[int, int]  # clutch index → position of its row among the active rows
    mesh_lock_pos: dict[int, int]  # stuck lossy mesh (index in _lossy) → its lock row
    mesh_loss: np.ndarray  # (n_lossy, n): λ_k · (row k · ω̄) is lossy row k's loss (J)
    m: int


@dataclass(frozen=True)
class _Obs:
    """Where each observation sits in the block after ω⁺ and λ. ``mean_*`` are at ω̄, the
    rest at ω⁺ (and, kept from the last step, at the next step's start)."""

    mean_ports: slice  # port a, then port b · ω̄ of every lossy row (power-flow checks)
    mean_mesh_loss: slice  # the configuration's mesh loss rows · ω̄
    mean_drive: slice  # source and actuator directions · ω̄ (their work)
    mean_slip: slice  # clutch slips at ω̄
    mean_damping: slice  # √c-weighted drag rows · ω̄: the damping loss is h·|·|²
    mean_vc: slice  # viscous coupling slips at ω̄
    rel: slice  # port a · ω⁺ of every lossy row (locking checks)
    slip: slice  # clutch slips at ω⁺
    vc: slice  # viscous coupling slips at ω⁺


@dataclass
class _Step:
    """What the last step produced, kept for queries (powers and losses are derived on
    demand from these, so a step books only the ledger's totals)."""

    dt: float = 0.0
    lam: np.ndarray | None = None
    config: _Config | None = None
    omega: np.ndarray | None = None
    omega_start: np.ndarray | None = None  # the speeds at the start of the step
    cl_torque: np.ndarray | None = None  # kinetic torque of the slipping clutches
    vc_torque: np.ndarray | None = None  # explicit non-linear viscous torques


class Network:
    """A driveline layout, solved step by step. Pure Python + numpy, no ROS.

    >>> net = Network.from_file("config/drivelines/haldex.yaml")
    >>> net.set_command("haldex", 3e5)        # ECU-commanded actuators (Pa or N·m)
    >>> net.set_speeds({"input": 30.0})       # the rest follows the constraints
    >>> net.step(1e-3)
    >>> net.speed("rear"), net.clutch("coupling").torque
    """

    def __init__(self, layout: Layout, power_threshold: float = 1e-6) -> None:
        self.layout = layout
        self.power_threshold = power_threshold
        self.shaft_names = [s.name for s in layout.shafts]
        self._index = {name: i for i, name in enumerate(self.shaft_names)}
        self._n = len(self.shaft_names)
        self._inertia = np.array([s.inertia for s in layout.shafts])
        self.omega = np.array([s.speed for s in layout.shafts], dtype=float)
        self.time = 0.0
        self._elements = {e.name: e for e in layout.elements}

        self._build_rows()
        self._build_couplings()

        self._config_of: dict[tuple, int] = {}  # (dt, modes, locks) → index
        self._config_list: list[_Config] = []
        self._last_step = _Step()
        self._pending: tuple[int, float] | None = None
        self.commands: dict[str, float] = {a.name: a.default for a in layout.actuators.values()}
        if layout.default_mode is not None:
            self.set_mode(layout.default_mode)
        self._refresh_commands()
        self.reset_ledger()

    # --- construction -----------------------------------------------------------------

    @classmethod
    def from_file(cls, path: str | Path, **kwargs: float) -> Network:
        return cls(load_layout(path), **kwargs)

    @classmethod
    def from_dict(cls, data: dict, source: str = "<dict>", **kwargs: float) -> Network:
        return cls(layout_from_dict(data, source=source), **kwargs)

    def _vector(self, port: dict[str, float]) -> np.ndarray:
        v = np.zeros(self._n)
        for shaft, coef in port.items():
            v[self._index[shaft]] += coef
        return v

    def _pair(self, a: str, b: str | None) -> np.ndarray:
        """e_a − e_b (b = None: the housing)."""
        v = np.zeros(self._n)
        v[self._index[a]] += 1.0
        if b is not None:
            v[self._index[b]] -= 1.0
        return v

    def _matrix(self, vectors: list[np.ndarray]) -> np.ndarray:
        return np.array(vectors, dtype=float).reshape(len(vectors), self._n)

    def _build_rows(self) -> None:
        rows: list[ConstraintRow] = []
        for e in self.layout.elements:
            if hasattr(e, "rows"):
                rows.extend(e.rows())
        self._check_rank(rows)
        # lossy rows first, so that their multipliers are a slice of the solution
        rows.sort(key=lambda r: not r.lossy)
        self._rows = rows
        self._n_perm = len(rows)
        self._ca = self._matrix([self._vector(r.port_a) for r in rows])
        self._cb = self._matrix([self._vector(r.port_b) for r in rows])
        self._jc_perm = self._ca + self._cb
        self._eta = np.array([[r.eta_ab for r in rows], [r.eta_ba for r in rows]]).reshape(2, -1)
        self._eta_ab, self._eta_ba = self._eta  # views
        self._lossy = [i for i, r in enumerate(rows) if r.lossy]  # = range(n_lossy)
        self._n_lossy = n_l = len(self._lossy)
        self._lossy_cab = np.vstack([self._ca[:n_l], self._cb[:n_l]])
        self._modes = np.full(len(self._lossy), MODE_N, dtype=np.int64)  # per lossy row
        self._lossy_pos = {row: k for k, row in enumerate(self._lossy)}
        self._target_row = {r.target: i for i, r in enumerate(rows) if r.target is not None}
        self._target_rows = list(self._target_row.values())
        self._targets = np.zeros(len(rows))
        for e in self.layout.elements:
            if isinstance(e, SpeedSource):
                self._targets[self._target_row[e.input]] = e.value
        self._row_of_element = {r.element: i for i, r in enumerate(rows)}

    def _build_couplings(self) -> None:
        layout = self.layout
        self._damping = np.diag([s.damping for s in layout.shafts]).astype(float)
        self._clutches = [e for e in layout.elements if isinstance(e, Clutch)]
        self._clutch_index = {c.name: i for i, c in enumerate(self._clutches)}
        # clutch_slips_torques' rows, by the names asked
        self._clutch_queries: dict[tuple[str, ...], list[tuple[int, int, int]]] = {}
        self._cl = self._matrix([self._pair(c.a, c.b) for c in self._clutches])
        n_cl = len(self._clutches)
        # stuck; engaged or stuck; the kernel's working copy of stuck
        self._flags = np.zeros((3, n_cl), dtype=bool)
        self._stuck, self._live_mask = self._flags[0], self._flags[1]  # views
        self._cl_state = np.zeros((6, n_cl))  # views below and in the kernel's docstring
        self._pressure, self._cap_kin, self._cap_sta, self._direction, self._sensed, \
            self._heat = self._cl_state
        # a force-commanded pack's pressure is F/A; a pressure-commanded one's is its command
        self._per_command = [
            1.0 / c.friction.piston_area
            if isinstance(c.pressure, ActuatorPressure)
            and layout.actuators[c.pressure.actuator].kind == "force" else 1.0
            for c in self._clutches]
        self._cl_drag = np.array([c.friction.viscous_drag for c in self._clutches])
        self._drag_list = self._cl_drag.tolist()  # the same, as floats for the frame's queries
        for i in range(n_cl):
            self._damping += self._cl_drag[i] * np.outer(self._cl[i], self._cl[i])
        self._viscous = [e for e in layout.elements if isinstance(e, ViscousCoupling)]
        self._vc = self._matrix([self._pair(v.a, v.b) for v in self._viscous])
        self._vc_b1 = np.array([v.coefficients[0] for v in self._viscous])
        for i in range(len(self._viscous)):
            self._damping += self._vc_b1[i] * np.outer(self._vc[i], self._vc[i])
        self._sources = [e for e in layout.elements if isinstance(e, TorqueSource)]
        self._source_input = {s.input: i for i, s in enumerate(self._sources)}
        self._source_dir = self._matrix([self._pair(s.shaft, None) for s in self._sources])
        self._tactuators = [e for e in layout.elements if isinstance(e, TorqueActuator)]
        # what each actuator drives: its torque actuators and its packs (set_command)
        self._command_uses = {
            name: ([i for i, e in enumerate(self._tactuators) if e.actuator == name],
                   [i for i, c in enumerate(self._clutches)
                    if isinstance(c.pressure, ActuatorPressure) and c.pressure.actuator == name])
            for name in layout.actuators}
        self._tact_dir = self._matrix([e.gain * self._pair(e.a, e.b) for e in self._tactuators])
        # torsional springs (elements.TorsionalSpring): the explicit −k·θ on a drive value
        # each, their damping c in D, and k in the step's implicit part (_build_config)
        self._springs = [e for e in layout.elements if isinstance(e, TorsionalSpring)]
        spring_dir = self._matrix([self._pair(e.a, e.b) for e in self._springs])
        self._spring_k = sum((e.stiffness * np.outer(d, d)
                              for e, d in zip(self._springs, spring_dir, strict=True)),
                             np.zeros((self._n, self._n)))
        for e, d in zip(self._springs, spring_dir, strict=True):
            self._damping += e.damping * np.outer(d, d)
        self._spring_damping = np.array([e.damping for e in self._springs], dtype=float)
        # one array of what drives the network: torque sources, actuator commands, springs
        n_src, n_tact = len(self._sources), len(self._tactuators)
        self._drive_value = np.array([s.value for s in self._sources]
                                     + [0.0] * (n_tact + len(self._springs)), dtype=float)
        self._source_value = self._drive_value[:n_src]  # views
        self._tact_value = self._drive_value[n_src:n_src + n_tact]
        self._drive_dir = np.vstack([self._source_dir, self._tact_dir, spring_dir])
        # update_springs' table: [a, b (−1: housing), k, drive slot]; the twists θ (rad)
        self.springs = np.array([[self._index[e.a], -1 if e.b is None else self._index[e.b],
                                  e.stiffness, n_src + n_tact + k]
                                 for k, e in enumerate(self._springs)]).reshape(-1, 4)
        self.twist = np.zeros(len(self._springs))
        self._spring_slots = slice(n_src + n_tact, n_src + n_tact + len(self._springs))
        # D = Σ c·d·dᵀ over drag rows d (shafts, packs, viscous b1): h·ω̄ᵀDω̄ = h·Σ(√c·d·ω̄)²
        drag = ([(f"{sh.name}.drag", sh.damping, self._pair(sh.name, None))
                 for sh in layout.shafts if sh.damping > 0.0]
                + [(c.name, c.friction.viscous_drag, self._cl[i])
                   for i, c in enumerate(self._clutches) if c.friction.viscous_drag > 0.0]
                + [(v.name, v.coefficients[0], self._vc[i])
                   for i, v in enumerate(self._viscous) if v.coefficients[0] > 0.0]
                + [(e.name, e.damping, d) for e, d in zip(self._springs, spring_dir,
                                                           strict=True) if e.damping > 0.0])
        self._drag_names = [name for name, _, _ in drag]
        self._drag_rows = self._matrix([np.sqrt(c) * d for _, c, d in drag])
        n_l = len(self._lossy)
        self._mean_rows = np.vstack([self._lossy_cab.reshape(-1, self._n),
                                     np.zeros((n_l, self._n)),  # the config's mesh loss rows
                                     self._drive_dir, self._cl, self._drag_rows, self._vc])
        self._end_rows = np.vstack([self._lossy_cab[:n_l].reshape(-1, self._n),
                                    self._cl, self._vc])
        sizes = [2 * n_l, n_l, len(self._drive_dir), len(self._clutches), len(drag),
                 len(self._viscous), n_l, len(self._clutches), len(self._viscous)]
        ends = np.cumsum(sizes).tolist()
        self._obs = _Obs(*(slice(e - k, e) for e, k in zip(ends, sizes, strict=True)))
        self._n_mean = ends[5]
        o = self._obs
        self._end_rel, self._end_slip, self._end_vc = (
            slice(p.start - self._n_mean, p.stop - self._n_mean) for p in (o.rel, o.slip, o.vc))
        self._build_kernel_data()

    def _build_kernel_data(self) -> None:
        """The flat arrays network_kernel.step_network works on (layouts in its docstring)."""
        o, n_cl, n_l, n = self._obs, len(self._clutches), self._n_lossy, self._n
        self._m_max = self._n_perm + n_cl + n_l  # every row, lock and mesh lock active
        dims = {"n": n, "n_lossy": n_l, "n_clutch": n_cl, "n_viscous": len(self._viscous),
                "n_drive": len(self._drive_value), "m_max": self._m_max,
                "n_mean": self._n_mean, "mean_ports": o.mean_ports.start,
                "mean_mesh_loss": o.mean_mesh_loss.start, "mean_drive": o.mean_drive.start,
                "mean_slip": o.mean_slip.start, "mean_damping": o.mean_damping.start,
                "n_damping": o.mean_damping.stop - o.mean_damping.start,
                "mean_vc": o.mean_vc.start, "rel": o.rel.start, "slip": o.slip.start,
                "vc": o.vc.start, "end_rel": self._end_rel.start,
                "end_slip": self._end_slip.start, "end_vc": self._end_vc.start}
        sense = np.full((n_cl, 2), -1, dtype=np.int64)
        self._cl_par = np.zeros((n_cl, 8))
        # column 7: the pack's drag row among the damping observations, −1 for none
        self._cl_par[:, 7] = -1.0
        for d, name in enumerate(self._drag_names):
            if name in self._clutch_index:
                self._cl_par[self._clutch_index[name], 7] = d
        for i, c in enumerate(self._clutches):
            f, law = c.friction, c.pressure
            kin, sta = f.capacity_per_pascal()
            self._cl_par[i, 3:6] = f.threshold_pressure, kin, sta
            if isinstance(law, ConstantPressure):
                self._cl_par[i, :2] = 1.0, law.value
            elif isinstance(law, TorqueSensingPressure):
                self._cl_par[i, :3] = 2.0, law.preload, law.gain
                self._cl_par[i, 6] = law.lag
                sense[i] = self._row_of_element[law.element], self._index[law.shaft]
        self._cl_capacity = self._cl_par[:, 4:6].copy()  # N·m per Pa at friction scale 1
        self._dims = np.array([*(dims[name] for name in DIMS), *sense.ravel(),
                               *self._target_rows], dtype=np.int64)
        self._vc_par = np.array([[*v.coefficients, 1.0 if any(v.coefficients[1:]) else 0.0]
                                 for v in self._viscous]).reshape(-1, 6)
        n_obs = self._mean_rows.shape[0] + self._end_rows.shape[0]
        rows = n + self._m_max + n_obs
        cols = n + len(self._drive_value) + n_cl + len(self._viscous) + self._n_perm
        self._cfg_dt = np.zeros(0)
        self._cfg_i = np.zeros((0, 1 + 2 * (n_l + n_cl)), dtype=np.int64)
        self._cfg_f = np.zeros((0, rows + self._m_max, cols))
        n_vc = len(self._viscous)
        n_x = n + len(self._drive_value) + n_cl + n_vc
        self._scratch = np.zeros(rows + n_cl + n_vc + n_x + n_cl)
        self._sol = self._scratch[:rows]
        self._cl_buffer = self._scratch[rows: rows + n_cl]
        self._vc_buffer = self._scratch[rows + n_cl:rows + n_cl + n_vc]
        self._iwork = np.zeros(2 * n_l + n_cl, dtype=np.int64)
        self._omega_start = np.zeros(n)
        self._end = np.zeros(self._end_rows.shape[0])  # the last step's end observations
        self._istate = np.array([1, 0], dtype=np.int64)
        self._ledger = np.zeros(len(self._drive_value) + len(self._target_rows) + 2)
        self._work, self._acc = self._ledger[:-2], self._ledger[-2:]  # views
        self._kernel_out = np.zeros(1 + n_l + n_cl, dtype=np.int64)
        self._kernel_args()

    def _kernel_args(self) -> None:
        """The arrays step_network takes after (dt, eps), as one tuple: the same objects every
        step (the kernel updates them in place) until a configuration is added."""
        self._args = (self.omega, self._omega_start, self._drive_value, self._targets,
                      self._end, self._dims, self._eta, self._cl_par, self._vc_par,
                      self._jc_perm, self._cfg_dt, self._cfg_i, self._cfg_f, self._flags,
                      self._cl_state, self._modes, self._istate, self._scratch, self._iwork,
                      self._ledger, self._kernel_out)

    def _check_rank(self, rows: list[ConstraintRow]) -> None:
        """Refuse over-constrained layouts, naming the redundant elements (document order)."""
        if not rows:
            return
        jc = self._matrix([self._vector(r.port_a) + self._vector(r.port_b) for r in rows])
        redundant = find_redundant_rows(jc, [r.element for r in rows])
        if redundant:
            detail = "; ".join(r.describe() for r in redundant)
            raise LayoutError(self.layout.file, detail, redundant[0].element)

    # --- inputs -----------------------------------------------------------------------

    @property
    def inputs(self) -> list[str]:
        """Names accepted by :meth:`set_input` (torque sources, then speed sources)."""
        return [*self._source_input, *self._target_row]

    def set_input(self, name: str, value: float) -> None:
        """Set a torque source (N·m) or a speed source (rad/s, reached at the step's end)."""
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"input {name!r}: value must be finite, got {value!r}")
        k = self._source_input.get(name)
        if k is not None:
            self._source_value[k] = value
        elif name in self._target_row:
            self._targets[self._target_row[name]] = value
        else:
            raise KeyError(f"unknown input {name!r}: expected one of {', '.join(self.inputs)}")

    def source_index(self, name: str) -> int:
        """Index of a torque source's input among the driving values (what a compiled step
        that wraps the network's writes to: vehicle_kernel.physics_step's wheel loads)."""
        if name not in self._source_input:
            raise KeyError(f"unknown torque source {name!r}")
        return self._source_input[name]

    def set_command(self, actuator: str, value: float) -> None:
        """Command an actuator: clutch apply pressure (Pa) or normal force (N), or an actuator
        torque (N·m)."""
        act = self.layout.actuators.get(actuator)
        if act is None:
            known = ", ".join(self.layout.actuators) or "none"
            raise KeyError(f"unknown actuator {actuator!r}: expected one of {known}")
        value = float(value)
        if not math.isfinite(value) or not act.minimum <= value <= act.maximum:
            raise ValueError(f"actuator {actuator!r}: expected a value in [{act.minimum:g}, "
                             f"{act.maximum:g}] {act.unit}, got {value!r}")
        self.commands[actuator] = value
        tacts, packs = self._command_uses[actuator]  # only what this actuator drives
        for i in tacts:
            self._tact_value[i] = value
        for i in packs:
            self._cl_par[i, 1] = value * self._per_command[i]
        self._istate[0] = 1  # the commands changed: recompute the packs' capacities

    def command_targets(self, actuator: str) -> list[tuple[int, int, float]]:
        """What a compiled step that drives ``actuator`` itself writes (vehicle_kernel's
        actuators): (0, pack, factor) for a pack's pressure ``cl_par[pack, 1] = value·factor``,
        (1, k, 1) for a torque actuator's drive value ``drive[k] = value``."""
        tacts, packs = self._command_uses[actuator]
        n_sources = len(self._sources)
        return ([(1, n_sources + i, 1.0) for i in tacts]
                + [(0, i, float(self._per_command[i])) for i in packs])

    def friction_capacity(self, clutch: int) -> tuple[float, float]:
        """Clutch ``clutch``'s (its index in :attr:`clutch_names`) kinetic and static capacity
        per unit apply pressure (N·m/Pa) at the layout's friction coefficients: what a
        friction scale (the pack temperature's μ(T), vehicle_kernel.slow_controllers)
        multiplies into the kernel's ``cl_par`` columns 4 and 5."""
        kinetic, static = self._cl_capacity[clutch].tolist()
        return kinetic, static

    def set_pack_pressure(self, clutch: int, pressure: float) -> None:
        """Set the apply pressure (Pa) of clutch ``clutch`` (its index in
        :attr:`clutch_names`) whose law is a ConstantPressure set by a controller of the plant
        (the gearbox's shift elements): the capacities follow from the next step."""
        if self._cl_par[clutch, 1] != pressure:
            self._cl_par[clutch, 1] = pressure
            self._istate[0] = 1

    def set_pack_pressures(self, clutches: list[int], pressures: list[float]) -> None:
        """:meth:`set_pack_pressure` of several clutches in one call."""
        par, changed = self._cl_par, False
        now = par[:, 1].tolist()  # one read: comparing floats, not array elements
        for clutch, pressure in zip(clutches, pressures, strict=True):
            if now[clutch] != pressure:
                par[clutch, 1] = now[clutch] = pressure
                changed = True
        if changed:
            self._istate[0] = 1

    @property
    def clutch_names(self) -> list[str]:
        return [c.name for c in self._clutches]

    @property
    def clutch_heat(self) -> np.ndarray:
        """Heat (J) each clutch has dissipated since the network was built: the kinetic
        friction work of its slipping steps and its viscous drag loss, as the ledger books
        them (a view)."""
        return self._heat

    def set_mode(self, mode: str) -> None:
        """Apply a mode of the layout: its actuator commands (e.g. chain_tc AWD)."""
        if mode not in self.layout.modes:
            raise KeyError(f"unknown mode {mode!r}: expected one of "
                           f"{', '.join(self.layout.modes) or '(none)'}")
        self.commands.update(self.layout.modes[mode])
        self._refresh_commands()

    def _refresh_commands(self) -> None:
        for i, e in enumerate(self._tactuators):
            self._tact_value[i] = self.commands[e.actuator]
        for i, c in enumerate(self._clutches):
            if isinstance(c.pressure, ActuatorPressure):
                self._cl_par[i, 1] = self.commands[c.pressure.actuator] * self._per_command[i]
        self._istate[0] = 1  # the commands changed: recompute the packs' capacities

    def set_speeds(self, speeds: dict[str, float]) -> None:
        """Prescribe some shaft speeds; the others follow the permanent constraints.

        The given speeds are held; every other shaft takes the J-weighted least change from its
        current speed that satisfies J_C·ω = v, so the network starts consistent (no impulse
        in the first step), and the springs turn with their shafts, untwisted. Speeds that
        contradict the constraints are refused.
        """
        fixed = {}
        for name, value in speeds.items():
            if name not in self._index:
                raise KeyError(f"unknown shaft {name!r}: expected one of "
                               f"{', '.join(self.shaft_names)}")
            fixed[self._index[name]] = float(value)
        start = self.omega.copy()
        for i, value in fixed.items():
            start[i] = value
        free = [i for i in range(self._n) if i not in fixed]
        springs = self._drive_dir[self._spring_slots]
        # the springs turn with their shafts (no twist rate) where the given speeds allow it
        omega = self._project(start, free, np.vstack([self._jc_perm, springs]),
                              np.concatenate([self._targets, np.zeros(len(springs))]))
        if not self._consistent(omega, np.vstack([self._jc_perm, springs]),
                                np.concatenate([self._targets, np.zeros(len(springs))])):
            omega = self._project(start, free, self._jc_perm, self._targets)
        residual = self._jc_perm @ omega - self._targets if self._rows else np.zeros(0)
        if not self._consistent(omega, self._jc_perm, self._targets):
            worst = self._rows[int(np.abs(residual).argmax())].element
            raise ValueError(f"the speeds {speeds} contradict element {worst!r}")
        self.omega[:] = omega
        self.twist[:] = 0.0  # the springs start untwisted, their torques with them
        self._drive_value[self._spring_slots] = 0.0
        self._istate[:] = 1, 0  # recompute the live packs; no last step to start from
        for i in range(len(self._clutches)):
            self._stuck[i] = False
            self._direction[i] = float(np.sign(self._cl[i] @ omega))
        self.reset_ledger()

    def _project(self, omega: np.ndarray, free: list[int], rows: np.ndarray,
                 targets: np.ndarray) -> np.ndarray:
        """``omega`` with the least J-weighted change δ of the ``free`` speeds that makes
        rows·ω = targets."""
        omega = omega.copy()
        if rows.shape[0] and free:
            a = rows[:, free]
            rhs = targets - rows @ omega
            jinv = 1.0 / self._inertia[free]
            omega[free] += jinv * (a.T @ (np.linalg.pinv((a * jinv) @ a.T) @ rhs))
        return omega

    @staticmethod
    def _consistent(omega: np.ndarray, rows: np.ndarray, targets: np.ndarray) -> bool:
        if not rows.shape[0]:
            return True
        return bool(np.abs(rows @ omega - targets).max() <= 1e-8 * (1.0 + np.abs(omega).max()))

    def reset_ledger(self) -> None:
        """Start the energy ledger afresh from the present state."""
        self._ledger[:] = 0.0
        self._kinetic_initial = self.kinetic_energy() + self.potential_energy()

    @property
    def ledger(self) -> EnergyLedger:
        """The energies since the last reset; the springs' store ½·k·θ² is counted with the
        kinetic energy (their explicit torques' work is that store's change, not an input)."""
        work = np.delete(self._work, np.arange(self._work.size)[self._spring_slots])
        return EnergyLedger(input=float(work[work > 0.0].sum()),
                            output=-float(work[work < 0.0].sum()) + 0.0,
                            loss=float(self._acc[0]), numerical=float(self._acc[1]),
                            kinetic=self.kinetic_energy() + self.potential_energy(),
                            kinetic_initial=self._kinetic_initial)

    # --- queries ----------------------------------------------------------------------

    def kinetic_energy(self) -> float:
        return 0.5 * float(self._inertia @ (self.omega * self.omega))

    def speed(self, shaft: str) -> float:
        return float(self.omega[self._index[shaft]])

    @property
    def speeds(self) -> dict[str, float]:
        return dict(zip(self.shaft_names, self.omega.tolist(), strict=True))

    def multiplier(self, element: str) -> float:
        """The last step's multiplier F of a constraint element's row (N·m per unit row)."""
        last = self._last
        if last.lam is None:
            return 0.0
        return float(last.lam[self._row_of_element[element]] / last.dt)

    def element_torque(self, element: str, shaft: str) -> float:
        """Torque (N·m) that ``element`` applied to ``shaft`` during the last step."""
        e = self._elements.get(element)
        if e is None:
            raise KeyError(f"unknown element {element!r}")
        i = self._index[shaft]
        last = self._last
        if last.lam is None or last.config is None:
            return 0.0
        if isinstance(e, Clutch):
            c = self._clutch_index[element]
            return float(-self._cl[c, i] * self._transmitted()[c])
        if isinstance(e, ViscousCoupling):
            k = self._viscous.index(e)
            dw = float(self._vc[k] @ self._mean_speeds())
            return float(-self._vc[k, i] * (self._vc_b1[k] * dw + last.vc_torque[k]))
        if isinstance(e, TorqueSource):
            return float(self._source_value[self._sources.index(e)] * (e.shaft == shaft))
        if isinstance(e, TorqueActuator):
            k = self._tactuators.index(e)
            return float(self._tact_dir[k, i] * self._tact_value[k])
        if isinstance(e, TorsionalSpring):
            k = self._springs.index(e)
            return float(-self._drive_dir[self._spring_slots][k, i] * self.spring_torques()[k])
        row = self._row_of_element[element]
        return float(-last.config.jt[row, i] * last.lam[row] / last.dt)

    def elements_on(self, shaft: str) -> list[str]:
        """The constraint elements (meshes, joints, clutch rows) acting on ``shaft``."""
        return [r.element for r in self._rows if shaft in (*r.port_a, *r.port_b)]

    def row_index(self, elements: list[str], shafts: list[str]) -> tuple[np.ndarray, np.ndarray]:
        """For :meth:`row_torques`: the rows of constraint elements and the shafts paired."""
        return (np.array([self._row_of_element[e] for e in elements], dtype=np.int64),
                np.array([self._index[s] for s in shafts], dtype=np.int64))

    def row_torques(self, index: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        """:meth:`element_torque` of many constraint elements at once (``index`` from
        :meth:`row_index`): the torque (N·m) each applied to its shaft in the last step."""
        rows, shafts = index
        last = self._last
        if last.lam is None or last.config is None:
            return np.zeros(len(rows))
        return -last.config.jt[rows, shafts] * last.lam[rows] / last.dt

    def clutch_slips_torques(self, names: list[str]) -> tuple[list[float], list[float]]:
        """The named clutches' slips ω_a − ω_b (rad/s, now) and the torques they transmitted
        a → b in the last step (N·m, kinetic or lock plus the drag c·Δω̄): :meth:`clutch`'s
        figures for many at once, as Python floats.

        Read clutch by clutch off the shafts' speeds (the frame asks a few every tick), with
        the same bits as the clutch matrix's products (:meth:`_clutch_products`): its rows are
        e_a − e_b, so every product is exact and a row's sum is fl(ω_a − ω_b) in any order,
        +0 (never −0) when it is zero, as ``+ 0.0`` makes it here. A non-finite speed (0·∞
        is NaN in every row of the products) takes the products' way."""
        rows = self._clutch_ends(names)
        last = self._last
        omega = self.omega.tolist()
        start = last.omega_start.tolist() if last.lam is not None else []
        if not math.isfinite(sum(omega) + sum(start)):
            return self._clutch_products(names)
        omega.append(0.0)  # the housing (b = n): a shaft at rest
        slips = [omega[a] - omega[b] + 0.0 for _, a, b in rows]
        if last.lam is None:
            return slips, [0.0] * len(rows)
        start.append(0.0)
        kinetic, lock_pos, lam, dt = last.cl_torque.tolist(), last.config.lock_pos, \
            last.lam, last.dt
        torques = []
        for c, a, b in rows:
            pos = lock_pos.get(c)
            torque = kinetic[c] if pos is None else float(lam[pos]) / dt
            # the drag c·Δω̄ at the step's mean speeds ω̄ = ½(ω_start + ω) (_mean_speeds)
            mean_slip = 0.5 * (start[a] + omega[a]) - 0.5 * (start[b] + omega[b]) + 0.0
            torques.append(torque + self._drag_list[c] * mean_slip)
        return slips, torques

    def _clutch_ends(self, names: list[str]) -> list[tuple[int, int, int]]:
        """(clutch index, shaft a, shaft b) of each named clutch; b = n for the housing."""
        key = tuple(names)
        rows = self._clutch_queries.get(key)
        if rows is None:  # a frame asks the same names every tick: their rows once
            rows = []
            for name in names:
                i = self._clutch_index[name]
                c = self._clutches[i]
                rows.append((i, self._index[c.a], self._n if c.b is None else self._index[c.b]))
            self._clutch_queries[key] = rows
        return rows

    def _clutch_products(self, names: list[str]) -> tuple[list[float], list[float]]:
        """:meth:`clutch_slips_torques` by the clutch matrix's products (its reference)."""
        index = np.array([self._clutch_index[name] for name in names], dtype=np.int64)
        slips = self._cl[index] @ self.omega
        if self._last.lam is None:
            return slips.tolist(), [0.0] * len(index)
        return slips.tolist(), self._transmitted()[index].tolist()

    def clutch(self, name: str) -> ClutchStatus:
        i = self._clutch_index[name]
        sta = float(self._cap_sta[i])
        state = "stuck" if self._stuck[i] else ("slipping" if sta > 0.0 else "open")
        torque = float(self._transmitted()[i]) if self._last.lam is not None else 0.0
        return ClutchStatus(state, float(self._cl[i] @ self.omega), torque,
                            float(self._pressure[i]), float(self._cap_kin[i]), sta)

    def _transmitted(self) -> np.ndarray:
        """Torque each clutch transmitted a → b in the last step (kinetic or lock, plus drag)."""
        last = self._last
        out = last.cl_torque.copy()
        for c, pos in last.config.lock_pos.items():
            out[c] = last.lam[pos] / last.dt
        return out + self._cl_drag * (self._cl @ self._mean_speeds())

    @property
    def powers(self) -> dict[str, float]:
        """Power (W) each torque source, actuator and speed source put in during the last step."""
        last = self._last
        if last.lam is None:
            return {}
        names = [e.name for e in (*self._sources, *self._tactuators, *self._springs)] + [
            self._rows[r].element for r in self._target_rows]
        values = self._step_work(last.lam, self._mean_speeds()) / last.dt
        return dict(zip(names, values.tolist(), strict=True))

    @property
    def works(self) -> dict[str, float]:
        """Work (J) each torque source, actuator, spring and speed source did on the network
        since the ledger's reset."""
        names = [e.name for e in (*self._sources, *self._tactuators, *self._springs)] + [
            self._rows[r].element for r in self._target_rows]
        return dict(zip(names, self._work.tolist(), strict=True))

    @property
    def losses(self) -> dict[str, float]:
        """Power (W) each element dissipated during the last step (all ≥ 0)."""
        last = self._last
        if last.lam is None:
            return {}
        w, cfg = self._mean_speeds(), last.config
        mesh = last.lam[: self._n_lossy] * (cfg.mesh_loss @ w) / last.dt
        slip = (self._cl @ w).tolist()
        reversed_ = self._reversed((self._cl @ last.omega_start).tolist())
        friction = [0.0 if c in reversed_ else float(t) * s
                    for c, (t, s) in enumerate(zip(last.cl_torque, slip, strict=True))]
        dw = self._vc @ w
        drag = (self._drag_rows @ w) ** 2
        parts = [
            zip([self._rows[r].element for r in self._lossy], mesh.tolist(), strict=True),
            zip([c.name for c in self._clutches], friction, strict=True),
            zip([v.name for v in self._viscous], (last.vc_torque * dw).tolist(), strict=True),
            zip(self._drag_names, drag.tolist(), strict=True),
        ]
        out: dict[str, float] = {}
        for part in parts:
            for name, value in part:
                out[name] = out.get(name, 0.0) + value
        return out

    def _mean_speeds(self) -> np.ndarray:
        """ω̄ of the last step, at which its work and losses are counted."""
        return 0.5 * (self._last.omega_start + self._last.omega)

    def _step_work(self, lam: np.ndarray, w: np.ndarray) -> np.ndarray:
        """Work (J) each source, actuator and speed source did in the last step (w = ω̄)."""
        work = self._last.dt * self._drive_value * (self._drive_dir @ w)
        if self._target_rows:
            rows = self._target_rows
            work = np.concatenate([work, -lam[rows] * (self._jc_perm[rows] @ w)])
        return work

    def mesh_mode(self, element: str) -> str:
        """Which port drove the element's mesh in the last step: 'a', 'b', 'locked' (stuck:
        no relative motion, the torque bias within what friction holds) or 'none'."""
        k = self._lossy_pos.get(self._row_of_element[element])
        return "none" if k is None else ("none", "a", "b", "locked")[self._modes[k]]

    # --- the step ---------------------------------------------------------------------

    def _config_index(self, dt: float, modes: tuple[int, ...], stuck: tuple[bool, ...]) -> int:
        """The packed configuration for (dt, modes, locks), built and appended if new."""
        key = (dt, modes, stuck)
        index = self._config_of.get(key)
        if index is None:
            cfg = self._build_config(dt, modes, stuck)
            index = self._config_of[key] = len(self._config_list)
            self._config_list.append(cfg)
            self._pack_config(dt, modes, stuck, cfg)
        return index

    def _build_config(self, dt: float, modes: tuple[int, ...], stuck: tuple[bool, ...]) -> _Config:
        n, n_perm = self._n, self._n_perm
        jt = self._jc_perm.copy()
        for k, row in enumerate(self._lossy):
            if modes[k] == MODE_A:
                jt[row] = self._ca[row] + self._eta_ab[row] * self._cb[row]
            elif modes[k] == MODE_B:
                jt[row] = self._eta_ba[row] * self._ca[row] + self._cb[row]
        # stuck clutches and stuck meshes add a row each, unless the active rows imply it
        jc = self._jc_perm
        lock_pos: dict[int, int] = {}
        mesh_lock_pos: dict[int, int] = {}
        locks: list[np.ndarray] = []
        wanted = [(lock_pos, c, self._cl[c]) for c, is_stuck in enumerate(stuck) if is_stuck]
        wanted += [(mesh_lock_pos, k, self._ca[row]) for k, row in enumerate(self._lossy)
                   if modes[k] == MODE_S]
        for where, key, vector in wanted:
            candidate = np.vstack([jc, vector])
            if np.linalg.matrix_rank(candidate, tol=1e-9) > jc.shape[0]:
                where[key] = candidate.shape[0] - 1
                jc = candidate
                locks.append(vector)
        # Mesh loss (J_T − J_C)·ω̄ written through the energy the driving port gives, so a
        # consistent mode gives a loss ≥ 0 exactly, not merely to rounding.
        mesh_loss = np.zeros((len(self._lossy), n))
        for k, row in enumerate(self._lossy):
            if modes[k] == MODE_A:
                mesh_loss[k] = (self._eta_ab[row] - 1.0) * self._cb[row]
            elif modes[k] == MODE_B:
                mesh_loss[k] = (self._eta_ba[row] - 1.0) * self._ca[row]
        jt = np.vstack([jt, *locks]) if locks else jt
        m = jc.shape[0]
        kkt = np.zeros((n + m, n + m))
        # the springs' stiffness enters the implicit part as a damping k·h/2 (midpoint rule)
        damping = self._damping + 0.5 * dt * self._spring_k
        kkt[:n, :n] = np.diag(self._inertia) + 0.5 * dt * damping
        kkt[:n, n:] = jt.T
        kkt[n:, :n] = jc
        inv = _inverse(kkt)
        k_torque = dt * inv[:, :n]
        # x = [ω; drive values; kinetic clutch torques; non-linear viscous torques]
        k_ot = np.hstack([inv[:, :n] @ (np.diag(self._inertia) - 0.5 * dt * damping),
                          k_torque @ self._drive_dir.T, -k_torque @ self._cl.T,
                          -k_torque @ self._vc.T])
        k_target = inv[:, n:n + n_perm]
        mean_rows = self._mean_rows.copy()
        mean_rows[self._obs.mean_mesh_loss] = mesh_loss
        select_omega = np.eye(n, k_ot.shape[1])  # x ↦ ω
        k_mean = 0.5 * (mean_rows @ select_omega + mean_rows @ k_ot[:n])
        return _Config(k_all=np.vstack([k_ot, k_mean, self._end_rows @ k_ot[:n]]),
                       k_target=np.vstack([k_target, 0.5 * mean_rows @ k_target[:n],
                                           self._end_rows @ k_target[:n]]),
                       jt=jt, lock_pos=lock_pos, mesh_lock_pos=mesh_lock_pos,
                       mesh_loss=mesh_loss, m=m)

    def _pack_config(self, dt: float, modes: tuple[int, ...], stuck: tuple[bool, ...],
                     cfg: _Config) -> None:
        """Append a configuration to the kernel's arrays (layouts in its docstring)."""
        n, m, m_max = self._n, cfg.m, self._m_max
        rows = self._cfg_f.shape[1] - m_max
        f = np.zeros(self._cfg_f.shape[1:])
        n_x = cfg.k_all.shape[1]
        for block, col in ((cfg.k_all, 0), (cfg.k_target, n_x)):
            width = block.shape[1]
            f[: n + m, col: col + width] = block[: n + m]
            f[n + m_max: rows, col: col + width] = block[n + m:]
        f[rows: rows + m, :n] = cfg.jt
        lock = [-1] * len(self._clutches)
        for c, pos in cfg.lock_pos.items():
            lock[c] = pos
        mesh_lock = [-1] * self._n_lossy
        for k, pos in cfg.mesh_lock_pos.items():
            mesh_lock[k] = pos
        ints = np.array([m, *modes, *(1 if x else 0 for x in stuck), *lock, *mesh_lock],
                        dtype=np.int64)
        self._cfg_dt = np.append(self._cfg_dt, dt)
        self._cfg_i = np.vstack([self._cfg_i, ints[None, :]])
        self._cfg_f = np.concatenate([self._cfg_f, f[None]])
        self._kernel_args()

    @property
    def _live(self) -> list[int]:
        """The packs that could transmit torque in the last step: engaged or stuck."""
        return np.flatnonzero(self._live_mask).tolist()

    def step(self, dt: float) -> None:
        """Advance the network by dt seconds (network_kernel.step_network, then the springs'
        twists: a compiled step that wraps it updates them itself)."""
        self.step_through(step_network, dt)
        if self._springs:
            update_springs(dt, self._omega_start, self.omega, self.springs, self.twist,
                           self._drive_value)

    @property
    def spring_names(self) -> list[str]:
        return [e.name for e in self._springs]

    def potential_energy(self) -> float:
        """½·Σ k·θ² of the springs, J."""
        return 0.5 * float(self.springs[:, 2] @ (self.twist * self.twist))

    def spring_torques(self) -> np.ndarray:
        """Each spring's torque from a to b in the last step, k·θ̄ + c·Δω̄ (N·m)."""
        if not self._springs or self._last.lam is None:
            return np.zeros(len(self._springs))
        dw = self._drive_dir[self._spring_slots] @ self._mean_speeds()
        k = self.springs[:, 2]
        return k * (self.twist - 0.5 * self._last.dt * dw) + self._spring_damping * dw

    def step_through(self, kernel: Callable[..., int], dt: float, *args: object) -> None:
        """Advance by dt with ``kernel(dt, ε, *args, *the network's arrays)``: step_network
        itself, or a compiled step that wraps it and returns its answer (vehicle_kernel's go
        through :meth:`steps_through`). A configuration the kernel does not have yet is built
        and the call repeated."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        if not self._istate[1]:  # no last step: the present ω's observations
            self._end[:] = self._end_rows @ self.omega
        eps = self.power_threshold * dt
        while (index := kernel(dt, eps, *args, *self._args)) == MISS:
            wanted = self._kernel_out[1:].tolist()
            n_l = self._n_lossy
            self._config_index(dt, tuple(wanted[:n_l]), tuple(bool(x) for x in wanted[n_l:]))
        self._pending = (index, dt)  # the queries' view of it is made when one asks (_last)
        self.time += dt

    def steps_through(self, kernel: Callable[..., int], dt: float, n: int, batch: np.ndarray,
                      *args: object) -> None:
        """``n`` steps of dt in as few calls as it takes of ``kernel(n_left, dt, ε, batch,
        *args, *the network's arrays)``, a compiled loop of steps that wraps step_network
        (vehicle_kernel.physics_steps): it writes the steps it took to ``batch[0]`` and returns
        the last one's configuration, or ``MISS``, when the configuration is built and the
        call repeated for the steps left."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        if not self._istate[1]:  # no last step: the present ω's observations
            self._end[:] = self._end_rows @ self.omega
        eps = self.power_threshold * dt
        done = 0
        while done < n:
            index = kernel(n - done, dt, eps, batch, *args, *self._args)
            done += int(batch[0])
            if index == MISS:
                wanted = self._kernel_out[1:].tolist()
                n_l = self._n_lossy
                self._config_index(dt, tuple(wanted[:n_l]),
                                   tuple(bool(x) for x in wanted[n_l:]))
        self._pending = (index, dt)
        for _ in range(n):
            self.time += dt  # as n single steps add it

    @property
    def _last(self) -> _Step:
        """What the queries read of the last step (built from its configuration on demand,
        so a step costs no Python bookkeeping)."""
        if self._pending is not None:
            index, dt = self._pending
            cfg = self._config_list[index]
            last = self._last_step
            last.dt, last.config, last.omega, last.omega_start = dt, cfg, self.omega, \
                self._omega_start
            last.lam = self._sol[self._n: self._n + cfg.m]
            last.cl_torque, last.vc_torque = self._cl_buffer, self._vc_buffer
            self._pending = None
        return self._last_step

    def _reversed(self, start_slips: list[float]) -> set[int]:
        """Live slipping packs whose slip at the start of the step opposes their direction."""
        return {i for i in self._live
                if not self._stuck[i] and self._direction[i] * start_slips[i] < 0.0}

def _inverse(kkt: np.ndarray) -> np.ndarray:
    """Inverse of the KKT matrix (the active rows are independent by construction); the
    pseudo-inverse as a guard should rounding make it singular."""
    try:
        inv = np.linalg.inv(kkt)
        if np.allclose(inv @ kkt, np.eye(kkt.shape[0]), atol=1e-8):
            return inv
    except np.linalg.LinAlgError:
        pass
    return np.linalg.pinv(kkt, rcond=1e-12)
