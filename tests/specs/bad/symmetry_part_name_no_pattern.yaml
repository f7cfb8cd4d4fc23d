# expect: 16:25 part 'glove' on bone 'arm_l' gets a twin on 'arm_r', but its name matches no pattern of symmetry.names; rename it to match one, or leave the name out (the twin's default name follows its bone)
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
parts:
  - {bone: body, capsule: {radius: 0.2}}
  - {bone: arm_l, name: glove, sphere: {radius: 0.06}, at: [0, 0.4, 0]}
