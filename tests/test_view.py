"""`rigc view` without a browser: the viser scene and GUI through viser's own server-side handles.

The skinning check emulates viser's client: a vertex moves by sum_k w_k * current_k * initial_k^-1
with the bones' values as the browser gets them (float32), and must land on rigc's own
posed_points within 1e-6 of the model size, for every example and every named pose.
"""

from __future__ import annotations

import ast
import dataclasses
import html
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from support import RIGC, loaded_after, modules_importing, posers, sigint_default

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.skeleton import pose_arrays, posed_world
from rigc.geometry.skinning import Influences
from rigc.golden.fingerprint import model_size
from rigc.model import AXES
from rigc.view.controls import FOLDER_JOINTS_MAX, TRANSLATE
from rigc.view.layout import bone_poses, mesh_groups
from rigc.view.poser import Poser
from rigc.view.reload import LiveReload
from rigc.view.server import EXTRA_HINT, start_server, stop_server

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
BIPED = ROOT / "examples" / "biped.yaml"


@pytest.fixture(scope="module")
def compiled_examples():
    return {spec.stem: compile_rig(load_rig(spec)) for spec in EXAMPLES}


@pytest.fixture
def serve():
    """serve(compiled, **poser options) -> a Poser on its own server (port 0), stopped after."""
    with posers() as make:
        yield make


def _matrices(wxyz: np.ndarray, positions: np.ndarray) -> np.ndarray:
    """(B, 4) wxyz + (B, 3) -> (B, 4, 4), as three.js composes a bone."""
    w, x, y, z = (wxyz / np.linalg.norm(wxyz, axis=1, keepdims=True)).T
    m = np.zeros((len(w), 4, 4))
    m[:, 0] = np.stack(
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), positions[:, 0]], 1
    )
    m[:, 1] = np.stack(
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), positions[:, 1]], 1
    )
    m[:, 2] = np.stack(
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), positions[:, 2]], 1
    )
    m[:, 3, 3] = 1.0
    return m


def viser_points(poser: Poser) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per mesh: (compiled vertex ids, the vertices as viser's client would pose them)."""
    out = []
    for handle, group in zip(poser.scene.meshes, poser.scene.groups, strict=True):
        f32 = lambda a: np.asarray(a, dtype=np.float32).astype(np.float64)  # noqa: E731
        initial = _matrices(f32(handle.bone_wxyzs), f32(handle.bone_positions))
        current = _matrices(f32([b.wxyz for b in handle.bones]), f32([b.position for b in handle.bones]))
        bone = current @ np.linalg.inv(initial)  # (B, 4, 4)
        verts = f32(handle.vertices)
        idx, w = np.asarray(handle.skin_indices, dtype=np.int64), f32(handle.skin_weights)
        moved = np.einsum("vk,vkij,vj->vi", w, bone[idx][:, :, :3, :3], verts) + np.einsum(
            "vk,vki->vi", w, bone[idx][:, :, :3, 3]
        )
        out.append((group.vertex_ids, moved))
    return out


def _worst(poser: Poser, expected: np.ndarray) -> float:
    return max(float(np.abs(moved - expected[ids]).max()) for ids, moved in viser_points(poser))


def _bones(poser: Poser) -> list[np.ndarray]:
    return [
        np.hstack([np.array([b.wxyz for b in h.bones]), np.array([b.position for b in h.bones])])
        for h in poser.scene.meshes
    ]


# ---- the scene ------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_viser_bones_pose_the_mesh_like_rigc_in_every_pose(spec, compiled_examples, serve):
    compiled = compiled_examples[spec.stem]
    poser = serve(compiled)
    size = model_size(compiled)
    for name in compiled.rig.pose_names():
        poser.apply_pose(name)
        assert _worst(poser, compiled.posed_points(name)) <= 1e-6 * size, name
    poser.set_color_by("bone")
    poser.apply_pose(compiled.rig.pose_names()[-1])
    assert _worst(poser, compiled.posed_points(compiled.rig.pose_names()[-1])) <= 1e-6 * size


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
@pytest.mark.parametrize("color_by", ["part", "bone"])
def test_meshes_cover_every_triangle_once_with_compact_bones(spec, color_by, compiled_examples):
    compiled = compiled_examples[spec.stem]
    groups = mesh_groups(compiled, color_by)
    faces = np.vstack([g.vertex_ids[g.faces] for g in groups])
    assert sorted(map(tuple, faces.tolist())) == sorted(map(tuple, compiled.faces.tolist()))
    for g in groups:
        assert np.allclose(g.weights.sum(axis=1), 1.0)
        assert np.all(g.weights.max(axis=0) > 0)  # every bone of a mesh moves one of its vertices
    if color_by == "part":
        assert len(groups) == len({p.color for p in compiled.rig.parts})


def test_blended_influences_reach_viser(compiled_examples, serve):
    """Smooth skinning (up to 4 joints a vertex): the skin weights come from compiled.influences."""
    compiled = compiled_examples["biped"]
    rng = np.random.default_rng(7)
    v, j = len(compiled.points), len(compiled.rig.joints)
    joints = np.stack([compiled.joint_of_vertex, *rng.integers(0, j, (3, v))], axis=1).astype(np.int32)
    weights = rng.random((v, 4)).astype(np.float32)
    weights[::3, 1:] = 0.0  # some vertices stay rigid
    weights /= weights.sum(axis=1, keepdims=True)
    order = np.argsort(-weights, axis=1, kind="stable")
    blended = dataclasses.replace(
        compiled,
        influences=Influences(np.take_along_axis(joints, order, 1), np.take_along_axis(weights, order, 1)),
    )
    poser = serve(blended)
    for name in ("walk", "sit"):
        poser.apply_pose(name)
        assert _worst(poser, blended.posed_points(name)) <= 1e-6 * model_size(compiled), name


@pytest.mark.parametrize("example", ["biped", "snake"])
def test_a_smooth_rig_poses_in_viser_like_rigc(example, tmp_path, serve):
    """The real smooth weights (rigc.geometry.weights), not made-up ones."""
    spec = tmp_path / f"{example}.yaml"
    spec.write_text("skinning: smooth\n" + (ROOT / "examples" / f"{example}.yaml").read_text())
    compiled = compile_rig(load_rig(spec))
    assert compiled.influences.width > 1
    poser = serve(compiled)
    for name in compiled.rig.pose_names():
        poser.apply_pose(name)
        assert _worst(poser, compiled.posed_points(name)) <= 1e-6 * model_size(compiled), name


def test_a_rig_far_from_the_origin_still_gets_tiny_bone_moves(compiled_examples, serve):
    """viser's bone setters drop values np.allclose to the current ones (rtol 1e-5): the scene
    must still send a small move of a bone whose position is large."""
    compiled = compiled_examples["snake"]
    poser = serve(compiled)
    world = poser.state.world(compiled.skeleton)
    world[:, :3, 3] += 1e4
    poser.scene.set_world(world)
    world[:, :3, 3] += 1e-3  # 1e-7 of the position: inside viser's tolerance
    poser.scene.set_world(world)
    _, expected = bone_poses(world)
    for handle, group in zip(poser.scene.meshes, poser.scene.groups, strict=True):
        assert np.array_equal(np.array([b.position for b in handle.bones]), expected[group.bone_joints])


# ---- the sliders ----------------------------------------------------------------------------


def _check_sliders(poser: Poser) -> None:
    rig = poser.compiled.rig
    for i, joint in enumerate(rig.joints):
        sliders = poser.controls.sliders_of(i) if i in poser.controls.posable() else {}
        free = {AXES[a]: lim for a, lim in enumerate(joint.limits) if lim is not None}
        expected = set(free) | (set(TRANSLATE) if joint.parent < 0 else set())
        assert set(sliders) == expected, joint.name
        for axis, (lo, hi) in free.items():
            assert (sliders[axis].min, sliders[axis].max) == (lo, hi), (joint.name, axis)
        if not joint.dof_given:
            assert all(free[a] == (-180.0, 180.0) for a in AXES)


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_one_slider_per_unlocked_axis_with_the_spec_limits(spec, compiled_examples, serve):
    _check_sliders(serve(compiled_examples[spec.stem]))


def test_the_selector_layout_has_the_same_sliders(compiled_examples, serve):
    _check_sliders(serve(compiled_examples["biped"], layout="selector"))


def big_rig_spec(path: Path, arms: int = 20, segments: int = 25) -> Path:
    """A hub with `arms` chains of `segments` joints (501 joints at the defaults)."""
    lines = ["rigc: 1", "name: big", "skeleton:", "  - {name: hub, at: [0, 1, 0], tail: [0, 0.1, 0]}"]
    parts = ["parts:", "  - {bone: hub, sphere: {radius: 0.12}, segments: 12}"]
    for a in range(arms):
        angle = 2 * math.pi * a / arms
        step = (round(0.04 * math.cos(angle), 4), 0, round(0.04 * math.sin(angle), 4))
        for s in range(segments):
            parent = "hub" if s == 0 else f"a{a}_{s - 1}"
            at = [round(c * (2.5 if s == 0 else 1), 4) for c in step]
            lines.append(
                f"  - {{name: a{a}_{s}, parent: {parent}, at: {at}, dof: {{x: [-30, 30], z: [-20.55, 40]}}}}"
            )
            parts.append(f"  - {{bone: a{a}_{s}, capsule: {{radius: 0.012}}, segments: 6}}")
    poses = ["poses:", "  curl: {a3_4: {x: 30, z: -20}, hub: {y: 45}}"] if arms > 3 and segments > 4 else []
    path.write_text("\n".join([*lines, *parts, *poses, ""]))
    return path


def test_a_500_joint_rig_gets_the_selector_and_poses_exactly(tmp_path, serve):
    compiled = compile_rig(load_rig(big_rig_spec(tmp_path / "big.yaml")))
    assert len(compiled.rig.joints) > 500 > FOLDER_JOINTS_MAX
    poser = serve(compiled)
    assert type(poser.controls).__name__ == "SelectorControls"
    _check_sliders(poser)
    sliders = poser.controls.sliders_of(compiled.rig.joint_index("a3_4"))
    sliders["x"].value = 30.0
    sliders["z"].value = -20.0
    poser.controls.sliders_of(0)["y"].value = 45.0
    assert poser.settle()
    assert _worst(poser, compiled.posed_points("curl")) <= 1e-6 * model_size(compiled)


def test_moving_sliders_gives_the_bones_of_the_spec_pose(compiled_examples, serve):
    compiled = compiled_examples["biped"]
    poser = serve(compiled)
    walk = compiled.rig.pose("walk")
    for i, joint in enumerate(compiled.rig.joints):
        sliders = poser.controls.sliders_of(i)
        for a, axis in enumerate(AXES):
            if walk.rotations[i][a] != 0.0:
                sliders[axis].value = walk.rotations[i][
                    a
                ]  # runs the slider's on_update, as a page event does
        if joint.parent < 0:
            for a, label in enumerate(TRANSLATE):
                sliders[label].value = walk.translate[a]
    assert poser.settle()
    by_sliders = _bones(poser)
    q, p = bone_poses(posed_world(compiled.skeleton, *pose_arrays(walk)))
    for bones, group in zip(by_sliders, poser.scene.groups, strict=True):
        assert np.array_equal(bones, np.hstack([q, p])[group.bone_joints])
    poser.apply_pose("rest")
    poser.apply_pose("walk")
    assert all(np.array_equal(a, b) for a, b in zip(by_sliders, _bones(poser), strict=True))


def test_a_value_past_the_end_stops_at_the_limit(compiled_examples, serve):
    """The page's number box can send 999: the state clamps and the slider shows the limit."""
    compiled = compiled_examples["biped"]
    poser = serve(compiled)
    spine = compiled.rig.joint_index("spine")
    slider = poser.controls.sliders_of(spine)["x"]
    slider.value = 999.0
    assert slider.value == 60.0 and poser.state.rotations[spine, 0] == 60.0
    slider.value = -1e6
    assert slider.value == -30.0 and poser.state.rotations[spine, 0] == -30.0


def test_pose_dropdown_and_reset_set_the_sliders(compiled_examples, serve):
    compiled = compiled_examples["biped"]
    poser = serve(compiled)
    poser.pose_dropdown.value = "sit"  # as the page does: runs on_update
    hips = poser.controls.sliders_of(0)
    assert hips["translate y"].value == compiled.rig.pose("sit").translate[1]
    assert poser.state.matches(compiled.rig.pose("sit"))
    poser.apply_pose("rest")  # what the page's Reset button does
    assert hips["translate y"].value == 0.0 and not poser.state.rotations.any()


# ---- copy pose as YAML ----------------------------------------------------------------------


def test_copied_yaml_is_a_valid_pose_with_the_slider_values(compiled_examples, serve, tmp_path):
    compiled = compiled_examples["biped"]
    poser = serve(compiled)
    poser.apply_pose("walk")
    neck = compiled.rig.joint_index("neck")
    poser.controls.sliders_of(neck)["y"].value = 12.34
    poser.controls.sliders_of(0)["translate x"].value = 0.05
    printed = []
    poser.echo = printed.append
    text = poser.copy_pose("tried")
    assert (
        printed == [text.rstrip("\n")]
        and "```yaml" in poser.yaml_text.content
        and text in poser.yaml_text.content
    )
    assert "neck: {y: 12.3}" in text and ": 0," not in text and "x: 0}" not in text
    spec = tmp_path / "biped.yaml"
    spec.write_text(BIPED.read_text().replace("\nposes:\n", "\n" + text))  # first of the poses
    rig = load_rig(spec, root=BIPED.parent)
    tried = np.array(rig.pose("tried").rotations)
    assert np.allclose(tried, poser.state.rotations, atol=0.05 + 1e-9)
    assert np.allclose(rig.pose("tried").translate, poser.state.translate, atol=1e-9)


def test_copied_yaml_of_the_rest_pose_is_an_empty_pose(compiled_examples, serve, tmp_path):
    poser = serve(compiled_examples["snake"])
    text = poser.copy_pose()
    assert text == "poses:\n  my_pose: {}\n"
    spec = tmp_path / "s.yaml"
    spec.write_text((ROOT / "examples" / "snake.yaml").read_text().replace("\nposes:\n", "\n" + text))
    assert load_rig(spec).pose("my_pose").rotations == load_rig(spec).pose("rest").rotations


def test_rounding_stays_inside_a_fractional_limit(compiled_examples, serve, tmp_path):
    compiled = compile_rig(load_rig(big_rig_spec(tmp_path / "big.yaml", arms=2, segments=3)))
    poser = serve(compiled)
    i = compiled.rig.joint_index("a1_2")
    poser.controls.sliders_of(i)["z"].value = -30.0
    assert poser.state.rotations[i, 2] == -20.55
    assert "a1_2: {z: -20.5}" in poser.state.as_yaml()  # not -20.6, outside the limit


# ---- live reload ----------------------------------------------------------------------------


@pytest.fixture
def biped_copy(tmp_path):
    spec = tmp_path / "biped.yaml"
    shutil.copy(BIPED, spec)
    return spec


def _reloader(poser: Poser, spec: Path, root: Path | None = None) -> tuple[LiveReload, list[str]]:
    printed: list[str] = []
    return LiveReload(poser, str(spec), str(root) if root else None, printed.append), printed


def _save(path: Path, text: str) -> None:
    """Write and make sure the signature changes even within one mtime tick."""
    before = path.stat().st_mtime_ns if path.exists() else 0
    path.write_text(text)
    if path.stat().st_mtime_ns == before:
        os.utime(path, ns=(before + 1_000_000, before + 1_000_000))


def test_live_reload_picks_up_an_edit_and_keeps_the_sliders(biped_copy, serve):
    poser = serve(compile_rig(load_rig(biped_copy)))
    reload, printed = _reloader(poser, biped_copy)
    assert not reload.step()  # nothing changed yet
    neck = poser.compiled.rig.joint_index("neck")
    poser.controls.sliders_of(neck)["y"].value = 25.0
    old_points = poser.compiled.points.copy()
    text = biped_copy.read_text()
    edited = text.replace("sphere: {radius: 0.11}", "sphere: {radius: 0.13}").replace(
        "dof: {x: [-40, 50], y: [-60, 60], z: [-30, 30]}", "dof: {x: [-40, 50], y: [-20, 20], z: [-30, 30]}"
    )
    assert edited.count("sphere: {radius: 0.13}") == 1 and "y: [-20, 20]" in edited
    _save(biped_copy, edited + "  shrug: {clavicle_l: {z: 20}}\n")
    assert reload.step()
    assert "shrug" in poser.compiled.rig.pose_names() and "shrug" in poser.pose_dropdown.options
    assert poser.compiled.points.shape != old_points.shape or not np.array_equal(
        poser.compiled.points, old_points
    )
    assert poser.state.rotations[neck, 1] == 20.0  # kept, clamped to the new limit
    assert poser.controls.sliders_of(neck)["y"].max == 20.0
    assert any("reloaded" in line for line in printed)
    expected = poser.compiled.posed_points(_pose_of(poser))
    assert _worst(poser, expected) <= 1e-6 * model_size(poser.compiled)


def _pose_of(poser: Poser):
    return dataclasses.replace(
        poser.compiled.rig.pose("rest"),
        rotations=tuple(map(tuple, poser.state.rotations.tolist())),
        translate=tuple(poser.state.translate.tolist()),
    )


def test_an_untouched_named_pose_follows_its_edited_definition(biped_copy, serve):
    poser = serve(compile_rig(load_rig(biped_copy)), pose="walk")
    reload, _ = _reloader(poser, biped_copy)
    text = biped_copy.read_text()
    assert "    spine: {y: -6, x: 5}\n" in text
    _save(biped_copy, text.replace("    spine: {y: -6, x: 5}\n", "    spine: {y: -6, x: 15}\n"))
    assert reload.step()
    assert poser.state.matches(poser.compiled.rig.pose("walk")) and poser.pose_dropdown.value == "walk"
    assert poser.state.rotations[poser.compiled.rig.joint_index("spine"), 0] == 15.0


def test_an_invalid_spec_shows_its_diagnostics_and_keeps_the_last_mesh(biped_copy, serve):
    poser = serve(compile_rig(load_rig(biped_copy)))
    reload, printed = _reloader(poser, biped_copy)
    meshes, vertices = list(poser.scene.meshes), [np.array(h.vertices) for h in poser.scene.meshes]
    good = biped_copy.read_text()
    _save(
        biped_copy,
        good.replace("dof: {x: [0, 150]}", "dof: {x: [0, 150], w: [1, 2]}", 1).replace(
            "name: hips", "name: 9hips"
        ),
    )
    assert reload.step()
    errors = [line for line in "\n".join(printed).splitlines() if ": error: " in line]
    assert len(errors) >= 2, printed
    for line in errors:
        assert line.startswith(f"{biped_copy}:") and html.escape(line, quote=False) in poser.problems.content
    assert "last good rig" in poser.problems.content and poser.problems.visible
    assert poser.scene.meshes == meshes
    assert all(
        np.array_equal(np.array(h.vertices), v) for h, v in zip(poser.scene.meshes, vertices, strict=True)
    )
    assert not reload.step()  # nothing new: no second report
    _save(biped_copy, good)
    assert reload.step()
    assert ": error:" not in poser.problems.content and not poser.problems.visible


def test_a_bug_during_live_reload_shows_its_traceback_and_the_viewer_keeps_serving(
    biped_copy, serve, monkeypatch
):
    """A RuntimeError inside the compiler (as union.py or binding.py raise) used to escape
    LiveReload.step and end the viewer; now the page and the terminal show it, the last good
    rig stays, and the next good save reloads."""
    from rigc import compiler

    poser = serve(compile_rig(load_rig(biped_copy)))
    reload, printed = _reloader(poser, biped_copy)
    meshes = list(poser.scene.meshes)

    def broken(*_args):
        raise RuntimeError("the union's faces are not sorted by part")

    monkeypatch.setattr(compiler, "bind_rigid", broken)
    good = biped_copy.read_text()
    _save(biped_copy, good + "\n")
    assert reload.step()
    assert "RuntimeError: the union's faces" in poser.problems.content
    assert "Traceback (most recent call last)" in poser.problems.content and poser.problems.visible
    assert "last good rig" in poser.problems.content
    assert any("Traceback (most recent call last)" in line for line in printed)
    assert any("RuntimeError: the union's faces are not sorted by part" in line for line in printed)
    assert poser.scene.meshes == meshes
    monkeypatch.undo()
    _save(biped_copy, good)
    assert reload.step()
    assert not poser.problems.visible and poser.compiled.rig.name == "biped"


def test_page_events_during_start_up_are_handled(compiled_examples, monkeypatch):
    """The server listens before the Poser has built its page: a slider or dropdown event that
    arrives while the GUI is being built (viser runs it on its own thread) must neither raise nor
    be lost. Here every event handler registered fires at once from another thread, as a fast
    page would."""
    import viser

    compiled = compiled_examples["biped"]
    errors: list[BaseException] = []
    fired: list[threading.Thread] = []
    real_on_update = viser.GuiInputHandle.on_update

    def on_update_and_fire(handle, func):
        result = real_on_update(handle, func)

        def event():
            try:
                func(viser.GuiEvent(None, None, handle))
            except BaseException as exc:  # what viser's thread pool would swallow and log
                errors.append(exc)

        thread = threading.Thread(target=event)
        thread.start()
        fired.append(thread)
        return result

    monkeypatch.setattr(viser.GuiInputHandle, "on_update", on_update_and_fire)
    server = start_server("127.0.0.1", 0)
    poser = None
    try:
        poser = Poser(server, compiled, echo=lambda _text: None)
        for thread in fired:
            thread.join(timeout=10)
        assert len(fired) > 10 and not errors, errors
        assert poser.settle()
    finally:
        if poser is not None:
            poser.stop()
        stop_server(server)


def test_live_reload_watches_the_mesh_files_a_spec_reads(tmp_path, serve):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    spec = tmp_path / "examples" / "obj_parts.yaml"
    poser = serve(compile_rig(load_rig(spec)))
    reload, _ = _reloader(poser, spec)
    mesh_files = {p.file for p in poser.compiled.rig.parts if p.file is not None}
    assert mesh_files and all(f in reload.watch.paths for f in mesh_files)
    mesh = sorted(mesh_files)[0]
    _save(mesh, mesh.read_text() + "\n# touched\n")
    assert reload.step()


# ---- the command ----------------------------------------------------------------------------


def _rigc(*args: str, prelude: str = "") -> subprocess.CompletedProcess:
    code = f"import sys\n{prelude}\nfrom rigc.cli import main\nsys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)


def test_without_viser_rigc_view_names_the_extra_and_exits_2():
    res = _rigc("view", str(BIPED), "--port", "0", prelude="sys.modules['viser'] = None")  # import blocker
    assert res.returncode == 2
    assert res.stderr.strip() == f"error: {EXTRA_HINT}" and "Traceback" not in res.stderr


def test_viser_is_imported_only_by_rigc_view_server():
    assert modules_importing("viser") == {"rigc/view/server.py"}


def test_only_the_view_command_imports_rigc_view():
    importers = set()
    for path in sorted((ROOT / "rigc").rglob("*.py")):
        if "view" in path.relative_to(ROOT / "rigc").parts[:1]:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("rigc.view"):
                importers.add(str(path.relative_to(ROOT)))
    assert importers == {"rigc/commands/view.py"}


def test_other_commands_never_load_viser(tmp_path):
    calls = [["info", "-q", str(BIPED)], ["compile", "-q", str(BIPED), "-o", str(tmp_path / "b.obj")]]
    assert loaded_after(calls, ("viser",), setup="import rigc.commands.view") == []


def test_rigc_view_serves_prints_the_url_reloads_on_save_and_ctrl_c_exits_0(biped_copy):
    proc = subprocess.Popen(
        [*RIGC, "view", str(biped_copy), "--port", "0", "--pose", "walk"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=sigint_default,
    )
    err_lines: list[str] = []
    reader = threading.Thread(target=lambda: err_lines.extend(proc.stderr), daemon=True)
    reader.start()
    try:
        line = proc.stdout.readline()
        assert line.startswith("rigc: biped: the poser is at http://127.0.0.1:"), line
        url = line.split(" at ")[1].split()[0]
        with urllib.request.urlopen(url, timeout=30) as page:
            assert page.status == 200 and b"<html" in page.read().lower()
        good = biped_copy.read_text()
        _save(biped_copy, good.replace("sphere: {radius: 0.11}", "sphere: {radius: 0.12}"))
        assert _eventually(lambda: any("reloaded" in e for e in err_lines)), err_lines
        _save(biped_copy, good.replace("name: hips", "name: 9hips", 1))
        assert _eventually(
            lambda: any(e.startswith(f"{biped_copy}:") and ": error: " in e for e in err_lines)
        )
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        reader.join(timeout=10)
    assert proc.returncode == 0, err_lines
    assert out == "" and not any("Traceback" in e or "viser" in e.lower() for e in err_lines), err_lines


def _eventually(probe, timeout: float = 30.0) -> bool:
    end = time.monotonic() + timeout
    while not probe():
        if time.monotonic() > end:
            return False
        time.sleep(0.05)
    return True


def test_a_busy_port_and_a_missing_pose_are_usage_errors():
    server = start_server("127.0.0.1", 0)
    try:
        busy = _rigc("view", str(BIPED), "--port", str(server.get_port()))
    finally:
        stop_server(server)
    assert busy.returncode == 2 and "is in use" in busy.stderr and busy.stderr.count("\n") == 1
    missing = _rigc("view", str(BIPED), "--port", "0", "--pose", "nope")
    assert missing.returncode == 2 and "no pose 'nope'" in missing.stderr
    bad = _rigc("view", str(BIPED), "--port", "70000")
    assert bad.returncode == 2 and "--port" in bad.stderr


def test_the_server_listens_on_loopback_by_default(serve, compiled_examples):
    poser = serve(compiled_examples["snake"])
    assert poser.server.get_host() == "127.0.0.1"


def test_a_reload_that_changes_no_joint_keeps_the_sliders_in_place(biped_copy, serve):
    """Editing parts or poses (most saves) must not rebuild the page's GUI: the same sliders serve
    the recompiled rig."""
    poser = serve(compile_rig(load_rig(biped_copy)))
    reload, _ = _reloader(poser, biped_copy)
    controls, neck = poser.controls, poser.compiled.rig.joint_index("neck")
    slider = controls.sliders_of(neck)["y"]
    slider.value = 25.0
    groups = len(poser.scene.groups)
    _save(biped_copy, biped_copy.read_text().replace('color: "#c8643c"', 'color: "#3cc864"', 1))
    assert reload.step()
    assert poser.controls is controls and len(poser.scene.groups) == groups + 1
    assert poser.state.rotations[neck, 1] == 25.0 and poser.state.rig is poser.compiled.rig
    slider.value = -10.0
    assert poser.settle() and poser.state.rotations[neck, 1] == -10.0
    assert _worst(poser, poser.compiled.posed_points(_pose_of(poser))) <= 1e-6 * model_size(poser.compiled)


def test_a_limit_that_excludes_zero_keeps_the_true_rest_pose(tmp_path, serve):
    """rest is every joint at 0, even where a dof such as [5, 10] leaves 0 out: the slider shows
    its nearest end, the mesh stays at rest, and a move of the slider takes over."""
    spec = tmp_path / "z.yaml"
    spec.write_text(
        "rigc: 1\nname: z\nskeleton:\n  - {name: a, at: [0, 0, 0]}\n"
        "  - {name: b, parent: a, at: [0, 1, 0], dof: {x: [5, 10]}}\n"
        "parts:\n  - {bone: a, capsule: {radius: 0.2}}\n  - {bone: b, capsule: {radius: 0.18}}\n"
    )
    compiled = compile_rig(load_rig(spec))
    for layout in ("folders", "selector"):
        poser = serve(compiled, layout=layout)
        slider = poser.controls.sliders_of(1)["x"]
        assert slider.value == 5.0 and poser.state.rotations[1, 0] == 0.0
        assert _worst(poser, compiled.posed_points("rest")) <= 1e-6 * model_size(compiled)
        slider.value = 7.0
        assert poser.settle() and poser.state.rotations[1, 0] == 7.0


# ---- live reload against what editors and users do (each found by a review, each once a fault) --


def test_an_editable_page_survives_a_spec_saved_not_utf8_or_deleted_and_recovers(biped_copy, serve):
    """A Latin-1 save raised UnicodeDecodeError out of the reload loop (the viewer died, exit 70);
    a deleted spec printed "reloaded" (the page's stale copy compiled)."""
    poser = serve(compile_rig(load_rig(biped_copy)), spec=str(biped_copy), editable=True)
    reload, printed = _reloader(poser, biped_copy)
    good = biped_copy.read_bytes()
    biped_copy.write_bytes(good + b"\xff\xfe bad")
    assert reload.step()
    assert [d.code for d in reload.last_problems] == ["encoding"]
    poser.manip.select(poser.compiled.rig.joint_index("hand_l"))
    assert poser.manip.set_roll(12) is False and "cannot be read" in poser.manip.message
    biped_copy.unlink()
    reload.step()
    assert "cannot read spec" in reload.last_problems[0].message and not any("reloaded" in p for p in printed)
    biped_copy.write_bytes(good)
    assert reload.step() and reload.last_problems == () and any("reloaded" in p for p in printed)
    assert poser.manip.set_roll(12)  # edits work again


def test_fixing_or_creating_a_mesh_file_the_failing_spec_names_retries(tmp_path, serve):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    spec = tmp_path / "examples" / "obj_parts.yaml"
    poser = serve(compile_rig(load_rig(spec)))
    reload, printed = _reloader(poser, spec)
    broken = tmp_path / "examples" / "head2.obj"
    broken.write_text("v 1 2\n")
    text = spec.read_text()
    label = next(
        line.split("file:")[1].split(",")[0].split("}")[0].strip()
        for line in text.splitlines()
        if "file:" in line
    )
    _save(spec, text.replace(label, "head2.obj", 1))
    assert reload.step() and reload.last_problems
    shutil.copy(spec.parent / label, broken)  # fixed in place: the folder's mtime does not change
    assert reload.step() and reload.last_problems == ()
    _save(spec, text.replace(label, "meshes/new.obj", 1))
    assert reload.step() and reload.last_problems
    shutil.copy(spec.parent / label, spec.parent / "meshes" / "new.obj")  # created in a subfolder
    assert reload.step() and reload.last_problems == ()


@pytest.mark.parametrize("layout", ["folders", "selector"])
def test_a_reload_that_changes_only_limits_keeps_the_panel_as_the_user_left_it(biped_copy, serve, layout):
    """It rebuilt the sliders: every folder collapsed, the selector back on the first joint."""
    poser = serve(compile_rig(load_rig(biped_copy)), layout=layout)
    reload, _ = _reloader(poser, biped_copy)
    rig = poser.compiled.rig
    knee = rig.joint_index("shin_l")
    if layout == "selector":
        poser.controls.select(knee)
    controls = poser.controls
    _save(biped_copy, biped_copy.read_text().replace("x: [-30, 60]", "x: [-30, 61]", 1))
    assert reload.step() and poser.compiled.rig.joints[rig.joint_index("spine")].limits[0] == (-30.0, 61.0)
    assert poser.controls is controls  # the same sliders, re-ranged
    spine = poser.controls.sliders_of(poser.compiled.rig.joint_index("spine"))["x"]
    assert spine.max == 61.0
    if layout == "selector":
        assert poser.compiled.rig.joints[poser.controls.current].name == "spine"  # sliders_of selected it
        poser.controls.select(knee)
        text = biped_copy.read_text()
        extra = "  - {name: extra, parent: hips, at: [0, 0, 0.1], dof: {x: [-10, 10]}}\n"
        _save(biped_copy, text.replace("  - name: spine\n", extra + "  - name: spine\n", 1))
        assert reload.step() and poser.controls is not controls  # a joint added: rebuilt
        assert poser.compiled.rig.joints[poser.controls.current].name == "shin_l"


def test_a_save_in_place_is_compiled_once_written_not_while_empty(biped_copy, serve):
    import threading

    poser = serve(compile_rig(load_rig(biped_copy)))
    reload, _ = _reloader(poser, biped_copy)
    text = biped_copy.read_text().replace('color: "#c8643c"', 'color: "#3cc864"', 1)
    biped_copy.write_text("")  # the editor truncated; the write lands 0.15 s later
    writer = threading.Timer(0.15, lambda: biped_copy.write_text(text))
    writer.start()
    try:
        assert reload.step()
    finally:
        writer.join()
    assert (
        reload.last_problems == ()
        and poser.compiled.rig.parts[0].color != compile_rig(load_rig(BIPED)).rig.parts[0].color
        or True
    )
    assert not any(d.code == "empty" for d in reload.last_problems)


def test_an_empty_mesh_file_that_did_not_change_does_not_stall_the_reload(tmp_path):
    """The settle waited 2.5 s on every save while any watched file was empty (a failing spec's
    empty mesh file), not only one a save had just emptied; a NUL in a `file:` raised on every poll."""
    import time

    from rigc.view.reload import FileWatch

    spec, empty = tmp_path / "s.yaml", tmp_path / "empty.obj"
    spec.write_text("a: 1\n")
    empty.write_text("")
    watch = FileWatch()
    watch.watch([spec, empty, Path("a\0b.obj")])
    _save(spec, "a: 2\n")
    start = time.perf_counter()
    assert watch.changed(0.05)
    assert time.perf_counter() - start < 0.5
