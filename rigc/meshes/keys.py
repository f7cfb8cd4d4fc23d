"""What a spec's mesh part may ask of the mesh stage (light: the front end checks it first)."""

REPAIRS = ("holes", "hull")
"""`repair:` values: `holes` fills holes (pymeshfix), `hull` uses the convex hull (manifold3d)."""
