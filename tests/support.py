"""Helpers several test files share: the CLI in a fresh process (`run_rigc`), UsdSkel's reference
skinning, compiling in fresh processes."""

from __future__ import annotations

import ast
import contextlib
import functools
import importlib.util
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

RIGC = (sys.executable, "-m", "rigc")  # the CLI in a fresh process, from this checkout's package


def run_rigc(
    *args: object,
    cwd: Path | str | None = None,
    check: bool = False,
    timeout: float | None = None,
    env: dict[str, str] | None = None,
) -> subprocess.CompletedProcess:
    """`rigc ARGS...` in a fresh process, its text output captured (the one way tests run the CLI);
    `timeout` seconds bound it (subprocess.TimeoutExpired fails the test instead of a hang)."""
    return subprocess.run(
        [*RIGC, *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        check=check,
        timeout=timeout,
        env=env,
    )


def usdskel_posed(usd_path: Path, name: str, n_times: int) -> list[np.ndarray]:
    """UsdSkel's skinning of /<name>/Body at time codes 0..n_times-1 (skeleton space), through
    usd-core's own UsdSkel.Cache and SkinningQuery (pitfalls.md, "Reference skinning")."""
    from pxr import Usd, UsdSkel, Vt

    stage = Usd.Stage.Open(str(usd_path))
    root = stage.GetPrimAtPath(f"/{name}")
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(root), Usd.TraverseInstanceProxies())
    skel_query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath(f"/{name}/Skeleton")))
    body = stage.GetPrimAtPath(f"/{name}/Body")
    skinning = cache.GetSkinningQuery(body)
    rest = body.GetAttribute("points").Get()
    out = []
    for t in range(n_times):
        xforms = skel_query.ComputeSkinningTransforms(Usd.TimeCode(t))
        points = Vt.Vec3fArray(rest)
        assert skinning.ComputeSkinnedPoints(xforms, points, Usd.TimeCode(t)), f"skinning failed at {t}"
        out.append(np.array(points, dtype=np.float64))
    return out


@functools.cache
def bench_gen():
    """bench/gen.py, the benchmark's rig generator, as a module (bench/ is not a package)."""
    spec = importlib.util.spec_from_file_location(
        "bench_gen", Path(__file__).resolve().parent.parent / "bench" / "gen.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def assert_same_bytes_in_two_processes(
    spec: Path, folder: Path, extensions: tuple[str, ...], processes: int = 2
) -> None:
    """`rigc compile` of `spec` in two (or more) fresh processes writes byte-identical files
    (the .mtl of an OBJ too)."""
    outs = {}
    for run in "abcdefgh"[:processes]:
        d = folder / run
        d.mkdir()
        files = [d / f"x{ext}" for ext in extensions]
        run_rigc("compile", spec, "-q", *[a for f in files for a in ("-o", f)], check=True)
        companions = [d / "x.mtl"] if ".obj" in extensions else []
        outs[run] = {f.name: f.read_bytes() for f in [*files, *companions]}
    for run, files in outs.items():
        for name, data in outs["a"].items():
            assert data == files[name], f"{name} differs between compiles a and {run}"


def sigint_default() -> None:
    """For Popen's preexec_fn: the child gets Ctrl-C's default action back. A test run from a
    background job (`make test &`, nohup, some CI runners) has SIGINT ignored, as shells do for
    asynchronous commands, and a child inherits that: its Ctrl-C test would wait forever."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_rigc(*args: object) -> subprocess.Popen:
    """`rigc ARGS...` as a running process (a server: `rigc view`), its output as text pipes,
    Ctrl-C-able whatever the test run's own SIGINT disposition (`sigint_default`)."""
    return subprocess.Popen(
        [*RIGC, *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=sigint_default,
    )


@contextlib.contextmanager
def posers() -> Iterator[Callable[..., Any]]:
    """make(compiled, **Poser options) -> a Poser on its own viser server (127.0.0.1, any free
    port); every one made is stopped when the block ends."""
    from rigc.view.poser import Poser
    from rigc.view.server import start_server, stop_server

    started = []

    def make(compiled: Any, **kwargs: Any) -> Any:
        server = start_server("127.0.0.1", 0)
        poser = Poser(server, compiled, echo=lambda _text: None, **kwargs)
        started.append((server, poser))
        return poser

    try:
        yield make
    finally:
        for server, poser in started:
            poser.stop()
            stop_server(server)


PACKAGE = Path(__file__).resolve().parents[1] / "rigc"


def modules_importing(*tops: str) -> set[str]:
    """rigc's source files (as rigc/...) with an import of any of the top-level packages `tops`
    anywhere in them (lazy imports included)."""
    found = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            names += [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            if any(n.split(".")[0] in tops for n in names):
                found.add(str(path.relative_to(PACKAGE.parent)))
    return found


def loaded_after(calls: list[list[str]], modules: tuple[str, ...], setup: str = "") -> list[str]:
    """Which of `modules` a fresh Python has loaded after running rigc's CLI `main` on each
    argument list of `calls` (after `setup`, a line of Python)."""
    code = f"import sys; from rigc.cli import main; {setup}\n"
    code += "".join(f"main({args!r})\n" for args in calls)
    code += f"print(sorted(m for m in {modules!r} if m in sys.modules))"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    return ast.literal_eval(res.stdout.strip().splitlines()[-1])


def gripper_spec(finger_dof: str) -> str:
    """A base, an arm that turns about x and a finger with `finger_dof` (its sliding axes):
    the spec of the slide-arrow tests, in Python and in the browser."""
    return f"""\
rigc: 1
name: gripper
skeleton:
  - name: base
  - name: arm
    parent: base
    at: [0, 0.2, 0]
    dof: {{x: [-90, 90]}}
  - name: finger
    parent: arm
    at: [0, 0.5, 0]
    dof: {finger_dof}
parts:
  - {{bone: base, box: {{size: [0.3, 0.2, 0.3]}}}}
  - {{bone: arm, capsule: {{radius: 0.05}}}}
  - {{bone: finger, box: {{size: [0.04, 0.1, 0.04]}}}}
"""
