"""JUnit XML for `rigc check --junit`: one test case per spec, pose and view.

The de-facto JUnit schema that CI dashboards (GitLab, Jenkins, GitHub test reporters) read:
<testsuites><testsuite name tests failures errors><testcase classname name file>, with
<failure> for a golden mismatch and <error> for a spec that did not compile.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path


def junit_tree(suites: list[dict], codes: list[int]) -> ET.ElementTree:
    """suites: per spec {'name', 'cases': [{spec, name, ok, message, report?, detail?}]}."""
    root = ET.Element("testsuites", name="rigc check")
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for suite, code in zip(suites, codes, strict=True):
        cases = suite.get("cases", [])
        failures = sum(1 for c in cases if not c["ok"] and c["name"] != "compile")
        errors = sum(1 for c in cases if c["name"] == "compile")
        if code not in (0, 1, 2):  # a bug in rigc while checking this spec
            errors += 1
        node = ET.SubElement(
            root,
            "testsuite",
            name=suite["name"],
            tests=str(max(len(cases), 1) if code not in (0, 1, 2) else len(cases)),
            failures=str(failures),
            errors=str(errors),
        )
        for case in cases:
            tc = ET.SubElement(
                node, "testcase", classname=f"rigc.{suite['name']}", name=case["name"], file=case["spec"]
            )
            if case["ok"]:
                continue
            report = case.get("report", [])
            text = "\n".join([case.get("detail") or case["message"], *(f"report: {r}" for r in report)])
            if case["name"] == "compile":
                ET.SubElement(tc, "error", message=case["message"], type="invalid-spec").text = text
            else:
                ET.SubElement(tc, "failure", message=case["message"], type="golden-mismatch").text = text
                if report:
                    ET.SubElement(tc, "system-out").text = "\n".join(
                        f"[[ATTACHMENT|{r}]]" for r in report[1:] if r.endswith(".png")
                    )
        if code not in (0, 1, 2):
            tc = ET.SubElement(node, "testcase", classname=f"rigc.{suite['name']}", name="check")
            ET.SubElement(tc, "error", message="rigc crashed while checking this spec", type="internal-error")
        for key, value in (("tests", int(node.get("tests", 0))), ("failures", failures), ("errors", errors)):
            totals[key] += value
    for key, value in totals.items():
        root.set(key, str(value))
    ET.indent(root)
    return ET.ElementTree(root)


def write_junit(path: Path, suites: list[dict], codes: list[int]) -> None:
    """Write the JUnit report atomically."""
    from rigc.atomic import write_atomic

    tree = junit_tree(suites, codes)
    write_atomic(Path(path), lambda tmp: tree.write(tmp, encoding="utf-8", xml_declaration=True))
