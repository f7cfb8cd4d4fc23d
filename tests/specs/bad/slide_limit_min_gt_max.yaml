# expect: 8:15 joint 'finger': ty limit [0.04, 0] has min > max; write [min, max]
rigc: 1
name: bad
skeleton:
  - name: root
  - name: finger
    parent: root
    dof: {ty: [0.04, 0]}
    at: [0, 1, 0]
parts:
  - {bone: finger, sphere: {radius: 0.1}}
