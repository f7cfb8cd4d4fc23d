"""Live reload: watch the spec and every mesh file it reads, recompile in this process on save.

Polling file signatures (mtime, size, inode) 20 times a second needs no new dependency,
works on every file system, and sees editors that save by writing a new file and renaming it
over the old one. While the spec fails, its folder and the asset root are watched too, so
creating a missing mesh file also triggers a retry. A failed compile keeps the last good rig
on the page and shows the diagnostics, the same PATH:LINE:COL lines as `rigc validate`; a bug in
rigc while recompiling shows its traceback there and on the terminal, and the viewer keeps serving
the last good rig.
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from rigc.compiler import CompiledRig
from rigc.diagnostics import Diagnostic, SpecError, format_diagnostics
from rigc.frontend.mesh_parts import named_mesh_files
from rigc.frontend.yaml_source import load_yaml
from rigc.pipeline import build
from rigc.view.poser import Poser

POLL_SECONDS = 0.05  # a stat() of a few files 20 times a second costs nothing measurable
SETTLE_SECONDS = 0.05  # an empty watched file is waited for this long, up to 50 times, before
# it is compiled: an editor that saves in place truncates first, and the poll that fell between
# truncating and writing flashed "the spec is empty" (a waiting step only then: 0 s otherwise)


def _signature(path: Path) -> tuple[int, int, int] | None:
    try:
        st = os.stat(path)
    except (OSError, ValueError):  # ValueError: a NUL in a `file:` the spec names
        return None
    return (st.st_mtime_ns, st.st_size, st.st_ino)


@dataclass
class FileWatch:
    """Signatures of a set of files; `changed()` says whether any differs since the last call."""

    paths: tuple[Path, ...] = ()
    signatures: dict[Path, tuple[int, int, int] | None] = field(default_factory=dict)

    def watch(self, paths: list[Path]) -> None:
        """Watch these paths from now on; a path already watched keeps its last signature, so a
        save during a recompile is still seen."""
        self.paths = tuple(dict.fromkeys(paths))
        old = self.signatures
        self.signatures = {p: old[p] if p in old else _signature(p) for p in self.paths}

    def changed(self, settle: float = 0.0) -> bool:
        """Whether a watched file changed; with `settle`, a file that is empty now (a save in
        place under way) is first given `settle` seconds at a time to be written, 50 at most."""
        now = {p: _signature(p) for p in self.paths}
        if now == self.signatures:
            return False
        for _ in range(50 if settle > 0.0 else 0):  # only a file that changed to empty is waited for
            emptied = [
                p
                for p, sig in now.items()
                if sig is not None and sig[1] == 0 and sig != self.signatures.get(p)
            ]
            if not any(p.is_file() for p in emptied):
                break
            time.sleep(settle)
            later = {p: _signature(p) for p in self.paths}
            if later == now:
                continue
            now = later
        self.signatures = now
        return True


def watched_files(spec: str, compiled: CompiledRig | None, failing: bool, root: str | None) -> list[Path]:
    """The spec and its mesh files; while failing, also the mesh files the spec names now
    (missing or broken ones among them: fixing or creating one is a change) and the folders a
    missing file would land in."""
    spec_path = Path(spec).absolute()
    files = [spec_path]
    if compiled is not None:
        files += [p.file for p in compiled.rig.parts if p.file is not None]
    if failing:
        files += mesh_files_on_disk(spec_path)
        files += [spec_path.parent, Path(root).absolute() if root else spec_path.parent]
    return files


def mesh_files_on_disk(spec_path: Path) -> list[Path]:
    """The mesh files the spec on disk names (whether they exist or not), as the front end
    resolves a `file:` (relative to the spec's folder); none if its YAML does not load."""
    try:
        data, _ = load_yaml(spec_path, str(spec_path))
    except SpecError:
        return []
    return named_mesh_files(data, spec_path.parent)


class LiveReload:
    """Recompiles the spec when a watched file changes and hands the result to the Poser."""

    def __init__(
        self,
        poser: Poser,
        spec: str,
        root: str | None,
        report: Callable[[str], None],
        quiet: bool = False,
        fmt: str = "text",
    ):
        self.poser, self.spec, self.root, self.report, self.quiet = poser, spec, root, report, quiet
        self.fmt = fmt
        self.watch = FileWatch()
        self.watch.watch(watched_files(spec, poser.compiled, False, root))
        self.last_problems: tuple[Diagnostic, ...] = ()
        self.reloads = 0
        self.settle = SETTLE_SECONDS

    def step(self) -> bool:
        """Reload if something changed since the last step; True if it did."""
        if not self.watch.changed(self.settle):
            return False
        manip = getattr(self.poser, "manip", None)
        if manip is not None:
            manip.reloaded()  # another editor's save replaces the page's text; the page's own does not
        source = manip.source() if manip is not None else None
        result = build(self.spec, self.root, catch_bugs=True, source=source)
        if result.bug is not None:
            self.poser.show_bug(result.bug)
            self.report(result.bug.rstrip("\n"))
            self.report(
                f"rigc: {self.spec}: a bug in rigc stopped the recompile; the page keeps the last good rig"
            )
        elif result.compiled is not None:
            note = f"reloaded {time.strftime('%H:%M:%S')} in {result.seconds:.2f} s"
            self.poser.load(result.compiled, note)
            if not self.quiet:
                self.report(f"rigc: {self.spec}: {note}")
        else:
            self.poser.show_problems(result.diagnostics)
        if result.diagnostics != self.last_problems and result.diagnostics and result.bug is None:
            self.report(format_diagnostics(result.diagnostics, self.fmt))
            if result.compiled is None:
                self.report(f"rigc: {self.spec}: the spec does not compile; the page keeps the last good rig")
        self.last_problems = result.diagnostics
        failing = result.compiled is None
        self.watch.watch(watched_files(self.spec, result.compiled or self.poser.compiled, failing, self.root))
        self.reloads += 1
        return True

    def run(self, poll: float = POLL_SECONDS) -> None:
        """Until KeyboardInterrupt."""
        while True:
            time.sleep(poll)
            try:
                self.step()
            except Exception:  # a bug here must not stop the viewer: say it, keep the last good rig
                trace = traceback.format_exc()
                self.poser.show_bug(trace)
                self.report(trace.rstrip("\n"))
