"""A headless CPU renderer: an orthographic, vectorized z-buffer rasterizer in numpy.

Why this design: rigc must render on any CI box (no GPU, display or network) and give the same
pixels for the same input, so golden images stay meaningful. A small scanline
rasterizer in numpy does that with no native dependency beyond numpy and OpenImageIO (for PNG).

Pipeline of one image (`render_mesh`):
1. Camera (`frame_camera`): an orthographic view (front, side, top, three-quarter) of the rig's
   up axis, framing the 2D bounds of ALL poses given, so every pose of a spec shares one framing.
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

Colouring: by part (the part colours) or by bone: each vertex's joint gets a colour from a fixed
golden-ratio hue palette, and every sample takes the joint of the triangle corner nearest to it
(largest barycentric weight), so a wrongly bound vertex shows as a wrong-coloured patch.

PNG files are written and read with OpenImageIO (imported lazily).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rigc.arrays import column_bounds

VIEWS = ("front", "side", "top", "three-quarter")
COLOR_BY = ("part", "bone")
DEFAULT_BACKGROUND = (217 / 255, 217 / 255, 217 / 255)  # "#d9d9d9", a light grey
DEFAULT_SUPERSAMPLE = 3  # 3x3 samples per pixel, box filtered
_MAX_SAMPLES_SIDE = 4096  # big images get fewer samples per pixel (memory: ~24 bytes a sample)


def supersample_for(size: int) -> int:
    """Samples per pixel side: 3 up to 1365 px, 2 up to 2048 px, then 1."""
    return max(1, min(DEFAULT_SUPERSAMPLE, _MAX_SAMPLES_SIDE // size))


# Light in camera space (x right, y up, z towards the viewer): a key from the upper left front.
_LIGHT = np.array([-0.4, 0.55, 0.73]) / np.linalg.norm([-0.4, 0.55, 0.73])
_AMBIENT = 0.3
_DIFFUSE = 0.7
_MARGIN = 0.05  # fraction of the framed extent left free on every side
_CHUNK = 1 << 17  # candidate samples per vectorized chunk: small enough to stay in cache
_KEY_BITS = 62  # depth bits + face-id bits in one non-negative int64 z-buffer key
_EMPTY = np.iinfo(np.int64).max

# Rig axes -> canonical Y-up axes. Z-up: (x, y, z) -> (x, z, -y), so the rig's +Z is image-up
# and the front view (canonical -Z) looks along the rig's +Y, as Blender's front view does.
_TO_Y_UP = {
    "Y": np.eye(3),
    "Z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
}


def _view_basis(view: str) -> np.ndarray:
    """Rows: image right, image up, towards the viewer; in canonical Y-up axes."""
    if view == "front":  # camera on +Z looking along -Z
        return np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]])
    if view == "side":  # camera on +X looking along -X
        return np.array([[0.0, 0, -1], [0, 1, 0], [1, 0, 0]])
    if view == "top":  # camera above looking down; the rig's front (+Z) at the image bottom
        return np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    if view == "three-quarter":  # 45 degrees round from the front towards +X, 30 degrees up
        az, el = math.radians(45.0), math.radians(30.0)
        back = np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])
        right = np.cross([0.0, 1.0, 0.0], back)
        right /= np.linalg.norm(right)
        up = np.cross(back, right)
        return np.array([right, up, back])
    raise ValueError(f"unknown view '{view}'; use one of {', '.join(VIEWS)}")


def view_rotation(view: str, up_axis: str = "Y") -> np.ndarray:
    """The 3x3 rotation from rig (model) axes to camera axes (x right, y up, z to the viewer)."""
    return _view_basis(view) @ _TO_Y_UP[up_axis]


def _rotate(points: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """points @ rotation.T, elementwise: exact IEEE products and sums, so the same on every
    machine (a BLAS matmul may reorder or fuse them), and no BLAS thread start-up."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    out = np.empty((len(p), len(rotation)))
    for k, (a, b, c) in enumerate(np.asarray(rotation, dtype=np.float64).tolist()):
        out[:, k] = x * a + y * b + z * c
    return out


@dataclass(frozen=True)
class Camera:
    """An orthographic camera: rotation to camera axes, the framed centre and square extent."""

    view: str
    rotation: np.ndarray  # (3, 3) model -> camera
    center: tuple[float, float]  # camera-space (x, y) at the image centre
    extent: float  # model units spanned by the image width (= height)


def frame_camera(point_sets: list[np.ndarray], view: str, up_axis: str = "Y") -> Camera:
    """A camera whose square image holds every point of every set (all poses), with a margin."""
    rot = view_rotation(view, up_axis)
    lo = np.full(2, np.inf)
    hi = np.full(2, -np.inf)
    for pts in point_sets:
        if len(pts):
            xy = _rotate(pts, rot[:2])
            xy_lo, xy_hi = column_bounds(xy)
            lo = np.minimum(lo, xy_lo)
            hi = np.maximum(hi, xy_hi)
    if not np.all(np.isfinite(lo)):
        lo, hi = np.zeros(2), np.ones(2)
    span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-9))
    center = (lo + hi) / 2.0
    return Camera(view, rot, (float(center[0]), float(center[1])), span * (1.0 + 2.0 * _MARGIN))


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


def bone_palette(n: int) -> np.ndarray:
    """n distinct sRGB colours (n, 3): hues stepped by the golden ratio, fixed saturations."""
    i = np.arange(n, dtype=np.float64)
    h = (0.08 + i * 0.6180339887498949) % 1.0
    s = np.where(i % 2 == 0, 0.75, 0.5)
    v = np.where(i % 3 == 1, 0.75, 0.95)
    return _hsv_to_rgb(h, s, v)


def _hsv_to_rgb(h: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    k = np.stack([(5.0 + h * 6.0) % 6.0, (3.0 + h * 6.0) % 6.0, (1.0 + h * 6.0) % 6.0], axis=1)
    return v[:, None] - v[:, None] * s[:, None] * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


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
    cam = _rotate(points, camera.rotation)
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


# ---- rigs ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class RigScene:
    """A compiled rig with its posed vertices for every pose (rest first), ready to render."""

    compiled: object  # rigc.compiler.CompiledRig
    pose_names: tuple[str, ...]
    posed: tuple[np.ndarray, ...]

    @classmethod
    def from_compiled(cls, compiled) -> RigScene:
        poses = compiled.rig.all_poses()
        return cls(compiled, tuple(p.name for p in poses), tuple(compiled.posed_points(p) for p in poses))

    def camera(self, view: str) -> Camera:
        """The shared camera of a view: it frames every pose of the spec."""
        return frame_camera(list(self.posed), view, self.compiled.rig.up_axis)

    def render(
        self,
        pose: str,
        view: str = "front",
        size: int = 512,
        color_by: str = "part",
        background: tuple[float, float, float] = DEFAULT_BACKGROUND,
        camera: Camera | None = None,
        supersample: int | None = None,
    ) -> np.ndarray:
        """One pose as (size, size, 3) uint8; supersampling by default from `supersample_for`."""
        compiled = self.compiled
        supersample = supersample or supersample_for(size)
        points = self.posed[self.pose_names.index(pose)]
        camera = camera or self.camera(view)
        common = {"background": background, "supersample": supersample}
        if color_by == "bone":
            palette = bone_palette(len(compiled.rig.joints))
            corners = np.asarray(compiled.joint_of_vertex)[compiled.faces]
            return render_mesh(points, compiled.faces, camera, size, palette, corner_color=corners, **common)
        if color_by != "part":
            raise ValueError(f"unknown colouring '{color_by}'; use one of {', '.join(COLOR_BY)}")
        palette = np.array([p.color for p in compiled.rig.parts], dtype=np.float64)
        return render_mesh(
            points, compiled.faces, camera, size, palette, face_color=compiled.face_part, **common
        )


def parse_color(text: str) -> tuple[float, float, float]:
    """'#rrggbb' -> (r, g, b) in 0..1; ValueError otherwise."""
    t = text.strip()
    if len(t) != 7 or t[0] != "#" or any(ch not in "0123456789abcdefABCDEF" for ch in t[1:]):
        raise ValueError(f"invalid colour '{text}'; use '#rrggbb'")
    return tuple(int(t[k : k + 2], 16) / 255.0 for k in (1, 3, 5))  # type: ignore[return-value]


# ---- contact sheets -------------------------------------------------------------------------


def contact_sheet(
    images: list[np.ndarray], labels: list[str], background: tuple[float, float, float] = DEFAULT_BACKGROUND
) -> np.ndarray:
    """A grid of equally sized uint8 images, each labelled at its top left (OpenImageIO text)."""
    import OpenImageIO as oiio

    n = len(images)
    cols = max(1, math.ceil(math.sqrt(n)))
    rows = max(1, math.ceil(n / cols))
    h, w = images[0].shape[:2]
    gap = max(2, w // 64)
    sheet = np.empty((rows * h + (rows + 1) * gap, cols * w + (cols + 1) * gap, 3), dtype=np.float32)
    sheet[:] = np.asarray(background, dtype=np.float32) * 0.8
    for k, img in enumerate(images):
        r, c = divmod(k, cols)
        y, x = gap + r * (h + gap), gap + c * (w + gap)
        sheet[y : y + h, x : x + w] = img.astype(np.float32) / 255.0
    buf = oiio.ImageBuf(np.ascontiguousarray(sheet))
    font = max(12, w // 18)
    for k, label in enumerate(labels):
        r, c = divmod(k, cols)
        y, x = gap + r * (h + gap), gap + c * (w + gap)
        if not oiio.ImageBufAlgo.render_text(
            buf, x + font // 2, y + font + font // 3, label, font, "", [0.1, 0.1, 0.1]
        ):
            raise RuntimeError(f"OpenImageIO could not draw text: {oiio.geterror()}")
    out = buf.get_pixels(oiio.FLOAT)
    return np.floor(np.clip(out, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


# ---- PNG i/o ---------------------------------------------------------------------------------


def write_png(path: Path, pixels: np.ndarray, metadata: dict[str, str] | None = None) -> None:
    """Write a (H, W, 3) uint8 image as PNG with string metadata (OpenImageIO)."""
    import OpenImageIO as oiio

    h, w, ch = pixels.shape
    spec = oiio.ImageSpec(w, h, ch, oiio.UINT8)
    for key, value in (metadata or {}).items():
        spec.attribute(key, str(value))
    out = oiio.ImageOutput.create(str(path))
    if out is None:
        raise OSError(f"cannot write {path}: {oiio.geterror()}")
    try:
        if not out.open(str(path), spec) or not out.write_image(np.ascontiguousarray(pixels)):
            raise OSError(f"cannot write {path}: {out.geterror()}")
    finally:
        out.close()


def read_png(path: Path) -> tuple[np.ndarray, dict[str, str]]:
    """(pixels (H, W, C) uint8, string metadata) of an image file; OSError if unreadable."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise OSError(f"cannot read {path}: {oiio.geterror()}")
    try:
        spec = inp.spec()
        pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.UINT8)
        meta = {p.name: p.value for p in spec.extra_attribs if isinstance(p.value, str)}
    finally:
        inp.close()
    if pixels is None:
        raise OSError(f"cannot read {path}")
    return np.asarray(pixels).reshape(spec.height, spec.width, spec.nchannels), meta


def image_metadata(rig_name: str, pose: str, view: str, color_by: str, **extra: str) -> dict[str, str]:
    """The PNG metadata of a rigc render: spec name, pose, view and rigc version."""
    from rigc import __version__

    meta = {
        "ImageDescription": f"rigc {__version__} render: spec {rig_name}, pose {pose}, view {view}, colour by {color_by}",
        "Software": f"rigc {__version__}",
        "rigc:spec": rig_name,
        "rigc:pose": pose,
        "rigc:view": view,
        "rigc:color_by": color_by,
        "rigc:version": __version__,
    }
    meta.update(extra)
    return meta
