# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# A desk lamp authored Z up in centimetres (meters_per_unit: 0.01): a weighted disc base, two
# arm segments and a shade, about 40 cm tall. The arm leans towards +Y; every hinge turns about
# its local x (the model's X axis here; + turns a bone from +Y towards +Z, so it leans the upright
# rod back and tips the shade up), and the base swivels about its own axis (local y = model Z).
rigc: 1
name: desk_lamp
up_axis: Z
meters_per_unit: 0.01

skeleton:
  - name: base
    at: [0, 0, 0]
    tail: [0, 0, 3]
    dof: {y: [-180, 180]}
  - name: lower_arm
    parent: base
    at: [0, 0, 3]
    dof: {x: [-60, 60]}
  - name: upper_arm
    parent: lower_arm
    at: [0, 6, 26]
    dof: {x: [-100, 100]}
  - name: shade
    parent: upper_arm
    at: [0, 20, -4]
    tail: [0, 4, -8]
    dof: {x: [-90, 90], y: [-90, 90]}

parts:
  - bone: base
    name: foot
    cylinder: {radius: 9, length: 3}
    segments: 64
    color: "#2a2a30"
  - bone: lower_arm
    name: base_knuckle
    sphere: {radius: 2.2}
    color: "#b0b4bc"
  - bone: lower_arm
    name: lower_rod
    capsule: {radius: 1.2}
    color: "#d04030"
  - bone: upper_arm
    name: elbow_knuckle
    sphere: {radius: 2}
    color: "#b0b4bc"
  - bone: upper_arm
    name: upper_rod
    capsule: {radius: 1}
    color: "#d04030"
  - bone: shade
    name: shade_knuckle
    sphere: {radius: 2}
    color: "#b0b4bc"
  - bone: shade
    name: hood
    cylinder: {radius: 6, length: 6}
    at: [0, 4.5, 0]
    segments: 48
    color: "#d04030"
  - bone: shade
    name: bulb
    sphere: {radius: 3}
    at: [0, 8, 0]
    color: [1.0, 0.95, 0.7]

poses:
  # leaning far out over the desk
  reach:
    lower_arm: {x: -35}
    upper_arm: {x: 40}
    shade: {x: -20}
  # pulled back, shade tipped up towards the wall
  look_up:
    lower_arm: {x: 20}
    upper_arm: {x: 40}
    shade: {x: 60}
  # the whole lamp turned a quarter round, shade turned aside
  swivel:
    base: {y: 90}
    shade: {y: 45}
