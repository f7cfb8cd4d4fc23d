# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# A six-axis-style industrial arm built from hinges: every joint turns about ONE axis, the
# others are locked by leaving them out of `dof`. Y up; the forearm points along +Z at rest.
#   turntable: y (yaw)          shoulder, elbow, wrist: x (pitch; + tips forward / down)
#   gripper: y (roll)           fingers: z (open / close)
# The base has an empty dof: it cannot turn at all.
rigc: 1
name: robot_arm
up_axis: Y
meters_per_unit: 1.0

skeleton:
  - name: base
    at: [0, 0, 0]
    tail: [0, 0.15, 0]
    dof: {}
  - name: turntable
    parent: base
    at: [0, 0.15, 0]
    tail: [0, 0.15, 0]
    dof: {y: [-170, 170]}
  - name: shoulder
    parent: turntable
    at: [0, 0.15, 0]
    tail: [0, 0.6, 0]
    dof: {x: [-100, 100]}
  - name: elbow
    parent: shoulder
    at: [0, 0.6, 0]
    tail: [0, 0, 0.5]
    dof: {x: [-135, 135]}
  - name: wrist
    parent: elbow
    at: [0, 0, 0.5]
    tail: [0, 0, 0.15]
    dof: {x: [-120, 120]}
  - name: gripper
    parent: wrist
    at: [0, 0, 0.15]
    tail: [0, 0, 0.1]
    dof: {y: [-180, 180]}
  - name: finger_l
    parent: gripper
    at: [0.045, 0, 0.1]
    tail: [0, 0, 0.1]
    dof: {z: [-25, 5]}
  - name: finger_r
    parent: gripper
    at: [-0.045, 0, 0.1]
    tail: [0, 0, 0.1]
    dof: {z: [-5, 25]}

parts:
  - bone: base
    name: plinth
    box: {size: [0.5, 0.15, 0.5]}
    color: "#3c3c44"
  - bone: turntable
    name: turret
    cylinder: {radius: 0.17, length: 0.17}
    at: [0, 0.07, 0]
    segments: 48
    color: "#e0a020"
  - bone: shoulder
    name: shoulder_housing
    cylinder: {radius: 0.09, length: 0.26}
    rotate: [0, 0, 90]
    at: [0, 0, 0]
    color: "#30343c"
  - bone: shoulder
    name: upper_arm
    box: {size: [0.14, 0.6, 0.12]}
    color: "#e0a020"
  - bone: elbow
    name: elbow_housing
    cylinder: {radius: 0.08, length: 0.22}
    rotate: [0, 0, 90]
    at: [0, 0, 0]
    color: "#30343c"
  - bone: elbow
    name: forearm
    box: {size: [0.11, 0.5, 0.1]}
    color: "#e0a020"
  - bone: wrist
    name: wrist_housing
    cylinder: {radius: 0.06, length: 0.15}
    rotate: [0, 0, 90]
    at: [0, 0, 0]
    color: "#30343c"
  - bone: wrist
    name: wrist_link
    cylinder: {radius: 0.045}
    color: "#a0a4ac"
  - bone: gripper
    name: palm
    box: {size: [0.14, 0.12, 0.06]}
    at: [0, 0.05, 0]
    color: "#a0a4ac"
  - bone: finger_l
    box: {size: [0.02, 0.1, 0.04]}
    at: [0, 0.04, 0]
    color: "#30343c"
  - bone: finger_r
    box: {size: [0.02, 0.1, 0.04]}
    at: [0, 0.04, 0]
    color: "#30343c"

poses:
  # reaching forward and to the side, gripper rolled and open
  reach:
    turntable: [0, 45, 0]
    shoulder: [40, 0, 0]
    elbow: [10, 0, 0]
    wrist: [20, 0, 0]
    gripper: {y: 90}
    finger_l: {z: -20}
    finger_r: {z: 20}
  # picking something off the floor in front: wrist pointing straight down, fingers closed
  pick:
    shoulder: {x: 50}
    elbow: {x: 40}
    wrist: {x: 60}
    finger_l: {z: 4}
    finger_r: {z: -4}
  # folded up for transport
  stow:
    turntable: {y: -90}
    shoulder: {x: -30}
    elbow: {x: -120}
    wrist: {x: 90}
