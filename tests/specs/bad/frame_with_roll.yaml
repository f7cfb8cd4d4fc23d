# expect: 9:5 joint 'arm' gives both 'frame' and 'roll'; an explicit frame already fixes the roll, so remove 'roll'
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
    roll: 30
    frame: {x: [1, 0, 0], y: [0, 1, 0]}
parts:
  - {bone: arm, sphere: {radius: 0.1}}
