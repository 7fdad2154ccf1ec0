name: lh02_close_drawer
suite: long-horizon
title: Close the drawer
task_format: Articulated object
command: close the drawer
task:
  family: close_drawer
  target: cabinet
robot: a1
description: 'Paper Table VI, articulated objects: close the drawer of a cabinet whose drawer
  starts 12 cm open. Success: the drawer ends within 1 cm of shut.'
objects:
- object: cabinet
  yaw: 0.0
  joint_m: 0.12
  region:
    x: [0.42, 0.46]
    y: [-0.10, 0.10]
