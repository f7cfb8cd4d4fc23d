# expect: 6:5 joint #1: expected a mapping, got a string "root"
# expect: 7:5 joint #2: expected a mapping, got a string "spine"
rigc: 1
name: bad
skeleton:
  - root
  - spine
parts:
  - bone: spine
    capsule: {radius: 0.1}
