"""Real meshes in (issue 22): how many of a corpus of robot meshes load as they are, with
`repair: holes`, with `repair: hull`; which hole filler closes them and keeps their shape; the
time and peak memory of the largest.

The corpus: every mesh file under the given folders (default: tests/meshes/real, the vendored
robot links, and trimesh's test models tests/meshes/tp_*). The numbers in bench/RESULTS.md were
taken on 269 files of four public robot descriptions (`fetch`ed, not vendored): Universal Robots
UR5e (github:ros-industrial/universal_robot, STL and Collada), Franka FER
(github:frankaemika/franka_description), Unitree's Go1, A1, Aliengo, Go2, B2, H1 and G1
(github:unitreerobotics/unitree_ros), ROS's urdf_tutorial; run as

    .venv/bin/python bench/meshes.py --corpus DIR [--corpus DIR ...]

Hole fillers compared, on the files the hygiene leaves open or non-manifold: pymeshfix's boundary
filler alone (`PyTMesh.fill_small_boundaries`, what `repair: holes` runs), pymeshfix's whole
clean-up (`clean_from_arrays`: fills, removes self-intersections and small components),
trimesh's `repair.fill_holes` (needs networkx), manifold3d's `Mesh.merge` (joins open edges that
coincide). "closed": rigc's own check passes on the result; "faces kept": the share of the
file's faces still there, corner for corner (1.0: only faces were added); "vertices lost": the
share of the file's vertices with no vertex of the result within 1e-3 of the mesh's size (what
the filler threw away), over the files it closed.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

from rigc.meshes.errors import MeshFileError  # noqa: E402
from rigc.meshes.formats import SUPPORTED, read_mesh  # noqa: E402
from rigc.meshes.hygiene import Cleaned, clean, compacted  # noqa: E402
from rigc.meshes.solid import _orient, defects, solid_mesh  # noqa: E402
from rigc.meshes.weld import close_pairs  # noqa: E402

DEFAULT = (ROOT / "tests" / "meshes" / "real", ROOT / "tests" / "meshes")


def corpus(folders) -> list[Path]:
    files = []
    for folder in folders:
        for p in sorted(Path(folder).iterdir()):
            if (
                p.is_file()
                and p.suffix.lower() in SUPPORTED
                and (folder != DEFAULT[1] or p.name.startswith("tp_"))
            ):
                files.append(p)
    return files


def _loads(path: Path, repair: str | None) -> bool:
    try:
        solid_mesh(read_mesh(path), None, repair)
        return True
    except MeshFileError:
        return False


def _closed(c: Cleaned, v, f) -> bool:
    cc = compacted(np.asarray(v, np.float64), np.asarray(f, np.int64), np.asarray(v, np.float64), c.size, ())
    if len(cc.faces) == 0 or defects(cc):
        return False
    try:
        _orient(cc.positions, cc.faces)
    except MeshFileError:
        return False
    return True


def _faces_kept(c: Cleaned, v, f) -> float:
    q = c.size * 1e-7

    def keys(p, faces):
        t = np.round(np.asarray(p, np.float64)[np.asarray(faces)] / q).astype(np.int64)
        t.sort(axis=1)  # a face's corners in a fixed order, whatever its winding
        return {row.tobytes() for row in t.reshape(len(faces), 9)}

    own = keys(c.positions, c.faces)
    return len(own & keys(v, f)) / len(own)


def _lost(c: Cleaned, v) -> float:
    """Share of the file's vertices with no vertex of the result within 1e-3 of the mesh's size
    (what a filler threw away or moved)."""
    v = np.asarray(v, np.float64)
    p = np.concatenate([c.positions, v])
    i, j = close_pairs(p, 1e-3 * c.size, max_pairs=100_000_000)
    n = len(c.positions)
    cross = (i < n) != (j < n)
    hit = np.zeros(n, dtype=bool)
    hit[np.where(i[cross] < n, i[cross], j[cross])] = True
    return 1.0 - float(hit.mean())


def _fillers():
    import manifold3d
    import pymeshfix

    def boundary_filler(c):
        t = pymeshfix.PyTMesh()
        t.set_quiet(True)
        t.load_array(c.positions, c.faces.astype(np.int32))
        t.fill_small_boundaries(nbe=0, refine=True)
        return t.return_arrays()

    def whole_cleanup(c):
        return pymeshfix.clean_from_arrays(
            c.positions, c.faces.astype(np.int32), remove_smallest_components=False
        )

    def trimesh_fill(c):
        import trimesh

        m = trimesh.Trimesh(c.positions, c.faces, process=False)
        trimesh.repair.fill_holes(m)
        return m.vertices, m.faces

    def manifold_merge(c):
        mesh = manifold3d.Mesh64(vert_properties=c.positions.copy(), tri_verts=c.faces.astype(np.uint64))
        mesh.merge()
        return np.asarray(mesh.vert_properties)[:, :3], np.asarray(mesh.tri_verts, np.int64)

    return {
        "pymeshfix boundary filler (`repair: holes`)": boundary_filler,
        "pymeshfix whole clean-up": whole_cleanup,
        "trimesh fill_holes": trimesh_fill,
        "manifold3d Mesh.merge": manifold_merge,
    }


def compare_fillers(files: list[Path]) -> dict:
    """Per filler: files closed, median and worst share of faces kept, median time (ms)."""
    opened = []
    for path in files:
        try:
            c = clean(read_mesh(path))
        except MeshFileError:
            continue
        if defects(c):
            opened.append(c)
    out = {"files": len(opened)}
    for name, fill in _fillers().items():
        closed, kept, lost, times, failed = 0, [], [], [], ""
        for c in opened:
            t = time.perf_counter()
            try:
                v, f = fill(c)
            except ImportError as exc:
                failed = f"not run: {exc.name} is not installed"
                break
            times.append(time.perf_counter() - t)
            if _closed(c, v, f):
                closed += 1
                kept.append(_faces_kept(c, v, f))
                lost.append(_lost(c, v))
        out[name] = {
            "closed": closed,
            "kept_median": statistics.median(kept) if kept else None,
            "kept_min": min(kept) if kept else None,
            "lost_median": statistics.median(lost) if lost else None,
            "lost_max": max(lost) if lost else None,
            "ms": 1000 * statistics.median(times) if times else None,
            "note": failed,
        }
    return out


_LARGEST = """
import resource, sys, time
from rigc.meshes.load import load_mesh
from rigc.meshes.errors import MeshFileError
times = []
for _ in range(3):
    t = time.perf_counter()
    try:
        load_mesh(sys.argv[1], None, sys.argv[2] if sys.argv[2] != "-" else None)
    except MeshFileError:
        pass
    times.append(time.perf_counter() - t)
print(sorted(times)[1], resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0)
"""


def largest(files: list[Path]) -> dict:
    """Load time (median of 3, in a fresh process) and that process's peak RSS for the largest file."""
    big = max(files, key=lambda p: p.stat().st_size)
    faces = len(read_mesh(big).faces)
    out = {"file": big.name, "bytes": big.stat().st_size, "triangles": faces}
    for repair in ("-", "holes", "hull"):
        res = subprocess.run(
            [sys.executable, "-c", _LARGEST, str(big), repair],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
            env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"},
        )
        seconds, rss = map(float, res.stdout.split())
        out[repair] = {"s": seconds, "rss_mb": rss}
    return out


def measure(folders=DEFAULT) -> dict:
    files = corpus(folders)
    # first: a child's ru_maxrss starts from this process's size at fork, so measure while it is small
    big = largest(files)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        counts = {
            key: sum(_loads(p, r) for p in files)
            for key, r in (("as is", None), ("holes", "holes"), ("hull", "hull"))
        }
        fillers = compare_fillers(files)
    return {
        "files": len(files),
        "folders": [str(f) for f in folders],
        "loads": counts,
        "fillers": fillers,
        "largest": big,
    }


def report(result: dict) -> str:
    n = result["files"]
    loads = result["loads"]
    lines = [
        f"{n} mesh files ({', '.join(Path(f).name for f in result['folders'])}). Loaded: as is (with the hygiene) "
        f"{loads['as is']}, with `repair: holes` {loads['holes']}, with `repair: hull` {loads['hull']}.",
        "",
        f"Hole fillers on the {result['fillers']['files']} files the hygiene leaves open or non-manifold:",
        "",
        "| filler | closed | faces kept (median / worst) | vertices lost (median / worst) | time (median) |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, r in result["fillers"].items():
        if name == "files":
            continue
        if r["note"]:
            lines.append(f"| {name} | {r['note']} | | | |")
            continue
        kept = f"{r['kept_median']:.4f} / {r['kept_min']:.4f}" if r["kept_median"] is not None else "-"
        lost = f"{r['lost_median']:.4f} / {r['lost_max']:.4f}" if r["lost_median"] is not None else "-"
        lines.append(f"| {name} | {r['closed']} | {kept} | {lost} | {r['ms']:.1f} ms |")
    big = result["largest"]
    lines += [
        "",
        f"The largest, {big['file']} ({big['bytes'] / 2**20:.1f} MiB, {big['triangles']:,} triangles), loaded in a fresh "
        "process (median of 3; peak RSS of the process, Python and numpy included):",
        "",
        "| | time | peak RSS |",
        "|---|---:|---:|",
    ]
    for key, label in (("-", "as is"), ("holes", "`repair: holes`"), ("hull", "`repair: hull`")):
        lines.append(f"| {label} | {big[key]['s']:.2f} s | {big[key]['rss_mb']:.0f} MB |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", action="append", type=Path, help="a folder of mesh files (repeatable)")
    args = ap.parse_args()
    print(report(measure(tuple(args.corpus) if args.corpus else DEFAULT)))


if __name__ == "__main__":
    main()
