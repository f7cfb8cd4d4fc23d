"""The headless renderer and golden checks: `camera` (views, framing), `raster` (the numpy
kernel and shading), `scene` (a compiled rig's poses and colourings), `images` (PNG files,
metadata, contact sheets), `golden` (comparison with stored images, reports)."""
