"""Golden checks, what CI relies on to catch a broken rig: `fingerprint` (a pose in numbers,
and what changed in words), `images` (renders against stored PNGs), `poses` (both, per pose),
`report` (the HTML report of a failed check)."""
