name: vla02_put_blue_cube_on_green_cube
suite: vla
title: put blue cube on green cube
task_format: Put S in S
command: put the blue cube on the green cube
task:
  family: put_on
  target: blue_cube
  container: green_cube
robot: a1
description: 'Paper Table I, task 2: put blue cube on green cube.'
objects:
- object: blue_cube
- object: green_cube
