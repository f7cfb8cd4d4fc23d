# expect: 11:11 joint 'tail_2' is written here and also generated as link 2 of 'tail' by repeat; rename one of them
rigc: 1
name: bad
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: tail
    parent: body
    repeat: 4
    at: [0, 0, -0.1]
  - name: tail_2
    parent: body
    at: [0.1, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
