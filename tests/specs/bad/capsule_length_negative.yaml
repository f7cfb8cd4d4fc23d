# expect: 11:36 capsule.length must be positive, got -1
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1, length: -1}
