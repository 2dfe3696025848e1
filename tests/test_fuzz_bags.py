"""Fuzzed bags (hypothesis): a recording cut at a random offset, with bytes flipped at random
positions, foreign files (random bytes, a valid MCAP of foreign topics, an empty directory or
file) and broken metadata.yaml files, given to every bag tool (info, analyze, compare,
regress, replay at a high rate). Each tool either exits 2 with one ``error:`` line, or exits 0
with finite KPIs — and then, unless the KPIs are exactly the intact recording's, with the one
``warning:`` line saying where the readable part ends. Never a traceback, nothing written
outside the temporary directory.

The default run keeps a bounded profile (about 40 generated cases); ``pytest -m slow`` runs
the long one. ``CASES`` counts the tool runs (printed after the module).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
import tempfile
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from awd_tools.cli import main
from conftest import ROOT, record

TOOLS = ("info", "analyze", "compare", "regress", "replay")
CASES: Counter[str] = Counter()
BOUNDED = pytest.param(1, id="bounded")
LONG = pytest.param(15, id="long", marks=pytest.mark.slow)  # × the bounded examples


def _settings(examples: int):
    return settings(max_examples=examples, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


@pytest.fixture(scope="module", autouse=True)
def report(request):
    """After the module: how many cases the tools ran (shown with -s)."""
    yield
    reporter = request.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        reporter.write_line(f"bag fuzz: {sum(CASES.values())} tool runs {dict(CASES)}")


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    """A small bag of three MCAP chunks (direct, 4.5 s) and its tools' intact outputs."""
    outside = sorted(p.name for p in (ROOT / "bags").iterdir())
    bag = record(tmp_path_factory.mktemp("fuzz") / "source", duration=4.5)
    intact = {tool: _tool(tool, bag) for tool in ("analyze", "regress")}
    assert all(code == 0 for code, _, _ in intact.values())
    yield bag, {tool: out for tool, (_, out, _) in intact.items()}
    assert sorted(p.name for p in (ROOT / "bags").iterdir()) == outside  # nothing written there


def _tool(tool: str, bag: Path) -> tuple[int, str, str]:
    """Run one tool in-process on ``bag``: (exit code, stdout, stderr). An exception escaping
    ``main`` (a traceback) fails the test."""
    argv = {"info": ["info", str(bag), "--json"],
            "analyze": ["analyze", str(bag), "--json"],
            "compare": ["compare", str(bag), "--json"],
            "regress": ["regress", str(bag), "--json"],
            "replay": ["replay", str(bag), "--rate", "1000", "--topics", "/vehicle/wheel_states",
                       "/clock"]}[tool]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code
    CASES[tool] += 1
    return code, out.getvalue(), err.getvalue()


def _finite(value: object) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite(v) for v in value)
    return True


def _check(tool: str, bag: Path, intact: dict[str, str]) -> None:
    """The contract: exit 2 and one error line, or exit 0, finite results and — when they are
    not the intact recording's — the one warning line."""
    code, out, err = _tool(tool, bag)
    lines = err.splitlines()
    assert "Traceback" not in err
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("error: "), err
        return
    assert code == 0, (code, err)
    assert len(lines) <= 1 and all(line.startswith(f"warning: {bag}: ") for line in lines), err
    if tool in ("analyze", "regress", "compare"):
        result = json.loads(out)
        assert _finite(result)
        same = out == intact.get(tool)
        if tool == "analyze":
            assert lines or same, "KPIs changed without a warning"
        if tool == "regress":
            assert result["within"]  # the frames that are read are the recorded ones
    if tool == "info":
        json.loads(out)


def _damaged_copy(bag: Path, root: Path, change) -> Path:
    """A copy of ``bag`` in ``root`` with its MCAP bytes changed by ``change(bytes)``."""
    copy = root / "bag"
    shutil.copytree(bag, copy)
    (mcap,) = copy.glob("*.mcap")
    mcap.write_bytes(change(mcap.read_bytes()))
    return copy


@pytest.mark.parametrize("scale", [BOUNDED, LONG])
def test_a_bag_cut_anywhere(source, scale):
    bag, intact = source

    @_settings(8 * scale)
    @given(where=st.floats(0.0, 1.0), tool=st.sampled_from(TOOLS),
           keep_metadata=st.booleans())
    def check(where, tool, keep_metadata):
        with tempfile.TemporaryDirectory() as tmp:
            copy = _damaged_copy(bag, Path(tmp), lambda d: d[: int(where * len(d))])
            if not keep_metadata:  # as a killed recording leaves it
                (copy / "metadata.yaml").unlink()
            _check(tool, copy, intact)

    check()


@pytest.mark.parametrize("scale", [BOUNDED, LONG])
def test_a_bag_with_flipped_bytes(source, scale):
    bag, intact = source
    size = next(bag.glob("*.mcap")).stat().st_size

    @_settings(10 * scale)
    @given(flips=st.lists(st.tuples(st.integers(0, size - 1), st.integers(1, 255)),
                          min_size=1, max_size=20),
           tool=st.sampled_from(TOOLS))
    def check(flips, tool):
        def flip(data: bytes) -> bytes:
            out = bytearray(data)
            for position, mask in flips:
                out[position] ^= mask
            return bytes(out)

        with tempfile.TemporaryDirectory() as tmp:
            _check(tool, _damaged_copy(bag, Path(tmp), flip), intact)

    check()


@pytest.mark.parametrize("scale", [BOUNDED, LONG])
def test_a_broken_metadata_yaml(source, scale):
    bag, intact = source
    text = (bag / "metadata.yaml").read_text()
    bomb = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True))

    @_settings(6 * scale)
    @given(body=st.one_of(st.binary(max_size=200), st.text(max_size=200),
                          st.integers(0, len(text)).map(lambda n: text[:n]),
                          st.just(bomb), st.just("- a list\n- not a mapping\n"),
                          st.just("rosbag2_bagfile_information: 5\n")),
           tool=st.sampled_from(TOOLS))
    # found by the long profile: a metadata.yaml cut to a valid but incomplete mapping
    @example(body="rosbag2_bagfile_information:\n  compression_format: ''\n  c:",
             tool="analyze")
    def check(body, tool):
        with tempfile.TemporaryDirectory() as tmp:
            copy = Path(tmp) / "bag"
            shutil.copytree(bag, copy)
            path = copy / "metadata.yaml"
            path.write_bytes(body) if isinstance(body, bytes) else path.write_text(body)
            _check(tool, copy, intact)

    check()


@pytest.mark.parametrize("scale", [BOUNDED, LONG])
def test_random_bytes(scale):
    @_settings(5 * scale)
    @given(data=st.one_of(st.binary(max_size=2000),
                          st.binary(max_size=2000).map(lambda b: b"\x89MCAP0\r\n" + b)),
           directory=st.booleans(), tool=st.sampled_from(TOOLS))
    def check(data, directory, tool):
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "x.mcap"
            if directory:
                path = Path(tmp) / "x"
                path.mkdir()
                (path / "x.mcap").write_bytes(data)
            else:
                path.write_bytes(data)
            _check(tool, path, {})

    check()


def _foreign_mcap(path: Path) -> Path:
    """A valid MCAP, of topics and encodings that are not ours."""
    from mcap.writer import Writer  # noqa: PLC0415

    with path.open("wb") as f:
        writer = Writer(f)
        writer.start()
        schema = writer.register_schema("Thing", "jsonschema", b"{}")
        channel = writer.register_channel("/foreign/thing", "json", schema)
        for k in range(50):
            writer.add_message(channel, log_time=k * 10**7, publish_time=k * 10**7,
                               data=json.dumps({"k": k}).encode())
        writer.finish()
    return path


@pytest.mark.parametrize("tool", TOOLS)
@pytest.mark.parametrize("make", ["foreign_mcap", "foreign_in_dir", "empty_dir", "empty_file",
                                  "missing", "no_mcap_only_metadata"])
def test_foreign_and_empty(tmp_path, source, tool, make):
    path = tmp_path / "x"
    if make == "foreign_mcap":
        path = _foreign_mcap(tmp_path / "x.mcap")
    elif make == "foreign_in_dir":
        path.mkdir()
        _foreign_mcap(path / "x.mcap")
    elif make == "empty_dir":
        path.mkdir()
    elif make == "empty_file":
        path = tmp_path / "x.mcap"
        path.write_bytes(b"")
    elif make == "no_mcap_only_metadata":
        path.mkdir()
        shutil.copy(source[0] / "metadata.yaml", path / "metadata.yaml")
    code, _, err = _tool(tool, path)
    if tool == "info" and make == "foreign_mcap":
        assert code == 0 and not err  # a valid MCAP: info says what it holds
    elif tool == "info" and make == "foreign_in_dir":  # ... and that it has no metadata.yaml
        assert code == 0 and err.startswith(f"warning: {path}: no metadata.yaml")
    else:
        assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
