"""Invalid specs: every front-end check, through the real CLI.

Each file in tests/specs/bad/ starts with one or more expectation comments:

    # expect: 7:7 unknown key 'raduis'

meaning stderr must hold a line starting `<path>:7:7: error: ` (or `<path>:7:` when only a line is
given) that contains the fragment. Every diagnostic printed must be matched by one of the file's
expectations, so a cascade of follow-on errors is a test failure too.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest
from support import run_rigc

ROOT = Path(__file__).resolve().parent.parent
SPECS = Path(__file__).resolve().parent / "specs"
BAD = SPECS / "bad"
BAD_SPECS = sorted(BAD.glob("*.yaml"))
EXPECT = re.compile(r"^# expect: (\d+)(?::(\d+))? (.+)$")


def expectations(path: Path) -> list[tuple[int, int | None, str]]:
    """The leading `# expect:` lines of a spec (read as bytes: some files are not UTF-8)."""
    found = []
    for raw in path.read_bytes().splitlines():
        m = EXPECT.match(raw.decode("ascii", errors="replace"))
        if not m:
            break
        found.append((int(m[1]), int(m[2]) if m[2] else None, m[3]))
    return found


def validate(*args: str) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return run_rigc("validate", *args, timeout=10, cwd=ROOT, env=env)


def matches(line: str, path: str, expected: tuple[int, int | None, str]) -> bool:
    row, col, fragment = expected
    prefix = f"{path}:{row}:{col}: error: " if col is not None else f"{path}:{row}:"
    return line.startswith(prefix) and fragment in line


def check_diagnostics(spec: Path, res: subprocess.CompletedProcess[str]) -> list[str]:
    """Assert the common contract of an invalid spec's run; returns the diagnostic lines."""
    path = str(spec)
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr, res.stderr
    lines = res.stderr.splitlines()
    assert lines, "no diagnostics printed"
    shape = re.compile(rf"^{re.escape(path)}:\d+:\d+: error: \S")
    for line in lines:
        assert shape.match(line), f"not a PATH:LINE:COL: error: line: {line!r}"
        assert len(line.splitlines()) == 1
    expected = expectations(spec)
    assert expected, f"{spec.name} has no '# expect:' line"
    for exp in expected:
        assert any(matches(line, path, exp) for line in lines), (
            f"expected {exp[0]}:{exp[1]} {exp[2]!r} in:\n{res.stderr}"
        )
    for line in lines:
        assert any(matches(line, path, exp) for exp in expected), f"unexpected diagnostic: {line}"
    return lines


def test_there_are_enough_bad_specs():
    assert len(BAD_SPECS) >= 34


@pytest.mark.parametrize("spec", BAD_SPECS, ids=lambda p: p.stem)
def test_bad_spec(spec: Path):
    check_diagnostics(spec, validate(str(spec)))


def test_json_format_carries_every_field():
    spec = BAD / "pose_outside_dof.yaml"
    res = validate("--format", "json", str(spec))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    records = [json.loads(line) for line in res.stderr.splitlines()]
    assert len(records) == 1
    (row, col, fragment) = expectations(spec)[0]
    rec = records[0]
    assert {"path", "line", "column", "severity", "code", "message"} <= set(rec)
    assert rec["path"] == str(spec)
    assert (rec["line"], rec["column"]) == (row, col)
    assert rec["severity"] == "error"
    assert isinstance(rec["code"], str) and rec["code"]
    assert fragment in rec["message"] and "\n" not in rec["message"]


def test_json_format_for_yaml_errors():
    spec = BAD / "malformed_yaml.yaml"
    res = validate("--format", "json", str(spec))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (rec,) = [json.loads(line) for line in res.stderr.splitlines()]
    row, col, fragment = expectations(spec)[0]
    assert (rec["path"], rec["line"], rec["column"], rec["severity"]) == (str(spec), row, col, "error")
    assert fragment in rec["message"]


def test_three_independent_errors_in_one_run():
    spec = SPECS / "three_errors.yaml"
    lines = check_diagnostics(spec, validate(str(spec)))
    assert len(lines) == 3
    assert len(expectations(spec)) == 3


def test_several_bad_specs_in_one_run_report_each():
    a, b = BAD / "parent_missing.yaml", BAD / "segments_513.yaml"
    res = validate(str(a), str(b))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert any(line.startswith(f"{a}:") for line in res.stderr.splitlines())
    assert any(line.startswith(f"{b}:") for line in res.stderr.splitlines())


def test_alias_bomb_is_refused_quickly():
    # timeout=10 in validate(): a bomb that were expanded would take minutes and gigabytes
    spec = BAD / "alias_bomb.yaml"
    res = validate(str(spec))
    check_diagnostics(spec, res)
    assert "alias bomb" in res.stderr


def test_zero_byte_file(tmp_path: Path):
    spec = tmp_path / "empty.yaml"
    spec.write_bytes(b"")
    res = validate(str(spec))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.startswith(f"{spec}:1:1: error: the spec is empty")


def test_symlink_helper_points_outside_the_asset_root():
    link = BAD / "meshes" / "link_outside.obj"
    assert link.is_symlink(), "tests/specs/bad/meshes/link_outside.obj must be a symlink"
    target = link.resolve()
    assert target.is_file() and not target.is_relative_to(BAD.resolve())


def test_outside_mesh_is_accepted_with_a_wider_root():
    # the same spec is fine once --root covers the file: the refusal is about the root, not the file
    spec = BAD / "mesh_outside_root.yaml"
    res = validate("--root", str(SPECS), str(spec))
    assert res.returncode == 0, res.stderr


def test_fast_schema_validator_agrees_with_jsonschema():
    """The fast path (fastjsonschema, draft-07) must answer exactly as jsonschema (2020-12) does
    on every example and bad spec: a spec it passes never reaches jsonschema's messages."""
    import jsonschema

    from rigc.diagnostics import SpecError
    from rigc.frontend.schema import schema_accepts, schema_path
    from rigc.frontend.yaml_source import load_yaml

    text = schema_path().read_text(encoding="utf-8")
    full = jsonschema.Draft202012Validator(json.loads(text))
    specs = sorted((ROOT / "examples").glob("*.yaml")) + sorted(BAD.glob("*.yaml"))
    checked = 0
    for spec in specs:
        try:
            data, _ = load_yaml(spec, str(spec))
        except SpecError:
            continue  # YAML-level errors (bad syntax, tags, duplicate keys) never reach the schema
        if not isinstance(data, dict):
            continue
        assert schema_accepts(data) == full.is_valid(data), spec.name
        checked += 1
    assert checked >= 60


def test_names_blender_cuts_to_one_are_warned(tmp_path):
    """Blender keeps 63 bytes of a bone's, vertex group's or action's name and adds .001 to the
    copies, bones and vertex groups in different orders: it bound an arm to the wrong bone."""
    stem, short = "a" * 63, "a" * 61
    spec = tmp_path / "long.yaml"
    spec.write_text(
        "rigc: 1\nname: long\nskeleton:\n  - {name: root}\n"
        f"  - {{name: {stem}_left, parent: root, at: [0, 1, 0]}}\n"
        f"  - {{name: {stem}_right, parent: root, at: [1, 0, 0]}}\n"
        f"  - {{name: {short}_x, parent: root, at: [0, 0, 1]}}\n"  # 63 bytes: kept whole
        "parts:\n  - {bone: root, sphere: {radius: 0.3}}\n"
        f"poses:\n  {short}_wave: {{root: [0, 10, 0]}}\n  wave: {{root: [0, 20, 0]}}\n"
    )
    res = run_rigc("validate", spec)
    assert res.returncode == 0, res.stderr
    cut = [line for line in res.stderr.splitlines() if "Blender" in line]
    assert len(cut) == 2, res.stderr
    assert cut[0].startswith(f"{spec}:6:") and f"joint names '{stem}_left' and '{stem}_right' share" in cut[0]
    assert cut[1].startswith(f"{spec}:11:") and f"there it is '{short}_w'; shorten it" in cut[1]


FUZZ_RIG = "rigc: 1\nname: fz\nskeleton:\n  - {name: root, tail: [0, 1, 0]}\nparts:\n  - {bone: root, capsule: {radius: 0.1}}\n"


@pytest.mark.parametrize(
    ("text", "where", "said"),
    [
        # a list or map as a parent under `symmetry`: the expansion hashed it (TypeError, exit 70)
        (
            "rigc: 1\nname: s\nsymmetry: {names: {'*_l': '*_r'}}\nskeleton:\n  - {name: hips}\n"
            "  - {name: leg_l, parent: [hips], at: [0.2, 0, 0]}\nparts:\n  - {bone: hips, sphere: {radius: 0.1}}\n",
            ":6:",
            "parent: expected a string, got a list",
        ),
        # a control character: at its own place, on one line (was 1:1 and two lines)
        (FUZZ_RIG.replace("name: fz", "name: f\x01z"), ":2:8:", "character #x0001 is not allowed in YAML"),
        # a tail past float32's range: the union failed (NonFiniteVertex, exit 70)
        (FUZZ_RIG.replace("tail: [0, 1, 0]", "tail: [0, 1e308, 0]"), ":6:5:", "beyond the range of float32"),
        # a thin capsule far out: it passed by its length and came out a tetrahedron
        (FUZZ_RIG.replace("tail: [0, 1, 0]", "tail: [0, 1e20, 0]"), ":6:5:", "is 0.2 across but lies 1e+20"),
        # meters_per_unit 1e308 broke the glTF writer (exit 70); a pose's translate wrote inf
        (FUZZ_RIG + "meters_per_unit: 1.0e+308\n", ":1:1:", "meters_per_unit 1e+308 makes the rig"),
        (
            FUZZ_RIG + "poses:\n  far: {root: {translate: [3.5e38, 0, 0]}}\n",
            ":8:1:",
            "in pose 'far', beyond the float32",
        ),
    ],
)
def test_what_the_fuzzer_found_is_one_clear_line(tmp_path, text, where, said):
    spec = tmp_path / "fz.yaml"
    spec.write_text(text)
    outs = [tmp_path / f"fz{ext}" for ext in (".usda", ".obj", ".glb")]
    res = run_rigc("compile", spec, *(f"-o{o}" for o in outs))
    assert res.returncode == 2, res.stderr
    (line,) = res.stderr.strip().splitlines()  # one line: no traceback, no numpy warning
    assert line.startswith(f"{spec}{where}") and said in line, line
    assert not any(o.exists() for o in outs)


def test_a_line_break_in_a_name_is_escaped_in_its_diagnostic(tmp_path):
    """A part named "a\\nb" split its error in two lines (and could forge one of its own)."""
    spec = tmp_path / "nl.yaml"
    spec.write_text(FUZZ_RIG.replace("{bone: root,", '{name: "a\\nb: error", bone: root,'))
    res = run_rigc("validate", spec)
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert "part 'a\\nb: error'" in line


def test_frame_and_facing_directions_of_any_finite_length_are_directions(tmp_path):
    """[1e308, 0, 0] overflowed its own length and passed as a zero vector (then "part is 0
    across"); [1e-13, 0, 0] was "a zero vector". Both are directions: the same rig as [1, 0, 0]."""
    base = "rigc: 1\nname: d\nskeleton:\n  - {name: root, tail: [0, 1, 0], frame: {x: X, y: Y}}\nparts:\n  - {bone: root, box: {size: [0.1, 0.2, 0.3]}}\n"
    outs = []
    for x, y in (
        ("[1, 0, 0]", "[0, 1, 0]"),
        ("[1e308, 0, 0]", "[0, 1e308, 0]"),
        ("[1e-13, 0, 0]", "[0, 3e-200, 0]"),
    ):
        spec = tmp_path / f"d{len(outs)}.yaml"
        spec.write_text(base.replace("X", x).replace("Y", y))
        res = run_rigc("compile", spec, "-o", tmp_path / f"d{len(outs)}.usda")
        assert res.returncode == 0, res.stderr
        outs.append((tmp_path / f"d{len(outs)}.usda").read_bytes())
    assert outs[0] == outs[1] == outs[2]
