"""Fuzzing the boundary: broken configuration files of every kind and broken command lines.

Each case starts from a real file in config/ and breaks it (keys dropped, wrong types,
strings for numbers, NaN/inf/huge/tiny/negative numbers, lists and mappings where scalars go,
unknown keys; or the text truncated, bytes spliced in, a binary file, an alias bomb), then runs
``awd`` in-process on it. Every case must end in one of two ways: exit 2 with one line on
stderr and no traceback, or exit 0 with finite results. The runs use a copy of config/
(AWD_CONFIG_DIR) and write nothing else: the repository's config/ and bags/ are checked
unchanged at the end. The default run is bounded (a few hundred cases, well under 25 s); the
``slow`` profile generates ten times as many.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import os
import shutil
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from awd_tools.cli import main
from conftest import ROOT

CONFIG = ROOT / "config"

# the real files a kind of mutant starts from, and the run that reads it ({file}: the mutant)
KINDS: dict[str, tuple[tuple[str, ...], list[str]]] = {
    "layout": (("drivelines/haldex.yaml",),
               ["run", "launch", "--layout", "{file}", "--ecu", "haldex"]),
    "layout_rig": (tuple(sorted(f"drivelines/{p.name}"
                                for p in (CONFIG / "drivelines").glob("*.yaml"))),
                   ["rig", "{file}", "--json"]),
    "vehicle": (("vehicles/thesis.yaml", "vehicles/thesis_one_gear.yaml"),
                ["run", "launch", "--vehicle", "{file}"]),
    "scenario": (tuple(sorted(f"scenarios/{p.name}"
                              for p in (CONFIG / "scenarios").glob("*.yaml"))),
                 ["run", "{file}", "--layout", "haldex"]),
    "surfaces": (("surfaces.yaml",), ["run", "mu_transition"]),
    "calibration": (("ecu/haldex.yaml", "ecu/active_torque_bias.yaml"),
                    ["run", "mu_transition", "--layout", "{calibration_layout}", "--ecu",
                     "{calibration_ecu}", "--calibration", "{file}"]),
}
RUN = ["--transport", "direct", "--no-bag", "--duration", "0.05", "--json"]

# values that have broken readers before: truthy strings, non-finite, huge, tiny, wrong shape
SPECIAL: list[Any] = [None, True, False, "no", "yes", "", "1e308", "nan", ".inf", "-1e-300",
                      math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-300, 0, -1, 10**400,
                      [None], ["x"], {"x": 1}, "5 Pa", "300 mm", "4500 rpm", "x" * 300]
VALUES = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.text(max_size=12),
    st.lists(st.integers(-5, 5), max_size=3),
    st.dictionaries(st.text(max_size=5), st.integers(-5, 5), max_size=2),
)
BOMB = "\n".join(["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
                 + [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]"
                    for i in range(1, 12)])

OUTCOMES: Counter[str] = Counter()  # per kind and outcome, reported by the last test


def _nodes(data: Any, out: list[tuple[Any, Any]] | None = None) -> list[tuple[Any, Any]]:
    """Every (container, key) of a parsed document, depth first."""
    out = [] if out is None else out
    items = (data.items() if isinstance(data, dict)
             else enumerate(data) if isinstance(data, list) else ())
    for key, value in items:
        out.append((data, key))
        _nodes(value, out)
    return out


@st.composite
def structural(draw: st.DrawFn, data: Any) -> str:
    """The document with one to three of its nodes dropped, replaced, scaled (numbers) or
    given a stranger."""
    data = copy.deepcopy(data)
    for _ in range(draw(st.sampled_from((1, 1, 2, 3)))):
        nodes = _nodes(data)
        if not nodes:
            break
        container, key = draw(st.sampled_from(nodes))
        action = draw(st.sampled_from(("drop", "replace", "unknown", "scale", "scale")))
        value = container[key]
        if action == "scale" and isinstance(value, int | float) and not isinstance(value, bool):
            container[key] = value * draw(st.sampled_from((0.0, 0.5, 0.9, 1.1, 2.0, -1.0)))
        elif action == "drop":
            del container[key]
        elif action == "replace":
            container[key] = draw(VALUES)
        elif isinstance(container, dict):
            container[draw(st.sampled_from(("colour", "Mass", "x", "", "1")))] = draw(VALUES)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


@st.composite
def textual(draw: st.DrawFn, text: str) -> bytes:
    """The file's bytes cut, spliced with random bytes, replaced by binary, or a bomb."""
    raw = text.encode()
    action = draw(st.sampled_from(("cut", "splice", "binary", "bomb", "alias")))
    if action == "cut":
        return raw[:draw(st.integers(0, len(raw)))]
    if action == "splice":
        at = draw(st.integers(0, len(raw)))
        return raw[:at] + draw(st.binary(min_size=1, max_size=8)) + raw[at:]
    if action == "binary":
        return draw(st.binary(max_size=64))
    if action == "bomb":
        return BOMB.encode()
    return (text + "\nextra: &e {a: 1}\nmore: *e\n").encode()  # a stray alias: unknown keys


def _mutants_of(relative: str) -> st.SearchStrategy[tuple[str, bytes]]:
    text = (CONFIG / relative).read_text(encoding="utf-8")
    data = yaml.safe_load(text)
    broken = st.one_of(structural(data).map(str.encode), structural(data).map(str.encode),
                       textual(text))
    return st.tuples(st.just(relative), broken)


def mutants(kind: str) -> st.SearchStrategy[tuple[str, bytes]]:
    """(the real file it started from, a broken version of it) of this kind."""
    return st.sampled_from(KINDS[kind][0]).flatmap(_mutants_of)


def run_awd(argv: list[str]) -> tuple[int, str, str]:
    """``awd argv`` in-process: (exit code, stdout, stderr); an exception escaping main (a
    traceback) fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's usage errors
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


def check(kind: str, argv: list[str]) -> None:
    """The boundary's promise for one case (module docstring)."""
    code, out, err = run_awd(argv)
    assert "Traceback" not in err, (argv, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "error" in lines[0], (argv, err)
        OUTCOMES[f"{kind}: refused"] += 1
        return
    assert code == 0, (argv, code, err)
    if out.lstrip().startswith(("{", "[")):
        result = json.loads(out)
        for item in result if isinstance(result, list) else [result]:
            assert item.get("finite", True) is True, (argv, item)
            assert all(item.get(k, 0.0) is not None for k in ("torque_front", "torque_rear"))
    OUTCOMES[f"{kind}: ran"] += 1


@pytest.fixture(scope="module")
def config_copy(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """A copy of config/ as AWD_CONFIG_DIR, for the whole module."""
    folder = tmp_path_factory.mktemp("fuzz") / "config"
    shutil.copytree(CONFIG, folder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("AWD_CONFIG_DIR", str(folder))
        mp.chdir(folder.parent)  # anything relative lands in the temp dir
        yield folder


def _snapshot() -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(ROOT)): (p.stat().st_size, p.stat().st_mtime_ns)
            for folder in (ROOT / "config", ROOT / "bags") for p in sorted(folder.rglob("*"))}


BEFORE = _snapshot()
_serial = iter(range(10**9))


def fuzz_file(config_copy: Path, kind: str, mutant: tuple[str, bytes]) -> None:
    """Write the mutant where its kind is read from and run the command that reads it."""
    relative, content = mutant
    argv = KINDS[kind][1]
    if kind == "surfaces":  # read from the config directory itself
        path = config_copy / relative
        path.write_bytes(content)
        stamp = next(_serial)
        os.utime(path, ns=(stamp, stamp))  # a new modification time: not the cached file
    else:
        path = config_copy.parent / f"mutant_{next(_serial)}.yaml"
        path.write_bytes(content)
        if kind == "calibration":  # its pack is named relative to the file
            path = config_copy / "ecu" / path.name
            path.write_bytes(content)
    try:
        ecu = Path(relative).stem  # a calibration's strategy, on its own layout
        args = [a.replace("{file}", str(path)).replace("{calibration_layout}", ecu).replace(
            "{calibration_ecu}", ecu) for a in argv]
        check(kind, args if args[0] == "rig" else [*args, *RUN])
    finally:
        if kind == "surfaces":
            shutil.copy(CONFIG / relative, path)


BOUNDED = {"deadline": None, "database": None, "derandomize": True,  # the same cases each run
           "suppress_health_check": [HealthCheck.function_scoped_fixture, HealthCheck.too_slow]}


@pytest.mark.parametrize("kind", sorted(KINDS))
@settings(max_examples=35, **BOUNDED)
@given(data=st.data())
def test_fuzzed_config_files_are_refused_in_one_line_or_run_finite(config_copy, kind, data):
    fuzz_file(config_copy, kind, data.draw(mutants(kind)))


@pytest.mark.slow
@pytest.mark.parametrize("kind", sorted(KINDS))
@settings(max_examples=350, **{**BOUNDED, "derandomize": False})
@given(data=st.data())
def test_fuzzed_config_files_long_profile(config_copy, kind, data):
    fuzz_file(config_copy, kind, data.draw(mutants(kind)))


# --- command lines -----------------------------------------------------------------------

BAD_NUMBERS = ("0", "-1", "inf", "-inf", "nan", "1e308", "-1e308", "1e-300", "", "x", "1,5",
               "0x10", "3601", "1e400", " 5", "5 s", "--", "-0")
NUMBERS = st.one_of(st.sampled_from(BAD_NUMBERS), st.floats().map(repr),
                    st.integers(-(10**6), 10**6).map(str), st.text(max_size=6))
DURATIONS = st.sampled_from((*BAD_NUMBERS, "0.02", "0.05", "1e-3", ".03"))  # valid: short
LAYOUTS = ("open_real", "haldex", "chain_tc", "tv_tc", "fwd", "nope", "", "../x", "a\x00b")
NAMES = ("haldex", "warp", "brake_fl", "CL", "tv_left", "", "=", "haldex ", "x" * 200)
COMMANDS = st.builds(lambda n, v: f"{n}={v}", st.sampled_from(NAMES), NUMBERS) | st.text(
    max_size=10)


def _options(pairs: dict[str, st.SearchStrategy[str]]) -> st.SearchStrategy[list[str]]:
    """Some of these options, each with a drawn value, in a drawn order."""
    option = st.sampled_from(sorted(pairs)).flatmap(
        lambda name: pairs[name].map(lambda value: [name, value]))
    return st.lists(option, max_size=4).map(lambda xs: [a for x in xs for a in x])


RUN_ARGS = st.tuples(
    st.sampled_from(("launch", "mu_transition", "tip_in", "nope", "", "../x", "x.yaml")),
    _options({"--duration": DURATIONS, "--command": COMMANDS,
              "--layout": st.sampled_from(LAYOUTS),
              "--vehicle": st.sampled_from(("thesis", "thesis_one_gear", "nope", "")),
              "--ecu": st.sampled_from(("passive", "fixed", "haldex", "torque_vectoring",
                                        "nope")),
              "--sensors": st.sampled_from(("production", "ideal", "perfect")),
              "--timeout": NUMBERS, "--baseline": st.sampled_from(("fwd", "nope:x", ":"))}),
).map(lambda t: ["run", t[0], "--transport", "direct", "--no-bag", "--json",
                 "--duration", "0.05", *t[1]])
SWEEPS = st.builds(lambda a, b, n: f"{a}:{b}:{n}", NUMBERS, NUMBERS,
                   st.sampled_from(("0", "1", "3", "-2", "1001", "x", "2.5", "")))
RIG_ARGS = st.tuples(
    st.lists(st.sampled_from(LAYOUTS), max_size=2),
    _options({"--input-torque": NUMBERS, "--dw": NUMBERS, "--sweep-torque": SWEEPS,
              "--sweep-dw": SWEEPS, "--mode": st.sampled_from(("AWD", "2WD", "nope")),
              "--command": COMMANDS}),
).map(lambda t: ["rig", *t[0], *t[1], "--json"])
TOOL_ARGS = st.tuples(
    st.sampled_from(("info", "analyze", "regress", "compare")),
    st.sampled_from(("nope", "", "{garbage}", "{folder}")),
    _options({"--tolerance": NUMBERS, "--json": st.just("--json")}),
).map(lambda t: [t[0], t[1], *t[2]] if t[0] == "regress" else [t[0], t[1]])
JUNK_ARGS = st.lists(st.sampled_from(("run", "rig", "info", "layouts", "scenarios", "--json",
                                      "--duration", "--command", "-x", "--", "launch")) |
                     st.text(max_size=8), max_size=5)
CLI_CASES = st.one_of(RUN_ARGS, RIG_ARGS, TOOL_ARGS, JUNK_ARGS)


def fuzz_cli(config_copy: Path, argv: list[str]) -> None:
    garbage = config_copy.parent / "garbage.mcap"
    garbage.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)))
    (config_copy.parent / "folder").mkdir(exist_ok=True)
    args = [a.replace("{garbage}", str(garbage)).replace(
        "{folder}", str(config_copy.parent / "folder")) for a in argv]
    check(args[0] if args and args[0] in ("run", "rig") else "other command", args)


@settings(max_examples=120, **BOUNDED)
@given(argv=CLI_CASES)
def test_fuzzed_command_lines_are_refused_in_one_line_or_run_finite(config_copy, argv):
    fuzz_cli(config_copy, argv)


@pytest.mark.slow
@settings(max_examples=1200, **{**BOUNDED, "derandomize": False})
@given(argv=CLI_CASES)
def test_fuzzed_command_lines_long_profile(config_copy, argv):
    fuzz_cli(config_copy, argv)


def test_the_fuzzing_wrote_nothing_outside_its_temp_dir_and_reached_both_outcomes():
    """Last in the module: the repository's config/ and bags/ as they were; and every kind
    was both refused and run (a fuzzer that only ever broke the YAML would test little)."""
    assert _snapshot() == BEFORE
    print("fuzzed cases:", dict(sorted(OUTCOMES.items())))
    if OUTCOMES:  # the file cases ran in this session (not deselected)
        for kind in KINDS:
            assert OUTCOMES[f"{kind}: refused"] > 0 and OUTCOMES[f"{kind}: ran"] > 0, kind
