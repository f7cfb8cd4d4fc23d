"""Renderer timing: median of 5 renders, by triangle count (at 512 px) and by image size.

Run: .venv/bin/python bench/render_bench.py [--repeat N] [--supersample S]

The synthetic mesh is a 4 x 4 grid of UV spheres (overlapping a little, so there is real depth
complexity) whose tessellation is chosen to reach ~50k, 100k, 200k and 400k triangles; it covers
about half the image, seen three-quarter. The ratio columns compare each row with the first one, so
linearity can be judged: time / triangles (or time / pixels) should stay roughly flat.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rigc.render.camera import frame_camera  # noqa: E402
from rigc.render.raster import DEFAULT_SUPERSAMPLE, render_mesh  # noqa: E402


def uv_sphere(rings: int, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed, outward-wound UV sphere of radius 1 with 2 * segments * (rings - 1) triangles."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    ring_pts = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    points = np.vstack([[0.0, 1.0, 0.0], ring_pts, [0.0, -1.0, 0.0]])
    top, bottom = 0, len(points) - 1
    idx = np.arange(segments)
    nxt = (idx + 1) % segments
    faces = [np.stack([np.full(segments, top), 1 + idx, 1 + nxt], axis=1)]
    for r in range(rings - 2):
        a = 1 + r * segments + idx
        b = 1 + r * segments + nxt
        c = a + segments
        d = b + segments
        faces += [np.stack([a, c, d], axis=1), np.stack([a, d, b], axis=1)]
    last = 1 + (rings - 2) * segments
    faces.append(np.stack([last + idx, np.full(segments, bottom), last + nxt], axis=1))
    faces = np.vstack(faces)
    # Make the winding outward (counter-clockwise seen from outside).
    v0, v1, v2 = points[faces[:, 0]], points[faces[:, 1]], points[faces[:, 2]]
    outward = np.einsum("ij,ij->i", np.cross(v1 - v0, v2 - v0), v0 + v1 + v2) > 0
    faces[~outward] = faces[~outward][:, ::-1]
    return points, faces


def sphere_grid(target_triangles: int, grid: int = 4) -> tuple[np.ndarray, np.ndarray]:
    per_sphere = target_triangles / (grid * grid)
    segments = max(8, int(round(np.sqrt(per_sphere))))
    rings = max(3, int(round(per_sphere / (2 * segments))) + 1)
    pts, fcs = uv_sphere(rings, segments)
    points, faces = [], []
    for k in range(grid * grid):
        i, j = divmod(k, grid)
        offset = np.array([i * 1.8, j * 1.8, 0.3 * ((i + j) % 2)])
        faces.append(fcs + len(pts) * k)
        points.append(pts + offset)
    return np.vstack(points), np.vstack(faces)


def time_render(points, faces, size: int, repeat: int, supersample: int) -> float:
    camera = frame_camera([points], "three-quarter")
    palette = np.array([[0.6, 0.6, 0.6]])
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        render_mesh(points, faces, camera, size, palette, supersample=supersample)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


TRIANGLE_TARGETS = (50_000, 100_000, 200_000, 400_000)
SIZES = (256, 512, 1024)


def measure(repeat: int = 5, supersample: int = DEFAULT_SUPERSAMPLE) -> dict:
    """Median render seconds by triangle count (512 px) and by image size (200k triangles)."""
    by_triangles = []
    for target in TRIANGLE_TARGETS:
        points, faces = sphere_grid(target)
        by_triangles.append((len(faces), time_render(points, faces, 512, repeat, supersample)))
    points, faces = sphere_grid(200_000)
    by_size = [(size, time_render(points, faces, size, repeat, supersample)) for size in SIZES]
    return {
        "repeat": repeat,
        "supersample": supersample,
        "by_triangles": by_triangles,
        "by_size": by_size,
        "size_triangles": len(faces),
    }


def report(m: dict) -> str:
    """Markdown tables; ratio columns compare each row with the first (flat = linear)."""
    ss, rep = m["supersample"], m["repeat"]
    lines = [
        f"512 x 512 px, {ss}x{ss} supersampling, median of {rep}; a 4 x 4 grid of UV spheres seen three-quarter.",
        "",
        "| triangles | seconds | x time | x triangles | us per 1k triangles |",
        "|---:|---:|---:|---:|---:|",
    ]
    t0, n0 = m["by_triangles"][0][1], m["by_triangles"][0][0]
    for n, t in m["by_triangles"]:
        lines.append(f"| {n:,} | {t:.3f} | {t / t0:.2f} | {n / n0:.2f} | {1e3 * t / (n / 1e3):.1f} |")
    lines += [
        "",
        f"{m['size_triangles']:,} triangles by image size:",
        "",
        "| pixels | seconds | x time | x pixels |",
        "|---|---:|---:|---:|",
    ]
    t0, p0 = m["by_size"][0][1], m["by_size"][0][0] ** 2
    for size, t in m["by_size"]:
        lines.append(f"| {size} x {size} | {t:.3f} | {t / t0:.2f} | {size * size / p0:.2f} |")
    return "\n".join(lines)


def render_200k(m: dict) -> float:
    """The target's number: seconds for 512 x 512 of the ~200k-triangle mesh."""
    return min(m["by_triangles"], key=lambda row: abs(row[0] - 200_000))[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--supersample", type=int, default=DEFAULT_SUPERSAMPLE)
    args = parser.parse_args()
    print(report(measure(args.repeat, args.supersample)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
