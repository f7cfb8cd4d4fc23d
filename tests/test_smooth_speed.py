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
import rigc.geometry.refine as refine
import rigc.geometry.smooth as smooth
from rigc.compiler import compile_rig
from rigc.frontend import load_rig
from rigc.geometry.binding import bind_rigid
from rigc.geometry.fields import Fields, merge_fields
from rigc.geometry.weights import _heaviest_first

ROOT = Path(__file__).resolve().parent.parent
RIGS = ("biped", "quadruped", "snake", "palm_corner_finger")


def _rig(name: str):
    if name == "palm_corner_finger":
        return load_rig(ROOT / "tests" / "specs" / "smooth" / f"{name}.yaml")
    return dataclasses.replace(load_rig(ROOT / "examples" / f"{name}.yaml"), skinning="smooth")


def _arrays(c) -> list[np.ndarray]:
    return [c.points, c.faces, c.face_part, c.joint_of_vertex, c.influences.joints, c.influences.weights]


def _from_scratch(monkeypatch: pytest.MonkeyPatch) -> dict:
    """Swap every shortcut for the computation it replaces; count that each swap was used."""
    used = dict.fromkeys(("steep", "twins", "look", "verdict", "rebind", "seeds"), 0)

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
    assert used["steep"] and used["twins"] and used["verdict"] and used["rebind"] and used["seeds"], used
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
