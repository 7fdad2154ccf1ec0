name: vla10_put_orange_in_green_plate
suite: vla
title: Put orange in green plate
task_format: Put U in S
command: put the orange in the green plate
task:
  family: put_in
  target: orange
  container: green_plate
robot: a1
description: 'Paper Table I (distractors: Table II), task 10: Put orange in green plate. Distractors:
  banana.'
objects:
- object: orange
- object: green_plate
- object: banana
