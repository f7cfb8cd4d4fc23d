"""Direct manipulation's numbers: a gizmo's rotation back to a joint's angles, and inverse
kinematics for dragging a joint's tail, both always inside the spec's limits.

- Gizmo: the joint's pose rotation is S = Rz(z) * Ry(y) * Rx(x) in its own frame F (its parent's
  posed frame times its offset), and the gizmo shows F * S. A ring drag gives a new orientation G;
  the angles are those whose S is nearest F^T * G (Frobenius), over the free axes only, within
  their limits: scipy's `least_squares` (trf, the limits as bounds, at most 3 unknowns), started
  from the ZYX Euler decomposition (exact when no limit or locked axis is in the way).
- IK: the chain from below the anchor down to the dragged joint; unknowns are the chain's free
  axes, the residual is the tail's offset from the target. Damped least squares (lambda = 1% of
  the chain's reach), each step clamped to 20 degrees and projected onto the limits (an unknown at
  a limit that the step pushes outward is frozen for that step), so no iterate leaves them. A
  local descent from a straight elbow at its limit misses many targets, so 15 fixed in-limit
  restarts are solved alongside the current pose in one batch of numpy matrix products (one
  Python loop over the chain's joints per iteration, never per restart); the current pose's
  answer is kept unless a restart gets clearly nearer, so a drag stays continuous. The Jacobian
  is analytic: for an axis a through head h, d(tail)/d(angle) = a x (tail - h). An unreachable
  target ends at the reachable pose nearest to it.

Measured (bench/view_edit.py, this shared 2-core machine): every reachable target reached within
1e-4 of the model size; on the biped's arm, leg and neck 135-180 solves/s from rest and 200-320
during a drag; on the 500-joint rig 200-260 on a leg and 70-80 on a 20-joint stretch of spine (60
unknowns). scipy's `least_squares` (trf, bounds) on the same targets: 17-28 solves/s (1 on the
spine), and only 22-25% of the arm's and leg's targets reached (it stalls at the limits).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rigc.geometry.skeleton import Skeleton
from rigc.geometry.transforms import rotation_xyz
from rigc.model import Limit, Rig

RESTARTS = 15  # in-limit starting poses solved alongside the current one
DAMPING = 0.01  # of the chain's reach: damped least squares' lambda
MAX_STEP = 20.0  # degrees per unknown and iteration
MAX_ITERATIONS = 60
STOP = 1e-7  # of the model size: close enough
KEEP = 1e-5  # of the model size: how much nearer a restart must get to win over the current pose
_RAD = math.pi / 180.0


def free_axes(limits: tuple[Limit | None, Limit | None, Limit | None]) -> list[int]:
    """The axes a solver may turn: free and with some room (a [5, 5] axis stays at 5)."""
    return [a for a, lim in enumerate(limits) if lim is not None and lim[1] > lim[0]]


def default_anchor(rig: Rig, joint: int) -> int:
    """The nearest ancestor with three or more children (a chest, a pelvis), else the root; the
    root's own anchor is itself (its chain is empty)."""
    children = np.bincount([j.parent for j in rig.joints if j.parent >= 0], minlength=len(rig.joints))
    p = rig.joints[joint].parent
    while p >= 0:
        if children[p] >= 3 or rig.joints[p].parent < 0:
            return p
        p = rig.joints[p].parent
    return joint


def ancestors(rig: Rig, joint: int) -> list[int]:
    """The joint's ancestors, nearest first."""
    out, p = [], rig.joints[joint].parent
    while p >= 0:
        out.append(p)
        p = rig.joints[p].parent
    return out


def chain(rig: Rig, joint: int, anchor: int) -> list[int]:
    """The joints that move in an IK drag: below `anchor` down to `joint`, parents first."""
    out = [joint]
    p = rig.joints[joint].parent
    while p >= 0 and p != anchor:
        out.append(p)
        p = rig.joints[p].parent
    return out[::-1] if p == anchor else [joint]


def clamp_angles(rig: Rig, joint: int, angles: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    for a, lim in enumerate(rig.joints[joint].limits):
        if lim is not None:
            out[a] = min(max(float(angles[a]), lim[0]), lim[1])
    return out


def euler_zyx(s: np.ndarray) -> np.ndarray:
    """Degrees (x, y, z) with Rz(z) * Ry(y) * Rx(x) = s (y in [-90, 90])."""
    y = math.asin(max(-1.0, min(1.0, -float(s[2, 0]))))
    x = math.atan2(float(s[2, 1]), float(s[2, 2]))
    z = math.atan2(float(s[1, 0]), float(s[0, 0]))
    return np.degrees([x, y, z])


def nearest_turns(angles: np.ndarray, current: np.ndarray, limits: tuple) -> np.ndarray:
    """Each angle moved by whole turns to the value nearest `current` within the axis's limits:
    the same rotation, but a wheel limited to [-720, 720] at 400 degrees turned by 5 goes to 405,
    not to the Euler decomposition's 45 (the slider and a saved pose would jump a turn)."""
    out = np.array(angles, dtype=np.float64)
    for a, lim in enumerate(limits):
        if lim is None:
            continue
        k = round((float(current[a]) - out[a]) / 360.0)
        options = [out[a] + 360.0 * t for t in (k - 1, k, k + 1) if lim[0] <= out[a] + 360.0 * t <= lim[1]]
        if options:
            out[a] = min(options, key=lambda v: abs(v - float(current[a])))
    return out


def angles_from_rotation(rig: Rig, joint: int, target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The in-limit angles (x, y, z) whose rotation is nearest `target` (3x3, the joint's own
    frame), starting from whichever of the Euler decomposition and `current` is nearer."""
    from scipy.optimize import least_squares

    limits = rig.joints[joint].limits
    axes = free_axes(limits)
    base = clamp_angles(rig, joint, current)
    if not axes:
        return base
    starts = [clamp_angles(rig, joint, nearest_turns(euler_zyx(target), current, limits)), base]
    start = min(starts, key=lambda v: float(np.abs(rotation_xyz(v) - target).sum()))
    lo = np.array([limits[a][0] for a in axes])
    hi = np.array([limits[a][1] for a in axes])

    def residual(v: np.ndarray) -> np.ndarray:
        angles = start.copy()
        angles[axes] = v
        return (rotation_xyz(angles) - target).ravel()

    x0 = np.clip(start[axes], lo, hi)
    if float(np.abs(residual(x0)).max()) < 1e-12:
        return start
    solved = least_squares(residual, x0, bounds=(lo, hi), method="trf", xtol=1e-12, ftol=1e-12)
    v = np.clip(solved.x, lo, hi)
    v = np.where(np.abs(v - lo) < 1e-6, lo, np.where(np.abs(v - hi) < 1e-6, hi, v))  # at a limit: on it
    out = start.copy()
    out[axes] = v
    return out


@dataclass
class IKResult:
    rotations: np.ndarray  # (J, 3) degrees, every joint (only the chain's changed)
    error: float  # distance from the reached tail to the target, model units
    evaluations: int


def _axis_matrices(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rx, Ry, Rz (..., 3, 3) of degree triples (..., 3)."""
    rad = angles * _RAD
    c, s = np.cos(rad), np.sin(rad)
    shape = angles.shape[:-1] + (3, 3)
    rx, ry, rz = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    rx[..., 0, 0] = 1.0
    rx[..., 1, 1], rx[..., 1, 2], rx[..., 2, 1], rx[..., 2, 2] = c[..., 0], -s[..., 0], s[..., 0], c[..., 0]
    ry[..., 1, 1] = 1.0
    ry[..., 0, 0], ry[..., 0, 2], ry[..., 2, 0], ry[..., 2, 2] = c[..., 1], s[..., 1], -s[..., 1], c[..., 1]
    rz[..., 2, 2] = 1.0
    rz[..., 0, 0], rz[..., 0, 1], rz[..., 1, 0], rz[..., 1, 1] = c[..., 2], -s[..., 2], s[..., 2], c[..., 2]
    return rx, ry, rz


class ChainSolver:
    """IK for one chain of one rig (built once per drag; `solve` per mouse move)."""

    def __init__(self, rig: Rig, skeleton: Skeleton, joint: int, anchor: int, size: float):
        self.rig, self.skeleton, self.joint, self.size = rig, skeleton, joint, size
        self.chain = chain(rig, joint, anchor)
        self.vars = [(k, a) for k, i in enumerate(self.chain) for a in free_axes(rig.joints[i].limits)]
        self.ks = np.array([k for k, _ in self.vars], dtype=np.int64)
        self.axs = np.array([a for _, a in self.vars], dtype=np.int64)
        self.lo = np.array([rig.joints[self.chain[k]].limits[a][0] for k, a in self.vars])
        self.hi = np.array([rig.joints[self.chain[k]].limits[a][1] for k, a in self.vars])
        self.offsets = skeleton.offsets[self.chain]
        self.length = float(skeleton.lengths[joint])
        # the chain's own scale (a 1-unit leg on a 100-unit rig): damping relative to the model
        # would be a hundred times too strong there and stall the descent
        self.reach = float(np.linalg.norm(self.offsets[1:, :3, 3], axis=1).sum()) + self.length
        # Restarts: the same in-limit poses on every solve (deterministic), so a target that a
        # local descent from the current pose misses (a straight elbow at its limit) is found.
        rng = np.random.default_rng(0)
        self.starts = rng.uniform(self.lo, self.hi, (RESTARTS, len(self.vars)))

    def _base(self, world: np.ndarray, translate: np.ndarray) -> np.ndarray:
        """The fixed world matrix above the chain: the anchor's, or the root translate's."""
        parent = self.rig.joints[self.chain[0]].parent
        if parent >= 0:
            return world[parent]
        base = np.eye(4)
        base[:3, 3] = translate
        return base

    def _slid(self, slides: np.ndarray | None) -> np.ndarray:
        """The chain's offsets O_n * Tr(s_n): each joint's frame where it turns, slid along its
        sliding axes (`slides`: (J, 3) offsets of every joint, or None for none)."""
        if slides is None or not slides[self.chain].any():
            return self.offsets
        out = self.offsets.copy()
        out[:, :3, 3] += np.einsum("nij,nj->ni", self.offsets[:, :3, :3], slides[self.chain])
        return out

    def _forward(
        self, base: np.ndarray, angles: np.ndarray, offsets: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For B chain poses (B, K, 3) under the fixed world matrix `base`: tails (B, 3), heads
        (B, K, 3) and axes (B, K, 3, 3), the world direction of each joint's x, y, z axis.
        `offsets`: the chain's (slid) offsets, default its rest offsets."""
        offsets = self.offsets if offsets is None else offsets
        rx, ry, rz = _axis_matrices(angles)
        b, k = angles.shape[:2]
        heads, axes = np.empty((b, k, 3)), np.empty((b, k, 3, 3))
        world = np.broadcast_to(base, (b, 4, 4))
        for n in range(k):
            pre = world @ offsets[n]
            r = pre[:, :3, :3]
            heads[:, n] = pre[:, :3, 3]
            rzy = r @ rz[:, n]
            axes[:, n, 2] = r[:, :, 2]
            axes[:, n, 1] = rzy[:, :, 1]
            rzyx = rzy @ ry[:, n]
            axes[:, n, 0] = rzyx[:, :, 0]
            world = pre.copy()
            world[:, :3, :3] = rzyx @ rx[:, n]
        tails = world[:, :3, 3] + world[:, :3, 1] * self.length
        return tails, heads, axes

    def solve(
        self,
        world: np.ndarray,
        rotations: np.ndarray,
        translate: np.ndarray,
        target: np.ndarray,
        slides: np.ndarray | None = None,
    ) -> IKResult:
        """Angles that bring the joint's tail nearest `target`, starting from `rotations` (J, 3),
        the root `translate` and the sliding offsets `slides` (J, 3; they stay), with the posed
        world matrices `world` of that pose."""
        base = self._base(world, translate)
        offsets = self._slid(slides)
        start = rotations[self.chain].copy()
        out = rotations.copy()
        if not self.vars:
            tail = self._forward(base, start[None], offsets)[0][0]
            return IKResult(out, float(np.linalg.norm(tail - target)), 1)
        ks, axs = self.ks, self.axs
        v = np.vstack([np.clip(start[ks, axs], self.lo, self.hi), self.starts])  # (B, n)
        angles = np.broadcast_to(start, (len(v), *start.shape)).copy()
        damping = (DAMPING * max(self.reach, 1e-9)) ** 2 * np.eye(3)
        done = STOP * self.size
        best = np.full(len(v), np.inf)
        iterations = 0
        for iterations in range(1, MAX_ITERATIONS + 1):  # noqa: B007
            angles[:, ks, axs] = v
            tails, heads, axes = self._forward(base, angles, offsets)
            e = target - tails  # (B, 3)
            err = np.linalg.norm(e, axis=1)
            stalled = err > best * (1.0 - 1e-3)
            best = np.minimum(best, err)
            if err[0] < done or (iterations > 8 and err.min() < done) or (iterations > 8 and stalled.all()):
                break
            jac = np.cross(axes[:, ks, axs], (tails[:, None] - heads[:, ks])).transpose(0, 2, 1)  # per rad
            push = np.einsum("bin,bi->bn", jac, e)
            free = ~(((v <= self.lo) & (push < 0)) | ((v >= self.hi) & (push > 0)))
            jf = jac * free[:, None, :]
            step = np.einsum(
                "bin,bi->bn",
                jf,
                np.linalg.solve(jf @ jf.transpose(0, 2, 1) + damping, e[:, :, None])[:, :, 0],
            )
            step = np.degrees(step)
            largest = np.abs(step).max(axis=1, keepdims=True)
            step *= np.minimum(1.0, MAX_STEP / np.maximum(largest, 1e-300))
            v = np.clip(v + step, self.lo, self.hi)
        angles[:, ks, axs] = v
        tails = self._forward(base, angles, offsets)[0]
        err = np.linalg.norm(target - tails, axis=1)
        # the current pose's own descent unless a restart reaches clearly nearer
        pick = 0 if err[0] <= err.min() + KEEP * self.size else int(np.argmin(err))
        out[self.chain] = angles[pick]
        return IKResult(out, float(err[pick]), iterations)

    def tail_of(
        self,
        world: np.ndarray,
        rotations: np.ndarray,
        translate: np.ndarray,
        slides: np.ndarray | None = None,
    ) -> np.ndarray:
        """The joint's posed tail for chain angles in `rotations` (the rest as in `world`)."""
        base = self._base(world, translate)
        return self._forward(base, rotations[self.chain][None], self._slid(slides))[0][0]
