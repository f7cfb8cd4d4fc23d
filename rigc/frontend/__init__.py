"""The front end: YAML (with positions) -> JSON Schema -> semantic checks -> the rig model.

`load_rig` is its one entry point. Modules, in the order a spec meets them: `yaml_source`
(safe YAML that remembers lines and columns), `schema` (the JSON Schema and its messages),
`semantics` (every other check, one function per section, and the model), with `meshes` for
mesh parts' files and `bones` for the bone heads and tails the checks need.
"""

from __future__ import annotations

import copy
from pathlib import Path

from rigc.diagnostics import SpecError
from rigc.frontend.context import SpecContext
from rigc.frontend.expand import expand_spec, uses_expansion
from rigc.frontend.schema import check_schema, identifier_pattern
from rigc.frontend.semantics import check_rig
from rigc.frontend.yaml_source import load_yaml, paused_gc
from rigc.model import Rig


@paused_gc()  # the semantic checks add as many small objects again as the YAML load
def load_rig(
    path: str | Path,
    root: str | Path | None = None,
    display_path: str | None = None,
    source: bytes | None = None,
) -> Rig:
    """Parse, validate and model a spec file. Raises SpecError with every diagnostic found.

    `root` is the asset root for mesh files (default: the spec's folder); `display_path` is how
    messages name the spec (default: `path` as given); `source` is the file's content when the
    caller holds edits not yet saved (rigc view), read instead of the file.
    """
    return _load(path, root, display_path, source)[1]


@paused_gc()
def load_expanded(path: str | Path, root: str | Path | None = None, display_path: str | None = None) -> dict:
    """The spec as plain v1 data, with symmetry, repeats and mirrored poses written out, once it
    has passed every check `load_rig` makes (raises SpecError otherwise); `rigc expand` prints it."""
    return _load(path, root, display_path)[0].data


def _load(
    path: str | Path, root: str | Path | None, display_path: str | None, source: bytes | None = None
) -> tuple[SpecContext, Rig]:
    spec_path = Path(path).absolute()
    shown = display_path or str(path)
    data, positions = load_yaml(spec_path, shown, source)
    asset_root = Path(root).absolute() if root is not None else spec_path.parent
    ctx = SpecContext(data, positions, shown, spec_path, asset_root)
    if uses_expansion(data):
        # the fast schema validator writes defaults into what it checks; expand what was written
        written = copy.deepcopy(data)
        check_schema(ctx)
        ctx.data = written
        ctx = expanded_context(ctx)
    else:
        check_schema(ctx)
    rig = check_rig(ctx)
    if ctx.diags:
        raise SpecError(list(dict.fromkeys(ctx.diags)))  # each message once, first order kept
    assert rig is not None
    return ctx, rig


def expanded_context(ctx: SpecContext) -> SpecContext:
    """The context of the spec with symmetry, repeats and mirrored poses written out (its
    diagnostics so far kept); raises SpecError when they cannot be expanded."""
    before = len(ctx.diags)
    expansion = expand_spec(ctx)
    if expansion is None:
        raise SpecError(list(dict.fromkeys(ctx.diags)))
    out = SpecContext(
        expansion.data, expansion.positions, ctx.shown, ctx.spec_path, ctx.asset_root, ctx.diags, ctx.warnings
    )
    out.notes, out.generated, out.written = expansion.notes, expansion.generated, expansion.written
    out.chains = expansion.chains
    out.error_sections = set(ctx.error_sections)  # the schema's and the expansion's errors count too
    out._reported.update((d.line, d.column, d.code) for d in ctx.diags)
    out._expansion_errors.update((d.line, d.column) for d in ctx.diags[before:])
    return out


def spec_name(path: str | Path) -> str | None:
    """The rig's `name` as far as an invalid spec still gives it (the YAML loads and `name` is
    an identifier), else None: what a failed compile's default output ./<name>.usda is called."""
    try:
        data, _ = load_yaml(Path(path).absolute(), str(path))
    except (SpecError, OSError):
        return None
    name = data.get("name") if isinstance(data, dict) else None
    return name if isinstance(name, str) and identifier_pattern().search(name) else None
