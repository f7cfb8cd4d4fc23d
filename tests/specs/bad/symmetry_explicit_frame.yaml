# expect: 11:5 joint 'arm_l': symmetry does not mirror an explicit `frame`, and this joint gets a twin or has one below it; write both sides without `symmetry`, or give this joint head, tail and roll instead
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r"}
skeleton:
  - {name: body, tail: [0, 1, 0]}
  - name: arm_l
    parent: body
    frame: {x: [0, 1, 0], y: [1, 0, 0]}
    at: [0.2, 0.8, 0]
    tail: [0.5, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
  - {bone: arm_l, capsule: {radius: 0.1}}
