# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# A lizard: Y up, facing +Z, 0.25 m off the ground. One left side of legs (`symmetry` writes the
# right), a tail of 8 links from one entry (`repeat`, each link 0.85 times the one before), and a
# walk whose other half is generated (`mirror_poses`). `rigc expand examples/lizard.yaml` prints
# the 19 joints and 25 parts this compiles.
# Local axes worth knowing: along the body (pelvis, chest, head, tail), x bends down (+) and
#   y turns to the left (+); on the left legs, z swings the upper leg forward (+) and x turns it
#   about the long axis; on the lower legs, z bends the knee. The right legs' twins mirror them:
#   their y and z turn the other way (z -35 swings the right upper leg forward).
rigc: 1
name: lizard
up_axis: Y

symmetry:
  plane: x
  names: {"*_l": "*_r"}

skeleton:
  - name: pelvis
    at: [0, 0.25, 0]
    tail: [0, 0, 0.18]
  - name: chest
    parent: pelvis
    at: [0, 0, 0.26]
    tail: [0, 0, 0.16]
    dof: {x: [-20, 20], y: [-30, 30]}
  - name: head
    parent: chest
    at: [0, 0.02, 0.22]
    tail: [0, 0, 0.15]
    dof: {x: [-30, 30], y: [-45, 45], z: [-10, 10]}
  - name: tail
    parent: pelvis
    at: [0, 0, -0.12]
    repeat: {count: 8, scale: 0.85}
    dof: {x: [-15, 15], y: [-25, 25]}

  - name: upper_arm_l
    parent: chest
    at: [0.08, -0.02, 0.06]
    tail: [0.13, -0.03, 0]
    dof: {x: [-30, 30], z: [-40, 50]}
  - name: forearm_l
    parent: upper_arm_l
    at: [0.13, -0.03, 0]
    tail: [0.01, -0.13, 0.03]
    dof: {z: [-60, 30]}
  - name: thigh_l
    parent: pelvis
    at: [0.08, -0.02, 0.02]
    tail: [0.14, -0.03, -0.02]
    dof: {x: [-30, 30], z: [-40, 50]}
  - name: shin_l
    parent: thigh_l
    at: [0.14, -0.03, -0.02]
    tail: [0.01, -0.14, 0.02]
    dof: {z: [-60, 30]}

parts:
  - {bone: pelvis, capsule: {radius: 0.08}, scale: [1.2, 0.8, 1], color: "#4f7a3a"}
  - {bone: chest, capsule: {radius: 0.085}, scale: [1.2, 0.8, 1], color: "#4f7a3a"}
  - {bone: head, name: skull, box: {size: [0.1, 0.15, 0.07]}, color: "#6a9a4a"}
  - {bone: head, name: eye_l, sphere: {radius: 0.018}, at: [0.045, 0.05, 0.025], segments: 16, color: "#202020"}
  - {bone: head, name: eye_r, sphere: {radius: 0.018}, at: [-0.045, 0.05, 0.025], segments: 16, color: "#202020"}
  - {bone: tail, capsule: {radius: 0.055}, color: "#4f7a3a"}
  - {bone: upper_arm_l, capsule: {radius: 0.035}, color: "#6a9a4a"}
  - {bone: forearm_l, capsule: {radius: 0.03}, color: "#6a9a4a"}
  - {bone: forearm_l, name: hand_l, box: {size: [0.07, 0.02, 0.08]}, at: [0, 0.13, 0.02], color: "#c8b060"}
  - {bone: thigh_l, capsule: {radius: 0.04}, color: "#6a9a4a"}
  - {bone: shin_l, capsule: {radius: 0.032}, color: "#6a9a4a"}
  - {bone: shin_l, name: foot_l, box: {size: [0.08, 0.02, 0.1]}, at: [0, 0.14, 0.03], color: "#c8b060"}

poses:
  # left front and right hind leg forward, the body and tail swinging
  walk_left:
    chest: {y: 12}
    head: {y: -10}
    tail: {y: -6}
    upper_arm_l: {z: 35}
    forearm_l: {z: -30}
    upper_arm_r: {z: 25}
    thigh_l: {z: -25}
    thigh_r: {z: -35}
    shin_r: {z: 30}
  # the tail curled up, its last link hooked
  curl:
    tail: {x: -12}
    tail_7: {x: -15, y: 20}
    head: {x: -20}

mirror_poses:
  walk_right: walk_left
