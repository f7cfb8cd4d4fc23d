"""The headless renderer: `camera` (views, framing), `raster` (the numpy kernel and shading),
`scene` (a compiled rig's poses and colourings), `images` (PNG files, metadata, contact sheets).
Golden checks against stored renders are rigc.golden."""
