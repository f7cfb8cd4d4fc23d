"""The CLI surface: help, version, validate and info."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from support import run_rigc

from rigc.frontend import load_rig

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return run_rigc(*args, cwd=cwd)


def test_help_lists_commands_and_exit_codes():
    res = run("--help")
    assert res.returncode == 0
    for command in ("validate", "compile", "render", "check", "info"):
        assert command in res.stdout
    assert "Exit codes" in res.stdout


def test_help_imports_no_heavy_modules():
    code = "import sys; from rigc.cli import build_parser; build_parser(); print(sorted(m for m in ('pxr', 'manifold3d', 'OpenImageIO', 'trimesh', 'numpy', 'jsonschema') if m in sys.modules))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "[]"


def test_validate_of_a_valid_spec_imports_no_geometry_modules():
    """`rigc validate` runs on every commit: it needs YAML and the schema, not numpy or pxr."""
    spec = ROOT / "examples" / "biped.yaml"
    code = (
        "import sys; from rigc.cli import main; rc = main(['validate', '-q', sys.argv[1]]); "
        "print(rc, sorted(m for m in ('pxr', 'manifold3d', 'OpenImageIO', 'trimesh', 'numpy', 'jsonschema') if m in sys.modules))"
    )
    res = subprocess.run([sys.executable, "-c", code, str(spec)], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "0 []", res.stdout + res.stderr


def test_usage_error_exits_2():
    res = run("compile")
    assert res.returncode == 2 and "usage:" in res.stderr


def test_a_spec_written_after_check_view_is_named_in_the_error():
    res = run_rigc("check", "--view", "front", "side", "examples/biped.yaml", "--golden", "g")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.strip().endswith(
        "biped.yaml was read as one of --view's values: write the specs before --view"
    )


def test_validate_all_examples():
    res = run("validate", *map(str, EXAMPLES))
    assert res.returncode == 0, res.stderr
    assert res.stderr.count(": ok (") == len(EXAMPLES)


def test_validate_missing_file_exits_2(tmp_path):
    res = run("validate", str(tmp_path / "nope.yaml"))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "nope.yaml" in res.stderr and "cannot read" in res.stderr


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_info_json_matches_spec(spec):
    from rigc.frontend import load_expanded

    data = load_expanded(spec)  # symmetry and repeats written out: the joints info lists
    res = run("info", str(spec), "--json")
    assert res.returncode == 0, res.stderr
    info = json.loads(res.stdout)
    assert info["name"] == data["name"]
    assert sorted(j["name"] for j in info["joints"]) == sorted(j["name"] for j in data["skeleton"])
    assert len(info["parts"]) == len(data["parts"])
    assert [p["name"] for p in info["poses"]] == list(data.get("poses", {}))
    by_name = {j["name"]: j for j in info["joints"]}
    for joint in data["skeleton"]:
        assert by_name[joint["name"]]["parent"] == joint.get("parent")
        assert by_name[joint["name"]]["length"] > 0
        if "dof" in joint:
            assert by_name[joint["name"]]["dof"] == {
                a: [float(v) for v in lim] for a, lim in joint["dof"].items()
            }
    parents_first = [j["name"] for j in info["joints"]]
    for j in info["joints"]:
        if j["parent"]:
            assert parents_first.index(j["parent"]) < parents_first.index(j["name"])


def test_info_text_shows_tree_lengths_limits():
    res = run("info", str(ROOT / "examples" / "robot_arm.yaml"))
    assert res.returncode == 0, res.stderr
    assert "joints:" in res.stdout and "parts:" in res.stdout and "poses:" in res.stdout
    assert "length" in res.stdout and "rest (time 0)" in res.stdout
    assert "locked" in res.stdout or "[" in res.stdout


def test_info_text_draws_each_joint_under_its_parent():
    """Printed parents-first, the biped's clavicle_r sat indented under toe_l."""
    res = run("info", str(ROOT / "examples" / "biped.yaml"))
    lines = res.stdout.split("joints:\n", 1)[1].split("parts:", 1)[0].splitlines()
    rig = load_rig(ROOT / "examples" / "biped.yaml")
    stack: list[tuple[int, str]] = []
    for line in lines:
        depth, name = (len(line) - len(line.lstrip())) // 2 - 1, line.split()[0]
        while stack and stack[-1][0] >= depth:
            stack.pop()
        joint = rig.joints[rig.joint_index(name)]
        assert (rig.joints[joint.parent].name if joint.parent >= 0 else None) == (
            stack[-1][1] if stack else None
        ), line
        stack.append((depth, name))
    assert len(lines) == len(rig.joints)


def test_format_json_keeps_stderr_json_lines_throughout(tmp_path):
    """Summaries and usage errors were plain text between the JSON diagnostics."""
    snake = ROOT / "examples" / "snake.yaml"
    runs = [
        (("validate", snake), 0, "summary"),
        (("compile", snake, "-o", tmp_path / "s.usda"), 0, "summary"),
        (("compile", snake, "--pose", "nope", "-o", tmp_path / "s.obj"), 2, "usage"),
        (("compile", snake, "-o", tmp_path / "s.fbx"), 2, "usage"),
        (("check", snake, "--golden", tmp_path / "g", "--update"), 0, "summary"),
        (("check", snake, "--golden", tmp_path / "g"), 0, "summary"),
        (("render", snake, "-o", tmp_path / "s.png", "--size", "64"), 0, "summary"),
    ]
    for args, code, kind in runs:
        res = run_rigc(*args, "--format", "json")
        assert res.returncode == code, (args, res.stderr)
        records = [json.loads(line) for line in res.stderr.splitlines()]  # every line is JSON
        assert records and records[-1]["code"] == kind, (args, records)
        assert set(records[-1]) == {"code", "column", "file", "line", "message", "path", "severity"}


def test_format_json_says_argparse_errors_as_json_lines_too():
    snake = str(ROOT / "examples" / "snake.yaml")
    for args in (
        ("validate", "--format", "json"),
        ("render", snake, "--size", "abc", "--format", "json"),
        ("compile", snake, "--out-dir", ".", "-j", "0", "--format=json"),
    ):
        res = run(*args)
        lines = [json.loads(line) for line in res.stderr.splitlines()]
        assert res.returncode == 2 and len(lines) == 1, res.stderr
        assert lines[0]["severity"] == "error" and lines[0]["code"] == "usage"
    res = run("render", snake, "--size", "abc")  # text: argparse's usage and error, as before
    assert res.returncode == 2 and res.stderr.startswith("usage: rigc render")


def test_expand_keeps_a_line_break_in_the_spec_path_inside_its_comment(tmp_path):
    odd = tmp_path / "nl\nname: evil.yaml"
    odd.write_text((ROOT / "examples" / "snake.yaml").read_text())
    res = run("expand", str(odd))
    out = tmp_path / "ex.yaml"
    out.write_text(res.stdout)
    assert res.returncode == 0 and run("validate", str(out)).returncode == 0
    assert (
        res.stdout.splitlines()[0].startswith("# ") and "\\x0aname: evil.yaml" in res.stdout.splitlines()[0]
    )
