# expect: 17:5 part #2 gets the default name 'arm_r_0', which the part on line 15 already uses; give one of them another 'name' (twin of the part on line 17 by symmetry)
rigc: 1
name: bad
symmetry:
  plane: x
  names: {"*_l": "*_r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
parts:
  - {bone: body, name: arm_r_0, capsule: {radius: 0.2}}
  # its twin on arm_r takes the default name arm_r_0
  - {bone: arm_l, capsule: {radius: 0.05}}
