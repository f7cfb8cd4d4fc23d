# expect: 5:11 joint 'root' has zero length
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm_l
    parent: root
    at: [1, 0, 0]
  - name: arm_r
    parent: root
    at: [-1, 0, 0]
parts:
  - bone: arm_l
    capsule: {radius: 0.1}
