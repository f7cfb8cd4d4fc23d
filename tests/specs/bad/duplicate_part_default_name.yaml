# expect: 13:5 gets the default name 'spine_1', which the part on line 10 already uses
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    name: spine_1
    sphere: {radius: 0.2}
  - bone: spine
    capsule: {radius: 0.1}
  - bone: spine
    capsule: {radius: 0.05}
