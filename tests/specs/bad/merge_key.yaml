# expect: 12:15 merge keys (<<)
rigc: 1
name: bad
skeleton:
  - name: root
  - name: spine
    parent: root
    at: [0, 1, 0]
defaults: &d {radius: 0.1}
parts:
  - bone: spine
    capsule: {<<: *d}
