"""Small numpy helpers shared by the passes and back ends."""

from __future__ import annotations

import numpy as np


def column_bounds(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of each column of an (N, k) array, in its dtype.

    Column by column: numpy reduces `a.min(axis=0)` of a C-ordered (N, 3) array through a
    slow strided loop (~9x slower for 300k points); a strided column reduces at full speed.
    """
    columns = range(points.shape[1])
    return (
        np.array([points[:, k].min() for k in columns], dtype=points.dtype),
        np.array([points[:, k].max() for k in columns], dtype=points.dtype),
    )
