# expect: 2:1 missing required key 'rigc'
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
