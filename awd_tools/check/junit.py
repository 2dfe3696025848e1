"""The JUnit XML report of ``awd check --junit FILE``, for CI systems (Jenkins, GitLab, GitHub
actions' test reporters): one ``<testsuite>`` for the golden file, one ``<testcase>`` per KPI
(``classname`` the case, ``name`` the KPI), a ``<failure type="regression">`` for a KPI out of
its tolerance and an ``<error type="run-error">`` for a case whose run failed.

The elements and attributes are those of the Jenkins JUnit schema (junit-4.xsd, the one JUnit 5
tests its reports against), written in its order: ``testsuites > testsuite > testcase >
(error | failure)``.
"""

from __future__ import annotations

import datetime as dt
import xml.etree.ElementTree as ET
from pathlib import Path

from .atomic import replace_atomically
from .verdict import ERROR, FAIL, Verdict


def junit_xml(suite: str, verdicts: list[Verdict], wall: float,
              timestamp: dt.datetime | None = None) -> bytes:
    """The report as UTF-8 XML; ``timestamp`` the check's start (default now), in UTC."""
    stamp = (timestamp or dt.datetime.now(dt.UTC)).astimezone(dt.UTC)
    root = ET.Element("testsuites")
    el = ET.SubElement(root, "testsuite", {
        "name": suite, "tests": str(len(verdicts)),
        "failures": str(sum(v.status == FAIL for v in verdicts)),
        "errors": str(sum(v.status == ERROR for v in verdicts)), "skipped": "0",
        "time": f"{wall:.3f}",
        # the schema's timestamp is xs:dateTime without a zone in Jenkins's later versions:
        # UTC, said here
        "timestamp": stamp.strftime("%Y-%m-%dT%H:%M:%S")})
    for v in verdicts:
        case = ET.SubElement(el, "testcase", {"classname": v.case, "name": v.golden.name,
                                              "time": f"{v.time:.3f}"})
        if v.status in (FAIL, ERROR):
            kind = "failure" if v.status == FAIL else "error"
            ET.SubElement(case, kind, {"message": v.message,
                                       "type": "regression" if v.status == FAIL
                                       else "run-error"}).text = v.message
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def write_junit(path: str | Path, suite: str, verdicts: list[Verdict], wall: float,
                timestamp: dt.datetime | None = None) -> Path:
    """Replace ``path`` atomically with the report (a CI report is rewritten each run, as
    ``pytest --junitxml`` does)."""
    return replace_atomically(path, junit_xml(suite, verdicts, wall, timestamp))
