name: vla04_put_mango_in_basket
suite: vla
title: Put mango in basket
task_format: Put S in S
command: put the mango in the basket
task:
  family: put_in
  target: mango
  container: basket
robot: a1
description: 'Paper Table I, task 4: Put mango in basket.'
objects:
- object: mango
- object: basket
