# expect: 13:3 pose 'rest' is implicit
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
poses:
  rest:
    spine: [10, 0, 0]
