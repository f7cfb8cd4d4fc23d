# expect: 5:3 skeleton: expected a list, got a mapping
rigc: 1
name: bad
skeleton:
  root: {}
parts:
  - bone: spine
    capsule: {radius: 0.1}
