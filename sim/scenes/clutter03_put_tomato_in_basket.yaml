name: clutter03_put_tomato_in_basket
suite: clutter
title: Put tomato in basket
task_format: Cluttered desktop
command: put the tomato in the basket
task:
  family: put_in
  target: tomato
  container: basket
robot: a1
description: 'Paper Table III, task 3: Put tomato in basket; distractors from Table IV: carambola, orange,
  blue plate, blue bowl.'
placement:
  region:
    x:
    - 0.24
    - 0.54
    y:
    - -0.32
    - 0.32
  min_gap_m: 0.015
objects:
- object: tomato
- object: basket
- object: carambola
- object: orange
- object: blue_plate
- object: blue_bowl
