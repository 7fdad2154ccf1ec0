name: vla01_put_carrot_in_yellow_plate
suite: vla
title: Put carrot in yellow plate
task_format: Put S in S
command: put the carrot in the yellow plate
task:
  family: put_in
  target: carrot
  container: yellow_plate
robot: a1
description: 'Paper Table I, task 1: Put carrot in yellow plate.'
objects:
- object: carrot
- object: yellow_plate
