"""Start-up and validation latency: what a user feels on every `rigc` call.

- `rigc --help` as a subprocess (wall time, median of N runs): target < 0.3 s.
- `rigc validate` of a generated 500-joint, 500-part spec as a subprocess: target < 0.5 s.
- `load_rig` of the same spec in-process: the first call (imports, schema validator) and the
  median of warm calls.
- A small rig as most users have: `rigc compile examples/biped.yaml -o b.usdc` against the import
  floor, a Python that only imports numpy, manifold3d and the pxr modules rigc's USD writer uses
  (the floor of any process that writes USD), in alternating pairs: target <= 1.3x (median of
  the pairs' ratios); and `rigc validate examples/biped.yaml`: target <= 0.25 s.

rigc's modules are byte-compiled first (`compileall`, as a pip install does; this machine sets
PYTHONDONTWRITEBYTECODE, which would otherwise compile every module on every start; `make
install` does the same), and untimed runs fill rigc's caches as a user's first runs do: the
schema validator's code, the dataclass methods' code and the regular expressions' (rigc.cache,
which stores a pattern at its second start).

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
BIPED = ROOT / "examples" / "biped.yaml"
BIPED_RATIO_TARGET = 1.3
BIPED_VALIDATE_TARGET = 0.25
IMPORT_FLOOR = "import numpy, manifold3d; from pxr import Gf, Kind, Sdf, Usd, UsdGeom, UsdShade, UsdSkel, Vt"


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
    """All start-up numbers, in seconds, for a 500-joint spec at `spec` and the biped."""
    rigc = rigc_command()
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "rigc")], check=True, cwd=ROOT)
    _wall([*rigc, "--help"])  # warm the OS file cache once, like a user's second call
    out = ROOT / "build" / "bench" / "biped.usdc"
    out.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(2):  # and rigc's caches (rigc.cache keeps a pattern from its second start)
        _wall([*rigc, "validate", "-q", str(BIPED)])
        _wall([*rigc, "compile", "-q", str(BIPED), "-o", str(out)])
    help_times = [_wall([*rigc, "--help"]) for _ in range(runs)]
    validate_times = [_wall([*rigc, "validate", "-q", str(spec)]) for _ in range(runs)]
    biped_validate = [_wall([*rigc, "validate", "-q", str(BIPED)]) for _ in range(runs)]
    floors, compiles = [], []
    for _ in range(runs):  # alternating, so both see the same background load
        floors.append(_wall([sys.executable, "-c", IMPORT_FLOOR]))
        compiles.append(_wall([*rigc, "compile", "-q", str(BIPED), "-o", str(out)]))
    ratios = [c / f for c, f in zip(compiles, floors, strict=True)]
    in_process = _in_process(spec, runs)
    return {
        "runs": runs,
        "help_median": statistics.median(help_times),
        "help_min": min(help_times),
        "validate_median": statistics.median(validate_times),
        "validate_min": min(validate_times),
        "biped_validate_median": statistics.median(biped_validate),
        "biped_validate_min": min(biped_validate),
        "import_floor_median": statistics.median(floors),
        "import_floor_min": min(floors),
        "biped_compile_median": statistics.median(compiles),
        "biped_compile_min": min(compiles),
        "biped_ratios": ratios,
        "biped_ratio_median": statistics.median(ratios),
        "load_first": in_process["first"],
        "load_warm_median": in_process["warm_median"],
        "joints": in_process["joints"],
        "parts": in_process["parts"],
        "command": " ".join(Path(c).name if i == 0 else c for i, c in enumerate(rigc)),
    }


def targets(n: dict) -> list[tuple[str, str, bool]]:
    """(target, value, met?) of this section."""
    lo, hi = min(n["biped_ratios"]), max(n["biped_ratios"])
    return [
        (
            f"validate 500 joints < {VALIDATE_TARGET} s (subprocess)",
            f"{n['validate_median']:.3f} s",
            n["validate_median"] < VALIDATE_TARGET,
        ),
        (f"`rigc --help` < {HELP_TARGET} s", f"{n['help_median']:.3f} s", n["help_median"] < HELP_TARGET),
        (
            f"`rigc validate` biped <= {BIPED_VALIDATE_TARGET} s",
            f"{n['biped_validate_median']:.3f} s",
            n["biped_validate_median"] <= BIPED_VALIDATE_TARGET,
        ),
        (
            f"`rigc compile` biped to .usdc <= {BIPED_RATIO_TARGET} x the import floor (median of {len(n['biped_ratios'])} alternating pairs)",
            f"{n['biped_ratio_median']:.2f} x ({lo:.2f} .. {hi:.2f}; {n['biped_compile_median']:.3f} s / {n['import_floor_median']:.3f} s)",
            n["biped_ratio_median"] <= BIPED_RATIO_TARGET,
        ),
    ]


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
    def mark(ok: bool) -> str:
        return "met" if ok else "NOT MET"

    n = numbers
    lo, hi = min(n["biped_ratios"]), max(n["biped_ratios"])
    return "\n".join(
        [
            f"| measurement ({n['runs']} runs) | median | min | target |",
            "|---|---:|---:|---|",
            f"| `{n['command']} --help` (subprocess, wall) | {n['help_median']:.3f} s | {n['help_min']:.3f} s | < {HELP_TARGET} s: {mark(n['help_median'] < HELP_TARGET)} |",
            f"| `{n['command']} validate` {n['joints']} joints, {n['parts']} parts (subprocess, wall) | {n['validate_median']:.3f} s | {n['validate_min']:.3f} s | < {VALIDATE_TARGET} s: {mark(n['validate_median'] < VALIDATE_TARGET)} |",
            f"| `{n['command']} validate examples/biped.yaml` (subprocess, wall) | {n['biped_validate_median']:.3f} s | {n['biped_validate_min']:.3f} s | <= {BIPED_VALIDATE_TARGET} s: {mark(n['biped_validate_median'] <= BIPED_VALIDATE_TARGET)} |",
            f'| import floor: `python -c "{IMPORT_FLOOR}"` | {n["import_floor_median"]:.3f} s | {n["import_floor_min"]:.3f} s | |',
            f"| `{n['command']} compile examples/biped.yaml -o biped.usdc` (alternating with the floor) | {n['biped_compile_median']:.3f} s | {n['biped_compile_min']:.3f} s | |",
            f"| biped compile / import floor, pair by pair | {n['biped_ratio_median']:.2f} x | {lo:.2f} .. {hi:.2f} | <= {BIPED_RATIO_TARGET}: {mark(n['biped_ratio_median'] <= BIPED_RATIO_TARGET)} |",
            f"| `load_rig` in-process, first call (imports + schema validator) | {n['load_first']:.3f} s | | |",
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
