# expect: 8:15 joint 'finger' dof.tx: expected 2 numbers, got 3
rigc: 1
name: bad
skeleton:
  - name: root
  - name: finger
    parent: root
    dof: {tx: [0, 0.1, 0.2]}
    at: [0, 1, 0]
parts:
  - {bone: finger, sphere: {radius: 0.1}}
