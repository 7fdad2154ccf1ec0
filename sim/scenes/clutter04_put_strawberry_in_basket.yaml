name: clutter04_put_strawberry_in_basket
suite: clutter
title: Put strawberry in basket
task_format: Cluttered desktop
command: put the strawberry in the basket
task:
  family: put_in
  target: strawberry
  container: basket
robot: a1
description: 'Paper Table III, task 4: Put strawberry in basket; distractors from Table IV: carambola,
  orange, azure plate, blue plate, blue bowl.'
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
- object: strawberry
- object: basket
- object: carambola
- object: orange
- object: azure_plate
- object: blue_plate
- object: blue_bowl
