# expect: 5:11 joint 'root' has zero length
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 0, 0]
    tail: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
