name: vla16_move_blue_cube_to_orange
suite: vla
title: Move cube to orange
task_format: Move U to U
command: move the cube to the orange
task:
  family: move_to
  target: blue_cube
  container: orange
robot: a1
description: 'Paper Table I (distractors: Table II), task 16: Move cube to orange. Distractors: banana.'
objects:
- object: blue_cube
- object: orange
- object: banana
