name: clutter02_put_apple_in_beige_plate
suite: clutter
title: Put apple in beige plate
task_format: Cluttered desktop
command: put the apple in the beige plate
task:
  family: put_in
  target: apple
  container: beige_plate
robot: a1
description: 'Paper Table III, task 2: Put apple in beige plate; distractors from Table IV: orange, strawberry,
  tomato, blue bowl, green plate.'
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
- object: apple
- object: beige_plate
- object: orange
- object: strawberry
- object: tomato
- object: blue_bowl
- object: green_plate
