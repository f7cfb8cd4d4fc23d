# expect: 9:60 part 'a_1' scale must not be 0; use a positive factor, or a negative one to mirror the part
# expect: 10:66 part 'a_2' scale[1] must not be 0; use a positive factor, or a negative one to mirror the part
rigc: 1
name: zero_scale
skeleton:
  - {name: a, tail: [0, 1, 0]}
parts:
  - {bone: a, box: {size: [0.2, 1, 0.3]}, scale: [-1, 1, 1]}
  - {bone: a, sphere: {radius: 0.3}, at: [0, 1, 0], scale: 0}
  - {bone: a, sphere: {radius: 0.3}, at: [0, 0.5, 0], scale: [1, 0, 1]}
