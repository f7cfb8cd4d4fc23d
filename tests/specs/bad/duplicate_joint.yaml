# expect: 9:11 joint name 'arm' is already used on line 6
rigc: 1
name: bad
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
  - name: arm
    parent: root
    at: [1, 0, 0]
parts:
  - bone: root
    sphere: {radius: 0.1}
