# expect: 11:37 cylinder.length must be positive, got 0
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    cylinder: {radius: 0.1, length: 0}
