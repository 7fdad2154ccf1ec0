name: lh03_press_button
suite: long-horizon
title: Press a button
task_format: Articulated object
command: press the button
task:
  family: press_button
  target: button
robot: a1
description: 'Paper Table VI, articulated objects: press a green button (a spring-loaded cap,
  40 mm across, 10 mm of travel, in a grey housing). Success: the cap went down at least
  8 mm (its travel less a 2 mm tolerance) at some moment of the episode.'
objects:
- object: button
  region:
    x: [0.30, 0.42]
    y: [-0.12, 0.12]
- object: yellow_cube
  region:
    x: [0.22, 0.42]
    y: [-0.25, 0.25]
