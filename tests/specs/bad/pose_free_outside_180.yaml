# expect: 14:16 joint 'spine' y = 190 is outside its limit [-180, 180]
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
poses:
  spin:
    spine: {y: 190}
