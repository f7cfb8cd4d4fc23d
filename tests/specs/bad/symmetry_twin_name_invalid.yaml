# expect: 10:11 joint 'arm_l': its twin's name 'arm-r' (by symmetry.names "*_l") is not a valid name; use letters, digits and _, not starting with a digit
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*-r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
  - {bone: arm_l, capsule: {radius: 0.05}}
