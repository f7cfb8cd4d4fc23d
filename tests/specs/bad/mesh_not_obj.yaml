# expect: 11:18 mesh file 'meshes/cube.stl' is not an .obj file
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/cube.stl}
