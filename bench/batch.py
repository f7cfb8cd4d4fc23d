"""Batch compile: 20 generated specs with -j 2 against -j 1, wall time, same bytes.

Run by bench/run.py (or alone: `.venv/bin/python bench/batch.py`). Prints one Markdown table.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

N_SPECS = 20
REPEATS = 3


def spec_text(i: int) -> str:
    """A 12-joint creature whose union costs a few hundred milliseconds."""
    n = 12
    joints = "\n".join(
        f"  - {{name: j{k}, parent: j{k - 1}, at: [0, 0.5, 0], dof: {{x: [-60, 60], z: [-60, 60]}}}}"
        for k in range(1, n)
    )
    parts = "\n".join(
        f"  - {{bone: j{k}, capsule: {{radius: {0.15 + 0.01 * (i % 5)}}}, segments: 48}}\n"
        f"  - {{bone: j{k}, sphere: {{radius: 0.2}}, segments: 48}}"
        for k in range(n)
    )
    pose = "\n".join(f"    j{k}: {{x: {5 + i % 7}}}" for k in range(1, n))
    return f"rigc: 1\nname: creature{i}\nskeleton:\n  - {{name: j0, tail: [0, 0.5, 0]}}\n{joints}\nparts:\n{parts}\nposes:\n  bend:\n{pose}\n"


def run_batch(specs: list[Path], out: Path, jobs: int) -> float:
    out.mkdir(parents=True, exist_ok=True)
    cmd = [
        sys.executable,
        "-m",
        "rigc",
        "compile",
        *map(str, specs),
        "--out-dir",
        str(out),
        "--out-format",
        "usdc,obj",
        "-j",
        str(jobs),
        "-q",
    ]
    start = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - start


def main() -> str:
    with tempfile.TemporaryDirectory(prefix="rigc-batch-") as tmp:
        root = Path(tmp)
        specs = []
        for i in range(N_SPECS):
            path = root / f"c{i:02d}.yaml"
            path.write_text(spec_text(i))
            specs.append(path)
        serial, parallel = [], []
        for r in range(REPEATS):  # interleaved so machine noise hits both alike
            serial.append(run_batch(specs, root / f"j1_{r}", 1))
            parallel.append(run_batch(specs, root / f"j2_{r}", 2))
        same = all((root / "j1_0" / f.name).read_bytes() == f.read_bytes() for f in (root / "j2_0").iterdir())
    s, p = statistics.median(serial), statistics.median(parallel)
    table = (
        f"| batch of {N_SPECS} specs (usdc+obj) | median wall s ({REPEATS} runs) |\n|---|---|\n"
        f"| `-j 1` | {s:.2f} |\n| `-j 2` | {p:.2f} |\n| speedup | {s / p:.2f}x |\n| identical bytes | {'yes' if same else 'NO'} |\n"
    )
    print(table)
    return table


if __name__ == "__main__":
    main()
