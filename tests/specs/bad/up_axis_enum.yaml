# expect: 4:10 "X" is not one of Y, Z
rigc: 1
name: bad
up_axis: X
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
