"""What a start of `rigc compile` pays for: not the cluster's or the sandbox's modules on a local
compile, and not compiling rigc's dataclass methods again (rigc.cache) once they are cached."""

from __future__ import annotations

import marshal
import os
import subprocess
import sys
from pathlib import Path

from support import loaded_after, run_rigc

ROOT = Path(__file__).resolve().parents[1]
BIPED = ROOT / "examples" / "biped.yaml"

# Only `--scheduler`, `--shard` or a Dask worker needs these (rigc.ci.cluster, rigc.ci.sandbox,
# rigc.ci.shard import them where they are used): 25 ms of a biped compile's start.
CLUSTER_ONLY = (
    "importlib.metadata",
    "email",
    "zipfile",
    "csv",
    "logging",
    "uuid",
    "hashlib",
    "threading",
    "socket",
    "concurrent.futures",
    "distributed",
)

# Every rigc dataclass of a compile, its generated methods' code (marshal bytes); the cache's
# count of texts it had to compile in this process; and whether the same modules made again
# by the stock dataclasses (its `exec` shadow removed, the modules reloaded) give that code.
PROBE = """
import dataclasses, importlib, marshal, sys
from rigc.cli import main
assert main(['compile', '-q', sys.argv[1], '-o', sys.argv[2]]) == 0
def methods():
    code = {}
    for name, module in sorted(sys.modules.items()):
        if name.startswith('rigc.'):
            for cls in vars(module).values():
                if isinstance(cls, type) and dataclasses.is_dataclass(cls) and cls.__module__ == name:
                    for attr in ('__init__', '__repr__', '__eq__', '__hash__', '__setattr__', '__lt__'):
                        fn = getattr(cls.__dict__.get(attr), '__wrapped__', cls.__dict__.get(attr))
                        if hasattr(fn, '__code__'):
                            code[f'{name}.{cls.__qualname__}.{attr}'] = marshal.dumps(fn.__code__)
    return code
code = methods()
compiled = sum(map(len, dataclasses.exec.compiled.values()))
del dataclasses.exec
for name in sorted({k.rsplit('.', 2)[0] for k in code}):
    importlib.reload(sys.modules[name])
stock = methods()
print(compiled, len(code), stock == code)
sys.stdout.flush()
sys.stdout.buffer.write(marshal.dumps(code))
"""


def _compile_in_fresh_process(cache: Path, out: Path) -> tuple[int, int, dict[str, bytes]]:
    """(texts compiled, methods seen, their code) of a biped compile with cache folder `cache`."""
    env = {**os.environ, "RIGC_CACHE_DIR": str(cache)}
    res = subprocess.run(
        [sys.executable, "-c", PROBE, str(BIPED), str(out)], capture_output=True, env=env, timeout=120
    )
    assert res.returncode == 0, res.stderr.decode()
    head, _, body = res.stdout.partition(b"\n")
    compiled, seen, stock = head.split()
    assert stock == b"True", "the cached methods differ from the stock dataclasses' ones"
    return int(compiled), int(seen), marshal.loads(body)


def test_a_local_compile_loads_none_of_the_cluster_modules(tmp_path):
    out = tmp_path / "biped.usdc"
    # nor numpy.ma, which numpy 2.4's np.unique imports (12 ms; rigc.geometry.shells sorts instead)
    assert loaded_after([["compile", "-q", str(BIPED), "-o", str(out)]], (*CLUSTER_ONLY, "numpy.ma")) == []
    assert out.stat().st_size > 0


def test_dataclass_methods_are_compiled_once_then_come_from_the_cache(tmp_path):
    cache = tmp_path / "cache"
    compiled, seen, first = _compile_in_fresh_process(cache, tmp_path / "a.usdc")
    assert seen > 100 and compiled > 100  # the first start compiles every method and stores it
    (entry,) = cache.glob("dataclasses.*")
    assert entry.name == f"dataclasses.{sys.implementation.cache_tag}.marshal"
    compiled, _, second = _compile_in_fresh_process(cache, tmp_path / "b.usdc")
    assert compiled == 0  # a later start compiles none
    assert second == first  # and runs the very code a compile of the same text gives
    assert (tmp_path / "a.usdc").read_bytes() == (tmp_path / "b.usdc").read_bytes()


def test_a_damaged_cache_is_compiled_again_and_replaced(tmp_path):
    cache = tmp_path / "cache"
    _, _, fresh = _compile_in_fresh_process(cache, tmp_path / "a.usdc")
    (entry,) = cache.glob("dataclasses.*")
    entry.write_bytes(entry.read_bytes()[:1000])  # cut short: marshal cannot read it
    compiled, _, again = _compile_in_fresh_process(cache, tmp_path / "b.usdc")
    assert compiled > 100 and again == fresh
    assert _compile_in_fresh_process(cache, tmp_path / "c.usdc")[0] == 0  # rewritten whole


def test_only_rigc_classes_are_stored(tmp_path):
    cache = tmp_path / "cache"
    code = (
        "import dataclasses, rigc.model\n"
        "@dataclasses.dataclass(frozen=True)\n"
        "class Outside:\n    '''a user's class'''\n    x_outside: int\n"
        "assert Outside(1) == Outside(1) and hash(Outside(2)) == hash(Outside(2))\n"
    )
    env = {**os.environ, "RIGC_CACHE_DIR": str(cache)}
    subprocess.run([sys.executable, "-c", code], check=True, env=env, timeout=120)
    _, _, tables = marshal.loads((cache / f"dataclasses.{sys.implementation.cache_tag}.marshal").read_bytes())
    assert "rigc.model" in tables and all(module.startswith("rigc.") for module in tables)
    texts = [text for table in tables.values() for text in marshal.loads(table)]
    assert any("spec_index" in t for t in texts)  # rigc.model.Joint's __init__ is there
    assert not any("x_outside" in t for t in texts)


REGEX_PROBE = """
import re, sys
from rigc.cli import main
assert main(['compile', '-q', sys.argv[1], '-o', sys.argv[2]]) == 0
print(re._compiler.compile.compiled)
"""


def test_regular_expressions_come_from_the_cache_from_the_third_start_and_equal_re_s_own(tmp_path):
    import _sre

    from rigc import cache as cache_module

    cache = tmp_path / "cache"
    env = {**os.environ, "RIGC_CACHE_DIR": str(cache)}
    compiled = []
    for k in range(3):  # noted at the first start, stored at the second, used from the third
        res = subprocess.run(
            [sys.executable, "-c", REGEX_PROBE, str(BIPED), str(tmp_path / f"{k}.usdc")],
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
        )
        assert res.returncode == 0, res.stderr
        compiled.append(int(res.stdout.split()[-1]))
    assert compiled[0] > 50 and compiled[1] <= compiled[0]  # (the first also made the schema's validator)
    assert compiled[2] <= 2  # only what a process builds anew (tokenize's pattern, from a set)
    _, _, table = marshal.loads((cache / f"regex.{sys.implementation.cache_tag}.marshal").read_bytes())
    stored = {key: args for key, args in table.items() if args is not None}
    assert len(stored) >= compiled[1] - 2
    for (pattern, flags), args in stored.items():  # what a start makes is what re itself makes
        assert _sre.compile(pattern, *args) == cache_module._STOCK_RE_COMPILE(pattern, flags), pattern
    assert (tmp_path / "0.usdc").read_bytes() == (tmp_path / "2.usdc").read_bytes()


def test_a_pattern_is_stored_only_if_its_code_makes_re_s_own_pattern(tmp_path, monkeypatch):
    from rigc import cache as cache_module

    def two_starts(pattern: str) -> tuple | None:
        """What the second of two starts that each compile `pattern` keeps of it."""
        for _ in range(2):
            start = cache_module._RegexCode()
            assert start(pattern, 32).match("rigc-12x")  # always re's own pattern
            start.save()
        return start.new.get((pattern, 32))

    monkeypatch.setenv("RIGC_CACHE_DIR", str(tmp_path))
    assert two_starts(r"rigc-(\d+)x") is not None  # noted by the first start, stored by the second
    real = cache_module._sre_arguments

    def other_code(pattern, flags):  # what a changed re would make: another pattern's code
        return real(pattern.replace("x", "y"), flags)

    monkeypatch.setattr(cache_module, "_sre_arguments", other_code)
    assert two_starts(r"rigc-(\d+)[x]") is None  # nothing stored from the wrong code


# Classes of modules other work owns this round; their docstrings come with that work.
UNDOCUMENTED = {"rigc/geometry/union.py:UnionMesh", "rigc/geometry/refine.py:Refined"}


def test_the_dataclasses_a_compile_defines_have_docstrings(tmp_path):
    """Without one, @dataclass makes a class's docstring from inspect.signature on every start
    (0.5 ms a class)."""
    import ast

    code = (
        "import sys; from rigc.cli import main; main(sys.argv[1:]); "
        "print('\\n'.join(sorted(m.__file__ for n, m in sys.modules.items() if n.startswith('rigc'))))"
    )
    args = ["compile", "-q", str(BIPED), "-o", str(tmp_path / "b.usdc")]
    res = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    missing = set()
    for path in map(Path, res.stdout.split()):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef) and ast.get_docstring(node) is None:
                names = [d.func if isinstance(d, ast.Call) else d for d in node.decorator_list]
                if any(getattr(n, "id", getattr(n, "attr", "")) == "dataclass" for n in names):
                    missing.add(f"{path.relative_to(ROOT)}:{node.name}")
    assert missing == UNDOCUMENTED


def test_a_one_shot_command_runs_without_the_cyclic_collector_and_restores_it(monkeypatch):
    import gc

    from rigc import cli
    from rigc.commands import validate

    seen = []
    monkeypatch.setattr(validate, "run", lambda args: seen.append(gc.isenabled()) or 0)
    assert gc.isenabled()
    assert cli.main(["validate", str(BIPED)]) == 0
    assert seen == [False] and gc.isenabled()  # paused inside, as before after
    gc.disable()
    try:
        assert cli.main(["validate", str(BIPED)]) == 0
        assert not gc.isenabled()  # a caller's own choice is kept
    finally:
        gc.enable()
    # the server and a Dask client (an event loop each) keep collecting
    assert not cli._one_shot("view", ["view", "x.yaml"])
    assert not cli._one_shot("compile", ["compile", "x.yaml", "--scheduler=tcp://127.0.0.1:1"])
    assert cli._one_shot("compile", ["compile", "x.yaml"])


def test_the_rigc_command_exits_fast_with_its_code_its_whole_output_and_its_cache_saved(tmp_path, capsys):
    """`console` ends a one-shot command with os._exit: the atexit handlers (the cache), the
    flush of a piped stdout and the exit code must survive it."""
    from rigc import cli

    env = {**os.environ, "RIGC_CACHE_DIR": str(tmp_path / "cache")}
    info = run_rigc("info", BIPED, env=env, timeout=120)
    assert info.returncode == 0, info.stderr
    assert cli.main(["info", str(BIPED)]) == 0
    assert info.stdout == capsys.readouterr().out  # all of it, through the pipe
    saved = sorted(p.name.split(".")[0] for p in (tmp_path / "cache").iterdir())
    assert "dataclasses" in saved and "regex" in saved  # written by atexit handlers
    bad = tmp_path / "bad.yaml"
    bad.write_text("rigc: 1\nname: x\nskeleton: []\nparts: []\n")
    refused = run_rigc("validate", bad, env=env, timeout=120)
    assert refused.returncode == 2 and refused.stderr.startswith(f"{bad}:")
