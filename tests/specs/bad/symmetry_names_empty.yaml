# expect: 4:19 symmetry.names is empty; give at least one pair of patterns, e.g. {"*_l": "*_r"}
rigc: 1
name: t
symmetry: {names: {}}
skeleton:
  - {name: body, tail: [0, 1, 0]}
parts:
  - {bone: body, capsule: {radius: 0.2}}
