# yaml-language-server: $schema=../../../schemas/rigc-1.schema.json
# A spider: Y up, facing +Z, about 0.5 m across the legs. A cephalothorax (root) with an abdomen
# behind it and eight THIN legs (capsules of radius 4.5 / 3.5 / 2.5 mm: 1-5 px wide in a 256 px
# image), each femur (up and out), tibia (down and out), tarsus (down to the ground).
# Femur: x and z free; tibia, tarsus: x only (hinges). Legs: l1..l4 left (+X) front to back.
rigc: 1
name: spider
up_axis: Y

skeleton:
  - name: thorax
    at: [0, 0.12, 0]
    tail: [0, 0, 0.06]
    dof: {x: [-30, 30], y: [-180, 180], z: [-30, 30]}
  - name: abdomen
    parent: thorax
    at: [0, 0.01, -0.02]
    tail: [0, 0.03, -0.12]
    dof: {x: [-30, 30], z: [-25, 25]}
  - name: femur_l1
    parent: thorax
    at: [0.028, 0, 0.045]
    tail: [0.0593, 0.0767, 0.0707]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_l1
    parent: femur_l1
    at: [0.0593, 0.0767, 0.0707]
    tail: [0.048, -0.1301, 0.0573]
    dof: {x: [-70, 70]}
  - name: tarsus_l1
    parent: tibia_l1
    at: [0.048, -0.1301, 0.0573]
    tail: [0.0145, -0.0715, 0.0173]
    dof: {x: [-60, 60]}
  - name: femur_l2
    parent: thorax
    at: [0.028, 0, 0.02]
    tail: [0.0878, 0.0767, 0.0285]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_l2
    parent: femur_l2
    at: [0.0878, 0.0767, 0.0285]
    tail: [0.0711, -0.1301, 0.0231]
    dof: {x: [-70, 70]}
  - name: tarsus_l2
    parent: tibia_l2
    at: [0.0711, -0.1301, 0.0231]
    tail: [0.0215, -0.0715, 0.007]
    dof: {x: [-60, 60]}
  - name: femur_l3
    parent: thorax
    at: [0.028, 0, -0.005]
    tail: [0.0891, 0.0767, -0.0239]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_l3
    parent: femur_l3
    at: [0.0891, 0.0767, -0.0239]
    tail: [0.0722, -0.1301, -0.0193]
    dof: {x: [-70, 70]}
  - name: tarsus_l3
    parent: tibia_l3
    at: [0.0722, -0.1301, -0.0193]
    tail: [0.0218, -0.0715, -0.0058]
    dof: {x: [-60, 60]}
  - name: femur_l4
    parent: thorax
    at: [0.028, 0, -0.03]
    tail: [0.0618, 0.0767, -0.0686]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_l4
    parent: femur_l4
    at: [0.0618, 0.0767, -0.0686]
    tail: [0.05, -0.1301, -0.0555]
    dof: {x: [-70, 70]}
  - name: tarsus_l4
    parent: tibia_l4
    at: [0.05, -0.1301, -0.0555]
    tail: [0.0151, -0.0715, -0.0168]
    dof: {x: [-60, 60]}
  - name: femur_r1
    parent: thorax
    at: [-0.028, 0, 0.045]
    tail: [-0.0593, 0.0767, 0.0707]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_r1
    parent: femur_r1
    at: [-0.0593, 0.0767, 0.0707]
    tail: [-0.048, -0.1301, 0.0573]
    dof: {x: [-70, 70]}
  - name: tarsus_r1
    parent: tibia_r1
    at: [-0.048, -0.1301, 0.0573]
    tail: [-0.0145, -0.0715, 0.0173]
    dof: {x: [-60, 60]}
  - name: femur_r2
    parent: thorax
    at: [-0.028, 0, 0.02]
    tail: [-0.0878, 0.0767, 0.0285]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_r2
    parent: femur_r2
    at: [-0.0878, 0.0767, 0.0285]
    tail: [-0.0711, -0.1301, 0.0231]
    dof: {x: [-70, 70]}
  - name: tarsus_r2
    parent: tibia_r2
    at: [-0.0711, -0.1301, 0.0231]
    tail: [-0.0215, -0.0715, 0.007]
    dof: {x: [-60, 60]}
  - name: femur_r3
    parent: thorax
    at: [-0.028, 0, -0.005]
    tail: [-0.0891, 0.0767, -0.0239]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_r3
    parent: femur_r3
    at: [-0.0891, 0.0767, -0.0239]
    tail: [-0.0722, -0.1301, -0.0193]
    dof: {x: [-70, 70]}
  - name: tarsus_r3
    parent: tibia_r3
    at: [-0.0722, -0.1301, -0.0193]
    tail: [-0.0218, -0.0715, -0.0058]
    dof: {x: [-60, 60]}
  - name: femur_r4
    parent: thorax
    at: [-0.028, 0, -0.03]
    tail: [-0.0618, 0.0767, -0.0686]
    dof: {x: [-45, 45], z: [-45, 45]}
  - name: tibia_r4
    parent: femur_r4
    at: [-0.0618, 0.0767, -0.0686]
    tail: [-0.05, -0.1301, -0.0555]
    dof: {x: [-70, 70]}
  - name: tarsus_r4
    parent: tibia_r4
    at: [-0.05, -0.1301, -0.0555]
    tail: [-0.0151, -0.0715, -0.0168]
    dof: {x: [-60, 60]}

parts:
  - bone: thorax
    name: cephalothorax
    sphere: {radius: 0.045}
    at: [0, 0.02, 0]
    scale: [1.0, 1.25, 0.75]
    color: "#3a2a20"
  - bone: thorax
    name: eye_l
    sphere: {radius: 0.007}
    at: [0.012, 0.07, 0.02]
    segments: 8
    color: "#e02020"
  - bone: thorax
    name: eye_r
    sphere: {radius: 0.007}
    at: [-0.012, 0.07, 0.02]
    segments: 8
    color: "#e02020"
  - bone: thorax
    name: fang_l
    box: {size: [0.008, 0.025, 0.008]}
    at: [0.01, 0.065, -0.015]
    rotate: [30, 0, 0]
    color: "#181010"
  - bone: thorax
    name: fang_r
    box: {size: [0.008, 0.025, 0.008]}
    at: [-0.01, 0.065, -0.015]
    rotate: [30, 0, 0]
    color: "#181010"
  - bone: abdomen
    name: opisthosoma
    sphere: {radius: 0.07}
    at: [0, 0.07, 0]
    scale: [0.9, 1.2, 0.8]
    color: "#5a3a22"
  - bone: abdomen
    name: mark
    box: {size: [0.03, 0.05, 0.01]}
    at: [0, 0.08, 0.055]
    color: "#d0a040"
  - bone: femur_l1
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_l1
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_l1
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_l2
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_l2
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_l2
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_l3
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_l3
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_l3
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_l4
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_l4
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_l4
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_r1
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_r1
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_r1
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_r2
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_r2
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_r2
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_r3
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_r3
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_r3
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"
  - bone: femur_r4
    capsule: {radius: 0.0045}
    segments: 8
    color: "#4a3426"
  - bone: tibia_r4
    capsule: {radius: 0.0035}
    segments: 8
    color: "#6a4a30"
  - bone: tarsus_r4
    capsule: {radius: 0.0025}
    segments: 8
    color: "#2a1e16"

poses:
  # an alternating-tetrapod step: l1 r2 l3 r4 swing forward, the others back
  walk:
    thorax: {translate: [0, 0, 0.02]}
    femur_l1: {x: 20}
    femur_r2: {x: 20}
    femur_l3: {x: 20}
    femur_r4: {x: 20}
    femur_r1: {x: -15}
    femur_l2: {x: -15}
    femur_r3: {x: -15}
    femur_l4: {x: -15}
    tibia_l1: {x: -20}
    tibia_r2: {x: -20}
  # threat display: the front pair raised, abdomen tipped up
  threat:
    thorax: {x: -15}
    femur_l1: {z: 35, x: 30}
    femur_r1: {z: -35, x: 30}
    tibia_l1: {x: 40}
    tibia_r1: {x: 40}
    abdomen: {x: -20}
  # turning on the spot, crouched
  turn:
    thorax: {translate: [0, -0.03, 0], y: 35, z: 8}
    femur_l2: {z: -20}
    femur_r2: {z: 20}
    tibia_l3: {x: 30}
    tibia_r3: {x: -30}
    tarsus_l4: {x: 25}
    abdomen: {z: 15}
