"""`rigc expand SPEC`: the spec with symmetry, repeats and mirrored poses written out.

Prints plain v1 YAML on stdout (no `symmetry`, `repeat` or `mirror_poses`): top-level keys in
the spec's order, one joint or part per line as a flow mapping, each pose's joints one per line.
It validates and compiles to the same bytes as SPEC (tests/test_symmetry.py); mesh paths stay
as written, relative to SPEC's folder, so save the output beside it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

from rigc.commands import options
from rigc.diagnostics import EXIT_OK
from rigc.frontend import load_expanded
from rigc.frontend.spec_edit import comment_text
from rigc.frontend.yaml_source import CORE_SCHEMA

_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_RESOLVES = [re.compile(f"^(?:{pattern})$") for _, pattern, _ in CORE_SCHEMA]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    options.add_common(parser)
    parser.add_argument("spec", metavar="SPEC")
    options.add_root(parser)


def run(args: argparse.Namespace) -> int:
    data = load_expanded(args.spec, root=args.root)
    # The file's name only (as `import urdf` writes its source's): the path as typed made the
    # output differ between `x.yaml`, `./x.yaml` and an absolute path. A comment: a line break
    # in the name would end it (and the rest be YAML).
    name = comment_text(Path(args.spec).name)
    header = f"# {name} with symmetry, repeats and mirrored poses written out (rigc expand)\n"
    sys.stdout.write(header)
    sys.stdout.write(to_yaml(data))
    return EXIT_OK


def to_yaml(data: dict) -> str:
    """The document as block YAML at the top, flow YAML inside each entry."""
    lines = []
    for key, value in data.items():
        if isinstance(value, list):
            lines.append(f"{scalar(key)}:")
            lines.extend(f"  - {flow(item)}" for item in value)
        elif isinstance(value, dict) and value:
            lines.append(f"{scalar(key)}:")
            for name, body in value.items():
                if isinstance(body, dict) and body:
                    lines.append(f"  {scalar(name)}:")
                    lines.extend(f"    {scalar(k)}: {flow(v)}" for k, v in body.items())
                else:
                    lines.append(f"  {scalar(name)}: {flow(body)}")
        else:
            lines.append(f"{scalar(key)}: {flow(value)}")
    return "\n".join(lines) + "\n"


def flow(value: Any) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{scalar(k)}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    return scalar(value)


def scalar(value: Any) -> str:
    """A scalar that reads back as the same value under YAML 1.2's core schema."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)  # floats: shortest round-trip repr ('0.1', '1e-05')
    text = str(value)
    if _PLAIN.fullmatch(text) and not any(r.match(text) for r in _RESOLVES):
        return text
    return json.dumps(text)  # a JSON string is a YAML double-quoted scalar
