# expect: 9:30 joint 'arm': frame x and y are 45 degrees apart, not 90; give two perpendicular directions
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
    frame: {x: [1, 0, 0], y: [1, 1, 0]}
parts:
  - {bone: arm, sphere: {radius: 0.1}}
