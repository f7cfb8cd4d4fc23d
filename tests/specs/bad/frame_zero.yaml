# expect: 9:16 joint 'arm': frame x is a zero vector; give a direction
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
    frame: {x: [0, 0, 0], y: [0, 1, 0]}
parts:
  - {bone: arm, sphere: {radius: 0.1}}
