name: vla05_put_eggplant_in_pink_bowl
suite: vla
title: Put eggplant in pink bowl
task_format: Put U in U
command: put the eggplant in the pink bowl
task:
  family: put_in
  target: eggplant
  container: pink_bowl
robot: a1
description: 'Paper Table I, task 5: Put eggplant in pink bowl.'
objects:
- object: eggplant
- object: pink_bowl
