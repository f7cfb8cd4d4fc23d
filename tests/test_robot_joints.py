"""The robot-joint keys on small specs: multi-turn limits, sliding axes through posing, OBJ
--pose, the view's sliders and Copy pose as YAML; explicit frames; facing for the views."""

from __future__ import annotations

import numpy as np
import pytest
from support import run_rigc
from test_view import serve  # noqa: F401  (the fixture)

from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.render.camera import view_rotation

SLIDER = """\
rigc: 1
name: slider
up_axis: Z
skeleton:
  - {name: base, tail: [0, 0, 0.5]}
  - name: arm
    parent: base
    at: [0, 0, 0.5]
    tail: [0.5, 0, 0]
    frame: {x: [0, 0, 2], y: [1, 0, 0]}
    dof: {x: [-573, 573], tz: [-0.1, 0.3]}
parts:
  - {bone: base, box: {size: [0.4, 0.5, 0.4]}}
  - {bone: arm, box: {size: [0.1, 0.5, 0.1]}, union: false}
poses:
  turn: {arm: {x: 450, tz: 0.2}}
"""


@pytest.fixture
def slider(tmp_path):
    spec = tmp_path / "slider.yaml"
    spec.write_text(SLIDER)
    return spec, compile_rig(load_rig(spec))


def test_explicit_frame_multi_turn_and_sliding(slider):
    """frame x = model +Z (normalised from [0, 0, 2]), y = +X, so z = x cross y = +Y: the arm
    turns about model Z and slides along model Y; 450 degrees is a quarter turn past one turn."""
    _spec, compiled = slider
    rig, skel = compiled.rig, compiled.skeleton
    arm = rig.joint_index("arm")
    np.testing.assert_allclose(skel.rest_world[arm, :3, :3], [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-15)
    part = rig.parts.index(next(p for p in rig.parts if p.bone == arm))
    own = np.unique(compiled.faces[compiled.part_faces(part)])
    rest = np.asarray(compiled.points, dtype=np.float64)[own]
    posed = compiled.posed_points("turn")[own]
    head = np.array([0.0, 0.0, 0.5])
    quarter = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # 90 degrees about +Z
    want = (rest - head) @ quarter.T + head + [0.0, 0.2, 0.0]
    np.testing.assert_allclose(posed, want, atol=1e-6)


def test_obj_pose_slides(slider, tmp_path):
    spec, compiled = slider
    res = run_rigc("compile", spec, "-o", tmp_path / "turn.obj", "--pose", "turn")
    assert res.returncode == 0, res.stderr
    v = np.array(
        [
            list(map(float, line.split()[1:4]))
            for line in (tmp_path / "turn.obj").read_text().splitlines()
            if line.startswith("v ")
        ]
    )
    np.testing.assert_allclose(np.sort(v, axis=0), np.sort(compiled.posed_points("turn"), axis=0), atol=1e-5)


def test_view_has_a_slider_per_sliding_axis_and_copies_it(slider, serve):  # noqa: F811
    _spec, compiled = slider
    poser = serve(compiled)
    arm = compiled.rig.joint_index("arm")
    sliders = poser.controls.sliders_of(arm)
    assert set(sliders) == {"x", "tz"}
    assert (sliders["x"].min, sliders["x"].max) == (-573.0, 573.0)
    assert (sliders["tz"].min, sliders["tz"].max) == (-0.1, 0.3)
    sliders["tz"].value = 5.0  # past the end: stops at the limit
    assert sliders["tz"].value == 0.3 and poser.state.slides[arm, 2] == 0.3
    sliders["tz"].value = 0.1234567
    sliders["x"].value = 400.0
    assert "arm: {x: 400, tz: 0.1235}" in poser.state.as_yaml()
    world = poser.state.world(compiled.skeleton)
    assert np.isclose(world[arm, 1, 3], 0.1234567)  # slid along model +Y (the frame's z)


def test_facing_turns_the_front_view_to_the_rigs_face():
    """A ROS robot faces +X (Z up): the front view then looks along -X at it."""
    rot = view_rotation("front", "Z", (1.0, 0.0, 0.0))
    np.testing.assert_allclose(rot @ [1.0, 0, 0], [0, 0, 1], atol=1e-15)  # its face towards the viewer
    np.testing.assert_allclose(rot @ [0, 0, 1.0], [0, 1, 0], atol=1e-15)  # still upright
    np.testing.assert_allclose(
        view_rotation("front", "Z", (0.0, -1.0, 0.0)), view_rotation("front", "Z"), atol=1e-15
    )


def test_union_false_parts_stay_rigid_in_a_smooth_rig(tmp_path):
    """A smooth rig blends its seams; a `union: false` part near one is still bound to its bone
    alone (weight 1), as a robot link is."""
    spec = tmp_path / "smooth.yaml"
    spec.write_text(
        SLIDER.replace("name: slider\n", "name: slider\nskinning: smooth\n").replace(
            "union: false}",
            "union: false}\n  - {bone: arm, sphere: {radius: 0.12}, union: false}\n"
            "  - {bone: arm, cylinder: {radius: 0.08, length: 0.6}, at: [0, 0.2, 0]}",
        )
    )
    compiled = compile_rig(load_rig(spec))
    assert compiled.blended_vertices > 0  # the unioned cylinder's seam with the base blends
    arm = compiled.rig.joint_index("arm")
    for k, part in enumerate(compiled.rig.parts):
        if not part.union:
            own = np.unique(compiled.faces[compiled.part_faces(k)])
            assert (compiled.influences.weights[own, 0] == 1.0).all()
            assert (compiled.influences.joints[own, 0] == arm).all()
