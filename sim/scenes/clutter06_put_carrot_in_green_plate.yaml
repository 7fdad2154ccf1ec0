name: clutter06_put_carrot_in_green_plate
suite: clutter
title: Put carrot in green plate
task_format: Cluttered desktop
command: put the carrot in the green plate
task:
  family: put_in
  target: carrot
  container: green_plate
robot: a1
description: 'Paper Table III, task 6: Put carrot in green plate; distractors from Table IV: eggplant,
  azure plate, blue bowl, blue plate.'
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
- object: carrot
- object: green_plate
- object: eggplant
- object: azure_plate
- object: blue_bowl
- object: blue_plate
