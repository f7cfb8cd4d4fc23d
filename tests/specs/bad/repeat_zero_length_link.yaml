# expect: 7:11 joint 'tail_0' has zero length (its tail is at its head); give it a 'tail' or move its child (link 0 of 'tail' by repeat)
rigc: 1
name: bad
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: tail
    parent: body
    # no `at`: every link sits on the one before
    repeat: 3
parts:
  - {bone: body, capsule: {radius: 0.2}}
