# expect: 9:14 x limit [30, -30] has min > max
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    dof: {x: [30, -30]}
parts:
  - bone: spine
    capsule: {radius: 0.1}
