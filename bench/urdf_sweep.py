"""Import and compile every URDF of a robot-description tree, with its visual and with its
collision geometry: one JSON line per try, then a summary. The README's numbers for the public
URDF dataset come from

    .venv/bin/python bench/urdf_sweep.py PATH/TO/urdf_files_dataset/urdf_files sweep.jsonl

`package://NAME/...` is given the folder named NAME nearest the URDF (the dataset keeps each
package beside its URDFs); a try whose mesh file or package is not in the tree counts as
incomplete data, not as a refusal. Two tries run at a time, each as `rigc` commands.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

RIGC = str(Path(sys.executable).with_name("rigc"))
MISSING = ("resolves to", "is in package")


def package_folders(root: Path) -> dict[str, list[Path]]:
    found: dict[str, list[Path]] = {}
    for folder, subfolders, _ in os.walk(root):
        for name in subfolders:
            found.setdefault(name, []).append(Path(folder) / name)
    return found


def package_args(urdf: Path, folders: dict[str, list[Path]]) -> tuple[list[str] | None, str | None]:
    """(--package arguments, None), or (None, the package no folder is named after)."""
    args = []
    for name in sorted(set(re.findall(r"package://([^/\"']+)/", urdf.read_text(errors="replace")))):
        candidates = folders.get(name)
        if not candidates:
            return None, name
        nearest = max(candidates, key=lambda c: len(os.path.commonpath([c, urdf])))
        args += ["--package", f"{name}={nearest}"]
    return args, None


def last_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[-1][:400] if lines else ""


def one_try(urdf: Path, geometry: str, root: Path, folders, out: Path) -> dict:
    result = {"urdf": str(urdf.relative_to(root)), "geometry": geometry}
    packages, missing = package_args(urdf, folders)
    if packages is None:
        return {**result, "stage": "incomplete", "msg": f"no folder for package {missing}"}
    spec = out / (re.sub(r"[^A-Za-z0-9]", "_", result["urdf"])[:150] + f"_{geometry}.yaml")
    start = time.perf_counter()
    cmd = [RIGC, "import", "urdf", str(urdf), "-o", str(spec), "--geometry", geometry, *packages]
    imported = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    result.update(import_s=round(time.perf_counter() - start, 2), traceback="Traceback" in imported.stderr)
    if imported.returncode != 0:
        msg = last_line(imported.stderr)
        return {**result, "stage": "incomplete" if any(m in msg for m in MISSING) else "refused", "msg": msg}
    cmd = [RIGC, "compile", str(spec), "-q", "--root", "/", "-o", str(spec.with_suffix(".usdc"))]
    compiled = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    result["traceback"] |= "Traceback" in compiled.stderr
    if compiled.returncode != 0:
        return {**result, "stage": "compile failed", "msg": last_line(compiled.stderr)}
    return {**result, "stage": "ok"}


def summary(results: list[dict]) -> str:
    counts = collections.Counter((r["geometry"], r["stage"]) for r in results)
    lines = []
    for geometry in ("visual", "collision"):
        complete = sum(v for (g, stage), v in counts.items() if g == geometry and stage != "incomplete")
        lines.append(
            f"{geometry}: {counts[(geometry, 'ok')]} of {complete} with their files import and compile"
            f" ({counts[(geometry, 'refused')]} refused, {counts[(geometry, 'compile failed')]} compile failed,"
            f" {counts[(geometry, 'incomplete')]} without their files)"
        )
    lines.append(
        f"tries ending in a traceback: {sum(bool(r.get('traceback')) for r in results)} of {len(results)}"
    )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="the tree of URDFs and their packages")
    ap.add_argument("out", type=Path, help="JSON lines, one per try")
    ap.add_argument("--summary", action="store_true", help="only summarize OUT from an earlier run")
    args = ap.parse_args()
    if not args.summary:
        root = args.root.resolve()
        folders = package_folders(root)
        tries = [(u, g) for u in sorted(root.rglob("*.urdf")) for g in ("visual", "collision")]
        with (
            tempfile.TemporaryDirectory(prefix="rigc-sweep-") as tmp,
            open(args.out, "w") as fh,
            ThreadPoolExecutor(2) as pool,
        ):
            for result in pool.map(lambda t: one_try(*t, root, folders, Path(tmp)), tries):
                fh.write(json.dumps(result) + "\n")
    print(summary([json.loads(line) for line in args.out.read_text().splitlines()]))


if __name__ == "__main__":
    main()
