"""Batches on a Dask cluster: 200 generated specs through `rigc compile --scheduler` on a local
cluster (1, then 2 worker processes) against local processes (`-j 1`, `-j 2`).

Per-job overhead of the cluster = (wall of the cluster run - wall of the local run with as many
processes) / specs, from alternating pairs (median of the pairs' ratios and differences, so
machine noise hits both alike); the client's CPU time per job (pack, submit, land) bounds how
many jobs one client can feed, and with the measured job time gives the projection to N
workers. `LocalCluster` (a `dask scheduler` and `dask worker` processes, all on 127.0.0.1) is
also what tests/test_cluster.py runs.

    .venv/bin/python bench/cluster.py    # prints the Markdown section
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import resource
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import gen  # noqa: E402  (bench/ is not a package)

DASK = Path(sys.executable).parent / "dask"
LOCAL = "127.0.0.1"
N_SPECS = 200
REPEATS = 3


class LocalCluster:
    """A `dask scheduler` and `dask worker` processes over TCP, every socket on 127.0.0.1
    (`--dashboard-address` too: without it the scheduler's HTTP server listens on 0.0.0.0:8787
    even with --no-dashboard). Each process is in its own session, bounded by `timeout`, and
    stopped with its children by `stop()`."""

    LISTEN = ("--host", LOCAL, "--no-dashboard", "--dashboard-address", f"{LOCAL}:0")

    def __init__(self, folder: Path, env: dict[str, str] | None = None, lifetime_s: int = 900):
        from distributed import Client

        self.folder = Path(folder)
        self.env = {**os.environ, **(env or {})}
        self.lifetime_s = lifetime_s
        self.procs: list[subprocess.Popen] = []
        info = self.folder / "scheduler.json"
        try:
            self._spawn("scheduler", *self.LISTEN, "--port", "0", "--scheduler-file", info, env=self.env)
            deadline = time.monotonic() + 60
            while not (info.is_file() and info.stat().st_size):
                assert time.monotonic() < deadline, (self.folder / "scheduler-0.log").read_text()
                time.sleep(0.1)
            time.sleep(0.2)
            self.address: str = json.loads(info.read_text())["address"]
            self.client = Client(self.address, timeout=30, set_as_default=False)
        except BaseException:
            self.stop()
            raise

    def add_workers(
        self, n: int, preload: Path | None = None, env: dict[str, str] | None = None
    ) -> subprocess.Popen:
        """One `dask worker` with n single-threaded worker processes; waits until they joined."""
        want = len(self.client.scheduler_info()["workers"]) + n
        extra = ("--preload", preload) if preload else ()
        proc = self._spawn(
            "worker", self.address, *self.LISTEN, "--nworkers", n, "--nthreads", 1, *extra,
            "--death-timeout", 60, env={**self.env, **(env or {})},
        )  # fmt: skip
        self.wait_for_workers(want)
        return proc

    def wait_for_workers(self, n: int, timeout_s: float = 90) -> None:
        self.client.wait_for_workers(n, timeout=timeout_s)
        deadline = time.monotonic() + timeout_s
        while len(self.client.scheduler_info()["workers"]) < n:
            assert time.monotonic() < deadline, "the workers did not come back"
            time.sleep(0.2)

    def stop_process(self, proc: subprocess.Popen) -> None:
        """Stop one spawned process and its children (a worker's nanny and its workers)."""
        try:
            os.killpg(proc.pid, signal.SIGTERM)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)

    def stop(self) -> None:
        if getattr(self, "client", None) is not None:
            self.client.close()
        for proc in reversed(self.procs):
            self.stop_process(proc)

    def _spawn(self, what: str, *args: object, env: dict[str, str]) -> subprocess.Popen:
        with open(self.folder / f"{what}-{len(self.procs)}.log", "wb") as out:
            cmd = ["timeout", str(self.lifetime_s), str(DASK), what, *map(str, args)]
            proc = subprocess.Popen(cmd, stdout=out, stderr=out, env=env, start_new_session=True)
        self.procs.append(proc)
        return proc


def spec_data(i: int) -> dict:
    """A small generated centipede (10 to 20 joints), a typical spec of a batch."""
    return gen.centipede(2 + i % 3, 14 + 2 * (i % 4), 12 + 2 * (i % 3), name=f"bench{i:03d}")


def _cpu(pids: list[int]) -> float:
    """CPU seconds of the processes still running (a worker the nanny restarted is gone: its
    seconds are lost, which understates the workers' CPU, never crashes the run)."""
    import psutil

    total = 0.0
    for pid in pids:
        with contextlib.suppress(psutil.NoSuchProcess):
            total += sum(psutil.Process(pid).cpu_times()[:2])
    return total


def run_compile(specs: list[Path], out: Path, extra: list[str], scheduler_pid: int | None = None,
                worker_pids: list[int] = ()) -> dict:  # fmt: skip
    """One `rigc compile` of the batch: wall seconds, the client's, the scheduler's and the
    workers' CPU seconds, per-job records, each spec's own compile seconds (its summary line)."""
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "rigc", "compile", *map(str, specs), "--out-dir", str(out), *extra]
    sched_before = _cpu([scheduler_pid]) if scheduler_pid else 0.0
    workers_before = _cpu(list(worker_pids))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    res = subprocess.run([*cmd, "--format", "json"], capture_output=True, text=True, timeout=900, check=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    records = [json.loads(line) for line in res.stderr.splitlines() if line.startswith("{")]
    jobs = [j for j in records if j.get("event") == "job"]
    compile_s = [float(m) for m in re.findall(r"\((\d+\.\d+) s\)$", res.stderr, re.M)]  # in spec order
    own = dict(zip(map(str, specs), compile_s, strict=True))
    sandbox = [j["seconds"] - own[j["spec"]] for j in jobs]
    return {
        "wall": wall,
        "cpu": cpu,
        "sched_cpu": _cpu([scheduler_pid]) - sched_before if scheduler_pid else 0.0,
        "workers_cpu": _cpu(list(worker_pids)) - workers_before,
        "jobs": jobs,
        "compile_s": compile_s,
        "sandbox": sandbox,
    }


def _same_bytes(a: Path, b: Path) -> bool:
    names = sorted(p.name for p in a.iterdir())
    return names == sorted(p.name for p in b.iterdir()) and all(
        (a / n).read_bytes() == (b / n).read_bytes() for n in names
    )


def measure(repeats: int = REPEATS) -> dict:
    with tempfile.TemporaryDirectory(prefix="rigc-bench-cluster-") as tmp:
        root = Path(tmp)
        specs = [gen.write_spec(spec_data(i), root / "specs" / f"s{i:03d}.yaml") for i in range(N_SPECS)]
        cluster = LocalCluster(root)
        import psutil

        (scheduler_pid,) = [p.pid for p in psutil.Process(cluster.procs[0].pid).children()]
        try:
            start = time.perf_counter()
            cluster.add_workers(1)
            start_1 = time.perf_counter() - start
            pairs: dict[int, list[tuple[dict, dict]]] = {1: [], 2: []}
            for n in (1, 2):
                if n == 2:
                    cluster.add_workers(1)
                if n == 1:  # the client's fixed cost (start-up, connect, version check): a batch of one
                    fixed = run_compile(specs[:1], root / "fixed", ["--scheduler", cluster.address])
                for r in range(repeats):  # alternating, so load changes hit both alike
                    local = run_compile(specs, root / f"local{n}_{r}", ["-j", str(n)])
                    workers = list(cluster.client.run(os.getpid).values())
                    remote = run_compile(
                        specs,
                        root / f"cluster{n}_{r}",
                        ["--scheduler", cluster.address],
                        scheduler_pid,
                        workers,
                    )
                    pairs[n].append((local, remote))
            same = all(
                _same_bytes(root / f"local1_{r}", root / f"cluster{n}_{r}")
                for n in (1, 2)
                for r in range(repeats)
            )
        finally:
            cluster.stop()
    return {"pairs": pairs, "same": same, "start_1_worker_s": start_1, "specs": N_SPECS, "repeats": repeats,
            "client_fixed_cpu_s": fixed["cpu"]}  # fmt: skip


def summarize(result: dict) -> dict:
    n_specs = result["specs"]
    rows = {}
    for n, pairs in result["pairs"].items():
        n = int(n)
        rows[n] = {
            "local_wall": statistics.median(lo["wall"] for lo, _ in pairs),
            "cluster_wall": statistics.median(cl["wall"] for _, cl in pairs),
            "ratio": statistics.median(cl["wall"] / lo["wall"] for lo, cl in pairs),
            "overhead_ms": statistics.median((cl["wall"] - lo["wall"]) / n_specs * n for lo, cl in pairs)
            * 1e3,
            "client_cpu_ms": statistics.median(cl["cpu"] / n_specs for _, cl in pairs) * 1e3,
            "client_marginal_ms": statistics.median(
                (cl["cpu"] - result["client_fixed_cpu_s"]) / (n_specs - 1) for _, cl in pairs
            )
            * 1e3,
            "local_cpu_ms": statistics.median(lo["cpu"] / n_specs for lo, _ in pairs) * 1e3,
            "sched_cpu_ms": statistics.median(cl["sched_cpu"] / n_specs for _, cl in pairs) * 1e3,
            "sandbox_ms": statistics.median(x for _, cl in pairs for x in cl["sandbox"]) * 1e3,
            "cpu_overhead_ms": statistics.median(
                (cl["cpu"] + cl["sched_cpu"] + cl["workers_cpu"] - lo["cpu"]) / n_specs for lo, cl in pairs
            )
            * 1e3,
            "compile_ms": statistics.median(s for lo, _ in pairs for s in lo["compile_s"]) * 1e3,
            "job_ms": statistics.median(j["seconds"] for _, cl in pairs for j in cl["jobs"]) * 1e3,
            "workers": len({j["worker"] for _, cl in pairs for j in cl["jobs"]}) / len(pairs),
        }
    return rows


def report(result: dict) -> str:
    rows = summarize(result)
    one, two = rows[1], rows[2]
    n_specs = result["specs"]
    scaling = one["cluster_wall"] / two["cluster_wall"]
    local_scaling = one["local_wall"] / two["local_wall"]
    per_job_s = (one["cluster_wall"]) / n_specs  # one worker: seconds per job, end to end
    feed = 1e3 / one["client_marginal_ms"]  # jobs per second one client can pack, submit and land
    lines = [
        f"{n_specs} generated centipedes (10-20 joints, {one['compile_ms']:.0f} ms median compile each), `rigc compile SPEC... --out-dir`,"
        f" one command per run; a local `dask scheduler` + `dask worker --nthreads 1` processes on 127.0.0.1 (started: 1 worker in"
        f" {result['start_1_worker_s']:.1f} s); {result['repeats']} alternating pairs per row, medians. Same bytes as `-j 1`:"
        f" {'yes' if result['same'] else 'NO'}.",
        "",
        "| processes | local `-j N` wall | `--scheduler`, N workers, wall | cluster / local (median of pair ratios) | wall overhead per job and process | CPU overhead per job (all processes) | sandbox per job (on the worker) | client CPU per job, cluster (local run) | scheduler CPU per job |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n, row in rows.items():
        lines.append(
            f"| {n} | {row['local_wall']:.2f} s | {row['cluster_wall']:.2f} s | {row['ratio']:.2f} | {row['overhead_ms']:.1f} ms"
            f" ({row['overhead_ms'] / row['compile_ms'] * 100:.0f}% of a compile) | {row['cpu_overhead_ms']:.1f} ms"
            f" ({row['cpu_overhead_ms'] / row['compile_ms'] * 100:.0f}%) | {row['sandbox_ms']:.1f} ms |"
            f" {row['client_cpu_ms']:.1f} ms ({row['local_cpu_ms']:.1f} ms) | {row['sched_cpu_ms']:.1f} ms |"
        )
    lines += [
        "",
        "CPU overhead: the CPU seconds of the client, the scheduler and the workers during the cluster run, minus those of the"
        " local run (its process and its workers), per job: what the cluster costs whatever else the machine runs (the wall"
        " overhead also carries the load of other work on this shared machine).",
        "",
        "Sandbox: a job's seconds on the worker minus the compile's own (unpacking the files, changing folder, collecting the"
        " outputs). Client CPU includes the process's start-up and imports, spread over the batch; the local run's is"
        " its parent process only (its workers are children of it and counted too with `-j 2`).",
        "",
        f"Throughput: 1 -> 2 workers {scaling:.2f}x ({n_specs / one['cluster_wall']:.1f} -> {n_specs / two['cluster_wall']:.1f} specs/s);"
        f" local `-j 1` -> `-j 2` {local_scaling:.2f}x. This machine has 2 cores shared by the client, the scheduler and both workers"
        " (and by other work), so 2 workers cannot reach 2x here.",
        "",
        "Projection beyond 2 workers (on paper): every worker on its own core runs a job in about"
        f" {per_job_s * 1e3:.0f} ms end to end, so N workers give about N x {1 / per_job_s:.0f} specs/s until a shared stage saturates."
        f" Per job, the client spends {one['client_marginal_ms']:.1f} ms of CPU beyond its fixed {result['client_fixed_cpu_s']:.1f} s"
        f" (start-up, connecting, the version check), so one client feeds at most about {feed:.0f} specs/s, about"
        f" {feed * per_job_s:.0f} workers' worth of these small specs; the scheduler spends {one['sched_cpu_ms']:.1f} ms per job"
        f" (heartbeats included), a bound of about {1e3 / one['sched_cpu_ms']:.0f} specs/s. A spec that compiles longer (the"
        " biped: ~0.2 s; a 100k-triangle rig: ~0.3 s) costs the client and the scheduler about the same per job, so the"
        " bounds move out in proportion. Past them, split the batch with `--shard K/N` across CI jobs, each its own client.",
    ]
    return "\n".join(lines)


def main() -> str:
    text = report(measure())
    print(text)
    return text


if __name__ == "__main__":
    main()
