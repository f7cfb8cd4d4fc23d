# expect: 9:13 joint 'tail' repeat: repeat needs at least 1 link, got 0
rigc: 1
name: bad
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: tail
    parent: body
    repeat: 0
    at: [0, 0, -0.1]
parts:
  - {bone: body, capsule: {radius: 0.2}}
