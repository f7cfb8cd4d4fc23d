"""`rigc view`'s direct manipulation and editing without a browser: the gizmo, IK and edit-mode
entry points the page's callbacks call (rigc.view.manipulate), through viser's server-side
handles, and the span edits behind "Save" (rigc.frontend.spec_edit)."""

from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from support import gripper_spec, posers, run_rigc

from rigc.frontend import load_rig
from rigc.frontend.spec_edit import DELETE, apply_edit
from rigc.geometry.transforms import rotation_xyz
from rigc.golden.fingerprint import fingerprint, model_size
from rigc.model import Pose
from rigc.pipeline import build
from rigc.view.document import HISTORY
from rigc.view.ik import ChainSolver, chain, default_anchor
from rigc.view.manipulate import Manipulator, _matrix, _wxyz

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
BIPED = ROOT / "examples" / "biped.yaml"


@pytest.fixture
def serve():
    """serve(spec, **poser options) -> an editable Poser of `spec` on its own server (port 0)."""
    with posers() as make:
        yield lambda spec, **kwargs: make(
            build(spec).require(), spec=str(spec), **{"editable": True, **kwargs}
        )


@pytest.fixture
def biped_copy(tmp_path):
    spec = tmp_path / "biped.yaml"
    shutil.copy(BIPED, spec)
    return spec


def _copy_example(spec: Path, tmp_path: Path) -> Path:
    out = tmp_path / spec.name
    shutil.copy(spec, out)
    if (spec.parent / "meshes").is_dir():
        shutil.copytree(spec.parent / "meshes", tmp_path / "meshes", dirs_exist_ok=True)
    return out


def _within_limits(rig, rotations: np.ndarray) -> bool:
    for i, joint in enumerate(rig.joints):
        for a, lim in enumerate(joint.limits):
            value = rotations[i, a]
            if lim is None and value != 0.0:
                return False
            if lim is not None and not lim[0] <= value <= lim[1]:
                return False
    return True


def _random_rotation(rng) -> np.ndarray:
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


# ---- gizmo and IK never leave the limits -------------------------------------------------------


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_gizmo_and_ik_updates_never_leave_the_limits(spec, tmp_path, serve):
    poser = serve(_copy_example(spec, tmp_path))
    rig, manip = poser.compiled.rig, poser.manip
    rng = np.random.default_rng(7)
    size = poser.compiled.skeleton.size
    for joint in rng.permutation(len(rig.joints))[:8]:
        manip.select(int(joint))
        for _ in range(6):
            manip.turn(_random_rotation(rng))  # any orientation: the joint takes the nearest in-limit
            assert _within_limits(rig, poser.state.rotations)
        # the gizmo was set back to what the angles give
        world = poser.world()
        assert all(np.allclose(_matrix(r.wxyz), world[joint, :3, :3], atol=1e-6) for r in manip.rings)
        if rig.joints[int(joint)].parent >= 0:
            for _ in range(4):
                manip.reach(world[joint, :3, 3] + rng.normal(size=3) * size * 0.5)
                assert _within_limits(rig, poser.state.rotations)
        # sliders follow the gizmo
        sliders = poser.controls.sliders_of(int(joint))
        for a, axis in enumerate("xyz"):
            if axis in sliders:
                assert sliders[axis].value == pytest.approx(poser.state.rotations[joint, a], abs=1e-9)


def test_a_locked_axis_has_no_ring_and_a_ring_stops_at_the_limit(biped_copy, serve):
    poser = serve(biped_copy)
    rig, manip = poser.compiled.rig, poser.manip
    shin = rig.joint_index("shin_l")  # dof {x: [0, 150]}
    manip.select(shin)
    assert [r.visible for r in manip.rings] == [True, False, False]
    frame = poser.world()[shin, :3, :3]
    for degrees in (40.0, 170.0, -30.0):
        c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
        turned = frame @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        manip.turn(_wxyz(turned))
        expected = min(max(degrees, 0.0), 150.0)
        assert poser.state.rotations[shin, 0] == pytest.approx(expected, abs=1e-6)
        assert poser.state.rotations[shin, 1:].tolist() == [0.0, 0.0]
        frame = poser.world()[shin, :3, :3] @ np.array(
            [[1, 0, 0], [0, np.cos(np.radians(-expected)), -np.sin(np.radians(-expected))],
             [0, np.sin(np.radians(-expected)), np.cos(np.radians(-expected))]]
        )  # fmt: skip


def test_the_gizmo_follows_the_sliders(biped_copy, serve):
    poser = serve(biped_copy)
    spine = poser.compiled.rig.joint_index("spine")
    poser.manip.select(spine)
    poser.controls.sliders_of(spine)["x"].value = 45.0
    poser.settle()
    assert np.allclose(_matrix(poser.manip.rings[0].wxyz), poser.world()[spine, :3, :3], atol=1e-6)


GRIPPER = gripper_spec("{ty: [0, 0.04], tz: [-0.02, 0.01], z: [-10, 10]}")


def _gripper(tmp_path, serve):
    """The test gripper served: (poser, the finger's joint index, the arm's)."""
    spec = tmp_path / "gripper.yaml"
    spec.write_text(GRIPPER)
    poser = serve(spec)
    rig = poser.compiled.rig
    return poser, rig.joint_index("finger"), rig.joint_index("arm")


def test_a_sliding_joint_slides_with_arrows_on_its_axes_within_its_limits(tmp_path, serve):
    poser, finger, arm = _gripper(tmp_path, serve)
    manip, state = poser.manip, poser.state
    manip.select(arm)
    assert not manip.slide_arrows.visible  # arm only turns
    poser.controls.sliders_of(arm)["x"].value = 40.0  # the finger's frame F turns with the arm
    poser.controls.sliders_of(finger)["z"].value = 10.0  # and the finger's own turn is not F's
    poser.settle()
    manip.select(finger)
    arrows = manip.slide_arrows
    assert arrows.visible and arrows._rigc_key[1:] == ((False, True, True), False, False)
    assert [ring.visible for ring in manip.rings] == [False, False, True]

    def frame() -> tuple[np.ndarray, np.ndarray]:  # F: the finger's world frame before S = Tr(s) R
        world = poser.world()[finger]
        turn = world[:3, :3] @ rotation_xyz(state.rotations[finger]).T
        return world[:3, 3] - turn @ state.slides[finger], turn

    origin, axes = frame()
    assert np.allclose(_matrix(arrows.wxyz), axes, atol=1e-6)
    for wanted, expected in (
        ((0.05, 0.03, -0.01), (0.0, 0.03, -0.01)),  # tx does not slide: it stays 0
        ((0.0, 0.09, 0.5), (0.0, 0.04, 0.01)),  # past both limits: stops at them
        ((0.0, -1.0, -1.0), (0.0, 0.0, -0.02)),
    ):
        got = manip.slide_to(origin + axes @ np.array(wanted))
        assert got == pytest.approx(expected, abs=1e-12)
        assert state.slides[finger] == pytest.approx(expected, abs=1e-12)
        assert np.allclose(arrows.position, poser.world()[finger, :3, 3], atol=1e-9)  # set back on the joint
        assert poser.controls.sliders_of(finger)["ty"].value == pytest.approx(expected[1], abs=1e-9)
        assert np.allclose(frame()[0], origin, atol=1e-9)  # sliding leaves F where it was
    assert state.rotations[finger].tolist() == [0.0, 0.0, 10.0]
    manip.set_mode("edit")
    assert not manip.slide_arrows.visible


def test_ik_counts_the_slides_of_the_chain(tmp_path, serve):
    """The IK handle of a slid joint reaches where the page draws the tail (slides included)."""
    poser, finger, arm = _gripper(tmp_path, serve)
    manip, state = poser.manip, poser.state
    lengths = poser.compiled.skeleton.lengths

    def tail() -> np.ndarray:
        world = poser.world()[finger]
        return world[:3, 3] + world[:3, 1] * lengths[finger]

    state.set_slide(finger, 1, 0.03)
    state.set_slide(finger, 2, -0.02)
    state.set_rotation(arm, 0, 30.0)
    state.set_rotation(finger, 2, 5.0)
    target = tail()  # reachable: the tail of an in-limit pose with these slides
    state.set_rotation(arm, 0, 0.0)
    state.set_rotation(finger, 2, 0.0)
    manip.select(finger)
    for k in range(1, 11):  # a drag, as the page sends it
        error = manip.reach(tail() + (target - tail()) * k / 10)
    assert np.linalg.norm(tail() - target) < 1e-4 * poser.compiled.skeleton.size, (tail(), target)
    assert error < 1e-4 * poser.compiled.skeleton.size
    assert state.slides[finger].tolist() == [0.0, 0.03, -0.02]  # IK turns; the slides stay


# ---- IK reaches what is reachable ----------------------------------------------------------------


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_ik_reaches_every_reachable_target(spec):
    compiled = build(spec).require()
    rig, skel = compiled.rig, compiled.skeleton
    size = model_size(compiled)
    rng = np.random.default_rng(3)
    rest = np.zeros((len(rig.joints), 3))
    translate = np.zeros(3)
    world = skel.rest_world
    tried = 0
    for joint in range(len(rig.joints)):
        anchor = default_anchor(rig, joint)
        if rig.joints[joint].parent < 0 or len(chain(rig, joint, anchor)) == 0:
            continue
        solver = ChainSolver(rig, skel, joint, anchor, size)
        if not solver.vars:
            continue
        for _ in range(5):
            pose = rest.copy()
            for k, a in solver.vars:
                lim = rig.joints[solver.chain[k]].limits[a]
                pose[solver.chain[k], a] = rng.uniform(lim[0], lim[1])
            target = solver.tail_of(world, pose, translate)
            result = solver.solve(world, rest, translate, target)
            assert result.error <= 1e-4 * size, (rig.joints[joint].name, result.error / size)
            assert _within_limits(rig, result.rotations)
            tried += 1
    assert tried >= 5


def test_an_unreachable_target_ends_at_the_nearest_reachable_pose(biped_copy, serve):
    poser = serve(biped_copy)
    rig, manip = poser.compiled.rig, poser.manip
    hand = rig.joint_index("hand_l")
    manip.select(hand)
    assert rig.joints[manip.anchor].name == "chest"
    far = poser.world()[hand, :3, 3] + np.array([10.0, 0.0, 0.0])  # far along the arm
    error = manip.reach(far)
    assert _within_limits(rig, poser.state.rotations)
    world = poser.world()
    tail = world[hand, :3, 3] + world[hand, :3, 1] * poser.compiled.skeleton.lengths[hand]
    reach = np.linalg.norm(tail - world[rig.joint_index("chest"), :3, 3])
    assert error == pytest.approx(np.linalg.norm(far - tail))
    assert reach > 0.5  # the arm stretched out towards it
    manip.set_anchor(rig.joint_index("clavicle_l"))
    assert rig.joints[manip.anchor].name == "clavicle_l"


# ---- span edits keep every other byte --------------------------------------------------------------


def _diff_bytes(a: bytes, b: bytes) -> tuple[bytes, bytes]:
    """The differing middle of two byte strings (common prefix and suffix removed)."""
    p = 0
    while p < min(len(a), len(b)) and a[p] == b[p]:
        p += 1
    s = 0
    while s < min(len(a), len(b)) - p and a[-1 - s] == b[-1 - s]:
        s += 1
    return a[p : len(a) - s], b[p : len(b) - s]


def test_an_edit_of_one_value_changes_only_its_bytes(biped_copy, serve):
    original = biped_copy.read_bytes()
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    manip.select(0)
    assert manip.move_head([0.0, 1.05, 0.0])
    assert manip.save_skeleton()
    old, new = _diff_bytes(original, biped_copy.read_bytes())
    assert (old, new) == (b"", b"5")  # "at: [0, 1.0, 0]" -> "at: [0, 1.05, 0]"
    saved = biped_copy.read_bytes()
    assert saved == original.replace(b"    at: [0, 1.0, 0]\n", b"    at: [0, 1.05, 0]\n", 1)


def test_span_edits_keep_comments_style_and_blank_lines():
    text = (
        "# top comment\r\n"
        "skeleton:\r\n"
        "  - name: a   # the root\r\n"
        "    at: [0, 1.0, 0]  # head\r\n"
        "\r\n"
        "  - {name: b, parent: a, at: [0, 0.5, 0], dof: {x: [-10, 10], 'y': [-5, 5]}}\r\n"
    )
    edited = apply_edit(text, ("skeleton", 0, "tail"), [0, 0.2, 0])
    assert edited == text.replace("  # head\r\n", "  # head\r\n    tail: [0, 0.2, 0]\r\n")
    edited = apply_edit(text, ("skeleton", 1, "dof", "x"), DELETE)
    assert "dof: {'y': [-5, 5]}}" in edited and edited.count("\r\n") == text.count("\r\n")
    edited = apply_edit(text, ("skeleton", 1, "roll"), 12.5)
    assert edited.endswith("dof: {x: [-10, 10], 'y': [-5, 5]}, roll: 12.5}\r\n")
    assert apply_edit(text, ("skeleton", 0, "at"), [0.0, 1, 0.0]) == text  # equal values: no change
    edited = apply_edit(text, ("poses", "p"), {"a": {"x": 1.5}})
    assert edited == text + "poses:\r\n  p:\r\n    a: {x: 1.5}\r\n"


# ---- save pose, refusals, undo -------------------------------------------------------------------


def test_a_saved_pose_compiles_to_the_fingerprint_the_page_showed(biped_copy, serve):
    poser = serve(biped_copy)
    rig, manip = poser.compiled.rig, poser.manip
    hand = rig.joint_index("hand_l")
    manip.select(hand)
    world = poser.world()
    manip.reach(world[hand, :3, 3] + np.array([0.0, 0.25, 0.15]))
    manip.select(rig.joint_index("head"))
    manip.turn(_wxyz(poser.world()[rig.joint_index("head"), :3, :3] @ _matrix([0.96, 0.0, 0.28, 0.0])))
    assert manip.save_pose("reach")
    shown = Pose("page", tuple(map(tuple, poser.state.rotations)), tuple(poser.state.translate), 0)
    page_print = fingerprint(poser.compiled, shown)
    saved = build(biped_copy).require()
    file_print = fingerprint(saved, "reach")
    for joint, values in page_print["joints"].items():
        assert file_print["joints"][joint] == values, joint
    assert file_print["mesh"] == page_print["mesh"]
    assert "reach" in saved.rig.pose_names()
    # saving it again with the same pose changes nothing
    before = biped_copy.read_bytes()
    assert manip.save_pose("reach")
    assert biped_copy.read_bytes() == before


def test_a_file_changed_on_disk_is_not_overwritten(biped_copy, serve):
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    manip.select(0)
    assert manip.move_head([0.0, 1.1, 0.0])
    other = biped_copy.read_text().replace("name: biped", "name: biped  # changed elsewhere")
    biped_copy.write_text(other)
    assert not manip.save_skeleton()
    assert "changed on disk" in manip.message
    assert biped_copy.read_text() == other
    assert not manip.save_pose("p2")
    assert biped_copy.read_text() == other


def test_undo_restores_the_file_bytes_exactly(biped_copy, serve):
    original = biped_copy.read_bytes()
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    manip.select(poser.compiled.rig.joint_index("chest"))  # no pose turns it
    assert manip.set_limit(1, None)  # lock y
    assert manip.set_limit(0, (-25.0, 55.5))
    assert not manip.set_roll(10.0)  # a centre joint of the symmetric biped: refused, as the front end says
    assert "is not symmetric across the plane" in manip.message
    manip.select(poser.compiled.rig.joint_index("forearm_l"))  # a side joint: its twin follows
    assert manip.set_roll(10.0), manip.message
    assert manip.save_skeleton()
    assert biped_copy.read_bytes() != original
    assert manip.undo() and manip.undo() and manip.undo()
    assert biped_copy.read_bytes() == original
    assert manip.redo()
    assert b"dof: {x: [-20, 40], z: [-20, 20]}" in biped_copy.read_bytes()


def test_fifty_undo_steps(biped_copy, serve):
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    manip.select(poser.compiled.rig.joint_index("forearm_l"))  # a side joint: any roll mirrors
    assert HISTORY >= 50
    texts = [manip.document.text]
    for k in range(55):
        assert manip.set_roll(float(k + 1))
        texts.append(manip.document.text)
    for k in range(55):
        assert manip.undo()
        assert manip.document.text == texts[-2 - k]
    assert manip.document.encode() == biped_copy.read_bytes()


def test_an_invalid_edit_is_refused_and_the_last_good_state_stays(biped_copy, serve):
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    spine = poser.compiled.rig.joint_index("spine")
    manip.select(spine)
    before = (manip.document.text, poser.compiled)
    assert not manip.set_limit(0, (50.0, -20.0))
    lines = biped_copy.read_text().splitlines()
    entry = poser.compiled.rig.joints[spine].line
    dof_line = next(n for n in range(entry, len(lines) + 1) if "dof:" in lines[n - 1])
    assert "has min > max" in manip.message and f"{biped_copy}:{dof_line}:" in manip.message
    assert (manip.document.text, poser.compiled) == before
    assert not manip.document.dirty


def test_read_only_and_token_pages_refuse_edits(biped_copy, serve):
    original = biped_copy.read_bytes()
    poser = serve(biped_copy, editable=False)
    assert not poser.manip.save_pose("p") and biped_copy.read_bytes() == original
    assert poser.manip.mode_dropdown.options == ("pose",)
    paths = {1: "/", 2: "/secret"}
    token = serve(biped_copy, token="secret", client_path=paths.get).manip
    assert token.allowed(SimpleNamespace(client_id=1)) is not None
    assert token.allowed(SimpleNamespace(client_id=2)) is None
    event = SimpleNamespace(client=SimpleNamespace(client_id=1))
    token._edit(event, lambda: token.save_pose("p"))
    assert "token" in token.message and biped_copy.read_bytes() == original


def test_a_click_selects_the_part_under_it(biped_copy, serve):
    poser = serve(biped_copy)
    manip: Manipulator = poser.manip
    joint = manip.clicked([0.0, 1.2, 3.0], [0.0, 0.0, -1.0])
    assert poser.compiled.rig.joints[joint].name == "spine" and manip.selected == joint
    assert manip.select_dropdown.value == "spine"
    assert all(r.visible for r in manip.rings) and manip.handle.visible


def test_read_only_and_edit_together_are_a_usage_error():
    res = run_rigc("view", BIPED, "--port", "0", "--read-only", "--edit")
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert "--read-only and --edit" in res.stderr


def test_live_reload_keeps_the_selection_and_takes_another_editors_save(biped_copy, serve):
    import os

    from rigc.view.reload import LiveReload

    poser = serve(biped_copy)
    manip = poser.manip
    reload = LiveReload(poser, str(biped_copy), None, lambda _t: None, quiet=True)
    rig = poser.compiled.rig
    manip.select(rig.joint_index("hand_l"))
    manip.set_anchor(rig.joint_index("upper_arm_l"))
    manip.set_mode("edit")
    assert manip.set_roll(15.0) and manip.document.dirty
    # the page's own save: the reload changes nothing the page holds
    assert manip.save_skeleton()
    os.utime(biped_copy, ns=(1, 1))
    assert reload.step()
    assert rig.joints[manip.selected].name == "hand_l" and manip.anchor_name == "upper_arm_l"
    assert manip.document.step_back() is not None  # history kept
    assert poser.compiled.rig.joints[manip.selected].roll == 15.0
    # another editor's save: the page takes the file as it is and drops its unsaved edits
    assert manip.set_roll(30.0) and manip.document.dirty
    other = biped_copy.read_text().replace("roll: 15", "roll: 5")
    biped_copy.write_text(other)
    assert reload.step()
    assert not manip.document.dirty and manip.document.text == other
    assert poser.compiled.rig.joints[manip.selected].roll == 5.0
    assert "changed on disk" in manip.message


def test_a_twin_is_edited_through_its_written_entry_and_both_sides_move(biped_copy, serve):
    """The symmetric biped writes only the left arm: a limit set on the right forearm (a twin)
    is written, mirrored, into forearm_l's entry, and both forearms get it (mirror images)."""
    poser = serve(biped_copy)
    manip = poser.manip
    manip.set_mode("edit")
    rig = poser.compiled.rig
    right = rig.joint_index("forearm_r")
    assert rig.joints[right].generated_from is not None
    manip.select(right)
    lo, hi = rig.joints[right].limits[0]
    assert manip.set_limit(0, (lo + 10.0, hi)), manip.message
    sign = rig.joints[right].generated_from.signs[0]
    rig = poser.compiled.rig
    assert rig.joints[rig.joint_index("forearm_r")].limits[0] == (lo + 10.0, hi)
    left = rig.joints[rig.joint_index("forearm_l")].limits[0]
    assert left == ((lo + 10.0, hi) if sign > 0 else (-hi + 0.0, -(lo + 10.0) + 0.0))
    assert manip.save_skeleton(), manip.message
    saved = load_rig(biped_copy)
    assert saved.joints[saved.joint_index("forearm_r")].limits[0] == (lo + 10.0, hi)
    assert "name: forearm_r" not in biped_copy.read_text()  # still written once, on the left


# ---- what users' files and disks do to a save (each found by a review, each once a fault) -------

JAW_SPEC = """\
rigc: 1
name: jaws
symmetry: {plane: x, names: {"*_l": "*_r"}}
skeleton:
  - {name: head, at: [0, 1, 0], tail: [0, 0.2, 0]}
  - {name: jaw_l, parent: head, at: [0.1, 0, 0], tail: [0.2, 0, 0], dof: {z: [-10, 30], tx: [0, 0.04], ty: [0, 0.02]}}
parts:
  - {bone: head, sphere: {radius: 0.15}}
  - {bone: jaw_l, box: {size: [0.05, 0.2, 0.05]}}
"""


def test_a_save_that_fails_leaves_the_spec_as_it_was(biped_copy, serve, monkeypatch):
    """A full disk mid-save: the spec keeps its bytes (it was deleted, as a failed compile's
    output is), no temporary is left, and the page says so instead of raising."""
    import errno
    import pathlib

    before = biped_copy.read_bytes()
    poser = serve(biped_copy)
    real_write = pathlib.Path.write_bytes

    def full_disk(self, data):
        if ".rigc-tmp-" in self.name:
            real_write(self, data[:10])
            raise OSError(errno.ENOSPC, "No space left on device", str(self))
        return real_write(self, data)

    monkeypatch.setattr(pathlib.Path, "write_bytes", full_disk)
    poser.apply_pose("wave")
    assert poser.manip.save_pose("wave2") is False
    assert biped_copy.read_bytes() == before
    assert sorted(p.name for p in biped_copy.parent.iterdir()) == ["biped.yaml"]
    assert "Not saved" in poser.manip.message and "No space left" in poser.manip.message


def test_a_save_writes_through_a_symlink_keeps_the_mode_and_refuses_a_read_only_file(tmp_path):
    from rigc.atomic import OutputError
    from rigc.view.document import SpecDocument

    real = tmp_path / "real.yaml"
    real.write_text(BIPED.read_text())
    link = tmp_path / "link.yaml"
    link.symlink_to(real)
    real.chmod(0o640)
    doc = SpecDocument(link)
    doc.text = doc.text.replace("name: biped", "name: biped2", 1)
    doc.save()
    assert link.is_symlink() and "name: biped2" in real.read_text()
    assert real.stat().st_mode & 0o777 == 0o640
    real.chmod(0o444)
    doc.text = doc.text.replace("name: biped2", "name: biped3", 1)
    with pytest.raises(OutputError, match="read-only"):
        doc.save()
    assert "name: biped2" in real.read_text()


def test_edits_find_their_line_past_a_lone_carriage_return():
    """PyYAML ends a line at a lone CR (and NEL, LS, PS): edits are placed by the marks' character
    index, so a pasted `\\r\\r\\n` no longer shifts them onto the next joint."""
    text = "rigc: 1\nname: t   # pasted\r\r\nskeleton:\n  - {name: b, roll: 10}\n  - {name: c, roll: 20}\n"
    out = apply_edit(text, ("skeleton", 0, "roll"), 15)
    assert out == text.replace("roll: 10", "roll: 15")
    old_mac = "a: 1\rb: 2\rc: {x: 1}\r"
    assert apply_edit(old_mac, ("b",), 5) == "a: 1\rb: 5\rc: {x: 1}\r"
    assert apply_edit(old_mac, ("d",), 7) == old_mac + "d: 7\r"
    assert apply_edit(old_mac, ("b",), DELETE) == "a: 1\rc: {x: 1}\r"


def test_a_block_mapping_can_lose_its_last_key():
    text = "j:\n  dof:\n    y: [-5, 5]\n  roll: 1\n"
    assert apply_edit(text, ("j", "dof"), {}) == "j:\n  dof:\n    {}\n  roll: 1\n"
    assert apply_edit(text, ("j", "dof", "y"), DELETE) == "j:\n  dof:\n    {}\n  roll: 1\n"
    poses = "poses:\n  nod:\n    head: {x: 10}\n  wave:\n    a: {x: 1}\n    b: {y: 2}\n"
    moved = apply_edit(poses, ("poses", "nod"), {"neck": {"x": 5}})
    assert moved == poses.replace("head: {x: 10}", "{neck: {x: 5}}")
    zeroed = apply_edit(poses, ("poses", "wave"), {})
    assert yaml_data(zeroed)["poses"]["wave"] == {}


def yaml_data(text: str):
    import yaml

    return yaml.safe_load(text)


def test_anchors_stay_and_an_edit_through_an_alias_changes_only_that_occurrence():
    text = (
        "sk:\n  - {name: arm, roll: &twist 10, dof: &lim {x: [-30, 30], z: [-20, 20]}}\n"
        "  - {name: hand, roll: *twist, dof: *lim}\n"
    )
    # the anchored value: the anchor stays (its aliases follow, as the file says they share it)
    assert apply_edit(text, ("sk", 0, "roll"), 15) == text.replace("&twist 10", "&twist 15")
    # through an alias: that occurrence is spelled out, the anchored one keeps its value
    out = apply_edit(text, ("sk", 1, "roll"), 15)
    assert out == text.replace("roll: *twist", "roll: 15")
    locked = apply_edit(text, ("sk", 1, "dof", "z"), DELETE)
    assert yaml_data(locked)["sk"] == [
        {"name": "arm", "roll": 10, "dof": {"x": [-30, 30], "z": [-20, 20]}},
        {"name": "hand", "roll": 10, "dof": {"x": [-30, 30]}},
    ]
    assert apply_edit(text, ("sk", 1, "dof"), {"x": [-30, 30], "z": [-20, 20]}) == text  # unchanged
    block = "base: &b\n  x: 1\nother:\n  q: 1\n  k: *b\n"
    assert apply_edit(block, ("other", "n"), 2) == block + "  n: 2\n"
    assert apply_edit(block, ("other", "k", "x"), 5) == block.replace("k: *b", "k: {x: 5}")


def test_a_spec_left_half_written_by_another_editor_refuses_edits_in_the_page(biped_copy, serve):
    poser = serve(biped_copy)
    manip = poser.manip
    manip.select(poser.compiled.rig.joint_index("spine"))
    text = biped_copy.read_text()
    biped_copy.write_text(text.replace("at: [0, 0.1, 0]", "at: [0, 0.1, 0", 1) + "broken: [\n")
    manip.reloaded()
    assert manip.set_roll(12) is False and "not valid YAML" in manip.message
    assert manip.save_pose("x") is False and "not valid YAML" in manip.message


def test_save_pose_keeps_the_sliding_offsets(tmp_path, serve):
    spec = tmp_path / "gripper.yaml"
    spec.write_text(gripper_spec("{ty: [0, 0.04], x: [-30, 30]}"))
    poser = serve(spec)
    finger = poser.compiled.rig.joint_index("finger")
    poser.state.set_slide(finger, 1, 0.03)
    poser.state.set_rotation(finger, 0, 10)
    assert poser.manip.save_pose("grip")
    pose = load_rig(spec).pose("grip")
    assert pose.slide_of(finger)[1] == pytest.approx(0.03) and pose.rotations[finger][0] == 10


def test_a_mirrored_twin_limit_edit_keeps_the_sliding_limits(tmp_path, serve):
    spec = tmp_path / "jaws.yaml"
    spec.write_text(JAW_SPEC)
    poser = serve(spec)
    rig = poser.compiled.rig
    slides_before = {j.name: j.slides for j in rig.joints}
    poser.manip.select(rig.joint_index("jaw_r"))
    assert poser.manip.set_limit(2, (-30.0, 5.0))
    assert poser.manip.save_skeleton()
    after = load_rig(spec)
    assert {j.name: j.slides for j in after.joints} == slides_before
    assert after.joints[after.joint_index("jaw_r")].limits[2] == (-30.0, 5.0)


def test_edit_mode_refuses_to_save_a_pose_and_gives_the_pose_back_by_name(biped_copy, serve):
    poser = serve(biped_copy)
    manip = poser.manip
    poser.apply_pose("wave")
    wave = {j.name: tuple(poser.state.rotations[i]) for i, j in enumerate(poser.compiled.rig.joints)}
    manip.set_mode("edit")
    before = biped_copy.read_bytes()
    assert manip.save_pose("my_wave") is False and "pose mode" in manip.message
    assert biped_copy.read_bytes() == before
    # another editor adds a joint before the others while the page is in edit mode
    text = biped_copy.read_text()
    first = text.index("  - name: spine")
    biped_copy.write_text(text[:first] + "  - {name: extra, parent: hips, at: [0, 0, 0.1]}\n" + text[first:])
    manip.reloaded()
    poser.load(build(biped_copy).require(), "reloaded")
    manip.set_mode("pose")
    rig = poser.compiled.rig
    for i, joint in enumerate(rig.joints):
        if joint.name in wave:
            assert tuple(poser.state.rotations[i]) == wave[joint.name], joint.name


def test_a_ring_drag_keeps_a_multi_turn_joint_on_its_turn():
    from rigc.view.ik import angles_from_rotation

    rig = load_rig_text(
        "rigc: 1\nname: w\nskeleton:\n  - {name: base}\n  - {name: wheel, parent: base, at: [0, 0.5, 0], "
        "dof: {y: [-720, 720]}}\nparts:\n  - {bone: base, sphere: {radius: 0.1}}\n"
        "  - {bone: wheel, box: {size: [0.1, 0.1, 0.1]}}\n"
    )
    wheel = rig.joint_index("wheel")
    target = rotation_xyz(np.array([0.0, 405.0, 0.0]))
    angles = angles_from_rotation(rig, wheel, target, np.array([0.0, 400.0, 0.0]))
    assert angles[1] == pytest.approx(405.0)
    assert angles_from_rotation(rig, wheel, target, np.array([0.0, 50.0, 0.0]))[1] == pytest.approx(45.0)


def load_rig_text(text: str):
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "spec.yaml"
        path.write_text(text)
        return load_rig(path)


def test_span_edits_past_flow_deletions_comments_block_scalars_and_a_bom():
    """Found by a review of the edits above: removing the last two keys of a flow mapping gave
    overlapping spans (unparseable YAML, a Save pose away); a `*` in a comment was taken for an
    alias; a block scalar's end swallowed its line break; a leading BOM shifted every edit."""
    import yaml

    text = "poses:\n  wave: {hand_r: {x: 5, y: 6, z: 20}, arm: {x: 1}}\n"
    assert apply_edit(text, ("poses", "wave", "hand_r"), {"x": 5}) == text.replace(
        "x: 5, y: 6, z: 20", "x: 5"
    )
    assert apply_edit(text, ("poses", "wave", "hand_r"), {"y": 6}) == text.replace(
        "x: 5, y: 6, z: 20", "y: 6"
    )
    assert apply_edit(text, ("poses", "wave", "hand_r"), {}) == text.replace("{x: 5, y: 6, z: 20}", "{}")
    starred = "a: &lim [-30, 60]\nlist:\n  - [0, 1]  # *not* this\n  - *lim\n"
    assert apply_edit(starred, ["list", 1, 0], -10) == starred.replace("- *lim", "- [-10, 60]")
    block = "poses:\n  p:\n    note: |\n      text\n  q: {x: 1}\n"
    for out in (
        apply_edit(block, ["poses", "p", "note"], DELETE),
        apply_edit(block, ["poses", "p"], {"j": {"x": 1}}),
    ):
        assert yaml.safe_load(out)["poses"]["q"] == {"x": 1}, out
    assert apply_edit("\ufeffa: 1\nb: 2\n", ["b"], 3) == "\ufeffa: 1\nb: 3\n"
