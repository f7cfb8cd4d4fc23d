# expect: 6:15 joint 'a' skinning: "smoth" is not one of rigid, smooth
rigc: 1
name: bad_joint_skinning
skeleton:
  - name: a
    skinning: smoth
parts:
  - {bone: a, sphere: {radius: 0.1}}
