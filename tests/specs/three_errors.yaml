# expect: 13:13 joint 'hand': parent 'arn' is not a joint; did you mean 'arm'?
# expect: 19:15 unknown key 'raduis' in part 'arm_0' capsule; did you mean 'radius'?
# expect: 22:14 pose 'reach': joint 'arm' x = 120 is outside its limit [-90, 90]
rigc: 1
name: three_errors
skeleton:
  - name: root
  - name: arm
    parent: root
    at: [0, 1, 0]
    dof: {x: [-90, 90]}
  - name: hand
    parent: arn
    at: [0, 1, 0]
parts:
  - bone: root
    sphere: {radius: 0.2}
  - bone: arm
    capsule: {raduis: 0.1}
poses:
  reach:
    arm: {x: 120}
