name: vla09_put_grape_in_green_plate
suite: vla
title: Put grape in green plate
task_format: Put U in S
command: put the grape in the green plate
task:
  family: put_in
  target: grape
  container: green_plate
robot: a1
description: 'Paper Table I (distractors: Table II), task 9: Put grape in green plate. Distractors: eggplant.'
objects:
- object: grape
- object: green_plate
- object: eggplant
