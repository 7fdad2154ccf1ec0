name: lh09_pour_water
suite: long-horizon
title: Pour water
task_format: Liquid, tool use
command: pour the water from the bottle into the blue bowl
task:
  family: pour
  target: open_bottle
  container: blue_bowl
robot: a1
description: 'Paper Table VI: pour water from a bottle into a bowl. The open bottle (48 mm
  across, 130 mm tall, no neck) holds 30 water drops (6 mm spheres, 1 g, slippery).
  Success: at least 60 % of the drops end in the 16 cm blue bowl.'
placement:
  min_gap_m: 0.04
objects:
- object: blue_bowl
  region: {x: [0.34, 0.42], y: [-0.14, 0.14]}
- object: open_bottle
  fill: {count: 30}
  region: {x: [0.22, 0.44], y: [-0.24, 0.24]}
