# expect: 8:13 joint 'spine' at[1]: inf is not a finite number
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, .inf, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
