"""JUnit XML for `rigc check --junit`: a test suite per spec, a test case per checked item.

The de-facto JUnit schema that CI dashboards (GitLab, Jenkins, GitHub test reporters) read:
<testsuites><testsuite name tests failures errors><testcase classname name file>, with
<failure> for a golden mismatch and <error> for a spec that did not compile.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from rigc.atomic import write_atomic
from rigc.diagnostics import EXIT_INVALID, EXIT_MISMATCH, EXIT_OK


@dataclass(frozen=True)
class Case:
    """One test case: a checked image (or pose), or the compile of a spec that failed."""

    spec: str  # the spec file as given on the command line
    name: str  # e.g. "walk-front"; "compile" for a spec that did not compile
    ok: bool
    message: str  # one line: what the terminal printed for it
    detail: str = ""  # the failure's full text (every diagnostic of an invalid spec)
    report: tuple[str, ...] = ()  # the report's index.html, then its images for this case
    invalid_spec: bool = False  # a JUnit <error> (the spec is broken), not a <failure>


@dataclass(frozen=True)
class Suite:
    name: str  # the rig's name (or the spec file's stem if it did not load)
    cases: tuple[Case, ...]


def distinct_suites(suites: list[Suite], specs: list[str]) -> list[Suite]:
    """The suites, those sharing a rig name (two specs of one rig in different folders) named
    `name (spec)`: dashboards key a test by suite and case name, so two `char`s would merge."""
    from collections import Counter
    from dataclasses import replace

    shared = Counter(suite.name for suite in suites)
    return [
        replace(suite, name=f"{suite.name} ({spec})") if shared[suite.name] > 1 else suite
        for suite, spec in zip(suites, specs, strict=True)
    ]


def junit_tree(suites: list[Suite], codes: list[int]) -> ET.ElementTree:
    """The report of a check run: `codes` are the run's exit codes per suite (a code other
    than 0, 1 or 2 is a crash of rigc while checking that spec: one <error> case)."""
    root = ET.Element("testsuites", name="rigc check")
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for suite, code in zip(suites, codes, strict=True):
        crashed = code not in (EXIT_OK, EXIT_MISMATCH, EXIT_INVALID)
        failures = sum(1 for c in suite.cases if not c.ok and not c.invalid_spec)
        errors = sum(1 for c in suite.cases if c.invalid_spec) + int(crashed)
        tests = max(len(suite.cases), 1) if crashed else len(suite.cases)
        node = ET.SubElement(
            root, "testsuite", name=suite.name, tests=str(tests), failures=str(failures), errors=str(errors)
        )
        for case in suite.cases:
            _add_case(node, suite.name, case)
        if crashed:
            tc = ET.SubElement(node, "testcase", classname=f"rigc.{suite.name}", name="check")
            ET.SubElement(tc, "error", message="rigc crashed while checking this spec", type="internal-error")
        for key, value in (("tests", tests), ("failures", failures), ("errors", errors)):
            totals[key] += value
    for key, value in totals.items():
        root.set(key, str(value))
    ET.indent(root)
    return ET.ElementTree(root)


def _add_case(node: ET.Element, suite_name: str, case: Case) -> None:
    tc = ET.SubElement(node, "testcase", classname=f"rigc.{suite_name}", name=case.name, file=case.spec)
    if case.ok:
        return
    text = "\n".join([case.detail or case.message, *(f"report: {r}" for r in case.report)])
    if case.invalid_spec:
        ET.SubElement(tc, "error", message=case.message, type="invalid-spec").text = text
        return
    ET.SubElement(tc, "failure", message=case.message, type="golden-mismatch").text = text
    images = [r for r in case.report[1:] if r.endswith(".png")]
    if images:
        ET.SubElement(tc, "system-out").text = "\n".join(f"[[ATTACHMENT|{r}]]" for r in images)


def write_junit(path: Path, suites: list[Suite], codes: list[int]) -> None:
    """Write the JUnit report atomically."""
    tree = junit_tree(suites, codes)
    write_atomic(Path(path), lambda tmp: tree.write(tmp, encoding="utf-8", xml_declaration=True))
