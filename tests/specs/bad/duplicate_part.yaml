# expect: 14:11 part name 'body' is already used by the part on line 10
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    name: body
    capsule: {radius: 0.1}
  - bone: root
    name: body
    sphere: {radius: 0.2}
