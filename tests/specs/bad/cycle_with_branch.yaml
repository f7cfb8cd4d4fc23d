# expect: 10:13 joints form a cycle: arm -> elbow -> arm
rigc: 1
name: bad
skeleton:
  - name: root
  - name: hand
    parent: arm
    at: [0, 1, 0]
  - name: arm
    parent: elbow
    at: [0, 1, 0]
  - name: elbow
    parent: arm
    at: [0, 1, 0]
parts:
  - bone: root
    sphere: {radius: 0.1}
