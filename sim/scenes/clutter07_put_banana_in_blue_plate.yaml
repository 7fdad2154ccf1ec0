name: clutter07_put_banana_in_blue_plate
suite: clutter
title: Put banana in blue plate
task_format: Cluttered desktop
command: put the banana in the blue plate
task:
  family: put_in
  target: banana
  container: blue_plate
robot: a1
description: 'Paper Table III, task 7: Put banana in blue plate; distractors from Table IV: eggplant,
  azure plate, blue bowl, green plate.'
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
- object: banana
- object: blue_plate
- object: eggplant
- object: azure_plate
- object: blue_bowl
- object: green_plate
