# expect: 13:23 pose 'open': joint 'finger' does not slide along tx (its dof has no 'tx'), but the pose moves it 0.02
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
  open: {finger: {tx: 0.02}}
