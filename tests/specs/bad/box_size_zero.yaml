# expect: 11:23 part 'spine_0' box.size[1] must be positive, got 0
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    box: {size: [0.2, 0, 0.2]}
