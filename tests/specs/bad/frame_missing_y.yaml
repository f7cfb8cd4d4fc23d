# expect: 9:12 joint 'arm' frame: missing required key 'y'
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
    frame: {x: [1, 0, 0]}
parts:
  - {bone: arm, sphere: {radius: 0.1}}
