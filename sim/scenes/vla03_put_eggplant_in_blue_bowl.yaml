name: vla03_put_eggplant_in_blue_bowl
suite: vla
title: put eggplant in blue bowl
task_format: Put S in S
command: put the eggplant in the blue bowl
task:
  family: put_in
  target: eggplant
  container: blue_bowl
robot: a1
description: 'Paper Table I, task 3: put eggplant in blue bowl.'
objects:
- object: eggplant
- object: blue_bowl
