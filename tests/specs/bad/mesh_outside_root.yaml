# expect: 12:18 mesh file '../outside.obj' resolves to
# expect: 12:18 outside the asset root
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: ../outside.obj}
