# expect: 9:13 joint 'tail': repeat makes the skeleton 70001 joints; a rig holds at most 65536 (glTF's skin limit); repeat fewer links
rigc: 1
name: bad
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: tail
    parent: body
    repeat: 70000
    at: [0, 0, -0.1]
parts:
  - {bone: body, capsule: {radius: 0.2}}
