# expect: 12:5 'rotate' is not allowed with mesh space: model
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/cube.obj, space: model}
    rotate: [0, 90, 0]
