# expect: 10:5 part 'belly' has no shape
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
    at: [0, 0.5, 0]
