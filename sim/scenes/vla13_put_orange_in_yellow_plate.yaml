name: vla13_put_orange_in_yellow_plate
suite: vla
title: Put orange in yellow plate
task_format: Put U in S
command: put the orange in the yellow plate
task:
  family: put_in
  target: orange
  container: yellow_plate
robot: a1
description: 'Paper Table I (distractors: Table II), task 13: Put orange in yellow plate. Distractors:
  apple, grape, mango.'
objects:
- object: orange
- object: yellow_plate
- object: apple
- object: grape
- object: mango
