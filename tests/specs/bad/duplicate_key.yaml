# expect: 13:5 duplicate key 'color'
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
    color: "#ff0000"
    color: "#00ff00"
