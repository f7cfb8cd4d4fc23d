"""rigc: a declarative rig compiler.

Kept import-light on purpose: `rigc --help` must start fast, so heavy modules (pxr, manifold3d,
OpenImageIO) are imported only inside the commands that need them; the code of rigc's
dataclasses comes out of a cache (rigc.cache) instead of being compiled on every start.
"""

__version__ = "0.1.0"

from rigc import cache  # noqa: E402 (after __version__, which rigc.cache's imports may read)

cache.install()
