# expect: 12:11 joint 'arm_l' cannot be mirrored across plane x: the centre joint 'body' it hangs from is not symmetric across the plane (a centre joint's head and bone must lie in the plane, with a roll that is a multiple of 90 degrees)
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
    # a rolled spine has no mirror image of itself
    roll: 30
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
    dof: {z: [-20, 80]}
parts:
  - {bone: body, capsule: {radius: 0.2}}
  - {bone: arm_l, capsule: {radius: 0.05}}
