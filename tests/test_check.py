"""`rigc check`: pose fingerprints and golden images catch a broken rig, and only a broken one.

Goldens of the examples are in tests/golden/<example>/ (<pose>.json and <pose>-<view>.png at
the defaults); refresh them as tests/golden/README.md says, and look at the images.
"""

from __future__ import annotations

import dataclasses
import functools
import re
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml

from rigc.cli import main
from rigc.compiler import CompiledRig, compile_rig
from rigc.frontend import load_rig
from rigc.geometry.skinning import Influences
from rigc.golden import poses
from rigc.golden.fingerprint import compare, fingerprint, model_size
from rigc.golden.images import DEFAULT_CHECK_SIZE, DEFAULT_VIEWS, Tolerance, compare_with_golden, golden_file
from rigc.render.images import read_png
from rigc.render.scene import RigScene

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
RIGS = sorted((ROOT / "tests" / "specs" / "rigs").glob("*.yaml"))  # written for the measurement
GOLDEN = ROOT / "tests" / "golden"
BIPED = ROOT / "examples" / "biped.yaml"


@functools.cache
def compiled(spec: Path) -> CompiledRig:
    return compile_rig(load_rig(spec))


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def with_pose_angle(c: CompiledRig, pose: str, joint: int, axis: int, degrees: float) -> CompiledRig:
    """The compiled rig with one angle of one pose changed (mesh and binding untouched)."""
    rig = c.rig
    posed = rig.pose(pose)
    rotations = [list(r) for r in posed.rotations]
    rotations[joint][axis] = degrees
    changed = dataclasses.replace(posed, rotations=tuple(tuple(r) for r in rotations))
    new_poses = tuple(changed if p.name == pose else p for p in rig.poses)
    return dataclasses.replace(c, rig=dataclasses.replace(rig, poses=new_poses))


def five_degrees(limit: tuple[float, float], angle: float) -> float:
    """The angle turned 5 degrees, inside the limit (+5, or -5 where +5 leaves it)."""
    return angle + 5.0 if angle + 5.0 <= limit[1] else angle - 5.0


def make_goldens(c: CompiledRig, folder: Path) -> None:
    results = poses.check_compiled(c, folder, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE)
    poses.update_goldens(results, c.rig.name)


# ---- the defaults catch a broken rig ------------------------------------------------------------


@pytest.mark.parametrize("spec", EXAMPLES + RIGS, ids=lambda p: p.stem)
def test_every_5_degree_turn_of_any_joint_fails_and_names_the_joint(spec, tmp_path):
    """Every joint of one pose, turned 5 degrees about each free axis: rigc check at its
    default settings fails for the pose, and the one-line message names the joint."""
    c = compiled(spec)
    golden = GOLDEN / spec.stem if spec in EXAMPLES else tmp_path / "golden"
    if spec not in EXAMPLES:
        make_goldens(c, golden)
    pose = c.rig.poses[0].name
    step = 1 if len(c.rig.joints) <= 30 else 3  # (every 3rd joint on big rigs, for time)
    changes = 0
    for j in range(0, len(c.rig.joints), step):
        joint = c.rig.joints[j]
        for axis, limit in enumerate(joint.limits):
            if limit is None:
                continue  # a locked axis cannot turn
            angle = c.rig.pose(pose).rotations[j][axis]
            broken = with_pose_angle(c, pose, j, axis, five_degrees(limit, angle))
            (result,) = poses.check_compiled(broken, golden, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE, only=[pose])
            assert not result.ok, f"{joint.name} {'xyz'[axis]}: {result.summary()}"
            assert re.match(f"joint '{joint.name}' turned -?5 degrees about {'xyz'[axis]} ", result.summary())
            changes += 1
    assert changes >= 5


def test_a_twist_no_view_can_see_is_caught_by_the_fingerprint(tmp_path):
    """A 360-segment knob turned 1 degree about its own axis maps onto itself: no pixel of any
    view changes, but its joint's rotation does."""
    spec = tmp_path / "twist.yaml"
    spec.write_text(
        "rigc: 1\nname: twist\nskeleton:\n"
        "  - {name: root, at: [0, 0, 0], tail: [0, 1, 0]}\n"
        "  - {name: knob, parent: root, at: [0, 1, 0], tail: [0, 0.3, 0]}\n"
        "parts:\n"
        "  - {bone: root, cylinder: {radius: 0.2}, segments: 48}\n"
        "  - {bone: knob, cylinder: {radius: 0.3, length: 0.3}, at: [0, 0.05, 0], segments: 360}\n"
        "poses:\n  still: {knob: {x: 0}}\n"
    )
    c = compile_rig(load_rig(spec))
    make_goldens(c, tmp_path / "golden")
    twisted = with_pose_angle(c, "still", c.rig.joint_index("knob"), 1, 1.0)
    views = ("front", "side", "top", "three-quarter")
    (result,) = poses.check_compiled(twisted, tmp_path / "golden", views, DEFAULT_CHECK_SIZE, only=["still"])
    for image in result.images:
        if image.view in DEFAULT_VIEWS:
            assert image.ok and image.nwarn == 0, image.line()  # not one pixel differs
    assert not result.fingerprint_ok
    assert result.changes.causes == ["joint 'knob' turned 1 degrees about y (0 -> 1)"]


def test_a_joint_bound_to_its_parent_fails(tmp_path):
    """A binding error changes no joint; the parts' posed bounds and the images catch it."""
    c = compiled(BIPED)
    j = c.rig.joint_index("forearm_r")
    jv = np.where(c.joint_of_vertex == j, c.rig.joints[j].parent, c.joint_of_vertex).astype(np.int32)
    broken = dataclasses.replace(c, joint_of_vertex=jv, influences=Influences.rigid(jv))
    results = {
        r.pose: r for r in poses.check_compiled(broken, GOLDEN / "biped", DEFAULT_VIEWS, DEFAULT_CHECK_SIZE)
    }
    assert results["rest"].ok  # rest geometry does not depend on the binding
    wave = results["wave"]
    assert not wave.ok and wave.changes.causes == [] and wave.changes.moved == []
    assert any("forearm_r_0" in line for line in wave.changes.parts), wave.changes.parts


# ---- and only a broken rig ------------------------------------------------------------------------


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_check_passes_on_every_example(spec, tmp_path, capsys):
    code, out, err = run_cli(
        capsys, "check", spec, "--golden", GOLDEN / spec.stem, "--report", tmp_path / "r"
    )
    assert code == 0, out + err
    assert out.count("ok    ") == 1 + len(compiled(spec).rig.poses)
    assert "no fingerprint" not in out and not (tmp_path / "r").exists()


@pytest.mark.parametrize("spec", EXAMPLES, ids=lambda p: p.stem)
def test_a_tiny_perturbation_of_every_vertex_passes(spec):
    """Every vertex moved by 1e-7 of the model size (other machines' last bits are far
    smaller): the defaults must not flake."""
    c = compiled(spec)
    rng = np.random.default_rng(7)
    noise = rng.normal(size=c.points.shape)
    noise *= 1e-7 * model_size(c) / np.linalg.norm(noise, axis=1, keepdims=True)
    shaken = dataclasses.replace(c, points=(c.points.astype(np.float64) + noise).astype(np.float32))
    for result in poses.check_compiled(shaken, GOLDEN / spec.stem, DEFAULT_VIEWS, DEFAULT_CHECK_SIZE):
        assert result.ok, result.summary()


def test_the_fingerprint_file_is_stable_and_ignores_last_bits():
    c = compiled(BIPED)
    a, b = fingerprint(c, "walk"), fingerprint(compiled(BIPED), "walk")
    assert a == b
    golden = poses.fingerprint_file(GOLDEN / "biped", "walk")
    from rigc.golden.fingerprint import dumps

    assert dumps(a) == golden.read_text(), "the committed fingerprint differs: refresh tests/golden"
    jitter = dataclasses.replace(
        c, skeleton=dataclasses.replace(c.skeleton, offsets=c.skeleton.offsets * (1 + 1e-13))
    )
    changes = compare(a, fingerprint(jitter, "walk"))
    assert changes.ok, changes.lines()


def test_image_tolerance_defaults_16_pixels_pass_17_fail():
    assert Tolerance() == Tolerance(0.006, 0.025, 0.002)
    c = compiled(BIPED)
    golden = golden_file(GOLDEN / "biped", "wave", "front")
    img = RigScene.from_compiled(c).render("wave", size=256)
    assert compare_with_golden(img, golden, "wave", "front").ok
    one_code = np.clip(img.astype(int) + 1, 0, 255).astype(np.uint8)  # 1 of 255: passes
    r = compare_with_golden(one_code, golden, "wave", "front")
    assert r.ok and r.nfail == 0 and r.nwarn > 0.9 * r.npixels
    for n, ok in ((16, True), (17, False)):
        patched = img.copy()
        patched.reshape(-1, 3)[:n] ^= 0x80  # n pixels far off
        assert compare_with_golden(patched, golden, "wave", "front").ok is ok


# ---- what a user sees --------------------------------------------------------------------------


def write_spec_with(tmp_path: Path, source: Path, pose: str, joint: str, axis: str, delta: float) -> Path:
    """A copy of a spec (in tmp_path, meshes and all) with one pose angle changed by `delta`."""
    data = yaml.safe_load(source.read_text())
    value = data["poses"][pose][joint]
    if isinstance(value, list):
        value["xyz".index(axis)] += delta
    else:
        value[axis] = value.get(axis, 0) + delta
    out = tmp_path / source.name
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def test_a_mismatch_says_what_moved_in_the_terminal_junit_and_report(tmp_path, capsys):
    spec = write_spec_with(tmp_path, BIPED, "walk", "thigh_l", "x", 5.0)
    report, junit = tmp_path / "report", tmp_path / "check.xml"
    code, out, err = run_cli(
        capsys, "check", spec, "--golden", GOLDEN / "biped", "--report", report, "--junit", junit
    )
    assert code == 1 and str(report / "index.html") in err
    fail = next(line for line in out.splitlines() if line.startswith("FAIL  walk:"))
    assert fail.startswith(
        "FAIL  walk: joint 'thigh_l' turned 5 degrees about x (-30 -> -25); 3 joints below moved with it"
    )
    cases = {c.get("name"): c for c in ET.parse(junit).getroot().iter("testcase")}
    assert sorted(cases) == ["rest", "sit", "walk", "wave"]  # one test case per pose
    failure = cases["walk"].find("failure")
    assert failure is not None and failure.get("message") == fail[len("FAIL  walk: ") :]
    assert cases["rest"].find("failure") is None
    page = (report / "index.html").read_text()
    cause = page.index("joint &#x27;thigh_l&#x27; turned 5 degrees")
    assert cause < page.index('src="walk-front.golden.png"') < page.index('src="walk-three-quarter.diff.png"')
    diff, _ = read_png(report / "walk-front.diff.png")
    actual, _ = read_png(report / "walk-front.actual.png")
    golden, _ = read_png(GOLDEN / "biped" / "walk-front.png")
    assert np.array_equal(diff, np.clip(np.abs(actual.astype(int) - golden.astype(int)) * 10, 0, 255))
    # the report is reproducible too: no time in it (it differed on every run, and with TZ)
    time.sleep(1.1)  # a stamp to the second would differ now
    run_cli(capsys, "check", spec, "--golden", GOLDEN / "biped", "--report", tmp_path / "again")
    assert (tmp_path / "again" / "index.html").read_bytes() == (report / "index.html").read_bytes()


def test_goldens_of_an_older_rigc_still_check_and_update_adds_fingerprints(tmp_path, capsys):
    old = tmp_path / "old"
    old.mkdir()
    for png in (GOLDEN / "biped").glob("*.png"):
        shutil.copy2(png, old / png.name)
    stamps = {p.name: p.stat().st_mtime_ns for p in old.iterdir()}
    code, out, _ = run_cli(capsys, "check", BIPED, "--golden", old)
    assert code == 0 and out.count("no fingerprint golden (images only; --update adds it)") == 4
    code, out, err = run_cli(capsys, "check", BIPED, "--golden", old, "--update")
    assert code == 0 and "4 golden files written" in err
    assert sorted(p.name for p in old.glob("*.json")) == ["rest.json", "sit.json", "walk.json", "wave.json"]
    assert {p.name: p.stat().st_mtime_ns for p in old.glob("*.png")} == stamps  # images kept
    code, out, _ = run_cli(capsys, "check", BIPED, "--golden", old)
    assert code == 0 and "no fingerprint" not in out


def test_missing_goldens_fail_with_the_update_hint(tmp_path, capsys):
    empty = tmp_path / "nothing-here"
    code, out, err = run_cli(capsys, "check", BIPED, "--golden", empty, "--report", tmp_path / "report")
    assert code == 1 and out.count("FAIL  ") == 4
    assert f"rigc check {BIPED} --golden {empty} --update" in err


def test_update_then_check_at_other_settings(tmp_path, capsys):
    golden = tmp_path / "g"
    args = ("check", BIPED, "--golden", golden, "--view", "front", "side", "--size", "64")
    code, _, err = run_cli(capsys, *args, "--update")
    assert code == 0 and "12 golden files written" in err
    _, meta = read_png(golden / "walk-side.png")
    assert meta["rigc:pose"] == "walk" and meta["rigc:spec"] == "biped"
    stamp = (golden / "rest-front.png").stat().st_mtime_ns
    code, _, err = run_cli(capsys, *args, "--update")
    assert code == 0 and "0 golden files written" in err  # matching goldens are left alone
    assert (golden / "rest-front.png").stat().st_mtime_ns == stamp
    code, out, _ = run_cli(capsys, *args)
    assert code == 0 and out.count("ok    ") == 4
    code, out, _ = run_cli(capsys, "check", BIPED, "--golden", golden, "--report", tmp_path / "r")
    assert code == 1 and "--size 64" in out  # the wrong size says so


def test_check_usage_errors(tmp_path, capsys):
    for flag, value in (("--fail-percent", "150"), ("--geometry-tolerance", "2")):
        code, _, err = run_cli(capsys, "check", BIPED, "--golden", tmp_path, flag, value)
        assert code == 2 and flag in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("rigc: 1\nname: x\n")
    code, _, _ = run_cli(capsys, "check", bad, "--golden", tmp_path)
    assert code == 2


# ---- what pipelines do to goldens and reports (each found by a review, each once a fault) ------

SNAKE = ROOT / "examples" / "snake.yaml"


def test_a_fingerprint_an_older_rigc_wrote_is_unreadable_not_a_crash_and_update_rewrites_it(tmp_path, capsys):
    """Fingerprints from before parts had a `spread` crashed `check` and `--update` (KeyError,
    exit 70): now they are golden trouble (exit 1) that `--update` replaces."""
    import json

    golden = tmp_path / "g"
    shutil.copytree(GOLDEN / "robot_arm", golden)
    for path in golden.glob("*.json"):
        data = json.loads(path.read_text())
        for part in data["parts"].values():
            part.pop("spread", None)
        path.write_text(json.dumps(data))
    spec = ROOT / "examples" / "robot_arm.yaml"
    code, out, _ = run_cli(capsys, "check", spec, "--golden", golden, "--report", tmp_path / "r")
    assert code == 1 and out.count("cannot be compared (it has no 'spread'") == 4
    code, _, err = run_cli(capsys, "check", spec, "--golden", golden, "--update")
    assert code == 0 and "4 golden files written" in err
    assert run_cli(capsys, "check", spec, "--golden", golden)[0] == 0


def test_update_with_format_json_writes_json_lines(tmp_path, capsys):
    import json

    code, out, _ = run_cli(capsys, "check", SNAKE, "--golden", tmp_path / "g", "--update", "--format", "json")
    records = [json.loads(line) for line in out.splitlines()]
    assert code == 0 and len(records) == 4 and all(r["wrote"] and not r["kept"] for r in records)
    code, out, _ = run_cli(capsys, "check", SNAKE, "--golden", tmp_path / "g", "--update", "--format", "json")
    assert all(json.loads(line)["kept"] for line in out.splitlines())


def test_junit_attaches_only_the_report_images_written(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, _ = run_cli(capsys, "check", SNAKE, "--golden", "nothing", "--junit", "j.xml")
    text = (tmp_path / "j.xml").read_text()
    attached = re.findall(r"\[\[ATTACHMENT\|([^\]]+)\]\]", text)
    assert code == 1 and attached and all((tmp_path / a).is_file() for a in attached), attached
    assert any(a.endswith(".actual.png") for a in attached) and not any(".golden." in a for a in attached)


def test_specs_of_one_rig_name_get_reports_of_their_own_and_one_spec_finds_its_goldens(
    tmp_path, capsys, monkeypatch
):
    """Two specs named `snake` wrote one check-report/snake/ (the last won); and a single spec
    checked against a folder of several specs' goldens (CI checking only what changed) failed
    every pose and its hint wrote goldens at the folder's top level."""
    monkeypatch.chdir(tmp_path)
    text = SNAKE.read_text()
    (tmp_path / "a.yaml").write_text(text)
    (tmp_path / "b.yaml").write_text(text.replace("coil:", "curl:"))
    code, _, _ = run_cli(capsys, "check", "a.yaml", "b.yaml", "--golden", "multi", "--update")
    assert code == 0 and (tmp_path / "multi" / "a").is_dir() and (tmp_path / "multi" / "b").is_dir()
    (tmp_path / "b.yaml").write_text(text.replace("coil:", "twist:"))
    (tmp_path / "a.yaml").write_text(text.replace("coil:", "loop:"))
    code, _, err = run_cli(capsys, "check", "a.yaml", "b.yaml", "--golden", "multi")
    assert code == 1 and "check-report/a/index.html" in err and "check-report/b/index.html" in err
    assert "loop" in (tmp_path / "check-report" / "a" / "index.html").read_text()
    assert "twist" in (tmp_path / "check-report" / "b" / "index.html").read_text()
    (tmp_path / "a.yaml").write_text(text)
    (tmp_path / "multi" / "index.json").write_text("{}")  # a stray file at the top changes nothing
    code, out, _ = run_cli(capsys, "check", "a.yaml", "--golden", "multi")
    assert code == 0 and out.count("ok    ") == 4
    (tmp_path / "c.yaml").write_text(text)  # a new spec checked alone joins the folder
    code, _, err = run_cli(capsys, "check", "c.yaml", "--golden", "multi")
    assert code == 1 and "--golden multi/c --update" in err
    assert run_cli(capsys, "check", "c.yaml", "--golden", "multi", "--update")[0] == 0
    assert (tmp_path / "multi" / "c" / "rest.json").is_file()
    assert sorted(p.name for p in (tmp_path / "multi").glob("*.json")) == ["index.json"]


def test_a_grey_golden_is_named_so_not_a_size_mismatch(tmp_path, capsys):
    import OpenImageIO as oiio

    golden = tmp_path / "g"
    shutil.copytree(GOLDEN / "snake", golden)
    pixels, _ = read_png(golden / "rest-front.png")
    grey = np.ascontiguousarray(pixels[:, :, :1])
    out = oiio.ImageOutput.create(str(golden / "rest-front.png"))
    out.open(str(golden / "rest-front.png"), oiio.ImageSpec(grey.shape[1], grey.shape[0], 1, "uint8"))
    out.write_image(grey)
    out.close()
    code, out_text, _ = run_cli(capsys, "check", SNAKE, "--golden", golden, "--report", tmp_path / "r")
    assert code == 1 and "is grey (1 channel(s)); rigc's goldens are RGB" in out_text
    assert "pass --size" not in out_text


def test_a_golden_mismatch_is_an_error_in_json(tmp_path, capsys):
    import json

    spec = write_spec_with(tmp_path, BIPED, "walk", "thigh_l", "x", 5.0)
    code, _, err = run_cli(
        capsys, "check", spec, "--golden", GOLDEN / "biped", "--report", tmp_path / "r", "--format", "json"
    )
    said = [json.loads(line) for line in err.splitlines()]
    assert code == 1 and [d["severity"] for d in said if d["code"] == "golden-mismatch"] == ["error"]
