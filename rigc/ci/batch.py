"""Running one job per spec, in parallel processes, for batch commands (`compile`, `check`).

Results come back in spec order whatever order the workers finish in, so output and exit codes
are deterministic. One spec's failure never stops the others; the command's exit code is the
worst one. A progress line is shown only on a terminal.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from rigc.diagnostics import EXIT_BUG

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


def _guarded(fn: Callable[[Any], JobResult], job: Any) -> JobResult:
    """fn(job), or a bug report: its traceback and EXIT_BUG, so the other specs go on."""
    try:
        return fn(job)
    except Exception:  # a bug: report it with its traceback, keep the other specs going
        return JobResult(EXIT_BUG, traceback.format_exc())


class Progress:
    """`[done/total] current` on one terminal line; silent when stderr is not a terminal."""

    def __init__(self, total: int, quiet: bool):
        self.total = total
        self.enabled = not quiet and total > 1 and sys.stderr.isatty()
        self.done = 0

    def update(self, label: str) -> None:
        if self.enabled:
            sys.stderr.write(f"\r\x1b[K[{self.done}/{self.total}] {label}")
            sys.stderr.flush()

    def finish(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


def run_jobs(
    fn: Callable[[Any], JobResult],
    jobs: Sequence[Any],
    labels: Sequence[str],
    workers: int,
    quiet: bool = False,
) -> list[JobResult]:
    """Run fn(job) for every job; in-process when one worker (or one job) suffices."""
    progress = Progress(len(jobs), quiet)
    results: list[JobResult | None] = [None] * len(jobs)
    if workers <= 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            progress.update(labels[i])
            results[i] = _guarded(fn, job) if len(jobs) > 1 else fn(job)
            progress.done += 1
    else:
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=min(workers, len(jobs))) as pool:
            futures = {pool.submit(_guarded, fn, job): i for i, job in enumerate(jobs)}
            progress.update(labels[0])
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                progress.done += 1
                progress.update(labels[i])
    progress.finish()
    return [r for r in results if r is not None]
