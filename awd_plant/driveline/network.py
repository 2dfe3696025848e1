"""The driveline engine: one Lagrange-multiplier solver for every layout (seed 000 §2.3).

State: shaft speeds ω (rad/s). Each step of length h solves, at the velocity level,

    [ J + h·D   J_Tᵀ ] [ ω⁺ ]   [ J·ω + h·T ]
    [ J_C       0    ] [ λ  ] = [ v         ]

J: diagonal inertias (kg·m²); D: constant damping matrix (shaft drag, the linear term of
viscous couplings, clutch viscous drag; implicit, so its dissipation h·ω⁺ᵀDω⁺ ≥ 0);
T: explicit torques (sources, actuators, kinetic clutch torque, non-linear viscous terms);
J_C: active constraint rows (meshes, joints, speed sources, stuck clutches); v: their
right-hand side (speed-source targets at the end of the step, 0 otherwise); λ = h·F, the
impulses of the multipliers F (mesh forces; a stuck clutch's F is its transmitted torque).
J_T = J_C for loss-free rows; a lossy row scales its driven port by η (elements.py).

Because the constraints are imposed on ω⁺ itself they never drift. Multiplying the first
block row by ω⁺ᵀ gives the kinetic energy change exactly:

    ΔE_k = h·Tᵀω⁺ − h·ω⁺ᵀDω⁺ − λᵀJ_T·ω⁺ − ½(ω⁺ − ω)ᵀJ(ω⁺ − ω),

which is how the energy ledger counts work and losses, so the balance closes to rounding.
Every term is sign-definite: the work of sources at ω⁺; the losses h·ω⁺ᵀDω⁺, mesh losses
λ(J_T − J_C)ω⁺ (≥ 0 by the mode rules below) and kinetic clutch torque × slip⁺; and the last
term, the implicit step's own dissipation (``numerical`` in the ledger: it includes the
impact loss of a clutch locking within a step and shrinks with h).

Discrete state, resolved per step by an active-set iteration on cached KKT inverses:

* each lossy mesh is in mode A (port a drives), B (port b drives) or N (no power through it,
  loss-free). A mode is kept while the power it assumes flows the right way; otherwise the
  mesh flips. A mesh that would flip twice in one step is set to N for that step, so the
  driving side never chatters and every loss is ≥ 0.
* each clutch is stuck (a row, valid while |F| ≤ static capacity) or slipping with a
  direction (kinetic torque applied). A slipping clutch whose slip reaches or crosses zero
  within the step is re-solved stuck; a stuck one whose torque exceeds the static capacity is
  re-solved slipping in the direction of that torque. At most two changes per clutch per step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .elements import (
    ActuatorPressure,
    Clutch,
    ConstantPressure,
    ConstraintRow,
    Layout,
    TorqueActuator,
    TorqueSensingPressure,
    TorqueSource,
    ViscousCoupling,
)
from .layout import LayoutError, layout_from_dict, load_layout
from .redundancy import find_redundant_rows

MODE_N, MODE_A, MODE_B = 0, 1, 2


@dataclass
class EnergyLedger:
    """Cumulative energies since the last reset, in J.

    ``input``: work done on the network by sources and actuators (positive parts per step);
    ``output``: work taken out by them (e.g. the rig's speed-held outputs);
    ``loss``: dissipated in meshes, clutches, couplings and drag (always ≥ 0);
    ``numerical``: dissipated by the implicit step itself, Σ ½(ω⁺ − ω)ᵀJ(ω⁺ − ω) ≥ 0;
    ``kinetic`` / ``kinetic_initial``: Σ ½Jω² now and at the reset.
    """

    input: float = 0.0
    output: float = 0.0
    loss: float = 0.0
    numerical: float = 0.0
    kinetic: float = 0.0
    kinetic_initial: float = 0.0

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
    """Cached solution operators for one discrete configuration."""

    k_omega: np.ndarray  # (n+m, n): multiplies ω
    k_torque: np.ndarray  # (n+m, n): multiplies h·T
    k_target: np.ndarray  # (n+m, m): multiplies v
    jt: np.ndarray  # (m, n) J_T of the active rows
    rows: tuple[int, ...]  # active rows: permanent indices, then n_perm + clutch index


@dataclass
class _ClutchState:
    stuck: bool = False
    direction: float = 0.0
    changes: int = 0


@dataclass
class _StepRecord:
    """What the last step produced (for queries)."""

    lam: np.ndarray = field(default_factory=lambda: np.zeros(0))
    config: _Config | None = None
    dt: float = 0.0
    omega_end: np.ndarray = field(default_factory=lambda: np.zeros(0))
    vc_torque: np.ndarray = field(default_factory=lambda: np.zeros(0))
    clutch_torque: np.ndarray = field(default_factory=lambda: np.zeros(0))
    powers: dict[str, float] = field(default_factory=dict)
    losses: dict[str, float] = field(default_factory=dict)


class Network:
    """A driveline layout, solved step by step. Pure Python + numpy, no ROS.

    >>> net = Network.from_file("config/drivelines/open_ideal.yaml")
    >>> net.set_input("rig_input", 200.0)     # torque sources and speed sources by input name
    >>> net.set_command("haldex", 3e5)        # ECU-commanded actuators (Pa or N·m)
    >>> net.step(1e-3)
    >>> net.speed("front"), net.element_torque("centre_diff", "front")
    """

    def __init__(self, layout: Layout, power_threshold: float = 1e-6) -> None:
        self.layout = layout
        self.power_threshold = power_threshold
        self.shaft_names = [s.name for s in layout.shafts]
        self._index = {name: i for i, name in enumerate(self.shaft_names)}
        n = len(self.shaft_names)
        self._n = n
        self._inertia = np.array([s.inertia for s in layout.shafts])
        self.omega = np.array([s.speed for s in layout.shafts], dtype=float)
        self.time = 0.0
        self._elements = {e.name: e for e in layout.elements}

        self._build_rows()
        self._build_couplings()
        self._check_rank()

        self._configs: dict[tuple, _Config] = {}
        self._record = _StepRecord(lam=np.zeros(0), omega_end=self.omega.copy(),
                                   clutch_torque=np.zeros(len(self._clutches)))
        self.ledger = EnergyLedger()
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

    def _build_rows(self) -> None:
        rows: list[ConstraintRow] = []
        for e in self.layout.elements:
            if hasattr(e, "rows"):
                rows.extend(e.rows())
        self._rows = rows
        self._ca = np.array([self._vector(r.port_a) for r in rows]).reshape(len(rows), self._n)
        self._cb = np.array([self._vector(r.port_b) for r in rows]).reshape(len(rows), self._n)
        self._jc_perm = self._ca + self._cb
        self._eta_ab = np.array([r.eta_ab for r in rows])
        self._eta_ba = np.array([r.eta_ba for r in rows])
        self._lossy = [i for i, r in enumerate(rows) if r.lossy]
        self._modes = [MODE_N] * len(rows)
        self._target_row = {r.target: i for i, r in enumerate(rows) if r.target is not None}
        self._targets = np.zeros(len(rows))
        for e in self.layout.elements:
            value = getattr(e, "value", None)
            if hasattr(e, "rows") and value is not None:
                self._targets[self._target_row[e.input]] = value
        self._row_of_element = {r.element: i for i, r in enumerate(rows)}

    def _build_couplings(self) -> None:
        n = self._n
        self._damping = np.diag([s.damping for s in self.layout.shafts]).astype(float)
        self._clutches = [e for e in self.layout.elements if isinstance(e, Clutch)]
        self._clutch_index = {c.name: i for i, c in enumerate(self._clutches)}
        self._cl = np.array([self._pair(c.a, c.b) for c in self._clutches]).reshape(-1, n)
        self._clutch_states = [_ClutchState() for _ in self._clutches]
        self._capacity = np.zeros((len(self._clutches), 2))
        self._pressure = np.zeros(len(self._clutches))
        self._sensed = np.zeros(len(self._clutches))
        for i, c in enumerate(self._clutches):
            d = self._cl[i]
            self._damping += c.friction.viscous_drag * np.outer(d, d)
        self._viscous = [e for e in self.layout.elements if isinstance(e, ViscousCoupling)]
        self._vc = np.array([self._pair(v.a, v.b) for v in self._viscous]).reshape(-1, n)
        for i, v in enumerate(self._viscous):
            self._damping += v.coefficients[0] * np.outer(self._vc[i], self._vc[i])
        self._vc_nonlinear = [i for i, v in enumerate(self._viscous) if any(v.coefficients[1:])]
        self._sources = [e for e in self.layout.elements if isinstance(e, TorqueSource)]
        self._source_input = {s.input: i for i, s in enumerate(self._sources)}
        self._source_dir = np.array([self._pair(s.shaft, None) for s in self._sources]
                                    ).reshape(-1, n)
        self._source_value = np.array([s.value for s in self._sources], dtype=float)
        self._tactuators = [e for e in self.layout.elements if isinstance(e, TorqueActuator)]
        self._tact_dir = np.array([e.gain * self._pair(e.a, e.b) for e in self._tactuators]
                                  ).reshape(-1, n)
        self._tact_value = np.zeros(len(self._tactuators))

    def _check_rank(self) -> None:
        if not self._rows:
            return
        names = [r.element for r in self._rows]
        redundant = find_redundant_rows(self._jc_perm, names)
        if redundant:
            detail = "; ".join(r.describe() for r in redundant)
            raise LayoutError(self.layout.file, detail,
                              redundant[0].element)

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
        if name in self._source_input:
            self._source_value[self._source_input[name]] = value
        elif name in self._target_row:
            self._targets[self._target_row[name]] = value
        else:
            raise KeyError(f"unknown input {name!r}: expected one of {', '.join(self.inputs)}")

    def set_command(self, actuator: str, value: float) -> None:
        """Command an actuator: clutch apply pressure (Pa) or actuator torque (N·m)."""
        act = self.layout.actuators.get(actuator)
        if act is None:
            known = ", ".join(self.layout.actuators) or "none"
            raise KeyError(f"unknown actuator {actuator!r}: expected one of {known}")
        value = float(value)
        if not math.isfinite(value) or not act.minimum <= value <= act.maximum:
            raise ValueError(f"actuator {actuator!r}: expected a value in [{act.minimum:g}, "
                             f"{act.maximum:g}] {act.unit}, got {value!r}")
        self.commands[actuator] = value
        self._refresh_commands()

    def set_mode(self, mode: str) -> None:
        """Apply a mode of the layout: its actuator commands (e.g. chain_tc AWD)."""
        if mode not in self.layout.modes:
            raise KeyError(f"unknown mode {mode!r}: expected one of "
                           f"{', '.join(self.layout.modes) or '(none)'}")
        for actuator, value in self.layout.modes[mode].items():
            self.commands[actuator] = value
        self._refresh_commands()

    def _refresh_commands(self) -> None:
        for i, e in enumerate(self._tactuators):
            self._tact_value[i] = self.commands[e.actuator]

    def set_speeds(self, speeds: dict[str, float]) -> None:
        """Prescribe some shaft speeds; the others follow the permanent constraints.

        The given speeds are held; every other shaft takes the J-weighted least change from its
        current speed that satisfies J_C·ω = v, so the network starts consistent (no impulse
        in the first step). Speeds that contradict the constraints are refused.
        """
        fixed = {}
        for name, value in speeds.items():
            if name not in self._index:
                raise KeyError(f"unknown shaft {name!r}: expected one of "
                               f"{', '.join(self.shaft_names)}")
            fixed[self._index[name]] = float(value)
        omega = self.omega.copy()
        for i, value in fixed.items():
            omega[i] = value
        free = [i for i in range(self._n) if i not in fixed]
        if self._rows and free:
            jc, rhs = self._jc_perm, self._targets - self._jc_perm @ omega
            a = jc[:, free]
            jinv = 1.0 / self._inertia[free]
            # least J-weighted change δ of the free speeds with A·δ = rhs
            delta = jinv * (a.T @ (np.linalg.pinv((a * jinv) @ a.T) @ rhs))
            omega[free] += delta
        residual = self._jc_perm @ omega - self._targets if self._rows else np.zeros(0)
        if residual.size and np.abs(residual).max() > 1e-8 * (1.0 + np.abs(omega).max()):
            worst = self._rows[int(np.abs(residual).argmax())].element
            raise ValueError(f"the speeds {speeds} contradict element {worst!r}")
        self.omega = omega
        for i, st in enumerate(self._clutch_states):
            st.stuck = False
            st.direction = float(np.sign(self._cl[i] @ self.omega))
        self.reset_ledger()

    def reset_ledger(self) -> None:
        ke = self.kinetic_energy()
        self.ledger = EnergyLedger(kinetic=ke, kinetic_initial=ke)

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
        rec = self._record
        if rec.config is None:
            return 0.0
        row = self._row_of_element[element]
        return float(rec.lam[rec.config.rows.index(row)] / rec.dt)

    def element_torque(self, element: str, shaft: str) -> float:
        """Torque (N·m) that ``element`` applied to ``shaft`` during the last step."""
        i = self._index[shaft]
        e = self._elements.get(element)
        if e is None:
            raise KeyError(f"unknown element {element!r}")
        rec = self._record
        if isinstance(e, Clutch):
            c = self._clutch_index[element]
            return float(-self._cl[c, i] * rec.clutch_torque[c])
        if isinstance(e, ViscousCoupling):
            k = self._viscous.index(e)
            dw = float(self._vc[k] @ rec.omega_end)
            tau = e.coefficients[0] * dw + float(rec.vc_torque[k])
            return float(-self._vc[k, i] * tau)
        if isinstance(e, TorqueSource):
            return float(self._source_value[self._sources.index(e)] * (e.shaft == shaft))
        if isinstance(e, TorqueActuator):
            k = self._tactuators.index(e)
            return float(self._tact_dir[k, i] * self._tact_value[k])
        if rec.config is None:
            return 0.0
        pos = rec.config.rows.index(self._row_of_element[element])
        return float(-rec.config.jt[pos, i] * rec.lam[pos] / rec.dt)

    def clutch(self, name: str) -> ClutchStatus:
        i = self._clutch_index[name]
        st = self._clutch_states[i]
        kin, sta = self._capacity[i]
        state = "stuck" if st.stuck else ("slipping" if sta > 0.0 else "open")
        return ClutchStatus(state, float(self._cl[i] @ self.omega),
                            float(self._record.clutch_torque[i]), float(self._pressure[i]),
                            float(kin), float(sta))

    @property
    def powers(self) -> dict[str, float]:
        """Mean power (W) each source, actuator and speed source put in during the last step."""
        return dict(self._record.powers)

    @property
    def losses(self) -> dict[str, float]:
        """Mean power (W) each element dissipated during the last step (all ≥ 0)."""
        return dict(self._record.losses)

    def mesh_mode(self, element: str) -> str:
        """Which port drove the element's mesh in the last step: 'a', 'b' or 'none'."""
        return ("none", "a", "b")[self._modes[self._row_of_element[element]]]

    # --- the step ---------------------------------------------------------------------

    def _config(self, dt: float, stuck: tuple[bool, ...]) -> _Config:
        key = (dt, tuple(self._modes[i] for i in self._lossy), stuck)
        cfg = self._configs.get(key)
        if cfg is not None:
            return cfg
        n = self._n
        jt_rows = []
        for i in range(len(self._rows)):
            mode = self._modes[i]
            if mode == MODE_A:
                jt_rows.append(self._ca[i] + self._eta_ab[i] * self._cb[i])
            elif mode == MODE_B:
                jt_rows.append(self._eta_ba[i] * self._ca[i] + self._cb[i])
            else:
                jt_rows.append(self._jc_perm[i])
        active_cl = [c for c, s in enumerate(stuck) if s]
        rows = tuple(range(len(self._rows))) + tuple(len(self._rows) + c for c in active_cl)
        jc = np.vstack([self._jc_perm, self._cl[active_cl]]).reshape(-1, n)
        jt = np.vstack([np.array(jt_rows).reshape(-1, n), self._cl[active_cl]]).reshape(-1, n)
        m = jc.shape[0]
        implicit = np.diag(self._inertia) + dt * self._damping
        explicit = np.diag(self._inertia)
        kkt = np.zeros((n + m, n + m))
        kkt[:n, :n] = implicit
        kkt[:n, n:] = jt.T
        kkt[n:, :n] = jc
        inv = _inverse(kkt)
        cfg = _Config(k_omega=inv[:, :n] @ explicit, k_torque=inv[:, :n].copy(),
                      k_target=inv[:, n:].copy(), jt=jt, rows=rows)
        self._configs[key] = cfg
        return cfg

    def _update_clutch_capacities(self) -> None:
        for i, c in enumerate(self._clutches):
            law = c.pressure
            if isinstance(law, ActuatorPressure):
                p = self.commands[law.actuator]
            elif isinstance(law, ConstantPressure):
                p = law.value
            else:
                p = law.preload + law.gain * abs(self._sensed[i])
            self._pressure[i] = p
            self._capacity[i] = c.friction.capacity(p)

    def step(self, dt: float) -> None:
        """Advance the network by dt seconds."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt!r}")
        omega = self.omega
        self._update_clutch_capacities()
        states = self._clutch_states
        for i, st in enumerate(states):
            st.changes = 0
            if not st.stuck:
                slip = float(self._cl[i] @ omega)
                if slip != 0.0:
                    st.direction = 1.0 if slip > 0.0 else -1.0
        base_torque = self._source_value @ self._source_dir + self._tact_value @ self._tact_dir
        vc_torque = self._viscous_torques(omega)
        flips = dict.fromkeys(self._lossy, 0)
        frozen: set[int] = set()
        eps = self.power_threshold * dt
        # Every iteration that changes something uses up one unit of a finite budget (two
        # changes per clutch, three flips per mesh, one drop per viscous term), so this
        # many iterations always reach a consistent set.
        limit = 2 * len(states) + 3 * len(self._lossy) + len(self._vc_nonlinear) + 2

        for _ in range(limit):
            stuck = tuple(st.stuck for st in states)
            cl_torque = np.array([0.0 if st.stuck else self._capacity[i, 0] * st.direction
                                  for i, st in enumerate(states)])
            torque = base_torque - cl_torque @ self._cl if len(states) else base_torque
            if self._vc_nonlinear:
                torque = torque - vc_torque @ self._vc
            cfg = self._config(dt, stuck)
            targets = np.concatenate([self._targets, np.zeros(len(cfg.rows) - len(self._rows))])
            sol = cfg.k_omega @ omega + cfg.k_torque @ (dt * torque) + cfg.k_target @ targets
            omega_new = sol[: self._n]
            lam = sol[self._n :]
            changed = self._update_clutches(cfg, lam, omega_new, dt)
            changed |= self._update_meshes(lam, omega_new, eps, flips, frozen)
            if self._vc_nonlinear:
                changed |= self._drop_reversing_viscous(omega, omega_new, vc_torque)
            if not changed:
                break
        self._commit(cfg, lam, omega, omega_new, dt, cl_torque, vc_torque)

    def _viscous_torques(self, omega: np.ndarray) -> np.ndarray:
        if not self._vc_nonlinear:
            return np.zeros(len(self._viscous))
        dw = self._vc @ omega
        return np.array([v.nonlinear_torque(float(d)) for v, d in zip(self._viscous, dw,
                                                                          strict=True)])

    def _drop_reversing_viscous(self, omega: np.ndarray, omega_new: np.ndarray,
                                vc_torque: np.ndarray) -> bool:
        """An explicit non-linear viscous torque whose slip reverses within the step would do
        negative work; near Δω = 0 it is O(Δω²), so it is dropped for that step."""
        changed = False
        before, after = self._vc @ omega, self._vc @ omega_new
        for k in self._vc_nonlinear:
            if vc_torque[k] != 0.0 and before[k] * after[k] < 0.0:
                vc_torque[k] = 0.0
                changed = True
        return changed

    def _update_clutches(self, cfg: _Config, lam: np.ndarray, omega_new: np.ndarray,
                         dt: float) -> bool:
        changed = False
        n_perm = len(self._rows)
        if self._release_infeasible_lock(omega_new):
            return True
        for i, st in enumerate(self._clutch_states):
            if st.changes >= 2:
                continue
            kin, sta = self._capacity[i]
            if st.stuck:
                torque = lam[cfg.rows.index(n_perm + i)] / dt
                if abs(torque) > sta:
                    st.stuck, st.direction = False, (1.0 if torque > 0.0 else -1.0)
                    st.changes += 1
                    changed = True
            elif sta > 0.0:
                slip_new = float(self._cl[i] @ omega_new)
                if slip_new * st.direction <= 0.0:
                    st.stuck = True
                    st.changes += 1
                    changed = True
        return changed

    def _release_infeasible_lock(self, omega_new: np.ndarray) -> bool:
        """Stuck clutches whose rows contradict the rest (e.g. both packs of a lock while a rig
        forces a speed difference) leave a least-squares solution that slips where it should
        not. Release the one that slips most, in the direction it slips, and solve again."""
        tol = 1e-8 * (1.0 + float(np.abs(omega_new).max(initial=0.0)))
        worst, worst_slip = -1, 0.0
        for i, st in enumerate(self._clutch_states):
            if st.stuck and st.changes < 2:
                slip = float(self._cl[i] @ omega_new)
                if abs(slip) > tol and abs(slip) > abs(worst_slip):
                    worst, worst_slip = i, slip
        if worst < 0:
            return False
        st = self._clutch_states[worst]
        st.stuck, st.direction = False, (1.0 if worst_slip > 0.0 else -1.0)
        st.changes += 1
        return True

    def _update_meshes(self, lam: np.ndarray, omega_new: np.ndarray, eps: float,
                       flips: dict[int, int], frozen: set[int]) -> bool:
        changed = False
        for i in self._lossy:
            if i in frozen:
                continue
            q_a = lam[i] * float(self._ca[i] @ omega_new)  # energy given by port a
            q_b = lam[i] * float(self._cb[i] @ omega_new)  # energy given by port b
            mode = self._modes[i]
            if mode == MODE_A:
                new = mode if q_b <= 0.0 else (MODE_B if q_b > eps else MODE_N)
            elif mode == MODE_B:
                new = mode if q_a <= 0.0 else (MODE_A if q_a > eps else MODE_N)
            else:
                new = MODE_A if q_a > eps else (MODE_B if q_b > eps else MODE_N)
            if new != mode:
                flips[i] += 1
                if flips[i] > 2:
                    new = MODE_N
                    frozen.add(i)
                self._modes[i] = new
                changed = True
        return changed

    def _commit(self, cfg: _Config, lam: np.ndarray, omega: np.ndarray, omega_new: np.ndarray,
                dt: float, cl_torque: np.ndarray, vc_torque: np.ndarray) -> None:
        # The work of every torque is counted at ω⁺ (module docstring).
        w = omega_new
        n_perm = len(self._rows)
        transmitted = cl_torque.copy()
        for pos, row in enumerate(cfg.rows):
            if row >= n_perm:
                transmitted[row - n_perm] = lam[pos] / dt
        powers: dict[str, float] = {}
        losses: dict[str, float] = {}
        for k, s in enumerate(self._sources):
            powers[s.name] = self._source_value[k] * float(self._source_dir[k] @ w)
        for k, a in enumerate(self._tactuators):
            powers[a.name] = self._tact_value[k] * float(self._tact_dir[k] @ w)
        for name, row in self._target_row.items():
            powers[self._rows[row].element] = -float(lam[row] * (self._jc_perm[row] @ w)
                                                     ) / dt
        for i in self._lossy:
            # (J_T − J_C)·ω⁺ of the row, written through the energy the driving port gives,
            # so that a consistent mode gives a loss ≥ 0 exactly, not merely to rounding.
            mode = self._modes[i]
            if mode == MODE_A:
                loss = (1.0 - self._eta_ab[i]) * -float(lam[i] * (self._cb[i] @ w))
            elif mode == MODE_B:
                loss = (1.0 - self._eta_ba[i]) * -float(lam[i] * (self._ca[i] @ w))
            else:
                loss = 0.0
            name = self._rows[i].element
            losses[name] = losses.get(name, 0.0) + loss / dt
        for c, clutch in enumerate(self._clutches):
            slip = float(self._cl[c] @ w)
            st = self._clutch_states[c]
            # Slipping: kinetic torque × slip⁺ (same sign by the state machine). Stuck: slip⁺
            # is zero up to rounding, and so is the work; a lock-up's impact loss is part of
            # the step's numerical dissipation.
            friction = 0.0 if st.stuck else transmitted[c] * slip
            drag = clutch.friction.viscous_drag
            losses[clutch.name] = friction + drag * slip * slip
            transmitted[c] += drag * slip
        for k, v in enumerate(self._viscous):
            dw = float(self._vc[k] @ w)
            losses[v.name] = (v.coefficients[0] * dw + vc_torque[k]) * dw
        for i, s in enumerate(self.layout.shafts):
            if s.damping:
                losses[f"{s.name}.drag"] = s.damping * float(w[i]) ** 2

        self.omega = omega_new.copy()
        self.time += dt
        self._record = _StepRecord(lam=lam, config=cfg, dt=dt, omega_end=w,
                                   vc_torque=vc_torque.copy(), clutch_torque=transmitted,
                                   powers=powers, losses=losses)
        self._update_sensed(dt)
        led = self.ledger
        for p in powers.values():
            if p >= 0.0:
                led.input += p * dt
            else:
                led.output -= p * dt
        led.loss += sum(losses.values()) * dt
        jump = omega_new - omega
        led.numerical += 0.5 * float(self._inertia @ (jump * jump))
        led.kinetic = self.kinetic_energy()

    def _update_sensed(self, dt: float) -> None:
        for i, c in enumerate(self._clutches):
            law = c.pressure
            if isinstance(law, TorqueSensingPressure):
                measured = self.element_torque(law.element, law.shaft)
                alpha = 1.0 if law.lag <= 0.0 else dt / (law.lag + dt)
                self._sensed[i] += alpha * (measured - self._sensed[i])


def _inverse(kkt: np.ndarray) -> np.ndarray:
    """Inverse of the KKT matrix; the pseudo-inverse when active rows are dependent at run time
    (e.g. a locked clutch parallel to speed sources), which picks the minimum-norm forces."""
    try:
        inv = np.linalg.inv(kkt)
        if np.allclose(inv @ kkt, np.eye(kkt.shape[0]), atol=1e-8):
            return inv
    except np.linalg.LinAlgError:
        pass
    return np.linalg.pinv(kkt, rcond=1e-12)
