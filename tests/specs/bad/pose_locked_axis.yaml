# expect: 15:16 joint 'spine' is locked about y
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    dof: {x: [-30, 60]}
parts:
  - bone: spine
    capsule: {radius: 0.1}
poses:
  twist:
    spine: [0, 15, 0]
