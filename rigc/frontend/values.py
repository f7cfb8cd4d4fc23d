"""Spec values: how a message shows them, and how the model stores them (vectors, scales,
colours, the default palette)."""

from __future__ import annotations

import math
import re
from typing import Any

from rigc.model import Vec3

# A fixed palette (Tableau 10, muted) so default colours are stable across runs and machines.
PALETTE = (
    (0.306, 0.475, 0.655),
    (0.949, 0.557, 0.169),
    (0.882, 0.341, 0.349),
    (0.463, 0.718, 0.698),
    (0.349, 0.631, 0.310),
    (0.929, 0.788, 0.282),
    (0.690, 0.478, 0.631),
    (1.000, 0.616, 0.655),
    (0.612, 0.459, 0.373),
    (0.729, 0.690, 0.675),
)
_HEX_DIGITS = set("0123456789abcdefABCDEF")


def type_name(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def show(value: Any) -> str:
    """A scalar as JSON (strings quoted), shortened to 40 characters; containers by type."""
    import json  # start-up: messages only (json costs ~2 ms to import, a valid spec never needs it)

    text = (
        json.dumps(value) if isinstance(value, (str, int, float, bool)) or value is None else type_name(value)
    )
    return text if len(text) <= 40 else text[:37] + "..."


def got(value: Any) -> str:
    """The value as a message shows it: 'a string "x"', 'a number 5', 'null', 'a list'."""
    if value is None or isinstance(value, (list, dict)):
        return type_name(value)
    return f"{type_name(value)} {show(value)}"


_SEPARATED = re.compile(r"[-+]?[0-9][0-9_]*(\.[0-9_]*)?([eE][-+]?[0-9]+)?")


def number_hint(value: Any) -> str:
    """Why a string that looks like a number is not one (YAML 1.2 core schema), or ''."""
    if isinstance(value, str) and "_" in value and _SEPARATED.fullmatch(value):
        return f" (YAML 1.2 numbers have no digit separators; write {value.replace('_', '')})"
    return ""


def is_number(v: Any) -> bool:
    """A finite YAML number (booleans are not numbers)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def num(v: float) -> str:
    return f"{v:g}"


def vec3(v: Any) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


def scale3(v: Any) -> Vec3:
    """A part's scale: one number for all three axes, or [x, y, z]."""
    return (float(v),) * 3 if isinstance(v, (int, float)) else vec3(v)


def hex_color(text: str) -> Vec3:
    """'#rrggbb' -> (r, g, b) in 0..1; ValueError otherwise."""
    t = text.strip()
    if len(t) != 7 or t[0] != "#" or not set(t[1:]) <= _HEX_DIGITS:
        raise ValueError(f"invalid colour '{text}'; use '#rrggbb'")
    return (int(t[1:3], 16) / 255.0, int(t[3:5], 16) / 255.0, int(t[5:7], 16) / 255.0)


def color(v: Any) -> Vec3:
    """A part's colour as the schema admits it: '#rrggbb' or [r, g, b] in 0..1."""
    return hex_color(v) if isinstance(v, str) else vec3(v)
