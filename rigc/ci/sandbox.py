"""Hermetic jobs: a spec's job runs on a machine that shares no filesystem with the client.

The client packs the bytes of every file the job reads (`pack`); the worker recreates them in a
private temporary folder, mirrored under it at their absolute paths (`/a/b.yaml` as
`TMP/fs/a/b.yaml`), changes into the mirrored working folder and runs the same job function as a
local run (`execute`). Relative paths in the job therefore resolve as they do on the client and
messages name them as the user did; absolute ones are prefixed with the mirror and the prefix is
taken out of every string that comes back (`_unmirror`), so a message or JUnit case names the
client's file. What the job wrote (new or changed files) and removed comes back as bytes, and
the client lands it atomically where a local run would have written it (`land`).

The working folder is per process, so jobs in one worker process run one at a time (a lock);
run workers with one thread each (`dask worker --nthreads 1 --nworkers N`). Measured
(bench/cluster.py): the sandbox costs 2 ms per job on the worker (on /dev/shm, see `_scratch`),
against a 50 ms compile of a small generated rig.
"""

from __future__ import annotations

import _thread  # its Lock is threading's; `threading` itself costs start-up 1.7 ms
import dataclasses
import functools
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rigc.atomic import make_folder, staged_outputs
from rigc.ci.batch import JobResult, guarded
from rigc.diagnostics import SpecError
from rigc.frontend import mesh_parts
from rigc.frontend.yaml_source import load_yaml

_CWD_LOCK = _thread.allocate_lock()  # os.chdir is process-wide
SCRATCH_MIN_FREE = 1 << 30  # bytes free on /dev/shm to put sandboxes there
_STAND_IN = b"rigc: a stand-in for an output that exists on the client\n"


@dataclass(frozen=True)
class Bundle:
    """What a job touches on the client, as paths as given (relative to the working folder or
    absolute): the files it reads, the files it may replace or remove (its outputs: their
    folders must exist, and a failed job removes stale ones), and other folders it expects."""

    inputs: tuple[str, ...]
    outputs: tuple[str, ...] = ()
    folders: tuple[str, ...] = ()


@dataclass(frozen=True)
class Packed:
    """A bundle's bytes, keyed by absolute client path, ready to travel to a worker."""

    cwd: str  # the client's working folder
    files: dict[str, bytes]  # real path -> bytes
    links: tuple[tuple[str, str], ...]  # (path as reached, its real path) for symlinked inputs
    outputs: tuple[str, ...]  # outputs that exist on the client (stand-ins are created)
    folders: tuple[str, ...]

    @property
    def size(self) -> int:
        return sum(len(b) for b in self.files.values())


@dataclass(frozen=True)
class Returned:
    """A job's result as it comes back from a worker, in client paths."""

    result: JobResult
    written: dict[str, bytes]  # absolute client path -> the bytes the job wrote there
    removed: tuple[str, ...]  # absolute client paths the job removed
    worker: str
    seconds: float  # the job on the worker, unpacking and collecting included


def spec_inputs(spec: str) -> list[str]:
    """The spec and every mesh file it names that exists (what a depfile lists), read the way
    the front end resolves them (relative to the spec's folder). A spec whose YAML does not load
    is shipped alone: the worker reports its error exactly as a local run does."""
    path = Path(spec)
    try:
        if b"mesh" not in path.read_bytes():  # no mesh part (a key is spelt out, aliases too):
            return [spec]  # skip the YAML parse, a third of the client's time per job
        data, _ = load_yaml(path.absolute(), spec)
    except (SpecError, OSError):
        return [spec]
    files = [str(f) for f in mesh_parts.named_mesh_files(data, path.parent) if f.is_file()]
    return [spec, *dict.fromkeys(files)]


def folder_files(folder: str) -> list[str]:
    """The regular files directly in `folder` (none if it does not exist), sorted."""
    path = Path(folder)
    return sorted(str(p) for p in path.iterdir() if p.is_file()) if path.is_dir() else []


def pack(bundle: Bundle) -> Packed:
    """Read a bundle's files on the client."""
    files: dict[str, bytes] = {}
    links = []
    for given in dict.fromkeys(bundle.inputs):
        absolute, real = os.path.abspath(given), os.path.realpath(given)
        try:
            files[real] = Path(real).read_bytes()
        except OSError:
            continue  # unreadable here: the worker reports it as a local run would
        if absolute != real:
            links.append((absolute, real))
    outputs = tuple(os.path.abspath(p) for p in bundle.outputs if os.path.isfile(p))
    parents = (os.path.dirname(os.path.abspath(p)) for p in bundle.outputs)
    folders = [os.path.abspath(f) for f in (*bundle.folders, *parents) if os.path.isdir(f)]
    return Packed(os.getcwd(), files, tuple(links), outputs, tuple(dict.fromkeys(folders)))


def execute(fn: Callable[[Any], JobResult], job: Any, packed: Packed, worker: str) -> Returned:
    """Run fn(job) in a private mirror of the client's files; what it wrote comes back."""
    import shutil  # start-up: these two (with zlib, bz2, lzma, random) only a worker needs
    import tempfile

    start = time.perf_counter()
    with _CWD_LOCK:
        tmp = os.path.realpath(tempfile.mkdtemp(prefix="rigc-job-", dir=_scratch()))
        fs = os.path.join(tmp, "fs")
        try:
            _unpack(packed, fs)
            old = os.getcwd()
            os.chdir(fs + packed.cwd)
            mesh_parts.absolute_prefix = fs  # a spec's absolute mesh paths: the shipped copies
            try:
                result = guarded(fn, _mirrored(job, fs))
            finally:
                mesh_parts.absolute_prefix = ""
                os.chdir(old)
            written, removed = _collect(packed, fs)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    return Returned(_unmirror(result, fs), written, removed, worker, time.perf_counter() - start)


@functools.cache
def _scratch() -> str | None:
    """Where sandboxes go: the RAM disk /dev/shm when it has room (1 GiB free) and TMPDIR does
    not say otherwise, else the temporary folder. A sandbox's folders cost a millisecond there
    and 14 ms on this machine's /tmp (rmdir is slow on its disk), a fifth of a small compile."""
    if "TMPDIR" in os.environ or not os.access("/dev/shm", os.W_OK):
        return None
    stat = os.statvfs("/dev/shm")
    return "/dev/shm" if stat.f_bavail * stat.f_frsize >= SCRATCH_MIN_FREE else None


def land(returned: Returned) -> None:
    """Write what a job wrote, atomically and together, exactly where it wrote it; remove what
    it removed."""
    targets = [Path(p) for p in sorted(returned.written)]
    for target in targets:
        make_folder(target.parent)
    with staged_outputs(targets) as temps:
        for target, tmp in zip(targets, temps, strict=True):
            tmp.write_bytes(returned.written[str(target)])
    for path in returned.removed:
        Path(path).unlink(missing_ok=True)


def _unpack(packed: Packed, fs: str) -> None:
    os.makedirs(fs + packed.cwd, exist_ok=True)
    for folder in packed.folders:
        os.makedirs(fs + folder, exist_ok=True)
    for path, data in packed.files.items():
        _write(fs + path, data)
    for path in packed.outputs:
        if path not in packed.files:
            _write(fs + path, _STAND_IN)  # a failed job removes it, so the client does too
    for given, real in packed.links:
        os.makedirs(os.path.dirname(fs + given), exist_ok=True)
        if not os.path.lexists(fs + given):
            os.symlink(fs + real, fs + given)


def _write(path: str, data: bytes) -> None:
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def _collect(packed: Packed, fs: str) -> tuple[dict[str, bytes], tuple[str, ...]]:
    """Files new or changed under the mirror, and the shipped files and stand-ins that are gone.
    A stand-in left as it was (a job that failed with a bug) is no output: the client keeps its
    file, as a local run would."""
    import hashlib  # start-up: 3 ms (OpenSSL) that only a worker needs

    shipped = {path: hashlib.sha256(data).digest() for path, data in packed.files.items()}
    shipped |= {path: hashlib.sha256(_STAND_IN).digest() for path in packed.outputs if path not in shipped}
    written = {}
    for folder, _, names in os.walk(fs):
        for name in names:
            path = os.path.join(folder, name)
            if os.path.islink(path):
                continue
            client = path[len(fs) :]
            data = Path(path).read_bytes()
            if shipped.get(client) != hashlib.sha256(data).digest():
                written[client] = data
    removed = tuple(p for p in shipped if not os.path.exists(fs + p))
    return written, removed


def _mirrored(job: Any, fs: str) -> Any:
    """The job with every absolute path among its fields moved under the mirror."""

    def move(value: Any) -> Any:
        if isinstance(value, str) and os.path.isabs(value):
            return fs + value
        if isinstance(value, tuple) and all(isinstance(v, str) for v in value):
            return tuple(move(v) for v in value)
        return value

    fields = {f.name: move(getattr(job, f.name)) for f in dataclasses.fields(job) if f.init}
    return dataclasses.replace(job, **fields)


def _unmirror(value: Any, fs: str) -> Any:
    """`value` with the mirror's prefix taken out of every string in it, through dataclasses,
    tuples, lists and dicts (the diagnostics' text, depfile rules, JUnit cases)."""
    if isinstance(value, str):  # fs itself is the client's root: `--root /` resolves to it
        return value.replace(fs + os.sep, os.sep).replace(fs, os.sep)
    if isinstance(value, Path):
        return Path(_unmirror(str(value), fs))
    if isinstance(value, tuple):
        return tuple(_unmirror(v, fs) for v in value)
    if isinstance(value, list):
        return [_unmirror(v, fs) for v in value]
    if isinstance(value, dict):
        return {_unmirror(k, fs): _unmirror(v, fs) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: _unmirror(getattr(value, f.name), fs) for f in dataclasses.fields(value) if f.init}
        return dataclasses.replace(value, **fields)
    return value
