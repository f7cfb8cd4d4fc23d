"""Where smooth capsules and cylinders get extra rings before the union.

A capsule has vertices only at its end rings, so a smooth band near its seam would cross single
long triangles, which the refinement (rigc.geometry.refine) then has to split round by round:
60 s on the 1M-triangle bench rig in the prototype, 3.2 s at 100k here without rows. Giving the
part builder the rows instead (rigc.geometry.parts.with_rows) lets the union carry them: the
surface is the same, and what is left steep afterwards is the few faces the union cut at the
seam (refinement then 0.12 s at 100k, 0.10 s at 1M; the union of the smooth rig is slower
instead, see bench/RESULTS.md). Only parts of smooth joints change; a rigid rig's parts are
exactly as before.

The rows are planned from what is known before the union: the band width from the parts' own
thickness and the joint's dof (as rigc.geometry.seams computes it after the union, with every
part of a bone standing in for the ones that touch the seam), and where the seam can lie, from
the parent's parts' bounding boxes seen along the part's axis.
"""

from __future__ import annotations

import math

import numpy as np

from rigc.geometry.parts import part_matrices, placed_corners, shape_bounds
from rigc.geometry.seams import MIN_BLEND_SHARE, TARGET_RATIO, bend_factor, joint_bend, joint_blend
from rigc.geometry.skeleton import Skeleton
from rigc.geometry.transforms import affine_inverse, matmul
from rigc.model import Rig

ROW_STEP = 0.9 * TARGET_RATIO  # row spacing in band widths, a little under the refinement's target
_RINT = 6755399441055744.0  # 1.5 2^52: (x + it) - it is x rounded half to even, for |x| < 2^51


def plan_rows(rig: Rig, skel: Skeleton, thickness: np.ndarray) -> dict[int, tuple[float, ...]]:
    """Part index -> heights (canonical y) of the rings to add, for the capsules and cylinders of
    smooth joints (a loop over parts; each looks at its parent bone's parts).

    What does not depend on the part is computed once for all: the inverse placements (one
    batched inverse: LAPACK per matrix, the same bits), each part's canonical bounds and corners,
    the bend factors, the parts of each bone, the corners of each parent bone's parts; bounds
    once per distinct shape. 21 ms -> 11 -> 7 ms on the 100k smooth bench rig
    (the plans are the same: checked on every example and test rig made smooth)."""
    smooth = rig.smooth_joints()
    part_bone = np.array([p.bone for p in rig.parts], dtype=np.int64)
    bone_thick = np.zeros(len(rig.joints))
    np.maximum.at(bone_thick, part_bone, thickness)
    bend, given = joint_bend(rig), joint_blend(rig)
    placements = part_matrices(rig.parts, skel)
    bounds = shape_bounds(rig, skel)
    corners = placed_corners(bounds, placements)
    factor = bend_factor(bend)
    inverse = affine_inverse(placements) if len(placements) else placements
    order = np.argsort(part_bone, kind="stable")
    bone_start = np.searchsorted(part_bone[order], np.arange(len(rig.joints) + 1))
    bone_corners: dict[int, np.ndarray] = {}  # a bone's parts' corners, stacked once per bone
    rows: dict[int, tuple[float, ...]] = {}
    for k, part in enumerate(rig.parts):
        bone = part.bone
        parent = rig.joints[bone].parent
        if part.shape not in ("capsule", "cylinder") or not smooth[bone] or parent < 0:
            continue
        width = given[bone]
        thinner = min(bone_thick[parent], bone_thick[bone])
        if not np.isfinite(width):
            width = 1.5 * thinner * float(factor[bone])
        else:  # a given blend has its floor here too (seams.seam_width: its rows were 1 / blend dense)
            width = max(float(width), MIN_BLEND_SHARE * thinner)
        reach = min(width, float(skel.lengths[bone]))
        theirs = order[bone_start[parent] : bone_start[parent + 1]]
        if width <= 0 or len(theirs) == 0:
            continue
        # the parent's material along this part's axis: its boxes' corners in this part's frame
        local = inverse[k]
        if parent not in bone_corners:
            bone_corners[parent] = np.concatenate([corners[j] for j in theirs])
        pts = matmul(bone_corners[parent], local[:3, :3].T) + local[:3, 3]
        half = float(bounds[k][1, 1]) - (float(part.radius) if part.shape == "capsule" else 0.0)
        lo, hi = max(-half, pts[:, 1].min() - reach), min(half, pts[:, 1].max() + reach)
        heights = _heights(lo, hi, half, ROW_STEP * width)
        if heights:
            rows[k] = heights
    return rows


def _heights(lo: float, hi: float, half: float, step: float) -> tuple[float, ...]:
    """Heights covering [lo, hi] on a grid of `step` from the side's lower end (-half), at least
    half a step from both ends, rounded to 1e-9 of the half length.

    On the grid, parts of equal shape and band get equal rows whatever small differences in
    their parents' bounds (the bench's capsules are each turned differently), so they share one
    built solid: 600 distinct laddered solids took 1.07 s on the 1M bench rig, shared ones 0.1 s.
    In Python floats, the same operations numpy's arrays did (np.round(x, 9) is rint(x 1e9) /
    1e9; rint here by the 1.5 2^52 trick on |x|, sign kept, so -0.0 stays -0.0): the same
    heights, 14 -> 4.5 us for 14 rows (tests/test_smooth_speed.py)."""
    if hi <= lo or step <= 0:
        return ()
    first = max(1, math.floor((lo + half) / step))
    last = math.ceil((hi + half) / step)
    top = half - 0.5 * step
    out = []
    for k in range(first, last + 1):
        y = -half + step * float(k)
        if y < top:
            x = y / half * 1e9
            out.append(float(math.copysign((abs(x) + _RINT) - _RINT, x) / 1e9 * half))
    return tuple(out)
