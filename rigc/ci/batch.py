"""Running one job per spec, in parallel processes, for batch commands (`compile`, `check`).

Results come back in spec order whatever order the workers finish in, so output and exit codes
are deterministic. One spec's failure never stops the others; the command's exit code is the
worst one. A progress line is shown only on a terminal.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

from rigc.atomic import abandon_staged
from rigc.diagnostics import EXIT_BUG, EXIT_INTERRUPTED

Payload = TypeVar("Payload")


@dataclass(frozen=True)
class JobResult(Generic[Payload]):
    """What a worker reports back: an exit code, its text for stdout and stderr (printed by the
    parent in spec order), and what the command does with the result next (a depfile rule, the
    JUnit cases), or None."""

    code: int
    stderr: str = ""
    stdout: str = ""
    payload: Payload | None = None


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def guarded(fn: Callable[[Any], JobResult], job: Any) -> JobResult:
    """fn(job), or a bug report: its traceback and EXIT_BUG, so the other specs go on."""
    try:
        return fn(job)
    except Exception:  # a bug: report it with its traceback, keep the other specs going
        return JobResult(EXIT_BUG, traceback.format_exc())


def _timed(fn: Callable[[Any], JobResult], job: Any) -> tuple[JobResult, float]:
    start = time.perf_counter()
    return guarded(fn, job), time.perf_counter() - start


class Progress:
    """A batch's progress, for people and for machines; nothing for a single job or --quiet.

    On a terminal: one line, `[done/total] SPEC  (failed F, running R) | WORKER done ...` (the
    workers of a Dask cluster, when there are several). With `--format json`: one JSON object on
    stderr per finished job (`"event": "job"`, its spec, exit code, worker, seconds), terminal
    or not, so a CI log can follow a long batch.
    """

    def __init__(self, total: int, quiet: bool, fmt: str = "text"):
        self.total = total
        self.json = not quiet and total > 1 and fmt == "json"
        self.enabled = not quiet and total > 1 and not self.json and sys.stderr.isatty()
        self.done = 0
        self.failed = 0
        self.running = 0
        self.per_worker: dict[str, int] = {}

    def update(self, label: str) -> None:
        if self.enabled:
            workers = (
                " | " + ", ".join(f"{w} {n}" for w, n in sorted(self.per_worker.items()))
                if len(self.per_worker) > 1
                else ""
            )
            line = f"[{self.done}/{self.total}] {Path(label).name}  (failed {self.failed}, running {self.running}){workers}"
            sys.stderr.write(f"\r\x1b[K{line}")
            sys.stderr.flush()

    def finished(self, label: str, result: JobResult, worker: str, seconds: float) -> None:
        """One job is done (`label`: its spec as given)."""
        self.done += 1
        self.failed += int(result.code != 0)
        self.per_worker[worker] = self.per_worker.get(worker, 0) + 1
        if self.json:
            import json  # start-up: only `--format json` of a batch needs it

            record = {"event": "job", "spec": label, "code": result.code, "worker": worker}
            record |= {"seconds": round(seconds, 3), "done": self.done, "total": self.total}
            sys.stderr.write(json.dumps(record, sort_keys=True) + "\n")
            sys.stderr.flush()
        self.update(label)

    def finish(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


def _worker_signals() -> None:
    """In a worker: Ctrl-C is the parent's to handle (the terminal sends it to every process
    of the group; a worker interrupted inside pxr's lazy import printed some 140 lines and
    then went on writing its outputs), and SIGTERM from the parent removes the files of the
    outputs under way and ends the worker at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def stop(signum, frame) -> None:
        abandon_staged()
        os._exit(EXIT_INTERRUPTED)

    signal.signal(signal.SIGTERM, stop)


@contextlib.contextmanager
def _sigint_ignored():
    """Ctrl-C ignored for the block (in the main thread; elsewhere signals cannot be set): a
    worker forked here starts with it ignored, so none dies of a Ctrl-C that arrives before its
    initializer has run (the pool broke: a traceback). The parent's own handler is back after."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _result(fut, label: str) -> tuple[JobResult, float]:
    """A finished job's (result, seconds); a worker that died (killed, out of memory) breaks the
    pool, and then this job and every one not done are reported as bugs, one line each."""
    from concurrent.futures.process import BrokenProcessPool

    try:
        return fut.result()
    except BrokenProcessPool:
        message = f"error: {label}: a worker process of this batch died (killed, or out of memory?); this spec was not done\n"
        return JobResult(EXIT_BUG, message), 0.0


def _stop_workers(pool) -> None:
    """Ctrl-C in the parent: no job starts, each running one is stopped (its outputs under way
    removed), and every worker has ended before the command exits, so no output lands later."""
    workers = list(getattr(pool, "_processes", {}).values())  # (the executor's own processes)
    for process in workers:
        with contextlib.suppress(OSError):
            process.terminate()
    pool.shutdown(wait=True, cancel_futures=True)
    for process in workers:
        process.join(timeout=10)


def run_jobs(
    fn: Callable[[Any], JobResult],
    jobs: Sequence[Any],
    labels: Sequence[str],
    workers: int,
    quiet: bool = False,
    fmt: str = "text",
) -> list[JobResult]:
    """Run fn(job) for every job (`labels`: their specs as given); in-process when one worker
    (or one job) suffices."""
    progress = Progress(len(jobs), quiet, fmt)
    results: list[JobResult | None] = [None] * len(jobs)
    if workers <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            progress.running = 1
            progress.update(labels[i])
            if len(jobs) > 1:
                results[i], seconds = _timed(fn, job)
                progress.finished(labels[i], results[i], "local", seconds)
            else:
                results[i] = fn(job)
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        n = min(workers, len(jobs))
        with ProcessPoolExecutor(max_workers=n, initializer=_worker_signals) as pool:
            with _sigint_ignored():  # the workers are forked on submit: none is ever without it
                futures = {pool.submit(_timed, fn, job): i for i, job in enumerate(jobs)}
            progress.running = n
            progress.update(labels[0])
            try:
                for fut in as_completed(futures):
                    i = futures[fut]
                    results[i], seconds = _result(fut, labels[i])
                    progress.running = min(n, len(jobs) - progress.done - 1)
                    progress.finished(labels[i], results[i], "local", seconds)
            except KeyboardInterrupt:
                _stop_workers(pool)
                raise
    progress.finish()
    return [r for r in results if r is not None]
