"""The renderer (rigc.render), `rigc render` and `rigc check` with the golden images.

Goldens live in tests/golden/<example>/<pose>-front.png (256 px, part colours). After an
intended change to an example, refresh them with
    .venv/bin/rigc check examples/X.yaml --golden tests/golden/X --update
and look at them (see tests/golden/README.md).
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np
import pytest

from rigc import __version__
from rigc.cli import main
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.skinning import Influences
from rigc.render import raster
from rigc.render.camera import VIEWS, frame_camera, view_rotation
from rigc.render.images import read_png
from rigc.render.raster import rasterize, render_mesh
from rigc.render.scene import RigScene, bone_palette

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
GOLDEN = ROOT / "tests" / "golden"
BIPED = ROOT / "examples" / "biped.yaml"


@functools.cache
def compiled(spec: Path):
    return compile_rig(load_rig(spec))


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def rebound_to_parent(c, joint_name: str):
    """A copy of a compiled rig whose `joint_name` vertices follow that joint's parent."""
    j = c.rig.joint_index(joint_name)
    parent = c.rig.joints[j].parent
    jv = np.array(c.joint_of_vertex, copy=True)
    assert (jv == j).any()
    jv[jv == j] = parent
    return dataclasses.replace(c, joint_of_vertex=jv, influences=Influences.rigid(jv))


# ---- rasterizer ----------------------------------------------------------------------------


def reference_rasterize(xy, depth, faces, w, h):
    """Brute force: every sample against every front-facing triangle (inclusive edges)."""
    out = np.full((h, w), -1)
    best = np.full((h, w), np.inf)
    sx, sy = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    for f, (a, b, c) in enumerate(faces):
        (x0, y0), (x1, y1), (x2, y2) = xy[a], xy[b], xy[c]
        area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
        if area <= 0:
            continue
        w0 = (x2 - x1) * (sy - y1) - (y2 - y1) * (sx - x1)
        w1 = (x0 - x2) * (sy - y2) - (y0 - y2) * (sx - x2)
        w2 = (x1 - x0) * (sy - y0) - (y1 - y0) * (sx - x0)
        inside = (w0 >= 0) & (w1 >= 0) & (w2 >= 0)
        d = (w0 * depth[a] + w1 * depth[b] + w2 * depth[c]) / area
        closer = inside & (d < best)
        best[closer] = d[closer]
        out[closer] = f
    return out, best


@pytest.mark.parametrize("chunk", [1 << 17, 1 << 6])
def test_rasterize_matches_brute_force(monkeypatch, chunk):
    """Random overlapping triangles of all sizes (some far bigger than a chunk: row bands)."""
    monkeypatch.setattr(raster, "_CHUNK", chunk)
    rng = np.random.default_rng(7)
    w, h = 61, 47
    n_tri = 300
    centers = rng.uniform(-5, [w + 5, h + 5], size=(n_tri, 2))
    scale = rng.choice([0.7, 3.0, 12.0, 80.0], size=n_tri)[:, None, None]
    xy = (centers[:, None, :] + rng.normal(size=(n_tri, 3, 2)) * scale).reshape(-1, 2)
    depth = rng.uniform(0, 1, size=len(xy))
    faces = np.arange(len(xy)).reshape(-1, 3)
    got = rasterize(xy, depth, faces, w, h)
    want, best = reference_rasterize(xy, depth, faces, w, h)
    # Samples where two triangles are nearly at the same depth may go either way.
    differ = got != want
    assert differ.mean() < 0.002, f"{differ.sum()} samples differ"
    assert (got >= 0).sum() > w * h * 0.5


def test_rasterize_full_coverage_big_quad(monkeypatch):
    """Two triangles covering the whole frame: every sample covered, none twice-cracked."""
    monkeypatch.setattr(raster, "_CHUNK", 1 << 8)
    xy = np.array([[-1.0, -1.0], [101.0, -1.0], [101.0, 81.0], [-1.0, 81.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    got = rasterize(xy, np.zeros(4), faces, 100, 80)
    assert (got >= 0).all()
    assert rasterize(xy, np.zeros(4), faces[:, ::-1], 100, 80).max() == -1  # back faces culled


# ---- cameras and views ---------------------------------------------------------------------


def test_view_rotations_follow_the_up_axis():
    # rows: image right, image up, towards the viewer
    np.testing.assert_allclose(view_rotation("front", "Y"), np.eye(3))
    front_z = view_rotation("front", "Z")
    np.testing.assert_allclose(front_z @ [0, 0, 1], [0, 1, 0])  # rig +Z is image up
    np.testing.assert_allclose(front_z @ [0, 1, 0], [0, 0, -1])  # looking along +Y
    np.testing.assert_allclose(front_z @ [1, 0, 0], [1, 0, 0])
    for up, up_vec in (("Y", [0, 1, 0]), ("Z", [0, 0, 1])):
        side = view_rotation("side", up)
        np.testing.assert_allclose(side @ [1, 0, 0], [0, 0, 1], atol=1e-12)  # camera on +X
        np.testing.assert_allclose(side @ up_vec, [0, 1, 0], atol=1e-12)
        top = view_rotation("top", up)
        np.testing.assert_allclose(top @ up_vec, [0, 0, 1], atol=1e-12)  # looking down
        for view in VIEWS:
            rot = view_rotation(view, up)
            np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
            assert np.linalg.det(rot) == pytest.approx(1.0)


@pytest.mark.parametrize("view", VIEWS)
def test_every_pose_fits_the_shared_framing(view):
    scene = RigScene.from_compiled(compiled(BIPED))
    cam = scene.camera(view)
    for pts in scene.posed:
        xy = (pts @ cam.rotation[:2].T - cam.center) / cam.extent + 0.5
        assert xy.min() > 0.0 and xy.max() < 1.0


def box(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned box, outward-wound: (8, 3) points, (12, 3) faces."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    pts = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    center = pts.mean(axis=0)
    v = pts[faces]
    outward = (
        np.einsum("ij,ij->i", np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]), v.mean(axis=1) - center) > 0
    )
    faces[~outward] = faces[~outward][:, ::-1]
    return pts, faces


@pytest.mark.parametrize("up", ["Y", "Z"])
def test_the_rig_up_axis_is_image_up(up):
    """A red block with a thin blue tower on top along the up axis: blue at the image top."""
    axis = 1 if up == "Y" else 2
    lo, hi = np.zeros(3), np.ones(3)
    tower_lo, tower_hi = np.full(3, 0.4), np.full(3, 0.6)
    hi_t = tower_hi.copy()
    tower_lo[axis], hi_t[axis] = 1.0, 3.0
    p1, f1 = box(lo, hi)
    p2, f2 = box(tower_lo, hi_t)
    points, faces = np.vstack([p1, p2]), np.vstack([f1, f2 + 8])
    palette = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    color = np.r_[np.zeros(12, int), np.ones(12, int)]
    for view in ("front", "side", "three-quarter"):
        cam = frame_camera([points], view, up)
        img = render_mesh(points, faces, cam, 64, palette, face_color=color).astype(int)
        blue = np.flatnonzero(((img[:, :, 2] > 60) & (img[:, :, 0] < 40)).any(axis=1))
        red = np.flatnonzero(((img[:, :, 0] > 60) & (img[:, :, 2] < 40)).any(axis=1))
        assert blue.min() < red.min() and blue.mean() < red.mean(), view
        assert red.max() > 50 and blue.min() < 12, view  # framed to the bounds (5% margin)


# ---- determinism and colouring -------------------------------------------------------------


def test_same_pose_renders_identical_pixels_and_bytes(tmp_path, capsys):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    for out in (a, b):
        code, _, _ = run_cli(
            capsys, "render", BIPED, "--pose", "wave", "--view", "three-quarter", "--size", "96", "-o", out
        )
        assert code == 0
    pa, pb = read_png(a)[0], read_png(b)[0]
    assert pa.shape == (96, 96, 3)
    assert np.array_equal(pa, pb)
    assert a.read_bytes() == b.read_bytes()
    # In memory, from a fresh compile too.
    c2 = compile_rig(load_rig(BIPED))
    assert np.array_equal(
        RigScene.from_compiled(c2).render("walk", size=64),
        RigScene.from_compiled(compiled(BIPED)).render("walk", size=64),
    )


def test_color_by_bone_shows_the_binding():
    c = compiled(BIPED)
    bad = rebound_to_parent(c, "forearm_r")
    good_scene, bad_scene = RigScene.from_compiled(c), RigScene.from_compiled(bad)
    # At rest the geometry is the same: part colours cannot tell the bindings apart ...
    assert np.array_equal(good_scene.render("rest", size=128), bad_scene.render("rest", size=128))
    # ... bone colours can.
    g = good_scene.render("rest", size=128, color_by="bone")
    b = bad_scene.render("rest", size=128, color_by="bone")
    changed = (np.abs(g.astype(int) - b.astype(int)).max(axis=2) > 4).sum()
    assert changed > 50
    palette = bone_palette(len(c.rig.joints))
    assert len({tuple(np.round(p, 3)) for p in palette}) == len(palette)


# ---- PNG output and metadata ---------------------------------------------------------------


def test_png_metadata_names_spec_pose_and_version(tmp_path, capsys):
    out = tmp_path / "wave.png"
    code, _, err = run_cli(
        capsys, "render", BIPED, "--pose", "wave", "--size", "64", "--color-by", "bone", "-o", out
    )
    assert code == 0 and "biped" in err and str(out) in err
    pixels, meta = read_png(out)
    assert pixels.shape == (64, 64, 3)
    assert meta["rigc:spec"] == "biped"
    assert meta["rigc:pose"] == "wave"
    assert meta["rigc:view"] == "front"
    assert meta["rigc:color_by"] == "bone"
    assert meta["rigc:version"] == __version__
    assert "biped" in meta["ImageDescription"] and "wave" in meta["ImageDescription"]
    assert __version__ in meta["Software"]


def test_render_all_and_sheet(tmp_path, capsys):
    folder = tmp_path / "renders"
    code, _, _ = run_cli(
        capsys, "render", BIPED, "--all", "--view", "side", "--size", "48", "-q", "-o", folder
    )
    assert code == 0
    names = ["rest", *(p.name for p in compiled(BIPED).rig.poses)]
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{n}-side.png" for n in names)
    sheet = tmp_path / "sheet.png"
    code, _, err = run_cli(
        capsys, "render", BIPED, "--sheet", "--size", "96", "--background", "#ffffff", "-o", sheet
    )
    assert code == 0 and "sheet" in err
    pixels, meta = read_png(sheet)
    assert pixels.shape[0] > 2 * 96 and pixels.shape[1] > 2 * 96  # a 2 x 2 grid for 4 poses
    assert meta["rigc:poses"] == ",".join(names)
    # The label of the first cell ("rest") is dark text at its top left.
    assert (pixels[4:24, 4:40].max(axis=2) < 80).sum() > 10


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--pose", "moonwalk"], "no pose 'moonwalk'"),
        (["--background", "grey"], "--background"),
        (["-o", "out.jpg"], "must end in .png"),
        (["--size", "4"], "--size"),
    ],
)
def test_render_usage_errors(tmp_path, capsys, args, message):
    argv = ["render", BIPED, *args]
    if "-o" not in args:
        argv += ["-o", tmp_path / "x.png"]
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and message in err


def test_a_sheets_labels_do_not_depend_on_the_fonts_the_machine_has(tmp_path):
    """OpenImageIO looks its default font up in $OPENIMAGEIO_FONTS (and the system's fonts)
    first: another DroidSans.ttf there (here a serif one) changed 2,672 pixels of the labels."""
    import os
    import shutil
    import subprocess
    import sys

    import OpenImageIO

    fonts = tmp_path / "fonts"
    fonts.mkdir()
    shipped = Path(OpenImageIO.__file__).parent / "share" / "fonts" / "OpenImageIO"
    shutil.copy(shipped / "DroidSerif.ttf", fonts / "DroidSans.ttf")
    sheets = []
    for env_fonts in (None, str(fonts)):
        env = {k: v for k, v in os.environ.items() if k != "OPENIMAGEIO_FONTS"}
        if env_fonts:
            env["OPENIMAGEIO_FONTS"] = env_fonts
        out = tmp_path / f"sheet{len(sheets)}.png"
        args = ["render", str(BIPED), "--sheet", "--size", "96", "-q", "-o", str(out)]
        res = subprocess.run([sys.executable, "-m", "rigc", *args], capture_output=True, text=True, env=env)
        assert res.returncode == 0, res.stderr
        sheets.append(out.read_bytes())
    assert sheets[0] == sheets[1]
