"""Batch compiles and checks on a real Dask cluster (`--scheduler`), and `--shard K/N`.

One cluster per module: a `dask scheduler` and a `dask worker --nworkers 2` (two worker
processes) over TCP, every socket on 127.0.0.1, with tests/cluster_preload.py in the workers (a
marked spec kills its worker). The scheduler allows 1 failure (the default is 3) so a spec that
kills workers is given up sooner. Every process and rigc run is bounded by a timeout.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import re
import select as io_select
import shutil
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from support import RIGC, loaded_after, modules_importing, run_rigc

from rigc.ci.shard import parse_shard, select, shard_of
from rigc.diagnostics import EXIT_BUG, UsageError

ROOT = Path(__file__).resolve().parent.parent
PRELOAD = Path(__file__).resolve().parent / "cluster_preload.py"
RUN_TIMEOUT = 150  # seconds, per rigc run
LOCAL = "127.0.0.1"
CHECK_ARGS = ("--size", "64", "--view", "front")  # small renders: the checks here are about plumbing


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gen = _load("bench_gen", ROOT / "bench" / "gen.py")
bench_batch = _load("bench_batch", ROOT / "bench" / "batch.py")
bench_cluster = _load("bench_cluster", ROOT / "bench" / "cluster.py")


def start_cluster(folder: Path, nworkers: int, env: dict[str, str] | None = None):
    """The scheduler allows 1 failure (default 3), so a spec that kills workers is given up sooner."""
    cluster = bench_cluster.LocalCluster(folder, env={"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "1"})
    try:
        cluster.add_workers(nworkers, preload=PRELOAD, env=env)
    except BaseException:
        cluster.stop()
        raise
    return cluster


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = start_cluster(tmp_path_factory.mktemp("cluster"), 2)
    yield c
    c.stop()


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> tuple[Path, list[str]]:
    """A work folder with the examples (given relative) and generated rigs (absolute): 20 specs."""
    folder = tmp_path_factory.mktemp("work")
    shutil.copytree(
        ROOT / "examples", folder / "examples", ignore=shutil.ignore_patterns("build", "Makefile")
    )
    specs = [f"examples/{p.name}" for p in sorted((folder / "examples").glob("*.yaml"))]
    for i in range(20 - len(specs)):
        data = gen.centipede(2 + i % 3, 12 + 2 * (i % 4), 10 + 2 * (i % 3), name=f"gen{i:02d}")
        specs.append(str(gen.write_spec(data, folder / "gen" / f"gen{i:02d}.yaml")))
    assert len(specs) == 20
    return folder, specs


def tree(folder: Path) -> dict[str, bytes]:
    """Every file under `folder` by relative path (a report too: it holds no time)."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def untimed(text: str, *renames: tuple[str, str]) -> str:
    """Output text without its timings, with folder names made the same."""
    for a, b in renames:
        text = text.replace(a, b)
    return re.sub(r"\(\d+\.\d\d s\)", "(T s)", text)


def job_lines(stderr: str) -> list[dict]:
    """The per-job progress records of a `--format json` batch."""
    records = [json.loads(line) for line in stderr.splitlines() if line.startswith("{")]
    return [r for r in records if r.get("event") == "job"]


def test_every_process_listens_on_127_0_0_1_only(cluster):
    import psutil

    listeners = {}
    for proc in cluster.procs:
        for p in [psutil.Process(proc.pid), *psutil.Process(proc.pid).children(recursive=True)]:
            conns = p.net_connections(kind="inet")
            listeners[p.pid] = [c.laddr for c in conns if c.status == psutil.CONN_LISTEN]
    serving = {pid: addrs for pid, addrs in listeners.items() if addrs}
    assert len(serving) >= 4, listeners  # the scheduler, the nanny, two workers
    assert all(a.ip == LOCAL for addrs in serving.values() for a in addrs), serving


def test_compile_on_the_cluster_gives_the_bytes_of_a_local_run(cluster, work):
    folder, specs = work
    runs = {}
    for name, extra in (("local", ("-j", "1")), ("cluster", ("--scheduler", cluster.address))):
        (folder / f"out_{name}").mkdir()
        runs[name] = run_rigc(
            "compile", *specs, "--out-dir", f"out_{name}", "--out-format", "usda,obj,glb",
            "--depfile", f"{name}.d", *extra, cwd=folder, timeout=RUN_TIMEOUT,
        )  # fmt: skip
        assert runs[name].returncode == 0, runs[name].stderr
    local, remote = tree(folder / "out_local"), tree(folder / "out_cluster")
    assert len(local) == 80 and local == remote  # usda, obj, mtl, glb per spec
    depfile = (folder / "local.d").read_text()
    assert "examples/meshes/hand.obj" in depfile
    assert (folder / "cluster.d").read_text() == depfile.replace("out_local", "out_cluster")
    assert untimed(runs["cluster"].stderr) == untimed(runs["local"].stderr, ("out_local", "out_cluster"))


def test_a_spec_with_absolute_mesh_paths_compiles_on_the_cluster_as_it_does_here(cluster, work, tmp_path):
    """The worker reads the copies the client shipped (it looked at its own /abs/path: outside
    the mirrored asset root, or missing on another machine); messages name the client's paths."""
    folder, _ = work
    text = (folder / "examples" / "obj_parts.yaml").read_text()
    meshes = folder / "examples" / "meshes"
    spec = tmp_path / "absmesh.yaml"
    spec.write_text(text.replace("file: meshes/", f"file: {meshes}/"))
    assert f"file: {meshes}/" in spec.read_text()
    out = {}
    for name, extra in (("local", ("-j", "1")), ("cluster", ("--scheduler", cluster.address))):
        (tmp_path / name).mkdir()
        run = run_rigc(
            "compile", str(spec), str(folder / "examples" / "snake.yaml"), "--root", "/",
            "--out-dir", str(tmp_path / name), *extra, cwd=tmp_path, timeout=RUN_TIMEOUT,
        )  # fmt: skip
        assert run.returncode == 0, run.stderr
        out[name] = tree(tmp_path / name)
    assert out["local"] == out["cluster"] and len(out["local"]) == 2
    missing = tmp_path / "missing.yaml"
    missing.write_text(text.replace("file: meshes/", "file: /nowhere/meshes/"))
    runs = [
        run_rigc("validate", str(missing), cwd=tmp_path),
        run_rigc("compile", str(missing), str(spec), "--out-dir", str(tmp_path / "cluster"),
                 "--scheduler", cluster.address, cwd=tmp_path, timeout=RUN_TIMEOUT),
    ]  # fmt: skip
    assert all(r.returncode == 2 for r in runs)
    said = [line for line in runs[1].stderr.splitlines() if "does not exist" in line]
    assert said and all("looked for /nowhere/meshes/" in line and "rigc-job" not in line for line in said), (
        said
    )


def test_invalid_specs_fail_alike_with_the_same_messages_and_no_stale_output(cluster, work, tmp_path):
    folder, specs = work
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "rigc: 1\nname: bad\nskeleton:\n  - {name: a}\nparts:\n  - {bone: zz, sphere: {radius: 1}}\n"
    )
    missing = folder / "examples" / "missing_mesh.yaml"
    missing.write_text(
        "rigc: 1\nname: m\nskeleton:\n  - {name: a}\nparts:\n  - {bone: a, mesh: {file: meshes/nope.obj}}\n"
    )
    batch = [str(bad), "examples/missing_mesh.yaml", specs[0], specs[-1]]
    runs = {}
    try:
        for name, extra in (("local", ("-j", "1")), ("cluster", ("--scheduler", cluster.address))):
            out = tmp_path / f"out_{name}"
            out.mkdir()
            (out / "bad.usda").write_text("stale")  # a failed compile removes its stale output
            runs[name] = run_rigc(
                "compile",
                *batch,
                "--out-dir",
                out,
                "--format",
                "json",
                *extra,
                cwd=folder,
                timeout=RUN_TIMEOUT,
            )
            assert runs[name].returncode == 2, runs[name].stderr
            assert not (out / "bad.usda").exists()
    finally:
        missing.unlink()
    assert tree(tmp_path / "out_local") == tree(tmp_path / "out_cluster")
    assert len(tree(tmp_path / "out_local")) == 2
    diagnostics = {
        n: [
            untimed(ln, ("out_local", "out_cluster"))
            for ln in r.stderr.splitlines()
            if '"event": "job"' not in ln
        ]
        for n, r in runs.items()
    }
    assert diagnostics["cluster"] == diagnostics["local"]
    (record,) = [json.loads(line) for line in diagnostics["cluster"] if f'"{bad}"' in line]
    assert record["message"] == "part #1: bone 'zz' is not a joint"
    (looked,) = [json.loads(line) for line in diagnostics["cluster"] if "nope.obj" in line]
    assert f"(looked for {folder}/examples/meshes/nope.obj)" in looked["message"]  # the client's path
    jobs = job_lines(runs["cluster"].stderr)
    assert sorted(j["spec"] for j in jobs) == sorted(batch)
    assert all(j["worker"].startswith(f"{LOCAL}:") for j in jobs)
    assert sorted(j["code"] for j in jobs) == [0, 0, 2, 2]
    local_jobs = job_lines(runs["local"].stderr)  # a local batch writes the same records
    assert sorted(j["spec"] for j in local_jobs) == sorted(batch) and {j["worker"] for j in local_jobs} == {
        "local"
    }


def test_check_and_update_on_the_cluster_give_the_goldens_reports_and_junit_of_a_local_run(cluster, work):
    """Both runs use the same folder names (g, r, check.xml), one after the other, so their
    texts and files must match exactly, timings aside."""
    folder, specs = work
    where = {"local": ("-j", "2"), "cluster": ("--scheduler", cluster.address)}
    updates = {}
    for name, extra in where.items():  # --update writes the goldens: g/<spec stem>/
        updates[name] = run_rigc("check", *specs, "--golden", "g", "--update", *CHECK_ARGS, *extra, cwd=folder,
                                 timeout=RUN_TIMEOUT)  # fmt: skip
        assert updates[name].returncode == 0, updates[name].stderr
        (folder / "g").rename(folder / f"g_{name}")
        bench_batch_perturb(folder / f"g_{name}" / "biped" / "walk-front.png")  # a mismatch
        (folder / f"g_{name}" / "gen03" / "walk-front.png").unlink()  # a missing golden
    assert updates["cluster"].stdout == updates["local"].stdout
    goldens = tree(folder / "g_local")
    assert len(goldens) > 40 and goldens == tree(folder / "g_cluster")
    runs, outputs = {}, {}
    for name, extra in where.items():
        (folder / f"g_{name}").rename(folder / "g")
        runs[name] = run_rigc("check", *specs, "--golden", "g", "--report", "r", "--junit", "check.xml",
                              *CHECK_ARGS, *extra, cwd=folder, timeout=RUN_TIMEOUT)  # fmt: skip
        assert runs[name].returncode == 1, runs[name].stderr
        outputs[name] = {"report": tree(folder / "r"), "junit": (folder / "check.xml").read_text()}
        shutil.rmtree(folder / "r")
        (folder / "g").rename(folder / f"g_{name}")
    assert runs["cluster"].stdout == runs["local"].stdout
    assert "FAIL  walk: images differ: front (" in runs["cluster"].stdout
    assert untimed(runs["cluster"].stderr) == untimed(runs["local"].stderr)
    assert outputs["cluster"] == outputs["local"]
    assert outputs["cluster"]["junit"].count("<failure") == 2
    assert {"biped/index.html", "biped/walk-front.diff.png", "gen03/index.html"} <= set(
        outputs["local"]["report"]
    )


def bench_batch_perturb(path: Path) -> None:
    """Paint a magenta block into a PNG golden."""
    import numpy as np
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    pixels = buf.get_pixels(oiio.UINT8)
    h, w = pixels.shape[:2]
    pixels[h // 3 : h // 2, w // 3 : w // 2] = np.array([255, 0, 255, 255], dtype=np.uint8)[: pixels.shape[2]]
    out = oiio.ImageBuf(oiio.ImageSpec(w, h, pixels.shape[2], oiio.UINT8))
    out.set_pixels(oiio.ROI(0, w, 0, h), pixels)
    assert out.write(str(path))


def test_a_worker_killed_during_the_batch_loses_nothing(cluster, tmp_path):
    cluster.wait_for_workers(2)
    specs = []
    for i in range(12):  # a few hundred milliseconds each, so the kill lands in a job
        specs.append(str(tmp_path / f"c{i:02d}.yaml"))
        Path(specs[-1]).write_text(bench_batch.spec_text(i))
    for name in ("local", "cluster"):
        (tmp_path / name).mkdir()
    local = run_rigc("compile", *specs, "--out-dir", tmp_path / "local", "-j", "2", "-q", timeout=RUN_TIMEOUT)
    assert local.returncode == 0, local.stderr
    cmd = [*RIGC, "compile", *specs, "--out-dir", str(tmp_path / "cluster"), "--scheduler", cluster.address]
    proc = subprocess.Popen([*cmd, "--format", "json"], stderr=subprocess.PIPE, text=True)
    try:
        ready, _, _ = io_select.select([proc.stderr], [], [], RUN_TIMEOUT)
        assert ready, "no job finished"
        lines = [proc.stderr.readline()]  # the first job is done: the workers are busy
        busy = {w: keys for w, keys in cluster.client.processing().items() if keys}
        assert busy, "no job was running"
        victim = sorted(busy)[0]
        pid = cluster.client.run(os.getpid, workers=[victim])[victim]
        os.kill(pid, signal.SIGKILL)
        _, rest = proc.communicate(timeout=RUN_TIMEOUT)
    finally:
        proc.kill()
    err = "".join(lines) + rest
    assert proc.returncode == 0, err
    jobs = job_lines(err)
    assert sorted(j["spec"] for j in jobs) == specs, err  # each once, none lost
    assert {j["code"] for j in jobs} == {0}, err
    assert tree(tmp_path / "cluster") == tree(tmp_path / "local") and len(tree(tmp_path / "local")) == 12


def test_a_spec_that_crashes_its_worker_is_that_specs_failure(cluster, work, tmp_path):
    cluster.wait_for_workers(2)
    folder, specs = work
    crash = tmp_path / "crash.yaml"
    crash.write_text("# rigc-test: crash the worker\n" + Path(specs[-1]).read_text())
    batch = [specs[-3], str(crash), specs[-2], specs[-1]]
    (tmp_path / "out").mkdir()
    res = run_rigc("compile", *batch, "--out-dir", tmp_path / "out", "--scheduler", cluster.address,
                   timeout=RUN_TIMEOUT)  # fmt: skip
    assert res.returncode == EXIT_BUG, res.stderr
    (message,) = [line for line in res.stderr.splitlines() if line.startswith("error:")]
    assert message.startswith(f"error: {crash}: every Dask worker that ran this spec's job died")
    assert "it was not compiled" in message and "Traceback" not in res.stderr
    assert sorted(tree(tmp_path / "out")) == sorted(f"{Path(s).stem}.usda" for s in batch if s != str(crash))
    assert len(re.findall(r"^rigc: gen\d\d: ", res.stderr, re.M)) == 3
    cluster.wait_for_workers(2)  # the nanny restarts them


def test_shard_runs_only_its_specs_with_and_without_the_cluster(cluster, work, tmp_path):
    folder, specs = work
    parts = {}
    for k in (1, 2):
        out = tmp_path / f"s{k}"
        out.mkdir()
        res = run_rigc("compile", *specs, "--out-dir", out, "--shard", f"{k}/2", "--depfile", out / "deps.d",
                       "-q", cwd=folder, timeout=RUN_TIMEOUT)  # fmt: skip
        assert res.returncode == 0, res.stderr
        parts[k] = {p.stem for p in out.glob("*.usda")}
        first_deps = [
            line.split(": ")[1].split()[0]
            for line in (out / "deps.d").read_text().splitlines()
            if ".usda:" in line
        ]
        assert sorted(first_deps) == sorted(str(Path(s).relative_to(folder)) if os.path.isabs(s) else s
                                            for s in specs if shard_of(s, 2) == k)  # fmt: skip
    assert sum(map(len, parts.values())) == 20 and set().union(*parts.values()) == {
        Path(s).stem for s in specs
    }
    (tmp_path / "c2").mkdir()
    res = run_rigc("compile", *specs, "--out-dir", tmp_path / "c2", "--shard", "2/2", "--scheduler",
                   cluster.address, "-q", cwd=folder, timeout=RUN_TIMEOUT)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert tree(tmp_path / "c2") == {n: d for n, d in tree(tmp_path / "s2").items() if n != "deps.d"}
    junit = tmp_path / "shard.xml"
    res = run_rigc("check", *specs, "--golden", tmp_path / "g", "--shard", "1/2", "--junit", junit, "--update",
                   *CHECK_ARGS, "-q", cwd=folder, timeout=RUN_TIMEOUT)  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert {p.name for p in (tmp_path / "g").iterdir()} == parts[1]  # DIR/<stem>/ as in the whole batch
    assert junit.read_text().count("<testsuite ") == len(parts[1])  # a JUnit report per shard


def test_shards_partition_any_batch_and_never_move_a_spec():
    specs = [f"rigs/character_{i:03d}.yaml" for i in range(40)] + ["examples/biped.yaml", "/abs/x.yaml"]
    for n in range(1, 6):
        shards = [select(specs, (k, n), str) for k in range(1, n + 1)]
        assert sorted(s for shard in shards for s in shard) == sorted(specs)  # cover, disjoint
        assert all(shards) or n > len(specs)
        grown = [*specs, *(f"new/{i}.yaml" for i in range(10))]
        for k, shard in enumerate(shards, 1):
            assert [s for s in select(grown, (k, n), str) if s in specs] == shard  # nothing moved
    # the hash is sha256 of the path as given, so every machine and Python version agrees
    assert [shard_of("examples/biped.yaml", n) for n in range(1, 6)] == [1, 2, 1, 2, 2]
    assert [shard_of("rigs/character_007.yaml", n) for n in range(1, 6)] == [1, 2, 1, 2, 3]
    digest = int.from_bytes(hashlib.sha256(b"rigs/character_007.yaml").digest()[:8], "big")
    assert [digest % n + 1 for n in range(1, 6)] == [1, 2, 1, 2, 3]


def test_a_bad_shard_is_a_usage_error(tmp_path):
    for bad in ("0/3", "4/3", "3", "a/b", "1/0", "-1/2", "1/2/3"):
        with pytest.raises(UsageError, match=rf"^rigc compile: --shard '{bad}' is not K/N with 1 <= K <= N"):
            parse_shard(bad, "compile")
    res = run_rigc(
        "compile", ROOT / "examples" / "biped.yaml", "--out-dir", tmp_path, "--shard", "4/3", timeout=60
    )
    assert res.returncode == 2 and not list(tmp_path.iterdir())
    assert (
        res.stderr
        == "error: rigc compile: --shard '4/3' is not K/N with 1 <= K <= N (e.g. --shard 2/4: the second of 4 shards)\n"
    )


def test_a_bad_scheduler_address_is_a_usage_error(tmp_path):
    res = run_rigc("check", ROOT / "examples" / "biped.yaml", "--golden", tmp_path, "--scheduler", "localhost",
                   timeout=60)  # fmt: skip
    assert res.returncode == 2 and "is not a Dask scheduler address; use tcp://HOST:PORT" in res.stderr


def test_a_worker_with_another_rigc_version_is_refused_before_any_job(tmp_path):
    other = start_cluster(tmp_path, 1, env={"RIGC_TEST_FAKE_VERSION": "9.9.9"})
    try:
        (tmp_path / "out").mkdir()
        res = run_rigc("compile", ROOT / "examples" / "biped.yaml", ROOT / "examples" / "snake.yaml",
                       "--out-dir", tmp_path / "out", "--scheduler", other.address, timeout=RUN_TIMEOUT)  # fmt: skip
        assert other.client.run_on_scheduler(lambda dask_scheduler: len(dask_scheduler.tasks)) == 0
    finally:
        other.stop()
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (line,) = res.stderr.splitlines()
    assert line.startswith(f"error: rigc compile: the Dask cluster at {other.address} runs other versions")
    assert re.search(r"worker tcp://127\.0\.0\.1:\d+ has rigc 9\.9\.9 \(here 0\.1\.0\)", line)
    assert line.endswith("no job was run") and not list((tmp_path / "out").iterdir())


def test_only_the_cluster_module_imports_dask(tmp_path):
    assert modules_importing("dask", "distributed") == {"rigc/ci/cluster.py"}
    call = ["compile", "-q", str(ROOT / "examples" / "robot_arm.yaml"), "-o", str(tmp_path / "a.obj")]
    assert loaded_after([call], ("dask", "distributed")) == []


def test_progress_shows_done_failed_running_and_workers_on_a_terminal_and_json_lines(monkeypatch):
    import io

    from rigc.ci.batch import JobResult, Progress

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    for fmt in ("text", "json"):
        err = Terminal()
        monkeypatch.setattr(sys, "stderr", err)
        progress = Progress(3, quiet=False, fmt=fmt)
        progress.running = 2
        progress.finished("rigs/x.yaml", JobResult(0), "127.0.0.1:4001", 0.25)
        progress.running = 1
        progress.finished("rigs/y.yaml", JobResult(2), "127.0.0.1:4002", 0.5)
        progress.finish()
        if fmt == "text":
            assert err.getvalue().split("\r\x1b[K") == [
                "",
                "[1/3] x.yaml  (failed 0, running 2)",
                "[2/3] y.yaml  (failed 1, running 1) | 127.0.0.1:4001 1, 127.0.0.1:4002 1",
                "",
            ]
        else:  # no terminal line: one JSON object per job
            first, second = map(json.loads, err.getvalue().splitlines())
            assert first == {"event": "job", "spec": "rigs/x.yaml", "code": 0, "worker": "127.0.0.1:4001",
                             "seconds": 0.25, "done": 1, "total": 3}  # fmt: skip
            assert second["code"] == 2 and second["done"] == 2
    quiet = Terminal()
    monkeypatch.setattr(sys, "stderr", quiet)
    progress = Progress(3, quiet=True, fmt="json")
    progress.finished("rigs/x.yaml", JobResult(0), "local", 0.1)
    progress.finish()
    assert quiet.getvalue() == ""


@dataclass(frozen=True)
class _Job:
    spec: str
    out: str


def test_the_sandbox_mirrors_paths_and_returns_what_a_job_wrote_removed_or_left(tmp_path, monkeypatch):
    """In-process: the job sees the client's relative paths, absolute ones under the mirror,
    and its messages come back naming the client's files."""
    from rigc.ci import sandbox
    from rigc.ci.batch import JobResult

    monkeypatch.chdir(tmp_path)
    (tmp_path / "in.yaml").write_text("spec")
    out = tmp_path / "out" / "a.usda"
    out.parent.mkdir()
    bundle = sandbox.Bundle(("in.yaml",), (str(out),))

    def writes(job: _Job) -> JobResult:
        assert Path(job.spec).read_text() == "spec" and Path(job.out).read_text().startswith(
            "rigc: a stand-in"
        )
        assert job.out != str(out) and job.out.endswith(str(out))  # under the mirror
        Path(job.out).write_text("new")
        return JobResult(0, f"wrote {job.out} from {Path(job.spec).absolute()}\n")

    def fails(job: _Job) -> JobResult:
        Path(job.out).unlink()  # what a failed compile does to its stale output
        return JobResult(2, f"{job.spec}:1:1: error: bad\n")

    def crashes(job: _Job) -> JobResult:
        raise RuntimeError("a bug")

    job = _Job("in.yaml", str(out))
    out.write_text("old")
    done = sandbox.execute(writes, job, sandbox.pack(bundle), "w")
    assert done.result.stderr == f"wrote {out} from {tmp_path / 'in.yaml'}\n"
    assert done.written == {str(out): b"new"} and done.removed == ()
    sandbox.land(done)
    assert out.read_text() == "new"
    bug = sandbox.execute(crashes, job, sandbox.pack(bundle), "w")
    assert bug.result.code == EXIT_BUG and "RuntimeError: a bug" in bug.result.stderr
    assert bug.written == {} and bug.removed == ()  # the client's output stays, as in a local run
    failed = sandbox.execute(fails, job, sandbox.pack(bundle), "w")
    assert failed.result.stderr == "in.yaml:1:1: error: bad\n" and failed.removed == (str(out),)
    sandbox.land(failed)
    assert not out.exists() and os.getcwd() == str(tmp_path)
