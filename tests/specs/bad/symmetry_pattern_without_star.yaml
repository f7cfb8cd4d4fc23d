# expect: 6:11 symmetry.names: pattern 'left_' must hold exactly one '*' (the rest of the name), e.g. "*_l": "*_r"
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"left_": "right_*"}
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: left_arm
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
