name: clutter01_put_orange_in_blue_bowl
suite: clutter
title: Put orange in blue bowl
task_format: Cluttered desktop
command: put the orange in the blue bowl
task:
  family: put_in
  target: orange
  container: blue_bowl
robot: a1
description: 'Paper Table III, task 1: Put orange in blue bowl; distractors from Table IV: strawberry,
  apple, tomato, green plate, azure plate.'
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
- object: orange
- object: blue_bowl
- object: strawberry
- object: apple
- object: tomato
- object: green_plate
- object: azure_plate
