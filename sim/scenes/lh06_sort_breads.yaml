name: lh06_sort_breads
suite: long-horizon
title: Sort breads into different plates
task_format: Deformable objects, multi-step
command: put the bread roll on the yellow plate and the loaf on the green plate
task:
  family: multi_place
  goals:
  - {target: bread_roll, relation: "on", container: yellow_plate}
  - {target: loaf, relation: "on", container: green_plate}
robot: a1
description: 'Paper Table VI, deformable objects: sort a bread roll and a loaf of bread onto
  two plates (rigid stand-ins for the soft bread).'
placement:
  min_gap_m: 0.02
objects:
- object: yellow_plate
  region: {x: [0.32, 0.40], y: [0.16, 0.22]}
- object: green_plate
  region: {x: [0.32, 0.40], y: [-0.22, -0.16]}
- object: bread_roll
  region: {x: [0.18, 0.46], y: [-0.10, 0.10]}
- object: loaf
  region: {x: [0.18, 0.46], y: [-0.10, 0.10]}
