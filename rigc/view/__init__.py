"""`rigc view`: the paper's Poser in the browser, served by viser (the optional `view` extra).

Modules, from plain data to the live page: `layout` (what the 3D view shows, as numpy arrays:
one skinned mesh per colour with its own bones, bone poses, skeleton lines, framing), `pose`
(the slider state: limits, clamping, carrying it over a reload, "Copy pose as YAML"),
`server` (starting and stopping viser quietly on the asked host and port), `scene` (the viser
scene: lights, mesh slots, bone updates), `controls` (the joint sliders), `poser` (the page:
ties them together), `reload` (watching the spec and its mesh files, recompiling on save),
`manipulate` (selection, rotation rings, the IK handle, edit mode, saving into the spec), `ik`
(gizmo angles and the IK solver), `document` (the page's text, undo and redo, the guarded save).

Only `server` imports viser, inside its functions: nothing else in rigc loads it, and without it
`rigc view` says which extra to install.
"""
