"""Start-up and validation latency: what a user feels on every `rigc` call.

- `rigc --help` as a subprocess (wall time, median of N runs): target < 0.3 s.
- `rigc validate` of a generated 500-joint, 500-part spec as a subprocess: target < 0.5 s.
- `load_rig` of the same spec in-process: the first call (imports, schema compilation) and the
  median of warm calls.

    .venv/bin/python bench/startup.py [--runs 10] [--out build/bench]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
HELP_TARGET = 0.3
VALIDATE_TARGET = 0.5


def rigc_command() -> list[str]:
    """The installed `rigc` script next to this interpreter, else `python -m rigc`."""
    script = Path(sys.executable).parent / "rigc"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "rigc"]


def _wall(cmd: list[str], expect: int = 0) -> float:
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.perf_counter() - t
    if proc.returncode != expect:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()[:500]}")
    return elapsed


def measure(spec: Path, runs: int = 10) -> dict:
    """All start-up numbers, in seconds, for a 500-joint spec at `spec`."""
    rigc = rigc_command()
    _wall([*rigc, "--help"])  # warm the OS file cache once, like a user's second call
    help_times = [_wall([*rigc, "--help"]) for _ in range(runs)]
    validate_times = [_wall([*rigc, "validate", "-q", str(spec)]) for _ in range(runs)]
    in_process = _in_process(spec, runs)
    return {
        "runs": runs,
        "help_median": statistics.median(help_times),
        "help_min": min(help_times),
        "validate_median": statistics.median(validate_times),
        "validate_min": min(validate_times),
        "load_first": in_process["first"],
        "load_warm_median": in_process["warm_median"],
        "joints": in_process["joints"],
        "parts": in_process["parts"],
        "command": " ".join(Path(c).name if i == 0 else c for i, c in enumerate(rigc)),
    }


def _in_process(spec: Path, runs: int) -> dict:
    """load_rig timed in a fresh interpreter, so 'first' really includes every import."""
    code = (
        "import json, statistics, sys, time\n"
        "t = time.perf_counter()\n"
        "from rigc.frontend import load_rig\n"
        f"rig = load_rig({str(spec)!r})\n"
        "first = time.perf_counter() - t\n"
        "warm = []\n"
        f"for _ in range({runs}):\n"
        "    t = time.perf_counter()\n"
        f"    load_rig({str(spec)!r})\n"
        "    warm.append(time.perf_counter() - t)\n"
        "print(json.dumps({'first': first, 'warm_median': statistics.median(warm),"
        " 'joints': len(rig.joints), 'parts': len(rig.parts)}))\n"
    )
    import json

    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def report(numbers: dict) -> str:
    def mark(value: float, target: float) -> str:
        return "met" if value < target else "MISSED"

    n = numbers
    return "\n".join(
        [
            f"| measurement ({n['runs']} runs) | median | min | target |",
            "|---|---:|---:|---|",
            f"| `{n['command']} --help` (subprocess, wall) | {n['help_median']:.3f} s | {n['help_min']:.3f} s | < {HELP_TARGET} s: {mark(n['help_median'], HELP_TARGET)} |",
            f"| `{n['command']} validate` {n['joints']} joints, {n['parts']} parts (subprocess, wall) | {n['validate_median']:.3f} s | {n['validate_min']:.3f} s | < {VALIDATE_TARGET} s: {mark(n['validate_median'], VALIDATE_TARGET)} |",
            f"| `load_rig` in-process, first call (imports + schema compile) | {n['load_first']:.3f} s | | |",
            f"| `load_rig` in-process, warm | {n['load_warm_median']:.3f} s | | |",
        ]
    )


def main() -> None:
    sys.path.insert(0, str(HERE))
    from gen import write_validation_spec

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--out", default=str(ROOT / "build" / "bench"), help="folder for the generated spec")
    args = ap.parse_args()
    spec = write_validation_spec(Path(args.out))
    print(report(measure(spec, args.runs)))


if __name__ == "__main__":
    main()
