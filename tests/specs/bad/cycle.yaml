# expect: 7:13 joints form a cycle: a -> c -> b -> a
rigc: 1
name: bad
skeleton:
  - name: root
  - name: a
    parent: c
    at: [0, 1, 0]
  - name: b
    parent: a
    at: [0, 1, 0]
  - name: c
    parent: b
    at: [0, 1, 0]
parts:
  - bone: root
    sphere: {radius: 0.1}
