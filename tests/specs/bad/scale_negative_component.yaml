# expect: 12:16 part 'spine_0' scale[1] must be positive, got -1
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
    scale: [1, -1, 1]
