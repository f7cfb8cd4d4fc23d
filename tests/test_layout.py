"""The package's layout: stages import downwards only, facts are defined once, functions stay
short, and the output of a compile lands whole or not at all."""

from __future__ import annotations

import ast
import dataclasses
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from rigc.backends import BACKENDS, Backend, write_outputs
from rigc.backends import gltf as gltf_backend
from rigc.cli import main
from rigc.compiler import compile_rig
from rigc.diagnostics import SpecError
from rigc.frontend import load_rig
from rigc.model import Joint

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "rigc"
BIPED = ROOT / "examples" / "biped.yaml"
LINT_IMPORTS = Path(sys.executable).parent / "lint-imports"
SOURCES = sorted(PACKAGE.rglob("*.py"))


def lint_imports(tree: Path) -> subprocess.CompletedProcess:
    """import-linter on the `rigc` package found in `tree`, with the project's contracts."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    return subprocess.run(
        [str(LINT_IMPORTS), "--config", str(ROOT / "pyproject.toml"), "--no-cache"],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_import_contracts_are_kept():
    res = lint_imports(ROOT)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "2 kept, 0 broken" in res.stdout


@pytest.mark.parametrize(
    "module, line, broken",
    [
        ("model.py", "import rigc.cli", "rigc's stages import downwards only"),  # upwards
        ("geometry/parts.py", "import rigc.geometry.union", "no import cycles"),  # a cycle in a layer
        ("backends/obj.py", "import rigc.render.scene", "rigc's stages import downwards only"),  # siblings
        ("commands/info.py", "import rigc.cli", "no import cycles"),  # cli <-> a command it loads by name
        (
            "meshes/load.py",
            "import rigc.frontend",
            "rigc's stages import downwards only",
        ),  # below the front end
        (
            "meshes/measure.py",
            "import rigc.geometry",
            "rigc's stages import downwards only",
        ),  # and the passes
    ],
)
def test_import_contracts_catch_a_bad_import(tmp_path, module, line, broken):
    shutil.copytree(PACKAGE, tmp_path / "rigc", ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / "rigc" / module
    target.write_text(target.read_text() + f"\n{line}  # deliberately wrong\n")
    res = lint_imports(tmp_path)
    assert res.returncode != 0, res.stdout
    assert f"{broken}" in res.stdout and "BROKEN" in res.stdout, res.stdout


def test_the_contracts_see_every_command_the_cli_loads_by_name():
    """The CLI imports a command's module by name at run time (start-up stays light); its
    TYPE_CHECKING imports give import-linter the same edges, one per command."""
    import grimp

    from rigc.cli import COMMANDS, MODULES

    graph = grimp.build_graph("rigc")
    loaded = {
        m for m in graph.find_modules_directly_imported_by("rigc.cli") if m.startswith("rigc.commands.")
    }
    shared = {"rigc.commands.options"}  # the options (and help formatter) commands share, not a command
    assert loaded - shared == {f"rigc.commands.{MODULES.get(name, name)}" for name in COMMANDS}


# A fact the code needs in several places, and the one line that may define it.
DEFINED_ONCE = {
    "the views": r"^VIEWS = ",
    "the exit codes": r"^EXIT_[A-Z]+ = \d+",
    "the Z-up to Y-up turn": r"\[\[1\.0, 0\.0, 0\.0\], \[0\.0, 0\.0, 1\.0\], \[0\.0, -1\.0, 0\.0\]\]",
    "the golden fail threshold": r"^DEFAULT_FAIL_THRESHOLD = ",
    "hex colour parsing": r"int\(.*, 16\)",
    "the joint-limits record": r'"free": not ',
    "quaternions from matrices": r"^def quaternions_from_matrices",
    "the display path's default": r"display_path or str\(",
    "the implicit pose's name": r"\"rest\"",
    "the default output format": r"\"usda\"(?!:)",
    "a pose image's file name": r"-\{view\}\.png",
    "signed volume": r"^def signed_volume\(",
    "triangle normals": r"^def triangle_normals\(",
    "a bounding-box diagonal": r"^def diagonal\(",
    "float noise of a mesh": r"^NOISE = ",
    "column bounds": r"^def column_bounds\(",
}
NEVER = {
    "faces regrouped by part (the compiled rig has part face ranges)": r"argsort\(compiled\.face_part",
    "a hand-written GLB container": r"struct\.pack\(",
}


def _grep(pattern: str) -> list[str]:
    regex = re.compile(pattern, re.MULTILINE)
    return [f"{p.relative_to(ROOT)}:{m.group(0)}" for p in SOURCES for m in regex.finditer(p.read_text())]


@pytest.mark.parametrize("fact", sorted(DEFINED_ONCE))
def test_each_fact_is_defined_once(fact):
    hits = _grep(DEFINED_ONCE[fact])
    expected = 5 if fact == "the exit codes" else 1  # OK, MISMATCH, INVALID, BUG, INTERRUPTED
    assert len(hits) == expected, hits
    assert len({h.split(":")[0] for h in hits}) == 1, hits


@pytest.mark.parametrize("what", sorted(NEVER))
def test_removed_copies_stay_removed(what):
    assert _grep(NEVER[what]) == []


def test_no_function_over_80_lines_but_the_rasterizer_kernel():
    long = []
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > 80 and (path.name, node.name) != ("raster.py", "rasterize"):
                    long.append(f"{path.relative_to(ROOT)}:{node.lineno} {node.name} ({lines} lines)")
    assert long == []


def test_rigc_imports_of_a_module_are_at_its_top():
    """rigc's own imports sit at module level (so import-linter and readers see every edge); the
    CLI's command registry and the mesh readers are loaded by name on purpose, to keep start-up
    light."""
    inner = []
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for sub in ast.walk(node):
                    names = [sub.module or ""] if isinstance(sub, ast.ImportFrom) else []
                    names += [a.name for a in sub.names] if isinstance(sub, ast.Import) else []
                    if any(name.startswith("rigc") for name in names):
                        inner.append(f"{path.relative_to(ROOT)}:{sub.lineno}")
    assert inner == []


# ---- outputs land together or not at all ------------------------------------------------------


def test_a_failing_second_output_leaves_no_file_not_even_the_mtl(tmp_path, monkeypatch):
    compiled = compile_rig(load_rig(BIPED))

    def broken(compiled, out, pose):
        out.temp.write_bytes(b"half a file")
        raise RuntimeError("disk full (simulated)")

    monkeypatch.setitem(BACKENDS, ".glb", Backend(broken))
    with pytest.raises(RuntimeError, match="simulated"):
        write_outputs(compiled, [tmp_path / "biped.obj", tmp_path / "biped.glb"])
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_too_many_joints_for_gltf_is_an_exit_2_diagnostic_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    """The glTF joint limit is a limit on the user's input: a one-line diagnostic at the first
    joint past it, exit 2, and no output of the compile left behind (the OBJ and .mtl included).
    The biped has 21 joints; the limit is lowered to 20 so the real path runs quickly."""
    monkeypatch.setattr(gltf_backend, "MAX_JOINTS", 20)
    (tmp_path / "biped.obj").write_text("stale")
    code = main(["compile", str(BIPED), "-o", str(tmp_path / "biped.obj"), "-o", str(tmp_path / "biped.glb")])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(
        r"biped\.yaml:\d+:\d+: error: glTF holds at most 20 joints per skin and 'biped' has 21", err
    )
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_the_real_gltf_joint_limit_is_65536():
    compiled = compile_rig(load_rig(BIPED))
    template = compiled.rig.joints[-1]
    joints = (
        *compiled.rig.joints,
        *(dataclasses.replace(template, name=f"x{i}") for i in range(65536 - len(compiled.rig.joints))),
    )
    fits = dataclasses.replace(compiled, rig=dataclasses.replace(compiled.rig, joints=joints))
    gltf_backend.check_joint_count(fits)  # 65,536 joints: the most JOINTS_0 can index
    extra: Joint = dataclasses.replace(template, name="one_too_many", line=99999, column=5)
    over = dataclasses.replace(fits, rig=dataclasses.replace(fits.rig, joints=(*joints, extra)))
    with pytest.raises(SpecError) as info:
        gltf_backend.check_joint_count(over)
    (diag,) = info.value.diagnostics
    assert "65536 joints" in diag.message and "65537" in diag.message


def test_the_mesh_stage_has_no_hidden_cycle():
    """Issue 17: `rigc.meshes` loaded its readers by name and they imported names back from it.
    Now no module of the stage imports from the package's own module (only submodules of it),
    and the one by-name load there is also written under TYPE_CHECKING, so import-linter sees it."""
    package = PACKAGE / "meshes"
    submodules = {p.stem for p in package.glob("*.py")} - {"__init__"}
    for path in package.glob("*.py"):
        if path.name == "__init__.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module == "rigc.meshes":
                assert {a.name for a in node.names} <= submodules, (
                    f"{path.name} imports from rigc.meshes itself"
                )
    init = (package / "__init__.py").read_text()
    assert 'import_module("rigc.meshes.load")' in init and "    from rigc.meshes import load\n" in init
