# yaml-language-server: $schema=../../../schemas/rigc-1.schema.json
# A long-necked wading bird (a heron): Y up, facing +Z, about 1 m tall. A long chain of seven
# thin neck joints carries a small head with a long beak and a hinged lower mandible; stilt legs
# (thigh, shin, tarsus, toes); folded two-segment wings; a tail fan. The small, far-out parts
# (beak, toes, mandible) are the hard cases for golden images.
rigc: 1
name: heron
up_axis: Y

skeleton:
  - name: body
    at: [0, 0.62, -0.05]
    tail: [0, 0.03, 0.22]
    dof: {x: [-45, 45], y: [-180, 180], z: [-30, 30]}
  - name: neck1
    parent: body
    at: [0, 0.05, 0.2]
    tail: [0, 0.07, 0.04]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck2
    parent: neck1
    at: [0, 0.07, 0.04]
    tail: [0, 0.075, 0.0]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck3
    parent: neck2
    at: [0, 0.075, 0.0]
    tail: [0, 0.07, -0.035]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck4
    parent: neck3
    at: [0, 0.07, -0.035]
    tail: [0, 0.07, -0.01]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck5
    parent: neck4
    at: [0, 0.07, -0.01]
    tail: [0, 0.07, 0.03]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck6
    parent: neck5
    at: [0, 0.07, 0.03]
    tail: [0, 0.06, 0.05]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: neck7
    parent: neck6
    at: [0, 0.06, 0.05]
    tail: [0, 0.03, 0.06]
    dof: {x: [-40, 40], y: [-25, 25], z: [-30, 30]}
  - name: head
    parent: neck7
    at: [0, 0.03, 0.06]
    tail: [0, 0.0, 0.07]
    dof: {x: [-45, 45], y: [-60, 60], z: [-30, 30]}
  - name: mandible
    parent: head
    at: [0, -0.012, 0.04]
    tail: [0, -0.004, 0.14]
    dof: {x: [-35, 2]}

  - name: wing_l
    parent: body
    at: [0.09, 0.05, 0.14]
    tail: [0.02, 0.0, -0.2]
    dof: {x: [-30, 60], y: [-30, 30], z: [-20, 80]}
  - name: wingtip_l
    parent: wing_l
    at: [0.02, 0.0, -0.2]
    tail: [0.0, -0.01, -0.16]
    dof: {x: [-30, 30], z: [-10, 90]}
  - name: wing_r
    parent: body
    at: [-0.09, 0.05, 0.14]
    tail: [-0.02, 0.0, -0.2]
    dof: {x: [-30, 60], y: [-30, 30], z: [-80, 20]}
  - name: wingtip_r
    parent: wing_r
    at: [-0.02, 0.0, -0.2]
    tail: [0.0, -0.01, -0.16]
    dof: {x: [-30, 30], z: [-90, 10]}
  - name: tail
    parent: body
    at: [0, 0.02, -0.09]
    tail: [0, -0.03, -0.14]
    dof: {x: [-30, 30], z: [-20, 20]}

  - name: thigh_l
    parent: body
    at: [0.05, -0.05, 0.06]
    tail: [0, -0.14, 0.02]
    dof: {x: [-60, 40], z: [-20, 20]}
  - name: shin_l
    parent: thigh_l
    at: [0, -0.14, 0.02]
    tail: [0, -0.22, -0.03]
    dof: {x: [-10, 120]}
  - name: tarsus_l
    parent: shin_l
    at: [0, -0.22, -0.03]
    tail: [0, -0.2, 0.02]
    dof: {x: [-120, 10]}
  - name: toes_l
    parent: tarsus_l
    at: [0, -0.2, 0.02]
    tail: [0, -0.005, 0.08]
    dof: {x: [-40, 40]}
  - name: thigh_r
    parent: body
    at: [-0.05, -0.05, 0.06]
    tail: [0, -0.14, 0.02]
    dof: {x: [-60, 40], z: [-20, 20]}
  - name: shin_r
    parent: thigh_r
    at: [0, -0.14, 0.02]
    tail: [0, -0.22, -0.03]
    dof: {x: [-10, 120]}
  - name: tarsus_r
    parent: shin_r
    at: [0, -0.22, -0.03]
    tail: [0, -0.2, 0.02]
    dof: {x: [-120, 10]}
  - name: toes_r
    parent: tarsus_r
    at: [0, -0.2, 0.02]
    tail: [0, -0.005, 0.08]
    dof: {x: [-40, 40]}

parts:
  - bone: body
    name: torso
    sphere: {radius: 0.11}
    at: [0, 0.08, 0]
    scale: [0.9, 1.8, 1.0]
    color: "#8c96a4"
  - {bone: neck1, capsule: {radius: 0.026}, color: "#b4bcc8", segments: 16}
  - {bone: neck2, capsule: {radius: 0.022}, color: "#b4bcc8", segments: 16}
  - {bone: neck3, capsule: {radius: 0.019}, color: "#b4bcc8", segments: 16}
  - {bone: neck4, capsule: {radius: 0.017}, color: "#b4bcc8", segments: 16}
  - {bone: neck5, capsule: {radius: 0.016}, color: "#b4bcc8", segments: 16}
  - {bone: neck6, capsule: {radius: 0.016}, color: "#b4bcc8", segments: 16}
  - {bone: neck7, capsule: {radius: 0.017}, color: "#b4bcc8", segments: 16}
  - bone: head
    name: skull
    sphere: {radius: 0.03}
    at: [0, 0.03, 0]
    scale: [0.8, 1.3, 0.9]
    color: "#e8ecf0"
  - bone: head
    name: crest
    box: {size: [0.006, 0.07, 0.012]}
    at: [0, -0.02, 0.025]
    rotate: [-20, 0, 0]
    color: "#202428"
  - bone: head
    name: upper_beak
    box: {size: [0.014, 0.15, 0.012]}
    at: [0, 0.12, 0.004]
    color: "#d8b030"
  - bone: mandible
    name: lower_beak
    box: {size: [0.012, 0.13, 0.008]}
    at: [0, 0.075, 0]
    color: "#c09820"
  - bone: wing_l
    name: wing_l_inner
    box: {size: [0.14, 0.24, 0.02]}
    at: [0, 0.1, 0.01]
    color: "#6c7684"
  - bone: wingtip_l
    name: wing_l_primaries
    box: {size: [0.1, 0.2, 0.012]}
    at: [0, 0.09, 0]
    color: "#3c4450"
  - bone: wing_r
    name: wing_r_inner
    box: {size: [0.14, 0.24, 0.02]}
    at: [0, 0.1, 0.01]
    color: "#6c7684"
  - bone: wingtip_r
    name: wing_r_primaries
    box: {size: [0.1, 0.2, 0.012]}
    at: [0, 0.09, 0]
    color: "#3c4450"
  - bone: tail
    name: tail_fan
    box: {size: [0.1, 0.15, 0.012]}
    at: [0, 0.07, 0]
    color: "#5c6674"
  - {bone: thigh_l, capsule: {radius: 0.018}, color: "#8c96a4", segments: 12}
  - {bone: shin_l, capsule: {radius: 0.008}, color: "#c8a060", segments: 10}
  - {bone: tarsus_l, capsule: {radius: 0.007}, color: "#c8a060", segments: 10}
  - bone: toes_l
    name: toe_l_mid
    capsule: {radius: 0.004, length: 0.08}
    at: [0, 0.04, 0]
    segments: 8
    color: "#a07838"
  - bone: toes_l
    name: toe_l_out
    capsule: {radius: 0.004, length: 0.07}
    at: [0.015, 0.03, 0]
    rotate: [0, 0, -35]
    segments: 8
    color: "#a07838"
  - bone: toes_l
    name: toe_l_in
    capsule: {radius: 0.004, length: 0.07}
    at: [-0.015, 0.03, 0]
    rotate: [0, 0, 35]
    segments: 8
    color: "#a07838"
  - {bone: thigh_r, capsule: {radius: 0.018}, color: "#8c96a4", segments: 12}
  - {bone: shin_r, capsule: {radius: 0.008}, color: "#c8a060", segments: 10}
  - {bone: tarsus_r, capsule: {radius: 0.007}, color: "#c8a060", segments: 10}
  - bone: toes_r
    name: toe_r_mid
    capsule: {radius: 0.004, length: 0.08}
    at: [0, 0.04, 0]
    segments: 8
    color: "#a07838"
  - bone: toes_r
    name: toe_r_out
    capsule: {radius: 0.004, length: 0.07}
    at: [-0.015, 0.03, 0]
    rotate: [0, 0, 35]
    segments: 8
    color: "#a07838"
  - bone: toes_r
    name: toe_r_in
    capsule: {radius: 0.004, length: 0.07}
    at: [0.015, 0.03, 0]
    rotate: [0, 0, -35]
    segments: 8
    color: "#a07838"

poses:
  # neck folded back into an S, the resting posture
  hunched:
    neck1: {x: -30}
    neck2: {x: -35}
    neck3: {x: 30}
    neck4: {x: 35}
    neck5: {x: 20}
    head: {x: 10}
  # striking down at a fish: neck straight forward and down, beak open, one leg lifted
  strike:
    body: {x: 20}
    neck1: {x: 35}
    neck2: {x: 30}
    neck3: {x: 25}
    neck5: {x: -10}
    head: {x: 20, y: 10}
    mandible: {x: -25}
    thigh_r: {x: -40}
    shin_r: {x: 90}
    tarsus_r: {x: -100}
    toes_r: {x: 30}
  # wings spread, looking sideways
  display:
    wing_l: {z: 70, x: 20}
    wingtip_l: {z: 40}
    wing_r: {z: -70, x: 20}
    wingtip_r: {z: -40}
    tail: {x: 20}
    neck6: {y: 20, z: 15}
    head: {y: 40}
