"""The shortcuts that make smooth skinning fast (issue 19) give exactly what doing everything
again gives: on smooth variants of the examples and the smooth test rig, the incremental
refinement (steep flags kept, twins carried through splits, flips that look only at new faces
and pending quads, verdicts kept per edge), the binding of new midpoints only, the kept seed
points and the sorted merges are each swapped for the plain computation they replace, and the
compiled mesh and influences must be the same arrays, bit for bit. The small helpers are also
checked against the numpy call they stand for on random data with ties.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import rigc.geometry.fields as fields_mod
import rigc.geometry.parts as parts_mod
import rigc.geometry.refine as refine
import rigc.geometry.rows as rows_mod
import rigc.geometry.seams as seams_mod
import rigc.geometry.smooth as smooth
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.binding import bind_rigid
from rigc.geometry.fields import Fields, merge_fields
from rigc.geometry.seams import Seams, seam_spans
from rigc.geometry.weights import _heaviest_first
from rigc.meshes.measure import triangle_normals

ROOT = Path(__file__).resolve().parent.parent
RIGS = ("biped", "quadruped", "snake", "palm_corner_finger")


def _rig(name: str):
    if name == "palm_corner_finger":
        return load_rig(ROOT / "tests" / "specs" / "smooth" / f"{name}.yaml")
    return dataclasses.replace(load_rig(ROOT / "examples" / f"{name}.yaml"), skinning="smooth")


def _arrays(c) -> list[np.ndarray]:
    return [
        c.points,
        c.faces,
        c.face_part,
        c.joint_of_vertex,
        c.influences.joints,
        c.influences.weights,
        c.band_width,
    ]


def _gaps(sets: list[np.ndarray]) -> np.ndarray:
    """(G, G) smallest distance between every two point sets, by every point pair: what
    `seam_spans` measured before it skipped pairs (the same expression, so the same bits)."""
    centre = np.concatenate(sets).mean(axis=0)
    cols = [np.ascontiguousarray((s - centre).T) for s in sets]
    sq = [c[0] * c[0] + c[1] * c[1] + c[2] * c[2] for c in cols]
    gaps = np.full((len(sets), len(sets)), np.inf)
    for i in range(len(sets)):
        a = cols[i]
        for k in range(i + 1, len(sets)):
            b = cols[k]
            dot = (
                a[0][:, None] * b[0][None, :] + a[1][:, None] * b[1][None, :] + a[2][:, None] * b[2][None, :]
            )
            d2 = float((sq[i][:, None] + sq[k][None, :] - 2.0 * dot).min(initial=np.inf))
            gaps[i, k] = gaps[k, i] = np.sqrt(max(d2, 0.0))
    return gaps


def _every_span(points, seams: Seams, joint_length, need=None) -> np.ndarray:
    """`seam_spans` exact everywhere, every two seams of a bone measured vertex pair by pair."""
    pts = np.asarray(points, dtype=np.float64)
    span = np.asarray(joint_length, dtype=np.float64)[seams.pairs].copy()
    side_bone = seams.pairs.reshape(-1)
    for bone in np.unique(side_bone):
        group = np.flatnonzero(side_bone == bone)
        if len(group) > 1:
            gaps = _gaps([pts[seams.seeds_of(g // 2)] for g in group])
            child = group % 2 == 1  # two seams where the bone is the descendant, meeting: one place
            gaps[np.ix_(child, child)] = np.where(
                gaps[np.ix_(child, child)] == 0.0, np.inf, gaps[np.ix_(child, child)]
            )
            span.flat[group] = np.minimum(span.flat[group], gaps.min(axis=1))
    return span


def _from_scratch(monkeypatch: pytest.MonkeyPatch) -> dict:
    """Swap every shortcut for the computation it replaces; count that each swap was used."""
    used = dict.fromkeys(("steep", "twins", "look", "verdict", "rebind", "seeds", "spans"), 0)

    def steep_after(self, half, kept, split_faces, band, by_home):
        used["steep"] += 1
        return refine.steep_edges(self.faces, self.part_bone[self.part], self.fields, band, len(self.points))

    def carry_twins(twin, kept, faces):
        used["twins"] += 1
        return refine._twins(faces)

    flip_rounds = refine._flip_rounds

    def every_edge(points, faces, part, tol, look, twin, max_rounds=200):
        used["look"] += look is not None
        return flip_rounds(points, faces, part, tol, None, twin, max_rounds)

    candidates = refine._flip_candidates

    def measure_all(points, f, part, twin, active, tol, verdict):
        used["verdict"] += 1
        verdict[0][:] = False  # nothing known: every edge looked at is measured
        return candidates(points, f, part, twin, active, tol, verdict)

    def rebind(refined, rigid, part_bone, rank):
        used["rebind"] += 1
        n = len(refined.points)
        return bind_rigid(refined.faces, refined.face_part, part_bone, rank, n).joint_of_vertex

    seam_fields = fields_mod.seam_fields

    def no_cache(*args, cache=None, **kwargs):
        used["seeds"] += cache is not None
        return seam_fields(*args, **kwargs)

    def every_span(points, seams, joint_length, need=None):
        used["spans"] += 1
        return _every_span(points, seams, joint_length)

    monkeypatch.setattr(smooth, "seam_spans", every_span)
    monkeypatch.setattr(refine._Zone, "_steep_after", steep_after)
    monkeypatch.setattr(refine, "_carry_twins", carry_twins)
    monkeypatch.setattr(refine, "_flip_rounds", every_edge)
    monkeypatch.setattr(refine, "_flip_candidates", measure_all)
    monkeypatch.setattr(smooth, "_rebind", rebind)
    monkeypatch.setattr(refine, "seam_fields", no_cache)
    monkeypatch.setattr(smooth, "seam_fields", no_cache)
    return used


@pytest.mark.parametrize("name", RIGS)
def test_shortcuts_give_what_doing_everything_again_gives(name, monkeypatch):
    rig = _rig(name)
    fast = compile_rig(rig)
    used = _from_scratch(monkeypatch)
    plain = compile_rig(rig)
    for a, b in zip(_arrays(fast), _arrays(plain), strict=True):
        assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    assert all(used[k] for k in ("steep", "twins", "verdict", "rebind", "seeds", "spans")), used
    if used["steep"] > 1:  # a second refinement round: its flips looked at a part of the zone
        assert used["look"]


def test_merge_fields_sorted_and_unsorted_agree_with_lexsort():
    rng = np.random.default_rng(5)
    keys = rng.choice(40 * 1000, size=3000, replace=False)
    field, vertex = keys // 1000, keys % 1000
    dist, source = rng.random(3000), rng.integers(0, 50, 3000)
    cut = rng.random(3000) < 0.3
    order = np.lexsort((vertex, field))
    want = Fields(field[order], vertex[order], dist[order], source[order])

    def part(mask, sort):
        k = np.flatnonzero(mask)
        k = k[np.lexsort((vertex[k], field[k]))] if sort else rng.permutation(k)
        return Fields(field[k], vertex[k], dist[k], source[k])

    for sort in (True, False):
        got = merge_fields(part(cut, sort), part(~cut, sort))
        for a, b in zip(dataclasses.astuple(got), dataclasses.astuple(want), strict=True):
            assert np.array_equal(a, b)


def test_merge_by_part_is_a_stable_sort_by_part():
    rng = np.random.default_rng(7)
    part_a = np.sort(rng.integers(0, 30, 500))
    part_b = rng.integers(0, 30, 120)
    faces_a = rng.integers(0, 1000, (500, 3))
    faces_b = rng.integers(0, 1000, (120, 3))
    part = np.concatenate([part_a, part_b])
    order = np.argsort(part, kind="stable")
    for pa, fa in ((part_a, faces_a), (rng.permutation(part_a), faces_a)):  # sorted, and not
        faces, got_part = refine._merge_by_part(fa, pa, faces_b, part_b)
        want = np.argsort(np.concatenate([pa, part_b]), kind="stable")
        assert np.array_equal(got_part, np.concatenate([pa, part_b])[want])
        assert np.array_equal(faces, np.concatenate([fa, faces_b])[want])
    assert np.array_equal(refine._merge_by_part(faces_a, part_a, faces_b, part_b)[1], part[order])


def test_heaviest_first_orders_as_the_three_key_lexsort():
    rng = np.random.default_rng(3)
    n = 4000
    vertex = np.sort(rng.integers(0, 700, n))
    weight = rng.choice([0.125, 0.25, 0.5, 0.3, 1.0 / 3.0], n)  # many ties
    joint = rng.integers(0, 40, n)
    key = vertex * 40 + joint
    _, first = np.unique(key, return_index=True)  # (vertex, joint) pairs are distinct there
    vertex, weight, joint = vertex[first], weight[first], joint[first]
    assert np.array_equal(_heaviest_first(vertex, weight, joint), np.lexsort((joint, -weight, vertex)))


def test_cross_matches_numpy_bit_for_bit():
    rng = np.random.default_rng(11)
    x = rng.standard_normal((5000, 3)) * rng.uniform(0, 1e3, (5000, 1))
    y = rng.standard_normal((5000, 3))
    assert refine._cross(x, y).tobytes() == np.cross(x, y).tobytes()


def test_seam_spans_exact_below_the_need_and_at_least_it_elsewhere():
    """Random bones of 2-5 seams (rings, clouds, seams sharing vertices, far apart and
    overlapping): against every vertex pair measured, the spans are the same bits wherever
    they are below `need` (everywhere without one), and at least `need` elsewhere."""
    rng = np.random.default_rng(13)
    skipped = 0
    for _ in range(60):
        n_joints = int(rng.integers(3, 9))
        points, seed_pair, seed_vertex, pairs = [], [], [], []
        for _ in range(int(rng.integers(1, 12))):
            pairs.append(sorted(rng.choice(n_joints, 2, replace=False).tolist()))
        pairs = np.unique(np.array(pairs, dtype=np.int64), axis=0)
        scale = 10.0 ** rng.uniform(-2, 2)
        for p in range(len(pairs)):
            n = int(rng.integers(1, 50))
            if rng.random() < 0.5:  # a ring somewhere along an axis
                a = rng.uniform(0, 2 * np.pi, n)
                ring = np.stack([np.cos(a), np.full(n, rng.uniform(-3, 3)), np.sin(a)], axis=1)
                pts = scale * (ring * rng.uniform(0.2, 1.0) + rng.normal(size=3))
            else:
                pts = scale * (rng.normal(size=(n, 3)) * rng.uniform(0.01, 1) + rng.normal(size=3) * 3)
            ids = len(points) + np.arange(n) if points else np.arange(n)
            if points and rng.random() < 0.3:  # a vertex shared with an earlier seam
                ids[0] = rng.integers(0, len(points))
            points.extend(pts)
            seed_pair.extend([p] * n)
            seed_vertex.extend(ids.tolist())
        points = np.array(points)
        order = np.lexsort((seed_vertex, seed_pair))
        key = np.array(seed_pair)[order] * 10**6 + np.array(seed_vertex)[order]
        keep = np.r_[True, key[1:] != key[:-1]]
        seams = Seams(pairs, np.array(seed_pair)[order][keep], np.array(seed_vertex)[order][keep])
        length = scale * rng.uniform(0.5, 6, n_joints)
        want = _every_span(points, seams, length)
        assert seam_spans(points, seams, length).tobytes() == want.tobytes()
        need = np.where(rng.random(want.shape) < 0.2, 0.0, scale * rng.uniform(0, 6, want.shape))
        got = seam_spans(points, seams, length, need)
        below = want < need
        assert got[below].tobytes() == want[below].tobytes()
        assert np.all(got[~below] >= need[~below])
        skipped += int((got != want).sum())
    assert skipped  # some spans were not measured exactly (so the shortcut ran)


def _dot_table(q: np.ndarray, s: np.ndarray) -> np.ndarray:
    """q . s for every (query, seed): IEEE products summed in index order, as rigc forms them
    (not BLAS's `q @ s.T`, whose bits depend on the CPU's kernel)."""
    return q[:, 0, None] * s[:, 0] + q[:, 1, None] * s[:, 1] + q[:, 2, None] * s[:, 2]


def _fields_one_by_one(points, seams: Seams, by_bone, reach, seed_points=None) -> Fields:
    """`seam_fields` as a loop over fields, each with its own seeds, box cut, nearest seeds
    (|s|^2 - 2 q.s) and kept entries: what it did before these were made for all at once."""
    pts = np.asarray(points, dtype=np.float64)
    seed_pts = pts if seed_points is None else seed_points
    verts, starts = by_bone
    out = []
    for slot in np.flatnonzero(np.asarray(reach).reshape(-1) > 0):
        p, bone, r = slot // 2, seams.pairs.reshape(-1)[slot], np.asarray(reach).reshape(-1)[slot]
        ids = seams.seeds_of(p)
        seeds = seed_pts[ids]
        cand = verts[starts[bone] : starts[bone + 1]]
        if len(seeds) == 0 or len(cand) == 0:
            continue
        c = pts[cand]
        inside = np.all((c >= seeds.min(axis=0) - r) & (c <= seeds.max(axis=0) + r), axis=1)
        cand, c = cand[inside], c[inside]
        centre = seeds.mean(axis=0)
        s = seeds - centre
        q = c - centre
        j = np.argmin(np.einsum("ij,ij->i", s, s)[None, :] - 2.0 * _dot_table(q, s), axis=1)
        d = np.sqrt(((q - s[j]) ** 2).sum(axis=1))
        keep = d < r
        out.append((np.full(int(keep.sum()), slot), cand[keep], d[keep], ids[j[keep]]))
    return Fields(*(np.concatenate(c) for c in zip(*out, strict=True))) if out else Fields.empty()


@pytest.mark.parametrize("name", ("biped", "palm_corner_finger"))
def test_seam_fields_all_at_once_as_one_by_one(name, monkeypatch):
    """The fields of the rig's union and of random vertex sets measured from its seams (as the
    refinement does), with ties on a grid: the same entries, bit for bit, as field by field."""
    seen = []
    fields = smooth.seam_fields

    def keep_args(*args, **kwargs):
        seen.append((args, kwargs))
        return fields(*args, **kwargs)

    monkeypatch.setattr(smooth, "seam_fields", keep_args)
    compile_rig(_rig(name))
    (points, seams, by_bone, reach), _ = seen[0]
    rng = np.random.default_rng(17)
    grid = np.round(points[rng.integers(0, len(points), 400)] * 50) / 50  # ties between seeds
    others = np.concatenate([grid, points[rng.integers(0, len(points), 400)] + rng.normal(0, 1e-3, (400, 3))])
    bones = rng.integers(0, len(by_bone[1]) - 1, len(others))
    cases = [
        ((points, seams, by_bone, reach), {}),
        (
            (
                others,
                seams,
                fields_mod.vertices_by_bone(np.arange(len(others)), bones, len(by_bone[1]) - 1),
                3 * reach,
            ),
            {"seed_points": points},
        ),
    ]
    for args, kwargs in cases:
        got = fields_mod.seam_fields(*args, **kwargs, cache={})
        want = _fields_one_by_one(*args, **kwargs)
        assert len(want.field)
        for a, b in zip(dataclasses.astuple(got), dataclasses.astuple(want), strict=True):
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_nearest_seed_by_minus_2s_as_by_2_q_s():
    """The product with -2 s plus |s|^2 in place picks the seeds |s|^2 - 2 (q.s) picks, ties
    (integer grids) included, and the same distances."""
    rng = np.random.default_rng(19)
    for scale in (1e-3, 1.0, 1e3):
        seeds = rng.integers(-4, 5, (60, 3)) * scale + 0.5 * scale
        queries = rng.integers(-6, 7, (3000, 3)) * scale * 0.5
        centre = seeds.mean(axis=0)
        s, q = seeds - centre, queries - centre
        j = np.argmin(np.einsum("ij,ij->i", s, s)[None, :] - 2.0 * _dot_table(q, s), axis=1)
        d, got = fields_mod.nearest_seed(queries, seeds)
        assert np.array_equal(got, j)
        assert d.tobytes() == np.sqrt(((q - s[j]) ** 2).sum(axis=1)).tobytes()


def _heights_by_numpy(lo: float, hi: float, half: float, step: float) -> tuple[float, ...]:
    """rigc.geometry.rows._heights as numpy arrays computed it."""
    if hi <= lo or step <= 0:
        return ()
    first = max(1, int(np.floor((lo + half) / step)))
    last = int(np.ceil((hi + half) / step))
    ys = -half + step * np.arange(first, last + 1)
    ys = ys[ys < half - 0.5 * step]
    return tuple(float(v) for v in np.round(ys / half, 9) * half)


def test_row_heights_in_python_floats_as_in_numpy():
    """Random sides and steps, half of them a whole number of steps give or take a few ulps (so
    a height lands a rounding away from 0, where np.round gives -0.0), in floats and in numpy
    scalars (plan_rows passes both): the same heights, bit for bit."""
    rng = np.random.default_rng(23)
    negative_zero = 0
    for n in range(40000):
        half = float(10 ** rng.uniform(-3, 3))
        if n % 2:
            step = half / int(rng.integers(1, 40)) * (1 + int(rng.integers(-4, 5)) * 2.0**-52)
        else:
            step = float(half * 10 ** rng.uniform(-2.5, 0.3))
        lo = float(rng.choice([-half, rng.uniform(-1.5, 1.2) * half]))
        hi = float(rng.choice([half, lo + rng.uniform(-0.1, 2.5) * half]))
        args = (lo, hi, half, step) if n % 3 else tuple(np.float64(v) for v in (lo, hi, half, step))
        got, want = rows_mod._heights(*args), _heights_by_numpy(*args)
        assert np.array(got).tobytes() == np.array(want).tobytes()
        assert all(type(v) is float for v in got)
        negative_zero += any(v == 0 and np.signbit(v) for v in want)
    assert negative_zero  # the case a Python round() gets wrong came up


def _laddered_by_stacks(solid, heights):
    """The points and triangles rigc.geometry.parts._laddered built with np.isclose and a stack
    per ladder strip (None where it keeps the solid)."""
    mesh = solid.to_mesh64()
    p = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3]
    f = np.asarray(mesh.tri_verts, dtype=np.int64).reshape(-1, 3)
    h = float(np.abs(p[:, 1]).max())
    radial = np.hypot(p[:, 0], p[:, 2])
    ring = np.isclose(radial, radial.max(), rtol=1e-6)
    y = p[:, 1]
    bottom = np.flatnonzero(ring & (y < 0) & np.isclose(y, y[ring].min(), rtol=1e-9, atol=1e-12))
    top = np.flatnonzero(ring & (y > 0) & np.isclose(y, y[ring].max(), rtol=1e-9, atol=1e-12))
    bottom = bottom[np.argsort(np.arctan2(p[bottom, 2], p[bottom, 0]))]
    top = top[np.argsort(np.arctan2(p[top, 2], p[top, 0]))]
    on_ring = np.zeros(len(p), dtype=bool)
    on_ring[bottom] = on_ring[top] = True
    side = on_ring[f].all(axis=1) & (y[f].min(axis=1) < 0) & (y[f].max(axis=1) > 0)
    if len(bottom) != len(top) or not np.allclose(p[bottom][:, [0, 2]], p[top][:, [0, 2]], atol=1e-6 * h):
        return None
    n = len(bottom)
    levels, new_points = [bottom], [p]
    for k, height in enumerate(heights):
        q = p[bottom].copy()
        q[:, 1] = height
        levels.append(len(p) + k * n + np.arange(n))
        new_points.append(q)
    levels.append(top)
    i, j = np.arange(n), (np.arange(n) + 1) % n
    ladder = [
        t
        for lo, hi in zip(levels[:-1], levels[1:], strict=True)
        for t in ((lo[i], hi[i], hi[j]), (lo[i], hi[j], lo[j]))
    ]
    tris = np.concatenate([np.stack(t, axis=1) for t in ladder])
    points = np.concatenate(new_points)
    normal = triangle_normals(points, tris)
    outward = points[tris].mean(axis=1) * np.array([1.0, 0.0, 1.0])
    if np.einsum("ij,ij->i", normal, outward).mean() < 0:
        tris = tris[:, [0, 2, 1]]
    return points, np.concatenate([f[~side], tris]).astype(np.uint64)


def test_laddered_builds_what_stacks_per_strip_built(monkeypatch):
    """Capsules and cylinders of the smooth examples with their planned rows, and a sphere
    (no strips: kept): the same mesh handed to manifold3d, bit for bit."""
    import manifold3d

    shapes = []
    laddered = parts_mod._laddered

    def keep(solid, heights):
        shapes.append((solid, heights))
        return laddered(solid, heights)

    monkeypatch.setattr(parts_mod, "_laddered", keep)
    for name in ("biped", "quadruped", "snake"):
        compile_rig(_rig(name))
    monkeypatch.undo()
    shapes.append((manifold3d.Manifold.sphere(1.0, 24), (0.1, 0.2)))
    built = []

    class Mesh:
        def __init__(self, vert_properties, tri_verts):
            built.append((vert_properties, tri_verts))

    monkeypatch.setattr(manifold3d, "Mesh64", Mesh)

    class Built:  # what manifold3d would build of it: accepted (its status is checked)
        def status(self):
            return manifold3d.Error.NoError

    monkeypatch.setattr(manifold3d, "Manifold", lambda mesh: Built())
    assert len(shapes) > 10
    for solid, heights in shapes:
        built.clear()
        kept = parts_mod._laddered(solid, heights) is solid
        want = _laddered_by_stacks(solid, heights)
        assert kept == (want is None)
        if want is not None:
            ((points, faces),) = built
            assert points.tobytes() == want[0].tobytes() and faces.tobytes() == want[1].tobytes()
            assert points.dtype == want[0].dtype and faces.dtype == want[1].dtype


def test_compact_ids_is_unique_with_inverse():
    rng = np.random.default_rng(29)
    for n, m in ((100, 6), (1000, 3000), (10**6, 300), (5, 0), (50_000, 60_000)):
        values = rng.integers(0, n, m).reshape(-1, 3)
        ids, inverse = np.unique(values, return_inverse=True)
        got_ids, got_inverse = refine.compact_ids(values, n)
        assert got_ids.dtype == ids.dtype and np.array_equal(got_ids, ids)
        assert got_inverse.dtype == inverse.dtype and np.array_equal(got_inverse, inverse.reshape(-1))


@pytest.mark.parametrize("name", RIGS)
def test_influence_columns_are_what_the_busiest_vertex_uses(name):
    """smooth_weights makes as many columns as some vertex uses (no column of zeros only)."""
    weights = compile_rig(_rig(name)).influences.weights
    assert 1 <= weights.shape[1] <= 4
    assert (weights[:, -1] > 0).any() or weights.shape[1] == 1
    assert np.allclose(weights.sum(axis=1, dtype=np.float64), 1.0, atol=1e-6)


def test_bone_vertices_by_counts_as_by_one_sort():
    """Random bindings and seam tables (1-3 bones a seam vertex): the same vertices and starts
    as one sort of (bone, vertex) keys of the off-seam and seam pairs."""
    rng = np.random.default_rng(31)
    for _ in range(200):
        n, n_bones = int(rng.integers(1, 2000)), int(rng.integers(1, 40))
        rigid = rng.integers(0, n_bones, n)
        seam = np.sort(rng.choice(n, int(rng.integers(0, n + 1)), replace=False))
        key = np.unique(np.repeat(seam, 3) * n_bones + rng.integers(0, n_bones, 3 * len(seam)))
        seam_vertex, seam_bone = key // n_bones, key % n_bones
        off = np.ones(n, dtype=bool)
        off[seam_vertex] = False
        verts = np.concatenate([np.flatnonzero(off), seam_vertex])
        bones = np.concatenate([rigid[off], seam_bone])
        order = np.argsort(bones * n + verts)
        want = verts[order], np.searchsorted(bones[order], np.arange(n_bones + 1))
        got = fields_mod.bone_vertices(rigid, seam_vertex, seam_bone, n_bones)
        assert np.array_equal(got[0], want[0]) and got[0].dtype == want[0].dtype
        assert np.array_equal(got[1], want[1])
        shuffled = rng.permutation(len(verts))  # not in vertex order: the one-sort path
        again = fields_mod.vertices_by_bone(verts[shuffled], bones[shuffled], n_bones)
        assert np.array_equal(again[0], want[0]) and np.array_equal(again[1], want[1])


def test_seam_vertex_parts_and_bones_as_every_corner_says():
    """Random meshes of random parts on random bones: the seam vertices (faces of two or more
    bones), each with every part and every bone of its faces, as np.unique of all corners."""
    rng = np.random.default_rng(37)
    for _ in range(100):
        n_vertices, n_parts = int(rng.integers(3, 400)), int(rng.integers(1, 30))
        part_bone = rng.integers(0, int(rng.integers(1, 12)), n_parts)
        faces = rng.integers(0, n_vertices, (int(rng.integers(1, 600)), 3))
        face_part = rng.integers(0, n_parts, len(faces))
        corner, part = faces.reshape(-1), np.repeat(face_part, 3)
        vertex_bone = np.unique(np.stack([corner, part_bone[part]], axis=1), axis=0)
        seam = np.unique(vertex_bone[:, 0], return_counts=True)
        seam = seam[0][seam[1] > 1]
        at = np.isin(corner, seam)
        want_parts = np.unique(np.stack([corner[at], part[at]], axis=1), axis=0)
        want_bones = vertex_bone[np.isin(vertex_bone[:, 0], seam)]
        got_parts = seams_mod.seam_vertex_parts(faces, face_part, part_bone, n_vertices)
        got_bones = seams_mod.seam_vertex_bones(got_parts, part_bone)
        assert np.array_equal(np.stack(got_parts, axis=1).reshape(-1, 2), want_parts)
        assert np.array_equal(np.stack(got_bones, axis=1).reshape(-1, 2), want_bones)
