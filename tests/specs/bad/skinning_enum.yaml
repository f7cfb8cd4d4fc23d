# expect: 6:11 "soft" is not one of rigid, smooth
rigc: 1
name: bad_skinning
skeleton:
  - {name: a, tail: [0, 1, 0]}
skinning: soft
parts:
  - {bone: a, capsule: {radius: 0.1}}
