# expect: 7:13 parent 'rooot' is not a joint; did you mean 'root'?
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: rooot
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {radius: 0.1}
