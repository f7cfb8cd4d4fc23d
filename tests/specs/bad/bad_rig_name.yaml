# expect: 3:7 "2legs" is not a valid name
rigc: 1
name: 2legs
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
