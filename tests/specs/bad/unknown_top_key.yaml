# expect: 4:1 unknown key 'skeletton' in the top level; did you mean 'skeleton'?
rigc: 1
name: bad
skeletton:
  - name: root
parts:
  - bone: root
    capsule: {radius: 0.1}
