# expect: 18:20 pose 'lean_right': joint 'body' z = -25 is outside its limit [-20, 30] (mirror of pose 'lean' by mirror_poses)
rigc: 1
name: bad
symmetry:
  names: {"*_l": "*_r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
    dof: {z: [-20, 30]}
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
poses:
  # the centre joint's limits are not their own mirror image: leaning 25 one way has no mirror
  lean: {body: {z: 25}}
mirror_poses:
  lean_right: lean
