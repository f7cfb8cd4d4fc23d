"""YAML 1.2 core-schema scalars (the contract's spec language), not PyYAML's YAML 1.1."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import pytest

from rigc.cli import main
from rigc.frontend import load_rig
from rigc.frontend.yaml_source import load_yaml

# (as written, what it becomes); the table first, then the corners of the core schema.
SCALARS = [
    ("1e-3", 0.001),
    ("-2e-06", -2e-06),
    ("6E2", 600.0),
    (".5", 0.5),
    ("+1", 1),
    ("0x10", 16),
    ("1_000", "1_000"),  # no digit separators in YAML 1.2: a string
    ("yes", "yes"),  # only true/false are booleans
    ("on", "on"),
    ("~", None),
    (".inf", math.inf),
    (".nan", math.nan),
    ("-.inf", -math.inf),
    ("017", 17),  # decimal in 1.2 (octal fifteen in 1.1)
    ("0o17", 15),
    ("1.", 1.0),
    ("12e", "12e"),
    ("1:30", "1:30"),  # no sexagesimal numbers
    ("2001-12-14", "2001-12-14"),  # no timestamps
    ("true", True),
    ("FALSE", False),
    ("Null", None),
    ('"1e3"', "1e3"),  # quoted: always a string
]


@pytest.mark.parametrize("text, expected", SCALARS, ids=[t for t, _ in SCALARS])
def test_scalar_becomes(tmp_path, text, expected):
    path = tmp_path / "s.yaml"
    path.write_text(f"value: {text}\n")
    data, _ = load_yaml(path, str(path))
    value = data["value"]
    if isinstance(expected, float) and math.isnan(expected):
        assert isinstance(value, float) and math.isnan(value)
    else:
        assert value == expected and type(value) is type(expected)


SPEC = """\
rigc: 1
name: s
skeleton:
  - {{name: root, at: [0, 0, 0], tail: [0, 1, 0]}}
parts:
  - {{bone: root, sphere: {{radius: {radius}}}}}
"""


@pytest.mark.parametrize("text", ["1e-3", "-2e-06", "6E2", ".5", "+1", "0x10", "017", "0o17"])
def test_numbers_are_accepted_where_a_number_belongs(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(SPEC.format(radius=text.lstrip("-")))
    rig = load_rig(path)
    assert rig.parts[0].radius > 0


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "1_000",
            'sphere.radius: expected a number, got a string "1_000" (YAML 1.2 numbers have no digit separators; write 1000)',
        ),
        ("yes", 'sphere.radius: expected a number, got a string "yes"'),
        ("on", 'sphere.radius: expected a number, got a string "on"'),
        ("~", "sphere.radius: expected a number, got null"),
        (".inf", "sphere.radius: inf is not a finite number"),
        (".nan", "sphere.radius: nan is not a finite number"),
    ],
)
def test_non_numbers_get_a_clear_error(tmp_path, capsys, text, message):
    path = tmp_path / "s.yaml"
    path.write_text(SPEC.format(radius=text))
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:6:35: error: part 'root_0' {message}" in err, err


def test_names_that_yaml_11_read_as_booleans_are_names(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        textwrap.dedent(
            """\
            rigc: 1
            name: yes
            skeleton:
              - {name: on, at: [0, 0, 0], tail: [0, 1, 0]}
              - {name: off, parent: on, at: [0, 1, 0]}
            parts:
              - {name: no, bone: on, capsule: {radius: 0.1}}
              - {name: y, bone: off, sphere: {radius: 0.1}}
            poses:
              n: {off: {x: 1e1}}
            """
        )
    )
    rig = load_rig(path)
    assert rig.name == "yes"
    assert [j.name for j in rig.joints] == ["on", "off"]
    assert rig.parts[0].name == "no"
    assert rig.pose("n").rotations[1] == (10.0, 0.0, 0.0)


def test_merge_keys_are_still_refused(tmp_path, capsys):
    path = Path(tmp_path / "m.yaml")
    path.write_text("rigc: 1\nd: &d {radius: 1}\nx: {<<: *d}\n")
    assert main(["validate", str(path)]) == 2
    assert "merge keys (<<)" in capsys.readouterr().err
