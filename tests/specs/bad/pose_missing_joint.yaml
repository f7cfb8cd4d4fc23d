# expect: 14:5 'spin' is not a joint; did you mean 'spine'?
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
  bend:
    spin: [10, 0, 0]
