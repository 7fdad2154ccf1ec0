name: vla14_move_strawberry_to_banana
suite: vla
title: Move strawberry to banana
task_format: Move U to U
command: move the strawberry to the banana
task:
  family: move_to
  target: strawberry
  container: banana
robot: a1
description: 'Paper Table I (distractors: Table II), task 14: Move strawberry to banana. Distractors:
  apple.'
objects:
- object: strawberry
- object: banana
- object: apple
