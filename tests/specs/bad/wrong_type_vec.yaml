# expect: 8:9 at: expected 3 numbers, got 2
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1]
parts:
  - bone: spine
    capsule: {radius: 0.1}
