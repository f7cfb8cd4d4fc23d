"""The JSON Schema validator's code is generated once and cached (rigc.frontend.schema): a start
with the cache loads it without importing fastjsonschema or jsonschema, a changed schema or a
damaged entry is never used, and answers stay those of a freshly generated validator."""

from __future__ import annotations

import marshal
import os
import subprocess
import sys
from pathlib import Path

from support import run_rigc

ROOT = Path(__file__).resolve().parents[1]
BIPED = ROOT / "examples" / "biped.yaml"
BAD = ROOT / "tests" / "specs" / "bad" / "color_component.yaml"  # a schema error
PROBE = (
    "import sys; from rigc.cli import main; rc = main(['validate', '-q', *sys.argv[1:]]); "
    "print(rc, sorted(m for m in ('fastjsonschema', 'jsonschema') if m in sys.modules))"
)


def _validate_in_fresh_process(cache: Path, *specs: Path) -> str:
    env = {**os.environ, "RIGC_CACHE_DIR": str(cache)}
    res = subprocess.run(
        [sys.executable, "-c", PROBE, *map(str, specs)], capture_output=True, text=True, env=env, timeout=120
    )
    return res.stdout.strip()


def test_first_start_generates_the_entry_later_starts_import_no_schema_library(tmp_path):
    cache = tmp_path / "cache"
    assert _validate_in_fresh_process(cache, BIPED) == "0 ['fastjsonschema']"  # generated: one entry
    (entry,) = cache.glob("schema-*")  # beside it: the dataclass cache (rigc.cache)
    assert entry.name.startswith("schema-") and entry.name.endswith(
        f".{sys.implementation.cache_tag}.marshal"
    )
    assert _validate_in_fresh_process(cache, BIPED) == "0 []"  # loaded from the cache
    # jsonschema is imported for an invalid spec only, and its messages are unchanged
    assert _validate_in_fresh_process(cache, BAD) == "2 ['jsonschema']"


def test_an_entry_of_another_schema_or_a_damaged_one_is_replaced(tmp_path, monkeypatch):
    from rigc.frontend import schema

    monkeypatch.setenv("RIGC_CACHE_DIR", str(tmp_path))
    schema._fast_validator.cache_clear()
    try:
        assert schema.schema_accepts({"rigc": 1}) is False
        (entry,) = tmp_path.glob("schema-*")
        *made_from, code = marshal.loads(entry.read_bytes())
        # an entry under the same name but made from another schema: its code must not be used
        always_valid = compile(
            "def rigc_validate(data):\n    return data\nclass JsonSchemaValueException(ValueError): pass\n",
            "x",
            "exec",
        )
        entry.write_bytes(marshal.dumps((b"{}", *made_from[1:], always_valid)))
        schema._fast_validator.cache_clear()
        assert schema.schema_accepts({"rigc": 1}) is False
        assert marshal.loads(entry.read_bytes())[0] == made_from[0]  # rewritten from this schema
        entry.write_bytes(b"\x00 not marshal data")
        schema._fast_validator.cache_clear()
        assert schema.schema_accepts({"rigc": 1}) is False
        assert marshal.loads(entry.read_bytes())[:3] == tuple(made_from)
    finally:
        schema._fast_validator.cache_clear()


def test_an_unwritable_cache_still_validates(tmp_path, monkeypatch):
    expected = run_rigc("validate", BIPED, BAD)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("RIGC_CACHE_DIR", str(blocker / "cache"))
    res = run_rigc("validate", BIPED, BAD)
    assert res.returncode == 2 and "biped.yaml: ok" in res.stderr, res.stderr
    assert "color" in res.stderr and res.stderr == expected.stderr  # the same diagnostics


def test_a_cache_whose_entries_cannot_be_replaced_is_generated_again_silently(tmp_path, monkeypatch):
    """A cache folder that exists but will not take a file (here each entry's name is taken by
    a folder, as a read-only or immutable cache does for root): every command works as without a
    cache, prints nothing of it (no atexit traceback) and leaves what is there alone."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("RIGC_CACHE_DIR", str(cache))
    assert run_rigc("validate", BIPED).returncode == 0
    entries = sorted(cache.glob("*.marshal"))
    assert len(entries) >= 2  # the schema validator's and rigc.cache's tables
    for entry in entries:
        entry.unlink()
        (entry / "kept").mkdir(parents=True)
    for args in (("validate", BIPED), ("compile", BIPED, "-o", tmp_path / "b.usda")):
        res = run_rigc(*args)
        assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
        assert "marshal" not in res.stderr
    assert all((entry / "kept").is_dir() for entry in entries)
    assert not [p for p in cache.iterdir() if "rigc-tmp" in p.name]  # no temporaries left
