"""The renderer's kernel: an orthographic, vectorized z-buffer rasterizer and flat shading, numpy only.

Why this design: rigc must render on any CI box (no GPU, display or network) and give the same
pixels for the same input, so golden images stay meaningful. A small scanline rasterizer in
numpy does that with no native dependency.

One image (`render_mesh`):
1. Project with a `camera.Camera` (orthographic).
2. Rasterize (`rasterize`) at `supersample` x the pixel size. Back faces are culled (the compiled
   mesh is closed and outward-wound). Triangles are split into (triangle, sample row) spans:
   per row, the three edge functions give the exact x interval inside the triangle, so there is
   no per-sample inside test and no Python loop over triangles, rows or samples. Every covered
   sample yields one int64 key (quantized depth << face bits | face id); `np.minimum.at` into a
   flat z-buffer keeps the nearest face, ties broken by face id: deterministic. Work is cut into
   chunks of at most `_CHUNK` candidate samples; triangles taller than a chunk are cut into row
   bands (tiles), so memory stays bounded and cost is linear in triangles + covered samples.
3. Shade: flat (per-face) Lambert normals in camera space, a fixed key light from the upper left
   plus ambient; colours are sRGB, lit in linear light, averaged (box filter) over the
   supersamples, then encoded back to 8-bit sRGB.
"""

from __future__ import annotations

import numpy as np

from rigc.render.camera import Camera, rotate_points

DEFAULT_BACKGROUND = (217 / 255, 217 / 255, 217 / 255)  # "#d9d9d9", a light grey
DEFAULT_SUPERSAMPLE = 3  # 3x3 samples per pixel, box filtered
_MAX_SAMPLES_SIDE = 4096  # big images get fewer samples per pixel (memory: ~24 bytes a sample)

# Light in camera space (x right, y up, z towards the viewer): a key from the upper left front.
_LIGHT = np.array([-0.4, 0.55, 0.73]) / np.linalg.norm([-0.4, 0.55, 0.73])
_AMBIENT = 0.3
_DIFFUSE = 0.7
_CHUNK = 1 << 17  # candidate samples per vectorized chunk: small enough to stay in cache
_KEY_BITS = 62  # depth bits + face-id bits in one non-negative int64 z-buffer key
_EMPTY = np.iinfo(np.int64).max


def supersample_for(size: int) -> int:
    """Samples per pixel side: 3 up to 1365 px, 2 up to 2048 px, then 1."""
    return max(1, min(DEFAULT_SUPERSAMPLE, _MAX_SAMPLES_SIDE // size))


def rasterize(xy: np.ndarray, depth: np.ndarray, faces: np.ndarray, width: int, height: int) -> np.ndarray:
    """The nearest front-facing face at every sample, or -1: a (height, width) int array.

    `xy` (V, 2) are vertex positions in sample units with y UP (sample (i, j) has its centre at
    (i + 0.5, j + 0.5), row j counted from the bottom); `depth` (V,) in [0, 1], smaller = nearer.
    Counter-clockwise triangles (positive area) face the viewer; the others are culled. A sample
    centre on an edge counts as inside (no cracks between neighbours; the z-buffer key decides).
    """
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    empty = np.full((height, width), -1, dtype=np.int32)
    n_faces = len(faces)
    if n_faces == 0:
        return empty
    face_bits = max(1, int(n_faces).bit_length())
    depth_scale = float((1 << (_KEY_BITS - face_bits)) - 1)

    px, py = (
        np.ascontiguousarray(xy[:, 0], dtype=np.float64),
        np.ascontiguousarray(xy[:, 1], dtype=np.float64),
    )
    depth = np.ascontiguousarray(depth, dtype=np.float64)
    i0, i1, i2 = faces[:, 0], faces[:, 1], faces[:, 2]
    x0, x1, x2 = px[i0], px[i1], px[i2]
    y0, y1, y2 = py[i0], py[i1], py[i2]
    area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0)
    ymin = np.minimum(np.minimum(y0, y1), y2)
    ymax = np.maximum(np.maximum(y0, y1), y2)
    xmin = np.minimum(np.minimum(x0, x1), x2)
    xmax = np.maximum(np.maximum(x0, x1), x2)
    # Sample rows and columns whose centres can be inside: ceil(min - 0.5) .. floor(max - 0.5).
    row_lo = np.maximum(np.ceil(ymin - 0.5), 0).astype(np.int64)
    row_hi = np.minimum(np.floor(ymax - 0.5), height - 1).astype(np.int64)
    col_lo = np.maximum(np.ceil(xmin - 0.5), 0)
    col_hi = np.minimum(np.floor(xmax - 0.5), width - 1)
    keep = np.flatnonzero((area > 0) & (row_hi >= row_lo) & (col_hi >= col_lo))
    if len(keep) == 0:
        return empty
    x0, x1, x2, y0, y1, y2, area = (v[keep] for v in (x0, x1, x2, y0, y1, y2, area))
    d0, d1, d2 = depth[i0[keep]], depth[i1[keep]], depth[i2[keep]]
    row_lo, row_hi, col_lo, col_hi = row_lo[keep], row_hi[keep], col_lo[keep], col_hi[keep]

    # Along a sample row, each edge bounds x on one side: x = m * py + q on the edge. Edges going
    # down (CCW, y up) bound from the left, edges going up from the right; horizontal edges lie
    # at the triangle's top or bottom, which the row range already enforces. A triangle has at
    # most two edges per side: slots L1, L2, R1, R2 (an unused slot is an infinite bound).
    sides = {True: [], False: []}  # per side: (m, q, used) of each of the three edges
    for xa, ya, xb, yb in ((x0, y0, x1, y1), (x1, y1, x2, y2), (x2, y2, x0, y0)):
        dy = yb - ya
        with np.errstate(divide="ignore", invalid="ignore"):
            m = (xb - xa) / dy
        q = xa - m * ya
        for left, used in ((True, dy < 0), (False, dy > 0)):
            unused_q = -np.inf if left else np.inf
            sides[left].append((np.where(used, m, 0.0), np.where(used, q, unused_q), used))
    slots = []
    for left in (True, False):
        (m0, q0, u0), (m1, q1, u1), (m2, q2, _) = sides[left]
        # First used edge, then the other one (or an unused edge: an infinite bound).
        slots.append((np.where(u0, m0, np.where(u1, m1, m2)), np.where(u0, q0, np.where(u1, q1, q2))))
        both = u0 & u1
        slots.append((np.where(both, m1, m2), np.where(both, q1, q2)))
    (lm1, lq1), (lm2, lq2), (rm1, rq1), (rm2, rq2) = slots
    # Depth plane d = zx * x + zy * y + z0 (evaluated per row, then clamped, see below).
    zx = ((d1 - d0) * (y2 - y0) - (d2 - d0) * (y1 - y0)) / area
    zy = ((d2 - d0) * (x1 - x0) - (d1 - d0) * (x2 - x0)) / area
    z0 = d0 - zx * x0 - zy * y0
    dmin = np.minimum(np.minimum(d0, d1), d2)
    dmax = np.maximum(np.maximum(d0, d1), d2)

    # Work units: (triangle, band of rows). A triangle whose bounding box exceeds a chunk is cut
    # into bands of rows (tiles) so that every unit fits in one chunk.
    n_rows = row_hi - row_lo + 1
    n_cols = (col_hi - col_lo + 1).astype(np.int64)
    band_rows = np.maximum(1, _CHUNK // n_cols)  # rows per band: at most about one chunk
    bands = -(-n_rows // band_rows)
    unit_tri = np.repeat(np.arange(len(keep)), bands)
    band_index = np.arange(len(unit_tri)) - np.repeat(np.cumsum(bands) - bands, bands)
    unit_lo = row_lo[unit_tri] + band_index * band_rows[unit_tri]
    unit_hi = np.minimum(unit_lo + band_rows[unit_tri] - 1, row_hi[unit_tri])
    cum = np.cumsum((unit_hi - unit_lo + 1) * n_cols[unit_tri])
    chunk_of = (cum - 1) // _CHUNK  # each chunk holds at most about 2 * _CHUNK candidates
    starts = np.flatnonzero(np.r_[True, chunk_of[1:] != chunk_of[:-1]])
    ends = np.r_[starts[1:], len(unit_tri)]

    zbuf = np.full(width * height, _EMPTY, dtype=np.int64)
    ramp_all = np.arange(4 * _CHUNK + width, dtype=np.int64)
    for s, e in zip(starts.tolist(), ends.tolist(), strict=True):
        tri = unit_tri[s:e]
        nr = unit_hi[s:e] - unit_lo[s:e] + 1
        # One entry per (triangle, sample row).
        r = np.repeat(tri, nr)
        row = np.repeat(unit_lo[s:e] - (np.cumsum(nr) - nr), nr) + np.arange(len(r))
        yc = row + 0.5
        xlo = np.maximum(np.maximum(lm1[r] * yc + lq1[r], lm2[r] * yc + lq2[r]), col_lo[r] + 0.5)
        xhi = np.minimum(np.minimum(rm1[r] * yc + rq1[r], rm2[r] * yc + rq2[r]), col_hi[r] + 0.5)
        c_lo = np.ceil(xlo - 0.5)
        c_hi = np.floor(xhi - 0.5)
        count = np.maximum(c_hi - c_lo + 1.0, 0.0).astype(np.int64)
        total = int(count.sum())
        if total == 0:
            continue
        # Depth at the row's first and last covered sample, clamped to the triangle's range
        # (robust for slivers), then linear in between.
        base = zy[r] * yc + z0[r]
        zxr = zx[r]
        d_lo = np.clip(zxr * (c_lo + 0.5) + base, dmin[r], dmax[r])
        d_hi = np.clip(zxr * (c_hi + 0.5) + base, dmin[r], dmax[r])
        slope = np.where(count > 1, (d_hi - d_lo) / np.maximum(count - 1, 1), 0.0)
        first = np.cumsum(count) - count  # ramp value of each row's first sample
        ramp = ramp_all[:total]
        pixel = ramp + np.repeat(row * width + c_lo.astype(np.int64) - first, count)
        dz = np.repeat(slope, count) * ramp + np.repeat(d_lo - slope * first, count)
        key = (np.clip(dz, 0.0, 1.0) * depth_scale).astype(np.int64) << face_bits
        key |= np.repeat(keep[r], count)
        np.minimum.at(zbuf, pixel, key)

    face = np.where(zbuf == _EMPTY, -1, zbuf & ((1 << face_bits) - 1))
    return face.astype(np.int32 if n_faces < 2**31 else np.int64).reshape(height, width)


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


def render_mesh(
    points: np.ndarray,
    faces: np.ndarray,
    camera: Camera,
    size: int,
    palette: np.ndarray,
    face_color: np.ndarray | None = None,
    corner_color: np.ndarray | None = None,
    background: tuple[float, float, float] = DEFAULT_BACKGROUND,
    supersample: int = DEFAULT_SUPERSAMPLE,
) -> np.ndarray:
    """Render one image: (size, size, 3) uint8 sRGB, row 0 at the top.

    `palette` (K, 3) holds sRGB colours in 0..1; `face_color` (F,) picks one per face, or
    `corner_color` (F, 3) one per triangle corner, and then every sample takes the colour of its
    triangle's nearest corner (largest barycentric weight).
    """
    faces = np.asarray(faces, dtype=np.int64)
    n = size * supersample
    cam = rotate_points(points, camera.rotation)
    scale = n / camera.extent
    xy = np.empty((len(cam), 2))
    xy[:, 0] = (cam[:, 0] - camera.center[0]) * scale + n / 2.0
    xy[:, 1] = (cam[:, 1] - camera.center[1]) * scale + n / 2.0
    if len(cam):
        zlo, zhi = float(cam[:, 2].min()), float(cam[:, 2].max())
        depth = (zhi - cam[:, 2]) / max(zhi - zlo, 1e-12)
    else:
        depth = np.zeros(0)
    face = rasterize(xy, depth, faces, n, n)[::-1]  # rows from the top; -1 = background

    # Flat Lambert shading per face, in camera space.
    e1 = cam[faces[:, 1]] - cam[faces[:, 0]]
    e2 = cam[faces[:, 2]] - cam[faces[:, 0]]
    nx = e1[:, 1] * e2[:, 2] - e1[:, 2] * e2[:, 1]
    ny = e1[:, 2] * e2[:, 0] - e1[:, 0] * e2[:, 2]
    nz = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    length = np.maximum(np.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)
    shade = _AMBIENT + _DIFFUSE * np.maximum((nx * _LIGHT[0] + ny * _LIGHT[1] + nz * _LIGHT[2]) / length, 0.0)

    # A table of linear colours (one per face, or per face corner) with the background last
    # (index -1); every sample indexes it, and the box filter sums the supersample sub-images.
    linear_palette = srgb_to_linear(np.asarray(palette, dtype=np.float64).reshape(-1, 3))
    bg = srgb_to_linear(np.asarray(background, dtype=np.float64))[None]
    if corner_color is not None:
        covered = np.flatnonzero(face.ravel() >= 0)
        f = face.ravel()[covered]
        corner = _nearest_corner(xy, faces, f, covered, n)
        lit = linear_palette[np.asarray(corner_color).reshape(-1)] * np.repeat(shade, 3)[:, None]
        index = np.full(n * n, -1, dtype=np.int64)
        index[covered] = f * 3 + corner
        index = index.reshape(n, n)
    else:
        chosen = np.zeros(len(faces), dtype=np.int64) if face_color is None else np.asarray(face_color)
        lit = linear_palette[chosen] * shade[:, None]
        index = face
    lut = np.vstack([lit, bg]).astype(np.float32)
    acc = np.zeros((size, size, 3), dtype=np.float32)
    for i in range(supersample):
        for j in range(supersample):
            acc += lut.take(index[i::supersample, j::supersample], axis=0)
    pixels = acc.astype(np.float64) / float(supersample * supersample)
    return np.floor(linear_to_srgb(pixels) * 255.0 + 0.5).astype(np.uint8)


def _nearest_corner(xy: np.ndarray, faces: np.ndarray, f: np.ndarray, flat: np.ndarray, n: int) -> np.ndarray:
    """For samples (flat indices into the top-down n x n grid) on faces f: corner 0, 1 or 2."""
    row_top, col = np.divmod(flat, n)
    px = col + 0.5
    py = (n - 1 - row_top) + 0.5  # back to y-up sample coordinates
    x = xy[:, 0][faces[f]]
    y = xy[:, 1][faces[f]]
    # Barycentric weight of corner k is the edge function of the opposite edge (same area).
    w = np.empty((len(f), 3))
    for k in range(3):
        a, b = (k + 1) % 3, (k + 2) % 3
        w[:, k] = (x[:, b] - x[:, a]) * (py - y[:, a]) - (y[:, b] - y[:, a]) * (px - x[:, a])
    return np.argmax(w, axis=1)
