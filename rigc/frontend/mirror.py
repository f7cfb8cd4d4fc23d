"""The maths of a mirrored twin, in plain Python (so `rigc validate` never imports numpy).

With M the reflection across the plane (model axes) and F a joint's rest frame, the twin's
frame is F' = M F D, where D is a fixed diagonal sign matrix in bone-local coordinates: D
keeps local +Y (the bone axis, since the twin's bone is the reflected bone) and has det -1, so
it flips exactly one of local X and Z. It exists when the nearest centre joint above the twin
(its "anchor") is itself mirror-consistent, M F_a = F_a D: then every twin below derives
F' = M F D by the contract's rules (shortest arcs commute with the reflection, and a roll r
becomes -r since D Ry(r) D = Ry(-r)). F^T M F = I - 2 u u^T with u = F^T n (the plane normal
in the bone frame), so the anchor is consistent exactly when u is a local X or Z axis.

From F' = M F D everything follows (tests/test_symmetry.py checks it on random rigs):
- the twin's offset is D O D and its pose S' = D S D; for S = Rz(z) Ry(y) Rx(x),
  D Ra(t) D = Ra(-s_a t) (a rotation conjugated by an improper matrix turns the other way about
  the mapped axis), so each rotation axis a maps by the sign -s_a; a sliding axis (translation
  along local a) maps by +s_a;
- a part's local geometry becomes D p: `at` -> s * at, `rotate` -> per-axis signs as the pose,
  `scale` kept when the shape is mirror-symmetric about D (boxes, spheres, capsules; cylinders
  with an even segment count or a Z flip), else multiplied by the signs (a reflected mesh).
"""

from __future__ import annotations

import math

from rigc.model import Vec3

PLANES = ("x", "y", "z")
Frame = tuple[Vec3, Vec3, Vec3]  # rows of a 3x3 rotation: model = F @ local
Signs = tuple[int, int, int]  # the diagonal of D: local X, Y, Z


def normal_index(plane: str) -> int:
    return PLANES.index(plane)


def flip(v: float | int) -> float | int:
    """-v, with 0 kept 0 (never -0.0: a hand-written 0 is +0 and must compile to the same bytes)."""
    return -v if v != 0 else v


def reflect(v: list, normal: int) -> list:
    """A model-space vector reflected across the plane: its normal component negated."""
    return [flip(c) if k == normal else c for k, c in enumerate(v)]


def axis_signs(signs: Signs) -> dict[str, int]:
    """How each pose axis maps for a twin whose local reflection is D = diag(signs): a rotation
    axis by -s (det D = -1), a sliding axis (translation along local X, Y, Z) by +s."""
    return {"x": -signs[0], "y": -signs[1], "z": -signs[2], "tx": signs[0], "ty": signs[1], "tz": signs[2]}


def mirror_value(value: float | int, sign: int) -> float | int:
    return value if sign > 0 else flip(value)


def mirror_limit(limit: list, sign: int) -> list:
    """[min, max] mapped by a sign: kept, or [-max, -min]."""
    return list(limit) if sign > 0 else [flip(limit[1]), flip(limit[0])]


def local_signs(frame: Frame, normal: int, tol: float = 1e-9) -> Signs | None:
    """D for a mirror-consistent frame (the plane normal is its local X or Z), else None."""
    u = frame[normal]  # row `normal` of F = F^T e_n: the normal in bone-local coordinates
    for k in (0, 2):
        if abs(abs(u[k]) - 1.0) <= tol:
            return (-1, 1, 1) if k == 0 else (1, 1, -1)
    return None


# ---- rest frames by the contract's rules (only what the mirror check needs) -------------------


def _sub(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _unit(v: Vec3) -> Vec3:
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) or 1.0
    return (v[0] / n, v[1] / n, v[2] / n)


def _matmul(a: Frame, b: Frame) -> Frame:
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))  # type: ignore[return-value]


def _shortest_arc(a: Vec3, b: Vec3, half_turn: Vec3) -> Frame:
    """As rigc.geometry.transforms.shortest_arcs, for one pair (Rodrigues with (1 - c) / s^2)."""
    v = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    c = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    eye = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    if s2 < 1e-24:
        if c > 0:
            return eye
        k = _unit(half_turn)
        return tuple(tuple(2.0 * k[i] * k[j] - eye[i][j] for j in range(3)) for i in range(3))  # type: ignore[return-value]
    vx = ((0.0, -v[2], v[1]), (v[2], 0.0, -v[0]), (-v[1], v[0], 0.0))
    vx2 = _matmul(vx, vx)
    f = (1.0 - c) / s2
    return tuple(tuple(eye[i][j] + vx[i][j] + vx2[i][j] * f for j in range(3)) for i in range(3))  # type: ignore[return-value]


def _roll(degrees: float) -> Frame:
    r = math.radians(degrees)
    c, s = math.cos(r), math.sin(r)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def frame_of(head: Vec3, tail: Vec3, roll: float, parent: tuple[Vec3, Vec3, Frame] | None) -> Frame:
    """A joint's rest frame by the contract's "Bone frames" rules, from its parent's (head,
    tail, frame), or None for the root (plain Python: only the mirror check needs these)."""
    d = _unit(_sub(tail, head))
    if parent is None:
        unrolled = _shortest_arc((0.0, 1.0, 0.0), d, (1.0, 0.0, 0.0))
    else:
        ph, pt, fp = parent
        unrolled = _matmul(_shortest_arc(_unit(_sub(pt, ph)), d, (fp[0][0], fp[1][0], fp[2][0])), fp)
    return _matmul(unrolled, _roll(roll))
