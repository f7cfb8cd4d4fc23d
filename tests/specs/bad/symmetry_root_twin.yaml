# expect: 8:11 joint 'body_l' is the root, so it cannot have a twin (it would be a second root); rename it so no symmetry pattern matches
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r"}
skeleton:
  - name: body_l
    tail: [0, 1, 0]
parts:
  - {bone: body_l, capsule: {radius: 0.2}}
