# expect: 4:9 facing [1, 1, 0] is not perpendicular to the up axis Y; set its y component to 0
rigc: 1
name: bad
facing: [1, 1, 0]
skeleton:
  - name: root
parts:
  - {bone: root, sphere: {radius: 0.1}}
