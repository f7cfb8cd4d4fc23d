# A palm-like box with a short finger capsule at its corner (issue 17): a smooth band that spilled
# onto the box pulled its corner in by 4% of the size; the band must stay on the finger.
rigc: 1
name: palm
skinning: smooth
skeleton:
  - {name: palm, at: [0, 0, 0], tail: [0, 0.3, 0], dof: {x: [-10, 10]}}
  - {name: finger, parent: palm, at: [0.12, 0.3, 0], tail: [0, 0.06, 0], dof: {x: [-90, 90], z: [-90, 90]}}
parts:
  - {bone: palm, box: {size: [0.3, 0.3, 0.06]}}
  - {bone: finger, capsule: {radius: 0.045}}
poses:
  bend: {finger: {z: 40}}
  curl: {finger: {x: 40}}
