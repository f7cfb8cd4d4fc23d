# expect: 10:11 bone 'spin' is not a joint; did you mean 'spine'?
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spin
    capsule: {radius: 0.1}
