# expect: 4:18 meters_per_unit must be positive, got 0
rigc: 1
name: bad
meters_per_unit: 0
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
