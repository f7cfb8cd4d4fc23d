# expect: 19:14 mirror_poses: 'wave_back' mirrors 'wave_right', which mirror_poses generates itself; mirror a pose written in poses
rigc: 1
name: bad
symmetry:
  names: {"*_l": "*_r"}
skeleton:
  - name: body
    tail: [0, 1, 0]
  - name: arm_l
    parent: body
    at: [0.2, 0.8, 0]
    tail: [0.4, 0, 0]
parts:
  - {bone: body, capsule: {radius: 0.2}}
poses:
  wave: {arm_l: [0, 0, 40]}
mirror_poses:
  wave_right: wave
  wave_back: wave_right  # once: "'wave_right' is not a pose written in poses; did you mean 'wave_right'?"
