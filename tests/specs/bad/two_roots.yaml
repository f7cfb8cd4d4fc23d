# expect: 9:11 joint 'other' has no parent, but 'root' is already the root
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
  - name: other
    at: [1, 0, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
