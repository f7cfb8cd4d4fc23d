# expect: 12:23 pose 'open': joint 'finger' does not slide along tz (its dof has no 'tz'), but the pose moves it 0.1
rigc: 1
name: bad
skeleton:
  - name: root
  - name: finger
    parent: root
    at: [0, 1, 0]
parts:
  - {bone: finger, sphere: {radius: 0.1}}
poses:
  open: {finger: {tz: 0.1}}
