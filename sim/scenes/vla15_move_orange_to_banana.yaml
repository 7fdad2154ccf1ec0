name: vla15_move_orange_to_banana
suite: vla
title: Move orange to banana
task_format: Move U to U
command: move the orange to the banana
task:
  family: move_to
  target: orange
  container: banana
robot: a1
description: 'Paper Table I (distractors: Table II), task 15: Move orange to banana. Distractors: apple.'
objects:
- object: orange
- object: banana
- object: apple
