"""rigc: a declarative rig compiler.

Kept import-light on purpose: `rigc --help` must start fast, so heavy modules (pxr, manifold3d,
OpenImageIO) are imported only inside the commands that need them.
"""

__version__ = "0.1.0"
