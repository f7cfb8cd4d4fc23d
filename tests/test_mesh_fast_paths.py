"""The mesh stage's fast paths give exactly what the full checks give: the same SolidMesh (arrays
equal) on every clean mesh, the same error on every broken one, over every real mesh under
tests/meshes and tests/robots; and the front end's read-ahead gives the same model and messages
as reading in turn."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np
import pytest

from rigc.diagnostics import SpecError
from rigc.frontend import load_rig, mesh_parts
from rigc.meshes import base, hygiene, solid, weld
from rigc.meshes.errors import MeshFileError
from rigc.meshes.formats import SUPPORTED, read_mesh
from rigc.meshes.measure import diagonal, volume_terms
from rigc.meshes.solid import solid_mesh

ROOT = Path(__file__).resolve().parents[1]
FILES = sorted(
    p
    for folder in (ROOT / "tests" / "meshes", ROOT / "tests" / "robots")
    for p in folder.rglob("*")
    if p.is_file() and p.suffix.lower() in SUPPORTED
)


def _slow(monkeypatch) -> None:
    """Every fast path off: no pairing proof, the grid for close pairs, the line test on every
    face, the union-find for shells, the volume terms computed by the solid check itself."""
    monkeypatch.setattr(hygiene, "edges_pair_up", lambda faces, nv: False)
    monkeypatch.setattr(solid, "_one_shell", lambda nv, faces: False)
    monkeypatch.setattr(weld, "_projected_pairs", lambda *args: None)
    monkeypatch.setattr(hygiene, "_thin_candidates", lambda p, faces, noise: (np.arange(len(faces)), None))


def _outcome(raw, weld_value):
    try:
        s = solid_mesh(raw, weld_value)
    except MeshFileError as exc:
        return ("error", str(exc))
    return (s.vertices, s.faces, s.volume, s.flipped, s.changes, s.notes, s.repaired)


def _same(a, b) -> bool:
    return len(a) == len(b) and all(
        (isinstance(x, np.ndarray) and x.dtype == y.dtype and np.array_equal(x, y))
        or (not isinstance(x, np.ndarray) and x == y)
        for x, y in zip(a, b, strict=True)
    )


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT / "tests")))
def test_fast_and_full_checks_agree_on_every_real_mesh(monkeypatch, path):
    try:
        raw = read_mesh(path)
    except MeshFileError:
        return  # nothing for the mesh stage to check (the readers have their own tests)
    welds = [None, 1e-4 * diagonal(raw.vertices)]  # the noise merge, and a real weld
    fast = [_outcome(raw, w) for w in welds]
    _slow(monkeypatch)
    full = [_outcome(raw, w) for w in welds]
    for w, a, b in zip(welds, fast, full, strict=True):
        assert _same(a, b), (path.name, w)


def test_the_fast_paths_are_taken_on_a_clean_mesh_and_not_on_broken_ones():
    """A clean mesh is proven by the edge pairing and its noise merge found by projection;
    open, non-manifold and inconsistently wound meshes fail the proof (the full checks name
    what is wrong)."""
    clean = hygiene.clean(read_mesh(ROOT / "tests" / "meshes" / "icosphere.obj"))
    assert clean.solid
    rng = np.random.default_rng(3)
    p = rng.uniform(-1, 1, (5000, 3))
    assert weld._projected_pairs(p, 1e-9, 1e-9, p.min(axis=0), p.max(axis=0), weld.MAX_WELD_PAIRS) is not None
    f = clean.faces
    nv = len(clean.positions)
    assert hygiene.edges_pair_up(f, nv)
    assert not hygiene.edges_pair_up(f[1:], nv)  # a hole
    assert not hygiene.edges_pair_up(np.concatenate([f, f[:1]]), nv)  # a duplicated face
    assert not hygiene.edges_pair_up(np.concatenate([f, f[:1, ::-1]]), nv)  # a two-sided face
    flipped = f.copy()
    flipped[0] = flipped[0, ::-1]
    assert not hygiene.edges_pair_up(flipped, nv)  # one face wound the other way
    for name in ("open_box.obj", "cube_one_face_reversed.obj", "cubes_sharing_an_edge.obj"):
        assert not hygiene.clean(read_mesh(ROOT / "tests" / "meshes" / name)).solid, name


def test_the_one_shell_proof_holds_only_where_the_union_find_finds_one_shell():
    """On random face sets (one or several pieces, unused vertices, repeated corners, shuffled
    and key-ordered numberings) `_one_shell` is True only where `_shells` labels every vertex 0;
    it is True on a clean sphere in the hygiene's order, False on two separate copies of it."""
    rng = np.random.default_rng(11)
    proven = refused = 0
    for trial in range(400):
        nv = int(rng.integers(1, 60))
        nf = int(rng.integers(1, 3 * nv + 2))
        faces = rng.integers(0, nv, (nf, 3))
        if trial % 2:  # a chain of faces, often connected; then renumbered at random
            faces[:, 0] = np.minimum(faces[:, 0], np.maximum(faces[:, 1] - 1, 0))
            faces = np.argsort(rng.permutation(nv))[faces] if trial % 4 == 1 else faces
        one = solid._one_shell(nv, faces)
        labels = solid._shells(nv, faces)
        assert not one or (labels == 0).all(), trial
        proven += one
        refused += (labels == 0).all() and not one
    assert proven >= 50 and refused >= 1  # both outcomes met, and the proof is only a sufficient test
    sphere = hygiene.clean(read_mesh(ROOT / "tests" / "meshes" / "icosphere.obj"))
    assert solid._one_shell(len(sphere.positions), sphere.faces)
    f = sphere.faces
    apart = np.concatenate([f, f + len(sphere.positions)])
    assert not solid._one_shell(2 * len(sphere.positions), apart)
    assert not solid._one_shell(len(sphere.positions) + 1, f)  # an unused vertex


@pytest.mark.parametrize("scale", [1.0, 1e3])
def test_projected_close_pairs_are_the_grids_pairs(scale):
    """Points with partners at the noise level, at a weld's distance and at both: the projected
    search and the grid find the same set of pairs."""
    rng = np.random.default_rng(int(scale))
    answered = 0
    for trial in range(12):
        n = int(rng.integers(50, 3000))
        w = float(rng.choice([1e-9, 1e-6, 1e-3])) * scale
        p = rng.uniform(-1, 1, (n, 3)) * scale
        k = n // 4
        p[:k] = p[rng.integers(k, n, k)] + rng.normal(0, w / 2, (k, 3))
        lo, hi = p.min(axis=0), p.max(axis=0)
        got = weld._projected_pairs(p, w, w * (1.0 + 2.0**-20), lo, hi, weld.MAX_WELD_PAIRS)
        want = _grid_pairs(p, w)
        if got is None:
            continue  # too many candidates: the grid decides
        answered += 1
        assert {(min(a, b), max(a, b)) for a, b in zip(*got, strict=True)} == want, trial
        assert len(want) > 0 or w < 1e-6 * scale
    assert answered >= 6


def _grid_pairs(p: np.ndarray, w: float) -> set:
    saved = weld._projected_pairs
    try:
        weld._projected_pairs = lambda *args: None
        i, j = weld.close_pairs(p, w)
    finally:
        weld._projected_pairs = saved
    return {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist(), strict=True)}


def test_a_weld_the_grid_refuses_is_still_refused():
    pts = np.random.default_rng(1).uniform(0, 1, (30000, 3))
    with pytest.raises(MeshFileError, match="weld 10 is too large for this mesh"):
        weld.close_pairs(pts, 10.0)
    with pytest.raises(MeshFileError, match="weld 0.3 is too large for this mesh"):
        weld.close_pairs(pts, 0.3, max_pairs=1_000_000)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 2e30, -2e30])
def test_the_vertex_check_names_the_first_bad_vertex(bad):
    v = np.zeros((50, 3))
    v[17, 2] = bad
    v[30, 0] = bad
    with pytest.raises(MeshFileError) as info:
        base.check_vertices(v)
    assert str(info.value).startswith("vertex 18 has a coordinate")
    base.check_vertices(np.full((4, 3), base.MAX_COORDINATE))  # at the limit: fine


def _rig_spec(tmp_path: Path, names: list[str]) -> Path:
    meshes = ROOT / "tests" / "meshes"
    lines = [
        "rigc: 1",
        "name: many",
        "skeleton:",
        "  - {name: root, at: [0, 0, 0], tail: [0, 1, 0]}",
        "parts:",
    ]
    for k, name in enumerate(names):
        (tmp_path / f"m{k}_{name}").write_bytes((meshes / name).read_bytes())
        lines.append(f"  - {{name: p{k}, bone: root, mesh: {{file: m{k}_{name}, space: model}}}}")
    spec = tmp_path / "many.yaml"
    spec.write_text("\n".join(lines) + "\n")
    return spec


def _load(spec: Path):
    try:
        rig = load_rig(spec)
    except SpecError as exc:
        return [str(d) for d in exc.diagnostics], None
    return [str(w) for w in rig.warnings], [(p.mesh.vertices, p.mesh.faces) for p in rig.parts]


@pytest.mark.parametrize(
    "names",
    [
        ["icosphere.obj", "cube_inside_out.obj", "cube_zero_area_and_duplicated.obj", "tp_fuze.ply"],
        ["icosphere.obj", "open_box.obj", "tp_fuze.ply", "cube_one_face_reversed.obj"],
    ],
)
def test_reading_ahead_gives_the_model_and_messages_of_reading_in_turn(tmp_path, monkeypatch, names):
    spec = _rig_spec(tmp_path, names)
    inline = _load(spec)
    threads: set[str] = set()
    load = mesh_parts.meshes.load_mesh

    def recorded(*args):
        threads.add(threading.current_thread().name)
        return load(*args)

    monkeypatch.setattr(mesh_parts, "AHEAD_BYTES", 0)
    monkeypatch.setattr(mesh_parts.meshes, "load_mesh", recorded)
    ahead = _load(spec)
    assert threads and all(t.startswith("rigc-mesh") for t in threads)  # read in the pool
    assert ahead[0] == inline[0] and len(ahead[0]) >= 2  # the same warnings or errors, in order
    assert (ahead[1] is None) == (inline[1] is None)
    for (va, fa), (vb, fb) in zip(ahead[1] or [], inline[1] or [], strict=True):
        assert np.array_equal(va, vb) and np.array_equal(fa, fb)


@pytest.mark.parametrize("offset", [0.0, 1e4])
def test_the_thin_face_prefilter_keeps_every_face_the_line_test_would_drop(monkeypatch, offset):
    """Triangles whose height is within a factor of ten of the noise, in every direction and far
    from the origin: the faces the full test calls lines are all among the prefilter's
    candidates, so `_drop_collinear` gives the same faces either way."""
    rng = np.random.default_rng(7)
    n = 4000
    noise = 1e-9
    a = rng.uniform(-1, 1, (n, 3)) + offset
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    w = np.cross(u, rng.normal(size=(n, 3)))
    w /= np.linalg.norm(w, axis=1)[:, None]
    length = rng.uniform(1e-3, 1.0, n)
    t = rng.uniform(0.0, 1.0, n)
    height = noise * 10.0 ** rng.uniform(-1.0, 1.0, n) * length  # the test is relative to the long edge
    b = a + u * length[:, None]
    c = a + u * (t * length)[:, None] + w * height[:, None]
    p = np.concatenate([a, b, c])
    faces = np.stack([np.arange(n), np.arange(n) + n, np.arange(n) + 2 * n], axis=1)
    rows, terms = hygiene._thin_candidates(p, faces, noise)
    assert np.array_equal(terms, volume_terms(p, faces))  # the solid check's numbers, bit for bit
    twice_area, elen = hygiene._height_terms(p, faces)
    line = np.flatnonzero(twice_area <= noise * elen.max(axis=1))
    assert 0 < len(line) < n and np.isin(line, rows).all()
    fast = hygiene._drop_collinear(p, faces, noise)
    monkeypatch.setattr(hygiene, "_thin_candidates", lambda p, faces, noise: (np.arange(len(faces)), None))
    full = hygiene._drop_collinear(p, faces, noise)
    assert np.array_equal(fast[0], full[0]) and fast[1:] == full[1:]
