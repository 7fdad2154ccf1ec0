name: lh01_open_drawer
suite: long-horizon
title: Open the drawer
task_format: Articulated object
command: open the drawer
task:
  family: open_drawer
  target: cabinet
robot: a1
description: 'Paper Table VI, articulated objects: open the drawer of a cabinet (closed at the
  start). Success: the drawer ends pulled out at least 8 cm. The cabinet (fixed base) stands
  with its drawer front facing the robot; its handle bar is 20 mm thick, 50 mm off the front.'
objects:
- object: cabinet
  yaw: 0.0
  region:
    x: [0.42, 0.46]
    y: [-0.10, 0.10]
