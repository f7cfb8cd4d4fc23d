# yaml-language-server: $schema=../../../schemas/rigc-1.schema.json
# A mobile crane: Z up, metres, facing +Y, about 9 m long with the boom down. A locked chassis
# with four swing-out outriggers, a slewing turret (cab and counterweight), a long luffing boom,
# a fly jib, a THIN hoist cable (radius 2 cm: about one pixel at 256 px) hanging from the jib
# (x makes up for the boom angle, z swings it) and a hook block that turns about the cable.
# Boom and jib meet their parents only through hinge cylinders, so the rigid binding's seam
# vertices stay on small facets (a long box overlapping its parent would stretch into a wedge).
# Local axes here (Z up): chassis and turret +y = model +Z; boom, jib: x = model X (luffing);
# outriggers point along model X, their local x = model -Z (swing in the ground plane).
rigc: 1
name: crane
up_axis: Z
meters_per_unit: 1.0

skeleton:
  - name: chassis
    at: [0, 0, 0.5]
    tail: [0, 0, 0.5]
    dof: {}
  - name: outrigger_fl
    parent: chassis
    at: [0.5, 1.5, 0.15]
    tail: [0.9, 0, 0]
    dof: {x: [-90, 0]}
  - name: outrigger_fr
    parent: chassis
    at: [-0.5, 1.5, 0.15]
    tail: [-0.9, 0, 0]
    dof: {x: [-90, 0]}
  - name: outrigger_rl
    parent: chassis
    at: [0.5, -1.5, 0.15]
    tail: [0.9, 0, 0]
    dof: {x: [0, 90]}
  - name: outrigger_rr
    parent: chassis
    at: [-0.5, -1.5, 0.15]
    tail: [-0.9, 0, 0]
    dof: {x: [0, 90]}
  - name: turret
    parent: chassis
    at: [0, -0.6, 0.5]
    tail: [0, 0, 0.6]
    dof: {y: [-180, 180]}
  - name: boom
    parent: turret
    at: [0, 0.3, 0.95]
    tail: [0, 5.0, 0.5]
    dof: {x: [-5, 80]}
  - name: jib
    parent: boom
    at: [0, 5.0, 0.5]
    tail: [0, 2.0, 0]
    dof: {x: [-45, 45]}
  - name: cable
    parent: jib
    at: [0, 2.0, 0]
    tail: [0, 0, -2.5]
    dof: {x: [-90, 90], z: [-30, 30]}
  - name: hook
    parent: cable
    at: [0, 0, -2.5]
    tail: [0, 0, -0.4]
    dof: {y: [-180, 180]}

parts:
  - bone: chassis
    name: carrier
    box: {size: [1.2, 0.5, 4.2]}
    at: [0, 0.25, 0]
    color: "#d8b020"
  - bone: chassis
    name: truck_cab
    box: {size: [1.1, 0.9, 0.9]}
    at: [0, 0.9, -1.6]
    color: "#3a5a8a"
  - bone: outrigger_fl
    box: {size: [0.18, 0.9, 0.18]}
    color: "#505050"
  - bone: outrigger_fr
    box: {size: [0.18, 0.9, 0.18]}
    color: "#505050"
  - bone: outrigger_rl
    box: {size: [0.18, 0.9, 0.18]}
    color: "#505050"
  - bone: outrigger_rr
    box: {size: [0.18, 0.9, 0.18]}
    color: "#505050"
  - bone: turret
    name: slewing_ring
    cylinder: {radius: 0.7, length: 0.2}
    at: [0, 0.1, 0]
    segments: 40
    color: "#404040"
  - bone: turret
    name: superstructure
    box: {size: [1.3, 0.55, 1.8]}
    at: [0, 0.45, 0.2]
    color: "#d8b020"
  - bone: turret
    name: operator_cab
    box: {size: [0.55, 0.7, 0.7]}
    at: [0.45, 0.9, -0.6]
    color: "#8ab0d0"
  - bone: turret
    name: counterweight
    box: {size: [1.2, 0.6, 0.5]}
    at: [0, 0.55, 1.1]
    color: "#303030"
  - bone: boom
    name: boom_hinge
    cylinder: {radius: 0.24, length: 0.5}
    rotate: [0, 0, 90]
    at: [0, 0, 0]
    segments: 24
    color: "#404040"
  - bone: boom
    name: boom_box
    box: {size: [0.35, 4.95, 0.3]}
    at: [0, 2.575, 0]
    color: "#e0c030"
  - bone: jib
    name: jib_hinge
    cylinder: {radius: 0.2, length: 0.3}
    rotate: [0, 0, 90]
    at: [0, 0, 0]
    segments: 24
    color: "#404040"
  - bone: jib
    name: jib_lattice
    box: {size: [0.18, 1.75, 0.22]}
    at: [0, 1.175, 0]
    color: "#e0c030"
  - bone: jib
    name: sheave
    cylinder: {radius: 0.14, length: 0.1}
    at: [0, 2.0, 0]
    rotate: [0, 0, 90]
    segments: 24
    color: "#404040"
  - bone: cable
    name: rope
    cylinder: {radius: 0.02}
    segments: 6
    color: "#202020"
  - bone: hook
    name: block
    box: {size: [0.3, 0.35, 0.12]}
    at: [0, 0.15, 0]
    color: "#c03020"
  - bone: hook
    name: hook_shank
    box: {size: [0.05, 0.2, 0.05]}
    at: [0, 0.4, 0]
    color: "#606060"
  - bone: hook
    name: hook_bill
    box: {size: [0.18, 0.05, 0.05]}
    at: [0.07, 0.5, 0]
    color: "#606060"

poses:
  # working: outriggers out, boom raised and slewed to the side, load swinging
  lift:
    outrigger_fl: {x: -80}
    outrigger_fr: {x: -80}
    outrigger_rl: {x: 80}
    outrigger_rr: {x: 80}
    turret: {y: 60}
    boom: {x: 55}
    jib: {x: -20}
    cable: {x: -55, z: 10}
    hook: {y: 45}
  # transport: boom lowered onto the carrier, jib folded, everything stowed
  travel:
    boom: {x: -3}
    jib: {x: 40}
    cable: {x: 25}
  # reaching far forward, low
  reach:
    outrigger_fl: {x: -45}
    outrigger_fr: {x: -45}
    boom: {x: 25}
    jib: {x: -30}
    cable: {x: -25}
    hook: {y: -90}
