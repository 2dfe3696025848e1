"""Benchmark: one step of the full AWD driveline network (engine + gearbox + centre coupling +
two axle differentials + four wheel shafts), timed on real runs.

Prints the median and 90th percentile µs per step (set the engine torque and four wheel loads,
then step) for several centre couplings, and the ratio against a reference run in the same
process: the same network solved the naive way, with np.linalg.solve on the full KKT system
every step. Run: `make bench` or `python bench/bench_driveline.py [--steps N]`.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from awd_plant.physics.driveline import Network, load_layout  # noqa: E402
from awd_plant.physics.driveline.compose import with_powertrain, with_wheel_loads  # noqa: E402

LAYOUTS = ("open_real", "haldex", "lsd_zf_2", "torsen", "viscous")
DT = 1e-3


def full_network(name: str) -> Network:
    layout = load_layout(ROOT / "config" / "drivelines" / f"{name}.yaml")
    net = Network(with_wheel_loads(with_powertrain(layout)))
    if "haldex" in layout.actuators:
        net.set_command("haldex", 4e5)
    net.set_speeds({"engine": 200.0})
    return net


def drive_inputs(steps: int, seed: int = 0) -> np.ndarray:
    """Engine torque and four wheel loads per step: a launch-like drive with tyre noise."""
    rng = np.random.default_rng(seed)
    engine = 180.0 + 20.0 * rng.standard_normal(steps)
    loads = -np.array([60.0, 60.0, 90.0, 90.0]) + 8.0 * rng.standard_normal((steps, 4))
    return np.column_stack([engine, loads])


def time_steps(net: Network, inputs: np.ndarray, batch: int = 100) -> list[float]:
    """µs per step, measured over batches of ``batch`` steps (timer overhead amortised)."""
    names = ["engine_torque", "load_fl", "load_fr", "load_rl", "load_rr"]
    per_step = []
    for start in range(0, len(inputs), batch):
        t0 = time.perf_counter()
        for row in inputs[start:start + batch]:
            for name, value in zip(names, row, strict=True):
                net.set_input(name, value)
            net.step(DT)
        per_step.append((time.perf_counter() - t0) / batch * 1e6)
    return per_step


def naive_reference(net: Network, inputs: np.ndarray, batch: int = 100) -> list[float]:
    """The same loss-free KKT system assembled and solved from scratch every step."""
    n = len(net.shaft_names)
    jc = net._jc_perm
    m = jc.shape[0]
    kkt = np.zeros((n + m, n + m))
    kkt[:n, :n] = np.diag(net._inertia)
    kkt[:n, n:], kkt[n:, :n] = jc.T, jc
    index = {s: i for i, s in enumerate(net.shaft_names)}
    cols = [index[s] for s in ("engine", "wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")]
    omega = net.omega.copy()
    rhs = np.zeros(n + m)
    per_step = []
    for start in range(0, len(inputs), batch):
        t0 = time.perf_counter()
        for row in inputs[start:start + batch]:
            torque = np.zeros(n)
            torque[cols] = row
            rhs[:n] = net._inertia * omega + DT * torque
            omega = np.linalg.solve(kkt, rhs)[:n]
        per_step.append((time.perf_counter() - t0) / batch * 1e6)
    return per_step


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=4_000, help="steps per layout and round")
    parser.add_argument("--rounds", type=int, default=5,
                        help="rounds; every round times each network once, interleaved, so "
                             "that the machine's slow spells spread over all of them")
    args = parser.parse_args()
    inputs = drive_inputs(args.steps)
    print(f"driveline step benchmark: {args.rounds} rounds × {args.steps} steps per network, "
          f"dt = {DT * 1e3:g} ms")
    nets = {name: full_network(name) for name in LAYOUTS}
    reference = full_network("open_real")
    samples: dict[str, list[float]] = {name: [] for name in ("naive", *LAYOUTS)}
    for k in range(args.rounds):
        samples["naive"] += naive_reference(reference, inputs)
        for name, net in nets.items():
            samples[name] += time_steps(net, inputs)
        print(f"round {k + 1}/{args.rounds} done", file=sys.stderr)
    ref_median = statistics.median(samples["naive"])
    print(f"{'network':<28} {'shafts':>6} {'median µs':>10} {'p90 µs':>8} {'vs naive':>9}")
    print(f"{'naive np.linalg.solve':<28} {'':>6} {ref_median:10.2f} "
          f"{np.percentile(samples['naive'], 90):8.2f} {1.0:9.2f}")
    for name, net in nets.items():
        median = statistics.median(samples[name])
        print(f"{'full AWD, ' + name:<28} {len(net.shaft_names):6d} {median:10.2f} "
              f"{np.percentile(samples[name], 90):8.2f} {median / ref_median:9.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
