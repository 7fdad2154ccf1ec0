name: vla08_put_strawberry_in_green_plate
suite: vla
title: Put strawberry in green plate
task_format: Put U in S
command: put the strawberry in the green plate
task:
  family: put_in
  target: strawberry
  container: green_plate
robot: a1
description: 'Paper Table I (distractors: Table II), task 8: Put strawberry in green plate. Distractors:
  apple.'
objects:
- object: strawberry
- object: green_plate
- object: apple
