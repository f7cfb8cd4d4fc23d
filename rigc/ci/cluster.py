"""Batch jobs on a Dask distributed cluster (`--scheduler tcp://HOST:PORT`), the only module
that imports dask (lazily: `rigc --help` must not pay for it).

Every spec is one hermetic job (rigc.ci.sandbox): the client ships the bytes of the files it
reads, a worker runs the same job function as a local run in a private folder, and the client
lands what it wrote. So no shared filesystem is needed and the outputs are the bytes of `-j 1`.

Failures: a worker lost mid-job (killed, out of memory) loses nothing: the scheduler runs the job
again elsewhere, and `retries` re-runs a job whose task raised outside rigc's own guard (a full
disk on one worker). A job that kills every worker it lands on ends as Dask's KilledWorker (after
the scheduler's `distributed.scheduler.allowed-failures`, default 3); a job that merely queued
behind it on a dying worker can be caught too, so every KilledWorker job runs once more, alone,
after the others, and only a second KilledWorker makes it that spec's failure (EXIT_BUG) while
the rest of the batch stands. Client and workers must run the same versions of rigc and the
libraries that shape its output: a mismatch is refused before any job runs (exit 2).

Measured (bench/cluster.py, 200 small rigs of 50 ms, local cluster on a loaded 2-core machine):
about 25 ms of CPU per job over client, scheduler and worker (client 5.6 ms beyond a fixed 0.7 s,
scheduler 4.5 ms, sandbox 2 ms, the rest Dask's worker), so about a tenth of a 0.3 s
100k-triangle compile; one client feeds about 180 jobs a second.
"""

from __future__ import annotations

import itertools
import re
import sys
import traceback
import warnings
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import rigc
from rigc.ci import sandbox
from rigc.ci.batch import JobResult, Progress, default_jobs, run_jobs
from rigc.ci.shard import parse_shard, select
from rigc.diagnostics import EXIT_BUG, EXIT_INVALID, UsageError

# What shapes rigc's output bytes, besides rigc itself and Python.
DISTRIBUTIONS = ("usd-core", "manifold3d", "numpy", "trimesh", "OpenImageIO", "pygltflib", "pyyaml")
RETRIES = 2  # re-runs of a task that raised outside rigc's guard (worker deaths are the scheduler's)
CONNECT_TIMEOUT_S = 10
WORKERS_TIMEOUT_S = 30  # waiting for the first worker to join
WINDOW_PER_THREAD, MIN_WINDOW = 4, 16  # jobs in flight (see _Batch)
_ADDRESS = re.compile(r"^(tcp|tls)://[^\s/:]+:\d+$")


def run_batch(
    fn: Callable[[Any], JobResult],
    jobs: Sequence[Any],
    args: Any,
    command: str,
    bundle: Callable[[Any], sandbox.Bundle],
) -> tuple[list[Any], list[JobResult]]:
    """The jobs of `--shard` (all without it) and fn(job) for each, in spec order: on the
    cluster at `--scheduler`, else in `-j` local processes. A batch command's arguments: `args`
    has shard, scheduler, jobs, quiet and format; `bundle(job)` names the files a job touches
    (for the cluster); every job has a `spec` (the path as given)."""
    shard = parse_shard(args.shard, command)
    check_address(args.scheduler, command)
    jobs = select(jobs, shard, lambda job: job.spec)
    labels = [job.spec for job in jobs]
    if args.scheduler is None:
        workers = args.jobs if args.jobs is not None else default_jobs()
        return jobs, run_jobs(fn, jobs, labels, workers, args.quiet, args.format)
    return jobs, run_on_cluster(fn, jobs, labels, bundle, args.scheduler, command, args.quiet, args.format)


def check_address(address: str | None, command: str) -> None:
    """A usage error unless `address` is a scheduler address, tcp://HOST:PORT (or tls://)."""
    if address is not None and not _ADDRESS.match(address):
        raise UsageError(
            f"rigc {command}: --scheduler '{address}' is not a Dask scheduler address; use tcp://HOST:PORT (what `dask scheduler` prints)"
        )


def versions() -> dict[str, str]:
    """The versions of rigc, Python and the libraries that shape its output, in this process."""
    import importlib.metadata  # start-up: 18 ms (email, zipfile, csv) that only a cluster run needs

    found = {"rigc": rigc.__version__, "python": f"{sys.version_info.major}.{sys.version_info.minor}"}
    for dist in DISTRIBUTIONS:
        try:
            found[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            found[dist] = "not installed"
    return found


def mismatch(expected: dict[str, str], found: dict[str, str]) -> list[str]:
    """'rigc 9.9.9 (here 0.1.0)' per difference."""
    return [
        f"{k} {found.get(k, 'not installed')} (here {v})" for k, v in expected.items() if found.get(k) != v
    ]


def remote_job(fn: Callable[[Any], JobResult], job: Any, packed: sandbox.Packed, expected: dict[str, str]):
    """The task a worker runs: refuses on a version mismatch (a worker that joined after the
    check), else the hermetic job. It never raises: an error outside the job's own guard (the
    sandbox) comes back as text, because an exception that does not pickle would leave the
    client waiting forever (distributed 2026.11)."""
    from distributed import get_worker

    worker = get_worker().address
    try:
        diffs = mismatch(expected, versions())
        if diffs:
            text = f"error: Dask worker {worker} has {', '.join(diffs)}; install the client's versions on every worker\n"
            return sandbox.Returned(JobResult(EXIT_INVALID, text), {}, (), worker, 0.0)
        return sandbox.execute(fn, job, packed, worker)
    except Exception:
        text = f"error: rigc failed on Dask worker {worker}:\n{traceback.format_exc()}"
        return sandbox.Returned(JobResult(EXIT_BUG, text), {}, (), worker, 0.0)


def run_on_cluster(
    fn: Callable[[Any], JobResult],
    jobs: Sequence[Any],
    labels: Sequence[str],
    bundle: Callable[[Any], sandbox.Bundle],
    address: str,
    command: str,
    quiet: bool,
    fmt: str,
) -> list[JobResult]:
    """Run every job on the cluster; land each one's files as it finishes; results in order."""
    client = _connect(address, command)
    try:
        expected = versions()
        _check_versions(client, address, command, expected)
        batch = _Batch(client, fn, jobs, labels, bundle, expected, command, Progress(len(jobs), quiet, fmt))
        killed = batch.run(range(len(jobs)))
        for i in killed:  # alone now, so only a job that kills workers itself fails again
            if batch.run([i]):
                batch.results[i] = JobResult(EXIT_BUG, _killed_message(labels[i], command))
                batch.progress.finished(labels[i], batch.results[i], "-", 0.0)
        batch.progress.finish()
    finally:
        client.close()
    return [r for r in batch.results if r is not None]


class _Batch:
    """Jobs in flight on the cluster, at most WINDOW_PER_THREAD per worker thread (at least
    MIN_WINDOW): enough queued that no worker idles, while the client finds and reads a job's
    files only when it submits it, and the scheduler holds the bytes of a window, not of the
    whole batch (a batch of thousands of checks carries their goldens)."""

    def __init__(self, client, fn, jobs, labels, bundle, expected, command: str, progress: Progress):
        self.client, self.fn, self.jobs, self.labels, self.bundle = client, fn, jobs, labels, bundle
        self.expected, self.command, self.progress = expected, command, progress
        self.results: list[JobResult | None] = [None] * len(jobs)

    def submit(self, i: int):
        import uuid  # start-up: only a cluster run names tasks

        key = f"rigc-{self.command}-{Path(self.labels[i]).name}-{uuid.uuid4().hex[:8]}"
        packed = sandbox.pack(self.bundle(self.jobs[i]))
        with warnings.catch_warnings():  # a job's files are its arguments, large or not
            warnings.filterwarnings("ignore", message=".*large graph.*")
            return self.client.submit(
                remote_job, self.fn, self.jobs[i], packed, self.expected, key=key, retries=RETRIES, pure=False
            )

    def run(self, indices: Iterable[int]) -> list[int]:
        """Run the jobs `indices`, landing and recording each result; returns those that ended
        as KilledWorker (their results stay unset)."""
        from distributed import KilledWorker, as_completed

        todo = iter(indices)
        threads = sum(w["nthreads"] for w in self.client.scheduler_info()["workers"].values())
        window = max(MIN_WINDOW, WINDOW_PER_THREAD * threads)
        futures = {self.submit(i): i for i in itertools.islice(todo, window)}
        pending = as_completed(list(futures), loop=self.client.loop)
        killed = []
        for fut in pending:
            i = futures.pop(fut)
            for j in itertools.islice(todo, 1):
                new = self.submit(j)
                futures[new] = j
                pending.add(new)
            try:
                returned = fut.result()
            except KilledWorker:
                killed.append(i)
                continue
            except Exception as exc:  # raised outside rigc's guard on every try: a bug, this spec's
                text = "".join(traceback.format_exception(exc))
                self.results[i] = JobResult(
                    EXIT_BUG, f"error: {self.labels[i]}: the Dask task failed:\n{text}"
                )
                self.progress.finished(self.labels[i], self.results[i], "-", 0.0)
                continue
            sandbox.land(returned)
            self.results[i] = returned.result
            if self.progress.enabled:
                self.progress.running = sum(len(keys) for keys in self.client.processing().values())
            worker = returned.worker.removeprefix("tcp://")
            self.progress.finished(self.labels[i], returned.result, worker, returned.seconds)
        return killed


def _killed_message(label: str, command: str) -> str:
    verb = {"compile": "compiled", "check": "checked"}.get(command, "run")
    return (
        f"error: {label}: every Dask worker that ran this spec's job died (it was tried on several, then once more alone); "
        f"it was not {verb}. A crash or running out of memory inside rigc: run `rigc {command} {label}` without --scheduler "
        "to see which, or give the workers more memory (`dask worker --memory-limit`)\n"
    )


def _connect(address: str, command: str):
    try:
        from distributed import Client
    except ImportError:
        raise UsageError(
            f"rigc {command}: --scheduler needs Dask distributed on this machine: pip install 'rigc[cluster]'"
        ) from None
    import logging  # start-up: 2 ms that only a cluster run needs

    logging.getLogger("distributed").setLevel(logging.ERROR)  # rigc reports failures itself
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
    except OSError as exc:
        raise UsageError(
            f"rigc {command}: cannot reach the Dask scheduler at {address} ({exc}); start one with `dask scheduler` or check the address"
        ) from None
    try:
        client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
    except TimeoutError:
        client.close()
        raise UsageError(
            f"rigc {command}: no Dask worker joined the scheduler at {address} within {WORKERS_TIMEOUT_S} s; start some with `dask worker {address} --nthreads 1`"
        ) from None
    return client


def _check_versions(client, address: str, command: str, expected: dict[str, str]) -> None:
    """Exit 2 before any job runs if the scheduler or a worker runs other versions."""
    try:
        found = {"scheduler": client.run_on_scheduler(versions)}
        found |= {f"worker {w}": v for w, v in client.run(versions).items()}
    except Exception as exc:  # e.g. rigc missing there: the function does not unpickle
        client.close()
        raise UsageError(
            f"rigc {command}: the Dask cluster at {address} cannot run rigc ({type(exc).__name__}: {exc}); install 'rigc[cluster]' on the scheduler and every worker"
        ) from None
    bad = [(who, mismatch(expected, v)) for who, v in sorted(found.items()) if mismatch(expected, v)]
    if bad:
        who, diffs = bad[0]
        more = f" (and {len(bad) - 1} more Dask processes)" if len(bad) > 1 else ""
        here = ", ".join(f"{k} {v}" for k, v in expected.items())
        client.close()
        raise UsageError(
            f"rigc {command}: the Dask cluster at {address} runs other versions than this machine: {who} has {', '.join(diffs)}{more}; "
            f"install the same versions on every scheduler and worker ({here}); no job was run"
        )
