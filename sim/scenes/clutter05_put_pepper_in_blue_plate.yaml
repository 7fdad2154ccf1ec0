name: clutter05_put_pepper_in_blue_plate
suite: clutter
title: Put pepper in blue plate
task_format: Cluttered desktop
command: put the pepper in the blue plate
task:
  family: put_in
  target: pepper
  container: blue_plate
robot: a1
description: 'Paper Table III, task 5: Put pepper in blue plate; distractors from Table IV: carrot, azure
  plate, blue bowl, green plate.'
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
- object: pepper
- object: blue_plate
- object: carrot
- object: azure_plate
- object: blue_bowl
- object: green_plate
