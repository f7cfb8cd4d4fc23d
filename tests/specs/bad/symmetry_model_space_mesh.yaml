# expect: 16:71 part 'glove_l' on bone 'arm_l' gets a twin, but a mesh in model space cannot be mirrored (it takes no scale); give it space: bone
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
  - {bone: arm_l, name: glove_l, mesh: {file: meshes/cube.obj, space: model}}
