name: lh04_sort_trash
suite: long-horizon
title: Sort trash to different containers
task_format: Rigid objects, multi-step
command: put the plastic bottle in the blue bin and the batteries in the red bin
task:
  family: multi_place
  goals:
  - {target: plastic_bottle, relation: in, container: blue_bin}
  - {target: battery_1, relation: in, container: red_bin}
  - {target: battery_2, relation: in, container: red_bin}
robot: a1
description: 'Paper Table VI, rigid objects: sort a plastic bottle and two batteries into a
  blue and a red bin (open-top, 20 x 16 x 7 cm). Success: each object rests in its bin.'
placement:
  min_gap_m: 0.02
objects:
- object: blue_bin
  region: {x: [0.32, 0.38], y: [0.20, 0.24]}
- object: red_bin
  region: {x: [0.32, 0.38], y: [-0.24, -0.20]}
- object: plastic_bottle
  region: {x: [0.20, 0.44], y: [-0.08, 0.08]}
- object: battery
  id: battery_1
  region: {x: [0.20, 0.45], y: [-0.12, 0.12]}
- object: battery
  id: battery_2
  region: {x: [0.20, 0.45], y: [-0.12, 0.12]}
