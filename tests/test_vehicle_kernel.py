"""The compiled tyre/body kernel against the reference tyre functions, state by state."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from awd_plant.physics import vehicle_kernel as kernel
from awd_plant.physics.road import Road, Segment
from awd_plant.physics.tyre import combined_forces, load_surfaces, low_speed_damped
from awd_plant.physics.vehicle import WHEELS, Vehicle
from awd_plant.runner.config import load_vehicle
from conftest import ROOT, layout

SURFACES = load_surfaces(ROOT / "config" / "surfaces.yaml")


def test_kernel_tyre_forces_match_the_reference_functions():
    """With the reference car's load-sensitive tyre, steering compliance and suspension."""
    p = load_vehicle("thesis").params
    sus = p.suspension
    road = Road("wet", (Segment("ice", x_start=5.0), Segment("snow", y_min=0.0, x_start=8.0)))
    car = Vehicle(p, layout("open_ideal"), road, SURFACES)
    rng = np.random.default_rng(3)
    damped = 0
    for k in range(400):
        slow = k % 2  # every other sample at walking pace: the low-speed damping acts
        car.body.a[:] = [rng.uniform(0, 12), rng.uniform(-2, 2), rng.uniform(-0.3, 0.3),
                         rng.uniform(0, 0.6 if slow else 30), rng.uniform(-0.3, 0.3) if slow
                         else rng.uniform(-1, 1), rng.uniform(-0.05, 0.05) if slow
                         else rng.uniform(-0.5, 0.5), rng.uniform(-5, 5), rng.uniform(-5, 5),
                         *rng.uniform(-0.05, 0.05, 4)]
        car._wheel[:, kernel.KAPPA] = rng.uniform(-0.5, 0.5, 4)
        previous_fy = rng.uniform(-3000.0, 3000.0, 4)
        car._wheel[:, kernel.FY_LAST] = previous_fy
        car._wheel[:, kernel.TAN_ALPHA] = rng.uniform(-0.2, 0.2, 4)
        steer = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0, 0.0])
        omega = rng.uniform(0, 2.0, 4) if slow else rng.uniform(0, 100, 4)
        load = np.zeros(4)
        fxb, fyb, mz = kernel.tyre_forces(car.body.a, car._wheel, omega, steer, car._par,
                                          car._geo, car._mf, car._seg,
                                          car._default_surface, False, load, 1e-3)
        b = car.body
        wb = p.wheelbase
        pos, static = p.wheel_positions(), p.static_loads()
        sum_x = sum_y = moment = 0.0
        # suspension.py's transfers, and steering.py's compliance
        long_t = (sus.pitch_stiffness * b.pitch + sus.pitch_damping * b.pitch_rate) / (2 * wb)
        lateral = {"f": (sus.roll_stiffness_front * b.roll + sus.roll_damping_front * b.roll_rate
                         + p.mass * b.ay * p.cg_to_rear / wb * sus.roll_centre_front) / p.track,
                   "r": (sus.roll_stiffness_rear * b.roll + sus.roll_damping_rear * b.roll_rate
                         + p.mass * b.ay * p.cg_to_front / wb * sus.roll_centre_rear) / p.track}
        steer = steer - np.array([1.0, 1.0, 0.0, 0.0]) * p.steering.trail \
            / p.steering.stiffness * previous_fy
        for i, w in enumerate(WHEELS):
            xi, yi = pos[w]
            fz = (static[w] + (long_t if w[0] == "f" else -long_t)
                  - (1 if yi > 0 else -1) * lateral[w[0]])
            wx = b.x + math.cos(b.yaw) * xi - math.sin(b.yaw) * yi
            wy = b.y + math.sin(b.yaw) * xi + math.cos(b.yaw) * yi
            surface = SURFACES[road.surface_at(wx, wy)]
            fx, fy = combined_forces(car.wheels[w].kappa, math.atan(car.wheels[w].tan_alpha),
                                     max(fz, 0.0), surface, p.tyre)
            # the contact patch's velocity in the wheel frame, and the low-speed damping
            vxi, vyi = b.vx - b.r * yi, b.vy + b.r * xi
            c, s = math.cos(steer[i]), math.sin(steer[i])
            vcx, vcy = c * vxi + s * vyi, -s * vxi + c * vyi
            cap = 0.5 * car._geo[i, 4] / (p.tyre.radius ** 2 * 1e-3)
            fx, fy = low_speed_damped(fx, fy, omega[i] * p.tyre.radius - vcx, vcx, vcy,
                                      max(fz, 0.0), surface, p.tyre, cap)
            damped += abs(vcx) < p.tyre.low_speed
            assert car.wheels[w].surface == surface.name
            assert (car.wheels[w].fx, car.wheels[w].fy) == pytest.approx((fx, fy), abs=1e-9)
            c, s = math.cos(steer[i]), math.sin(steer[i])
            bx, by = c * fx - s * fy, s * fx + c * fy
            sum_x, sum_y, moment = sum_x + bx, sum_y + by, moment + xi * by - yi * bx
            rolling = p.rolling_resistance * max(fz, 0.0) * p.tyre.radius * math.tanh(
                omega[i] / 0.5)
            assert load[i] == pytest.approx(-fx * p.tyre.radius - rolling, abs=1e-9)
        assert (fxb, fyb, mz) == pytest.approx((sum_x, sum_y, moment), abs=1e-8)
    assert damped > 300  # the low-speed branch was exercised


def test_cached_kernels_are_dropped_when_the_kernels_they_call_change(tmp_path):
    from awd_plant.physics.vehicle_kernel import drop_stale_cache  # noqa: PLC0415

    module, dep = tmp_path / "kernel.py", tmp_path / "dep.py"
    module.write_text("")
    dep.write_text("a = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    cached = [cache / "kernel.step-10.py311.nbi", cache / "kernel.step-10.py311.1.nbc"]
    other = cache / "dep.f-3.py311.nbi"
    for path in (*cached, other):
        path.write_text("x")
    assert drop_stale_cache(module, (dep,))  # no digest yet: dropped
    assert not any(p.exists() for p in cached) and other.exists()
    for path in cached:
        path.write_text("x")
    assert not drop_stale_cache(module, (dep,))  # unchanged sources: kept
    assert all(p.exists() for p in cached)
    dep.write_text("a = 2\n")
    assert drop_stale_cache(module, (dep,))  # a dependency changed: dropped
    assert not any(p.exists() for p in cached)


@pytest.mark.parametrize(("scenario", "layout"), [("launch", "haldex"),
                                                  ("split_mu_launch", "open_ideal"),
                                                  ("abs_stop", "haldex")])
def test_a_batch_of_steps_is_the_same_as_single_steps(scenario, layout):
    """Vehicle.advance(dt, input, 10) (the compiled loop the transports use) against ten
    Vehicle.step calls: the same state to the bit after 3 s of shifts, traction control
    (stepped in the kernel), ABS and the 10 ms controllers."""
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415
    from awd_plant.runner.driver import Driver  # noqa: PLC0415

    sc = load_scenario(scenario)
    single, batched = build_vehicle(sc, layout), build_vehicle(sc, layout)
    drive_single = Driver(sc, single.params.wheelbase)
    drive_batched = Driver(sc, batched.params.wheelbase)
    for _ in range(300):
        inputs = drive_single(single.time, single.body, 0.01)
        for _ in range(10):
            single.step(1e-3, inputs)
        batched.advance(1e-3, drive_batched(batched.time, batched.body, 0.01), 10)
    assert np.array_equal(single.net.omega, batched.net.omega)
    assert np.array_equal(single.body.a, batched.body.a)
    assert np.array_equal(single.wheel_array, batched.wheel_array)
    assert single.time == batched.time and single.gear == batched.gear
    assert single.tcs_reduction == batched.tcs_reduction
    assert single.pack_temperatures == batched.pack_temperatures


def test_a_control_tick_is_one_compiled_batch():
    """Between the plant's 10 ms updates nothing runs in Python: a 10 ms tick of 1 ms steps
    is one call of the compiled loop, with the automatic gearbox (not shifting) and with the
    one fixed ratio alike."""
    from awd_plant.physics.vehicle import DriverInput  # noqa: PLC0415
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    for vehicle in ("thesis", "thesis_one_gear"):
        car = build_vehicle(load_scenario("step_steer"), "haldex", vehicle)
        calls = []
        original = car.net.steps_through

        def counted(*args, original=original, calls=calls):
            calls.append(args[2])
            return original(*args)

        car.net.steps_through = counted
        for _ in range(50):
            car.advance(1e-3, DriverInput(throttle=0.2), 10)
        assert car.tcu is None or car.tcu.shifts == 0
        assert calls == [10] * 50, (vehicle, calls[:12])


def test_the_networks_product_is_each_rows_dot_product_to_the_bit():
    """network_kernel._product sums eight rows at a time and the speed sources' terms after
    x's: each row must be the plain left-to-right dot product, bit for bit, for any sizes,
    row ranges and magnitudes (what the physics' bit-identity rests on)."""
    from awd_plant.physics.driveline.network_kernel import _product  # noqa: PLC0415

    rng = np.random.default_rng(7)
    for _ in range(300):
        n_x, n_perm = int(rng.integers(1, 60)), int(rng.integers(0, 12))
        rows = int(rng.integers(1, 40))
        f = rng.normal(size=(rows, n_x + n_perm)) * 10.0 ** rng.integers(-8, 9, (rows, 1))
        x = rng.normal(size=n_x) * 10.0 ** rng.integers(-8, 9, n_x)
        x[rng.random(n_x) < 0.2] = 0.0
        targets = rng.normal(size=n_perm)
        target_rows = np.sort(rng.choice(n_perm, int(rng.integers(0, n_perm + 1)),
                                         replace=False)).astype(np.int64)
        first, last = sorted(int(v) for v in rng.integers(0, rows + 1, 2))
        sol = np.full(rows, np.pi)
        _product(f, x, n_x, targets, target_rows, first, last, sol)
        for r in range(rows):
            if not first <= r < last:
                assert sol[r] == np.pi  # rows outside the range are left alone
                continue
            v = 0.0
            for j in range(n_x):
                v += float(f[r, j]) * float(x[j])
            for row in target_rows:
                v += float(f[r, n_x + row]) * float(targets[row])
            assert sol[r] == v, (r, sol[r], v)


def test_the_arrays_physics_steps_reads_itself_are_the_vehicles():
    """physics_steps reads the body, the parameters, the wheels' shaft indices and ω at fixed
    positions of its state tuple (vehicle_kernel.S_*): they must be those arrays of the
    vehicle and its network, which an array added to the tuple shifts."""
    from awd_plant.physics import vehicle_kernel as kernel  # noqa: PLC0415
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    car = build_vehicle(load_scenario("launch"), "active_torque_bias")
    state = (*car._kernel_args, *car.net._args)
    assert state[kernel.S_BODY] is car.body.a
    assert state[kernel.S_PAR] is car._par
    assert state[kernel.S_WHEEL_IDX] is car._wheel_idx
    assert state[kernel.S_OMEGA] is car.net.omega
    assert state[kernel.S_TC] is car._tc_tables and state[kernel.S_PT_STATE] is car._pt_state
    assert state[kernel.S_CL_PAR] is car.net._cl_par and state[kernel.S_ISTATE] is car.net._istate


def test_every_kernel_the_physics_step_calls_is_inlined():
    """physics_steps and step_network are compiled without numba's runtime: a kernel they call
    that is not inlined would be its own compiled function, with the runtime, whose arrays
    would leak (network_kernel.py's module docstring states the rule)."""
    from numba.core.registry import CPUDispatcher  # noqa: PLC0415

    from awd_plant.physics import brakes, clutch_thermal, engine, shift_control  # noqa: PLC0415
    from awd_plant.physics import vehicle_kernel as kernel  # noqa: PLC0415
    from awd_plant.physics.driveline import network_kernel  # noqa: PLC0415

    # the compiled calls Python makes (the controllers' are their classes')
    outer = {"physics_steps", "_engage", "_select", "_initial_gear", "_update", "_edl_step",
             "_take_heat"}
    for module in (kernel, network_kernel, engine, shift_control, brakes, clutch_thermal):
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.__module__ == module.__name__:
                options = value.targetoptions
                if name in outer:
                    assert options.get("_nrt") is False, name
                else:
                    assert options.get("inline") == "always", f"{module.__name__}.{name}"
    assert network_kernel.step_network.targetoptions.get("_nrt") is False


_NO_ALLOCATIONS = """
from numba.core.runtime import rtsys
from awd_plant.physics.vehicle import DriverInput
from awd_plant.runner.build import build_vehicle
from awd_plant.runner.config import load_scenario
car = build_vehicle(load_scenario("launch"), "haldex")
steps_through, made = car.net.steps_through, [0, 0, 0]

def counted(*args):  # the compiled calls alone (the TCU's converter query is Python's)
    before = rtsys.get_allocation_stats()
    steps_through(*args)
    after = rtsys.get_allocation_stats()
    made[0] += after.alloc - before.alloc
    made[1] += after.mi_alloc - before.mi_alloc
    made[2] += args[2]

car.net.steps_through = counted
for _ in range(60):  # the first ticks build their configurations in Python (numpy only)
    car.advance(1e-3, DriverInput(throttle=1.0), 10)
print(*made)
"""


def test_the_compiled_physics_step_allocates_nothing():
    """The compiled steps of 60 ticks of a launch (600 steps, configurations built on the way)
    make no allocation of numba's runtime (counted with NUMBA_NRT_STATS, in a process of its
    own): nothing in the step allocates and nothing it calls runs with the runtime."""
    import os  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import sys  # noqa: PLC0415

    env = {**os.environ, "NUMBA_NRT_STATS": "1"}
    done = subprocess.run([sys.executable, "-c", _NO_ALLOCATIONS], env=env, capture_output=True,
                          text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["0", "0", "600"], done.stdout


def _launching_car():
    from awd_plant.runner.build import build_vehicle  # noqa: PLC0415
    from awd_plant.runner.config import load_scenario  # noqa: PLC0415

    return build_vehicle(load_scenario("launch"), "haldex")


def test_the_steps_working_arrays_carry_nothing_from_one_call_to_the_next():
    """The step's working arrays (the network's scratch beyond its solution, iwork and the
    third row of flags, the vehicle's work array) filled with garbage before every tick: the
    run is the same to the bit (each call sets them before it reads them)."""
    from awd_plant.physics.vehicle import DriverInput  # noqa: PLC0415

    clean, poisoned = _launching_car(), _launching_car()
    rng = np.random.default_rng(7)
    for _ in range(400):  # the first upshift at about 3.3 s
        clean.advance(1e-3, DriverInput(throttle=1.0), 10)
        net = poisoned.net
        net._scratch[:] = np.nan  # the solution too: the step rewrites it before it reads it
        net._iwork[:] = rng.integers(-5, 5, net._iwork.size)
        net._flags[2] = rng.random(net._flags.shape[1]) < 0.5
        poisoned._kernel_work[:] = np.nan
        poisoned.advance(1e-3, DriverInput(throttle=1.0), 10)
    assert clean.tcu.shifts > 0  # the shifts' single steps and new configurations included
    assert np.array_equal(clean.body.a, poisoned.body.a)
    assert np.array_equal(clean.net.omega, poisoned.net.omega)
    assert np.array_equal(clean.wheel_array, poisoned.wheel_array)
    assert np.array_equal(clean.net._ledger, poisoned.net._ledger)
    assert np.array_equal(clean.net._cl_state, poisoned.net._cl_state)


def test_a_miss_changes_no_integrated_state():
    """The first compiled call of a new car needs a configuration not yet built: it answers
    MISS with the body, ω, the observations, the clutches' and meshes' states, the books, the
    brakes and the actuators as they were (network_kernel.py's module docstring)."""
    from awd_plant.physics import vehicle_kernel as kernel  # noqa: PLC0415
    from awd_plant.physics.driveline.network_kernel import MISS  # noqa: PLC0415

    car = _launching_car()
    net = car.net
    kept = {"body": car.body.a, "omega": net.omega, "omega_start": net._omega_start,
            "end": net._end, "stuck": net._flags[0], "direction_sensed_heat": net._cl_state[3:],
            "modes": net._modes, "ledger": net._ledger, "energy": car._energy,
            "twist": net.twist, "brakes": car._brakes, "actuators": car._act,
            "tcu": car._tcu_state, "slow": car._slow, "packs": car.packs.state,
            "pack_rows": car._pack_rows}
    before = {name: array.copy() for name, array in kept.items()}
    answer = kernel.physics_steps(10, 1e-3, net.power_threshold * 1e-3, car._batch, 1.0,
                                  *car._controller_args, *car._kernel_args, *net._args)
    assert answer == MISS and car._batch[0] == 0
    for name, array in kept.items():
        assert np.array_equal(array, before[name], equal_nan=True), name


def test_the_kernels_cache_folder_is_numbas_own(tmp_path):
    """The stale-cache check and the first-run note look where numba caches the kernels: the
    module's __pycache__, or its folder under NUMBA_CACHE_DIR (numba's locator, asked)."""
    import os  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import sys  # noqa: PLC0415

    probe = ("from pathlib import Path; from awd_plant.physics import vehicle_kernel as k; "
             "print(k._cache_dir() == Path(k.physics_steps._cache._cache_path), k._cache_dir())")
    for extra in ({}, {"NUMBA_CACHE_DIR": str(tmp_path)}):
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"} | extra
        done = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                              text=True, timeout=120, check=False)
        same, folder = done.stdout.split()
        assert same == "True", (extra, done.stdout, done.stderr[-1000:])
    # Other kernels (the driveline's) cache beside it under NUMBA_CACHE_DIR: name the folder.
    folder = Path(folder)
    assert folder.parent == tmp_path and (folder / "vehicle_kernel.sources").exists(), folder
