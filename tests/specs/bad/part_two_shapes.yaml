# expect: 13:5 part 'belly' has several shapes (capsule, sphere)
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    name: belly
    capsule: {radius: 0.1}
    sphere: {radius: 0.2}
