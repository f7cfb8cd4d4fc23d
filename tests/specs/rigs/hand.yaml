# yaml-language-server: $schema=../../../schemas/rigc-1.schema.json
# A hand with fingers: Y up, the open hand points up, palm facing +Z (the front view sees the
# palm), about 0.4 m from elbow to finger tips. forearm (root: twist y, tilt x) -> wrist
# (flex x, deviation z) -> four fingers (knuckle: x curl + z spread; middle and tip joints: x
# curl only) and a thumb (base: x, y, z; two x hinges). For every finger bone +x curls towards
# the palm. Many small, similar parts close together: the case where a 5-degree error of a
# finger tip moves only a few pixels.
rigc: 1
name: hand
up_axis: Y

skeleton:
  - name: forearm
    at: [0, 0, 0]
    tail: [0, 0.2, 0]
    dof: {x: [-30, 30], y: [-90, 90]}
  - name: wrist
    parent: forearm
    at: [0, 0.2, 0]
    tail: [0, 0.09, 0]
    dof: {x: [-70, 70], z: [-25, 35]}
  - name: index1
    parent: wrist
    at: [0.03, 0.083, 0]
    tail: [0, 0.045, 0]
    dof: {x: [-20, 95], z: [-20, 20]}
  - name: index2
    parent: index1
    at: [0, 0.045, 0]
    tail: [0, 0.027, 0]
    dof: {x: [0, 110]}
  - name: index3
    parent: index2
    at: [0, 0.027, 0]
    tail: [0, 0.022, 0]
    dof: {x: [0, 80]}
  - name: middle1
    parent: wrist
    at: [0.01, 0.088, 0]
    tail: [0, 0.05, 0]
    dof: {x: [-20, 95], z: [-20, 20]}
  - name: middle2
    parent: middle1
    at: [0, 0.05, 0]
    tail: [0, 0.031, 0]
    dof: {x: [0, 110]}
  - name: middle3
    parent: middle2
    at: [0, 0.031, 0]
    tail: [0, 0.024, 0]
    dof: {x: [0, 80]}
  - name: ring1
    parent: wrist
    at: [-0.01, 0.088, 0]
    tail: [0, 0.046, 0]
    dof: {x: [-20, 95], z: [-20, 20]}
  - name: ring2
    parent: ring1
    at: [0, 0.046, 0]
    tail: [0, 0.029, 0]
    dof: {x: [0, 110]}
  - name: ring3
    parent: ring2
    at: [0, 0.029, 0]
    tail: [0, 0.023, 0]
    dof: {x: [0, 80]}
  - name: pinky1
    parent: wrist
    at: [-0.029, 0.083, 0]
    tail: [0, 0.036, 0]
    dof: {x: [-20, 95], z: [-20, 20]}
  - name: pinky2
    parent: pinky1
    at: [0, 0.036, 0]
    tail: [0, 0.021, 0]
    dof: {x: [0, 110]}
  - name: pinky3
    parent: pinky2
    at: [0, 0.021, 0]
    tail: [0, 0.019, 0]
    dof: {x: [0, 80]}
  - name: thumb1
    parent: wrist
    at: [0.032, 0.012, 0.012]
    tail: [0.022, 0.032, 0.012]
    dof: {x: [-20, 60], y: [-40, 40], z: [-30, 40]}
  - name: thumb2
    parent: thumb1
    at: [0.022, 0.032, 0.012]
    tail: [0.012, 0.03, 0.004]
    dof: {x: [-10, 70]}
  - name: thumb3
    parent: thumb2
    at: [0.012, 0.03, 0.004]
    tail: [0.006, 0.026, 0.002]
    dof: {x: [-10, 80]}

parts:
  - bone: forearm
    name: arm
    capsule: {radius: 0.03}
    scale: [1.2, 1, 0.85]
    color: "#4a6a9a"
  - bone: forearm
    name: watch
    box: {size: [0.03, 0.03, 0.012]}
    at: [0, 0.16, -0.026]
    color: "#202020"
  - bone: wrist
    name: palm
    box: {size: [0.08, 0.095, 0.028]}
    at: [0, 0.045, 0]
    color: "#e0b090"
  - {bone: thumb1, capsule: {radius: 0.011}, segments: 16, color: "#e0b090"}
  - {bone: thumb2, capsule: {radius: 0.0095}, segments: 16, color: "#d8a886"}
  - {bone: thumb3, capsule: {radius: 0.0088}, segments: 16, color: "#e8c0a0"}
  - {bone: index1, capsule: {radius: 0.0085}, segments: 16, color: "#e0b090"}
  - {bone: index2, capsule: {radius: 0.0078}, segments: 16, color: "#d8a886"}
  - {bone: index3, capsule: {radius: 0.0071}, segments: 16, color: "#e8c0a0"}
  - {bone: middle1, capsule: {radius: 0.0088}, segments: 16, color: "#e0b090"}
  - {bone: middle2, capsule: {radius: 0.0081}, segments: 16, color: "#d8a886"}
  - {bone: middle3, capsule: {radius: 0.0074}, segments: 16, color: "#e8c0a0"}
  - {bone: ring1, capsule: {radius: 0.0083}, segments: 16, color: "#e0b090"}
  - {bone: ring2, capsule: {radius: 0.0076}, segments: 16, color: "#d8a886"}
  - {bone: ring3, capsule: {radius: 0.007}, segments: 16, color: "#e8c0a0"}
  - {bone: pinky1, capsule: {radius: 0.0072}, segments: 16, color: "#e0b090"}
  - {bone: pinky2, capsule: {radius: 0.0066}, segments: 16, color: "#d8a886"}
  - {bone: pinky3, capsule: {radius: 0.006}, segments: 16, color: "#e8c0a0"}

poses:
  # a closed fist, thumb across the fingers
  fist:
    index1: {x: 85}
    index2: {x: 100}
    index3: {x: 60}
    middle1: {x: 88}
    middle2: {x: 100}
    middle3: {x: 60}
    ring1: {x: 90}
    ring2: {x: 100}
    ring3: {x: 60}
    pinky1: {x: 90}
    pinky2: {x: 95}
    pinky3: {x: 60}
    thumb1: {x: 40, z: -20}
    thumb2: {x: 40}
    thumb3: {x: 30}
  # pointing: index straight, the others curled, wrist turned
  point:
    forearm: {y: 40}
    wrist: {x: 20, z: 10}
    middle1: {x: 80}
    middle2: {x: 100}
    middle3: {x: 50}
    ring1: {x: 85}
    ring2: {x: 100}
    ring3: {x: 50}
    pinky1: {x: 90}
    pinky2: {x: 90}
    pinky3: {x: 50}
    thumb1: {x: 30}
    thumb2: {x: 50}
  # fingers spread wide, wrist bent back
  spread:
    wrist: {x: -30}
    index1: {z: -15}
    ring1: {z: 10}
    pinky1: {z: 18}
    thumb1: {z: -25, y: 20}
    middle2: {x: 10}
