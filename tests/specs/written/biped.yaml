# yaml-language-server: $schema=../../../schemas/rigc-1.schema.json
# The biped written out by hand, both sides (examples/biped.yaml writes the left side and `symmetry`).
# Each side's entries follow the order `symmetry` generates: left arm, left leg, right arm, right leg.
# Kept as the fixture that the symmetric spec must compile to, byte for byte (tests/test_symmetry.py).
# A 21-joint humanoid in T-pose: Y up, facing +Z, 1.75 m tall, hips at 1 m.
# Local axes worth knowing (derived from the bone directions):
#   spine, neck, head: x bends forward (+), z bends sideways.
#   arms (along +X / -X): x swings the arm forward, z raises the left arm and lowers the right,
#     y twists; forearm x bends the elbow forward.
#   legs (pointing down, a half turn from the hips): negative x lifts the thigh forward,
#     positive x bends the knee back.
rigc: 1
name: biped
up_axis: Y
meters_per_unit: 1.0

skeleton:
  - name: hips
    at: [0, 1.0, 0]
    tail: [0, 0.1, 0]
  - name: spine
    parent: hips
    at: [0, 0.1, 0]
    dof: {x: [-30, 60], y: [-30, 30], z: [-30, 30]}
  - name: chest
    parent: spine
    at: [0, 0.2, 0]
    tail: [0, 0.2, 0]
    dof: {x: [-20, 40], y: [-30, 30], z: [-20, 20]}
  - name: neck
    parent: chest
    at: [0, 0.22, 0]
    dof: {x: [-40, 50], y: [-60, 60], z: [-30, 30]}
  - name: head
    parent: neck
    at: [0, 0.1, 0.01]
    tail: [0, 0.22, 0]
    dof: {x: [-40, 40], y: [-70, 70], z: [-30, 30]}

  - name: clavicle_l
    parent: chest
    at: [0.03, 0.17, 0]
    dof: {y: [-15, 15], z: [-10, 30]}
  - name: upper_arm_l
    parent: clavicle_l
    at: [0.15, 0, 0]
    dof: {x: [-90, 120], y: [-90, 90], z: [-95, 100]}
  - name: forearm_l
    parent: upper_arm_l
    at: [0.28, 0, 0]
    dof: {x: [0, 150], y: [-90, 90]}
  - name: hand_l
    parent: forearm_l
    at: [0.26, 0, 0]
    tail: [0.16, 0, 0]
    dof: {x: [-40, 40], y: [-20, 20], z: [-70, 70]}

  - name: thigh_l
    parent: hips
    at: [0.1, -0.05, 0]
    dof: {x: [-120, 30], y: [-40, 40], z: [-45, 30]}
  - name: shin_l
    parent: thigh_l
    at: [0, -0.42, 0]
    dof: {x: [0, 150]}
  - name: foot_l
    parent: shin_l
    at: [0, -0.42, 0]
    dof: {x: [-45, 45], z: [-20, 20]}
  - name: toe_l
    parent: foot_l
    at: [0, -0.04, 0.14]
    tail: [0, 0, 0.07]
    dof: {x: [-30, 60]}

  - name: clavicle_r
    parent: chest
    at: [-0.03, 0.17, 0]
    dof: {y: [-15, 15], z: [-30, 10]}
  - name: upper_arm_r
    parent: clavicle_r
    at: [-0.15, 0, 0]
    dof: {x: [-90, 120], y: [-90, 90], z: [-100, 95]}
  - name: forearm_r
    parent: upper_arm_r
    at: [-0.28, 0, 0]
    dof: {x: [0, 150], y: [-90, 90]}
  - name: hand_r
    parent: forearm_r
    at: [-0.26, 0, 0]
    tail: [-0.16, 0, 0]
    dof: {x: [-40, 40], y: [-20, 20], z: [-70, 70]}

  - name: thigh_r
    parent: hips
    at: [-0.1, -0.05, 0]
    dof: {x: [-120, 30], y: [-40, 40], z: [-30, 45]}
  - name: shin_r
    parent: thigh_r
    at: [0, -0.42, 0]
    dof: {x: [0, 150]}
  - name: foot_r
    parent: shin_r
    at: [0, -0.42, 0]
    dof: {x: [-45, 45], z: [-20, 20]}
  - name: toe_r
    parent: foot_r
    at: [0, -0.04, 0.14]
    tail: [0, 0, 0.07]
    dof: {x: [-30, 60]}

parts:
  # torso
  - bone: hips
    name: pelvis
    box: {size: [0.34, 0.2, 0.2]}
    at: [0, 0.02, 0]
    color: "#3a4e7a"
  - bone: spine
    name: belly
    capsule: {radius: 0.13}
    scale: [1.1, 1, 0.8]
    color: "#c8643c"
  - bone: chest
    name: ribcage
    box: {size: [0.36, 0.26, 0.22]}
    at: [0, 0.1, 0]
    color: "#c8643c"
  - bone: neck
    capsule: {radius: 0.05}
    color: "#e0b090"
  - bone: head
    name: skull
    sphere: {radius: 0.11}
    at: [0, 0.11, 0]
    scale: [0.9, 1.1, 1]
    color: "#e0b090"
  - bone: head
    name: nose
    sphere: {radius: 0.025}
    at: [0, 0.09, 0.1]
    segments: 16
    color: "#d09878"

  # left arm
  - bone: clavicle_l
    capsule: {radius: 0.06}
    color: "#c8643c"
  - bone: upper_arm_l
    capsule: {radius: 0.055}
    color: "#c8643c"
  - bone: forearm_l
    capsule: {radius: 0.045}
    color: "#e0b090"
  - bone: hand_l
    box: {size: [0.04, 0.15, 0.09]}
    at: [0, 0.07, 0]
    color: "#e0b090"

  # left leg
  - bone: thigh_l
    capsule: {radius: 0.08}
    color: "#3a4e7a"
  - bone: shin_l
    capsule: {radius: 0.06}
    color: "#3a4e7a"
  - bone: foot_l
    box: {size: [0.1, 0.17, 0.08]}
    at: [0, 0.06, 0]
    color: "#402a1c"
  - bone: toe_l
    box: {size: [0.1, 0.08, 0.05]}
    at: [0, 0.02, 0.015]
    color: "#402a1c"

  # right arm
  - bone: clavicle_r
    capsule: {radius: 0.06}
    color: "#c8643c"
  - bone: upper_arm_r
    capsule: {radius: 0.055}
    color: "#c8643c"
  - bone: forearm_r
    capsule: {radius: 0.045}
    color: "#e0b090"
  - bone: hand_r
    box: {size: [0.04, 0.15, 0.09]}
    at: [0, 0.07, 0]
    color: "#e0b090"

  # right leg
  - bone: thigh_r
    capsule: {radius: 0.08}
    color: "#3a4e7a"
  - bone: shin_r
    capsule: {radius: 0.06}
    color: "#3a4e7a"
  - bone: foot_r
    box: {size: [0.1, 0.17, 0.08]}
    at: [0, 0.06, 0]
    color: "#402a1c"
  - bone: toe_r
    box: {size: [0.1, 0.08, 0.05]}
    at: [0, 0.02, 0.015]
    color: "#402a1c"

poses:
  # right hand raised and waving, head turned towards it
  wave:
    upper_arm_r: {z: -15, y: 90}
    forearm_r: {x: 80}
    hand_r: {z: 20}
    upper_arm_l: {z: -80}
    forearm_l: {x: 15}
    head: {y: -20, z: 8}
    spine: {z: 5}
  # mid-stride: left leg forward, right leg back, arms swinging opposite
  walk:
    hips: {translate: [0, -0.03, 0.1], y: 8}
    spine: {y: -6, x: 5}
    thigh_l: {x: -30}
    shin_l: {x: 15}
    foot_l: {x: -10}
    thigh_r: {x: 20}
    shin_r: {x: 35}
    foot_r: {x: 15}
    toe_r: {x: 25}
    upper_arm_l: {z: -75, x: -25}
    forearm_l: {x: 20}
    upper_arm_r: {z: 75, x: 25}
    forearm_r: {x: 30}
  # seated on a 0.55 m chair: the root drops, thighs forward, knees bent, hands on the knees
  sit:
    hips: {translate: [0, -0.42, 0]}
    spine: {x: 10}
    thigh_l: {x: -90}
    shin_l: {x: 90}
    thigh_r: {x: -90}
    shin_r: {x: 90}
    upper_arm_l: {z: -70, x: 45}
    forearm_l: {x: 20}
    upper_arm_r: {z: 70, x: 45}
    forearm_r: {x: 20}
