"""Bone frames, offsets and posing (rigc.geometry.skeleton) on hand-computed cases.

Every expected number below was derived by hand from the contract (spec-v1, "Bone frames") and
the paper's posing rule T_i = SC_i * OC_i^-1; none is produced by the code under test.
Conventions: column vectors, 4x4 matrices; a frame's columns are the bone's local X, Y, Z axes
in model space.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.testing import assert_allclose

from rigc.frontend import load_rig
from rigc.geometry.skeleton import (
    compute_skeleton,
    pose_skinning,
    posed_local,
    posed_world,
    skinning_transforms,
)
from rigc.geometry.skinning import apply_skinning
from rigc.geometry.transforms import rotation_xyz
from rigc.model import Rig

ATOL = 1e-12
H = math.sqrt(0.5)  # cos 45 = sin 45
S3 = math.sqrt(3.0) / 2.0  # cos 30 = sin 60

# Single-axis quarter turns, written out by hand (column vectors).
RX90 = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])  # +Y -> +Z, +Z -> -Y
RY90 = np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # +Z -> +X, +X -> -Z
RZ90 = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])  # +X -> +Y, +Y -> -X
RZM90 = RZ90.T  # Rz(-90): +Y -> +X, +X -> -Y
I3 = np.eye(3)


def make_rig(tmp_path: Path, skeleton: list[dict], poses: dict | None = None, **top) -> Rig:
    """Write a minimal spec (one sphere per joint) into tmp_path and load it."""
    spec = {"rigc": 1, "name": "t", **top, "skeleton": skeleton}
    spec["parts"] = [{"bone": j["name"], "sphere": {"radius": 0.05}} for j in skeleton]
    if poses:
        spec["poses"] = poses
    path = tmp_path / "rig.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return load_rig(path)


def rigid(rot: np.ndarray, trans=(0.0, 0.0, 0.0)) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rot
    m[:3, 3] = trans
    return m


def idx(rig: Rig, name: str) -> int:
    return rig.joint_index(name)


def pose_of(rig: Rig, per_joint: dict[str, tuple[float, float, float]]) -> np.ndarray:
    rot = np.zeros((len(rig.joints), 3))
    for name, value in per_joint.items():
        rot[idx(rig, name)] = value
    return rot


def skin(skel, rot, translate, bound: list[tuple[int, tuple[float, float, float]]]) -> np.ndarray:
    transforms = skinning_transforms(skel, rot, np.asarray(translate, dtype=float))
    joints = np.array([j for j, _ in bound], dtype=np.int64)
    points = np.array([p for _, p in bound], dtype=float)
    return apply_skinning(transforms, joints, points)


def assert_proper_rotation(r: np.ndarray) -> None:
    assert_allclose(r.T @ r, I3, atol=1e-12)
    assert_allclose(np.linalg.det(r), 1.0, atol=1e-12)


# ---------------------------------------------------------------------------------------------
# 1. Two-bone chain bent 90 degrees
# ---------------------------------------------------------------------------------------------


@pytest.fixture
def bent(tmp_path):
    # root head (0,2,0), tail = its only child's head (0,3,0): +Y, length 1.
    # child head (0,3,0), tail (1,3,0): +X, length 1. The child is listed first on purpose
    # ("parent may name a joint listed later").
    return make_rig(
        tmp_path,
        [
            {"name": "child", "parent": "root", "at": [0, 1, 0], "tail": [1, 0, 0]},
            {"name": "root", "at": [0, 2, 0]},
        ],
        poses={"bend": {"root": {"x": 90}}},
    )


def test_bent_chain_geometry(bent):
    skel = compute_skeleton(bent)
    r, c = idx(bent, "root"), idx(bent, "child")
    assert (r, c) == (0, 1)  # stored parents-first
    assert list(skel.parents) == [-1, 0]
    assert list(skel.depth) == [0, 1]
    assert_allclose(skel.heads[[r, c]], [[0, 2, 0], [0, 3, 0]], atol=ATOL)
    assert_allclose(skel.tails[[r, c]], [[0, 3, 0], [1, 3, 0]], atol=ATOL)
    assert_allclose(skel.lengths, [1.0, 1.0], atol=ATOL)

    # Root: +Y already, identity frame.
    assert_allclose(skel.rest_world[r], rigid(I3, (0, 2, 0)), atol=ATOL)
    # Child: shortest arc +Y -> +X is -90 about Z: local X = -Y, local Y = +X, local Z = +Z.
    frame = skel.rest_world[c, :3, :3]
    assert_allclose(frame[:, 0], [0, -1, 0], atol=ATOL)
    assert_allclose(frame[:, 1], [1, 0, 0], atol=ATOL)
    assert_allclose(frame[:, 2], [0, 0, 1], atol=ATOL)
    assert_allclose(
        skel.rest_world[c],
        [[0, 1, 0, 0], [-1, 0, 0, 3], [0, 0, 1, 0], [0, 0, 0, 1]],
        atol=ATOL,
    )
    # O_root = W_root; O_child = W_root^-1 W_child = translate(0,1,0) * Rz(-90).
    assert_allclose(skel.offsets[r], rigid(I3, (0, 2, 0)), atol=ATOL)
    assert_allclose(
        skel.offsets[c],
        [[0, 1, 0, 0], [-1, 0, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]],
        atol=ATOL,
    )


def test_bent_chain_pose_root_about_local_x(bent):
    skel = compute_skeleton(bent)
    r, c = idx(bent, "root"), idx(bent, "child")
    rot = pose_of(bent, {"root": (90, 0, 0)})
    world = posed_world(skel, rot, np.zeros(3))
    # SC_root = translate(0,2,0) * Rx(90).
    assert_allclose(world[r], rigid(RX90, (0, 2, 0)), atol=ATOL)
    # SC_child = SC_root * O_child = Rx(90) Rz(-90), head Rx(90)(0,1,0) + (0,2,0) = (0,2,1):
    # local X (0,0,-1), local Y (1,0,0) (unchanged: the turn is about X), local Z (0,-1,0).
    assert_allclose(
        world[c],
        [[0, 1, 0, 0], [0, 0, -1, 2], [-1, 0, 0, 1], [0, 0, 0, 1]],
        atol=ATOL,
    )
    # A point bound to the child turns 90 degrees about the X line through (0,2,0):
    # (x, y, z) -> (x, 2 - (z), (y - 2)).
    moved = skin(skel, rot, (0, 0, 0), [(c, (1, 3, 0)), (c, (0.5, 3, 0.2)), (c, (0, 3, 0))])
    assert_allclose(moved, [[1, 2, 1], [0.5, 1.8, 1], [0, 2, 1]], atol=ATOL)
    # The named pose gives the same matrices.
    assert_allclose(
        pose_skinning(skel, bent.pose("bend")),
        skinning_transforms(skel, rot, np.zeros(3)),
        atol=ATOL,
    )


# ---------------------------------------------------------------------------------------------
# 2. Z-up lone root
# ---------------------------------------------------------------------------------------------


def test_z_up_lone_root(tmp_path):
    rig = make_rig(tmp_path, [{"name": "root", "at": [1, 2, 3]}], up_axis="Z")
    skel = compute_skeleton(rig)
    assert_allclose(skel.tails[0], [1, 2, 4], atol=ATOL)
    assert_allclose(skel.lengths[0], 1.0, atol=ATOL)
    # Shortest arc +Y -> +Z: +90 about X.
    assert_allclose(
        skel.rest_world[0],
        [[1, 0, 0, 1], [0, 0, -1, 2], [0, 1, 0, 3], [0, 0, 0, 1]],
        atol=ATOL,
    )


# ---------------------------------------------------------------------------------------------
# 3. Roll
# ---------------------------------------------------------------------------------------------


def test_roll_on_y_bone(tmp_path):
    rig = make_rig(tmp_path, [{"name": "root", "tail": [0, 2, 0], "roll": 90}])
    skel = compute_skeleton(rig)
    frame = skel.rest_world[0, :3, :3]
    # Roll +90 about the bone's own +Y (right-handed): X -> -Z, Z -> +X, Y unchanged.
    assert_allclose(frame[:, 0], [0, 0, -1], atol=ATOL)
    assert_allclose(frame[:, 1], [0, 1, 0], atol=ATOL)
    assert_allclose(frame[:, 2], [1, 0, 0], atol=ATOL)
    assert_allclose(skel.lengths[0], 2.0, atol=ATOL)


def test_roll_30_on_y_bone(tmp_path):
    rig = make_rig(tmp_path, [{"name": "root", "tail": [0, 1, 0], "roll": 30}])
    frame = compute_skeleton(rig).rest_world[0, :3, :3]
    assert_allclose(frame[:, 0], [S3, 0, -0.5], atol=ATOL)
    assert_allclose(frame[:, 2], [0.5, 0, S3], atol=ATOL)


def test_child_of_rolled_parent_inherits_roll(tmp_path):
    """Convention: the parent's frame that the child's shortest arc turns INCLUDES the parent's
    roll (the child is not rebuilt from its own direction, unlike Blender)."""
    rig = make_rig(
        tmp_path,
        [
            {"name": "root", "tail": [0, 1, 0], "roll": 90},
            {"name": "a", "parent": "root", "at": [0, 1, 0], "tail": [1, 0, 0]},
            {"name": "b", "parent": "root", "at": [0, 1, 0], "tail": [1, 0, 0], "roll": -90},
        ],
    )
    skel = compute_skeleton(rig)
    a, b = idx(rig, "a"), idx(rig, "b")
    # a: Rz(-90) @ Ry(90). The arc's axis is -Z, so the parent's local X (0,0,-1) is kept and
    # its local Z (1,0,0) turns to (0,-1,0).
    fa = skel.rest_world[a, :3, :3]
    assert_allclose(fa, [[0, 1, 0], [0, 0, -1], [-1, 0, 0]], atol=ATOL)
    assert_allclose(fa[:, 0], [0, 0, -1], atol=ATOL)
    assert_allclose(fa[:, 1], [1, 0, 0], atol=ATOL)
    assert_allclose(fa[:, 2], [0, -1, 0], atol=ATOL)
    # b: its own roll -90 (about its own +Y, after the inherited frame) undoes the parent's:
    # Rz(-90) @ Ry(90) @ Ry(-90) = Rz(-90).
    assert_allclose(skel.rest_world[b, :3, :3], RZM90, atol=ATOL)
    # The child's offset rotation is W_root^-1 W_a = Ry(90)^T Rz(-90) Ry(90): in the parent's
    # local axes the child's +Y is Ry(90)^T (1,0,0) = (0,0,1), a +90 turn about local X.
    assert_allclose(skel.offsets[a], rigid(RX90, (0, 1, 0)), atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 4. Exactly opposite directions
# ---------------------------------------------------------------------------------------------


def test_child_pointing_back_along_parent(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "root", "at": [0, 0, 0]},
            {"name": "back", "parent": "root", "at": [0, 1, 0], "tail": [0, -0.5, 0]},
        ],
    )
    skel = compute_skeleton(rig)
    assert_allclose(skel.tails[1], [0, 0.5, 0], atol=ATOL)
    assert_allclose(skel.lengths[1], 0.5, atol=ATOL)
    # Half turn about the parent's local X (= model X here): diag(1, -1, -1).
    assert_allclose(skel.rest_world[1, :3, :3], np.diag([1.0, -1.0, -1.0]), atol=ATOL)


def test_child_pointing_back_along_rolled_parent(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "root", "tail": [0, 1, 0], "roll": 90},
            {"name": "back", "parent": "root", "at": [0, 1, 0], "tail": [0, -0.5, 0]},
        ],
    )
    skel = compute_skeleton(rig)
    # Parent's local X is (0,0,-1); half turn about it = diag(-1,-1,1); times Ry(90).
    frame = skel.rest_world[1, :3, :3]
    assert_allclose(frame, [[0, 0, -1], [0, -1, 0], [-1, 0, 0]], atol=ATOL)
    assert_allclose(frame[:, 0], [0, 0, -1], atol=ATOL)  # the half-turn axis is kept
    assert_allclose(frame[:, 1], [0, -1, 0], atol=ATOL)


def test_child_pointing_back_along_x_parent(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "root", "tail": [1, 0, 0]},  # frame Rz(-90), local X = (0,-1,0)
            {"name": "back", "parent": "root", "at": [1, 0, 0], "tail": [-2, 0, 0]},
        ],
    )
    skel = compute_skeleton(rig)
    assert_allclose(skel.rest_world[0, :3, :3], RZM90, atol=ATOL)
    assert_allclose(skel.tails[1], [-1, 0, 0], atol=ATOL)
    assert_allclose(skel.lengths[1], 2.0, atol=ATOL)
    # Half turn about (0,-1,0) = diag(-1,1,-1), times Rz(-90).
    assert_allclose(
        skel.rest_world[1], [[0, -1, 0, 1], [-1, 0, 0, 0], [0, 0, -1, 0], [0, 0, 0, 1]], atol=ATOL
    )
    # O = W_root^-1 W_back: translate (0,1,0) in the parent's frame, half turn about local X.
    assert_allclose(skel.offsets[1], rigid(np.diag([1.0, -1.0, -1.0]), (0, 1, 0)), atol=ATOL)


def test_root_pointing_minus_y(tmp_path):
    rig = make_rig(tmp_path, [{"name": "root", "at": [0, 3, 0], "tail": [0, -1, 0]}])
    skel = compute_skeleton(rig)
    # Half turn about model X.
    assert_allclose(skel.rest_world[0], rigid(np.diag([1.0, -1.0, -1.0]), (0, 3, 0)), atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 5. Derived tails: leaves and several children
# ---------------------------------------------------------------------------------------------


def test_leaf_continues_parent_with_half_length(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "a", "at": [1, 0, 0], "tail": [0, 0, 2]},
            {"name": "leaf", "parent": "a", "at": [0, 1, 0]},
        ],
    )
    skel = compute_skeleton(rig)
    assert_allclose(skel.heads[1], [1, 1, 0], atol=ATOL)
    assert_allclose(skel.tails[1], [1, 1, 1], atol=ATOL)
    assert_allclose(skel.lengths, [2.0, 1.0], atol=ATOL)
    # Parent points +Z: frame Rx(90); the leaf has the same direction, so the same frame.
    assert_allclose(skel.rest_world[0, :3, :3], RX90, atol=ATOL)
    assert_allclose(skel.rest_world[1, :3, :3], RX90, atol=ATOL)
    assert_allclose(skel.offsets[1], rigid(I3, (0, 0, -1)), atol=ATOL)  # RX90^T (0,1,0)


def test_leaf_after_derived_parent_tail(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "a"},
            {"name": "b", "parent": "a", "at": [0, 1, 0]},
            {"name": "c", "parent": "b", "at": [3, 4, 0]},
        ],
    )
    skel = compute_skeleton(rig)
    # a -> b's head (0,1,0); b -> c's head (3,5,0) (length 5, direction (0.6,0.8,0));
    # c continues with half of 5: tail (3,5,0) + (1.5,2,0).
    assert_allclose(skel.tails, [[0, 1, 0], [3, 5, 0], [4.5, 7, 0]], atol=ATOL)
    assert_allclose(skel.lengths, [1.0, 5.0, 2.5], atol=ATOL)
    # Shortest arc +Y -> (0.6,0.8,0): about -Z by theta with cos 0.8, sin 0.6.
    expected = np.array([[0.8, 0.6, 0], [-0.6, 0.8, 0], [0, 0, 1]])
    assert_allclose(skel.rest_world[1, :3, :3], expected, atol=ATOL)
    assert_allclose(skel.rest_world[2, :3, :3], expected, atol=ATOL)


def test_several_children_mean_of_heads(tmp_path):
    rig = make_rig(
        tmp_path,
        [
            {"name": "hub", "at": [0, 1, 0]},
            {"name": "l", "parent": "hub", "at": [-1, 1, 0]},
            {"name": "r", "parent": "hub", "at": [1, 1, 0]},
            {"name": "f", "parent": "hub", "at": [0, 1, 3]},
        ],
    )
    skel = compute_skeleton(rig)
    # Mean of (-1,2,0), (1,2,0), (0,2,3) = (0,2,1): direction (0,1,1)/sqrt2, length sqrt2.
    assert_allclose(skel.tails[0], [0, 2, 1], atol=ATOL)
    assert_allclose(skel.lengths[0], math.sqrt(2.0), atol=ATOL)
    # Shortest arc +Y -> (0,1,1)/sqrt2 is +45 about X.
    assert_allclose(skel.rest_world[0, :3, :3], [[1, 0, 0], [0, H, -H], [0, H, H]], atol=ATOL)
    # The children are leaves: each continues the hub's direction with half its length.
    half = np.array([0, 0.5, 0.5])
    for name, head in (("l", (-1, 2, 0)), ("r", (1, 2, 0)), ("f", (0, 2, 3))):
        i = idx(rig, name)
        assert_allclose(skel.heads[i], head, atol=ATOL)
        assert_allclose(skel.tails[i], np.array(head) + half, atol=ATOL)
        assert_allclose(skel.lengths[i], H, atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 6. Lone root, Y-up
# ---------------------------------------------------------------------------------------------


def test_lone_root_y_up(tmp_path):
    rig = make_rig(tmp_path, [{"name": "root", "at": [2, 3, 4]}])
    skel = compute_skeleton(rig)
    assert_allclose(skel.heads[0], [2, 3, 4], atol=ATOL)
    assert_allclose(skel.tails[0], [2, 4, 4], atol=ATOL)
    assert_allclose(skel.lengths[0], 1.0, atol=ATOL)
    assert_allclose(skel.rest_world[0], rigid(I3, (2, 3, 4)), atol=ATOL)
    assert_allclose(skel.offsets[0], rigid(I3, (2, 3, 4)), atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 7. rotation_xyz = Rz(z) @ Ry(y) @ Rx(x)
# ---------------------------------------------------------------------------------------------


def _rx(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize(
    ("angles", "expected"),
    [
        ((0, 0, 0), I3),
        ((90, 0, 0), RX90),
        ((0, 90, 0), RY90),
        ((0, 0, 90), RZ90),
        ((0, 0, -90), RZM90),
        ((30, 0, 0), [[1, 0, 0], [0, S3, -0.5], [0, 0.5, S3]]),
        ((180, 0, 0), np.diag([1.0, -1.0, -1.0])),
        # Ry(90) Rx(90): X -> -Z, Y -> +X, Z -> -Y.
        ((90, 90, 0), [[0, 1, 0], [0, 0, -1], [-1, 0, 0]]),
        # Rz(90) Rx(90): X -> Y, Y -> Z, Z -> X (Rx(90) Rz(90) would send X -> Z instead).
        ((90, 0, 90), [[0, 0, 1], [1, 0, 0], [0, 1, 0]]),
    ],
)
def test_rotation_xyz_hand_written(angles, expected):
    assert_allclose(rotation_xyz(np.array(angles, dtype=float)), expected, atol=ATOL)


def test_rotation_xyz_single_axis_images():
    assert_allclose(rotation_xyz(np.array([90.0, 0, 0])) @ [0, 1, 0], [0, 0, 1], atol=ATOL)
    assert_allclose(rotation_xyz(np.array([0, 90.0, 0])) @ [0, 0, 1], [1, 0, 0], atol=ATOL)
    assert_allclose(rotation_xyz(np.array([0, 0, 90.0])) @ [1, 0, 0], [0, 1, 0], atol=ATOL)


def test_rotation_xyz_composition_order_batched():
    triples = np.array([[30, 45, 60], [-20, 170, 5], [90, -45, 135], [12.5, -80, -179]])
    out = rotation_xyz(triples)
    assert out.shape == (4, 3, 3)
    for (x, y, z), r in zip(triples, out, strict=True):
        assert_allclose(r, _rz(z) @ _ry(y) @ _rx(x), atol=ATOL)
    # Nested batch shapes work as well.
    assert_allclose(rotation_xyz(triples.reshape(2, 2, 3)).reshape(4, 3, 3), out, atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 8. Posing: T_i = SC_i * OC_i^-1
# ---------------------------------------------------------------------------------------------


@pytest.fixture
def hook(tmp_path):
    # a: origin -> (0,1,0), identity frame.  b: (0,1,0) -> (1,1,0), frame Rz(-90).
    # c: (1,1,0) -> (2,1,0), frame Rz(-90) (same direction as b).
    return make_rig(
        tmp_path,
        [
            {"name": "a"},
            {"name": "b", "parent": "a", "at": [0, 1, 0]},
            {"name": "c", "parent": "b", "at": [1, 0, 0], "tail": [1, 0, 0]},
        ],
        poses={"p": {"a": {"z": 90}, "b": [90, 0, 0], "c": {"y": 90}}},
    )


def test_rest_pose_is_identity(hook, bent):
    for rig in (hook, bent):
        skel = compute_skeleton(rig)
        n = len(rig.joints)
        t = skinning_transforms(skel, np.zeros((n, 3)), np.zeros(3))
        assert_allclose(t, np.broadcast_to(np.eye(4), (n, 4, 4)), atol=ATOL)
        assert_allclose(posed_world(skel, np.zeros((n, 3)), np.zeros(3)), skel.rest_world, atol=ATOL)
        assert_allclose(pose_skinning(skel, rig.pose("rest")), t, atol=ATOL)


def test_hook_rest_frames(hook):
    skel = compute_skeleton(hook)
    assert_allclose(skel.rest_world[0], np.eye(4), atol=ATOL)
    assert_allclose(skel.rest_world[1], rigid(RZM90, (0, 1, 0)), atol=ATOL)
    assert_allclose(skel.rest_world[2], rigid(RZM90, (1, 1, 0)), atol=ATOL)
    assert_allclose(skel.offsets[1], rigid(RZM90, (0, 1, 0)), atol=ATOL)
    # O_c = W_b^-1 W_c = translate(Rz(90)(1,0,0)) = translate(0,1,0): c continues b along +Y.
    assert_allclose(skel.offsets[2], rigid(I3, (0, 1, 0)), atol=ATOL)


def test_root_translate_moves_every_point_in_model_axes(tmp_path):
    # Root points +X (frame Rz(-90), local X = -Y): a translate applied in LOCAL axes would
    # move points along -Y; the contract says model axes.
    rig = make_rig(
        tmp_path,
        [
            {"name": "root", "at": [0, 1, 0], "tail": [1, 0, 0]},
            {"name": "kid", "parent": "root", "at": [1, 0, 0], "tail": [0, 0, 1]},
        ],
        poses={"shift": {"root": {"translate": [1, 2, 3]}}},
    )
    skel = compute_skeleton(rig)
    t = pose_skinning(skel, rig.pose("shift"))
    assert_allclose(t, np.broadcast_to(rigid(I3, (1, 2, 3)), (2, 4, 4)), atol=ATOL)
    moved = skin(skel, np.zeros((2, 3)), (1, 2, 3), [(0, (0.5, 1, 0)), (1, (1, 1, 0.5)), (0, (9, 9, 9))])
    assert_allclose(moved, [[1.5, 3, 3], [2, 3, 3.5], [10, 11, 12]], atol=ATOL)
    # posed local of the root = Tr(t) * O_0 * S_0.
    local = posed_local(skel, np.zeros((2, 3)), np.array([1.0, 2, 3]))
    assert_allclose(local[0], rigid(RZM90, (1, 3, 3)), atol=ATOL)
    assert_allclose(local[1], skel.offsets[1], atol=ATOL)


def test_root_translate_with_root_rotation(tmp_path):
    # Tr(t) is on the LEFT: the root turns about its own head, then everything shifts by t.
    rig = make_rig(tmp_path, [{"name": "root", "at": [0, 1, 0], "tail": [1, 0, 0]}])
    skel = compute_skeleton(rig)
    # Root local Y = +X; y: 90 turns about it (world X through (0,1,0)): (x,y,z) ->
    # (x, 1 - z, y - 1); then + (0, 0, 5).
    moved = skin(skel, np.array([[0.0, 90, 0]]), (0, 0, 5), [(0, (1, 1, 0)), (0, (0.5, 2, 0))])
    assert_allclose(moved, [[1, 1, 5], [0.5, 1, 6]], atol=ATOL)


def test_three_joint_chain_forward_kinematics(hook):
    skel = compute_skeleton(hook)
    rot = pose_of(hook, {"a": (0, 0, 90), "b": (90, 0, 0), "c": (0, 90, 0)})
    assert_allclose(rot, np.array(hook.pose("p").rotations), atol=ATOL)

    # posed local of b = O_b * Rx(90) = [Rz(-90) Rx(90) | (0,1,0)].
    local = posed_local(skel, rot, np.zeros(3))
    assert_allclose(local[1], rigid([[0, 0, -1], [-1, 0, 0], [0, 1, 0]], (0, 1, 0)), atol=ATOL)

    # By hand: T_c = S_a (W_b S_b W_b^-1)(W_c S_c W_c^-1) since W_a = I, i.e.
    #   c's y 90: about world +X through (1,1,0): (x,y,z) -> (x, 1 - z, y - 1)
    #   b's x 90: about b's local X = world -Y through (0,1,0): (x,y,z) -> (-z, y, x)
    #   a's z 90: about world Z through the origin: (x,y,z) -> (-y, x, z)
    bound = [
        (0, (0, 0.5, 0.1)),  # on a: -> (-0.5, 0, 0.1)
        (1, (0.5, 1, 0)),  # on b: -> (0, 1, 0.5) -> (-1, 0, 0.5)
        (2, (1.5, 1, 0.5)),  # on c: -> (1.5, 0.5, 0) -> (0, 0.5, 1.5) -> (-0.5, 0, 1.5)
        (2, (2, 1, 0)),  # c's tail: fixed by c -> (0, 1, 2) -> (-1, 0, 2)
        (2, (1, 1, 0)),  # c's head: -> (0, 1, 1) -> (-1, 0, 1)
    ]
    moved = skin(skel, rot, (0, 0, 0), bound)
    expected = [[-0.5, 0, 0.1], [-1, 0, 0.5], [-0.5, 0, 1.5], [-1, 0, 2], [-1, 0, 1]]
    assert_allclose(moved, expected, atol=ATOL)

    # Posed heads (translations of SC_i).
    world = posed_world(skel, rot, np.zeros(3))
    assert_allclose(world[:, :3, 3], [[0, 0, 0], [-1, 0, 0], [-1, 0, 1]], atol=ATOL)
    # SC_a = Rz(90); b's posed +Y axis (was +X): -X -> after b's turn, a's turn: see above,
    # b's tail (1,1,0) -> (0,1,1) -> (-1,0,1) so b's +Y is (0,0,1) in the end.
    assert_allclose(world[0], rigid(RZ90), atol=ATOL)
    assert_allclose(world[1, :3, 1], [0, 0, 1], atol=ATOL)

    # The named pose gives the same skinning matrices.
    assert_allclose(
        pose_skinning(skel, hook.pose("p")),
        skinning_transforms(skel, rot, np.zeros(3)),
        atol=ATOL,
    )


def test_apply_skinning_keeps_vertex_order():
    # Two joints, vertices interleaved: each moves by its own joint's matrix.
    transforms = np.stack([rigid(I3, (1, 0, 0)), rigid(RZ90, (0, 0, 2))])
    joints = np.array([1, 0, 1, 0], dtype=np.int64)
    points = np.array([[1.0, 0, 0], [0, 0, 0], [0, 1, 0], [5, 5, 5]])
    moved = apply_skinning(transforms, joints, points)
    assert_allclose(moved, [[0, 1, 2], [1, 0, 0], [-1, 0, 2], [6, 5, 5]], atol=ATOL)


# ---------------------------------------------------------------------------------------------
# 9. Many directions: proper rotations, offsets, shortest arcs
# ---------------------------------------------------------------------------------------------


def test_random_rig_frames_and_offsets(tmp_path):
    rng = np.random.default_rng(1234)
    joints: list[dict] = [{"name": "j0", "at": [0.1, 0.2, 0.3], "tail": [0.3, -0.7, 0.2], "roll": 17}]
    specials = {
        3: [0, -1, 0],  # exactly -Y
        5: [0, 0, 1],
        8: [1, 0, 0],
    }
    for k in range(1, 24):
        parent = int(rng.integers(0, k))
        tail = specials.get(k, [float(v) for v in np.round(rng.normal(size=3), 3)])
        joint = {
            "name": f"j{k}",
            "parent": f"j{parent}",
            "at": [float(v) for v in np.round(rng.normal(size=3), 3)],
            "tail": [float(v) for v in tail],
            "roll": float(np.round(rng.uniform(-180, 180), 2)),
        }
        joints.append(joint)
    # A child exactly opposite to its parent, and a leaf with a derived tail.
    joints.append({"name": "back", "parent": "j7", "at": [0, 0, 0], "tail": [0, 0, 0]})
    joints[-1]["tail"] = [-2 * float(v) for v in joints[7]["tail"]]
    joints.append({"name": "leaf", "parent": "j11", "at": [0.2, 0.1, 0.0]})
    rig = make_rig(tmp_path, joints)
    skel = compute_skeleton(rig)
    rolls = {j.name: j.roll for j in rig.joints}

    n = len(rig.joints)
    for i in range(n):
        w = skel.rest_world[i]
        r = w[:3, :3]
        assert_proper_rotation(r)
        assert_allclose(w[3], [0, 0, 0, 1], atol=ATOL)
        assert_allclose(w[:3, 3], skel.heads[i], atol=ATOL)
        d = (skel.tails[i] - skel.heads[i]) / skel.lengths[i]
        assert_allclose(r[:, 1], d, atol=1e-12)  # local +Y points head -> tail
        p = skel.parents[i]
        if p < 0:
            assert_allclose(skel.offsets[i], w, atol=ATOL)
            continue
        assert_allclose(skel.offsets[i], np.linalg.inv(skel.rest_world[p]) @ w, atol=1e-12)
        # Strip the roll: arc = R_i Ry(roll)^T R_p^T must be the shortest arc d_p -> d_i:
        # its angle is the angle between the directions, its axis is along d_p x d_i.
        rp = skel.rest_world[p, :3, :3]
        arc = r @ _ry(rolls[rig.joints[i].name]).T @ rp.T
        dp = rp[:, 1]
        assert_allclose(arc @ dp, d, atol=1e-12)
        cos_angle = float(np.clip(dp @ d, -1, 1))
        assert_allclose((np.trace(arc) - 1) / 2, cos_angle, atol=1e-12)
        if cos_angle < -1 + 1e-9:  # opposite: half turn about the parent's local X
            assert_allclose(arc @ rp[:, 0], rp[:, 0], atol=1e-12)
        elif cos_angle < 1 - 1e-9:
            axis = np.cross(dp, d)
            assert_allclose(arc @ axis, axis, atol=1e-12)

    back = idx(rig, "back")
    assert_allclose(skel.rest_world[back, :3, 1], -skel.rest_world[idx(rig, "j7"), :3, 1], atol=ATOL)
    leaf, j11 = idx(rig, "leaf"), idx(rig, "j11")
    assert_allclose(skel.lengths[leaf], skel.lengths[j11] / 2, atol=ATOL)
    # A random pose: every T_i is a proper rigid motion and T_i = SC_i W_i^-1.
    rot = np.round(rng.uniform(-180, 180, size=(n, 3)), 1)
    t = skinning_transforms(skel, rot, np.array([0.5, -1.0, 2.0]))
    sc = posed_world(skel, rot, np.array([0.5, -1.0, 2.0]))
    for i in range(n):
        assert_proper_rotation(t[i, :3, :3])
        assert_allclose(t[i], sc[i] @ np.linalg.inv(skel.rest_world[i]), atol=1e-12)


# 9. The level-batched frames are the contract's rule, joint by joint, to the bit
# ---------------------------------------------------------------------------------------------


def _frames_joint_by_joint(rig: Rig) -> np.ndarray:
    """The frames as spec-v1 words them, one joint at a time (no batching at all; the products
    are rigc's own `matmul`, which gives the same bits on every CPU)."""
    from rigc.geometry.transforms import matmul, shortest_arc

    skel = compute_skeleton(rig)  # for the heads and tails only
    frames = np.zeros((len(rig.joints), 3, 3))
    for i, joint in enumerate(rig.joints):
        d = skel.tails[i] - skel.heads[i]
        d = d / max(np.linalg.norm(d), 1e-12)
        if joint.frame is not None:
            x, y = np.array(joint.frame[0], float), np.array(joint.frame[1], float)
            frames[i] = np.column_stack([x, y, np.cross(x, y)])
            continue
        roll = rotation_xyz(np.array([[0.0, joint.roll, 0.0]]))[0]
        if joint.parent < 0:
            arc = shortest_arc(np.array([0.0, 1.0, 0.0]), d, np.array([1.0, 0.0, 0.0]))
            frames[i] = matmul(arc, roll)
        else:
            p = joint.parent
            pd = skel.tails[p] - skel.heads[p]
            pd = pd / max(np.linalg.norm(pd), 1e-12)
            if rig.joints[p].frame is not None:  # the arc from an explicit frame's own +Y
                pd = frames[p][:, 1]
            frames[i] = matmul(matmul(shortest_arc(pd, d, frames[p][:, 0]), frames[p]), roll)
    return frames


def test_frames_match_the_rule_joint_by_joint_bit_for_bit(tmp_path):
    """A tree with long chains, branches, rolls, children pointing exactly back along their
    parent (half turns about the parent's X, at several depths), an explicit frame and children
    under it: compute_skeleton's batched arcs give the very bits of the per-joint rule."""
    rng = np.random.default_rng(7)
    joints = [{"name": "j0", "at": [0.0, 0.0, 0.0], "tail": [0.0, -1.0, 0.0]}]  # root along -Y
    for k in range(1, 60):
        parent = int(rng.integers(max(0, k - 4), k))
        joint = {"name": f"j{k}", "parent": f"j{parent}", "at": rng.normal(size=3).round(3).tolist()}
        # every 7th exactly back along its parent (negated exactly, so the unit directions are too)
        back = [-v for v in joints[parent]["tail"]] if k % 7 == 3 else None
        joint["tail"] = back or rng.normal(size=3).round(3).tolist()
        if k % 4 == 2:
            joint["roll"] = float(rng.integers(-180, 180))
        if k == 20:
            joint["frame"] = {"x": [0.0, 0.0, 1.0], "y": [1.0, 0.0, 0.0]}
            joint.pop("roll", None)
        joints.append(joint)
    rig = make_rig(tmp_path, joints)
    skel = compute_skeleton(rig)
    expected = _frames_joint_by_joint(rig)
    backs = [
        i
        for i, j in enumerate(rig.joints)
        if j.parent >= 0 and np.allclose(skel.rest_world[i, :3, 1], -skel.rest_world[j.parent, :3, 1])
    ]
    assert len(backs) >= 5  # the half-turn branch really runs, at several depths
    assert len(set(skel.depth[backs].tolist())) >= 3
    assert np.array_equal(skel.rest_world[:, :3, :3], expected)
    # every derived frame's +Y points from head to tail, those under the explicit one included
    derived = [i for i, j in enumerate(rig.joints) if j.frame is None]
    assert any(rig.joints[i].parent == 20 for i in derived)
    directions = (skel.tails - skel.heads) / skel.lengths[:, None]
    assert np.allclose(skel.rest_world[derived, :3, 1], directions[derived], atol=1e-12)
