"""Heads and tails of the joints by the contract's rules, in plain Python.

The front end derives them once (the zero-length check needs them) and the model carries them,
so the skeleton pass starts from the same numbers. Plain Python keeps `rigc validate` free of
numpy's import.
"""

from __future__ import annotations

import math

from rigc.model import Joint, Vec3


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def derive_heads_tails(joints: tuple[Joint, ...], up_axis: str) -> tuple[list[Vec3], list[Vec3]]:
    """(heads, tails) in model space at rest; a tail may coincide with its head (an error).

    Tail: the spec's tail offset; else the mean of the children's heads; else (a leaf) half its
    parent's bone vector continued from its head; a lone root points one unit up.
    """
    heads: list[Vec3] = []
    for joint in joints:  # parents first
        heads.append(tuple(joint.at) if joint.parent < 0 else _add(heads[joint.parent], joint.at))  # type: ignore[arg-type]
    children: list[list[int]] = [[] for _ in joints]
    for i, joint in enumerate(joints):
        if joint.parent >= 0:
            children[joint.parent].append(i)
    up: Vec3 = (0.0, 0.0, 1.0) if up_axis == "Z" else (0.0, 1.0, 0.0)
    tails: list[Vec3] = []
    for i, joint in enumerate(joints):  # parents first: a leaf may need its parent's tail
        if joint.tail is not None:
            tails.append(_add(heads[i], joint.tail))
        elif children[i]:
            total = heads[children[i][0]]
            for c in children[i][1:]:
                total = _add(total, heads[c])
            n = len(children[i])
            tails.append((total[0] / n, total[1] / n, total[2] / n))
        elif joint.parent >= 0:
            p = joint.parent
            vec = (tails[p][0] - heads[p][0], tails[p][1] - heads[p][1], tails[p][2] - heads[p][2])
            tails.append(_add(heads[i], (0.5 * vec[0], 0.5 * vec[1], 0.5 * vec[2])))
        else:
            tails.append(_add(heads[i], up))
    return heads, tails


def bone_lengths(heads: list[Vec3], tails: list[Vec3]) -> list[float]:
    return [math.dist(h, t) for h, t in zip(heads, tails, strict=True)]
