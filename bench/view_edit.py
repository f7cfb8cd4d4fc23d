"""Direct manipulation in `rigc view`: IK solves per second, and save to recompiled view.

IK (rigc.view.ik.ChainSolver, batched damped least squares with restarts): targets are the tails
of random in-limit poses of the chain (all reachable), solved from the rest pose ("jump") and as
a drag (each target a small step from the last, solved from the previous answer, as the page
does on every mouse move). Chains: the biped's arm (hand_l up to the chest, 10 unknowns), leg
(foot_l up to the hips) and neck; the 500-joint centipede (bench/gen.py) knee (default anchor)
and a 20-joint stretch of its spine (anchor 20 joints up, 60 unknowns). Against scipy's
`least_squares` (trf, limits as bounds, analytic Jacobian) on the same targets from the same
start. Alternating blocks, medians.

Save to view: on a copy of the biped served by a Poser, "Save pose" (round, compile the new text,
write atomically, show) and an edit-mode head move + "Save skeleton", timed from the call to the
new rig in the viser scene.

    .venv/bin/python bench/view_edit.py
"""

from __future__ import annotations

import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import gen  # noqa: E402

from rigc.geometry.skeleton import posed_world  # noqa: E402
from rigc.golden.fingerprint import model_size  # noqa: E402
from rigc.pipeline import build  # noqa: E402
from rigc.view.ik import _RAD, ChainSolver, default_anchor  # noqa: E402
from rigc.view.poser import Poser  # noqa: E402
from rigc.view.server import start_server, stop_server  # noqa: E402

TARGETS = 60
BLOCKS = 3
DRAG_STEPS = 120
TARGET_SOLVES = 20.0


def _targets(solver: ChainSolver, n: int, seed: int) -> list[np.ndarray]:
    rig, skel = solver.rig, solver.skeleton
    rng = np.random.default_rng(seed)
    rest = np.zeros((len(rig.joints), 3))
    out = []
    for _ in range(n):
        pose = rest.copy()
        for k, a in solver.vars:
            lim = rig.joints[solver.chain[k]].limits[a]
            pose[solver.chain[k], a] = rng.uniform(lim[0], lim[1])
        out.append(solver.tail_of(skel.rest_world, pose, np.zeros(3)))
    return out


def _scipy_solve(solver: ChainSolver, target: np.ndarray) -> float:
    """The alternative measured: scipy's bounded trust-region least squares from the rest pose."""
    from scipy.optimize import least_squares

    base = solver._base(solver.skeleton.rest_world, np.zeros(3))
    start = np.zeros((len(solver.chain), 3))
    ks, axs = solver.ks, solver.axs

    def forward(v):
        angles = start.copy()
        angles[ks, axs] = v
        tails, heads, axes = solver._forward(base, angles[None])
        return tails[0], heads[0], axes[0]

    def residual(v):
        return forward(v)[0] - target

    def jacobian(v):
        tail, heads, axes = forward(v)
        return np.cross(axes[ks, axs], tail - heads[ks]).T * _RAD

    x0 = np.clip(np.zeros(len(ks)), solver.lo, solver.hi)
    res = least_squares(residual, x0, jac=jacobian, bounds=(solver.lo, solver.hi), method="trf", max_nfev=200)
    return float(np.linalg.norm(residual(res.x)))


def _chain_numbers(label: str, compiled, joint: int, anchor: int) -> dict:
    rig, skel = compiled.rig, compiled.skeleton
    size = model_size(compiled)
    solver = ChainSolver(rig, skel, joint, anchor, size)
    targets = _targets(solver, TARGETS, seed=1)
    rest = np.zeros((len(rig.joints), 3))
    zero = np.zeros(3)
    ours, theirs, errors, scipy_errors = [], [], [], []
    for _ in range(BLOCKS):  # alternating blocks
        t0 = time.perf_counter()
        errors = [solver.solve(skel.rest_world, rest, zero, t).error / size for t in targets]
        ours.append(len(targets) / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        scipy_errors = [_scipy_solve(solver, t) / size for t in targets]
        theirs.append(len(targets) / (time.perf_counter() - t0))
    # a drag: small steps from one reachable target to the next, warm-started like the page
    path = np.concatenate(
        [np.linspace(a, b, DRAG_STEPS // 4) for a, b in zip(targets[:4], targets[1:5], strict=True)]
    )
    rotations = rest.copy()
    t0 = time.perf_counter()
    for target in path:
        world = posed_world(skel, rotations, zero)
        rotations = solver.solve(world, rotations, zero, target).rotations
    drag = len(path) / (time.perf_counter() - t0)
    return {
        "chain": label,
        "joints": len(solver.chain),
        "unknowns": len(solver.vars),
        "solves_per_s": statistics.median(ours),
        "drag_per_s": drag,
        "reached": sum(e <= 1e-4 for e in errors) / len(errors),
        "scipy_per_s": statistics.median(theirs),
        "scipy_reached": sum(e <= 1e-4 for e in scipy_errors) / len(scipy_errors),
    }


def _save_numbers() -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="rigc-view-edit-bench-"))
    spec = tmp / "biped.yaml"
    shutil.copy(ROOT / "examples" / "biped.yaml", spec)
    server = start_server("127.0.0.1", 0)
    poser = Poser(server, build(spec).require(), echo=lambda _t: None, spec=str(spec), editable=True)
    manip = poser.manip
    out: dict = {"save_pose": [], "edit": [], "save_skeleton": []}
    try:
        hand = poser.compiled.rig.joint_index("hand_l")
        for k in range(5):
            manip.select(hand)
            world = poser.world()
            manip.reach(world[hand, :3, 3] + np.array([0.0, 0.05 * (k + 1), 0.05]))
            t0 = time.perf_counter()
            assert manip.save_pose(f"bench_{k % 2}")
            out["save_pose"].append(time.perf_counter() - t0)
        manip.set_mode("edit")
        manip.select(0)
        for k in range(5):
            t0 = time.perf_counter()
            assert manip.move_head([0.0, 1.0 + 0.01 * (k % 2 + 1), 0.0])
            out["edit"].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            assert manip.save_skeleton()
            out["save_skeleton"].append(time.perf_counter() - t0)
    finally:
        poser.stop()
        stop_server(server)
        shutil.rmtree(tmp, ignore_errors=True)
    return {k: statistics.median(v) for k, v in out.items()}


def measure() -> dict:
    biped = build(ROOT / "examples" / "biped.yaml").require()
    rig = biped.rig
    chains = []
    for name in ("hand_l", "foot_l", "head"):
        joint = rig.joint_index(name)
        chains.append(_chain_numbers(f"biped {name}", biped, joint, default_anchor(rig, joint)))
    tmp = Path(tempfile.mkdtemp(prefix="rigc-view-edit-bench-"))
    try:
        big = build(gen.write_validation_spec(tmp)).require()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    brig = big.rig
    knee = brig.joint_index("s050_knee_l")
    chains.append(
        _chain_numbers(f"500 joints: {brig.joints[knee].name}", big, knee, default_anchor(brig, knee))
    )
    chains.append(
        _chain_numbers("500 joints: 20 spine joints", big, brig.joint_index("s060"), brig.joint_index("s040"))
    )
    return {"chains": chains, "save": _save_numbers()}


def report(result: dict) -> str:
    lines = [
        "IK solves per second (rigc.view.ik: batched damped least squares, 15 fixed restarts solved alongside the"
        f' current pose), {TARGETS} reachable targets from the rest pose ("jump"), and a drag of {DRAG_STEPS}'
        " small steps warm-started from the last answer, as the page solves on every mouse move; scipy's bounded"
        f" `least_squares` (trf) on the same targets for comparison. Reached: within 1e-4 of the model size. Target"
        f" at least {TARGET_SOLVES:.0f} solves/s on the biped.",
        "",
        "| chain | joints | unknowns | jump solves/s | reached | drag solves/s | scipy trf solves/s | scipy reached |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in result["chains"]:
        lines.append(
            f"| {c['chain']} | {c['joints']} | {c['unknowns']} | {c['solves_per_s']:.0f} | {c['reached']:.0%} |"
            f" {c['drag_per_s']:.0f} | {c['scipy_per_s']:.0f} | {c['scipy_reached']:.0%} |"
        )
    s = result["save"]
    lines += [
        "",
        "Save to recompiled view on the biped (median of 5, from the call to the new rig in the viser scene):"
        f" Save pose {s['save_pose'] * 1000:.0f} ms (round, compile the new text, atomic write, show);"
        f" an edit-mode head move {s['edit'] * 1000:.0f} ms (span edit, compile, show);"
        f" Save skeleton {s['save_skeleton'] * 1000:.0f} ms (write only: the page already shows the compiled edit).",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    print(report(measure()))
