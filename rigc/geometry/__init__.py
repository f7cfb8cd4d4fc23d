"""The geometry passes, numpy end to end: `skeleton` (bone frames, posing), `parts` (part
solids), `union` (manifold3d, with the part of every triangle), `binding` (joint per vertex),
over the shared maths of `transforms` and the measures of `quality`."""
