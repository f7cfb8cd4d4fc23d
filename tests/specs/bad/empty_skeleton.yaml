# expect: 4:11 skeleton is empty
rigc: 1
name: bad
skeleton: []
parts:
  - bone: spine
    capsule: {radius: 0.1}
