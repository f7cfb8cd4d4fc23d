# expect: 5:9 facing is a zero vector; give the direction the rig faces
rigc: 1
name: bad
up_axis: Z
facing: [0, 0, 0]
skeleton:
  - name: root
parts:
  - {bone: root, sphere: {radius: 0.1}}
