"""Real robots for the tests: the vendored URDFs of tests/robots/, imported by `rigc import urdf`
with random in-limit poses appended, and yourdfpy's own forward kinematics to hold rigc to.

ROBOTS: name -> (URDF, --geometry, packages, URDF text filter). r2d2's two Collada fingers are
refused by rigc's mesh readers today (.dae; the mesh-hygiene work adds it), so its variant here
drops those two mesh visuals from the URDF text; everything else is the files as fetched.
"""

from __future__ import annotations

import io
import math
import re
import shutil
from pathlib import Path

import numpy as np

ROBOTS_DIR = Path(__file__).resolve().parent / "robots"
N_POSES = 6
SEED = 23


def _without_meshes(text: str) -> str:
    return re.sub(
        r"<visual>\s*(<origin[^>]*/>\s*)?<geometry>\s*<mesh[^>]*/>\s*</geometry>\s*</visual>", "", text
    )


ROBOTS = {
    "r2d2": ("r2d2/urdf/06-flexible.urdf", "visual", {"urdf_tutorial": "."}, _without_meshes),
    "a1": ("a1/urdf/a1.urdf", "collision", {}, None),
    "ur5": ("ur5/urdf/ur5.urdf", "collision", {"ur_description": "."}, None),
    "panda": ("panda/urdf/panda_arm_hand.urdf", "collision", {"franka_description": "."}, None),
    "p3at": ("p3at/urdf/amrPioneer3AT.urdf", "visual", {"amr_robots_description": "."}, None),
    # Franka's own xacro (upstream franka_ros), expanded by the importer: the same vendored meshes
    "panda_xacro": ("panda/robots/panda/panda.urdf.xacro", "collision", {"franka_description": "."}, None),
}
XACRO_ARGS = {"panda_xacro": {"hand": "true"}}  # a .xacro robot's --xacro-arg values


def urdf_copy(name: str, folder: Path) -> Path:
    """The robot's folder copied into `folder`/name (so its meshes lie inside the spec's asset
    root), with its URDF beside the spec to be written (filtered if its entry says so)."""
    rel, _, _, keep = ROBOTS[name]
    home = folder / name
    shutil.copytree(ROBOTS_DIR / rel.split("/")[0], home, dirs_exist_ok=True)
    text = (ROBOTS_DIR / rel).read_text(encoding="utf-8")
    out = home / (f"{name}.urdf.xacro" if rel.endswith(".xacro") else f"{name}.urdf")
    out.write_text(keep(text) if keep else text, encoding="utf-8")
    return out


def random_configs(urdf, n: int = N_POSES, seed: int = SEED) -> list[dict[str, float]]:
    """n random joint configurations inside every joint's limits (URDF units: radians, metres);
    continuous joints within two turns each way. Mimic joints are left out (at 0)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        cfg = {}
        for joint in urdf.robot.joints:
            if joint.type == "fixed" or joint.mimic is not None:
                continue
            if joint.type == "continuous":
                lo, hi = -4 * math.pi, 4 * math.pi
            else:
                lo, hi = joint.limit.lower, joint.limit.upper
            cfg[joint.name] = float(rng.uniform(lo, hi))
        out.append(cfg)
    return out


def with_mimics(urdf, cfg: dict[str, float]) -> dict[str, float]:
    """The configuration with every mimic joint set as the importer's comment says to (value =
    multiplier * q + offset of the joint it mimics), which yourdfpy's FK does on its own."""
    out = dict(cfg)
    for joint in urdf.robot.joints:
        mimic = joint.mimic
        if mimic is not None:
            mult = 1.0 if mimic.multiplier is None else float(mimic.multiplier)
            off = 0.0 if mimic.offset is None else float(mimic.offset)
            out[joint.name] = mult * cfg.get(mimic.joint, 0.0) + off
    return out


def pose_yaml(urdf, configs: list[dict[str, float]]) -> str:
    """A `poses:` section: pose k sets every joint of configs[k] as the contract maps it
    ({x: degrees(q)} for revolute and continuous joints, {tx: d} for prismatic ones)."""
    from rigc.importers.urdf import identifier

    lines = ["poses:"]
    for k, cfg in enumerate(configs):
        lines.append(f"  random_{k}:")
        for name, value in with_mimics(urdf, cfg).items():
            kind = urdf.joint_map[name].type
            entry = f"{{tx: {value!r}}}" if kind == "prismatic" else f"{{x: {math.degrees(value)!r}}}"
            lines.append(f"    {identifier(name)}: {entry}")
    return "\n".join(lines) + "\n"


def import_robot(name: str, folder: Path, check_overlaps: bool = True) -> tuple[Path, object, list]:
    """(spec path, yourdfpy URDF, configs): the robot imported into `folder` with its random
    poses appended, in `folder`/name with a copy of the robot's files (packages resolve there)."""
    import yourdfpy

    from rigc.importers.urdf import expand_xacro, import_urdf, is_xacro

    _, geometry, packages, _ = ROBOTS[name]
    source = urdf_copy(name, folder)
    spec = source.parent / f"{name}.yaml"
    pkgs = {k: source.parent / v for k, v in packages.items()}
    args = XACRO_ARGS.get(name, {})
    text = import_urdf(source, spec, geometry, pkgs, check_overlaps=check_overlaps, xacro_args=args)
    described = io.BytesIO(expand_xacro(source, pkgs, args)) if is_xacro(source) else str(source)
    urdf = yourdfpy.URDF.load(described, load_meshes=False, build_scene_graph=True)
    configs = random_configs(urdf)
    spec.write_text(text + pose_yaml(urdf, configs), encoding="utf-8")
    return spec, urdf, configs


def link_of_joint(urdf, rig) -> list[str]:
    """Per rigc joint, the URDF link it moves (the root: the base link), by the contract's names."""
    from rigc.importers.urdf import identifier

    by_name = {identifier(j.name): j.child for j in urdf.robot.joints}
    return [urdf.base_link if j.parent < 0 else by_name[j.name] for j in rig.joints]


def urdf_transforms(urdf, links: list[str], cfg: dict[str, float]) -> np.ndarray:
    """(J, 4, 4) world transforms of `links` by yourdfpy's forward kinematics at `cfg`."""
    urdf.update_cfg({**{n: 0.0 for n in urdf.actuated_joint_names}, **cfg})
    return np.stack([urdf.get_transform(link, urdf.base_link) for link in links])
