# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# The paper's snake: a chain of ten capsule segments lying along +Z, a sphere head at the front.
# Each segment's local Z is the model's -Y, so a turn about local z swings the body sideways on
# the ground; local x lifts it.
rigc: 1
name: snake
up_axis: Y
meters_per_unit: 1.0

skeleton:
  - name: seg00
    at: [0, 0.08, -1.0]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg01
    parent: seg00
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg02
    parent: seg01
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg03
    parent: seg02
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg04
    parent: seg03
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg05
    parent: seg04
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg06
    parent: seg05
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg07
    parent: seg06
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg08
    parent: seg07
    at: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: seg09
    parent: seg08
    at: [0, 0, 0.2]
    tail: [0, 0, 0.2]
    dof: {x: [-20, 30], y: [-15, 15], z: [-45, 45]}
  - name: head
    parent: seg09
    at: [0, 0, 0.2]
    tail: [0, 0, 0.15]
    dof: {x: [-30, 30], z: [-40, 40]}

parts:
  - bone: seg00
    capsule: {radius: 0.055}
    color: "#6a8f3a"
  - bone: seg01
    capsule: {radius: 0.070}
    color: "#8fb04a"
  - bone: seg02
    capsule: {radius: 0.070}
    color: "#6a8f3a"
  - bone: seg03
    capsule: {radius: 0.070}
    color: "#8fb04a"
  - bone: seg04
    capsule: {radius: 0.070}
    color: "#6a8f3a"
  - bone: seg05
    capsule: {radius: 0.070}
    color: "#8fb04a"
  - bone: seg06
    capsule: {radius: 0.070}
    color: "#6a8f3a"
  - bone: seg07
    capsule: {radius: 0.067}
    color: "#8fb04a"
  - bone: seg08
    capsule: {radius: 0.064}
    color: "#6a8f3a"
  - bone: seg09
    capsule: {radius: 0.061}
    color: "#8fb04a"
  - bone: head
    name: skull
    sphere: {radius: 0.09}
    at: [0, 0.05, 0]
    scale: [1.1, 1.4, 0.8]
    color: "#56762e"
  - bone: head
    name: snout
    capsule: {radius: 0.05, length: 0.08}
    at: [0, 0.1, -0.01]
    color: "#56762e"
  - bone: head
    name: eye_l
    sphere: {radius: 0.02}
    at: [0.07, 0.06, -0.04]
    color: "#e8d040"
    segments: 16
  - bone: head
    name: eye_r
    sphere: {radius: 0.02}
    at: [-0.07, 0.06, -0.04]
    color: "#e8d040"
    segments: 16

poses:
  # every segment turns the same way: the body curls into a loose spiral
  coil:
    seg01: {z: 30, x: -4}
    seg02: {z: 30, x: -4}
    seg03: {z: 30, x: -4}
    seg04: {z: 30, x: -4}
    seg05: {z: 30, x: -4}
    seg06: {z: 30, x: -4}
    seg07: {z: 30, x: -4}
    seg08: {z: 30, x: -4}
    seg09: {z: 30, x: -4}
    head: {z: 30, x: -10}
  # alternate the turn for a travelling S
  s_curve:
    seg01: {z: 30}
    seg02: {z: 30}
    seg03: {z: -30}
    seg04: {z: -30}
    seg05: {z: -30}
    seg06: {z: 30}
    seg07: {z: 30}
    seg08: {z: 30}
    seg09: {z: -20}
    head: {z: 20}
  # the front third rears up and looks ahead, like a cobra
  strike:
    seg06: {x: -20}
    seg07: {x: -20}
    seg08: {x: -20}
    seg09: {x: 20}
    head: {x: 30}
