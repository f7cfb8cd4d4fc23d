# expect: 11:43 "patch" is not one of holes, hull
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/cube.obj, repair: patch}
