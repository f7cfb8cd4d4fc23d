# expect: 9:14 dof.x: expected a list, got a string "wide"
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    dof: {x: wide}
parts:
  - bone: spine
    capsule: {radius: 0.1}
