# expect: 13:23 pose 'open': joint 'finger' ty = 0.05 is outside its limit [0, 0.04] (model units)
rigc: 1
name: bad
skeleton:
  - name: root
  - name: finger
    parent: root
    dof: {ty: [0, 0.04]}
    at: [0, 1, 0]
parts:
  - {bone: finger, sphere: {radius: 0.1}}
poses:
  open: {finger: {ty: 0.05}}
