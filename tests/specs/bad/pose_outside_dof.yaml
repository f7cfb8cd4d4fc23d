# expect: 15:16 pose 'bend': joint 'spine' x = 75 is outside its limit [-30, 60]
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    dof: {x: [-30, 60], z: [-20, 20]}
parts:
  - bone: spine
    capsule: {radius: 0.1}
poses:
  bend:
    spine: {x: 75}
