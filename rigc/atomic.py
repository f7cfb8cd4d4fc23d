"""Atomic output: write to a temporary file in the target's folder, then rename over it.

A failure (or a crash) therefore never leaves a partial file under the output's name. Several
outputs of one command are all written first, then all renamed, so they land together. A
target the file system refuses (a read-only folder, a folder where a file should be) is the
user's to fix: an OutputError (a UsageError: one line, exit 2), never a traceback.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

from rigc.diagnostics import UsageError

if TYPE_CHECKING:  # only called with Paths: importing pathlib would cost `rigc --help` 4 ms
    from pathlib import Path


def temp_path_for(target: Path) -> Path:
    """A hidden sibling of `target` with the same suffix (USD picks its format by extension)."""
    token = f"{os.getpid()}-{os.urandom(4).hex()}"  # (`secrets` would import hashlib: ~5 ms)
    return target.with_name(f".{target.stem}.rigc-tmp-{token}{target.suffix}")


class OutputError(UsageError):
    """An output the file system would not take: 'cannot write <target>: <reason>'."""


def output_error(exc: OSError, shown: str | os.PathLike | None = None) -> OutputError:
    """The OutputError of `exc`, naming `shown` (default: the file the error names)."""
    name = shown if shown is not None else (exc.filename or "output")
    return OutputError(f"cannot write {name}: {exc.strerror or exc}")


@contextlib.contextmanager
def staged_outputs(targets: list[Path]) -> Iterator[list[Path]]:
    """Yield temp paths for `targets`; rename them into place only if the block succeeds.

    On failure, temporaries are removed and so are existing files at the targets (like a
    compiler deleting its output), so a failed build never leaves a stale result behind. An
    OSError of the block's writes or of the renames becomes an OutputError naming the target.
    """
    temps = [temp_path_for(t) for t in targets]
    staged = (*temps, *targets)
    _IN_FLIGHT.update(staged)
    try:
        yield temps
        for tmp, target in zip(temps, targets, strict=True):
            os.replace(tmp, target)
    except BaseException as exc:
        for path in (*temps, *targets):
            with contextlib.suppress(OSError):  # (gone, never made, or not ours to remove)
                path.unlink()
        if isinstance(exc, OSError):
            named = {str(t): str(target) for t, target in zip(temps, targets, strict=True)}
            raise output_error(exc, named.get(str(exc.filename), exc.filename or targets[0])) from None
        raise
    finally:
        _IN_FLIGHT.difference_update(staged)


# The files of the stagings under way in this process (their temporaries and targets): what a
# batch worker told to stop removes before it exits (`abandon_staged`), since it cannot unwind.
_IN_FLIGHT: set = set()


def abandon_staged() -> None:
    """Remove the files of every staging under way (as a failed one does), for a process that
    is about to end without unwinding (a batch worker stopped by Ctrl-C in its parent)."""
    for path in list(_IN_FLIGHT):
        with contextlib.suppress(OSError):
            path.unlink()


def make_folder(path: Path) -> None:
    """`path.mkdir(parents=True, exist_ok=True)`, its OSError an OutputError (e.g. a file there)."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise OutputError(f"cannot make the folder {path}: a file of that name is there") from None
    except OSError as exc:
        raise output_error(exc, path) from None


def write_atomic(target: Path, write: Callable[[Path], None]) -> None:
    """Write one file atomically with `write(temp_path)`."""
    with staged_outputs([target]) as (tmp,):
        write(tmp)


def store_cache_file(target: Path, data: bytes) -> bool:
    """Put a cache entry in place atomically; False (and nothing changed) when the file system
    will not take it. A cache that cannot be written (a read-only folder, a folder where the
    file goes) only means generating again, so unlike an output's, this failure neither
    raises nor removes the entry already there (other processes may be reading it)."""
    tmp = temp_path_for(target)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_bytes(data)
        os.replace(tmp, target)
        return True
    except OSError:
        with contextlib.suppress(OSError):
            tmp.unlink()
        return False


def rewrite_atomic(target: Path, write: Callable[[Path], None]) -> None:
    """Replace a file the user keeps (a spec the viewer saves, a golden image) atomically with
    `write(temp_path)`; unlike an output, a failure (a full disk) leaves it exactly as it was.

    As an editor saves: through a symlink into the file it names (the link stays a link), the
    file's permission bits and (where allowed) owner kept, and a read-only file refused
    (OutputError) rather than replaced behind its mode's back.
    """
    real = type(target)(os.path.realpath(target))  # a Path (see the import note above)
    try:
        info = os.stat(real)
    except FileNotFoundError:
        info = None
    except OSError as exc:
        raise output_error(exc, target) from None
    if info is not None and (not info.st_mode & 0o222 or not os.access(real, os.W_OK)):
        raise OutputError(f"cannot write {target}: it is read-only; make it writable to save into it")
    tmp = temp_path_for(real)
    _IN_FLIGHT.add(tmp)
    try:
        write(tmp)
        if info is not None:
            os.chmod(tmp, info.st_mode & 0o7777)
            with contextlib.suppress(OSError):  # only root may give a file to another owner
                os.chown(tmp, info.st_uid, info.st_gid)
        os.replace(tmp, real)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        if isinstance(exc, OSError):
            raise output_error(exc, target) from None
        raise
    finally:
        _IN_FLIGHT.discard(tmp)


def writable_path(path: Path, what: str) -> None:
    """Refuse, before any work, an output the file system will not take: its folder missing,
    not a folder, or not writable, or a folder in the output's place."""
    folder = path.parent
    try:
        if not folder.exists():
            raise UsageError(f"{what} folder '{folder}' does not exist; create it first")
        if not folder.is_dir():
            raise UsageError(f"{what} folder '{folder}' is not a folder")
        if path.is_dir():
            raise UsageError(f"{what} '{path}' is a folder; name a file")
    except OSError as exc:  # e.g. a name too long for the file system (a rig's 260-letter name)
        raise output_error(exc, path) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise UsageError(f"{what} folder '{folder}' is not writable")
