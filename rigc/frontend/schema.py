"""The spec's JSON Schema: the file, its digest, two validators, and schema errors as messages.

Validation has two layers. fastjsonschema's validator answers "valid?" ~15x faster than
jsonschema but stops at the first error; only a spec that fails it goes through jsonschema
(imported only then), which reports every error with its path. The validator's Python code is
generated once and cached as bytecode, keyed by the schema's and fastjsonschema's bytes
(`_fast_validator`), so a start-up loads it in ~2 ms instead of generating and compiling it.

Messages are chosen by WHERE IN THE SCHEMA the failing keyword sits (the JSON pointer of its
subschema, e.g. `#/$defs/limit/items`), not by guessing from the instance path or parsing
jsonschema's English: jsonschema hands back the very subschema objects we loaded, so one walk of
the schema maps each of them to its pointer, through `$ref`s too.
"""

from __future__ import annotations

import marshal
import math
import re
import sys
import zlib
from functools import cache
from pathlib import Path
from typing import Any

from rigc.atomic import store_cache_file
from rigc.cache import cache_folder
from rigc.diagnostics import did_you_mean
from rigc.frontend.context import SpecContext
from rigc.frontend.values import got, number_hint, show, type_name

SCHEMA_FILE = "rigc-1.schema.json"


def schema_path() -> Path:
    """The spec's JSON Schema: inside the wheel (rigc/schemas), or the repository's schemas/."""
    package = Path(__file__).resolve().parents[1]
    for candidate in (package / "schemas", package.parent / "schemas"):
        path = candidate / SCHEMA_FILE
        if path.is_file():
            return path
    raise FileNotFoundError(f"{SCHEMA_FILE} not found next to the rigc package")


CODEGEN_REVISION = b"4"  # bump when the way the cached code is made below changes
# The generated module imports these two names from fastjsonschema, whose package import costs
# ~20 ms (it pulls in urllib for remote $refs); validation needs only something to raise.
_EXCEPTIONS_IMPORT = "from fastjsonschema import JsonSchemaValueException, JsonSchemaValuesException\n"
_EXCEPTIONS = """
class JsonSchemaValueException(ValueError):
    def __init__(self, message, value=None, name=None, definition=None, rule=None):
        super().__init__(message)
        self.message, self.value, self.name, self.definition, self.rule = message, value, name, definition, rule


class JsonSchemaValuesException(ValueError):
    def __init__(self, errors):
        super().__init__(errors)
        self.errors = errors
"""


@cache
def _fast_validator() -> tuple[Any, type]:
    """(validate function, the exception it raises) of the schema compiled by fastjsonschema,
    which implements draft-07: our schema uses only keywords that mean the same there as in
    2020-12.

    Generating the code (~50 ms) and compiling it (~20 ms) on every start was most of a small
    rig's load time. The code object is cached (marshal, per interpreter version) together with
    what it was made from: the schema's bytes, fastjsonschema's version file and
    CODEGEN_REVISION; an entry is used only if all three are equal (a CRC of them names the
    file), so a changed schema or library makes a new one. Loading it costs ~2 ms and never
    imports fastjsonschema; an unreadable or unwritable cache only means generating again.
    """
    made_from = (schema_path().read_bytes(), _fastjsonschema_version(), CODEGEN_REVISION)
    name = f"schema-{zlib.crc32(b''.join(made_from)):08x}.{sys.implementation.cache_tag}.marshal"
    cached = Path(cache_folder()) / name
    try:
        *stored_from, code = marshal.loads(cached.read_bytes())
        if tuple(stored_from) != made_from:
            raise ValueError("a different schema or fastjsonschema")
    except (OSError, ValueError, EOFError, TypeError):
        code = compile(_generate_validator_code(made_from[0]), str(schema_path()), "exec")
        store_cache_file(cached, marshal.dumps((*made_from, code)))
    namespace: dict[str, Any] = {"__name__": "rigc_schema_validator"}
    exec(code, namespace)
    return namespace["rigc_validate"], namespace["JsonSchemaValueException"]


def _fastjsonschema_version() -> bytes:
    """The bytes of fastjsonschema's version module, found without importing the package."""
    import importlib.util

    spec = importlib.util.find_spec("fastjsonschema")
    if spec is None or spec.origin is None:
        raise ModuleNotFoundError("fastjsonschema is not installed")
    return (Path(spec.origin).parent / "version.py").read_bytes()


def _generate_validator_code(schema_bytes: bytes) -> str:
    """fastjsonschema's code for the schema, with its exceptions defined in the code itself and
    the root validator bound to `rigc_validate`.

    The generated code names every list item and mapping value it descends into by formatting
    a path with `**locals()` (a dict of all the function's locals, for each skeleton entry,
    part and pose), only for its error messages. rigc asks the fast validator yes or no and
    takes every message from jsonschema, so the names stay unformatted templates: 100k bench
    centipede, the fast validator 4.0 -> 2.3 ms. Its `Decimal` (in every "number" check)
    is bound to float, as nothing but YAML makes the data.
    """
    import json

    import fastjsonschema

    schema = json.loads(schema_bytes)
    schema["$schema"] = "http://json-schema.org/draft-07/schema#"
    code = fastjsonschema.compile_to_code(schema)
    if _EXCEPTIONS_IMPORT in code:
        code = code.replace(_EXCEPTIONS_IMPORT, _EXCEPTIONS, 1)
    code = code.replace(".format(**locals())", "")
    # Spec data comes from YAML, which never makes a decimal.Decimal: the "number" checks need no
    # decimal module (~1 ms to import). Refused if the code does arithmetic with it (multipleOf).
    if "Decimal(" not in code:
        code = code.replace("from decimal import Decimal\n", "Decimal = float\n", 1)
    root = re.search(r"^def (\w+)\(", code, re.MULTILINE)  # the root schema's function comes first
    if root is None:
        raise RuntimeError("fastjsonschema's generated code has no validation function")
    return f"{code}\n\nrigc_validate = {root.group(1)}\n"


def schema_accepts(data: Any) -> bool:
    """True if the spec data is valid under the JSON Schema (fast path)."""
    validate, invalid = _fast_validator()
    try:
        validate(data)
    except invalid:
        return False
    return True


@cache
def _full_validator() -> tuple[Any, dict[int, str]]:
    """(jsonschema validator, JSON pointer of every subschema by object identity)."""
    import json

    import jsonschema

    schema = json.loads(schema_path().read_text(encoding="utf-8"))
    pointers: dict[int, str] = {}

    def walk(node: Any, pointer: str) -> None:
        if isinstance(node, dict):
            pointers[id(node)] = pointer
            for key, child in node.items():
                walk(child, f"{pointer}/{key}")
        elif isinstance(node, list):
            for i, child in enumerate(node):
                walk(child, f"{pointer}/{i}")

    walk(schema, "#")
    return jsonschema.Draft202012Validator(schema), pointers


# What a value at a schema location must look like (type errors; anyOf with no branch of the
# value's type).
EXPECTED = {
    "#/$defs/vec3": "[x, y, z] (three numbers)",
    "#/$defs/part/properties/color": '"#rrggbb" or [r, g, b] in 0..1',
    "#/$defs/part/properties/scale": "a non-zero number or [x, y, z] (negative mirrors)",
    "#/$defs/pose/additionalProperties": "[x, y, z] degrees or {x, y, z, tx, ty, tz, translate}",
    "#/$defs/joint/properties/repeat": "a number of links or {count, scale}",
}
_TYPE_NAMES = {
    "object": "a mapping",
    "array": "a list",
    "number": "a number",
    "string": "a string",
    "integer": "an integer",
    "boolean": "true or false",
}
_COLOR = "#/$defs/part/properties/color"
# (schema location, keyword) -> (code, message). Fields: {what} the thing (joint 'spine' at),
# {value} the value as written, {n} the number of items given.
MESSAGES = {
    ("#/properties/rigc", "const"): (
        "version",
        "unsupported format version {value}; this rigc reads 'rigc: 1'",
    ),
    ("#/properties/skeleton", "minItems"): ("empty", "skeleton is empty; it needs at least one joint"),
    ("#/properties/parts", "minItems"): ("empty", "parts is empty; it needs at least one part"),
    ("#/$defs/limit", "minItems"): ("length", "{what}: expected 2 numbers, got {n}"),
    ("#/$defs/limit", "maxItems"): ("length", "{what}: expected 2 numbers, got {n}"),
    ("#/$defs/slide", "minItems"): ("length", "{what}: expected 2 numbers, got {n}"),
    ("#/$defs/slide", "maxItems"): ("length", "{what}: expected 2 numbers, got {n}"),
    ("#/$defs/part/properties/segments", "minimum"): (
        "segments",
        "{what}: segments must be in 3..512, got {value}",
    ),
    ("#/$defs/part/properties/segments", "maximum"): (
        "segments",
        "{what}: segments must be in 3..512, got {value}",
    ),
    ("#/properties/symmetry/properties/names", "minProperties"): (
        "empty",
        'symmetry.names is empty; give at least one pair of patterns, e.g. {{"*_l": "*_r"}}',
    ),
    ("#/$defs/count", "minimum"): ("repeat-count", "{what}: repeat needs at least 1 link, got {value}"),
    ("#/$defs/nonzero", "not"): (
        "zero-scale",
        "{what} must not be 0; use a positive factor, or a negative one to mirror the part",
    ),
    (f"{_COLOR}/anyOf/0", "pattern"): (
        "color",
        '{what}: invalid colour {value}; use "#rrggbb" or [r, g, b] in 0..1',
    ),
    (f"{_COLOR}/anyOf/1/items", "minimum"): (
        "color",
        "{what}: colour components must be in 0..1, got {value}",
    ),
    (f"{_COLOR}/anyOf/1/items", "maximum"): (
        "color",
        "{what}: colour components must be in 0..1, got {value}",
    ),
}
# Keyword -> (code, message) wherever no location-specific message applies.
DEFAULT_MESSAGES = {
    "minItems": ("length", "{what}: expected 3 numbers, got {n}"),
    "maxItems": ("length", "{what}: expected 3 numbers, got {n}"),
    "exclusiveMinimum": ("not-positive", "{what} must be positive, got {value}"),
    "pattern": (
        "identifier",
        "{what}: {value} is not a valid name; use letters, digits and _, not starting with a digit",
    ),
    "minLength": ("empty", "{what} must not be empty"),
}


def check_schema(ctx: SpecContext) -> None:
    """Append a diagnostic for every schema error of the spec (nothing if it is valid)."""
    if not isinstance(ctx.data, dict):
        ctx.error(
            (),
            "not-mapping",
            f"the top level must be a mapping (rigc: 1, name, skeleton, parts), got {type_name(ctx.data)}",
        )
        return
    if schema_accepts(ctx.data):
        return  # the common case, decided by the compiled fast validator
    validator, pointers = _full_validator()
    errors = sorted(validator.iter_errors(ctx.data), key=lambda e: list(map(str, e.absolute_path)))
    import difflib

    misspelt = set()  # (mapping path, required key) that an unknown key probably misspells
    for err in errors:
        if err.validator == "additionalProperties":
            allowed = list(err.schema.get("properties", {}))
            for key in set(err.instance) - set(allowed):
                close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                misspelt.update((tuple(err.absolute_path), c) for c in close)
    required_done = set()  # jsonschema reports a `required` error per missing key: one pass each
    for err in errors:
        if err.validator != "required":
            _report(ctx, err, pointers)
            continue
        path = tuple(err.absolute_path)
        if path in required_done:
            continue
        required_done.add(path)
        for key in err.validator_value:
            if key not in err.instance and (path, key) not in misspelt:
                # ("unknown key 'raduis'; did you mean 'radius'?" already covers a misspelt one)
                ctx.error(path, "missing-key", f"{ctx.where(path)}: missing required key '{key}'")


def _report(ctx: SpecContext, err: Any, pointers: dict[int, str]) -> None:
    path = tuple(err.absolute_path)
    kind, inst = err.validator, err.instance
    location = pointers.get(id(err.schema), "")
    what = ctx.where(path)
    if (
        kind in ("exclusiveMinimum", "minimum", "maximum")
        and isinstance(inst, float)
        and not math.isfinite(inst)
    ):
        return  # the semantic finiteness check reports it, once
    if kind in ("anyOf", "oneOf") and err.context:
        # The branch whose type matches the value says what is wrong most precisely.
        matching = [e for e in err.context if e.validator != "type" or e.relative_path]
        if matching:
            _report(ctx, min(matching, key=lambda e: (-len(e.absolute_path), str(e.message))), pointers)
        else:
            ctx.error(
                path,
                "type",
                f"{what}: expected {EXPECTED.get(location, 'a different value')}, got {got(inst)}",
            )
        return
    if kind == "additionalProperties":
        allowed = list(err.schema.get("properties", {}))
        for key in sorted(set(inst) - set(allowed)):
            hint = did_you_mean(key, allowed) or (f"; allowed keys: {', '.join(allowed)}" if allowed else "")
            ctx.error((*path, key), "unknown-key", f"unknown key '{key}' in {what}{hint}", at_key=True)
    elif kind == "type":
        expected = EXPECTED.get(location) or _TYPE_NAMES.get(err.validator_value, str(err.validator_value))
        ctx.error(path, "type", f"{what}: expected {expected}, got {got(inst)}{number_hint(inst)}")
    elif kind == "required" and isinstance(inst, dict):  # reached through anyOf (repeat: {scale: 0.9})
        for key in (k for k in err.validator_value if k not in inst):
            ctx.error(path, "missing-key", f"{what}: missing required key '{key}'")
    elif kind == "enum":
        options = [str(o) for o in err.validator_value]
        ctx.error(
            path,
            "enum",
            f"{what}: {show(inst)} is not one of {', '.join(options)}{did_you_mean(inst, options)}",
        )
    elif (location, kind) in MESSAGES or kind in DEFAULT_MESSAGES:
        code, template = MESSAGES.get((location, kind)) or DEFAULT_MESSAGES[kind]
        n = len(inst) if isinstance(inst, (list, str)) else 0
        message = template.format(what=what, value=show(inst), n=n)
        if "propertyNames" in err.schema_path and isinstance(inst, str):
            # a key of a mapping (a pose's name): at that key's line, not at the mapping's start
            ctx.error((*path, inst), code, message, at_key=True)
        else:
            ctx.error(path, code, message)
    else:
        ctx.error(path, kind, f"{what}: {err.message}")


@cache
def identifier_pattern() -> re.Pattern[str]:
    """The schema's rule for names (`$defs/identifier`), for checks made outside the schema."""
    import json

    schema = json.loads(schema_path().read_text(encoding="utf-8"))
    return re.compile(schema["$defs"]["identifier"]["pattern"])
