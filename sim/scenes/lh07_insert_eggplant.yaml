name: lh07_insert_eggplant
suite: long-horizon
title: Insert rod-shaped object (eggplant)
task_format: Rigid objects, narrow aperture
command: insert the eggplant into the slot of the pink box
task:
  family: multi_place
  goals:
  - {target: eggplant, relation: in, container: slot_box}
robot: a1
description: 'Paper Table VI, rigid objects: place an elongated object into a narrow aperture:
  a box whose open top is a 186 x 64 mm slot (the eggplant is 120 x 48 mm). The banana is a
  distractor.'
placement:
  min_gap_m: 0.02
objects:
- object: slot_box
  region: {x: [0.34, 0.40], y: [-0.12, 0.12]}
- object: eggplant
  region: {x: [0.20, 0.44], y: [-0.22, 0.22]}
- object: banana
  region: {x: [0.20, 0.44], y: [-0.25, 0.25]}
