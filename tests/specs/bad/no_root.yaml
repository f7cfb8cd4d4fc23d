# expect: 6:3 the skeleton has no root
# expect: 7:13 joints form a cycle: a -> b -> a
rigc: 1
name: bad
skeleton:
  - name: a
    parent: b
  - name: b
    parent: a
parts:
  - bone: a
    sphere: {radius: 0.1}
