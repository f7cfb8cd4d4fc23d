# expect: 14:11 joint 'arm_r' is written here and also generated as the twin of 'arm_l' by symmetry; remove this entry (symmetry writes it)
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
  - name: arm_r
    parent: body
    at: [-0.2, 0.8, 0]
    tail: [-0.4, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
  - {bone: arm_l, capsule: {radius: 0.05}}
