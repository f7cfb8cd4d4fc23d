"""Atomic output: write to a temporary file in the target's folder, then rename over it.

A failure (or a crash) therefore never leaves a partial file under the output's name. Several
outputs of one command are all written first, then all renamed, so they land together.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # only called with Paths: importing pathlib would cost `rigc --help` 4 ms
    from pathlib import Path


def temp_path_for(target: Path) -> Path:
    """A hidden sibling of `target` with the same suffix (USD picks its format by extension)."""
    token = f"{os.getpid()}-{os.urandom(4).hex()}"  # (`secrets` would import hashlib: ~5 ms)
    return target.with_name(f".{target.stem}.rigc-tmp-{token}{target.suffix}")


@contextlib.contextmanager
def staged_outputs(targets: list[Path]) -> Iterator[list[Path]]:
    """Yield temp paths for `targets`; rename them into place only if the block succeeds.

    On failure, temporaries are removed and so are existing files at the targets (like a
    compiler deleting its output), so a failed build never leaves a stale result behind.
    """
    temps = [temp_path_for(t) for t in targets]
    try:
        yield temps
        for tmp, target in zip(temps, targets, strict=True):
            os.replace(tmp, target)
    except BaseException:
        for path in (*temps, *targets):
            with contextlib.suppress(FileNotFoundError):
                path.unlink()
        raise


def write_atomic(target: Path, write: Callable[[Path], None]) -> None:
    """Write one file atomically with `write(temp_path)`."""
    with staged_outputs([target]) as (tmp,):
        write(tmp)
