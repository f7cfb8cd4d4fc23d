# expect: 11:18 mesh file 'meshes/cube.fbx': '.fbx' files are not supported; rigc reads .obj, .stl, .ply, .off, .glb, .gltf, .dae: export the part as .glb or .obj
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    mesh: {file: meshes/cube.fbx}
