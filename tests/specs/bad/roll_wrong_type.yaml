# expect: 9:11 roll: expected a number, got a string "left"
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
    roll: left
parts:
  - bone: spine
    capsule: {radius: 0.1}
