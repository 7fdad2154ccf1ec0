name: vla11_put_mango_in_yellow_plate
suite: vla
title: Put mango in yellow plate
task_format: Put U in S
command: put the mango in the yellow plate
task:
  family: put_in
  target: mango
  container: yellow_plate
robot: a1
description: 'Paper Table I (distractors: Table II), task 11: Put mango in yellow plate. Distractors:
  apple.'
objects:
- object: mango
- object: yellow_plate
- object: apple
