"""UsdSkel's own skinning of a written asset: the reference rigc's posing is tested against."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def usdskel_posed(usd_path: Path, name: str, n_times: int) -> list[np.ndarray]:
    """UsdSkel's skinning of /<name>/Body at time codes 0..n_times-1 (skeleton space), through
    usd-core's own UsdSkel.Cache and SkinningQuery (pitfalls.md, "Reference skinning")."""
    from pxr import Usd, UsdSkel, Vt

    stage = Usd.Stage.Open(str(usd_path))
    root = stage.GetPrimAtPath(f"/{name}")
    cache = UsdSkel.Cache()
    cache.Populate(UsdSkel.Root(root), Usd.TraverseInstanceProxies())
    skel_query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath(f"/{name}/Skeleton")))
    body = stage.GetPrimAtPath(f"/{name}/Body")
    skinning = cache.GetSkinningQuery(body)
    rest = body.GetAttribute("points").Get()
    out = []
    for t in range(n_times):
        xforms = skel_query.ComputeSkinningTransforms(Usd.TimeCode(t))
        points = Vt.Vec3fArray(rest)
        assert skinning.ComputeSkinnedPoints(xforms, points, Usd.TimeCode(t)), f"skinning failed at {t}"
        out.append(np.array(points, dtype=np.float64))
    return out
