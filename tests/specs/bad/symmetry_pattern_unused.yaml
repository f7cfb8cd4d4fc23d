# expect: 6:25 symmetry.names: pattern "*_L" matches no joint or part name; fix it or remove it
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r", "*_L": "*_R"}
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
