# expect: 7:48 joint 'b' blend must be positive, got 0
rigc: 1
name: bad_blend
skinning: smooth
skeleton:
  - {name: a, tail: [0, 1, 0]}
  - {name: b, parent: a, at: [0, 1, 0], blend: 0}
parts:
  - {bone: a, capsule: {radius: 0.1}}
  - {bone: b, capsule: {radius: 0.1}}
