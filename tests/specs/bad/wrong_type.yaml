# expect: 11:23 capsule.radius: expected a number, got a string "big"
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: "big"}
