"""Batch compiles (-j), depfiles and the examples' Makefile."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import run_rigc

ROOT = Path(__file__).resolve().parent.parent


def chain_spec(i: int) -> str:
    n = 3 + i % 5
    joints = "\n".join(f"  - {{name: j{k}, parent: j{k - 1}, at: [0, 0.5, 0]}}" for k in range(1, n))
    parts = "\n".join(
        f"  - {{bone: j{k}, capsule: {{radius: {0.1 + 0.01 * (i % 7)}}}, segments: {8 + 4 * (i % 3)}}}"
        for k in range(n)
    )
    return f"rigc: 1\nname: chain{i}\nskeleton:\n  - {{name: j0, tail: [0, 0.5, 0]}}\n{joints}\nparts:\n{parts}\nposes:\n  bend:\n    j1: [{10 + i}, 0, 0]\n"


def test_parallel_batch_matches_serial(tmp_path):
    specs = []
    for i in range(20):
        path = tmp_path / f"c{i:02d}.yaml"
        path.write_text(chain_spec(i))
        specs.append(str(path))
    (tmp_path / "par").mkdir()
    (tmp_path / "ser").mkdir()
    par = run_rigc(
        "compile", *specs, "--out-dir", str(tmp_path / "par"), "--out-format", "usda,obj", "-j", "2", "-q"
    )
    assert par.returncode == 0, par.stderr
    for spec in specs:
        one = run_rigc("compile", spec, "--out-dir", str(tmp_path / "ser"), "--out-format", "usda,obj", "-q")
        assert one.returncode == 0, one.stderr
    names = sorted(p.name for p in (tmp_path / "ser").iterdir())
    assert len(names) == 60  # usda, obj, mtl per spec
    assert names == sorted(p.name for p in (tmp_path / "par").iterdir())
    for name in names:
        assert (tmp_path / "par" / name).read_bytes() == (tmp_path / "ser" / name).read_bytes(), name


def test_batch_failure_does_not_stop_others(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(chain_spec(1))
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "rigc: 1\nname: bad\nskeleton:\n  - {name: a}\nparts:\n  - {bone: zz, sphere: {radius: 1}}\n"
    )
    res = run_rigc("compile", str(bad), str(good), "--out-dir", str(tmp_path), "-j", "2")
    assert res.returncode == 2
    assert (tmp_path / "good.usda").is_file() and not (tmp_path / "bad.usda").exists()
    assert f"{bad}:6:12: error: part #1: bone 'zz' is not a joint" in res.stderr
    assert "Traceback" not in res.stderr


def test_batch_rejects_single_output_flag(tmp_path):
    res = run_rigc("compile", "a.yaml", "b.yaml", "-o", "x.usda", cwd=tmp_path)
    assert res.returncode == 2 and "--out-dir" in res.stderr


def test_json_diagnostics_carry_fields(tmp_path):
    import json

    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "rigc: 1\nname: bad\nskeleton:\n  - {name: a}\nparts:\n  - {bone: a, sphere: {radius: -1}}\n"
    )
    res = run_rigc("compile", str(bad), "--format", "json", cwd=tmp_path)
    assert res.returncode == 2
    (record,) = [json.loads(line) for line in res.stderr.splitlines()]
    assert record == {
        "file": str(bad),
        "path": str(bad),
        "line": 6,
        "column": 32,
        "severity": "error",
        "code": "not-positive",
        "message": record["message"],
    }
    assert "radius" in record["message"] and "positive" in record["message"]


def test_depfile_lists_spec_and_meshes(tmp_path):
    spec = ROOT / "examples" / "obj_parts.yaml"
    dep = tmp_path / "x.d"
    res = run_rigc(
        "compile", str(spec), "-o", str(tmp_path / "x.usda"), "--depfile", str(dep), "-q", cwd=ROOT
    )
    assert res.returncode == 0, res.stderr
    first, *phony = dep.read_text().splitlines()
    targets, deps = first.split(": ")
    assert targets == str(tmp_path / "x.usda")
    assert deps.split() == [
        "examples/obj_parts.yaml",
        *sorted(
            f"examples/meshes/{p.name}"
            for p in (ROOT / "examples" / "meshes").glob("*.obj")
            if p.name in spec.read_text()
        ),
    ]
    assert phony == [f"{d}:" for d in deps.split()[1:]]


def test_examples_makefile_rebuilds_on_mesh_change(tmp_path):
    work = tmp_path / "examples"
    shutil.copytree(ROOT / "examples", work, ignore=shutil.ignore_patterns("build"))
    rigc = f"{sys.executable} -m rigc"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def make(*extra: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            ["make", "-C", str(work), f"RIGC={rigc}", *extra], capture_output=True, text=True, env=env
        )

    first = make()
    assert first.returncode == 0, first.stdout + first.stderr
    outputs = {p.name: p.stat().st_mtime_ns for p in (work / "build").glob("*.usdc")}
    assert "obj_parts.usdc" in outputs and "snake.usdc" in outputs
    assert make("-q").returncode == 0  # up to date: nothing to rebuild
    mesh = sorted((work / "meshes").glob("*.obj"))[0]
    later = time.time() + 5
    os.utime(mesh, (later, later))
    assert make("-q").returncode == 1  # the mesh change is seen
    second = make()
    assert second.returncode == 0, second.stdout + second.stderr
    rebuilt = [line for line in second.stdout.splitlines() if "compile" in line]
    assert len(rebuilt) == 1 and "obj_parts.yaml" in rebuilt[0], second.stdout
    assert (work / "build" / "snake.usdc").stat().st_mtime_ns == outputs["snake.usdc"]


def _perturb_png(path: Path) -> None:
    import numpy as np
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    pixels = buf.get_pixels(oiio.UINT8)
    h, w = pixels.shape[:2]
    pixels[h // 3 : h // 2, w // 3 : w // 2] = np.array([255, 0, 255], dtype=np.uint8)[: pixels.shape[2]]
    out = oiio.ImageBuf(oiio.ImageSpec(w, h, pixels.shape[2], oiio.UINT8))
    out.set_pixels(oiio.ROI(0, w, 0, h), pixels)
    assert out.write(str(path))


def test_batch_check_junit_passes_then_fails_on_perturbed_golden(tmp_path):
    from junitparser import Failure, JUnitXml

    golden = tmp_path / "golden"
    specs = [ROOT / "examples" / f"{name}.yaml" for name in ("biped", "robot_arm")]
    for spec in specs:
        shutil.copytree(ROOT / "tests" / "golden" / spec.stem, golden / spec.stem)
    junit = tmp_path / "check.xml"
    ok = run_rigc("check", *map(str, specs), "--golden", str(golden), "--junit", str(junit), "-j", "2")
    assert ok.returncode == 0, ok.stdout + ok.stderr
    xml = JUnitXml.fromfile(str(junit))
    cases = [case for suite in xml for case in suite]
    n_poses = sum(1 + len(__import__("yaml").safe_load(s.read_text()).get("poses", {})) for s in specs)
    assert len(cases) == n_poses and all(case.is_passed for case in cases)

    _perturb_png(golden / "robot_arm" / "reach-front.png")
    bad = run_rigc(
        "check",
        *map(str, specs),
        "--golden",
        str(golden),
        "--junit",
        str(junit),
        "--report",
        str(tmp_path / "report"),
    )
    assert bad.returncode == 1
    assert "FAIL  reach: images differ: front (" in bad.stdout
    xml = JUnitXml.fromfile(str(junit))
    failing = [(suite.name, case) for suite in xml for case in suite if not case.is_passed]
    assert len(failing) == 1
    suite_name, case = failing[0]
    assert suite_name == "robot_arm" and case.name == "reach"  # one case per pose
    (failure,) = case.result
    assert isinstance(failure, Failure) and failure.message.startswith("images differ: front (")
    assert str(tmp_path / "report" / "robot_arm" / "index.html") in failure.text
    assert (tmp_path / "report" / "robot_arm" / "reach-front.diff.png").is_file()
    assert xml.failures == 1 and xml.tests == n_poses


def test_check_invalid_spec_is_a_junit_error(tmp_path):
    from junitparser import Error, JUnitXml

    bad = tmp_path / "bad.yaml"
    bad.write_text("rigc: 1\nname: bad\nskeleton:\n  - {name: a}\nparts: []\n")
    junit = tmp_path / "check.xml"
    res = run_rigc("check", str(bad), "--golden", str(tmp_path / "g"), "--junit", str(junit))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (case,) = [c for s in JUnitXml.fromfile(str(junit)) for c in s]
    assert isinstance(case.result[0], Error)


def _capsule_chain(path: Path, links: int, segments: int) -> Path:
    lines = ["rigc: 1", f"name: {path.stem}", "skeleton:", "  - name: root"]
    for i in range(links):
        lines += [
            f"  - name: j{i}",
            f"    parent: {'root' if i == 0 else f'j{i - 1}'}",
            "    at: [0, 0.1, 0]",
        ]
    lines.append("parts:")
    for i in range(links):
        lines += [f"  - bone: j{i}", "    capsule: {radius: 0.06}", f"    segments: {segments}"]
    path.write_text("\n".join(lines) + "\n")
    return path


def _batch(tmp_path: Path, *specs: Path) -> subprocess.Popen:
    from support import RIGC, sigint_default

    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    cmd = [
        *RIGC,
        "compile",
        *map(str, specs),
        "--out-dir",
        str(out),
        "--out-format",
        "usda,glb,obj",
        "-j",
        "2",
    ]
    return subprocess.Popen(
        cmd, stderr=subprocess.PIPE, text=True, preexec_fn=sigint_default, start_new_session=True
    )


def _wait_for(test, proc: subprocess.Popen, seconds: float = 120) -> None:
    deadline = time.monotonic() + seconds
    while not test() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.005)
    assert proc.poll() is None, "the batch ended too soon: make its rigs larger"


def test_ctrl_c_stops_a_parallel_batch_at_once_and_nothing_lands_after_it(tmp_path):
    """Ctrl-C in the parent while a worker is deep in a union: the command once waited for that
    job and wrote its outputs, then exited 130. Now each worker is stopped, its outputs under
    way removed: exit 130, nothing printed, no file of the unfinished job, none later either."""
    import signal

    small = _capsule_chain(tmp_path / "small.yaml", 2, 16)
    big = _capsule_chain(tmp_path / "big.yaml", 200, 100)  # seconds of union
    proc = _batch(tmp_path, small, big)
    out = tmp_path / "out"
    try:
        _wait_for(lambda: (out / "small.obj").exists(), proc)
        time.sleep(0.3)  # the big one is in its union now
        os.kill(proc.pid, signal.SIGINT)  # the parent's Ctrl-C
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130 and err == "", err[-2000:]
    time.sleep(2)  # (a worker left running would write big.* now)
    assert sorted(p.name for p in out.iterdir()) == ["small.glb", "small.mtl", "small.obj", "small.usda"]


def test_a_workers_own_sigint_is_ignored_the_parents_handles_ctrl_c(tmp_path):
    """A terminal's Ctrl-C reaches every process of the group: a worker that took it inside
    pxr's lazy import printed some 140 lines of pxr errors and went on writing. Workers leave
    Ctrl-C to the parent: a SIGINT to a worker alone changes nothing."""
    import signal

    specs = [_capsule_chain(tmp_path / f"b{k}.yaml", 120, 64) for k in (1, 2)]
    proc = _batch(tmp_path, *specs)
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")

    def ignoring_sigint(pid: str) -> bool:
        status = Path(f"/proc/{pid}/status").read_text()
        mask = int(next(line.split()[1] for line in status.splitlines() if line.startswith("SigIgn:")), 16)
        return bool(mask & (1 << (signal.SIGINT - 1)))

    try:  # (each worker ignores Ctrl-C from its fork on: it is never without it)
        _wait_for(lambda: len(children.read_text().split()) >= 2, proc, 60)
        assert all(ignoring_sigint(pid) for pid in children.read_text().split())
        for pid in children.read_text().split():
            os.kill(int(pid), signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0 and "Traceback" not in err, err[-2000:]
    assert len(list((tmp_path / "out").glob("b?.usda"))) == 2


_FAULTY = """
import os, sys
import rigc.pipeline
from rigc.cli import console

real = rigc.pipeline.build


def build(spec, *args, **kwargs):  # test-only faults, by spec file name (not its folder's:
    name = os.path.basename(str(spec))  # pytest names this test's folder test_a_bug_...)
    if "crash" in name:
        os._exit(9)  # as the OOM killer would: no exception, no reply
    if "bug" in name:
        raise RuntimeError("a bug")
    return real(spec, *args, **kwargs)


rigc.pipeline.build = build
import rigc.commands.compile

rigc.commands.compile.build = build
sys.argv = ["rigc", *sys.argv[1:]]
console()
"""


def test_a_bug_exits_70_with_its_traceback_and_a_dead_worker_is_reported_per_spec(tmp_path):
    """Python's own exit code for an uncaught exception is 1, which is `rigc check`'s "golden
    mismatch"; and a worker killed outright once broke the whole batch with a traceback."""
    good = _capsule_chain(tmp_path / "good.yaml", 3, 16)
    bug = _capsule_chain(tmp_path / "bug.yaml", 3, 16)
    crash = _capsule_chain(tmp_path / "crash.yaml", 3, 16)
    script = tmp_path / "faulty.py"
    script.write_text(_FAULTY)
    res = subprocess.run(
        [sys.executable, script, "compile", bug, "-o", tmp_path / "b.usda"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 70 and "RuntimeError: a bug" in res.stderr and "Traceback" in res.stderr
    out = tmp_path / "out"
    out.mkdir()
    res = subprocess.run(
        [sys.executable, script, "compile", crash, good, "--out-dir", out, "-j", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 70 and "Traceback" not in res.stderr, res.stderr
    assert (
        f"error: {crash}: a worker process of this batch died (killed, or out of memory?); this spec was not done"
        in res.stderr
    )


def test_two_specs_of_one_name_into_one_out_dir_are_refused(tmp_path):
    """a/x.yaml and b/x.yaml both wrote DIR/x.usda, and the last one silently won."""
    for folder in ("a", "b", "out"):
        (tmp_path / folder).mkdir()
    for folder in ("a", "b"):
        _capsule_chain(tmp_path / folder / "x.yaml", 2, 16)
    res = run_rigc("compile", "a/x.yaml", "b/x.yaml", "--out-dir", "out", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr == (
        "error: rigc compile: specs 'a/x.yaml' and 'b/x.yaml' would both write out/x.*; "
        "rename one, or compile them into different --out-dir folders\n"
    )
    assert list((tmp_path / "out").iterdir()) == []


def test_specs_of_one_rig_name_without_out_dir_are_refused_up_front(tmp_path):
    """Both wrote ./snake.usda (the last won), and a failing one removed the other's output."""
    text = (ROOT / "examples" / "snake.yaml").read_text()
    (tmp_path / "a.yaml").write_text(text)
    (tmp_path / "c.yaml").write_text(
        text.replace("parts:", "parts:\n  - {bone: nowhere, sphere: {radius: 1}}", 1)
    )
    res = run_rigc("compile", "a.yaml", "c.yaml", cwd=tmp_path)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "specs 'a.yaml' and 'c.yaml' are both named 'snake' and would both write snake.usda" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.yaml", "c.yaml"]
    res = run_rigc("compile", "a.yaml", "c.yaml", "--out-dir", ".", cwd=tmp_path)
    assert res.returncode == 2 and (tmp_path / "a.usda").is_file() and not (tmp_path / "c.usda").exists()
    res = run_rigc("compile", "a.yaml", "./a.yaml", cwd=tmp_path)  # one file named twice: no clash
    assert res.returncode == 0, res.stderr


def test_jobs_must_be_at_least_one(tmp_path):
    for value in ("0", "-3", "two"):
        res = run_rigc("compile", ROOT / "examples" / "snake.yaml", "-j", value, "-o", tmp_path / "s.usda")
        assert res.returncode == 2 and "argument -j/--jobs" in res.stderr and "Traceback" not in res.stderr
        assert not (tmp_path / "s.usda").exists()


def test_a_rig_name_too_long_for_a_file_name_is_an_error_not_a_traceback_and_usdz_still_packs(tmp_path):
    from pxr import Usd

    name = "R" * 260
    text = (ROOT / "examples" / "snake.yaml").read_text()
    spec = tmp_path / "long.yaml"
    spec.write_text(text.replace("name: snake", f"name: {name}", 1))
    res = run_rigc("compile", spec, cwd=tmp_path)  # the default ./<name>.usda
    assert res.returncode == 2 and "Traceback" not in res.stderr and "File name too long" in res.stderr
    res = run_rigc("compile", spec, "-o", tmp_path / "w.usdz", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    stage = Usd.Stage.Open(str(tmp_path / "w.usdz"))
    assert stage.GetDefaultPrim().GetName() == name


def _on_a_full_disk(tmp_path: Path, *args: str) -> tuple[int, str, list[str]]:
    """`rigc ARGS` writing into an 8 KiB tmpfs of its own mount namespace (root only): (exit
    code, stderr, the files left in it)."""
    import shlex

    if (
        shutil.which("unshare") is None
        or subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode
    ):
        pytest.skip("needs unshare -m (root) to mount a small tmpfs")
    disk = tmp_path / "disk"
    disk.mkdir(exist_ok=True)
    command = " ".join(shlex.quote(str(a)) for a in (sys.executable, "-m", "rigc", *args))
    script = f'mount -t tmpfs -o size=8k tmpfs {disk} && cd {disk} && {command}; echo "rc=$?"; ls -A {disk}'
    res = subprocess.run(
        ["unshare", "-m", "bash", "-c", script], capture_output=True, text=True, timeout=120, cwd=ROOT
    )
    lines = res.stdout.splitlines()
    code = int(next(line for line in lines if line.startswith("rc="))[3:])
    return code, res.stderr, [line for line in lines if not line.startswith("rc=")]


@pytest.mark.parametrize("target", ["b.png", "b.usda", "b.usdc", "b.usdz"])
def test_a_full_disk_is_an_error_and_leaves_no_file(tmp_path, target):
    """A PNG and a .usdz were left cut off with exit 0 (OpenImageIO and USD said nothing), a
    .usda/.usdc write was a Tf traceback (exit 70)."""
    biped = ROOT / "examples" / "biped.yaml"
    args = ("render", biped, "-o", target) if target.endswith(".png") else ("compile", biped, "-o", target)
    code, err, left = _on_a_full_disk(tmp_path, *args)
    assert code == 2 and "Traceback" not in err and f"cannot write {target}" in err, err
    assert left == []


def test_junit_suites_of_two_specs_of_one_rig_name_are_told_apart(tmp_path):
    """Dashboards key a test by suite and case name: two `snake` suites (a spec and its variant,
    both naming the rig snake) would merge into one."""
    from junitparser import JUnitXml

    specs = [
        shutil.copy(ROOT / "examples" / "snake.yaml", tmp_path / f) for f in ("snake.yaml", "snake_v2.yaml")
    ]
    specs.append(shutil.copy(ROOT / "examples" / "biped.yaml", tmp_path / "biped.yaml"))
    junit = tmp_path / "check.xml"
    res = run_rigc(
        "check", *map(str, specs), "--golden", str(tmp_path / "g"), "--update", "--junit", str(junit)
    )
    assert res.returncode == 0, res.stderr
    names = [suite.name for suite in JUnitXml.fromfile(str(junit))]
    assert names == [f"snake ({specs[0]})", f"snake ({specs[1]})", "biped"]
