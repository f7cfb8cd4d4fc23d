# expect: 17:3 poses: "2bad" is not a valid name
# expect: 19:3 poses: "also-bad" is not a valid name
rigc: 1
name: pose_names
skeleton:
  - name: a
  - name: b
    parent: a
    at: [0, 1, 0]
parts:
  - bone: a
    capsule: {radius: 0.1}
poses:
  # each bad name is reported at its own line (once: both at the first pose's)
  good:
    b: [1, 0, 0]
  2bad:
    b: [1, 0, 0]
  also-bad:
    b: [2, 0, 0]
