# expect: 7:11 "left-arm" is not a valid name
# expect: 11:11 part 'left-arm_0' bone: "left-arm" is not a valid name
rigc: 1
name: bad
skeleton:
  - name: root
  - name: left-arm
    parent: root
    at: [0, 1, 0]
parts:
  - bone: left-arm
    capsule: {radius: 0.1}
