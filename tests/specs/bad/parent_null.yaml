# expect: 7:13 parent: expected a string, got null
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: null
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
