name: lh05_prepare_breakfast
suite: long-horizon
title: Prepare breakfast
task_format: Deformable objects, multi-step
command: 'prepare breakfast: put the bread on the blue plate, then put the apple and the banana
  in the green bowl'
task:
  family: multi_place
  goals:
  - {target: bread, relation: "on", container: blue_plate}
  - {target: apple, relation: in, container: large_green_bowl}
  - {target: banana, relation: in, container: large_green_bowl}
robot: a1
description: 'Paper Table VI, deformable objects: bread on a plate, apple and banana in a bowl
  (a wide 22 cm bowl, so the 17 cm banana lies in it). Rigid stand-ins for the soft food.'
placement:
  min_gap_m: 0.02
objects:
- object: large_green_bowl
  region: {x: [0.34, 0.38], y: [0.18, 0.22]}
- object: blue_plate
  region: {x: [0.34, 0.38], y: [-0.22, -0.18]}
- object: banana
  region: {x: [0.19, 0.26], y: [-0.04, 0.04]}
- object: bread
  region: {x: [0.18, 0.46], y: [-0.10, 0.10]}
- object: apple
  region: {x: [0.18, 0.46], y: [-0.10, 0.10]}
