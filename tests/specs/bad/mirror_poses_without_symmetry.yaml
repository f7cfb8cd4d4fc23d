# expect: 11:1 mirror_poses needs symmetry (its plane, and its names to say which joint is whose twin); add a symmetry section
rigc: 1
name: bad
skeleton:
  - name: body
    tail: [0, 1, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
poses:
  bend: {body: [10, 0, 0]}
mirror_poses:
  bend_other: bend
