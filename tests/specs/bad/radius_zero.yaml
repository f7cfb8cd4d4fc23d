# expect: 11:22 sphere.radius must be positive, got 0
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    sphere: {radius: 0}
