# expect: 7:13 joint 'spine' is its own parent
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: spine
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
