name: vla07_put_red_cube_on_yellow_cube
suite: vla
title: Put red cube on yellow cube
task_format: Put U in U
command: put the red cube on the yellow cube
task:
  family: put_on
  target: red_cube
  container: yellow_cube
robot: a1
description: 'Paper Table I, task 7: Put red cube on yellow cube.'
objects:
- object: red_cube
- object: yellow_cube
