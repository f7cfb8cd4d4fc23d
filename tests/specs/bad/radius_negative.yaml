# expect: 11:23 capsule.radius must be positive, got -0.1
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: -0.1}
