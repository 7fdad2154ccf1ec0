name: clutter08_put_cucumber_in_green_plate
suite: clutter
title: Put cucumber in green plate
task_format: Cluttered desktop
command: put the cucumber in the green plate
task:
  family: put_in
  target: cucumber
  container: green_plate
robot: a1
description: 'Paper Table III, task 8: Put cucumber in green plate; distractors from Table IV: banana,
  blue plate.'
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
- object: cucumber
- object: green_plate
- object: banana
- object: blue_plate
