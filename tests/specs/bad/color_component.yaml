# expect: 12:18 colour components must be in 0..1, got 1.5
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
    color: [0.5, 1.5, 0.2]
