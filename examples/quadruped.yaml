# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# A dog: Y up, facing +Z, shoulder height about 0.6 m. The spine runs from the pelvis forward to
# the chest; the neck and head rise from the chest; a three-joint tail hangs off the pelvis;
# each leg has three segments (upper, lower, paw).
# Spine, neck, tail and legs are all roughly level or vertical, so local x is the model's X
# everywhere: x pitches a bone (nods the head, swings a leg), z turns it sideways.
rigc: 1
name: dog
up_axis: Y

skeleton:
  - name: pelvis
    at: [0, 0.6, -0.3]
    tail: [0, 0.02, 0.2]
  - name: spine1
    parent: pelvis
    at: [0, 0.02, 0.2]
    dof: {x: [-20, 20], y: [-20, 20], z: [-20, 20]}
  - name: spine2
    parent: spine1
    at: [0, 0.0, 0.2]
    dof: {x: [-20, 20], y: [-20, 20], z: [-20, 20]}
  - name: chest
    parent: spine2
    at: [0, 0.0, 0.2]
    tail: [0, 0.0, 0.12]
    dof: {x: [-20, 20], y: [-20, 20], z: [-20, 20]}
  - name: neck
    parent: chest
    at: [0, 0.05, 0.1]
    dof: {x: [-50, 40], y: [-60, 60], z: [-30, 30]}
  - name: head
    parent: neck
    at: [0, 0.18, 0.1]
    tail: [0, -0.02, 0.2]
    dof: {x: [-45, 45], y: [-50, 50], z: [-30, 30]}

  - name: tail1
    parent: pelvis
    at: [0, 0.05, -0.05]
    dof: {x: [-60, 60], y: [-30, 30], z: [-60, 60]}
  - name: tail2
    parent: tail1
    at: [0, 0.06, -0.12]
    dof: {x: [-60, 60], y: [-30, 30], z: [-60, 60]}
  - name: tail3
    parent: tail2
    at: [0, 0.06, -0.12]
    tail: [0, 0.05, -0.12]
    dof: {x: [-60, 60], y: [-30, 30], z: [-60, 60]}

  # front legs hang from the chest, hind legs from the pelvis
  - name: front_upper_l
    parent: chest
    at: [0.12, -0.08, 0.04]
    dof: {x: [-70, 70], z: [-20, 20]}
  - name: front_lower_l
    parent: front_upper_l
    at: [0, -0.22, -0.03]
    dof: {x: [-10, 120]}
  - name: front_paw_l
    parent: front_lower_l
    at: [0, -0.2, 0.02]
    tail: [0, -0.04, 0.08]
    dof: {x: [-60, 60]}
  - name: front_upper_r
    parent: chest
    at: [-0.12, -0.08, 0.04]
    dof: {x: [-70, 70], z: [-20, 20]}
  - name: front_lower_r
    parent: front_upper_r
    at: [0, -0.22, -0.03]
    dof: {x: [-10, 120]}
  - name: front_paw_r
    parent: front_lower_r
    at: [0, -0.2, 0.02]
    tail: [0, -0.04, 0.08]
    dof: {x: [-60, 60]}

  - name: hind_upper_l
    parent: pelvis
    at: [0.12, -0.06, 0.02]
    dof: {x: [-70, 70], z: [-20, 20]}
  - name: hind_lower_l
    parent: hind_upper_l
    at: [0, -0.22, 0.06]
    dof: {x: [-20, 130]}
  - name: hind_paw_l
    parent: hind_lower_l
    at: [0, -0.2, -0.06]
    tail: [0, -0.06, 0.08]
    dof: {x: [-60, 60]}
  - name: hind_upper_r
    parent: pelvis
    at: [-0.12, -0.06, 0.02]
    dof: {x: [-70, 70], z: [-20, 20]}
  - name: hind_lower_r
    parent: hind_upper_r
    at: [0, -0.22, 0.06]
    dof: {x: [-20, 130]}
  - name: hind_paw_r
    parent: hind_lower_r
    at: [0, -0.2, -0.06]
    tail: [0, -0.06, 0.08]
    dof: {x: [-60, 60]}

parts:
  # body
  - bone: pelvis
    name: hip_mass
    sphere: {radius: 0.15}
    at: [0, 0.1, 0]
    scale: [1.0, 1.1, 0.95]
    color: "#a0703c"
  - bone: spine1
    name: loin
    capsule: {radius: 0.13}
    color: "#a0703c"
  - bone: spine2
    name: belly
    capsule: {radius: 0.14}
    color: "#a0703c"
  - bone: chest
    name: ribcage
    sphere: {radius: 0.17}
    at: [0, 0.04, -0.01]
    scale: [1.0, 1.1, 1.15]
    color: "#a0703c"
  - bone: neck
    capsule: {radius: 0.08}
    color: "#a0703c"
  - bone: head
    name: skull
    sphere: {radius: 0.1}
    at: [0, 0.02, 0]
    color: "#8a5c30"
  - bone: head
    name: muzzle
    box: {size: [0.09, 0.16, 0.08]}
    at: [0, 0.12, 0.01]
    color: "#8a5c30"
  - bone: head
    name: ear_l
    box: {size: [0.05, 0.03, 0.09]}
    at: [0.07, -0.02, -0.09]
    rotate: [0, 0, 25]
    color: "#5a3a1e"
  - bone: head
    name: ear_r
    box: {size: [0.05, 0.03, 0.09]}
    at: [-0.07, -0.02, -0.09]
    rotate: [0, 0, -25]
    color: "#5a3a1e"

  # tail
  - bone: tail1
    capsule: {radius: 0.04}
    color: "#a0703c"
  - bone: tail2
    capsule: {radius: 0.033}
    color: "#a0703c"
  - bone: tail3
    capsule: {radius: 0.026}
    color: "#c89a60"

  # legs: a capsule per segment, a flattened sphere for each paw
  - bone: front_upper_l
    capsule: {radius: 0.055}
    color: "#a0703c"
  - bone: front_lower_l
    capsule: {radius: 0.04}
    color: "#a0703c"
  - bone: front_paw_l
    capsule: {radius: 0.035}
    color: "#c89a60"
  - bone: front_upper_r
    capsule: {radius: 0.055}
    color: "#a0703c"
  - bone: front_lower_r
    capsule: {radius: 0.04}
    color: "#a0703c"
  - bone: front_paw_r
    capsule: {radius: 0.035}
    color: "#c89a60"
  - bone: hind_upper_l
    capsule: {radius: 0.065}
    color: "#a0703c"
  - bone: hind_lower_l
    capsule: {radius: 0.042}
    color: "#a0703c"
  - bone: hind_paw_l
    capsule: {radius: 0.035}
    color: "#c89a60"
  - bone: hind_upper_r
    capsule: {radius: 0.065}
    color: "#a0703c"
  - bone: hind_lower_r
    capsule: {radius: 0.042}
    color: "#a0703c"
  - bone: hind_paw_r
    capsule: {radius: 0.035}
    color: "#c89a60"

poses:
  # a trot: diagonal legs move together, the tail up and wagging
  trot:
    front_upper_l: {x: -30}
    front_lower_l: {x: 40}
    hind_upper_r: {x: -25}
    hind_lower_r: {x: 35}
    front_upper_r: {x: 20}
    hind_upper_l: {x: 25}
    neck: {x: 10}
    tail1: {x: 30, z: 20}
    tail2: {z: 20}
    tail3: {z: 20}
  # sitting on its haunches: the body tilts up, hind legs fold, head looks ahead
  sit:
    pelvis: {translate: [0, -0.33, 0], x: -30}
    hind_upper_l: {x: -50}
    hind_lower_l: {x: 125}
    hind_paw_l: {x: -20}
    hind_upper_r: {x: -50}
    hind_lower_r: {x: 125}
    hind_paw_r: {x: -20}
    front_upper_l: {x: 30}
    front_upper_r: {x: 30}
    neck: {x: 25}
    head: {x: 10}
    tail1: {x: -30}
  # head down sniffing the ground, looking left
  sniff:
    spine2: {x: 10}
    chest: {x: 10}
    neck: {x: 40}
    head: {x: 30, y: 20}
    front_lower_l: {x: 20}
    front_lower_r: {x: 20}
