# expect: 11:18 mesh file 'meshes/nothere.obj' does not exist
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/nothere.obj}
