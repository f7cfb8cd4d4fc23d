# expect: 11:15 unknown key 'raduis' in part 'spine_0' capsule; did you mean 'radius'?
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
parts:
  - bone: spine
    capsule: {raduis: 0.1}
