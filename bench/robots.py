"""Real robots: `rigc import urdf` + compile of the robots in tests/robots/ (the largest collected
is the Unitree A1 by its collision geometry: 13 joints, 22 parts), time and peak memory.

Each robot runs in a fresh process (so its peak RSS is its own, and the imports are paid as a
user pays them): import (URDF -> spec text, including the overlap check's booleans), then
load + validate + compile_rig + USD (.usdc) write. Medians over `reps` processes.

    .venv/bin/python bench/robots.py
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def _worker(name: str, folder: str) -> dict:
    t0 = time.perf_counter()
    import yourdfpy  # noqa: F401  (timed on its own: it imports trimesh, which takes most of it)

    t_module = time.perf_counter() - t0
    from robot_support import ROBOTS, urdf_copy

    from rigc.importers.urdf import import_urdf

    _, geometry, packages, _ = ROBOTS[name]
    source = urdf_copy(name, Path(folder))
    spec = source.with_suffix(".yaml")
    text = import_urdf(source, spec, geometry, {k: source.parent / v for k, v in packages.items()})
    spec.write_text(text, encoding="utf-8")
    t1 = time.perf_counter()
    from rigc.backends import write_outputs
    from rigc.compiler import compile_rig
    from rigc.frontend import load_rig

    compiled = compile_rig(load_rig(spec))
    write_outputs(compiled, [spec.with_suffix(".usdc")])
    t2 = time.perf_counter()
    return {
        "import_s": t1 - t0,
        "yourdfpy_module_s": t_module,
        "compile_s": t2 - t1,
        "joints": len(compiled.rig.joints),
        "parts": len(compiled.rig.parts),
        "triangles": int(len(compiled.faces)),
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }


def measure(reps: int = 3) -> dict:
    out = {}
    for name in ("r2d2", "a1", "ur5", "panda"):
        runs = []
        for _ in range(reps):
            with tempfile.TemporaryDirectory() as folder:
                proc = subprocess.run(
                    [sys.executable, __file__, "--worker", name, folder],
                    capture_output=True,
                    text=True,
                    check=True,
                )
                runs.append(json.loads(proc.stdout))
        out[name] = {
            **{k: runs[0][k] for k in ("joints", "parts", "triangles")},
            **{
                k: statistics.median(r[k] for r in runs)
                for k in ("import_s", "yourdfpy_module_s", "compile_s", "peak_rss_mb")
            },
            "reps": reps,
        }
    return out


def report(result: dict) -> str:
    lines = [
        "Each robot in a fresh process: `import` = URDF -> spec text (yourdfpy parse, overlap check);",
        "`compile` = load + validate + compile_rig + .usdc write. Medians of the runs; peak RSS of the process.",
        "",
        "| robot | joints | parts | triangles | import (of which `import yourdfpy`) | compile | import + compile | peak RSS |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, r in result.items():
        lines.append(
            f"| {name} | {r['joints']} | {r['parts']} | {r['triangles']} | {r['import_s']:.2f} s ({r['yourdfpy_module_s']:.2f} s) | "
            f"{r['compile_s']:.2f} s | {r['import_s'] + r['compile_s']:.2f} s | {r['peak_rss_mb']:.0f} MB |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--worker":
        print(json.dumps(_worker(sys.argv[2], sys.argv[3])))
    else:
        print(report(measure()))
