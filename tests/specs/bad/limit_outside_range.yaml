# expect: 11:11 limit -200 is outside [-180, 180] degrees
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    dof:
      x: [-30, 30]
      z: [-200, 30]
parts:
  - bone: spine
    capsule: {radius: 0.1}
