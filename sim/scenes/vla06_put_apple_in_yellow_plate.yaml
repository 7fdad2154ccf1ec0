name: vla06_put_apple_in_yellow_plate
suite: vla
title: Put apple in yellow plate
task_format: Put U in U
command: put the apple in the yellow plate
task:
  family: put_in
  target: apple
  container: yellow_plate
robot: a1
description: 'Paper Table I, task 6: Put apple in yellow plate.'
objects:
- object: apple
- object: yellow_plate
