# yaml-language-server: $schema=../schemas/rigc-1.schema.json
# A puppet whose head, left hand and feet are OBJ meshes from meshes/ (paths are relative to this
# file and must stay inside its folder, the asset root):
#   head.obj  an octahedron written in the head's BONE frame (space: bone, the default), so
#             scale / rotate / at still apply to it;
#   hand.obj  a cube of quads written in MODEL space at rest, around the left wrist
#             (space: model: no scale / rotate / at);
#   foot.obj  a wedge in the foot's bone frame, used by both feet.
rigc: 1
name: puppet
up_axis: Y

skeleton:
  - name: torso
    at: [0, 0.9, 0]
    tail: [0, 0.5, 0]
  - name: neck
    parent: torso
    at: [0, 0.5, 0]
    tail: [0, 0.12, 0]
    dof: {x: [-30, 40], y: [-60, 60], z: [-30, 30]}
  - name: head
    parent: neck
    at: [0, 0.12, 0]
    tail: [0, 0.3, 0]
    dof: {x: [-30, 30], y: [-70, 70], z: [-20, 20]}
  - name: arm_l
    parent: torso
    at: [0.18, 0.42, 0]
    tail: [0.4, 0, 0]
    dof: {x: [-90, 90], y: [-90, 90], z: [-90, 90]}
  - name: hand_l
    parent: arm_l
    at: [0.4, 0, 0]
    tail: [0.14, 0, 0]
    dof: {x: [-45, 45], z: [-60, 60]}
  - name: arm_r
    parent: torso
    at: [-0.18, 0.42, 0]
    tail: [-0.4, 0, 0]
    dof: {x: [-90, 90], y: [-90, 90], z: [-90, 90]}
  - name: leg_l
    parent: torso
    at: [0.1, 0, 0]
    dof: {x: [-90, 45], z: [-30, 30]}
  - name: foot_l
    parent: leg_l
    at: [0, -0.78, 0]
    tail: [0, 0, 0.16]
    dof: {x: [-30, 30]}
  - name: leg_r
    parent: torso
    at: [-0.1, 0, 0]
    dof: {x: [-90, 45], z: [-30, 30]}
  - name: foot_r
    parent: leg_r
    at: [0, -0.78, 0]
    tail: [0, 0, 0.16]
    dof: {x: [-30, 30]}

parts:
  - bone: torso
    name: body
    capsule: {radius: 0.17, length: 0.3}
    at: [0, 0.22, 0]
    scale: [1, 1, 0.7]
    color: "#4a7ab0"
  - bone: neck
    capsule: {radius: 0.05}
    color: "#e8c8a8"
  - bone: head
    name: head
    mesh: {file: meshes/head.obj}
    scale: [1, 1.1, 0.9]
    rotate: [0, 45, 0]
    color: "#e8c8a8"
  - bone: arm_l
    capsule: {radius: 0.055}
    color: "#4a7ab0"
  - bone: hand_l
    name: hand_l
    mesh: {file: meshes/hand.obj, space: model}
    color: "#e8c8a8"
  - bone: arm_r
    capsule: {radius: 0.055}
    color: "#4a7ab0"
  - bone: arm_r
    name: hand_r
    sphere: {radius: 0.075}
    at: [0, 0.42, 0]
    color: "#e8c8a8"
  - bone: leg_l
    capsule: {radius: 0.07}
    color: "#30405a"
  - bone: foot_l
    mesh: {file: meshes/foot.obj}
    color: "#402a1c"
  - bone: leg_r
    capsule: {radius: 0.07}
    color: "#30405a"
  - bone: foot_r
    mesh: {file: meshes/foot.obj}
    color: "#402a1c"

poses:
  # left hand raised, head tilted towards it
  hello:
    arm_l: {z: 60}
    hand_l: {z: 30}
    head: {z: 10, y: -15}
  # a step: left leg forward, right arm forward, left arm back
  step:
    leg_l: {x: -30}
    foot_l: {x: 15}
    leg_r: {x: 15}
    arm_l: {z: -70, x: -20}
    arm_r: {z: 70, x: 20}
