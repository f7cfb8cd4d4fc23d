"""One path from spec to rig, for every command and the viewer: spec in, compiled rig or
diagnostics out.

`build` runs the front end (`load_rig`) and the compiler (`compile_rig`) and turns a bad spec
into its diagnostics. Every caller treats the three outcomes alike: a compiled rig (with its
warnings), an invalid spec (its diagnostics, exit 2), or a bug. A bug is an exception that is
not a SpecError: it propagates with its traceback (a command exits non-zero; a batch reports
EXIT_BUG for that spec), unless the caller keeps serving and asks for it as text
(`catch_bugs=True`: `rigc view` shows it in the page and on the terminal and keeps the last
good rig).
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rigc.compiler import CompiledRig, compile_rig
from rigc.diagnostics import Diagnostic, SpecError, UsageError
from rigc.frontend import load_rig, spec_name
from rigc.model import Rig


@dataclass(frozen=True)
class Built:
    """One attempt at a spec: the compiled rig, or what stopped it; and how long it took."""

    spec: str  # the spec path as given
    name: str | None  # the rig's name; for a failed spec, its `name` if that much could be read
    compiled: CompiledRig | None  # None: invalid spec (see diagnostics) or a bug (see bug)
    diagnostics: tuple[Diagnostic, ...]  # the errors of an invalid spec, else the warnings
    seconds: float
    bug: str | None = None  # the traceback of an unexpected error (only with catch_bugs=True)

    @property
    def ok(self) -> bool:
        return self.compiled is not None

    @property
    def rig(self) -> Rig | None:
        return self.compiled.rig if self.compiled is not None else None

    def require(self) -> CompiledRig:
        """The compiled rig, or the SpecError of its diagnostics (for single-spec commands,
        whose CLI prints them and exits 2)."""
        if self.compiled is None:
            raise SpecError(self.diagnostics)
        return self.compiled


def build(
    spec: str | Path,
    root: str | Path | None = None,
    *,
    check: Callable[[Rig], None] | None = None,
    catch_bugs: bool = False,
    source: bytes | None = None,
) -> Built:
    """Load, validate and compile `spec` (mesh files under `root`, default the spec's folder).

    `check(rig)` runs between the front end and the compiler, for what a command must refuse
    before paying for a compile (an unknown `--pose`); its UsageError or SpecError propagates or
    is reported like the front end's own. `source`: the spec's content as an editor holds it
    (rigc view's edits before a save), compiled instead of the file's.
    """
    start = time.perf_counter()
    shown = str(spec)
    try:
        rig = load_rig(spec, root=root, source=source)
        if check is not None:
            check(rig)
        compiled = compile_rig(rig)
    except SpecError as exc:
        return Built(shown, spec_name(spec), None, tuple(exc.diagnostics), time.perf_counter() - start)
    except UsageError:
        raise
    except Exception:
        if not catch_bugs:
            raise
        return Built(shown, spec_name(spec), None, (), time.perf_counter() - start, traceback.format_exc())
    return Built(shown, rig.name, compiled, compiled.warnings, time.perf_counter() - start)
