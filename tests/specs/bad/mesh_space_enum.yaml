# expect: 11:42 "world" is not one of bone, model
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/cube.obj, space: world}
