# expect: 15:13 only the root may be translated, and 'spine' is not the root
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
poses:
  shift:
    root: {translate: [0, 1, 0]}
    spine: {translate: [0, 0.5, 0], x: 10}
